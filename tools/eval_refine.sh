#!/usr/bin/env bash
# End-to-end calibration on the simulator: every preset x seeds, `galibr sim` -> `galibr calibrate`
# (GP-init, then edge refinement; no initial guess) -> `galibr eval --json` against truth.yaml (the
# calibrator never reads it). Prints one row per run (status, reason, |error| per axis of the reported
# extrinsic and of GP-init, refinement time), then per preset and overall: converged count, median
# and worst |error| per axis over the converged runs, and the number of WRONG answers reported
# converged (error > 5 cm or > 1 deg on any axis; must be 0).
#   tools/eval_refine.sh [BUILD_DIR] [SEEDS] [FRAMES]       e.g. tools/eval_refine.sh build "1 2 3 4 5" 60
# PRESETS="car_urban car_rural" limits the presets; KEEP=1 keeps the work folder (printed).
# REUSE=<folder> calibrates the simulations already in <folder>/<preset>_<seed>[_<degrade>] (made by an
# earlier KEEP=1 run or by `galibr sim`) instead of simulating; CAMERA_FRAMES=N passes --max-frames N
# to `galibr calibrate` (e.g. one 200-scan simulation calibrated on its first 60 / 120 / 200 scans);
# CALIBRATE_FLAGS="--basin-search" adds flags to `galibr calibrate` (also --estimate-time-offset,
# --time-offset-sigma S, --refine-keyframes N, --refine-accumulate S). Each row with a subset check
# prints the halves' combined model sigma and (a - b) / that sigma per axis, and the refined extrinsic's
# signed error (camera axes, against truth.yaml); the summary gives its median and mean per axis over
# all runs (the bias per axis, whether or not the runs converged).
# DEGRADE="none drop blur bump noise" runs each preset x seed once per listed degradation (`galibr
# sim` options, core/sim/degradation.hpp; default "none"):
#   drop  - 20 % of the camera frames dropped at random      (--drop-rate 0.2)
#   blur  - motion blur, 10 ms exposure                      (--blur-exposure 0.01)
#   bump  - the camera is bumped half-way through: 1.5 deg about its x, 1 deg about its z, 6 cm
#           along its x (--bump-time T/2 ...); a converged answer counts as wrong only when it is
#           wrong against both the extrinsic before and the one after the bump
#   noise - image noise sigma 6 grey levels and a per-frame gain in [0.7, 1.3]
#   offset - every image exposed 8 ms after its stamp (--time-offset 0.008); the row prints the
#           refinement's time-offset estimate and sigma
#   tilt  - not a degradation but another mount: the LiDAR mounted 8 deg nose-down and 3 deg rolled on
#           the body, the camera where it was (--lidar-pitch 8 --lidar-roll 3)
#   mount - another mount: the camera 30 cm further left and 20 cm lower than the preset puts it
#           (--camera-offset 0 0.3 -0.2)
set -euo pipefail
BUILD=${1:-build}
SEEDS=${2:-"1 2 3 4 5"}
FRAMES=${3:-0}
PRESETS=${PRESETS:-"quadruped_forest quadruped_rough car_rural car_urban"}
DEGRADE=${DEGRADE:-none}
GALIBR="$BUILD/bin/galibr"
WORK=$(mktemp -d /tmp/eval_refine.XXXXXX)
if [ "${KEEP:-0}" = "1" ]; then echo "work folder: $WORK"; else trap 'rm -rf "$WORK"' EXIT; fi
ROWS="$WORK/rows.jsonl"
: > "$ROWS"
degrade_flags() {  # $1 = degradation name, $2 = scans of the run
  case "$1" in
    none) ;;
    drop) echo --drop-rate 0.2 ;;
    blur) echo --blur-exposure 0.01 ;;
    bump) echo --bump-time "$(python3 -c "print($2 * 0.05)")" --bump-rotation 1.5 0 1.0 --bump-translation 0.06 0 0 ;;
    noise) echo --image-noise 6 --gain-jitter 0.3 ;;
    offset) echo --time-offset 0.008 ;;
    tilt) echo --lidar-pitch 8 --lidar-roll 3 ;;
    mount) echo --camera-offset 0 0.3 -0.2 ;;
    *) echo "eval_refine.sh: unknown degradation '$1' (none drop blur bump noise offset tilt mount)" >&2; exit 2 ;;
  esac
}
default_frames() { case "$1" in quadruped_*) echo 120 ;; car_rural) echo 100 ;; *) echo 150 ;; esac; }
for p in $PRESETS; do
  for s in $SEEDS; do
   for g in $DEGRADE; do
    d="$WORK/${p}_${s}_$g"
    if [ -n "${REUSE:-}" ]; then
      src="$REUSE/${p}_${s}_$g"; [ -d "$src" ] || src="$REUSE/${p}_${s}"
      [ -d "$src/kitti" ] || { echo "no simulation in $src" >&2; continue; }
      mkdir -p "$d"
      for f in "$src"/*; do [ "$(basename "$f")" = result.yaml ] || ln -sfn "$(realpath "$f")" "$d/$(basename "$f")"; done
    fi
    extra=()
    n=$FRAMES
    [ "$FRAMES" != "0" ] && extra=(--frames "$FRAMES")
    [ "$FRAMES" = "0" ] && n=$(default_frames "$p")
    # shellcheck disable=SC2207
    flags=($(degrade_flags "$g" "$n"))
    if [ -z "${REUSE:-}" ]; then
      "$GALIBR" sim --preset "$p" --seed "$s" --out "$d" --no-recording "${extra[@]}" "${flags[@]}" > "$d.sim.log" 2>&1 || { echo "sim failed: $p $s $g" >&2; continue; }
    fi
    cal_extra=()
    [ -n "${CAMERA_FRAMES:-}" ] && cal_extra=(--max-frames "$CAMERA_FRAMES")
    # shellcheck disable=SC2206
    [ -n "${CALIBRATE_FLAGS:-}" ] && cal_extra+=($CALIBRATE_FLAGS)
    t0=$(date +%s.%N)
    "$GALIBR" calibrate "$d/kitti" -o "$d/result.yaml" --progress-every 0 "${cal_extra[@]}" 2> "$d.cal.log" || true
    t1=$(date +%s.%N)
    "$GALIBR" eval "$d/result.yaml" --truth "$d/truth.yaml" --json > "$d.eval.json" 2> "$d.eval.log" || true
    if [ -f "$d/truth_after_bump.yaml" ]; then
      "$GALIBR" eval "$d/result.yaml" --truth "$d/truth_after_bump.yaml" --json > "$d.eval_after.json" 2>> "$d.eval.log" || true
    fi
    python3 - "$p" "$s" "$d" "$t0" "$t1" "$g" >> "$ROWS" <<'PY'
import json, os, sys, yaml
p, s, d, t0, t1, g = sys.argv[1:7]
row = {"preset": p, "seed": int(s), "degrade": g, "calibrate_s": float(t1) - float(t0)}
try:
    res = yaml.safe_load(open(d + "/result.yaml"))
    row["status"] = res.get("status", "?")
    row["reason"] = res.get("reason_name", "")
    row["refine_s"] = float(res.get("timings_s", {}).get("refine", -1)) if isinstance(res.get("timings_s"), dict) else -1
    ev = json.loads(open(d + ".eval.json").read().strip().splitlines()[-1])
    row["err"] = ev["translation_cm"] + ev["rotation_deg"]
    if ev.get("init"):
        row["init"] = ev["init"]["translation_cm"] + ev["init"]["rotation_deg"]
    q = res.get("quality", {}) or {}
    if "refine_T_00" in q:  # the refined extrinsic, confirmed or not: its error against the truth
        import math
        def truth_T(path):
            return [[float(v) for v in row_] for row_ in yaml.safe_load(open(path))["T_camera_lidar"]]
        def err_of(T, G):  # camera axes, E = T * G^-1, like `galibr eval` (plain lists: no numpy here)
            Rg = [[G[j][i] for j in range(3)] for i in range(3)]  # G^-1 = [R^T, -R^T t]
            tg = [-sum(Rg[i][j] * G[j][3] for j in range(3)) for i in range(3)]
            R = [[sum(T[i][k] * Rg[k][j] for k in range(3)) for j in range(3)] for i in range(3)]
            t = [sum(T[i][k] * tg[k] for k in range(3)) + T[i][3] for i in range(3)]
            roll = math.degrees(math.atan2(R[2][1], R[2][2]))
            pitch = math.degrees(-math.asin(max(-1.0, min(1.0, R[2][0]))))
            yaw = math.degrees(math.atan2(R[1][0], R[0][0]))
            return [abs(v) for v in [100 * t[0], 100 * t[1], 100 * t[2], roll, pitch, yaw]]
        def err_of_signed(T, G):  # the same, signed
            Rg = [[G[j][i] for j in range(3)] for i in range(3)]
            tg = [-sum(Rg[i][j] * G[j][3] for j in range(3)) for i in range(3)]
            R = [[sum(T[i][k] * Rg[k][j] for k in range(3)) for j in range(3)] for i in range(3)]
            t = [sum(T[i][k] * tg[k] for k in range(3)) + T[i][3] for i in range(3)]
            return [100 * t[0], 100 * t[1], 100 * t[2], math.degrees(math.atan2(R[2][1], R[2][2])),
                    math.degrees(-math.asin(max(-1.0, min(1.0, R[2][0])))), math.degrees(math.atan2(R[1][0], R[0][0]))]
        T = [[float(q["refine_T_%d%d" % (r_, c_)]) for c_ in range(4)] for r_ in range(3)]
        truths = [d + "/truth.yaml"] + ([d + "/truth_after_bump.yaml"] if os.path.exists(d + "/truth_after_bump.yaml") else [])
        row["refined"] = min((err_of(T, truth_T(t)) for t in truths), key=lambda e: max(max(e[:3]) / 5.0, max(e[3:])))
        row["refined_signed"] = err_of_signed(T, truth_T(truths[0]))  # against the first truth (bias per axis)
        for h in ("a", "b"):  # the two halves of the subset check, against the same truth
            if "refine_half_%s_T_00" % h in q:
                Th = [[float(q["refine_half_%s_T_%d%d" % (h, r_, c_)]) for c_ in range(4)] for r_ in range(3)]
                row["half_" + h] = min((err_of(Th, truth_T(t)) for t in truths), key=lambda e: max(max(e[:3]) / 5.0, max(e[3:])))
        if "refine_half_a_sigma_0" in q and "half_a" in row and "half_b" in row:
            # Each half's own model sigma and the signed per-axis difference of the halves over their
            # combined sigma (noise: |d| ~ 1; a bias that differs between the halves: |d| >> 1).
            unit = lambda i: 100.0 if i < 3 else math.degrees(1.0)
            sa = [unit(i) * float(q["refine_half_a_sigma_%d" % i]) for i in range(6)]
            sb = [unit(i) * float(q["refine_half_b_sigma_%d" % i]) for i in range(6)]
            Ta = [[float(q["refine_half_a_T_%d%d" % (r_, c_)]) for c_ in range(4)] for r_ in range(3)]
            Tb = [[float(q["refine_half_b_T_%d%d" % (r_, c_)]) for c_ in range(4)] for r_ in range(3)]
            G = truth_T(d + "/truth.yaml")
            ea, eb = err_of_signed(Ta, G), err_of_signed(Tb, G)  # a - b hardly depends on G
            row["halves_sigma"] = [math.hypot(sa[i], sb[i]) for i in range(6)]
            row["halves_d_over_sigma"] = [(ea[i] - eb[i]) / row["halves_sigma"][i] if row["halves_sigma"][i] > 0 else -1 for i in range(6)]
        row["keyframes"] = int(q.get("refine_keyframes", -1))
        row["inliers"] = int(q.get("refine_inliers", -1))
        if "refine_time_offset_ms" in q:
            row["dt_ms"] = [float(q["refine_time_offset_ms"]), float(q.get("refine_time_offset_sigma_ms", -1))]
        row["halves_cm_deg"] = [100 * float(q.get("refine_subset_translation_m", -0.01)), float(q.get("refine_subset_rotation_deg", -1))]
        if "gpinit_sigma_0" in q:  # GP-init's own sigma (camera axes like the errors)
            row["init_sigma_cm_deg"] = [100 * float(q["gpinit_sigma_%d" % i]) for i in range(3)] + \
                                       [math.degrees(float(q["gpinit_sigma_%d" % i])) for i in range(3, 6)]
        row["sigma_cm_deg"] = [100 * float(q.get("refine_sigma_%d" % i, -0.01)) for i in range(3)] + \
                              [math.degrees(float(q.get("refine_sigma_%d" % i, -1))) for i in range(3, 6)]
    if os.path.exists(d + ".eval_after.json"):  # bumped: score against the nearer of the two truths
        ea = json.loads(open(d + ".eval_after.json").read().strip().splitlines()[-1])
        after = ea["translation_cm"] + ea["rotation_deg"]
        score = lambda e: max(max(e[:3]) / 5.0, max(e[3:]) / 1.0)
        row["truth"] = "after" if score(after) < score(row["err"]) else "before"
        if row["truth"] == "after":
            row["err"] = after
            if ea.get("init"):
                row["init"] = ea["init"]["translation_cm"] + ea["init"]["rotation_deg"]
except Exception as e:
    row["error"] = str(e)
print(json.dumps(row))
PY
    tail -n1 "$ROWS"
   done
  done
done
python3 - "$ROWS" <<'PY'
import json, math, sys, statistics as st
rows = [json.loads(l) for l in open(sys.argv[1])]
def wrong(e): return max(e[:3]) > 5.0 or max(e[3:]) > 1.0
f6 = lambda e: " ".join("%6.2f" % v for v in e) if e else "     -" * 6
print("\n%-17s %4s %-6s %-13s %-22s | %-41s | %-41s | %s" % ("preset", "seed", "degr.", "status", "reason",
      "reported |err| x y z cm, r p y deg", "GP-init |err| x y z cm, r p y deg", "calib s"))
for r in rows:
    print("%-17s %4d %-6s %-13s %-22s | %s | %s | %5.1f" % (r["preset"], r["seed"], r.get("degrade", "none"), r.get("status", "?"),
          r.get("reason", r.get("error", ""))[:22], f6(r.get("err")), f6(r.get("init")), r.get("calibrate_s", -1)))
    if "refined" in r:
        if "refined_signed" in r:
            print("%-17s %4s %-6s %-36s | %s |" % ("", "", "", "  refined, signed", " ".join("%+6.2f" % v for v in r["refined_signed"])))
        print("%-17s %4s %-6s %-36s | %s | sigma %s | halves %.1f cm %.2f deg | dt %s ms" % ("", "", "", "  refined (confirmed or not)",
              f6(r["refined"]), f6(r["sigma_cm_deg"]), r["halves_cm_deg"][0], r["halves_cm_deg"][1],
              "%.2f +- %.2f" % tuple(r["dt_ms"]) if "dt_ms" in r else "-"))
        for h in ("a", "b"):
            if "half_" + h in r:
                print("%-17s %4s %-6s %-36s | %s | keyframes %d inliers %d" % ("", "", "", "  half " + h, f6(r["half_" + h]),
                      r.get("keyframes", -1), r.get("inliers", -1)))
        if "halves_d_over_sigma" in r:
            print("%-17s %4s %-6s %-36s | %s | (a - b) / combined sigma: %s" % ("", "", "", "  halves' combined model sigma",
                  f6(r["halves_sigma"]), " ".join("%+.1f" % v for v in r["halves_d_over_sigma"])))
signed = [r["refined_signed"] for r in rows if "refined_signed" in r]
if signed:  # the bias per axis: the refined extrinsic's signed error, confirmed or not
    print("\nrefined (confirmed or not), signed error per axis over %d runs (x y z cm, roll pitch yaw deg):" % len(signed))
    print("  median %s\n  mean   %s" % (" ".join("%+6.2f" % st.median([e[a] for e in signed]) for a in range(6)),
                                      " ".join("%+6.2f" % st.mean([e[a] for e in signed]) for a in range(6))))
ratios = [[r["init"][a] / r["init_sigma_cm_deg"][a] for a in range(6)] for r in rows
          if r.get("init") and min(r.get("init_sigma_cm_deg", [0])) > 0]
if ratios:  # is GP-init's sigma honest? |error| / sigma ~ |N(0,1)|: median 0.67, beyond 3 in 0.3 %
    q90 = lambda v: sorted(v)[min(len(v) - 1, max(0, math.ceil(0.9 * len(v)) - 1))]  # nearest rank
    print("\nGP-init |error| / its sigma per axis over %d runs (x y z, roll pitch yaw; honest: median ~0.67):" % len(ratios))
    print("  median %s\n  90 %%   %s\n  > 3    %s" % (
        " ".join("%6.2f" % st.median([e[a] for e in ratios]) for a in range(6)),
        " ".join("%6.2f" % q90([e[a] for e in ratios]) for a in range(6)),
        " ".join("%6d" % sum(1 for e in ratios if e[a] > 3) for a in range(6))))
print("\nconverged runs: median / worst |error| per axis (x y z cm, roll pitch yaw deg)")
total_wrong = 0
groups = sorted(set(r["preset"] for r in rows))
degrades = sorted(set(r.get("degrade", "none") for r in rows))
if len(degrades) > 1: groups += ["degrade=" + x for x in degrades]
for g in groups + ["ALL"]:
    sel = [r for r in rows if g == "ALL" or r["preset"] == g or g == "degrade=" + r.get("degrade", "none")]
    conv = [r for r in sel if r.get("status") == "converged" and "err" in r]
    bad = sum(1 for r in conv if wrong(r["err"]))
    if g != "ALL" and not g.startswith("degrade="): total_wrong += bad
    med = [st.median([r["err"][a] for r in conv]) for a in range(6)] if conv else None
    worst = [max(r["err"][a] for r in conv) for a in range(6)] if conv else None
    print("  %-17s converged %2d/%-2d  wrong-converged %d  median %s  worst %s" % (g, len(conv), len(sel), bad, f6(med), f6(worst)))
print("wrong answers reported converged: %d" % total_wrong)
PY
