# The paper scenario with eight I-AUVs (issue 33): a 7 m x 2 m object (w_obj = 2 m, so l_opt is
# still 2.6 m), the eight connection points derived by `object.connection_points: auto` (four
# along each long side, 7/3 m apart: more than d_c = 2 m, so the collision potential between
# neighbours stays silent at the start), each vehicle trimmed to carry an eighth of the object's
# 50 N wet weight (paper.yaml: a quarter, 12.5 N), the obstacle on the track as in paper.yaml.
# The object keeps paper.yaml's mass and wet weight: what changes is the swarm, not the load.
# A copy of paper.yaml (the scenario loader has no include) that differs from it only in the
# `differs:` lines below; integration.mission_scenarios checks that against paper.yaml's
# resolved values, so keep them true when either file changes.
# differs: vehicles.count=8
# differs: object.size_m.0=7
# differs: object.connection_points=auto
# differs: vehicles.hull.net_buoyancy_n=6.25
name: swarm8
seed: 1
run:
  tick_s: 0.02
  duration_s: 480        # the object passes the obstacle at ~283 s and is back on the track by ~380 s
vehicles:
  count: 8                 # swarm8: paper.yaml has 4
  arm:
    task: compliant        # soft joint drives: vehicles move relative to the object within reach
  hull:
    net_buoyancy_n: 6.25   # swarm8: each I-AUV 6.25 N light, the eight carry the object's 50 N wet weight
object:
  size_m: [7.0, 2.0, 0.3]  # swarm8: paper.yaml's is 3 m long
  connection_points: auto  # swarm8: four along each long side (scenario.hpp default_connection_points)
  initial_position_m: [0.0, 0.0, 11.0]
  grasp:                 # the default arm posture ends with EE = Rz(180 deg) in B: vehicles face the track
    position_m: [0, 0, 0]
    rpy_deg: [0, 0, 180]
obstacles:
  # on the track at the object's depth (the paper's "along the desired trajectory"): head-on, so
  # passed to starboard by the transport controller's convention (docs/scenario.md)
  - {center_m: [40.0, 0.0, 11.0], diameter_m: 2.0}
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
  mode: guidance           # paper_force.yaml / paper_literal.yaml: force, the paper's literal reading
  transport:
    enabled: true          # issue 28: one object-level reference (vehicle_agent/transport.hpp)
  guidance:
    # the side-step rule (docs/scenario.md): eq. 24's obstacle force at w_obj/2 + eps = 1.6 m
    # from the surface, k_O (1/1.6^2 - 1/d_O^2) = 3.867 N, asks for the track speed 0.15 m/s
    speed_per_force_mps_per_n: 0.0388
comms:
  profile: whoi_psk_490
metrics:
  epsilon_m: 0.6
