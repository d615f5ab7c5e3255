#include "shoal/physics_server/sensor_faults.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "shoal/common/acoustic/nodes.hpp"

namespace shoal::physics {
namespace {

// Ticks are compared with a tolerance so that at_s = 1.0 at Δ = 0.02 s is tick 50, not 51
// (the channel's rule, comms faults.hpp).
constexpr double kTickTolerance = 1e-9;
constexpr double kPi = std::numbers::pi;
constexpr std::size_t kMaxGarbagePoints = 8;

lockstep::TickIndex tick_at_or_after(double t_s, double tick_s) {
  if (!(t_s > 0.0)) return 0;
  return static_cast<lockstep::TickIndex>(std::ceil(t_s / tick_s - kTickTolerance));
}

double uniform(RandomStream& stream, double lo, double hi) { return lo + (hi - lo) * stream.uniform(); }

// One sensor of a frame under a fault: nothing when its sample is not fresh, else counted and
// switched off, held or drawn.
template <typename Hold, typename Draw>
void apply_mode(SensorFaultMode mode, std::uint64_t& altered, bool& fresh, Hold&& hold, Draw&& draw) {
  if (!fresh) return;
  ++altered;
  switch (mode) {
    case SensorFaultMode::kOff: fresh = false; break;
    case SensorFaultMode::kStuck: hold(); break;
    case SensorFaultMode::kGarbage: draw(); break;
  }
}

template <typename Vector>
void fill(RandomStream& stream, Vector& v, double lo, double hi) {
  for (Eigen::Index i = 0; i < v.size(); ++i) v[i] = uniform(stream, lo, hi);
}

}  // namespace

SensorFaultSchedule::SensorFaultSchedule(const Scenario& scenario)
    : tick_s_(scenario.run.tick_s), obstacle_range_m_(scenario.sensors.obstacle.range_m) {
  for (std::size_t i = 0; i < scenario.faults.size(); ++i) {
    const Fault& fault = scenario.faults[i];
    if (fault.kind != FaultKind::kSensor) continue;
    if (!fault.node) throw std::invalid_argument("faults." + std::to_string(i) + ": a sensor fault needs node");
    Entry entry;
    entry.garbage = RandomStream(scenario.seed, "physics", "fault/" + std::to_string(i + 1));
    entry.id = i + 1;
    entry.fault = fault;
    if (*fault.node != kRosvNode) {
      const std::optional<int> index = vehicle_index(*fault.node);
      if (!index || *index >= scenario.vehicles.count) {
        throw std::invalid_argument("faults." + std::to_string(i) + ": node " + *fault.node + " is not a vehicle");
      }
      entry.vehicle = *index;
    }
    entry.start_k = tick_at_or_after(fault.at_s, tick_s_);
    if (fault.duration_s) {
      const double ticks = std::max(1.0, std::ceil(*fault.duration_s / tick_s_ - kTickTolerance));
      entry.end_k = entry.start_k + static_cast<lockstep::TickIndex>(ticks);
    }
    entry.description = "sensor " + std::string(to_string(fault.sensor)) + " of " + *fault.node + " " +
                        std::string(to_string(fault.mode)) + " (scenario)";
    faults_.push_back(std::move(entry));
  }
}

std::vector<SensorFaultEvent> SensorFaultSchedule::advance(lockstep::TickIndex k) {
  std::vector<SensorFaultEvent> events;
  const auto end = [&](Entry& entry, const char* how) {
    entry.active = false;
    entry.done = true;
    events.push_back({entry.id, k, false,
                      std::string(how) + entry.description + "; " + std::to_string(entry.altered) + " samples altered"});
  };
  for (Entry& entry : faults_) {
    if (entry.active && entry.end_k && *entry.end_k <= k) end(entry, "ended: ");
  }
  for (Entry& entry : faults_) {
    if (!entry.active && !entry.done && entry.start_k <= k) {
      entry.active = true;
      entry.captured = false;
      events.push_back({entry.id, k, true, "started: " + entry.description});
    }
  }
  return events;
}

std::vector<SensorFaultEvent> SensorFaultSchedule::finish(lockstep::TickIndex k) {
  std::vector<SensorFaultEvent> events;
  for (Entry& entry : faults_) {
    if (!entry.active) continue;
    entry.active = false;
    entry.done = true;
    events.push_back({entry.id, k, false,
                      "run ended: " + entry.description + "; " + std::to_string(entry.altered) + " samples altered"});
  }
  return events;
}

void SensorFaultSchedule::apply(int vehicle, VehicleSensorFrame& frame) {
  for (Entry& entry : faults_) {
    if (entry.active && entry.vehicle == vehicle) apply(entry, frame);
  }
}

void SensorFaultSchedule::apply_rosv(RosvSensorFrame& frame) {
  for (Entry& entry : faults_) {
    if (entry.active && !entry.vehicle) apply(entry, frame);
  }
}

std::uint64_t SensorFaultSchedule::altered(std::uint64_t fault_id) const {
  for (const Entry& entry : faults_) {
    if (entry.id == fault_id) return entry.altered;
  }
  return 0;
}

void SensorFaultSchedule::apply(Entry& entry, VehicleSensorFrame& frame) {
  if (!entry.captured) {
    entry.stuck_vehicle = frame;
    entry.captured = true;
  }
  const VehicleSensorFrame& held = entry.stuck_vehicle;
  RandomStream& g = entry.garbage;
  const SensorFaultMode mode = entry.fault.mode;
  const auto hit = [&](bool& fresh, auto&& hold, auto&& draw) { apply_mode(mode, entry.altered, fresh, hold, draw); };
  switch (entry.fault.sensor) {
    case SensorName::kImu:
      hit(frame.imu_fresh, [&] { frame.rpy_W_V = held.rpy_W_V; frame.w_V = held.w_V; },
          [&] { fill(g, frame.rpy_W_V, -kPi, kPi); fill(g, frame.w_V, -1.0, 1.0); });
      break;
    case SensorName::kDvl:
      hit(frame.dvl_fresh, [&] { frame.v_V = held.v_V; }, [&] { fill(g, frame.v_V, -2.0, 2.0); });
      break;
    case SensorName::kDepth:
      hit(frame.depth_fresh, [&] { frame.depth_m = held.depth_m; }, [&] { frame.depth_m = uniform(g, 0.0, 100.0); });
      break;
    case SensorName::kJoints:
      hit(frame.joints_fresh, [&] { frame.q = held.q; }, [&] { fill(g, frame.q, -kPi, kPi); });
      break;
    case SensorName::kObstacle:
      hit(frame.obstacle_fresh, [&] { frame.p_V_obs = held.p_V_obs; },
          [&] {
            const auto count = 1 + static_cast<std::size_t>(g.uniform() * kMaxGarbagePoints);
            frame.p_V_obs.assign(std::min(count, kMaxGarbagePoints), Eigen::Vector3d::Zero());
            for (Eigen::Vector3d& p : frame.p_V_obs) fill(g, p, -obstacle_range_m_, obstacle_range_m_);
          });
      break;
    case SensorName::kGps:
    case SensorName::kHeading:
    case SensorName::kUsbl:
      break;  // the ROSV's: refused on a vehicle at load
  }
}

void SensorFaultSchedule::apply(Entry& entry, RosvSensorFrame& frame) {
  if (!entry.captured) {
    entry.stuck_rosv = frame;
    entry.captured = true;
  }
  const RosvSensorFrame& held = entry.stuck_rosv;
  RandomStream& g = entry.garbage;
  const SensorFaultMode mode = entry.fault.mode;
  const auto hit = [&](bool& fresh, auto&& hold, auto&& draw) { apply_mode(mode, entry.altered, fresh, hold, draw); };
  switch (entry.fault.sensor) {
    case SensorName::kGps:
      hit(frame.gps_fresh, [&] { frame.p_W_gps = held.p_W_gps; }, [&] { fill(g, frame.p_W_gps, -100.0, 100.0); });
      break;
    case SensorName::kHeading:
      hit(frame.heading_fresh, [&] { frame.heading_rad = held.heading_rad; },
          [&] { frame.heading_rad = uniform(g, -kPi, kPi); });
      break;
    case SensorName::kUsbl:
      hit(frame.usbl_fresh, [&] { frame.p_R_ref = held.p_R_ref; }, [&] { fill(g, frame.p_R_ref, -50.0, 50.0); });
      break;
    default:
      break;  // a vehicle's: refused on the ROSV at load
  }
}

}  // namespace shoal::physics
