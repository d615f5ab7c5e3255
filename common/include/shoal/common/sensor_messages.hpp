#pragma once
// The one IDL codec of the sensor samples (common/sensor_frames.hpp): physics writes them with
// to_sample, the agent shells read them with to_frame. Only the types generated from
// idl/shoal.idl; no DDS entity is touched.
#include <vector>

#include "shoal/common/dds.hpp"
#include "shoal/common/lockstep.hpp"
#include "shoal/common/sensor_frames.hpp"

namespace shoal {

// SensorFrame{vehicle, k}; its p_V_obs points into obstacle_storage, which must outlive the
// write.
shoal_msg_SensorFrame to_sample(lockstep::ProducerId vehicle, lockstep::TickIndex k, double t_s, bool last,
                                const VehicleSensorFrame& frame, std::vector<double>& obstacle_storage);
VehicleSensorFrame to_frame(const shoal_msg_SensorFrame& sample);

// RosvSensors{k}, usbl_target the reference vehicle's producer id.
shoal_msg_RosvSensors to_sample(lockstep::TickIndex k, double t_s, bool last, lockstep::ProducerId usbl_target,
                                const RosvSensorFrame& frame);
RosvSensorFrame to_frame(const shoal_msg_RosvSensors& sample);

}  // namespace shoal
