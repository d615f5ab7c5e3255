#!/usr/bin/env bash
# Only the real producer is heard (issue 15): while a 120 s lockstep run of paper.yaml is under
# way, a rogue participant on its domain (shoal-test-rogue) says Ready as v0, forges 500
# full-thrust AgentOutputs for v0 ahead of time, three with NaN thrusts, one for a producer no
# process has, a ProcessExit for a healthy v2 and 500 SensorFrames for v0. The attacked run's
# truth.csv and estimates.csv are byte-identical to an unattacked run's, v2 never leaves the live
# set, and the records say what was dropped: faults.csv rows of physics for the first drop of
# each reason (and v0's own for the SensorFrames), physics' log with the counts per producer.
# Then a careless observer: a reliable GroundTruth reader that stops (SIGSTOP) after its first
# sample costs the same run at most 1 s of wall time (manifest.json's wall_time_s against the
# reference run's).
# Usage: mission_forgery.sh BUILD/bin SOURCE_DIR
set -euo pipefail
bin=$1
src=$(cd "$2" && pwd)
# shellcheck source=mission_lib.sh
. "$src/tests/integration/mission_lib.sh"

args=("$src/deploy/scenarios/paper.yaml" --mode lockstep --no-report --seed 1 --set run.duration_s=120)
run_mission reference 120 "${args[@]}"
[ "$run_rc" -eq 0 ] || { show_log "$work/reference.log"; fail "the reference run exited $run_rc"; }
reference=$run_dir

mkdir -p "$work/attacked"
timeout -k 10 120 "$bin/shoal" run "${args[@]}" --runs-dir "$work/attacked" >"$work/attacked.log" 2>&1 &
launcher=$!
domain=$(domain_of "$work/attacked") || fail "no domain id in the attacked run's launcher.json"
# After the start: a forger that says Ready before the real process is the security issue's
# (DDS Security authenticates the Ready). Its samples are for the run's next ticks.
tick=""
for _ in $(seq 1 2400); do
  state=$(find "$work/attacked" -name progress.json 2>/dev/null | head -n 1)
  tick=$( [ -n "$state" ] && /usr/bin/python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["k"])' "$state" 2>/dev/null || true)
  [ -n "$tick" ] && [ "$tick" -ge 1 ] && break
  sleep 0.05
done
[ -n "$tick" ] || fail "the attacked run never started"
rogue_rc=0
"$bin/shoal-test-rogue" --domain "$domain" --target 1 --evict v2 --ticks 500 --first-tick "$((tick + 50))" \
  --wait-s 30 --linger-s 8 \
  >"$work/rogue.log" 2>&1 || rogue_rc=$?
attacked_rc=0
wait "$launcher" || attacked_rc=$?
[ "$rogue_rc" -eq 0 ] || { show_log "$work/rogue.log"; fail "the rogue exited $rogue_rc"; }
[ "$attacked_rc" -eq 0 ] || { show_log "$work/attacked.log"; fail "the attacked run exited $attacked_rc"; }
attacked=$(find_run_dir "$work/attacked")
cat "$work/rogue.log"

for file in truth.csv estimates.csv; do
  cmp "$reference/$file" "$attacked/$file" || fail "$file differs from the unattacked run's"
done
echo "ok: truth.csv and estimates.csv are byte-identical to the unattacked run's"
if grep -q "agent_exit" "$attacked/faults.csv"; then
  grep agent_exit "$attacked/faults.csv" >&2
  fail "a forged ProcessExit evicted a vehicle"
fi
grep "sample_dropped" "$attacked/faults.csv" || fail "faults.csv has no sample_dropped row"
grep -q "sample_dropped_foreign_writer" "$attacked/faults.csv" || fail "no foreign_writer row in faults.csv"
# The forged SensorFrames were dropped by v0 itself, which files its own row (source v0).
grep -q ",v0,sample_dropped,.*foreign_writer: shoal_SensorFrame" "$attacked/faults.csv" ||
  fail "no row of v0 for the forged SensorFrames in faults.csv"
summary=$(grep -h "dropped: " "$attacked"/logs/physics*.log | tail -n 1)
echo "physics: $summary"
/usr/bin/python3 - "$summary" <<'PY'
import re, sys
summary = sys.argv[1]
counts = {(m.group(1), int(m.group(2)), m.group(3)): int(m.group(4))
          for m in re.finditer(r"(\w+) producer (\d+) (\w+): (\d+)", summary)}
failures = []
# Every forged AgentOutput reached physics (the writers were matched before they wrote) and was
# dropped as a foreign writer's: 500 full-thrust ones and the three NaN ones.
if counts.get(("shoal_AgentOutput", 1, "foreign_writer"), 0) != 503:
    failures.append(f"AgentOutput of producer 1 dropped as foreign: {counts.get(('shoal_AgentOutput', 1, 'foreign_writer'), 0)}, want 503")
if counts.get(("shoal_AgentOutput", 42, "unknown_producer"), 0) != 1:
    failures.append("the AgentOutput for producer 42 was not dropped as unknown")
if counts.get(("shoal_ProcessExit", 65535, "foreign_writer"), 0) != 1:
    failures.append("the forged ProcessExit was not dropped as foreign")
if failures:
    sys.exit("FAIL: " + "; ".join(failures))
print("ok: every forged sample was dropped, counted per producer and reason")
PY
grep -h "dropped: " "$attacked"/logs/v0*.log | tail -n 1 | grep -q "shoal_SensorFrame producer 1 foreign_writer: 500" \
  || { grep -h "dropped" "$attacked"/logs/v0*.log >&2; fail "v0 did not drop the 500 forged SensorFrames"; }
grep -q "a second participant says Ready as v0" "$attacked"/logs/physics*.log || fail "physics did not refuse the second Ready of v0"
echo "ok: v0 dropped the forged SensorFrames, physics refused the forged Ready"

# A frozen observer.
mkdir -p "$work/observed"
timeout -k 10 120 "$bin/shoal" run "${args[@]}" --runs-dir "$work/observed" >"$work/observed.log" 2>&1 &
launcher=$!
domain=$(domain_of "$work/observed") || fail "no domain id in the observed run's launcher.json"
"$bin/shoal-test-rogue" --domain "$domain" --freeze --wait-s 30 >"$work/observer.log" 2>&1 &
observer=$!
observed_rc=0
wait "$launcher" || observed_rc=$?
stopped=$(ps -o stat= -p "$observer" | cut -c1 || true)
kill -KILL "$observer" 2>/dev/null || true
wait "$observer" 2>/dev/null || true
[ "$observed_rc" -eq 0 ] || { show_log "$work/observed.log"; fail "the observed run exited $observed_rc"; }
[ "$stopped" = T ] || { cat "$work/observer.log" >&2; fail "the observer was not stopped when the run ended (state '$stopped')"; }
observed=$(find_run_dir "$work/observed")
cmp "$reference/truth.csv" "$observed/truth.csv" || fail "truth.csv differs beside the frozen observer"
# Under the sanitizers (deploy/shoal test --sanitize) a run takes ~25 s and its wall time
# varies by more than the bound: the stall itself is shown, the 1 s bound is the plain pass's.
/usr/bin/python3 - "$reference/manifest.json" "$observed/manifest.json" "${SHOAL_SANITIZED:-}" <<'PY'
import json, sys
plain, observed = (json.load(open(f))["wall_time_s"] for f in sys.argv[1:3])
print(f"wall time: {plain:.2f} s alone, {observed:.2f} s beside a frozen GroundTruth reader (+{observed - plain:.2f} s)")
if sys.argv[3]:
    print("the 1 s bound is not checked under the sanitizers")
elif observed - plain > 1.0:
    sys.exit("FAIL: the frozen reader cost the run more than 1 s")
print("ok: a frozen observer cannot stall the swarm")
PY
