#!/usr/bin/env bash
# Does galibrd keep up at 1x? Replays a recording over loopback UDP at its original timing into
# galibrd (quadruped rig config, --camera frames:) and prints what reached the calibrator, the
# LiDAR front end's time per scan, dropped scans/frames and the daemon's peak RSS.
#   tools/hil_realtime.sh [RECORDING_DIR] [RATE]
# Without RECORDING_DIR a 120-scan quadruped_forest recording is simulated (seed 1) first.
# Run it on a quiet machine: it measures real-time behaviour, so other load changes the answer.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BIN="${BUILD_DIR:-$ROOT/build}/bin"
REC="${1:-}"
RATE="${2:-1}"
WORK="$(mktemp -d /tmp/galibr_hil_rt.XXXXXX)"
trap 'rm -rf "$WORK"' EXIT
if [ -z "$REC" ]; then
  echo "hil_realtime: simulating quadruped_forest seed 1, 120 scans into $WORK/sim" >&2
  "$BIN/galibr" sim --preset quadruped_forest --seed 1 --frames 120 --out "$WORK/sim" --no-kitti > "$WORK/sim.txt"
  REC="$WORK/sim/recording"
fi
[ -f "$REC/lidar.pcap" ] && [ -f "$REC/lidar.json" ] && [ -d "$REC/frames" ] || {
  echo "hil_realtime: $REC is not a recording (needs lidar.pcap, lidar.json, frames/)" >&2; exit 2; }
sed 's/mode: estimate/mode: none    /' "$ROOT/config/quadruped_os0_d435i.yaml" > "$WORK/rig.yaml"
PORT=$(python3 -c 'import socket; s=socket.socket(socket.AF_INET, socket.SOCK_DGRAM); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
"$BIN/galibrd" --config "$WORK/rig.yaml" --lidar "udp:127.0.0.1:$PORT" \
  --metadata "$REC/lidar.json" --camera "frames:$REC" --can "log:$WORK/can.log" --state-dir "$WORK/state" \
  --exit-when-done --end-when-idle 2 --exit-after-seconds 300 > "$WORK/galibrd.txt" 2>&1 &
DAEMON=$!
sleep 2
"$BIN/galibr" replay "$REC" --to "127.0.0.1:$PORT" --rate "$RATE" --quiet > "$WORK/replay.txt" 2>&1
wait "$DAEMON" || true
echo "replay ($RATE x): $(tail -1 "$WORK/replay.txt")"
grep -E 'calibration concluded|stopped in state|peak RSS' "$WORK/galibrd.txt" | sed 's/^/  /'
echo "load average: $(cut -d' ' -f1-3 /proc/loadavg)"
