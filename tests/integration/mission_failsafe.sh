#!/usr/bin/env bash
# The failsafes (issue 14, "What it must show"), two inprocess runs of paper.yaml:
# 1. v0 cut off from the ROSV (rosv -> v0, one way, from t = 10 s), hold after 1 missed cycle
#    (older than 10 s), abort after 3 (older than 20 s), 60 s: v0 enters hold at the first tick
#    its oldest information (G_d, world fix, peers; estimates.csv) is older than 10 s, abort at
#    the first older than 20 s (so within one tick of each threshold); the other three take each
#    stage from v0's announcement; the object stops, then rises.
# 2. The whole paper run with 30 % random loss and the first threshold at 8 missed cycles,
#    seed 1: no failsafe trips. The oldest information of the run is printed (measured: 41.8 s,
#    seven broadcasts in a row lost to v3; the threshold is 45 s).
# Usage: mission_failsafe.sh BUILD/bin SOURCE_DIR
set -euo pipefail
bin=$1
src=$2
# shellcheck source=mission_lib.sh
. "$src/tests/integration/mission_lib.sh"

run_mission cutoff 120 "$src/deploy/scenarios/paper.yaml" --mode inprocess --set run.duration_s=60 \
  --set failsafe.enabled=true --set failsafe.hold_after_missed_cycles=1 --set failsafe.abort_after_missed_cycles=3 \
  --set 'faults=[{kind: cut_link, at_s: 10, src: rosv, dst: v0, both_ways: false}]'
[ "$run_rc" -eq 0 ] || [ "$run_rc" -eq 1 ] || { show_log "$work/cutoff.log"; fail "the cut-off run exited $run_rc"; }

/usr/bin/python3 - "$run_dir" <<'EOF'
import csv, sys
run = sys.argv[1]
cycle_s, tick_s = 5.0, 0.02
hold_s, abort_s = 2 * cycle_s, 4 * cycle_s
rows = list(csv.DictReader(open(f"{run}/estimates.csv")))
events = [r for r in csv.DictReader(open(f"{run}/faults.csv")) if r["kind"].startswith("failsafe_")]
for e in events:
    print(f"  t {float(e['t']):7.2f} s  {e['subject']}: {e['kind']}  ({e['description']})")

def oldest(r):
    return max(float(r["gd_age"]), float(r["p_age"]), float(r["peer_age_max"]))

def first_k(vehicle, predicate):
    return next((int(r["k"]) for r in rows if r["vehicle"] == vehicle and predicate(r)), None)

def event_k(vehicle, kind):
    return next((int(e["k"]) for e in events if e["subject"] == vehicle and e["kind"] == kind), None)

failures = []
for kind, threshold in (("failsafe_hold", hold_s), ("failsafe_abort", abort_s)):
    crossed = first_k("v0", lambda r: oldest(r) > threshold)
    entered = event_k("v0", kind)
    stage = first_k("v0", lambda r: int(r["failsafe_stage"]) >= (1 if kind == "failsafe_hold" else 2))
    print(f"v0 {kind}: information older than {threshold:g} s at tick {crossed}, stage row at tick {entered}, "
          f"estimates.csv stage from tick {stage}")
    if crossed is None or entered is None or stage is None:
        failures.append(f"v0 {kind}: never (crossed {crossed}, event {entered}, stage {stage})")
    elif not (0 <= entered - crossed <= 1) or stage != entered:
        failures.append(f"v0 {kind}: tick {entered}, {entered - crossed} ticks after the threshold")
    for peer in ("v1", "v2", "v3"):
        k = event_k(peer, kind)
        announced = any(e["subject"] == peer and e["kind"] == kind and "peer v0 announced" in e["description"]
                        for e in events)
        if k is None or not announced or k < entered:
            failures.append(f"{peer} did not take {kind} from v0's announcement")
# The stages act: the object stops during hold, and rises in abort.
obj = {round(float(r["t"]), 2): (float(r["x"]), float(r["z"])) for r in csv.DictReader(open(f"{run}/truth.csv"))
       if r["body"] == "object"}
hold_t = event_k("v3", "failsafe_hold") * tick_s
abort_t = event_k("v0", "failsafe_abort") * tick_s
moved_m = obj[round(abort_t, 2)][0] - obj[round(hold_t + 5.0, 2)][0]
risen_m = obj[round(abort_t, 2)][1] - obj[60.0][1]
print(f"object: {moved_m:.3f} m along x over the last {abort_t - hold_t - 5.0:.1f} s of hold; "
      f"risen {risen_m:.2f} m in the {60.0 - abort_t:.1f} s of abort")
if moved_m > 0.3:
    failures.append(f"the object went on {moved_m:.3f} m in hold")
if risen_m < 1.5:
    failures.append(f"the object rose only {risen_m:.2f} m in abort")
if failures:
    sys.exit("FAIL: " + "; ".join(failures))
print("ok: v0 entered each stage within one tick of its threshold, the others followed, the swarm held then rose")
EOF

run_mission lossy 180 "$src/deploy/scenarios/paper.yaml" --mode inprocess --set comms.loss=0.3 \
  --set failsafe.enabled=true --set failsafe.hold_after_missed_cycles=8
[ "$run_rc" -eq 0 ] || [ "$run_rc" -eq 1 ] || { show_log "$work/lossy.log"; fail "the lossy run exited $run_rc"; }
/usr/bin/python3 - "$run_dir" <<'EOF'
import csv, sys
run = sys.argv[1]
rows = list(csv.DictReader(open(f"{run}/estimates.csv")))
assert rows and float(rows[-1]["t"]) >= 419.9, "the run did not reach its end"
worst = max(rows, key=lambda r: max(float(r["gd_age"]), float(r["p_age"]), float(r["peer_age_max"])))
age = max(float(worst["gd_age"]), float(worst["p_age"]), float(worst["peer_age_max"]))
print(f"oldest information over the run: {age:.2f} s ({worst['vehicle']} at t = {float(worst['t']):.2f} s); "
      f"the hold threshold is {9 * 5.0:g} s")
trips = [r for r in csv.DictReader(open(f"{run}/faults.csv")) if r["kind"].startswith("failsafe_")]
staged = [r for r in rows if r["failsafe_stage"] != "0"]
if trips or staged:
    sys.exit(f"FAIL: {len(trips)} failsafe events, {len(staged)} rows in a stage: {trips[:3]}")
print("ok: no failsafe tripped over the paper run at 30 % loss")
EOF
