# Benchmark scene (issue 28): one obstacle on the track, a second 15 m later 1 m off to port (the other side from the first one's starboard pass).
# Written by deploy/studies/benchmark.py --write-scenes from deploy/scenarios/paper.yaml: edit
# the script, not this file. It differs from paper.yaml only in the `differs:` lines below
# (integration.mission_scenarios checks them).
# differs: obstacles=[{center_m: [40, 0, 11], diameter_m: 2}, {center_m: [55, -1, 11], diameter_m: 2}]
name: two_obstacles
seed: 1
run: {tick_s: 0.02, duration_s: 480}
vehicles:
  count: 4
  arm: {task: compliant}
  hull: {net_buoyancy_n: 12.5}
object:
  size_m: [3.0, 2.0, 0.3]
  initial_position_m: [0.0, 0.0, 11.0]
  grasp:
    position_m: [0, 0, 0]
    rpy_deg: [0, 0, 180]
obstacles:
- center_m: [40, 0, 11]
  diameter_m: 2
- center_m: [55, -1, 11]
  diameter_m: 2
track:
  waypoints_m:
  - [0, 0]
  - [80, 0]
  speed_mps: 0.15
potentials: {R: 5, k_s: 10, k_p: 0.1, d_c: 2, k_c: 1.5, ws_max: 0.8, k_ws: 99.5, k_ra: 100.5, d_o: 16,
  k_o: 10}
control:
  mode: guidance
  transport: {enabled: true}
  guidance: {speed_per_force_mps_per_n: 0.0388}
comms: {profile: whoi_psk_490}
metrics: {epsilon_m: 0.6}
