#!/usr/bin/env bash
# Issue 3's KITTI endpoint figure checks our LiDAR odometry against the shared KISS-ICP trajectory,
# which is not ground truth (the shared drive has no OXTS). This script asks the data itself which
# of the two is right where they differ, with two measurements that do not use the reference:
#   1. step lengths: ours, the reference's, and the camera's own monocular SfM (galibr vo's raw SfM
#      poses, scale-free: only the ratio LiDAR step / SfM step is compared, which is constant when
#      both trajectories have the same shape);
#   2. endpoint differences over segments (start at scan 0 or scan 4, end at 40 / 57 / 76).
# Usage: tools/kitti_reference_check.sh BUILD_DIR   (GALIBR_SHARED_DATA overrides ../shared/data)
set -euo pipefail
BUILD=${1:?BUILD_DIR}
HERE=$(cd "$(dirname "$0")" && pwd)
DATA=${GALIBR_SHARED_DATA:-$HERE/../../shared/data}
DRIVE="$DATA/kitti_raw_2011_09_26/2011_09_26/sfnd_sync"
REF="$DATA/kitti_raw_2011_09_26/reference_poses_kiss_icp.txt"
[ -d "$DRIVE" ] || { echo "kitti_reference_check: $DRIVE not found (set GALIBR_SHARED_DATA)" >&2; exit 1; }
[ -f "$REF" ] || { echo "kitti_reference_check: $REF not found" >&2; exit 1; }
GALIBR="$BUILD/bin/galibr"
[ -x "$GALIBR" ] || { echo "kitti_reference_check: $GALIBR missing (build the project first)" >&2; exit 1; }
WORK=$(mktemp -d /tmp/galibr_refcheck.XXXXXX)
trap 'rm -rf "$WORK"' EXIT
echo "LiDAR odometry ..." >&2
"$GALIBR" odometry "$DRIVE" -o "$WORK/lidar.txt" > /dev/null 2>&1
echo "camera SfM ..." >&2
"$GALIBR" vo "$DRIVE" -o "$WORK/vo.txt" > /dev/null 2>&1
python3 - "$WORK/lidar.txt" "$REF" "$WORK/vo.txt.sides.txt" <<'PY'
import math, sys

def poses(path):
    out = []
    for line in open(path):
        v = [float(x) for x in line.split()]
        out.append(([[v[0], v[1], v[2]], [v[4], v[5], v[6]], [v[8], v[9], v[10]]], [v[3], v[7], v[11]]))
    return out

ours, ref = poses(sys.argv[1]), poses(sys.argv[2])
n = min(len(ours), len(ref))
step = lambda P, i: math.dist(P[i][1], P[i + 1][1])

# The raw SfM poses (columns 3..14, scale-free) per camera keyframe; frame k is taken half a LiDAR
# rotation after scan k starts, so its SfM step k -> k+1 spans about the LiDAR step k -> k+1.
sfm = {}
for line in open(sys.argv[3]):
    f = line.split()
    v = [float(x) for x in f[3:15]]
    sfm[int(f[0])] = (v[3], v[7], v[11])
print("step lengths (m per scan; SfM in its own units, ratio = LiDAR step / SfM step)")
print("  k  ours    reference  SfM     ours/SfM  ref/SfM")
for k in range(0, 10):
    a, b = sfm.get(k), sfm.get(k + 1)
    s = math.dist(a, b) if a and b else float("nan")
    o, r = step(ours, k), step(ref, k)
    print(f" {k:2d}  {o:.4f}  {r:.4f}     " + (f"{s:.4f}  {o / s:.3f}     {r / s:.3f}" if s == s else "  (no SfM keyframe pair)"))
ratios = [step(ours, k) / math.dist(sfm[k], sfm[k + 1]) for k in range(4, 40) if k in sfm and k + 1 in sfm]
ratios.sort()
if ratios:
    print(f"ours/SfM over consecutive keyframes 4..40: median {ratios[len(ratios) // 2]:.3f}, "
          f"range {ratios[0]:.3f}..{ratios[-1]:.3f} ({len(ratios)} pairs)")

def rel(P, a, b):
    R, t = P[a]
    d = [P[b][1][i] - t[i] for i in range(3)]
    return [sum(R[j][i] * d[j] for j in range(3)) for i in range(3)]

print("endpoint difference over segments (in the start scan's frame), % of the reference's path")
for a, b in [(0, n - 1), (4, n - 1), (4, 40), (4, 57), (40, 57), (57, n - 1)]:
    if b <= a:
        continue
    do, dr = rel(ours, a, b), rel(ref, a, b)
    path = sum(step(ref, i) for i in range(a, b))
    e = math.dist(do, dr)
    print(f"  scans {a:2d}-{b:2d}: ours {math.hypot(*do):.3f} m, reference {math.hypot(*dr):.3f} m, "
          f"difference {e:.3f} m = {100 * e / path:.2f} % of {path:.3f} m")
PY
