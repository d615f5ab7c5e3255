#!/usr/bin/env bash
# `shoal sweep` end to end on real runs (issue 14, "What it must show"): a grid key that does not
# exist and a value out of range are refused with exit 2 before any run starts; a 2 × 2 × 2-seed
# sweep of the paper scenario (2 s runs, inprocess and lockstep) gives 8 rows with the right grid
# values and seeds, a summary of 4 grid points and its plot; the same command again runs nothing.
# Usage: sweep.sh BUILD/bin SOURCE_DIR
set -euo pipefail
bin=$1
src=$2
# shellcheck source=mission_lib.sh
. "$src/tests/integration/mission_lib.sh"
scenario=$src/deploy/scenarios/paper.yaml

# Refused before any run: exit 2, the key named, no sweep folder.
for grid in comms.no_such_key=1,2 comms.loss=0,2; do
  rc=0
  "$bin/shoal" sweep "$scenario" --grid "$grid" --sweeps-dir "$work/bad" >"$work/bad.log" 2>&1 || rc=$?
  [ "$rc" -eq 2 ] || { show_log "$work/bad.log"; fail "--grid $grid: exit $rc, expected 2"; }
  grep -q "${grid%%=*}" "$work/bad.log" || { show_log "$work/bad.log"; fail "--grid $grid: the key is not named"; }
  [ ! -e "$work/bad" ] || fail "--grid $grid: a sweep folder was created"
done
echo "ok: a missing key and a bad value are refused with exit 2 before any run"

for mode in inprocess lockstep; do
  sweep=("$bin/shoal" sweep "$scenario" --mode "$mode" --grid comms.loss=0,0.5 --grid comms.extra_latency_s=0,2
    --seeds 2 --duration 2 --jobs 2 --sweeps-dir "$work/sweeps" --id "$mode" --plot clearance.vehicle_vehicle_m)
  timeout -k 5 120 "${sweep[@]}" >"$work/$mode.log" 2>&1 || { show_log "$work/$mode.log"; fail "$mode sweep failed"; }
  dir=$work/sweeps/$mode
  /usr/bin/python3 - "$dir" "$mode" <<'PY'
import csv, sys
d, mode = sys.argv[1], sys.argv[2]
rows = list(csv.DictReader(open(d + "/results.csv")))
assert len(rows) == 8, f"{len(rows)} rows"
expected = [(l, x, s) for l in ("0", "0.5") for x in ("0", "2") for s in ("1", "2")]
got = [(r["comms.loss"], r["comms.extra_latency_s"], r["seed"]) for r in rows]
assert got == expected, got
for r in rows:
    # 2 s is too short to pass the obstacle: a finished run without a passage, with its metrics
    assert r["status"] == "no_passage", (r["run"], r["status"], r["reason"])
    assert float(r["clearance.vehicle_vehicle_m"]) > 0, r["run"]
    assert r["records.last_k"] == "100", r["records.last_k"]
summary = list(csv.DictReader(open(d + "/summary.csv")))
assert len(summary) == 4 and all(s["runs"] == "2" for s in summary), summary
print(f"ok: {mode}: 8 rows with their grid values and seeds, 4 grid points in summary.csv")
PY
  [ -s "$dir/plots/clearance.vehicle_vehicle_m.png" ] || fail "$mode: no plot"
done

# Again with the same --id: everything is done, nothing runs.
before=$(wc -l < "$work/sweeps/inprocess/runs.log")
"$bin/shoal" sweep "$scenario" --mode inprocess --grid comms.loss=0,0.5 --grid comms.extra_latency_s=0,2 \
  --seeds 2 --duration 2 --jobs 2 --sweeps-dir "$work/sweeps" --id inprocess --no-plots >"$work/again.log" 2>&1 ||
  { show_log "$work/again.log"; fail "the repeated sweep failed"; }
[ "$(wc -l < "$work/sweeps/inprocess/runs.log")" -eq "$before" ] || fail "the repeated sweep ran something again"
echo "ok: the same sweep again runs nothing"
