#!/usr/bin/env bash
# Process faults (issue 14): `shoal run` sends them to its own children. A 20 s realtime run of
# paper.yaml with SIGKILL to v2 at 5 s, SIGSTOP to the ROSV at 3 s for 4 s and to v1 at 8 s for
# 5 s: every signal is a launcher_faults.csv row, v2 leaves the live set (agent_exit), the
# stopped agents' last outputs are applied again for about their stop (stale_outputs rows,
# within the simulated second progress.json gives), and every fault check of metrics.json
# passes. A kill in lockstep takes effect too; a stop in lockstep and a kill in inprocess are
# refused (exit 2) before any process starts. With run.on_rosv_death=end_run, killing the ROSV
# ends the run at once (exit 1, manifest ended_by, a failure reason in the report). And a sensor
# fault sent to a running realtime swarm with `shoal fault … sensor` is answered by physics.
# Usage: mission_process_faults.sh BUILD/bin SOURCE_DIR
set -euo pipefail
bin=$1
src=$(cd "$2" && pwd)
# shellcheck source=mission_lib.sh
. "$src/tests/integration/mission_lib.sh"

faults='faults=[{kind: kill, node: v2, at_s: 5}, {kind: stop, node: rosv, at_s: 3, duration_s: 4}, {kind: stop, node: v1, at_s: 8, duration_s: 5}]'
run_mission realtime 90 "$src/deploy/scenarios/paper.yaml" --mode realtime --no-plots --set run.duration_s=20 --set "$faults"
[ "$run_rc" -eq 0 ] || { show_log "$work/realtime.log"; fail "the realtime run exited $run_rc"; }
/usr/bin/python3 - "$run_dir" <<'PY'
import csv, json, re, sys
run = sys.argv[1]
launcher = list(csv.DictReader(open(f"{run}/launcher_faults.csv")))
faults = list(csv.DictReader(open(f"{run}/faults.csv")))
for r in launcher + [f for f in faults if f["kind"] in ("agent_exit", "stale_outputs")]:
    print(f"  t {float(r['t']):6.2f} s  {r['source']:>8} {r['kind']:>13} {r['subject']:>4}: {r['description']}")
failures = []
want = {("kill", "1", "started: SIGKILL to v2"), ("stop", "2", "started: SIGSTOP to rosv"),
        ("stop", "2", "ended: SIGCONT to rosv"), ("stop", "3", "started: SIGSTOP to v1"), ("stop", "3", "ended: SIGCONT to v1")}
got = {(r["kind"], r["subject"], re.sub(r" \(pid.*", "", r["description"])) for r in launcher}
if want - got:
    failures.append(f"launcher rows missing: {sorted(want - got)}")
if not any(f["kind"] == "agent_exit" and f["subject"] == "v2" for f in faults):
    failures.append("v2 never left the live set")
for node, stop_s in (("rosv", 4.0), ("v1", 5.0)):
    ticks = [int(m.group(1)) for f in faults if f["kind"] == "stale_outputs" and f["subject"] == node
             for m in [re.search(r"for (\d+) ticks", f["description"])] if m]
    stale_s = sum(ticks) * 0.02
    print(f"{node}: stopped {stop_s:g} s, its last output applied again for {stale_s:.2f} s")
    if not (stop_s - 1.1 <= stale_s <= stop_s + 1.1):
        failures.append(f"{node}: stale for {stale_s:.2f} s, stopped for {stop_s:g} s")
checks = json.load(open(f"{run}/metrics.json"))["fault_checks"]
for c in checks["faults"]:
    print(f"  fault {c['id']} {c['kind']}: took effect {c['took_effect']} ({c['evidence']})")
if not checks["all_took_effect"]:
    failures.append("a fault check failed")
if failures:
    sys.exit("FAIL: " + "; ".join(failures))
print("ok: kill and stop in realtime took effect, each in the records")
PY

run_mission lockstep 90 "$src/deploy/scenarios/paper.yaml" --mode lockstep --no-plots --set run.duration_s=20 \
  --set 'faults=[{kind: kill, node: v0, at_s: 5}]'
[ "$run_rc" -eq 0 ] || { show_log "$work/lockstep.log"; fail "the lockstep run exited $run_rc"; }
grep -q "agent_exit,v0" "$run_dir/faults.csv" || fail "lockstep: v0 never left the live set"
grep -q "started: SIGKILL to v0" "$run_dir/launcher_faults.csv" || fail "lockstep: no launcher row"
echo "ok: kill in lockstep: $(grep agent_exit "$run_dir/faults.csv" | cut -d, -f2) s ($(grep SIGKILL "$run_dir/launcher_faults.csv" | cut -d, -f2) s by progress.json)"

# The death policy: the ROSV killed under run.on_rosv_death=end_run ends the run at once.
run_mission end_run 90 "$src/deploy/scenarios/paper.yaml" --mode lockstep --no-plots --set run.duration_s=20 \
  --set run.on_rosv_death=end_run --set 'faults=[{kind: kill, node: rosv, at_s: 5}]'
[ "$run_rc" -eq 1 ] || { show_log "$work/end_run.log"; fail "end_run: exit $run_rc, not 1"; }
/usr/bin/python3 - "$run_dir" <<'PY'
import json, sys
run = sys.argv[1]
manifest = json.load(open(f"{run}/manifest.json"))
metrics = json.load(open(f"{run}/metrics.json"))
ended_by, t = manifest.get("ended_by", ""), manifest.get("simulated_s", 99)
print(f"ended_by: {ended_by}; simulated {t:.2f} s of 20")
assert ended_by.startswith("rosv killed by signal 9") and "on_rosv_death: end_run" in ended_by, ended_by
assert t < 15, f"the run went on to t = {t}"
assert any("the launcher ended the run" in r for r in metrics["failure_reasons"]), metrics["failure_reasons"]
print("ok: the ROSV's death ended the run under end_run, and the report says why")
PY

for args in "--mode lockstep --set faults=[{kind: stop, node: v1, at_s: 5, duration_s: 1}]" \
            "--mode inprocess --set faults=[{kind: kill, node: v1, at_s: 5}]"; do
  rc=0
  # shellcheck disable=SC2086
  "$bin/shoal" run "$src/deploy/scenarios/paper.yaml" --runs-dir "$work/refused" ${args%%--set*} --set "${args#*--set }" \
    >"$work/refused.log" 2>&1 || rc=$?
  [ "$rc" -eq 2 ] && grep -q "run.mode" "$work/refused.log" && [ ! -e "$work/refused" ] || {
    show_log "$work/refused.log"; fail "'$args': exit $rc, not 2 before any run"; }
done
echo "ok: stop in lockstep and kill in inprocess are refused with exit 2"

# A sensor fault injected into a running swarm: `shoal fault RUN_DIR sensor` is answered by
# physics (the channel ignores it), and the samples it altered are in faults.csv.
mkdir -p "$work/live"
timeout -k 10 90 "$bin/shoal" run "$src/deploy/scenarios/paper.yaml" --mode realtime --no-plots \
  --set run.duration_s=20 --runs-dir "$work/live" >"$work/live.log" 2>&1 &
live_pid=$!
live_dir=
for _ in $(seq 300); do
  live_dir=$(find_run_dir "$work/live" 2>/dev/null) && [ -s "$live_dir/progress.json" ] && break
  live_dir=
  sleep 0.1
done
[ -n "$live_dir" ] || { show_log "$work/live.log"; fail "live: no progress.json after 30 s"; }
rc=0
"$bin/shoal" fault "$live_dir" sensor --node v1 --sensor dvl --mode off --for 5 >"$work/sensor.out" 2>&1 || rc=$?
[ "$rc" -eq 0 ] && grep -q "started: sensor dvl of v1 off (shoal fault)" "$work/sensor.out" || {
  cat "$work/sensor.out" >&2; fail "shoal fault sensor: exit $rc"; }
cat "$work/sensor.out"
rc=0
"$bin/shoal" fault "$live_dir" sensor --node rosv --sensor dvl --mode off >"$work/bad_sensor.out" 2>&1 || rc=$?
[ "$rc" -eq 2 ] && grep -q "not a sensor of rosv" "$work/bad_sensor.out" || { cat "$work/bad_sensor.out" >&2; fail "bad sensor: exit $rc"; }
rc=0
wait "$live_pid" || rc=$?
[ "$rc" -eq 0 ] || { show_log "$work/live.log"; fail "live: shoal run exited $rc"; }
id=$(sed -n 's/^shoal: fault \([0-9]*\) .*/\1/p' "$work/sensor.out")
grep "physics,sensor,$id," "$live_dir/faults.csv"
altered=$(sed -n "s/.*physics,sensor,$id,ended: .*; \([0-9]*\) samples altered/\1/p" "$live_dir/faults.csv")
[ -n "$altered" ] && [ "$altered" -gt 20 ] || fail "the commanded DVL fault altered '${altered}' samples (5 s at 5 Hz: 25)"
echo "ok: a sensor fault commanded at run time: physics answered, $altered DVL samples dropped"
