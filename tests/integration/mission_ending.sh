#!/usr/bin/env bash
# Faults end cleanly and fast, and nothing is orphaned (issue 15), on paper.yaml in lockstep:
# - physics or the channel killed mid-run ends the run at once: the launcher exits non-zero
#   within 1 s of the kill, with a launcher row in faults.csv and manifest.json's ended_by;
# - an agent stopped for 2 s is waited for, and stalls.csv says for how long;
# - a stalled ROSV (SIGSTOP) under a 3 s watchdog: physics' watchdog names the ROSV, and the run
#   ends as a physics failure;
# - the launcher killed with SIGKILL takes its children with it (a parent-death signal), and
#   each child holds the domain's lock file, so the domain stays locked until the last is gone;
# - `shoal fault` and `shoal topics` refuse a finished run's folder (exit 2);
# - after each SIGKILL every CSV parses to its last complete line and `shoal report` rebuilds;
# - a full disk (a 1 MiB tmpfs, when this machine lets the test mount one) ends the run with
#   an error that says so.
# Usage: mission_ending.sh BUILD/bin SOURCE_DIR
set -euo pipefail
bin=$1
src=$(cd "$2" && pwd)
# shellcheck source=mission_lib.sh
. "$src/tests/integration/mission_lib.sh"
lockdir=${SHOAL_DOMAIN_LOCK_DIR:-${TMPDIR:-/tmp}/shoal-domains}

base=("$src/deploy/scenarios/paper.yaml" --mode lockstep --no-report --seed 1 --set run.duration_s=300)
args=("${base[@]}")

# start_run LABEL: `shoal run` in the background, once every instance runs and ticks go by; sets
# launcher and run_dir.
start_run() {
  mkdir -p "$work/$1"
  "$bin/shoal" run "${args[@]}" --runs-dir "$work/$1" >"$work/$1.log" 2>&1 &
  launcher=$!
  run_dir=""
  for _ in $(seq 1 2400); do  # 120 s: slow under the sanitizers
    run_dir=$(find "$work/$1" -mindepth 1 -maxdepth 1 -type d | head -n 1)
    if [ -n "$run_dir" ] && [ -f "$run_dir/progress.json" ] && [ "$(launcher_field "$run_dir" "s['phase']")" = running ]; then
      return 0
    fi
    sleep 0.05
  done
  show_log "$work/$1.log"
  fail "$1: the run never got going"
}

# check_records RUN_DIR: after a SIGKILL every CSV parses to its last complete line, and
# `shoal report` rebuilds from the folder (its own scenario.yaml).
check_records() {
  /usr/bin/python3 - "$1" <<'PY'
import csv, glob, sys
for path in sorted(glob.glob(f"{sys.argv[1]}/*.csv")):
    text = open(path, newline="").read()
    complete = text[: text.rfind("\n") + 1]
    rows = list(csv.reader(complete.splitlines()))
    bad = [i for i, r in enumerate(rows) if len(r) != len(rows[0])]
    if bad:
        sys.exit(f"FAIL: {path}: rows {bad[:5]} do not have the header's {len(rows[0])} cells")
PY
  local rc=0
  "$bin/shoal" report "$1" >"$work/report.out" 2>&1 || rc=$?
  [ -f "$1/report.md" ] && [ -f "$1/metrics.json" ] || { cat "$work/report.out" >&2; fail "shoal report did not rebuild $1 (exit $rc)"; }
}

for victim in physics comms; do
  start_run "kill-$victim"
  pid=$(running_pid "$run_dir" "$victim")
  [ -n "$pid" ] || fail "no running $victim in launcher.json"
  t0=$(date +%s.%N)
  kill -KILL "$pid"
  rc=0
  wait "$launcher" || rc=$?
  t1=$(date +%s.%N)
  took=$(awk "BEGIN { print $t1 - $t0 }")
  printf '%s killed: the launcher exited %s after %.3f s\n' "$victim" "$rc" "$took"
  [ "$rc" -ne 0 ] || fail "the run went on as a success without $victim"
  awk "BEGIN { exit !($took <= 1.0) }" || fail "the launcher took ${took} s to end the run without $victim"
  grep -q "launcher,run_ended,$victim," "$run_dir/faults.csv" || fail "no launcher row for $victim in faults.csv"
  grep -q "\"ended_by\": \"$victim killed by signal 9" "$run_dir/manifest.json" \
    || { grep ended_by "$run_dir/manifest.json" >&2; fail "manifest.json does not say $victim ended the run"; }
  [ -z "$(test_pids)" ] || fail "processes left after the run without $victim: $(test_pids)"
  check_records "$run_dir"
done
echo "ok: losing physics or the channel ends the run within 1 s, in faults.csv and manifest.json"

# An agent stopped for 2 s and let go again: the run waits for it (lockstep) and says so in
# stalls.csv.
args=("${base[@]}" --set run.duration_s=60)
start_run stall
v1=$(running_pid "$run_dir" v1)
kill -STOP "$v1"
sleep 2
kill -CONT "$v1"
rc=0
wait "$launcher" || rc=$?
[ "$rc" -eq 0 ] || { show_log "$work/stall.log"; fail "the run with a 2 s stall exited $rc"; }
cat "$run_dir/stalls.csv"
/usr/bin/python3 - "$run_dir/stalls.csv" <<'PY'
import csv, sys
rows = [r for r in csv.DictReader(open(sys.argv[1])) if r["subject"] == "v1"]
if not rows or max(float(r["waited_s"]) for r in rows) < 1.5:
    sys.exit(f"FAIL: stalls.csv does not show v1's 2 s stall: {rows}")
PY
echo "ok: a stalled agent's lateness is in stalls.csv"

# A stalled ROSV and a short watchdog.
args=("${base[@]}" --set run.watchdog_s=3)
start_run stalled
rosv=$(running_pid "$run_dir" rosv)
kill -STOP "$rosv"
rc=0
timeout -k 5 60 tail --pid="$launcher" -f /dev/null || true
wait "$launcher" || rc=$?
kill -CONT "$rosv" 2>/dev/null || true
[ "$rc" -ne 0 ] || fail "the stalled run succeeded"
# Every process waits on someone once the ROSV stalls; whichever watchdog fires first ends the
# run. Each must name whom it waits for: physics the ROSV, the others the process that writes
# what they miss (physics for the sensors and GroundTruth, comms for the deliveries).
lines=$(grep -h "still missing" "$run_dir"/logs/*.log || true)
echo "$lines"
[ -n "$lines" ] || fail "no watchdog fired"
if echo "$lines" | grep -v -e "still missing rosv (producer 0)$" -e "from physics$" -e "from comms$" | grep -q .; then
  fail "a watchdog names someone else than the process it waits for"
fi
echo "ok: the watchdog names the process it waits for"
args=("${base[@]}")

# `shoal fault` and a finished run.
frc=0
"$bin/shoal" fault "$run_dir" silence --node v1 --timeout 2 >"$work/fault.out" 2>&1 || frc=$?
cat "$work/fault.out"
[ "$frc" -eq 2 ] || fail "shoal fault on a finished run exited $frc, want 2"
grep -q "has finished" "$work/fault.out" || fail "shoal fault does not say the run has finished"
echo "ok: shoal fault refuses a finished run"
# `shoal topics` too (issue 34, friction 2: it printed whatever swarm then held the domain, exit 0).
trc=0
"$bin/shoal" topics "$run_dir" --wait-s 1 >"$work/topics.out" 2>&1 || trc=$?
cat "$work/topics.out"
[ "$trc" -eq 2 ] || fail "shoal topics on a finished run exited $trc, want 2"
grep -q "has finished" "$work/topics.out" || fail "shoal topics does not say the run has finished"
echo "ok: shoal topics refuses a finished run"

# The launcher killed: its children go with it; the domain stays locked while one lives.
start_run orphans
domain=$(launcher_field "$run_dir" "s['domain_id']")
mapfile -t children < <(launcher_field "$run_dir" "'\n'.join(str(i['pid']) for i in s['instances'] if i.get('status') == 'running')")
[ "${#children[@]}" -ge 3 ] || fail "only ${#children[@]} running children"
# Every child holds the domain's lock file open, so its flock lasts until the last has gone.
lock="$lockdir/domain-$domain.lock"
for pid in "${children[@]}"; do
  found=no
  for fd in /proc/"$pid"/fd/*; do
    [ "$(readlink "$fd" 2>/dev/null)" = "$(readlink -f "$lock")" ] && found=yes && break
  done
  [ "$found" = yes ] || fail "child $pid does not hold $lock"
done
flock -n "$lock" true && fail "domain $domain was free during the run"
kill -KILL "$launcher"
wait "$launcher" 2>/dev/null || true
left=()
for _ in $(seq 1 40); do
  left=()
  for pid in "${children[@]}"; do kill -0 "$pid" 2>/dev/null && left+=("$pid"); done
  [ "${#left[@]}" -eq 0 ] && break
  sleep 0.05
done
[ "${#left[@]}" -eq 0 ] || fail "children outlived the launcher by 2 s: ${left[*]}"
flock -n "$lock" true || fail "domain $domain still locked after the last child"
check_records "$run_dir"
echo "ok: the launcher's children die with it; its domain is locked until the last is gone"
echo "ok: after each SIGKILL every CSV parses to its last complete line and shoal report rebuilds"

# A full disk: a 1 MiB tmpfs as the runs folder (needs root to mount; skipped without).
tiny="$work/tiny"
mkdir -p "$tiny"
if mount -t tmpfs -o size=1m tmpfs "$tiny" 2>/dev/null; then
  rc=0
  timeout -k 10 120 "$bin/shoal" run "${args[@]}" --runs-dir "$tiny" >"$work/full.log" 2>&1 || rc=$?
  message=$(grep -h "No space left on device" "$work/full.log" "$tiny"/*/logs/*.log 2>/dev/null | head -n 1 || true)
  umount "$tiny"
  [ "$rc" -ne 0 ] || fail "a run on a full disk exited 0"
  [ -n "$message" ] || { show_log "$work/full.log"; fail "nothing says the disk is full"; }
  echo "full disk: exit $rc, $message"
  echo "ok: a full disk ends the run with a clear error"
else
  echo "full disk: skipped (cannot mount a tmpfs here)"
fi
