#!/usr/bin/env bash
# The paper scenario's outcome (issues 6, 11 and 28, "What it must show"): paper.yaml (guidance
# under the transport controller, the obstacle on the track) passes the obstacle to starboard
# without a contact of any kind, keeps the object ε from it (`safe`) and every arm link 0.3 m
# from it, comes back on the track and stays within 0.3 m of it for the last 60 s or more, and
# climbs less than 0.3 m; its cruise internal force stays under 2 N. no_avoidance.yaml (k_O = 0)
# ends with a contact, so the avoidance is real; paper_force.yaml and paper_literal.yaml (the
# paper's own reading) are run and reported beside it, whatever they do. All run whole in
# `inprocess`, which gives the same records as `lockstep` bit for bit (mission_determinism checks
# that on a shorter run); `deploy/shoal demo` runs the same scenario in lockstep. δ is printed,
# not bounded: bringing it down is the tuner's job. Seeds 2–5 and the benchmark scenes are
# deploy/studies/benchmark.py's (docs/scenario.md), not this test's. A near tie of the passing
# side (the sphere at the head-on band's edge) passes with the side agreed over the channel.
# Usage: mission_paper.sh BUILD/bin SOURCE_DIR
set -euo pipefail
bin=$1
src=$2
# shellcheck source=mission_lib.sh
. "$src/tests/integration/mission_lib.sh"

run_mission paper 240 "$src/deploy/scenarios/paper.yaml" --mode inprocess
[ "$run_rc" -eq 0 ] || { show_log "$work/paper.log"; fail "the paper run exited $run_rc"; }
paper_dir=$run_dir
run_mission no_avoidance 240 "$src/deploy/scenarios/no_avoidance.yaml" --mode inprocess
[ "$run_rc" -eq 0 ] || { show_log "$work/no_avoidance.log"; fail "the no_avoidance run exited $run_rc"; }
baseline_dir=$run_dir
run_mission paper_force 240 "$src/deploy/scenarios/paper_force.yaml" --mode inprocess
[ "$run_rc" -eq 0 ] || { show_log "$work/paper_force.log"; fail "the paper_force run exited $run_rc"; }
force_dir=$run_dir
run_mission paper_literal 240 "$src/deploy/scenarios/paper_literal.yaml" --mode inprocess --no-plots
[ "$run_rc" -eq 0 ] || { show_log "$work/paper_literal.log"; fail "the paper_literal run exited $run_rc"; }
literal_dir=$run_dir
# A near tie (issue 28, item 1): the sphere at the head-on band's edge, where v1's sonar noise
# (seed 1) latches port while v0 latches starboard; without the agreement this run touches the
# sphere (docs/scenario.md). v1 must hear v0 and turn to starboard, and the run pass.
run_mission near_tie 240 "$src/deploy/scenarios/paper.yaml" --mode inprocess --no-plots --seed 1 \
  --set 'obstacles.0.center_m=[40,0.8,11]'
[ "$run_rc" -eq 0 ] || { show_log "$work/near_tie.log"; fail "the near_tie run exited $run_rc"; }
tie_dir=$run_dir
grep -q "v1: t = [0-9.]* s: obstacle 0 sensed, passing it to port" "$work/near_tie.log" ||
  { show_log "$work/near_tie.log"; fail "near_tie: v1 did not latch port on its own: the tie is not there"; }
grep -q "v1: t = [0-9.]* s: obstacle 0: passing it to starboard as v0 announces" "$work/near_tie.log" ||
  { show_log "$work/near_tie.log"; fail "near_tie: v1 did not follow v0's announced side"; }

/usr/bin/python3 - "$paper_dir" "$baseline_dir" "$force_dir" "$literal_dir" "$tie_dir" <<'PY'
import json, os, sys
tie = json.load(open(os.path.join(sys.argv[5], "metrics.json")))
print(f"near_tie: success {tie['success']}, l = {tie['l_signed']:.3f} m, reasons {tie['failure_reasons'][:2]}")
assert tie["success"] is True and tie["safe_all"] is True, f"near_tie failed: {tie['failure_reasons']}"
paper = json.load(open(os.path.join(sys.argv[1], "metrics.json")))
baseline = json.load(open(os.path.join(sys.argv[2], "metrics.json")))
force = json.load(open(os.path.join(sys.argv[3], "metrics.json")))
literal = json.load(open(os.path.join(sys.argv[4], "metrics.json")))
print(f"paper: success {paper['success']}, l = {paper['l']:.3f} m, l_opt = {paper['l_opt']:.3f} m, "
      f"delta = {paper['delta']:.3f} m, object clearance {paper['clearance']['object_obstacle_m']:.3f} m, "
      f"reasons {paper['failure_reasons']}")
print(f"no_avoidance: success {baseline['success']}, contacts {baseline['contacts']['count']}, "
      f"reasons {baseline['failure_reasons']}")
print(f"paper: l_peak {paper['l_peak_m']:.3f} m, climb {paper['climb_m']:.3f} m, safe {paper['safe']}; "
      f"paper_force: l_peak {force['l_peak_m']:.3f} m, contacts {force['contacts']['count']}")
for name, m in (("paper_force", force), ("paper_literal", literal)):
    print(f"{name}: success {m['success']}, l = {m['l']} m, contacts {m['contacts']['count']}, "
          f"reasons {m['failure_reasons'][:2]}")
track, clear = paper["tracking"], paper["clearance"]
cross = paper["internal_force_n"]["cross_track"]
print(f"paper: back on track at {track['back_on_track_t_s']} s, max lateral after {track['max_lateral_after_back_m']} m; "
      f"arm–obstacle {clear['arm_obstacle_m']:.3f} m, arm–object {clear['arm_object_m']:.3f} m; "
      f"internal force across the track in cruise {cross['mean']:.2f} N mean, {cross['max']:.2f} N max")
assert paper["success"] is True, f"paper.yaml did not succeed: {paper['failure_reasons']}"
# docs/report.md: the report `shoal run` writes sees the swarm finished (issue 34, friction 5).
assert paper["records"]["finished"] is True, "the report shoal run wrote saw records.finished false"
assert paper["contacts"]["count"] == 0
assert paper["safe"] is True and paper["safe_all"] is True, "paper.yaml is not safe of every kind"
assert clear["arm_obstacle_m"] >= 0.3, f"an arm came within {clear['arm_obstacle_m']:.3f} m of the obstacle"
assert track["back_on_track"] is True, "paper.yaml did not come back on the track"
assert track["max_lateral_after_back_m"] <= 0.3, f"{track['max_lateral_after_back_m']:.3f} m off the track after coming back"
assert track["records_after_back_s"] >= 60.0, f"back on the track only {track['records_after_back_s']:.0f} s before the end"
assert paper["climb_m"] <= 0.3
assert cross["mean"] <= 2.0, f"the vehicles fight each other: {cross['mean']:.2f} N across the track in cruise"
assert paper["l_signed"] > 0, "the head-on obstacle was not passed to starboard (the convention)"
for name in ("report.md", "trajectories.png", "lateral_error.png", "localisation_error.png", "comms_timeline.png"):
    path = os.path.join(sys.argv[1], name)
    assert os.path.getsize(path) > 0, f"{name} missing or empty"
assert baseline["contacts"]["count"] > 0, "no_avoidance.yaml ended without a contact: the obstacle is not in the way"
assert baseline["success"] is False
print("ok")
PY
