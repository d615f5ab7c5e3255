#pragma once
// Injected sensor faults (issue 14; scenario Fault kind `sensor`): physics applies them to the
// measurements of a tick after the sensor models made them, in every mode (the in-process
// engine runs the same PhysicsCore), so a fault experiment sees the sensors the agents see.
//
// Time follows the channel's fault rule (comms faults.hpp): a fault takes effect at the first
// tick at or after its at_s and ends duration_s later, rounded up to whole ticks.
//
// Modes, for a sensor's fields (IMU: rpy and rate; DVL: v_V; depth; joints: q; obstacle: the
// points; GPS: p_W_gps; heading; USBL: p_R_ref):
//   off      every sample is missing (fresh = false): a dropout for the whole window;
//   stuck    every fresh sample repeats the fields the sensor held at the fault's first tick
//            (its last fresh values), the freshness unchanged: a frozen sensor that still says
//            it is alive;
//   garbage  every fresh sample is drawn uniformly, per component, over a plausible range, so
//            it is finite and passes the agents' checks: angles in [−π, π), rates ±1 rad/s,
//            velocities ±2 m/s, depth [0, 100] m, joints [−π, π), obstacle points 1..8 in
//            ±range_m per axis, GPS ±100 m, USBL ±50 m per axis. The draws come from the
//            fault's own stream (scenario seed, "physics", "fault/<id>").
// A fault took effect when it altered at least one sample (off: a sample that would have been
// fresh; stuck and garbage: a fresh one); its end event says how many it altered, so a fault
// that did nothing is visible in faults.csv.
//
// Pure C++: PhysicsCore calls it; tests call it directly.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "shoal/common/acoustic/random_stream.hpp"
#include "shoal/common/lockstep.hpp"
#include "shoal/common/scenario.hpp"
#include "shoal/common/sensor_frames.hpp"

namespace shoal::physics {

// One start or end of a sensor fault (a faults.csv row: source physics, kind sensor).
struct SensorFaultEvent {
  // the scenario's fault id: its index in scenario.faults + 1
  std::uint64_t fault_id = 0;
  lockstep::TickIndex k = 0;
  bool active = false;
  // a command that was not applied; description says why
  bool refused = false;
  // "started: sensor dvl of v1 off (scenario)" / "ended: …; 150 samples altered"
  std::string description;
};

// A sensor fault commanded at run time (FaultCommand kind FAULT_SENSOR), for the next tick.
struct SensorFaultCommand {
  std::uint64_t fault_id = 0;
  Fault fault;  // kind sensor; node, sensor, mode, duration_s
  std::string origin = "command";
};

class SensorFaultSchedule {
 public:
  // @pre scenario validated (sensor faults name a node that has the sensor)
  explicit SensorFaultSchedule(const Scenario& scenario);

  bool empty() const { return faults_.empty(); }

  // A fault commanded while the run goes on (`shoal fault … sensor`), from tick k on for
  // duration_s (unset: to the end). Returns why it cannot be applied (an id already used, a
  // node or sensor the swarm does not have), or an empty string when it was added; it starts at
  // the next advance().
  std::string add(std::uint64_t fault_id, const Fault& fault, const std::string& origin, lockstep::TickIndex k);

  // Moves to tick k (strictly increasing): ends and starts faults, one event per change.
  std::vector<SensorFaultEvent> advance(lockstep::TickIndex k);
  // The run's last tick k was applied: ends every fault still active, so each has its count.
  std::vector<SensorFaultEvent> finish(lockstep::TickIndex k);

  // Applies the active faults of vehicle `vehicle` (index) / of the ROSV to tick k's frame.
  void apply(int vehicle, VehicleSensorFrame& frame);
  void apply_rosv(RosvSensorFrame& frame);

  // Samples altered so far by fault `fault_id` (0 for an unknown id).
  std::uint64_t altered(std::uint64_t fault_id) const;

 private:
  struct Entry {
    std::uint64_t id = 0;
    Fault fault;
    std::optional<int> vehicle;  // nullopt: the ROSV
    lockstep::TickIndex start_k = 0;
    std::optional<lockstep::TickIndex> end_k;
    bool active = false;
    bool done = false;
    bool captured = false;  // stuck: the held values are taken
    VehicleSensorFrame stuck_vehicle;
    RosvSensorFrame stuck_rosv;
    RandomStream garbage{0};
    std::uint64_t altered = 0;
    std::string description;
  };

  void apply(Entry& entry, VehicleSensorFrame& frame);
  void apply(Entry& entry, RosvSensorFrame& frame);

  std::optional<Entry> entry_of(std::uint64_t id, const Fault& fault, const std::string& origin, std::string& why) const;

  std::uint64_t seed_;
  int vehicle_count_;
  double tick_s_;
  double obstacle_range_m_;
  std::vector<Entry> faults_;
};

}  // namespace shoal::physics
