#!/usr/bin/env python3
"""Where the line stage loses on the York Urban photographs: modelsight's and
OpenCV LSD's recall and precision by segment length, with each unmatched label
or detection sorted into: fragmented (only several segments together match
it), loose (it would match within 6 deg / 4 px), near (some segment passes
6 deg / 4 px but covers less than half of it), none; and the near misses
split into distance and angle failures. The matching rule is
../shared/york/score_lines.py's, imported from it (Cho et al.'s labels).

Run from the project root, with a Python that has numpy and opencv:
  python3 benches/york_breakdown.py [--exe target/release/modelsight]
      [--half all|dev|val] [--thresholds FILE] [--quiet]
dev = the images at odd positions of the sorted list (1st, 3rd, ...), val =
the others (BENCHMARKS.md, "York line stage (issue 24, session 6)"). LSD's
segments are cached in the temporary directory (they do not change).
"""
import sys, os, json, subprocess, tempfile, argparse
from pathlib import Path
import numpy as np, cv2
sys.path.insert(0, os.path.abspath('../shared/york'))
import score_lines as S

ap = argparse.ArgumentParser()
ap.add_argument('--exe', default='target/release/modelsight')
ap.add_argument('--half', default='all', choices=['all', 'dev', 'val'])
ap.add_argument('--thresholds', default=None)
ap.add_argument('--quiet', action='store_true')
args = ap.parse_args()
data = Path('../shared/york')
imgs = sorted((data / 'images').glob('*.jpg'))
if args.half == 'dev': imgs = imgs[0::2]
if args.half == 'val': imgs = imgs[1::2]

cache = Path(tempfile.gettempdir()) / 'york-lsd-segments.npz'
if cache.exists():
    lsdd = dict(np.load(cache))
else:
    lsd = cv2.createLineSegmentDetector(); lsdd = {}
    for im in sorted((data / 'images').glob('*.jpg')):
        g = cv2.imread(str(im), cv2.IMREAD_GRAYSCALE)
        o = lsd.detect(g)[0]
        lsdd[im.stem] = np.zeros((0, 4)) if o is None else o.reshape(-1, 4).astype(float)
    np.savez(cache, **lsdd)

with tempfile.TemporaryDirectory() as td:
    js = os.path.join(td, 'b.json')
    cmd = [args.exe, 'lines', *map(str, imgs), '--json', js]
    if args.thresholds: cmd += ['--thresholds', args.thresholds]
    subprocess.run(cmd, capture_output=True, check=True)
    rep = json.load(open(js))
ms = {}
for im, r in zip(imgs, rep['images']):
    segs = np.array([[l['p1']['x'], l['p1']['y'], l['p2']['x'], l['p2']['y']] for l in r['lines']]).reshape(-1, 4) - 0.5
    ms[im.stem] = segs

def mm(ref, cand, ang, dist):
    oa, od = S.ANGLE_DEG, S.DIST_PX
    S.ANGLE_DEG, S.DIST_PX = ang, dist
    try:
        return S.match_matrix(ref, cand)
    finally:
        S.ANGLE_DEG, S.DIST_PX = oa, od

def classify(ref, cand):
    """per ref: 0 matched, 1 union-only (fragmented), 2 loose match (6deg/4px), 3 angle ok within 4px but cover<0.5 , 4 nothing"""
    out = np.full(len(ref), 4)
    if len(ref) == 0: return out
    if len(cand) == 0: return out
    single, union = S.covered(ref, cand)
    ok, lo, hi = mm(ref, cand, 6.0, 4.0)
    cov = np.where(ok, hi - lo, 0).max(axis=1)
    anyok = ok.any(axis=1)
    out[anyok] = 3
    out[cov >= 0.5] = 2
    out[union & ~single] = 1
    out[single] = 0
    return out

bins = [(20, 40), (40, 80), (80, 1e9)]
names = ['match', 'frag(union)', 'loose6deg4px', 'near<50%', 'none']
for meth, D in (('modelsight', ms), ('lsd', lsdd)):
    R = {b: np.zeros(5, int) for b in bins}; P = {b: np.zeros(5, int) for b in bins}
    for im in imgs:
        gt = S.load_gt(data / 'gt_cho' / f'{im.stem}.txt', S.GT_SHIFT['cho'])
        det = D[im.stem]
        gl = gt[S.seg_len(gt) >= 20]
        dl = det[S.seg_len(det) >= 20] if len(det) else det
        rc = classify(gl, det); pc = classify(dl, gt)
        for b in bins:
            L = S.seg_len(gl); sel = (L >= b[0]) & (L < b[1]); R[b] += np.bincount(rc[sel], minlength=5)
            L = S.seg_len(dl) if len(dl) else np.zeros(0); sel = (L >= b[0]) & (L < b[1]); P[b] += np.bincount(pc[sel], minlength=5)
    rt = sum(R.values()); pt = sum(P.values())
    r, p = rt[0] / rt.sum(), pt[0] / pt.sum()
    print(f'{meth}: {len(imgs)} images  R {r:.3f} P {p:.3f} F1 {2*r*p/(r+p):.3f}  ngt {rt.sum()} ndet {pt.sum()}')
    if args.quiet: continue
    print('  recall side (labels)    ' + ' '.join(f'{n:>12s}' for n in names))
    for b in bins: print(f'   len {b[0]:>3}-{b[1] if b[1]<1e8 else "inf":>4} {R[b].sum():6d} ' + ' '.join(f'{v:12d}' for v in R[b]))
    print('  precision side (dets)   ' + ' '.join(f'{n:>12s}' for n in names))
    for b in bins: print(f'   len {b[0]:>3}-{b[1] if b[1]<1e8 else "inf":>4} {P[b].sum():6d} ' + ' '.join(f'{v:12d}' for v in P[b]))

# near-miss detail for modelsight detections (precision side): best loose partner
if not args.quiet:
  for meth, D in (('modelsight', ms), ('lsd', lsdd)):
    angf = distf = both = 0; offs = []; angs = []
    for im in imgs:
        gt = S.load_gt(data / 'gt_cho' / f'{im.stem}.txt', S.GT_SHIFT['cho'])
        det = D[im.stem]
        dl = det[S.seg_len(det) >= 20] if len(det) else det
        if len(dl) == 0: continue
        single, _ = S.covered(dl, gt)
        okl, lo, hi = mm(dl, gt, 6.0, 4.0)
        covl = np.where(okl, hi - lo, 0)
        oka, loa, hia = mm(dl, gt, 3.0, 4.0)
        okd, lod, hid = mm(dl, gt, 6.0, 2.0)
        for i in np.nonzero(~single & (covl.max(1) >= 0.5))[0]:
            a_ok = (np.where(oka[i], hia[i] - loa[i], 0) >= 0.5).any()
            d_ok = (np.where(okd[i], hid[i] - lod[i], 0) >= 0.5).any()
            if a_ok and not d_ok: distf += 1
            elif d_ok and not a_ok: angf += 1
            else: both += 1
            j = np.argmax(covl[i]); g = gt[j]; d = dl[i]
            u = (g[2:] - g[:2]); u /= np.linalg.norm(u); n = np.array([-u[1], u[0]])
            mid = (d[:2] + d[2:]) / 2
            offs.append((mid - g[:2]) @ n)
            du = d[2:] - d[:2]; du /= np.linalg.norm(du)
            angs.append(np.degrees(np.arcsin(np.clip(abs(du[0]*u[1]-du[1]*u[0]), 0, 1))))
    offs = np.abs(np.array(offs)); angs = np.array(angs)
    print(f'{meth} loose misses: distance-only {distf}, angle-only {angf}, both/either {both}; |mid offset| median {np.median(offs):.2f} p75 {np.percentile(offs,75):.2f}; angle median {np.median(angs):.2f} p75 {np.percentile(angs,75):.2f}')
