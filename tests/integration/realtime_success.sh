#!/usr/bin/env bash
# Realtime keeps the outcome (issue 6, "realtime mode runs a short scenario at 1x with the same
# success"): the paper scenario with its obstacle moved to 8 m along the track, so the object
# passes it at ~60 s with 90 s of records after it, run for 150 s in `realtime` (paced at 1x,
# nobody waited for) and in `inprocess` (= lockstep, bit for bit). Both must succeed; their l
# are printed side by side with the realtime jitter. Realtime is not bit-exact (which output an
# agent acts on depends on the wall clock), so only the outcome is compared, and l within 0.3 m.
# Usage: realtime_success.sh BUILD/bin SOURCE_DIR
set -euo pipefail
bin=$1
src=$2
# shellcheck source=mission_lib.sh
. "$src/tests/integration/mission_lib.sh"

scene=(--set "obstacles.0.center_m=[8,1.5,11.0]" --set run.duration_s=150)
run_mission lockstep_equivalent 120 "$src/deploy/scenarios/paper.yaml" --mode inprocess "${scene[@]}"
[ "$run_rc" -eq 0 ] || { show_log "$work/lockstep_equivalent.log"; fail "the inprocess run exited $run_rc"; }
reference_dir=$run_dir
run_mission realtime 240 "$src/deploy/scenarios/paper.yaml" --mode realtime "${scene[@]}"
[ "$run_rc" -eq 0 ] || { show_log "$work/realtime.log"; fail "the realtime run exited $run_rc"; }
realtime_dir=$run_dir

/usr/bin/python3 - "$reference_dir" "$realtime_dir" <<'PY'
import json, os, sys
ref = json.load(open(os.path.join(sys.argv[1], "metrics.json")))
rt = json.load(open(os.path.join(sys.argv[2], "metrics.json")))
jitter = json.load(open(os.path.join(sys.argv[2], "realtime_jitter.json")))
for name, m in (("inprocess", ref), ("realtime", rt)):
    print(f"{name:9s}: success {m['success']}, l = {m['l']} m, delta = {m['delta']} m, "
          f"real-time factor {m.get('real_time_factor')}, reasons {m['failure_reasons']}")
print(f"realtime control-period jitter: p50 {jitter['p50_ms']:.3f} ms, p99 {jitter['p99_ms']:.3f} ms, "
      f"max {jitter['max_ms']:.3f} ms over {jitter['count']} ticks")
assert ref["success"] is True, f"the inprocess run did not succeed: {ref['failure_reasons']}"
assert rt["success"] is True, f"the realtime run did not succeed: {rt['failure_reasons']}"
assert abs(rt["l"] - ref["l"]) < 0.3, f"l differs by {abs(rt['l'] - ref['l']):.3f} m between the modes"
print("ok: the same success in both modes")
PY
