#!/usr/bin/env bash
# `shoal experiment` (issue 14, "What it must show": each fault kind injected and observed in the
# run's events): a campaign of 20 s paper.yaml runs, one case per fault kind and sensor mode, every
# scheduled fault must show its effect in the records (frames cut, lost or delayed, samples
# altered) and the command exit 0; the cutting kinds and a sensor fault once more in lockstep, over
# DDS; a fault that can do nothing (a sensor fault on a USBL that has no fix in its window) makes
# the campaign exit 1 naming the case; a bad campaign is exit 2 before any run.
# Usage: experiment.sh BUILD/bin SOURCE_DIR
set -euo pipefail
bin=$1
src=$(cd "$2" && pwd)
# shellcheck source=mission_lib.sh
. "$src/tests/integration/mission_lib.sh"

campaign() {  # campaign NAME MODE CASES_YAML: writes $work/NAME.yaml
  cat >"$work/$1.yaml" <<YAML
name: $1
scenario: $src/deploy/scenarios/paper.yaml
mode: $2
seeds: 1
set: [run.duration_s=20, failsafe.enabled=true, failsafe.hold_after_missed_cycles=1]
cases:
$3
YAML
}

every_kind='  - name: cut_link
    faults: [{kind: cut_link, src: rosv, dst: v0, both_ways: false, at_s: 2, duration_s: 10}]
  - name: silence_node
    faults: [{kind: silence_node, node: v1, at_s: 2, duration_s: 10}]
  - name: partition
    faults: [{kind: partition, groups: [[rosv, v0], [v1, v2, v3]], at_s: 2, duration_s: 10}]
  - name: cut_downlink
    faults: [{kind: cut_downlink, at_s: 2, duration_s: 10}]
  - name: set_loss
    faults: [{kind: set_loss, loss: 0.9, at_s: 2, duration_s: 10}]
  - name: set_latency
    faults: [{kind: set_latency, src: v2, dst: v3, extra_latency_s: 2, at_s: 2, duration_s: 10}]'
for sensor in imu dvl depth joints obstacle; do
  for m in off stuck garbage; do
    every_kind+="
  - name: $sensor-$m
    faults: [{kind: sensor, node: v2, sensor: $sensor, mode: $m, at_s: 2, duration_s: 5}]"
  done
done
for sensor in gps heading usbl; do
  for m in off stuck garbage; do
    every_kind+="
  - name: rosv-$sensor-$m
    faults: [{kind: sensor, node: rosv, sensor: $sensor, mode: $m, at_s: 2, duration_s: 5}]"
  done
done
campaign kinds inprocess "$every_kind"

rc=0
timeout -k 10 240 "$bin/shoal" experiment "$work/kinds.yaml" --experiments-dir "$work/exp" --id kinds --jobs 2 \
  >"$work/kinds.log" 2>&1 || rc=$?
[ "$rc" -eq 0 ] || { show_log "$work/kinds.log"; fail "the every-kind campaign exited $rc"; }

/usr/bin/python3 - "$work/exp/kinds" <<'PY'
import csv, sys
d = sys.argv[1]
rows = list(csv.DictReader(open(f"{d}/results.csv")))
failures = []
for r in rows:
    evidence = r.get("fault_checks.faults.0.evidence", "")
    took = r.get("fault_checks.faults.0.took_effect")
    started = r.get("fault_checks.faults.0.started_t")
    print(f"  {r['case']:>18}: started t = {started} s, took effect {took}: {evidence}")
    if took != "true" or not started or float(started) != 2.0:
        failures.append(r["case"])
table = list(csv.DictReader(open(f"{d}/table.csv")))
if len(rows) != 30 or len(table) != 30:
    failures.append(f"{len(rows)} results, {len(table)} table rows for 30 cases")
# The stuck sensors say fresh while frozen; off ones drop out: both are counted samples.
if failures:
    sys.exit("FAIL: " + ", ".join(failures))
print("ok: each of the 30 fault cases was injected and observed in its run's records")
PY

# Over DDS: the cutting kinds and a sensor fault in lockstep.
campaign dds lockstep '  - name: cut_downlink
    faults: [{kind: cut_downlink, at_s: 2, duration_s: 10}]
  - name: partition
    faults: [{kind: partition, groups: [[rosv, v0], [v1, v2, v3]], at_s: 2, duration_s: 10}]
  - name: dvl-stuck
    faults: [{kind: sensor, node: v1, sensor: dvl, mode: stuck, at_s: 2, duration_s: 5}]'
rc=0
timeout -k 10 240 "$bin/shoal" experiment "$work/dds.yaml" --experiments-dir "$work/exp" --id dds --jobs 1 \
  >"$work/dds.log" 2>&1 || rc=$?
[ "$rc" -eq 0 ] || { show_log "$work/dds.log"; fail "the lockstep campaign exited $rc"; }
grep -q "| cut_downlink | 1 | 1 | .* | yes |" "$work/exp/dds/table.md" || { cat "$work/exp/dds/table.md"; fail "lockstep table"; }
echo "ok: lockstep, over DDS: $(grep -c '| yes |' "$work/exp/dds/table.md") of 3 cases took effect"

# A fault that can do nothing: the USBL fixes at 1 Hz; off for 0.5 s between two fixes.
campaign idle inprocess '  - name: usbl-between-fixes
    faults: [{kind: sensor, node: rosv, sensor: usbl, mode: off, at_s: 2.2, duration_s: 0.5}]'
rc=0
"$bin/shoal" experiment "$work/idle.yaml" --experiments-dir "$work/exp" --id idle --jobs 1 >"$work/idle.log" 2>&1 || rc=$?
[ "$rc" -eq 1 ] || { show_log "$work/idle.log"; fail "a fault that did nothing: exit $rc, not 1"; }
grep -q "case usbl-between-fixes: a fault took no effect" "$work/idle.log" || { show_log "$work/idle.log"; fail "no message"; }
echo "ok: a fault that did nothing fails the campaign (exit 1)"

# Bad campaigns: exit 2, nothing run.
campaign bad inprocess '  - name: typo
    faults: [{kind: sensor, node: v0, sensor: usbl, mode: off, at_s: 2}]'
rc=0
"$bin/shoal" experiment "$work/bad.yaml" --experiments-dir "$work/exp" --id bad >"$work/bad.log" 2>&1 || rc=$?
[ "$rc" -eq 2 ] && grep -q "case typo" "$work/bad.log" && [ ! -e "$work/exp/bad" ] || {
  show_log "$work/bad.log"; fail "a vehicle with a USBL: exit $rc"; }
printf 'name: x\nscenario: %s\ncases: []\n' "$src/deploy/scenarios/paper.yaml" >"$work/empty.yaml"
rc=0
"$bin/shoal" experiment "$work/empty.yaml" --experiments-dir "$work/exp" >"$work/empty.log" 2>&1 || rc=$?
[ "$rc" -eq 2 ] && grep -q "cases" "$work/empty.log" || { show_log "$work/empty.log"; fail "no cases: exit $rc"; }
echo "ok: bad campaigns are refused with exit 2 before any run"
