name: fuzz-sections
seed: 7
run:
  mode: lockstep
  duration_s: 30
vehicles:
  count: 4
obstacles:
  - {center_m: [10, 0, -20], diameter_m: 1.5}
faults:
  - {kind: silence_node, node: v1, at_s: 5, duration_s: 3}
