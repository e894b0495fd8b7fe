#!/usr/bin/env bash
# LiDAR GP-init figures: KITTI (height above the road, endpoint vs KISS-ICP) and the simulator
# (odometry drift, height / roll / pitch vs ground_truth on holding windows) for every preset and seed.
# Drift is printed two ways: the endpoint over the whole run ("vs truth: ... % of the path, ... deg/m")
# and KITTI-style over every segment of 2, 4, 8 m ("vs truth, segments ...": count, mean translation
# error in % of the length, mean rotation error in deg/m per length, then all lengths together).
# Usage: tools/eval_lidar_gpinit.sh [SEEDS (default 5)] [FRAMES (default 200)]
#   BUILD_DIR (default build) must hold bin/galibr; OUT (default /tmp/galibr_eval_lidar) gets the data;
#   PRESETS (default: all five) limits the presets.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD_DIR="${BUILD_DIR:-$ROOT/build}"
GALIBR="$BUILD_DIR/bin/galibr"
SEEDS="${1:-5}"
FRAMES="${2:-200}"
OUT="${OUT:-/tmp/galibr_eval_lidar}"
mkdir -p "$OUT"
KITTI="$ROOT/../shared/data/kitti_raw_2011_09_26/2011_09_26/sfnd_sync"
REF="$ROOT/../shared/data/kitti_raw_2011_09_26/reference_poses_kiss_icp.txt"

if [ -d "$KITTI" ]; then
  echo "== KITTI raw 2011_09_26 (77 scans, HDL-64)"
  "$GALIBR" odometry "$KITTI" -o "$OUT/kitti_poses.txt" --reference "$REF" -q
  "$GALIBR" ground "$KITTI" --csv "$OUT/kitti_ground.csv" -q | grep -E "median|height|window"
  echo "   documented Velodyne height above the road: 1.73 m"
fi

for preset in ${PRESETS:-quadruped_forest quadruped_rough rover_yard car_rural car_urban}; do
  for seed in $(seq 1 "$SEEDS"); do
    d="$OUT/$preset-$seed"
    if [ ! -f "$d/truth.yaml" ]; then
      "$GALIBR" sim --preset "$preset" --seed "$seed" --out "$d" --frames "$FRAMES" --no-recording --threads 1 > /dev/null
    fi
    echo "== $preset seed $seed"
    "$GALIBR" odometry "$d/kitti" -o "$d/poses.txt" --truth "$d/truth.yaml" -q | grep -E "median|vs truth"
    "$GALIBR" ground "$d/kitti" --truth "$d/truth.yaml" --csv "$d/ground.csv" -q | grep -E "median ms|holding|vs truth"
  done
done
