#include "shoal/deploy/inprocess_engine.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <vector>

#include "shoal/common/run_recorder.hpp"
#include "shoal/comms/acoustic_channel.hpp"
#include "shoal/comms/comms_csv.hpp"

namespace shoal::deploy {
namespace {

using lockstep::ProducerId;
using lockstep::TickIndex;

}  // namespace

InprocessResult run_inprocess(const Scenario& scenario, const InprocessOptions& options) {
  const auto started = std::chrono::steady_clock::now();
  const auto wall_s = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  };
  physics::PhysicsCore physics(scenario, options.run_dir);
  comms::AcousticChannel channel(scenario);
  rosv::RosvAgent rosv_agent(scenario);
  std::vector<vehicle::VehicleAgent> vehicles;
  vehicles.reserve(static_cast<std::size_t>(scenario.vehicles.count));
  for (int i = 0; i < scenario.vehicles.count; ++i) vehicles.emplace_back(scenario, i, options.agent);

  std::unique_ptr<RunRecorder> comms_recorder;
  CsvTable* comms_csv = nullptr;
  if (!options.run_dir.empty()) {
    comms_recorder = std::make_unique<RunRecorder>(options.run_dir);
    comms_csv = &comms_recorder->table("comms", comms::comms_csv_columns());
  }

  const auto node_count = static_cast<comms::NodeId>(scenario.vehicles.count + 1);
  const lockstep::LiveSet live = physics.all_producers();
  std::vector<comms::ModemFrame> frames_of_last_tick;
  std::vector<AgentOutputFrame> reports;
  std::int64_t reported_second = -1;
  const auto report_progress = [&](const physics::TickSnapshot& tick) {
    physics::RunProgress progress;
    progress.k = tick.k;
    progress.t_s = tick.t_s;
    progress.last_k = physics.last_tick();
    progress.wall_s = wall_s();
    progress.real_time_factor = progress.wall_s > 0.0 ? tick.t_s / progress.wall_s : 0.0;
    progress.min_clearance_m = physics.min_object_clearance_m();
    if (!options.run_dir.empty()) physics::write_progress(options.run_dir, progress);
    if (options.on_progress) options.on_progress(progress);
  };

  for (TickIndex k = 0; k <= physics.last_tick(); ++k) {
    // 1. physics: sensors and truth at t_k
    const physics::TickSnapshot& tick = physics.begin_tick(k, live);

    // 2. the channel: positions at t_k, the frames of AgentOutput{k−1}
    comms::ChannelInputs channel_inputs;
    channel_inputs.positions = comms::node_positions(tick.bodies, static_cast<int>(node_count));
    channel_inputs.frames = std::move(frames_of_last_tick);
    frames_of_last_tick.clear();
    const comms::ChannelOutputs channel_out = channel.step(k, channel_inputs);
    std::vector<std::vector<comms::Delivery>> deliveries(node_count);
    if (k > 0) {
      for (const comms::ReceiverDeliveries& d : channel_out.deliveries) {
        if (d.dst < node_count) deliveries[d.dst] = d.deliveries;
      }
    }
    if (comms_csv) {
      for (const comms::FrameRecord& record : channel_out.records) comms::write_comms_row(*comms_csv, record);
    }
    for (const comms::FaultEventRecord& event : channel_out.fault_events) {
      physics.record_channel_fault(event.k, event.t_s, std::string(to_string(event.kind)),
                                   static_cast<std::uint32_t>(event.fault_id), event.active, event.description);
    }
    if (comms_recorder && !channel_out.fault_events.empty()) comms_recorder->flush();

    // 3. the agents, in producer order
    reports.clear();
    rosv::RosvInputs rosv_inputs;
    rosv_inputs.sensors = tick.rosv;
    rosv_inputs.deliveries = std::move(deliveries[rosv::kRosvNodeId]);
    const rosv::RosvOutputs rosv_out = rosv_agent.step(k, rosv_inputs);
    reports.push_back(rosv::agent_output(static_cast<double>(k) * scenario.run.tick_s, rosv_out));
    frames_of_last_tick.insert(frames_of_last_tick.end(), rosv_out.frames.begin(), rosv_out.frames.end());
    for (int i = 0; i < scenario.vehicles.count; ++i) {
      vehicle::VehicleInputs inputs;
      inputs.sensors = tick.vehicles[static_cast<std::size_t>(i)];
      inputs.deliveries = std::move(deliveries[static_cast<std::size_t>(i + 1)]);
      const vehicle::VehicleOutputs out = vehicles[static_cast<std::size_t>(i)].step(k, inputs);
      reports.push_back(vehicle::agent_output(static_cast<ProducerId>(i + 1), out));
      frames_of_last_tick.insert(frames_of_last_tick.end(), out.frames.begin(), out.frames.end());
    }

    // 4. physics integrates to t_{k+1}
    const bool last = tick.last;
    const double t_s = tick.t_s;
    const auto second = static_cast<std::int64_t>(std::floor(t_s));
    if (second != reported_second || last) {
      reported_second = second;
      report_progress(tick);
    }
    physics.finish_tick(k, reports);
    if (comms_recorder) comms_recorder->on_time(t_s);
    if (last) break;
  }
  physics.flush();
  if (comms_recorder) comms_recorder->flush();

  InprocessResult result;
  result.ticks = physics.last_tick() + 1;
  result.simulated_s = static_cast<double>(physics.last_tick()) * scenario.run.tick_s;
  result.wall_s = wall_s();
  result.min_object_clearance_m = physics.min_object_clearance_m();
  result.contact_rows = physics.contact_rows();
  spdlog::info("inprocess: {} ticks, {:.1f} s simulated in {:.1f} s wall ({:.1f}x real time)", result.ticks,
               result.simulated_s, result.wall_s, result.simulated_s / std::max(result.wall_s, 1e-9));
  return result;
}

}  // namespace shoal::deploy
