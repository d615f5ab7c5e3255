# The paper scenario without obstacle avoidance, k_O = 0 (issue 6): the object must hit the
# obstacle, which shows that paper.yaml's avoidance is real.
# A copy of paper.yaml (the scenario loader has no include) that differs from it only in the
# `differs:` lines below; the test integration.mission_scenarios checks that against
# paper.yaml's resolved values, so keep them true when either file changes.
# differs: potentials.k_o=0
name: no_avoidance
seed: 1
run:
  tick_s: 0.02
  duration_s: 420        # the object passes the obstacle at ~300 s; 60 s to get back on track, margin
vehicles:
  count: 4
  hull:
    net_buoyancy_n: 12.5   # each I-AUV trimmed 12.5 N light: the four carry the object's 50 N wet weight
object:
  size_m: [3.0, 2.0, 0.3]
  initial_position_m: [0.0, 0.0, 11.0]
  grasp:                 # the default arm posture ends with EE = Rz(180 deg) in B: vehicles face the track
    position_m: [0, 0, 0]
    rpy_deg: [0, 0, 180]
obstacles:
  # 1.85 m off the track (the undeflected object, 1 m half-width, overlaps it by 0.15 m) and
  # 0.3 m below the object's centre plane; see docs/scenario.md for why not 1 m.
  - {center_m: [40.0, 1.85, 11.3], diameter_m: 2.0}
track:
  waypoints_m: [[0, 0], [80, 0]]
  speed_mps: 0.15
potentials:                # eq. 24
  R: 5
  k_s: 10
  k_p: 0.1
  d_c: 2
  k_c: 1.5
  ws_max: 0.8
  k_ws: 99.5
  k_ra: 100.5
  d_o: 16
  k_o: 0                 # no_avoidance: paper.yaml has 10
comms:
  profile: whoi_psk_490
metrics:
  epsilon_m: 0.6
