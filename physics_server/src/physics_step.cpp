#include "shoal/physics_server/physics_step.hpp"

#include <cmath>
#include <utility>

namespace shoal::physics {

ProgressReporter::ProgressReporter(std::filesystem::path run_dir, std::function<void(const RunProgress&)> on_progress)
    : run_dir_(std::move(run_dir)), on_progress_(std::move(on_progress)), started_(std::chrono::steady_clock::now()) {}

double ProgressReporter::wall_s() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
}

void ProgressReporter::on_tick(const PhysicsCore& core, lockstep::TickIndex k, double t_s, bool last) {
  const auto second = static_cast<std::int64_t>(std::floor(t_s));
  if (second == reported_second_ && !last) return;
  if (run_dir_.empty() && !on_progress_) return;
  reported_second_ = second;
  RunProgress progress;
  progress.k = k;
  progress.t_s = t_s;
  progress.last_k = core.last_tick();
  progress.wall_s = wall_s();
  progress.real_time_factor = progress.wall_s > 0.0 ? t_s / progress.wall_s : 0.0;
  progress.min_clearance_m = core.min_object_clearance_m();
  if (!run_dir_.empty()) write_progress(run_dir_, progress);
  if (on_progress_) on_progress_(progress);
}

PhysicsOutputs PhysicsStep::step(lockstep::TickIndex k, const PhysicsInputs& inputs) {
  if (k > 0) {
    const lockstep::TickIndex done = k - 1;
    for (const AgentExit& exit : inputs.exits) core_.note_exit_reason(exit.id, exit.reason);
    for (const ChannelFault& fault : inputs.channel_faults) {
      core_.record_channel_fault(fault.k, fault.t_s, fault.kind, fault.fault_id, fault.active, fault.description,
                                 fault.source);
    }
    for (const PhysicsEvent& event : inputs.events) {
      core_.record_event(event.k, event.t_s, event.kind, event.subject, event.description);
    }
    for (const SensorFaultCommand& command : inputs.sensor_commands) core_.command_sensor_fault(command);
    progress_.on_tick(core_, done, previous_t_s_, done == core_.last_tick());
    core_.finish_tick(done, inputs.outputs);
  }
  pending_ = false;
  if (k > core_.last_tick()) {
    core_.flush();
    return nullptr;
  }
  const TickSnapshot& snapshot = core_.begin_tick(k, inputs.live);
  previous_t_s_ = snapshot.t_s;
  pending_ = true;
  return &snapshot;
}

void PhysicsStep::after_send() {
  if (pending_) core_.record_pending();
}

}  // namespace shoal::physics
