#!/usr/bin/env bash
# Issue 3's side-by-side figure: our LiDAR odometry and front end against KISS-ICP on the same KITTI
# scans, on the same core, in interleaved rounds of one run (the machine is shared: compare ratios).
# KISS-ICP is built from its public source outside the project (nothing of it is copied in):
#   tools/compare_kiss_icp.sh BUILD_DIR KISS_ICP_SRC SOPHUS_PREFIX [ROUNDS]
#     KISS_ICP_SRC   a checkout of github.com/PRBonn/kiss-icp (the shared reference used commit 4bd9a10)
#     SOPHUS_PREFIX  an install prefix of github.com/strasdat/Sophus (header-only; e.g.
#                    cmake -S Sophus -B b -DCMAKE_INSTALL_PREFIX=P -DBUILD_SOPHUS_TESTS=OFF && cmake --install b)
#   Debian packages it needs besides ours: robin-map-dev, libtbb-dev (tools/dev.sh deps installs neither).
# Prints per round: KISS-ICP mean CPU per scan, our odometry and full front end (deskew + IESKF +
# TRAVEL + clusters + plane) mean CPU per scan from bench_lidar_frontend, and the ratios; then the
# medians over rounds. Also checks the KISS-ICP build against the shared reference trajectory.
set -euo pipefail
BUILD=${1:?BUILD_DIR}
KISS=${2:?KISS_ICP_SRC}
SOPHUS=${3:?SOPHUS_PREFIX}
ROUNDS=${4:-5}
HERE=$(cd "$(dirname "$0")" && pwd)
DATA=${GALIBR_SHARED_DATA:-$HERE/../../shared/data}
VELO="$DATA/kitti_raw_2011_09_26/2011_09_26/sfnd_sync/velodyne_points/data"
REF="$DATA/kitti_raw_2011_09_26/reference_poses_kiss_icp.txt"
[ -d "$VELO" ] || { echo "compare_kiss_icp: $VELO not found (set GALIBR_SHARED_DATA)" >&2; exit 1; }
[ -f "$KISS/cpp/kiss_icp/CMakeLists.txt" ] || { echo "compare_kiss_icp: $KISS is not a kiss-icp checkout" >&2; exit 1; }
BENCH="$BUILD/bin/bench_lidar_frontend"
[ -x "$BENCH" ] || { echo "compare_kiss_icp: $BENCH missing (build the project first)" >&2; exit 1; }
WORK=${WORK:-/tmp/galibr_kiss_compare}
mkdir -p "$WORK"
echo "building the KISS-ICP driver in $WORK ..." >&2
cmake -S "$HERE/compare" -B "$WORK/build" -DKISS_ICP_SRC="$(cd "$KISS" && pwd)" -DCMAKE_PREFIX_PATH="$SOPHUS" > "$WORK/configure.log" 2>&1 ||
  { tail -20 "$WORK/configure.log" >&2; exit 1; }
cmake --build "$WORK/build" -j2 --target kiss_icp_kitti > "$WORK/build.log" 2>&1 || { tail -20 "$WORK/build.log" >&2; exit 1; }
DRIVER="$WORK/build/kiss_icp_kitti"

# The build must reproduce the shared reference (77 scans) before its timing means anything.
"$DRIVER" "$VELO" 77 "$WORK/kiss_poses.txt" 1 > /dev/null
python3 - "$WORK/kiss_poses.txt" "$REF" <<'PY'
import sys
a = [list(map(float, l.split())) for l in open(sys.argv[1])]
b = [list(map(float, l.split())) for l in open(sys.argv[2])]
d = max(max(abs(x[i] - y[i]) for i in (3, 7, 11)) for x, y in zip(a, b))
print("KISS-ICP build vs the shared reference trajectory: %d poses, max position difference %.2e m" % (len(a), d))
if len(a) != len(b) or d > 1e-3:
    sys.exit("compare_kiss_icp: this KISS-ICP build does not reproduce the reference; timings would not be comparable")
PY

# Same 50 scans as bench_lidar_frontend's KITTI cases, same core, interleaved.
ROWS="$WORK/rows.txt"
: > "$ROWS"
for r in $(seq 1 "$ROUNDS"); do
  k=$(taskset -c 0 "$DRIVER" "$VELO" 50 "$WORK/kiss50.txt" 1 | sed -E 's/.*mean ([0-9.]+) ms.*/\1/')
  ours=$(taskset -c 0 "$BENCH" --benchmark_filter=Kitti --benchmark_format=json 2>/dev/null | python3 -c "
import json, sys
d = {b['name'].split('/')[0]: b['cpu_time'] for b in json.load(sys.stdin)['benchmarks']}
print(d['BM_OdometryKittiHdl64'], d['BM_FrontendKittiHdl64'])")
  set -- $ours
  echo "$k $1 $2" >> "$ROWS"
  python3 -c "import sys; k, o, f = map(float, sys.argv[1:4]); print('round %s: KISS-ICP %.2f ms, ours odometry %.2f ms (%.2fx), full front end %.2f ms (%.2fx)  [mean CPU per scan]' % (sys.argv[4], k, o, k / o, f, k / f))" "$k" "$1" "$2" "$r"
done
python3 - "$ROWS" <<'PY'
import sys, statistics as st
rows = [list(map(float, l.split())) for l in open(sys.argv[1])]
k = st.median(r[0] for r in rows); o = st.median(r[1] for r in rows); f = st.median(r[2] for r in rows)
ro = st.median(r[0] / r[1] for r in rows); rf = st.median(r[0] / r[2] for r in rows)
print("median over %d rounds: KISS-ICP %.2f ms, ours odometry %.2f ms, full front end %.2f ms per scan (CPU); "
      "KISS-ICP / ours: %.2fx odometry, %.2fx full front end" % (len(rows), k, o, f, ro, rf))
PY
