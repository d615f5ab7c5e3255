#pragma once
// Physics as a step core for the runner (common/runner.hpp). Step k takes the agents' outputs of
// tick k − 1 and returns the state at t_k:
//   step(0)            begin_tick(0)
//   step(k), 0<k<=last finish_tick(k − 1) with AgentOutput{k − 1}, then begin_tick(k)
//   step(last + 1)     finish_tick(last), the records flushed; no state (nullptr)
// Before finish_tick it applies what the transport saw during tick k − 1 in the order the
// records need: agents that left (faults.csv's reason), the channel's fault events (faults.csv),
// progress.json.
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "shoal/common/lockstep.hpp"
#include "shoal/physics_server/physics_core.hpp"

namespace shoal::physics {

// A fault of the channel that took effect or ended (the FaultEvent topic), for faults.csv.
struct ChannelFault {
  lockstep::TickIndex k = 0;
  double t_s = 0.0;
  std::string kind;  // cut_link, silence_node, set_loss, set_latency, partition
  std::uint32_t fault_id = 0;
  bool active = false;
  std::string description;
  std::string source = "comms";  // faults.csv's source: the channel, or the agent that dropped a sample ("v1")
};

// Something the physics shell saw that belongs in faults.csv (source physics): in realtime, an
// agent whose outputs were reused for a while ("stale_outputs").
struct PhysicsEvent {
  lockstep::TickIndex k = 0;
  double t_s = 0.0;
  std::string kind;
  std::string subject;
  std::string description;
};

// An agent that left the live set during tick k − 1, and why ("v2 (producer 3) exited at tick 41").
struct AgentExit {
  lockstep::ProducerId id = 0;
  std::string reason;
};

struct PhysicsInputs {
  // who tick k waits for: the last tick's live set less the exits below
  lockstep::LiveSet live;
  // AgentOutput{k − 1} of every live agent that sent one, sorted by producer id (none at k = 0)
  std::vector<AgentOutputFrame> outputs;
  std::vector<AgentExit> exits;
  std::vector<ChannelFault> channel_faults;
  std::vector<PhysicsEvent> events;
  // sensor faults commanded since the last step (`shoal fault … sensor`)
  std::vector<SensorFaultCommand> sensor_commands;
};

// The state at t_k, or nullptr after the last tick. Points into the core: valid until the next step.
using PhysicsOutputs = const TickSnapshot*;

// progress.json once per simulated second and at the last tick (and the callback, if any).
class ProgressReporter {
 public:
  // run_dir empty: no progress.json.
  ProgressReporter(std::filesystem::path run_dir, std::function<void(const RunProgress&)> on_progress);
  void on_tick(const PhysicsCore& core, lockstep::TickIndex k, double t_s, bool last);
  // [s] since construction
  double wall_s() const;

 private:
  std::filesystem::path run_dir_;
  std::function<void(const RunProgress&)> on_progress_;
  std::chrono::steady_clock::time_point started_;
  std::int64_t reported_second_ = -1;
};

class PhysicsStep final : public lockstep::StepCore<PhysicsInputs, PhysicsOutputs> {
 public:
  PhysicsStep(PhysicsCore& core, ProgressReporter& progress) : core_(core), progress_(progress) {}

  PhysicsOutputs step(lockstep::TickIndex k, const PhysicsInputs& inputs) override;
  // The rows tick k owes, written while the others work on its state.
  void after_send() override;

  // Physics' last step is one past the core's last tick (it integrates nothing, it records).
  lockstep::TickIndex last_step() const { return core_.last_tick() + 1; }

 private:
  PhysicsCore& core_;
  ProgressReporter& progress_;
  bool pending_ = false;       // a begin_tick whose rows are not written yet
  double previous_t_s_ = 0.0;  // [s] t of the last begin_tick
};

}  // namespace shoal::physics
