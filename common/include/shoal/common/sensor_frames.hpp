#pragma once
// The sensor samples physics produces and the agents consume, one plain struct per topic
// (idl/shoal.idl: SensorFrame, RosvSensors), shared by both sides and by the in-process engine;
// their one IDL codec is common/sensor_messages.hpp. *_fresh: a new measurement this tick (a
// value is read only when its flag is set; otherwise the agent holds its last one).
#include <Eigen/Core>

#include <vector>

#include "shoal/common/scenario.hpp"

namespace shoal {

// One SensorFrame apart from vehicle, k, t and last.
struct VehicleSensorFrame {
  bool imu_fresh = false;
  // [rad] roll, pitch, yaw of V in W
  Eigen::Vector3d rpy_W_V = Eigen::Vector3d::Zero();
  // [rad/s] angular rate in V
  Eigen::Vector3d w_V = Eigen::Vector3d::Zero();
  bool dvl_fresh = false;
  // [m/s] velocity over ground in V
  Eigen::Vector3d v_V = Eigen::Vector3d::Zero();
  bool depth_fresh = false;
  // [m] pressure depth, positive down
  double depth_m = 0.0;
  bool joints_fresh = false;
  // [rad] joint encoders
  Vector7d q = Vector7d::Zero();
  bool obstacle_fresh = false;
  // [m] sensed obstacle points in V, nearest first, at most physics::kMaxObstaclePoints
  std::vector<Eigen::Vector3d> p_V_obs;
};

// One RosvSensors apart from k, t, last and usbl_target.
struct RosvSensorFrame {
  bool gps_fresh = false;
  // [m] GPS position of the ROSV in W (NED): noise and bias on north and east only
  // (gps.sigma_m is horizontal), down passed true; the ROSV uses x, y and takes z as 0
  Eigen::Vector3d p_W_gps = Eigen::Vector3d::Zero();
  bool heading_fresh = false;
  // [rad] yaw of the ROSV frame R in W, atan2(east, north); any value (the ROSV wraps it)
  double heading_rad = 0.0;
  // a USBL fix of the reference vehicle (vehicles.reference)
  bool usbl_fresh = false;
  // [m] the reference vehicle in the ROSV frame R (x forward, y starboard, z down)
  Eigen::Vector3d p_R_ref = Eigen::Vector3d::Zero();
};

}  // namespace shoal
