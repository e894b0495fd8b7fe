#!/usr/bin/env bash
# End-to-end calibration on the simulator: every preset x seeds, `galibr sim` -> `galibr calibrate`
# (GP-init, then edge refinement; no initial guess) -> `galibr eval --json` against truth.yaml (the
# calibrator never reads it). Prints one row per run (status, reason, |error| per axis of the reported
# extrinsic and of GP-init, refinement time), then per preset and overall: converged count, median
# and worst |error| per axis over the converged runs, and the number of WRONG answers reported
# converged (error > 5 cm or > 1 deg on any axis; must be 0).
#   tools/eval_refine.sh [BUILD_DIR] [SEEDS] [FRAMES]       e.g. tools/eval_refine.sh build "1 2 3 4 5" 60
# PRESETS="car_urban car_rural" limits the presets; KEEP=1 keeps the work folder (printed).
set -euo pipefail
BUILD=${1:-build}
SEEDS=${2:-"1 2 3 4 5"}
FRAMES=${3:-0}
PRESETS=${PRESETS:-"quadruped_forest quadruped_rough car_rural car_urban"}
GALIBR="$BUILD/bin/galibr"
WORK=$(mktemp -d /tmp/eval_refine.XXXXXX)
if [ "${KEEP:-0}" = "1" ]; then echo "work folder: $WORK"; else trap 'rm -rf "$WORK"' EXIT; fi
ROWS="$WORK/rows.jsonl"
: > "$ROWS"
for p in $PRESETS; do
  for s in $SEEDS; do
    d="$WORK/${p}_$s"
    extra=()
    [ "$FRAMES" != "0" ] && extra=(--frames "$FRAMES")
    "$GALIBR" sim --preset "$p" --seed "$s" --out "$d" --no-recording "${extra[@]}" > "$d.sim.log" 2>&1 || { echo "sim failed: $p $s" >&2; continue; }
    t0=$(date +%s.%N)
    "$GALIBR" calibrate "$d/kitti" -o "$d/result.yaml" --progress-every 0 2> "$d.cal.log" || true
    t1=$(date +%s.%N)
    "$GALIBR" eval "$d/result.yaml" --truth "$d/truth.yaml" --json > "$d.eval.json" 2> "$d.eval.log" || true
    python3 - "$p" "$s" "$d" "$t0" "$t1" >> "$ROWS" <<'PY'
import json, sys, yaml
p, s, d, t0, t1 = sys.argv[1:6]
row = {"preset": p, "seed": int(s), "calibrate_s": float(t1) - float(t0)}
try:
    res = yaml.safe_load(open(d + "/result.yaml"))
    row["status"] = res.get("status", "?")
    row["reason"] = res.get("reason_name", "")
    row["refine_s"] = float(res.get("timings_s", {}).get("refine", -1)) if isinstance(res.get("timings_s"), dict) else -1
    ev = json.loads(open(d + ".eval.json").read().strip().splitlines()[-1])
    row["err"] = ev["translation_cm"] + ev["rotation_deg"]
    if ev.get("init"):
        row["init"] = ev["init"]["translation_cm"] + ev["init"]["rotation_deg"]
except Exception as e:
    row["error"] = str(e)
print(json.dumps(row))
PY
    tail -n1 "$ROWS"
  done
done
python3 - "$ROWS" <<'PY'
import json, sys, statistics as st
rows = [json.loads(l) for l in open(sys.argv[1])]
def wrong(e): return max(e[:3]) > 5.0 or max(e[3:]) > 1.0
f6 = lambda e: " ".join("%6.2f" % v for v in e) if e else "     -" * 6
print("\n%-17s %4s %-13s %-22s | %-41s | %-41s | %s" % ("preset", "seed", "status", "reason",
      "reported |err| x y z cm, r p y deg", "GP-init |err| x y z cm, r p y deg", "calib s"))
for r in rows:
    print("%-17s %4d %-13s %-22s | %s | %s | %5.1f" % (r["preset"], r["seed"], r.get("status", "?"), r.get("reason", r.get("error", ""))[:22],
          f6(r.get("err")), f6(r.get("init")), r.get("calibrate_s", -1)))
print("\nconverged runs: median / worst |error| per axis (x y z cm, roll pitch yaw deg)")
total_wrong = 0
for g in sorted(set(r["preset"] for r in rows)) + ["ALL"]:
    sel = [r for r in rows if g == "ALL" or r["preset"] == g]
    conv = [r for r in sel if r.get("status") == "converged" and "err" in r]
    bad = sum(1 for r in conv if wrong(r["err"]))
    if g != "ALL": total_wrong += bad
    med = [st.median([r["err"][a] for r in conv]) for a in range(6)] if conv else None
    worst = [max(r["err"][a] for r in conv) for a in range(6)] if conv else None
    print("  %-17s converged %2d/%-2d  wrong-converged %d  median %s  worst %s" % (g, len(conv), len(sel), bad, f6(med), f6(worst)))
print("wrong answers reported converged: %d" % total_wrong)
PY
