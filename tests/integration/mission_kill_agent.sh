#!/usr/bin/env bash
# Killing one vehicle agent mid-run (issue 6, "What it must show"; DESIGN.md "Time and the
# lockstep protocol"): a 40 s lockstep paper run; once progress.json shows t >= 10 s, the agent
# of v2 gets SIGKILL. The run must go on with the smaller live set to its last tick (exit 0),
# faults.csv must record v2's agent_exit, truth.csv must show v2 out of the live set from that
# tick and every other body in it, metrics.json and report.md must say that v2 died, the
# manifest must say finished, and no process of the run may remain.
# Usage: mission_kill_agent.sh BUILD/bin SOURCE_DIR
set -euo pipefail
bin=$1
src=$2
# shellcheck source=mission_lib.sh
. "$src/tests/integration/mission_lib.sh"

victim=v2
runs=$work/kill
mkdir -p "$runs"
log=$work/kill.log
t0=$(date +%s.%N)
timeout -k 10 150 "$bin/shoal" run "$src/deploy/scenarios/paper.yaml" --mode lockstep --seed 1 \
  --set run.duration_s=40 --runs-dir "$runs" >"$log" 2>&1 &
shoal_pid=$!

# Wait (at most 90 s of wall time) for the run folder, then for simulated t >= 10 s.
run_dir=
killed_at=
for _ in $(seq 1800); do
  kill -0 "$shoal_pid" 2>/dev/null || { show_log "$log"; fail "shoal run ended before t = 10 s"; }
  [ -n "$run_dir" ] || run_dir=$(find_run_dir "$runs" 2>/dev/null) || run_dir=
  if [ -n "$run_dir" ] && [ -f "$run_dir/progress.json" ] && [ -f "$run_dir/launcher.json" ]; then
    # progress.json is one line of JSON, rewritten atomically: {"k":…,…,"t":12.0,…}.
    t=$(sed -n 's/.*"t":\([0-9.eE+-]*\).*/\1/p' "$run_dir/progress.json" 2>/dev/null)
    if [ -n "$t" ] && awk "BEGIN { exit !($t >= 10) }"; then killed_at=$t; break; fi
  fi
  sleep 0.05
done
[ -n "$killed_at" ] || { show_log "$log"; fail "progress.json never reached t = 10 s"; }

# v2's pid from launcher.json, checked to be a live shoal-vehicle of this run before the kill.
pid=$(/usr/bin/python3 - "$run_dir/launcher.json" "$victim" <<'EOF'
import json, sys
state = json.load(open(sys.argv[1]))
[instance] = [i for i in state["instances"] if i["name"] == sys.argv[2]]
assert instance["status"] == "running", instance["status"]
print(instance["pid"])
EOF
) || fail "no running $victim in launcher.json"
cmdline=$(tr '\0' ' ' <"/proc/$pid/cmdline" 2>/dev/null) || fail "$victim (pid $pid) is not running"
case $cmdline in
  *shoal-vehicle*"$run_dir"*) ;;
  *) fail "pid $pid is not $victim's shoal-vehicle of this run: $cmdline" ;;
esac
kill -KILL "$pid"
echo "killed $victim (pid $pid) at simulated t = $killed_at s (progress.json)"

rc=0
wait "$shoal_pid" || rc=$?
t1=$(date +%s.%N)
printf 'shoal run: exit %s, wall time %.1f s\n' "$rc" "$(awk "BEGIN { print $t1 - $t0 }")"
[ "$rc" -eq 0 ] || { show_log "$log"; fail "shoal run exited $rc: the run did not reach its last tick"; }

# No process of the run may remain: neither the pids launcher.json lists nor anything whose
# command line names the run folder.
sleep 0.5
mapfile -t left < <(pgrep -f -- "$run_dir" || true)
if [ "${#left[@]}" -gt 0 ]; then
  ps -o pid,args -p "$(IFS=,; echo "${left[*]}")" >&2 || true
  fail "processes of the run remain: ${left[*]}"
fi
/usr/bin/python3 - "$run_dir/launcher.json" <<'EOF'
import json, os, sys
state = json.load(open(sys.argv[1]))
alive = []
for instance in state["instances"]:
    for pid in {instance["pid"], *instance.get("pgids", [])}:
        if pid and os.path.exists(f"/proc/{pid}"):
            alive.append((instance["name"], pid))
assert not alive, f"still running: {alive}"
EOF

# The records, metrics and report.
/usr/bin/python3 - "$run_dir" "$victim" "$killed_at" <<'EOF'
import csv, json, sys
run, victim, killed_at = sys.argv[1], sys.argv[2], float(sys.argv[3])
errors = []
def check(ok, message):
    if not ok:
        errors.append(message)

manifest = json.load(open(f"{run}/manifest.json"))
check(manifest.get("finished") is True, f"manifest.json finished = {manifest.get('finished')!r}")

# The run folder must stay readable: every row as wide as its header (a cell with a comma in
# it must be quoted, or a CSV reader takes it for two).
for name in ("faults.csv", "truth.csv"):
    lines = open(f"{run}/{name}").read().splitlines()
    rows = list(csv.reader(lines))
    bad = [i for i, r in enumerate(rows) if len(r) != len(rows[0])]
    if bad:
        errors.append(f"{name}: {len(bad)} row(s) not {len(rows[0])} cells wide like the header, e.g. "
                      f"line {bad[0] + 1} ({len(rows[bad[0]])} cells): {lines[bad[0]]}")

exits = [r for r in csv.DictReader(open(f"{run}/faults.csv"))
         if r["kind"] == "agent_exit" and r["subject"] == victim]
check(len(exits) == 1, f"faults.csv: {len(exits)} agent_exit row(s) for {victim}, expected 1")
if exits:
    k_exit = int(exits[0]["k"])
    print(f"faults.csv: {victim} agent_exit at k = {k_exit}, t = {exits[0]['t']} s: {exits[0]['description']}")
    check(float(exits[0]["t"]) >= killed_at, f"the exit (t = {exits[0]['t']}) precedes the kill (t >= {killed_at})")

    truth = list(csv.DictReader(open(f"{run}/truth.csv")))
    last_k = max(int(r["k"]) for r in truth)
    progress = json.load(open(f"{run}/progress.json"))
    check(last_k == progress["last_k"] == 2000, f"truth.csv ends at k = {last_k}, progress last_k = "
          f"{progress['last_k']}, expected 2000 (40 s at 20 ms)")
    wrong = {}
    for r in truth:
        k = int(r["k"])
        expected = "0" if r["body"] == victim and k >= k_exit else "1"
        if r["live"] != expected:
            wrong.setdefault(r["body"], []).append(k)
    for body, ks in sorted(wrong.items()):
        errors.append(f"truth.csv: {body} has the wrong live flag at {len(ks)} tick(s), "
                      f"first k = {ks[0]} (expected live = 0 for {victim} from k = {k_exit}, else 1)")
    # commands.csv has a row per live agent per tick: none of v2 once it is out.
    late = [r["k"] for r in csv.DictReader(open(f"{run}/commands.csv"))
            if r["agent"] == victim and int(r["k"]) >= k_exit]
    check(not late, f"commands.csv: {len(late)} row(s) of {victim} from k = {k_exit}, first k = "
          f"{late[0] if late else ''}")
    dead_rows = sum(1 for r in truth if r["body"] == victim and int(r["k"]) >= k_exit)
    print(f"truth.csv: {dead_rows} rows of {victim} with live = 0 (k {k_exit}..{last_k}), others live = 1")

metrics = json.load(open(f"{run}/metrics.json"))
died = metrics.get("agents_died", [])
print(f"metrics.json agents_died: {died}")
check(any(d.get("agent") == victim for d in died), f"metrics.json agents_died does not name {victim}")
check(all(d.get("agent") == victim for d in died), "metrics.json agents_died names another agent")

# report.md must say it where it reports deaths (the section whose heading says "died"), not
# merely name v2 somewhere in a per-vehicle table.
report = open(f"{run}/report.md").read()
section, in_died = [], False
for line in report.splitlines():
    if line.startswith("#"):
        in_died = "died" in line.lower()
    elif in_died:
        section.append(line)
check(victim in "\n".join(section), f"report.md's section on agents that died does not mention {victim}")
print("report.md on agents that died:", " ".join(l for l in section if l.strip()))

for e in errors:
    print("FAIL:", e, file=sys.stderr)
sys.exit(1 if errors else 0)
EOF
echo "ok: the run went on without $victim to its last tick and its records say so"
