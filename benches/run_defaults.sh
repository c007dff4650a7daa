#!/usr/bin/env bash
# `modelsight run` with its defaults (report.json, index.html, annotated.mcap)
# against the OpenCV peer (benches/opencv_peer.py: JPEG decode + LSD, 2
# processes) on the same frames, side by side; --jobs 1 against --jobs 2;
# peak memory at 80 and 800 frames (BENCHMARKS.md, issue 27).
#
#   benches/run_defaults.sh [WORKDIR] [ROUNDS]     (default /tmp/ms-defaults, 3)
#
# Needs: a release build (cargo build --release), GNU time (/usr/bin/time),
# /work/venv/bin/python (or $PYTHON) with mcap, mcap-ros2-support, pillow,
# numpy and opencv (cv2), and ../shared/dev-set. The logs are the dev set's 40
# JPEG frames repeated (benches/make_long_log.py --jpeg).
set -euo pipefail
cd "$(dirname "$0")/.."
work=${1:-/tmp/ms-defaults}
rounds=${2:-3}
py=${PYTHON:-/work/venv/bin/python}
bin=target/release/modelsight
mkdir -p "$work"
for n in 80 200 800; do
    log="$work/jpeg-$n.mcap"
    [ -f "$log" ] || "$py" benches/make_long_log.py "$n" "$log" --jpeg ../shared/dev-set/dev_jpeg.mcap >/dev/null
done
run() { # frames jobs [flags...]: prints "wall peak_kB user_s sys_s"
    local n=$1 jobs=$2
    shift 2
    /usr/bin/time -f '%e %M %U %S' -o "$work/time" "$bin" run "$work/jpeg-$n.mcap" \
        --world worlds/spanagel-5th.ron --camera cameras/yamabico-jvc.ron \
        --jobs "$jobs" -o "$work/out" "$@" >/dev/null 2>&1
    cat "$work/time"
}
fps() { python3 -c "print(round($1 / $2, 1))"; }
sum() { python3 -c "print(round($1 + $2, 2))"; }
# The CPU columns: seconds of CPU (all threads; for `run` the whole process,
# reading and writing included, for the peer only its decode+LSD) and frames
# per CPU second, which a loaded machine disturbs less than the wall time.
echo "load average at the start: $(cut -d' ' -f1-3 /proc/loadavg)"
row='%-5s %-40s %8s %9s %8s %11s %8s\n'
printf "$row" round what "wall s" frames/s "cpu s" "frames/cpu" "peak MB"
for r in $(seq "$rounds"); do
    line=$("$py" benches/opencv_peer.py "$work/jpeg-200.mcap" 2)
    wall=$(echo "$line" | sed -E 's/.* ([0-9.]+) s, [0-9.]+ frames.*/\1/')
    cpu=$(echo "$line" | sed -E 's/.*cpu ([0-9.]+) s$/\1/')
    printf "$row" "$r" "opencv decode+LSD, 2 processes" "$wall" "$(fps 200 "$wall")" "$cpu" "$(fps 200 "$cpu")" -
    for what in "2" "1" "2 --no-html --no-annotated"; do
        read -r wall rss user sys < <(run 200 $what)
        cpu=$(sum "$user" "$sys")
        printf "$row" "$r" "run 200 --jobs $what" "$wall" "$(fps 200 "$wall")" "$cpu" "$(fps 200 "$cpu")" "$((rss / 1024))"
    done
    for n in 80 800; do
        read -r wall rss user sys < <(run "$n" 2)
        cpu=$(sum "$user" "$sys")
        printf "$row" "$r" "run $n --jobs 2" "$wall" "$(fps "$n" "$wall")" "$cpu" "$(fps "$n" "$cpu")" "$((rss / 1024))"
    done
done
echo "load average at the end: $(cut -d' ' -f1-3 /proc/loadavg)"
