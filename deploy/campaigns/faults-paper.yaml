# The paper scenario under every fault kind there is (issue 14; docs/experiments.md, "Fault
# campaigns"): `shoal experiment deploy/campaigns/faults-paper.yaml`. Faults start at t = 100 s,
# on the straight before the obstacle (passed at ~285 s), except the obstacle sensor's, which
# cover the passage. Failsafes on: hold after 4 missed TDMA cycles (information older than 25 s),
# abort after 16 (85 s). A 60 s cut leaves information up to 60 + 6.8 s old when it ends (the
# last message before it is up to a cycle old, plus its own 1.8 s delay): hold, no abort; a
# 120 s cut aborts. (With abort after 12 cycles, 65 s, a 60 s cut aborted 1 s before the end.)
name: faults-paper
scenario: ../scenarios/paper.yaml
mode: inprocess
seeds: 3
set:
  - failsafe.enabled=true
  - failsafe.hold_after_missed_cycles=4
  - failsafe.abort_after_missed_cycles=16
cases:
  - name: baseline
  - name: downlink-cut-60s
    faults: [{kind: cut_downlink, at_s: 100, duration_s: 60}]
  - name: downlink-cut-120s
    faults: [{kind: cut_downlink, at_s: 100, duration_s: 120}]
  - name: silence-v1-60s
    faults: [{kind: silence_node, node: v1, at_s: 100, duration_s: 60}]
  - name: partition-60s
    faults: [{kind: partition, groups: [[rosv, v0, v1], [v2, v3]], at_s: 100, duration_s: 60}]
  - name: latency-rosv-v1-4s
    faults: [{kind: set_latency, src: rosv, dst: v1, both_ways: false, extra_latency_s: 4, at_s: 100, duration_s: 200}]
  - name: loss-50pc
    faults: [{kind: set_loss, loss: 0.5, at_s: 100, duration_s: 200}]
  - name: usbl-dropout-60s
    faults: [{kind: sensor, node: rosv, sensor: usbl, mode: off, at_s: 100, duration_s: 60}]
  - name: imu-v1-stuck-30s
    faults: [{kind: sensor, node: v1, sensor: imu, mode: stuck, at_s: 100, duration_s: 30}]
  - name: imu-v1-garbage-10s
    faults: [{kind: sensor, node: v1, sensor: imu, mode: garbage, at_s: 100, duration_s: 10}]
  - name: dvl-v1-off-60s
    faults: [{kind: sensor, node: v1, sensor: dvl, mode: off, at_s: 100, duration_s: 60}]
  - name: dvl-v1-stuck-30s
    faults: [{kind: sensor, node: v1, sensor: dvl, mode: stuck, at_s: 100, duration_s: 30}]
  - name: dvl-v1-garbage-10s
    faults: [{kind: sensor, node: v1, sensor: dvl, mode: garbage, at_s: 100, duration_s: 10}]
  - name: obstacle-v1-off-pass
    faults: [{kind: sensor, node: v1, sensor: obstacle, mode: off, at_s: 200, duration_s: 120}]
  - name: obstacle-all-off-pass
    faults:
      - {kind: sensor, node: v0, sensor: obstacle, mode: off, at_s: 200, duration_s: 120}
      - {kind: sensor, node: v1, sensor: obstacle, mode: off, at_s: 200, duration_s: 120}
      - {kind: sensor, node: v2, sensor: obstacle, mode: off, at_s: 200, duration_s: 120}
      - {kind: sensor, node: v3, sensor: obstacle, mode: off, at_s: 200, duration_s: 120}
  - name: obstacle-v1-garbage-10s
    faults: [{kind: sensor, node: v1, sensor: obstacle, mode: garbage, at_s: 200, duration_s: 10}]
