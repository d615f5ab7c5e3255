#include "shoal/common/sensor_messages.hpp"

#include <span>

namespace shoal {

using dds::set_vector3;
using dds::to_vector3;

shoal_msg_SensorFrame to_sample(lockstep::ProducerId vehicle, lockstep::TickIndex k, double t_s, bool last,
                                const VehicleSensorFrame& m, std::vector<double>& obstacle_storage) {
  shoal_msg_SensorFrame s{};
  s.vehicle = vehicle;
  s.k = static_cast<std::uint32_t>(k);
  s.t = t_s;
  s.last = last;
  s.imu_fresh = m.imu_fresh;
  set_vector3(s.rpy_W_V, m.rpy_W_V);
  set_vector3(s.w_V, m.w_V);
  s.dvl_fresh = m.dvl_fresh;
  set_vector3(s.v_V, m.v_V);
  s.depth_fresh = m.depth_fresh;
  s.depth = m.depth_m;
  s.joints_fresh = m.joints_fresh;
  for (int j = 0; j < 7; ++j) s.q[j] = m.q(j);
  s.obstacle_fresh = m.obstacle_fresh;
  obstacle_storage.clear();
  for (const Eigen::Vector3d& p : m.p_V_obs) obstacle_storage.insert(obstacle_storage.end(), {p.x(), p.y(), p.z()});
  dds::point_sequence(s.p_V_obs, std::span<double>(obstacle_storage));
  return s;
}

VehicleSensorFrame to_frame(const shoal_msg_SensorFrame& sample) {
  VehicleSensorFrame s;
  s.imu_fresh = sample.imu_fresh;
  s.rpy_W_V = to_vector3(sample.rpy_W_V);
  s.w_V = to_vector3(sample.w_V);
  s.dvl_fresh = sample.dvl_fresh;
  s.v_V = to_vector3(sample.v_V);
  s.depth_fresh = sample.depth_fresh;
  s.depth_m = sample.depth;
  s.joints_fresh = sample.joints_fresh;
  for (int i = 0; i < 7; ++i) s.q(i) = sample.q[i];
  s.obstacle_fresh = sample.obstacle_fresh;
  for (uint32_t i = 0; i + 2 < sample.p_V_obs._length; i += 3) {
    s.p_V_obs.emplace_back(sample.p_V_obs._buffer[i], sample.p_V_obs._buffer[i + 1], sample.p_V_obs._buffer[i + 2]);
  }
  return s;
}

shoal_msg_RosvSensors to_sample(lockstep::TickIndex k, double t_s, bool last, lockstep::ProducerId usbl_target,
                                const RosvSensorFrame& m) {
  shoal_msg_RosvSensors s{};
  s.k = static_cast<std::uint32_t>(k);
  s.t = t_s;
  s.last = last;
  s.gps_fresh = m.gps_fresh;
  set_vector3(s.p_W_gps, m.p_W_gps);
  s.heading_fresh = m.heading_fresh;
  s.heading = m.heading_rad;
  s.usbl_fresh = m.usbl_fresh;
  s.usbl_target = usbl_target;
  set_vector3(s.p_R_ref, m.p_R_ref);
  return s;
}

RosvSensorFrame to_frame(const shoal_msg_RosvSensors& sample) {
  RosvSensorFrame s;
  s.gps_fresh = sample.gps_fresh;
  s.p_W_gps = to_vector3(sample.p_W_gps);
  s.heading_fresh = sample.heading_fresh;
  s.heading_rad = sample.heading;
  s.usbl_fresh = sample.usbl_fresh;
  s.p_R_ref = to_vector3(sample.p_R_ref);
  return s;
}

}  // namespace shoal
