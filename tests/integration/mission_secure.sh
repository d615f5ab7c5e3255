#!/usr/bin/env bash
# DDS Security (issue 16, docs/security.md): the paper scenario in lockstep with `--secure` —
# a CA and one identity per process, each allowed only its own topics — gives the same records
# as without, and four intruders on its domain (tests/integration/lockstep/intruder.cpp) get
# nothing done: one without an identity can neither read GroundTruth nor have an AgentOutput
# heard; one with the monitor's identity (valid, but only the monitoring publication) is refused
# both endpoints; one with v1's identity may not write in v0's partition (from-1) nor read
# GroundTruth, and what it writes for v0 in its own partition (from-2) is dropped by physics as
# another participant's. None of them may write Ready in physics' own partition
# (ready/physics/none/physics), and the Ready as physics that v1's identity writes in its own
# (ready/vehicle/2/v1) is ignored by physics' roster. Then `shoal fault` on a second secured run
# is heard (it joins as the run's `fault` identity).
# Usage: mission_secure.sh BUILD/bin SOURCE_DIR
set -euo pipefail
bin=$1
src=$(cd "$2" && pwd)
# shellcheck source=mission_lib.sh
. "$src/tests/integration/mission_lib.sh"

# 300 s simulated; 120 s under the sanitizers, which run it ~3x slower (still 15 s of wall time
# after the start, for the intruders' 6 s).
duration_s=300
[ -n "${SHOAL_SANITIZED:-}" ] && duration_s=120
args=("$src/deploy/scenarios/paper.yaml" --mode lockstep --no-report --seed 1 --set run.duration_s=$duration_s)
run_mission reference 300 "${args[@]}"
[ "$run_rc" -eq 0 ] || { show_log "$work/reference.log"; fail "the reference run exited $run_rc"; }
reference=$run_dir

mkdir -p "$work/secure"
t0=$(date +%s.%N)
timeout -k 10 300 "$bin/shoal" run "${args[@]}" --secure --runs-dir "$work/secure" >"$work/secure.log" 2>&1 &
launcher=$!
domain=$(domain_of "$work/secure") || { show_log "$work/secure.log"; fail "no domain id in the secure run's launcher.json"; }
secure=$(find_run_dir "$work/secure")
# Once the run ticks: the intruders' AgentOutputs are for its next ticks.
tick=""
for _ in $(seq 1 1200); do
  tick=$(sed -n 's/.*"k":\([0-9]*\).*/\1/p' "$secure/progress.json" 2>/dev/null || true)
  [ -n "$tick" ] && break
  sleep 0.05
done
[ -n "$tick" ] || { show_log "$work/secure.log"; fail "the secure run never ticked"; }
security=$secure/security
intrude() {  # LABEL IDENTITY_DIR (empty: none) PARTITION_PRODUCER [ARGS...]
  local label=$1 identity=$2 partition=$3
  shift 3
  SHOAL_DDS_IDENTITY=$identity "$bin/shoal-test-intruder" --domain "$domain" --target 1 --partition "$partition" \
    --first-tick "$((tick + 100))" --ticks 300 --listen-s 6 "$@" >"$work/$label.json" 2>"$work/$label.log"
}
intrude stranger "" 1 & p1=$!
intrude monitor "$security/monitor" 1 & p2=$!
intrude vehicle "$security/v1" 1 & p3=$!
intrude own "$security/v1" 2 --own-ready-partition ready/vehicle/2/v1 & p4=$!
for p in $p1 $p2 $p3 $p4; do wait "$p" || fail "an intruder failed (logs in $work)"; done
secure_rc=0
wait "$launcher" || secure_rc=$?
t1=$(date +%s.%N)
[ "$secure_rc" -eq 0 ] || { show_log "$work/secure.log"; fail "the secure run exited $secure_rc"; }
printf 'secure: exit 0, wall time %.1f s (reference %.1f s)\n' "$(awk "BEGIN { print $t1 - $t0 }")" "$run_wall_s"
for label in stranger monitor vehicle own; do echo "$label: $(cat "$work/$label.json")"; done

/usr/bin/python3 - "$reference" "$secure" "$work" <<'PY'
import csv, json, os, re, stat, sys
reference, secure, work = sys.argv[1:4]
failures = []
manifest = json.load(open(os.path.join(secure, "manifest.json")))
if manifest.get("secure") is not True:
    failures.append("manifest.json does not say secure: true")
# The records: lockstep is transport-independent, so every deterministic one is the same; the
# vehicle intruder's forged AgentOutputs add faults.csv rows (sample_dropped) and nothing else.
for name in sorted(os.listdir(reference)):
    if not name.endswith(".csv") or name in ("faults.csv", "stalls.csv"):
        continue
    if open(os.path.join(reference, name), "rb").read() != open(os.path.join(secure, name), "rb").read():
        failures.append(f"{name} differs from the run without --secure")
ref_faults = open(os.path.join(reference, "faults.csv")).read().splitlines()
sec_faults = open(os.path.join(secure, "faults.csv")).read().splitlines()
extra = [row for row in sec_faults if row not in ref_faults]
lost = [row for row in ref_faults if row not in sec_faults]
if lost or any("sample_dropped" not in row for row in extra):
    failures.append(f"faults.csv differs beyond sample_dropped rows: the secure run's own {extra[:3]}, "
                    f"the reference's own {lost[:3]}")
# Keys stay in the run folder, owner-only.
security = os.path.join(secure, "security")
for root, dirs, files in os.walk(security):
    for entry in dirs + files:
        mode = stat.S_IMODE(os.stat(os.path.join(root, entry)).st_mode)
        if mode & 0o077:
            failures.append(f"{os.path.join(root, entry)} is mode {oct(mode)}, not owner-only")
results = {label: json.load(open(os.path.join(work, f"{label}.json"))) for label in ("stranger", "monitor", "vehicle", "own")}
s, m, v, o = results["stranger"], results["monitor"], results["vehicle"], results["own"]
if s["groundtruth_samples"] != 0 or s["agentoutput_matched"] != 0:
    failures.append(f"the intruder without an identity read or matched something: {s}")
if m["groundtruth_reader"] != "denied" or m["agentoutput_writer"] != "denied":
    failures.append(f"the monitor identity was allowed a GroundTruth reader or an AgentOutput writer: {m}")
if v["groundtruth_reader"] != "denied" or v["groundtruth_samples"] != 0:
    failures.append(f"v1's identity read GroundTruth: {v}")
if v["agentoutput_writer"] != "denied":
    failures.append(f"v1's identity was allowed an AgentOutput writer in v0's partition: {v}")
if o["agentoutput_writer"] != "created" or o["agentoutput_written"] == 0:
    failures.append(f"v1's identity could not write AgentOutputs in its own partition (the test needs it to): {o}")
# Nobody but physics' identity may write in physics' Ready partition; what v1's identity says as
# physics from its own is refused by every roster, physics' included.
if s["ready_as_physics_matched"] != 0:
    failures.append(f"the intruder without an identity matched a Ready reader: {s}")
for label, r in (("monitor", m), ("vehicle", v), ("own", o)):
    if r["ready_as_physics_writer"] != "denied":
        failures.append(f"the {label} intruder was allowed a Ready writer in physics' partition: {r}")
if o["ready_own_writer"] != "created" or o["ready_own_written"] != 1:
    failures.append(f"v1's identity could not say Ready in its own partition (the test needs it to): {o}")
physics_log = "".join(open(os.path.join(secure, "logs", log)).read()
                      for log in sorted(os.listdir(os.path.join(secure, "logs"))) if log.startswith("physics"))
refusal = "a Ready as physics is ignored: its writer is in partition ready/vehicle/2/v1, not ready/physics/none/physics"
if refusal not in physics_log:
    failures.append(f"physics' log does not say it ignored v1's Ready as physics ({refusal!r})")
# Physics heard what v1's identity wrote for v0 in its own partition and dropped every one.
summary = ""
for log in sorted(os.listdir(os.path.join(secure, "logs"))):
    if log.startswith("physics"):
        for line in open(os.path.join(secure, "logs", log)):
            if "dropped: " in line:
                summary = line
counts = {(a, int(b), c): int(d) for a, b, c, d in re.findall(r"(\w+) producer (\d+) (\w+): (\d+)", summary)}
foreign = counts.get(("shoal_AgentOutput", 1, "foreign_writer"), 0)
if foreign != o["agentoutput_written"]:
    failures.append(f"physics dropped {foreign} AgentOutputs of producer 1 as foreign, the intruder wrote {o['agentoutput_written']}")
others = {key: n for key, n in counts.items() if key != ("shoal_AgentOutput", 1, "foreign_writer")}
if others:
    failures.append(f"physics dropped other samples: {others}")
if failures:
    sys.exit("FAIL: " + "; ".join(failures))
print(f"ok: records as without --secure; the stranger and the monitor got nothing; v1's identity was refused v0's "
      f"partition, GroundTruth and physics' Ready partition, its {foreign} AgentOutputs for v0 in its own were dropped, "
      f"and its Ready as physics was ignored")
PY

# `shoal fault` on a secured run joins as the run's `fault` identity and is heard. This run is
# secured by the scenario's default (run.secure), not the flag.
mkdir -p "$work/faulted"
timeout -k 10 300 "$bin/shoal" run "${args[@]}" --set run.secure=true --runs-dir "$work/faulted" >"$work/faulted.log" 2>&1 &
launcher=$!
domain_of "$work/faulted" >/dev/null || { show_log "$work/faulted.log"; fail "no domain id in the faulted run's launcher.json"; }
faulted=$(find_run_dir "$work/faulted")
for _ in $(seq 1 1200); do
  [ -n "$(sed -n 's/.*"k":\([0-9]*\).*/\1/p' "$faulted/progress.json" 2>/dev/null || true)" ] && break
  sleep 0.05
done
# `shoal topics` on the secured run joins as its `monitor` identity and sees the whole swarm
# (without an identity it would discover nothing: the run hears only its own identities).
topics_rc=0
"$bin/shoal" topics "$faulted" --json >"$work/topics.json" 2>"$work/topics.err" || topics_rc=$?
[ "$topics_rc" -eq 0 ] || { cat "$work/topics.err" >&2; fail "shoal topics on the secured run exited $topics_rc"; }
/usr/bin/python3 - "$work/topics.json" <<'PY' || fail "shoal topics on the secured run did not see the swarm"
import json, sys
rows = json.load(open(sys.argv[1]))
writers = {r["topic"]: r["writers"] for r in rows if r["writers"] != "-"}
want = {"shoal_Tick": "physics", "shoal_AgentOutput": "rosv, v<i>", "shoal_ModemDeliveries": "comms"}
wrong = {t: writers.get(t) for t, w in want.items() if writers.get(t) != w}
if wrong:
    sys.exit(f"writers seen: {wrong}, expected {want}")
print(f"ok: shoal topics on the secured run: {len(rows)} rows, writers {want}")
PY
fault_rc=0
"$bin/shoal" fault "$faulted" cut --from v0 --to v1 --for 5 >"$work/fault.out" 2>&1 || fault_rc=$?
faulted_rc=0
wait "$launcher" || faulted_rc=$?
[ "$fault_rc" -eq 0 ] || { cat "$work/fault.out" >&2; fail "shoal fault on the secured run exited $fault_rc"; }
[ "$faulted_rc" -eq 0 ] || { show_log "$work/faulted.log"; fail "the faulted secure run exited $faulted_rc"; }
grep -q "cut_link" "$faulted/faults.csv" || fail "the secured run's faults.csv has no cut_link row"
grep -q '"secure": *true' "$faulted/manifest.json" || fail "run.secure=true did not secure the run (manifest.json)"
[ -f "$faulted/security/physics/identity.pem" ] || fail "run.secure=true made no identities"
echo "ok: shoal fault on the secured run: $(cat "$work/fault.out")"

# `shoal up --secure` of a mission's manifest (the reference's, on a 5 s scenario) makes the
# identities in its run dir and runs under them; a manifest with other instances is refused.
"$bin/shoal" validate "$src/deploy/scenarios/paper.yaml" --set seed=1 --set run.duration_s=5 >"$work/short.yaml"
sed "s|$reference/scenario.yaml|$work/short.yaml|g" "$reference/mission.yaml" >"$work/short-mission.yaml"
up_rc=0
timeout -k 10 120 "$bin/shoal" up -f "$work/short-mission.yaml" --run-dir "$work/up-secure" --secure >"$work/up.log" 2>&1 || up_rc=$?
[ "$up_rc" -eq 0 ] || { show_log "$work/up.log"; fail "shoal up --secure exited $up_rc"; }
[ -f "$work/up-secure/security/v0/identity.pem" ] || fail "shoal up --secure made no identity for v0"
[ "$(sed -n '$=' "$work/up-secure/truth.csv")" -eq $((251 * 6 + 1)) ] || fail "shoal up --secure did not run 5 s"
# A mission's manifest makes its run dir a run folder: scenario.yaml, so `shoal report` works.
[ -f "$work/up-secure/scenario.yaml" ] || fail "shoal up of a mission's manifest wrote no scenario.yaml"
"$bin/shoal" report "$work/up-secure" >"$work/up-report.log" 2>&1 ||
  { cat "$work/up-report.log" >&2; fail "shoal report of shoal up's run dir failed"; }
printf 'services:\n  - {name: recorder, binary: /bin/true}\n' >"$work/other.yaml"
other_rc=0
"$bin/shoal" up -f "$work/other.yaml" --run-dir "$work/up-other" --secure >"$work/other.log" 2>&1 || other_rc=$?
[ "$other_rc" -eq 2 ] && grep -q "instance recorder is not one of a mission's" "$work/other.log" ||
  { cat "$work/other.log" >&2; fail "shoal up --secure of a non-mission manifest exited $other_rc"; }
[ ! -e "$work/up-other" ] || fail "shoal up --secure made the run dir of a manifest it refused"
echo "ok: shoal up --secure ran a mission's manifest under its own identities, and refused another manifest"

# An identity folder that lacks a file is refused when the participant is made, naming it.
mkdir -p "$work/no-identity"
bad_rc=0
SHOAL_DDS_IDENTITY=$work/no-identity timeout 20 "$bin/shoal-vehicle" --id 1 --scenario "$src/deploy/scenarios/paper.yaml" \
  --domain "$domain" --watchdog-s 2 >"$work/no-identity.log" 2>&1 || bad_rc=$?
[ "$bad_rc" -ne 0 ] || fail "shoal-vehicle started with an empty identity folder"
grep -q "SHOAL_DDS_IDENTITY=.*no ca.pem there" "$work/no-identity.log" ||
  { cat "$work/no-identity.log" >&2; fail "the refusal of an empty identity folder does not name the missing file"; }
echo "ok: an empty identity folder is refused: $(grep -m1 'SHOAL_DDS_IDENTITY' "$work/no-identity.log")"
