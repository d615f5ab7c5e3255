# Benchmark scene (issue 28): a forward-looking sonar in place of the ideal ring: 130 x 20-degree beams, 30 m range, the object and the other hulls in its way.
# Written by deploy/studies/benchmark.py --write-scenes from deploy/scenarios/paper.yaml: edit
# the script, not this file. It differs from paper.yaml only in the `differs:` lines below
# (integration.mission_scenarios checks them).
# differs: sensors.obstacle.fov_deg=130
# differs: sensors.obstacle.range_m=30
# differs: sensors.obstacle.vertical_fov_deg=20
# differs: sensors.obstacle.occlusion=true
name: sonar_130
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
- center_m: [40.0, 0.0, 11.0]
  diameter_m: 2.0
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
sensors:
  obstacle: {fov_deg: 130, range_m: 30, vertical_fov_deg: 20, occlusion: true}
