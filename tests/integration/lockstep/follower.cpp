// shoal-test-follower: the agent side of the lockstep probe. For each Tick{k} it waits for
// every live follower's AgentOutput{k-1} (the channel's pattern), computes its own output from
// its random stream and those outputs, and publishes AgentOutput{k}. It records every sample
// it used, so a test can check that each arrived once and in tick order.
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include <optional>
#include <vector>

#include "probe.hpp"
#include "shoal/common/lockstep_dds.hpp"
#include "shoal/common/logging.hpp"
#include "shoal/common/process_options.hpp"
#include "shoal/common/run_recorder.hpp"

using namespace shoal;

int main(int argc, char** argv) {
  CLI::App app{"lockstep probe follower"};
  ProcessOptions options;
  int replica = 0;
  int followers = 6;
  uint64_t seed = 1;
  app.add_option("--replica", replica, "replica index (producer id = replica + 1)")->required();
  add_process_options(app, options, "");
  app.add_option("--followers", followers, "number of followers")->check(CLI::Range(1, 60));
  bool independent = false;
  app.add_option("--seed", seed, "seed of the random stream");
  app.add_flag("--independent", independent,
               "answer each Tick at once without waiting for the others' outputs (the bare barrier round trip)");
  CLI11_PARSE(app, argc, argv);
  if (options.name.empty()) options.name = probe::follower_name(replica);
  init_logging(options.name, options.run_dir);
  const lockstep::ProducerId id = probe::follower_id(replica);

  try {
    dds::Participant participant(options.domain_id);
    dds::Topic<shoal_msg_Tick> tick_topic(participant);
    dds::Topic<shoal_msg_AgentOutput> output_topic(participant);
    dds::Reader<shoal_msg_Tick> ticks(participant, tick_topic, dds::Qos::lockstep());
    // In the bare mode nobody reads the others' outputs: no reader, so no history to fill.
    std::optional<dds::Reader<shoal_msg_AgentOutput>> outputs;
    if (!independent) outputs.emplace(participant, output_topic, dds::Qos::lockstep());
    dds::Writer<shoal_msg_AgentOutput> output_writer(participant, output_topic, dds::Qos::lockstep());
    lockstep::Roster roster(participant);
    lockstep::DropLedger ledger;
    lockstep::ExitMonitor exits(participant, roster, ledger);
    const auto watchdog = options.watchdog();
    lockstep::Barrier<shoal_msg_Tick> tick_barrier(participant, ticks, nullptr, {"Tick", watchdog});
    std::optional<lockstep::Barrier<shoal_msg_AgentOutput>> output_barrier;
    if (outputs) output_barrier.emplace(participant, *outputs, &exits, lockstep::BarrierOptions{"AgentOutput", watchdog});

    lockstep::StartGate gate(participant, options.name, id, "follower");
    const auto n = static_cast<uint32_t>(followers);
    gate.expect(ticks, 1);
    if (outputs) gate.expect(*outputs, n);                // every follower's writer, this one's included
    gate.expect(output_writer, outputs ? n + 1 : 1);      // the leader's reader (and every follower's)
    gate.announce_ready(watchdog);

    RunRecorder recorder(options.run_dir);
    auto& records = recorder.table(options.name, {"k", "producer", "value"});
    probe::FollowerCore core(seed, id);
    std::vector<double> previous;
    for (lockstep::TickIndex k = 0;; ++k) {
      auto tick_result = tick_barrier.wait(k, lockstep::LiveSet{0});
      const shoal_msg_Tick& tick = *tick_result.samples.front();
      const lockstep::LiveSet live(dds::sequence_view(tick.live));
      previous.clear();
      if (k > 0 && output_barrier) {
        for (const auto& output : output_barrier->wait(k - 1, live).samples) {
          const double value = output->thrust._buffer[0];
          records.row(k - 1, output->id, value);
          previous.push_back(value);
        }
      }
      double value = core.step(previous);
      shoal_msg_AgentOutput out{};
      out.id = id;
      out.k = k;
      dds::point_sequence(out.thrust, std::span<double>(&value, 1));
      output_writer.write(out);
      recorder.on_time(tick.t);
      if (tick.last) break;
    }
    recorder.flush();
    return !output_barrier || output_barrier->duplicates() == 0 ? 0 : 1;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
}
