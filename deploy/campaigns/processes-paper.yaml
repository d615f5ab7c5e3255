# Process faults on the paper scenario (issue 14; docs/experiments.md, "Fault campaigns"), in
# realtime (a stop needs it): `shoal experiment deploy/campaigns/processes-paper.yaml --jobs 5`
# takes one run's wall time, 7 min, since a realtime run waits for the clock, not the CPU.
# Failsafes as in faults-paper.yaml: hold after 4 missed TDMA cycles (25 s), abort after 16 (85 s).
name: processes-paper
scenario: ../scenarios/paper.yaml
mode: realtime
seeds: 1
set:
  - failsafe.enabled=true
  - failsafe.hold_after_missed_cycles=4
  - failsafe.abort_after_missed_cycles=16
cases:
  - name: baseline
  - name: kill-v2
    faults: [{kind: kill, node: v2, at_s: 100}]
  - name: kill-rosv
    faults: [{kind: kill, node: rosv, at_s: 100}]
  - name: stop-v1-30s
    faults: [{kind: stop, node: v1, at_s: 100, duration_s: 30}]
  - name: stop-rosv-30s
    faults: [{kind: stop, node: rosv, at_s: 100, duration_s: 30}]
