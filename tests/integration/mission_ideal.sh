#!/usr/bin/env bash
# ideal.yaml (issue 6, "What it must show"): with an ideal channel and noise-free sensors, the
# localisation error of every vehicle (its estimate vs truth, metrics.json) stays below 5 mm:
# one tick of motion plus weld drift. A 30 s inprocess run.
# Usage: mission_ideal.sh BUILD/bin SOURCE_DIR
set -euo pipefail
bin=$1
src=$2
# shellcheck source=mission_lib.sh
. "$src/tests/integration/mission_lib.sh"

run_mission ideal 120 "$src/deploy/scenarios/ideal.yaml" --mode inprocess --set run.duration_s=30
[ "$run_rc" -eq 0 ] || { show_log "$work/ideal.log"; fail "the ideal run exited $run_rc"; }

/usr/bin/python3 - "$run_dir" <<'EOF'
import json, sys
bound_m = 0.005
metrics = json.load(open(f"{sys.argv[1]}/metrics.json"))
per_vehicle = metrics["localisation"]["per_vehicle"]
assert sorted(per_vehicle) == ["v0", "v1", "v2", "v3"], f"localisation of {sorted(per_vehicle)}"
worst = 0.0
for name, loc in per_vehicle.items():
    print(f"{name}: localisation error RMS {loc['rms_m'] * 1e3:.3f} mm, max {loc['max_m'] * 1e3:.3f} mm "
          f"over {loc['samples']} ticks")
    worst = max(worst, loc["max_m"])
if worst >= bound_m:
    sys.exit(f"FAIL: localisation error max {worst * 1e3:.3f} mm >= {bound_m * 1e3:g} mm")
print(f"ok: localisation error max {worst * 1e3:.3f} mm < {bound_m * 1e3:g} mm")
EOF
