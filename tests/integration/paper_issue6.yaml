# The paper scenario as issue 6 calibrated it (deploy/scenarios/paper.yaml at d511bb0), kept so
# that integration.mission_scenarios can check that today's paper.yaml differs from it only in
# the keys its `calibrated:` lines name (issue 11). Two lines spell out in today's keys what that
# build did without them: the rigid arm task and force control.
# The paper's scenario (Furferi et al. 2016, Sections 4-5; issue 6): four I-AUVs above the four
# corners of a 3 m x 2 m object (w_obj = 2 m), one spherical obstacle of 2 m diameter where the
# undeflected object would hit it, eps = 0.6 m so l_opt = (d_obs + w_obj)/2 + eps = 2.6 m
# (eq. 22; DESIGN.md on the paper's 3.6), eq. 24's potentials, a WHOI PSK modem, fixed seed.
# Every value not given here is the scenario default (`shoal validate` prints them all); the
# calibration and its reasons are in docs/scenario.md.
name: paper_issue6
seed: 1
run:
  tick_s: 0.02
  duration_s: 420        # the object passes the obstacle at ~300 s; 60 s to get back on track, margin
vehicles:
  count: 4
  arm:
    task: rigid            # issue 6's agent: ArmTask::kRigidObject with the stiff drives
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
  k_o: 10
control:
  mode: force              # issue 6's agent: the potential force is the force asked of the thrusters
comms:
  profile: whoi_psk_490
metrics:
  epsilon_m: 0.6
