#!/bin/sh
# explain.sh DIR IDX [jpeg] [CAMERA]: detect one frame of a scored set with --explain and an overlay
# (/tmp/wd/IDX.png), and print the truth boxes' pixel boxes beside what detect found.
set -e
dir=$1; idx=$2; ext=${3:-png}; cam=${4:-cameras/yamabico-jvc.ron}
py=${PY:-/work/venv/bin/python}
img=$($py -c "
import json,sys; t=json.load(open('$dir/truth.json')); f=[f for f in t['frames'] if f['index']==$idx][0]
p=f['reported_pose_vision']; fn='$dir/'+f['file']
if '$ext'=='jpg': fn=fn.replace('frames/','frames-jpeg/').replace('.png','.jpg')
print(fn, '%s,%s,%s'%(p['x_in'],p['y_in'],p['theta_deg']))
for b in f['boxes']: print('truth', b['range_cm'], b['lateral_left_cm'], b['lateral_right_cm'], b['image'].get('bbox_px'), file=sys.stderr)
")
set -- $img
mkdir -p /tmp/wd
target/release/modelsight detect "$1" --world worlds/spanagel-5th.ron --camera "$cam" --pose "$2" --frame vision \
  --explain -o /tmp/wd/$idx.png --json /tmp/wd/$idx.json
