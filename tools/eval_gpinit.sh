#!/usr/bin/env bash
# GP-init on the simulator: every preset x seeds, `galibr sim` -> `galibr calibrate --stage gp-init
# --vo` -> errors of T_camera_lidar_init against truth.yaml (paper metric: E = T_est * T_gt^-1, per
# axis cm / deg, camera axes) and the VO scale error (keyframe path length vs the true camera path
# over the same frames), split into its camera side (cam %: the scale rule fed with the true LiDAR
# steps; jit %: SfM per-step scale spread) and its LiDAR side (lidar %: odometry path vs truth; lchord %: odometry
# chord length vs truth over the scale rule's chords, CHORD_S s, default 1 = pipeline.scale_chord_s). Prints one row per run and the medians of |error| per preset and overall.
# The same errors in the LiDAR axes too (h = height along the LiDAR's z; for a tilted camera the
# camera-axis y mixes in the forward error).
#   tools/eval_gpinit.sh [BUILD_DIR] [SEEDS] [FRAMES]     e.g. tools/eval_gpinit.sh build-E "1 2 3 4 5" 0
set -euo pipefail
BUILD=${1:-build}
SEEDS=${2:-"1 2 3 4 5"}
FRAMES=${3:-0}
PRESETS=${PRESETS:-"quadruped_forest quadruped_rough car_rural car_urban"}
GALIBR="$BUILD/bin/galibr"
WORK=${WORK:-$(mktemp -d /tmp/eval_gpinit.XXXXXX)}   # WORK=DIR KEEP=1: keep the runs (KEEP_SIM=1: reuse sims)
# CAL_ARGS="--motion-chord 0": extra `galibr calibrate` options (A/B on the same simulations)
mkdir -p "$WORK"
[ -n "${KEEP:-}" ] || trap 'rm -rf "$WORK"' EXIT
ROWS="$WORK/rows.jsonl"
: > "$ROWS"
for p in $PRESETS; do
  for s in $SEEDS; do
    d="$WORK/${p}_$s"
    extra=()
    [ "$FRAMES" != "0" ] && extra=(--frames "$FRAMES")
    if [ -z "${KEEP_SIM:-}" ] || [ ! -f "$d/truth.yaml" ]; then
      "$GALIBR" sim --preset "$p" --seed "$s" --out "$d" "${extra[@]}" > "$d.sim.log" 2>&1 || { echo "sim failed: $p $s" >&2; continue; }
    fi
    "$GALIBR" calibrate "$d/kitti" --stage gp-init -o "$d/result.yaml" --vo "$d/vo.txt" --progress-every 0 ${CAL_ARGS:-} 2> "$d.cal.log" || true
    python3 - "$p" "$s" "$d" >> "$ROWS" <<'PY'
import json, math, sys, yaml, os
p, s, d = sys.argv[1], sys.argv[2], sys.argv[3]
def mat(m): return [[float(x) for x in r] for r in m]
def mul(a, b): return [[sum(a[i][k]*b[k][j] for k in range(4)) for j in range(4)] for i in range(4)]
def inv(T):
    R = [[T[j][i] for j in range(3)] for i in range(3)]
    t = [-sum(R[i][k]*T[k][3] for k in range(3)) for i in range(3)]
    return [R[0]+[t[0]], R[1]+[t[1]], R[2]+[t[2]], [0,0,0,1]]
row = {"preset": p, "seed": int(s)}
try:
    res = yaml.safe_load(open(os.path.join(d, "result.yaml")))
    tru = yaml.safe_load(open(os.path.join(d, "truth.yaml")))
    row["status"] = res.get("status"); row["reason"] = res.get("reason_name", "")
    if "T_camera_lidar_init" in res:
        E = mul(mat(res["T_camera_lidar_init"]), inv(mat(tru["T_camera_lidar"])))
        row["x_cm"], row["y_cm"], row["z_cm"] = (100*E[i][3] for i in range(3))
        row["roll_deg"] = math.degrees(math.atan2(E[2][1], E[2][2]))
        row["pitch_deg"] = math.degrees(math.asin(max(-1, min(1, -E[2][0]))))
        row["yaw_deg"] = math.degrees(math.atan2(E[1][0], E[0][0]))
        # The same error in the LiDAR's axes (x forward, y left, z up): h = height along the LiDAR's
        # up axis, the quantity the ground planes observe. The camera-axis y above is the height only
        # for a level camera: a camera tilted by a carries sin(a) x the forward error (the zero prior
        # when nothing observes it) into its y.
        G = mat(tru["T_camera_lidar"])
        Rg = [r[:3] for r in G[:3]]
        tl = [sum(Rg[k][i]*E[k][3] for k in range(3)) for i in range(3)]
        row["fwd_cm"], row["lat_cm"], row["h_cm"] = (100*v for v in tl)
        El = [[sum(Rg[a][i]*E[a][b]*Rg[b][j] for a in range(3) for b in range(3)) for j in range(3)] for i in range(3)]
        row["lroll_deg"] = math.degrees(math.atan2(El[2][1], El[2][2]))
        row["lpitch_deg"] = math.degrees(math.asin(max(-1, min(1, -El[2][0]))))
        row["lyaw_deg"] = math.degrees(math.atan2(El[1][0], El[0][0]))
        sig = res.get("sigma", {})
        row["sigma_x_cm"], row["sigma_y_cm"], row["sigma_z_cm"] = (100*float(sig.get(k, -1)) for k in ("x_m", "y_m", "z_m"))
        row["src"] = ",".join(str(res.get("translation_source", {}).get(k, "?")) for k in ("x", "y", "z"))
    # VO scale: keyframe path vs the true camera path over the same frames.
    vo = [list(map(float, l.split())) for l in open(os.path.join(d, "vo.txt")) if l.strip()]
    st = [l.split() for l in open(os.path.join(d, "vo.txt.stamps.txt")) if l.strip()]
    cam = tru.get("camera_poses")
    if cam and vo:
        gt = [list(map(float, l.split())) for l in open(os.path.join(d, cam)) if l.strip()]
        est = tr = 0.0
        for k in range(1, len(vo)):
            if st[k][2] != st[k-1][2] or st[k][3] != "1": continue
            i, j = int(st[k-1][0]), int(st[k][0])
            if j >= len(gt): continue
            est += math.dist([vo[k-1][3], vo[k-1][7], vo[k-1][11]], [vo[k][3], vo[k][7], vo[k][11]])
            tr += math.dist([gt[i][3], gt[i][7], gt[i][11]], [gt[j][3], gt[j][7], gt[j][11]])
        if tr > 0: row["vo_scale_err_pct"] = 100*(est/tr - 1)
        # Which side is wrong: PATH.sides.txt has the raw SfM pose (segment frame and scale) and the
        # LiDAR odometry pose per keyframe. Over the same keyframe intervals:
        #   lidar_err_pct: LiDAR odometry path vs the true LiDAR path (LiDAR side);
        #   cam_err_pct:   the VO scale error the calibrator's own rule (median LiDAR / SfM ratio over
        #                  keyframe chords >= CHORD_S s per segment, pipeline.scale_chord_s; 0 = per
        #                  step) would give with the *true* LiDAR poses (camera side: SfM);
        #   lidar_chord_pct: the odometry's chord length vs the true LiDAR chord over the same chords
        #                  (what the scale rule takes from the LiDAR side);
        #   sfm_jitter_pct: robust spread of the per-step scale true camera step / SfM step within a
        #                  segment (SfM step noise and scale drift).
        lp = tru.get("lidar_poses")
        sp = os.path.join(d, "vo.txt.sides.txt")
        chord_ns = int(float(os.environ.get("CHORD_S", "1.0")) * 1e9)
        if lp and os.path.exists(sp):
            gl = [list(map(float, l.split())) for l in open(os.path.join(d, lp)) if l.strip()]
            sd = [l.split() for l in open(sp) if l.strip()]
            tpos = lambda P: [P[3], P[7], P[11]]
            med = lambda xs: sorted(xs)[len(xs)//2]
            segs = {}  # segment -> keyframes (stamp, sfm pos, odometry pos, true camera pos, true LiDAR pos)
            for k in range(len(sd)):
                b = sd[k]
                i = int(b[0])
                if float(b[2]) <= 0 or i >= len(gt) or i >= len(gl): continue
                segs.setdefault(b[1], []).append((int(st[k][1]), [float(b[3+3]), float(b[3+7]), float(b[3+11])],
                                                  [float(b[15+3]), float(b[15+7]), float(b[15+11])], tpos(gt[i]), tpos(gl[i])))
            L = TL = C = TC = 0.0
            jit = []
            CL = TCL = 0.0
            for v in segs.values():
                if len(v) < 3: continue
                steps = [(math.dist(v[k-1][1], v[k][1]), math.dist(v[k-1][2], v[k][2]), math.dist(v[k-1][3], v[k][3]), math.dist(v[k-1][4], v[k][4])) for k in range(1, len(v))]
                chords = []
                for k in range(len(v) - 1):
                    j = k + 1
                    while v[j][0] - v[k][0] < chord_ns and j + 1 < len(v): j += 1
                    if v[j][0] - v[k][0] < chord_ns and k > 0: continue
                    chords.append((math.dist(v[k][1], v[j][1]), math.dist(v[k][2], v[j][2]), math.dist(v[k][4], v[j][4])))
                rat = [c[2]/c[0] for c in chords if c[0] > 0 and c[2] >= 0.05]
                if not rat: continue
                s_true_lidar = med(rat)
                C += sum(s_true_lidar*x[0] for x in steps); TC += sum(x[2] for x in steps)
                L += sum(x[1] for x in steps); TL += sum(x[3] for x in steps)
                CL += sum(c[1] for c in chords); TCL += sum(c[2] for c in chords)
                r = [x[2]/x[0] for x in steps if x[2] > 0 and x[0] > 0]
                if len(r) >= 3:
                    m = med(r); jit += [abs(q/m - 1) for q in r]
            if TL > 0: row["lidar_err_pct"] = 100*(L/TL - 1)
            if TCL > 0: row["lidar_chord_pct"] = 100*(CL/TCL - 1)
            if TC > 0: row["cam_err_pct"] = 100*(C/TC - 1)
            if jit: row["sfm_jitter_pct"] = 100*1.4826*sorted(jit)[len(jit)//2]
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
keys = ["x_cm", "y_cm", "z_cm", "roll_deg", "pitch_deg", "yaw_deg", "fwd_cm", "lat_cm", "h_cm", "lroll_deg", "lpitch_deg", "lyaw_deg", "vo_scale_err_pct", "cam_err_pct", "lidar_err_pct", "lidar_chord_pct", "sfm_jitter_pct"]
print("\ncamera axes: x lateral, y down, z forward; LiDAR axes: fwd/lat = LiDAR x/y, h = height (LiDAR z), l-roll/pitch/yaw about LiDAR x/y/z")
print("%-17s %4s %-13s %7s %7s %7s %6s %6s %6s %7s %7s %7s %6s %6s %6s %7s %7s %7s %7s %7s  %s" % ("preset", "seed", "status", "x cm", "y cm", "z cm", "roll", "pitch", "yaw", "fwd cm", "lat cm", "h cm", "lroll", "lpitch", "lyaw", "vo %", "cam %", "lidar %", "lchord%", "jit %", "sources x,y,z / reason"))
for r in rows:
    f = lambda k: ("%7.2f" % r[k]) if k in r else "     - "
    g = lambda k: ("%6.2f" % r[k]) if k in r else "    - "
    print("%-17s %4d %-13s %s %s %s %s %s %s %s %s %s %s %s %s %s %s %s %s %s  %s" % (r["preset"], r["seed"], r.get("status", "?"), f("x_cm"), f("y_cm"), f("z_cm"), g("roll_deg"), g("pitch_deg"), g("yaw_deg"), f("fwd_cm"), f("lat_cm"), f("h_cm"), g("lroll_deg"), g("lpitch_deg"), g("lyaw_deg"), f("vo_scale_err_pct"), f("cam_err_pct"), f("lidar_err_pct"), f("lidar_chord_pct"), f("sfm_jitter_pct"), r.get("src", r.get("error", "")) + " " + r.get("reason", "")))
print("\nmedian |error|:")
groups = sorted(set(r["preset"] for r in rows)) + ["ALL"]
for g in groups:
    sel = [r for r in rows if g == "ALL" or r["preset"] == g]
    out = []
    for k in keys:
        v = [abs(r[k]) for r in sel if k in r]
        out.append(("%s %.2f" % (k, st.median(v))) if v else "%s -" % k)
    n_init = sum(1 for r in sel if "x_cm" in r)
    print("  %-17s init %d/%d  %s" % (g, n_init, len(sel), "  ".join(out)))
PY
