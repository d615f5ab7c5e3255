#!/usr/bin/env bash
# ideal.yaml (issue 6, "What it must show"): with an ideal channel and noise-free sensors, the
# localisation error of every vehicle (its estimate vs truth) stays below 5 mm: one tick of
# motion plus weld drift. A 30 s inprocess run. Since issue 11 the swarm starts at once (guidance
# feeds G_d's velocity forward: a step from rest to 0.15 m/s at t = 0), and while it accelerates
# the dead reckoning integrates DVL samples held up to 0.2 s (5 Hz): measured, 10.7 mm at
# t = 1.8 s, under 4 mm from t = 3 s. The bound holds from t = 5 s; the start-up peak is printed.
# Usage: mission_ideal.sh BUILD/bin SOURCE_DIR
set -euo pipefail
bin=$1
src=$2
# shellcheck source=mission_lib.sh
. "$src/tests/integration/mission_lib.sh"

run_mission ideal 120 "$src/deploy/scenarios/ideal.yaml" --mode inprocess --set run.duration_s=30
[ "$run_rc" -eq 0 ] || { show_log "$work/ideal.log"; fail "the ideal run exited $run_rc"; }

/usr/bin/python3 - "$run_dir" <<'EOF'
import csv, json, math, sys
bound_m, settled_s = 0.005, 5.0
run = sys.argv[1]
metrics = json.load(open(f"{run}/metrics.json"))
per_vehicle = metrics["localisation"]["per_vehicle"]
assert sorted(per_vehicle) == ["v0", "v1", "v2", "v3"], f"localisation of {sorted(per_vehicle)}"
truth = {(r["k"], r["body"]): (float(r["x"]), float(r["y"]), float(r["z"]))
         for r in csv.DictReader(open(f"{run}/truth.csv"))}
settled, startup = {}, {}
for r in csv.DictReader(open(f"{run}/estimates.csv")):
    err = math.dist(truth[(r["k"], r["vehicle"])], (float(r["p_est_x"]), float(r["p_est_y"]), float(r["p_est_z"])))
    part = settled if float(r["t"]) >= settled_s else startup
    part[r["vehicle"]] = max(part.get(r["vehicle"], 0.0), err)
for name, loc in sorted(per_vehicle.items()):
    print(f"{name}: localisation error RMS {loc['rms_m'] * 1e3:.3f} mm over {loc['samples']} ticks; max "
          f"{startup[name] * 1e3:.3f} mm before t = {settled_s:g} s, {settled[name] * 1e3:.3f} mm after")
worst = max(settled.values())
if worst >= bound_m:
    sys.exit(f"FAIL: localisation error max {worst * 1e3:.3f} mm >= {bound_m * 1e3:g} mm after t = {settled_s:g} s")
print(f"ok: localisation error max {worst * 1e3:.3f} mm < {bound_m * 1e3:g} mm after t = {settled_s:g} s")
EOF
