#!/usr/bin/env bash
# docs/topics.md against what the processes actually create (issue 13, item 7): `shoal topics`
# looks at a lockstep and a realtime mission of the paper scenario through DDS discovery, and
# its rows (topic, type, key, partition, QoS, writers, readers) must be exactly the documented
# rows of that mode. In the lockstep mission the C example subscriber (deploy/examples) reads
# the monitoring publication, and a second one, stopped with SIGSTOP after its first sample,
# must not hold the swarm back: the run still reaches its last tick.
# Usage: topics_doc.sh BUILD/bin SOURCE_DIR
set -euo pipefail
bin=$1
src=$2
. "$src/tests/integration/mission_lib.sh"

# wait_for FILE SECONDS: until FILE exists (bounded).
wait_for() {
  local i
  for i in $(seq $(($2 * 10))); do
    [ -s "$1" ] && return 0
    sleep 0.1
  done
  return 1
}

# start_mission LABEL ARGS...: `shoal run ARGS` in the background, bounded to 180 s; sets
# mission_pid and run_dir once the run's manifest.json names its domain, then waits for
# progress.json (the start gate is passed: every process has made all its endpoints).
start_mission() {
  local label=$1
  shift
  mkdir -p "$work/$label"
  timeout -k 10 180 "$bin/shoal" run "$@" --runs-dir "$work/$label" >"$work/$label.log" 2>&1 &
  mission_pid=$!
  local i
  run_dir=
  for i in $(seq 300); do
    run_dir=$(find_run_dir "$work/$label" 2>/dev/null) && [ -s "$run_dir/manifest.json" ] &&
      grep -q '"domain_id"' "$run_dir/manifest.json" && break
    run_dir=
    sleep 0.1
  done
  [ -n "$run_dir" ] || { show_log "$work/$label.log"; fail "$label: no run folder with a domain_id after 30 s"; }
  domain=$(/usr/bin/python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["domain_id"])' "$run_dir/manifest.json")
}

end_mission() {
  local label=$1 rc=0
  wait "$mission_pid" || rc=$?
  [ "$rc" -eq 0 ] || { show_log "$work/$label.log"; fail "$label: shoal run exited $rc"; }
}

# ---- lockstep: the topics, the example subscriber, and a stopped one -----------------------
start_mission lockstep "$src/deploy/scenarios/paper.yaml" --mode lockstep --set run.duration_s=120 --no-plots
"$bin/shoal-monitor-example" --domain "$domain" --samples 200 --timeout-s 120 >"$work/monitor.out" 2>"$work/monitor.err" &
monitor_pid=$!
"$bin/shoal-monitor-example" --domain "$domain" --timeout-s 170 >"$work/frozen.out" 2>"$work/frozen.err" &
frozen_pid=$!
wait_for "$work/frozen.out" 60 || { show_log "$work/lockstep.log"; fail "the second monitor subscriber took no sample"; }
kill -STOP "$frozen_pid"
echo "monitor subscriber $frozen_pid stopped (SIGSTOP) after its first sample"
wait_for "$run_dir/progress.json" 60 || { show_log "$work/lockstep.log"; fail "lockstep: no progress.json after 60 s"; }
"$bin/shoal" topics "$run_dir" --json --wait-s 30 >"$work/lockstep.json"
end_mission lockstep
kill -KILL "$frozen_pid" 2>/dev/null || true
wait "$frozen_pid" 2>/dev/null || true
monitor_rc=0
wait "$monitor_pid" || monitor_rc=$?
[ "$monitor_rc" -eq 0 ] || { cat "$work/monitor.err" >&2; fail "the example subscriber exited $monitor_rc"; }
lockstep_run=$run_dir

# ---- realtime: Tick and AgentOutput gain their realtime readers -----------------------------
start_mission realtime "$src/deploy/scenarios/paper.yaml" --mode realtime --set run.duration_s=15 --no-report
wait_for "$run_dir/progress.json" 60 || { show_log "$work/realtime.log"; fail "realtime: no progress.json after 60 s"; }
"$bin/shoal" topics "$run_dir" --json --wait-s 30 >"$work/realtime.json"
end_mission realtime

/usr/bin/python3 - "$src/docs/topics.md" "$work" "$lockstep_run" <<'EOF'
import json, sys
doc_path, work, lockstep_run = sys.argv[1:4]
errors = []
def check(ok, message):
    if not ok:
        errors.append(message)

# The documented rows: the table whose header is `| topic | type | key | ...`.
rows, in_table = [], False
for line in open(doc_path, encoding="utf-8"):
    cells = [c.strip().strip("`") for c in line.strip().strip("|").split("|")]
    if cells[:3] == ["topic", "type", "key"]:
        header, in_table = cells, True
        continue
    if in_table:
        if not line.startswith("|"):
            break
        if set(line.strip()) <= set("|-: "):
            continue
        rows.append(dict(zip(header, cells)))
check(len(rows) > 0, f"{doc_path} has no topic table")
FIELDS = ("topic", "type", "key", "partition", "QoS", "writers", "readers")

def observed(path):
    out = set()
    for r in json.load(open(path)):
        # The test's own example subscribers are outside readers, not the swarm.
        readers = [n for n in r["readers"].split(", ") if n not in ("monitor-example", "-")]
        writers = [n for n in r["writers"].split(", ") if n != "-"]
        if not readers and not writers:
            continue
        out.add((r["topic"], r["type"], r["key"], r["partition"], r["qos"],
                 ", ".join(writers) or "-", ", ".join(readers) or "-"))
    return out

for mode in ("lockstep", "realtime"):
    documented = {tuple(r[f] for f in FIELDS) for r in rows if mode in r["modes"]}
    seen = observed(f"{work}/{mode}.json")
    for row in sorted(seen - documented):
        errors.append(f"{mode}: created but not in docs/topics.md: | " + " | ".join(row) + " |")
    for row in sorted(documented - seen):
        errors.append(f"{mode}: in docs/topics.md but not created: | " + " | ".join(row) + " |")
    print(f"{mode}: {len(seen)} rows seen, {len(documented)} documented")

# The example subscriber read the monitoring publication: 200 samples, ticks increasing, the
# object moving along the track.
lines = [l.split() for l in open(f"{work}/monitor.out")]
check(len(lines) == 200, f"the example subscriber printed {len(lines)} samples, expected 200")
ks = [int(l[0]) for l in lines]
check(all(b > a for a, b in zip(ks, ks[1:])), "the monitor's ticks do not increase")
if lines:
    moved = float(lines[-1][2]) - float(lines[0][2])
    check(moved > 0.0, f"the object did not move north in the monitor samples ({moved} m)")
    print(f"example subscriber: ticks {ks[0]}..{ks[-1]}, object moved {moved:.2f} m north")

# The swarm did not wait for the stopped subscriber: the run reached its last tick.
manifest = json.load(open(f"{lockstep_run}/manifest.json"))
metrics = json.load(open(f"{lockstep_run}/metrics.json"))
check(manifest.get("completed") is True, f"lockstep manifest completed = {manifest.get('completed')!r}")
check(metrics["records"]["complete"] is True, "lockstep records are not complete")
print(f"lockstep beside a stopped monitor reader: completed, real-time factor {manifest.get('real_time_factor')}")
if errors:
    print("FAIL:\n  " + "\n  ".join(errors), file=sys.stderr)
    sys.exit(1)
print("docs/topics.md matches both missions")
EOF
