#include "shoal/physics_server/sensor_faults.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "shoal/common/acoustic/nodes.hpp"

namespace shoal::physics {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr std::size_t kMaxGarbagePoints = 8;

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
    : seed_(scenario.seed),
      vehicle_count_(scenario.vehicles.count),
      tick_s_(scenario.run.tick_s),
      obstacle_range_m_(scenario.sensors.obstacle.range_m) {
  for (std::size_t i = 0; i < scenario.faults.size(); ++i) {
    const Fault& fault = scenario.faults[i];
    if (fault.kind != FaultKind::kSensor) continue;
    std::string why;
    std::optional<Entry> entry = entry_of(i + 1, fault, "scenario", why);
    if (!entry) throw std::invalid_argument("faults." + std::to_string(i) + ": " + why);
    entry->start_k = fault_start_tick(fault.at_s, tick_s_);
    entry->end_k = fault_end_tick(entry->start_k, fault.duration_s, tick_s_);
    faults_.push_back(std::move(*entry));
  }
}

std::optional<SensorFaultSchedule::Entry> SensorFaultSchedule::entry_of(std::uint64_t id, const Fault& fault,
                                                                        const std::string& origin,
                                                                        std::string& why) const {
  if (!fault.node) {
    why = "a sensor fault needs node";
    return std::nullopt;
  }
  Entry entry;
  if (*fault.node != kRosvNode) {
    const std::optional<int> index = vehicle_index(*fault.node);
    if (!index || *index >= vehicle_count_) {
      why = "node " + *fault.node + " is not a node of this swarm";
      return std::nullopt;
    }
    entry.vehicle = *index;
  }
  if (is_rosv_sensor(fault.sensor) != !entry.vehicle.has_value()) {
    why = std::string(to_string(fault.sensor)) + " is not a sensor of " + *fault.node;
    return std::nullopt;
  }
  entry.garbage = RandomStream(seed_, "physics", "fault/" + std::to_string(id));
  entry.id = id;
  entry.fault = fault;
  entry.description = "sensor " + std::string(to_string(fault.sensor)) + " of " + *fault.node + " " +
                      std::string(to_string(fault.mode)) + " (" + origin + ")";
  return entry;
}

std::string SensorFaultSchedule::add(std::uint64_t fault_id, const Fault& fault, const std::string& origin,
                                     lockstep::TickIndex k) {
  for (const Entry& entry : faults_) {
    if (entry.id == fault_id) return "fault id " + std::to_string(fault_id) + " is taken";
  }
  std::string why;
  std::optional<Entry> entry = entry_of(fault_id, fault, origin, why);
  if (!entry) return why;
  entry->start_k = k;
  entry->end_k = fault_end_tick(k, fault.duration_s, tick_s_);
  faults_.push_back(std::move(*entry));
  return {};
}

std::vector<SensorFaultEvent> SensorFaultSchedule::advance(lockstep::TickIndex k) {
  std::vector<SensorFaultEvent> events;
  const auto end = [&](Entry& entry, const char* how) {
    entry.active = false;
    entry.done = true;
    events.push_back({.fault_id = entry.id,
                      .k = k,
                      .active = false,
                      .description = std::string(how) + entry.description + "; " + std::to_string(entry.altered) +
                                     " samples altered"});
  };
  for (Entry& entry : faults_) {
    if (entry.active && entry.end_k && *entry.end_k <= k) end(entry, "ended: ");
  }
  for (Entry& entry : faults_) {
    if (!entry.active && !entry.done && entry.start_k <= k) {
      entry.active = true;
      entry.captured = false;
      events.push_back({.fault_id = entry.id, .k = k, .active = true, .description = "started: " + entry.description});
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
    events.push_back({.fault_id = entry.id,
                      .k = k,
                      .active = false,
                      .description = "run ended: " + entry.description + "; " + std::to_string(entry.altered) +
                                     " samples altered"});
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
