// shoal-test-leader: the physics side of the lockstep probe. Publishes Tick{k, live, last},
// waits for every live follower's AgentOutput{k} and records them; a follower whose process
// exited (ProcessExit) leaves the live set from the next Tick on.
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include <chrono>
#include <fstream>
#include <vector>

#include "probe.hpp"
#include "shoal/common/lockstep_dds.hpp"
#include "shoal/common/logging.hpp"
#include "shoal/common/process_options.hpp"
#include "shoal/common/run_recorder.hpp"

using namespace shoal;

int main(int argc, char** argv) {
  CLI::App app{"lockstep probe leader"};
  ProcessOptions options;
  add_process_options(app, options, "leader");
  int followers = 6;
  uint32_t ticks = 2000;
  std::string timing_file;
  app.add_option("--followers", followers, "number of followers")->check(CLI::Range(1, 60));
  app.add_option("--ticks", ticks, "ticks to run")->check(CLI::PositiveNumber);
  app.add_option("--timing", timing_file,
                 "per-tick barrier round trips [ns, wall clock] (default: <run-dir>/barrier_roundtrip_ns.txt)");
  CLI11_PARSE(app, argc, argv);
  init_logging(options.name, options.run_dir);

  try {
    dds::Participant participant(options.domain_id);
    dds::Topic<shoal_msg_Tick> tick_topic(participant);
    dds::Topic<shoal_msg_AgentOutput> output_topic(participant);
    dds::Writer<shoal_msg_Tick> tick_writer(participant, tick_topic, dds::Qos::lockstep());
    dds::Reader<shoal_msg_AgentOutput> outputs(participant, output_topic, dds::Qos::lockstep());
    lockstep::Roster roster(participant);
    lockstep::DropLedger ledger;
    lockstep::ExitMonitor exits(participant, roster, ledger);
    const auto watchdog = options.watchdog();
    lockstep::Barrier<shoal_msg_AgentOutput> barrier(participant, outputs, &exits, {"AgentOutput", watchdog});

    // Step 0: the start gate.
    lockstep::StartGate gate(participant, options.name, lockstep::ProducerId{0}, "leader");
    gate.expect(tick_writer, static_cast<uint32_t>(followers));
    gate.expect(outputs, static_cast<uint32_t>(followers));
    gate.announce_ready(watchdog);
    std::vector<std::string> names{options.name};
    std::vector<lockstep::ProducerId> ids;
    for (int r = 0; r < followers; ++r) {
      names.push_back(probe::follower_name(r));
      ids.push_back(probe::follower_id(r));
    }
    gate.wait_for(names, watchdog);
    spdlog::info("start gate passed: {} followers", followers);

    RunRecorder recorder(options.run_dir);
    auto& records = recorder.table("leader", {"k", "live", "producer", "value"});
    std::vector<int64_t> round_trips_ns;
    round_trips_ns.reserve(ticks);
    lockstep::LiveSet live(ids);
    for (uint32_t k = 0; k < ticks; ++k) {
      shoal_msg_Tick tick{};
      tick.k = k;
      tick.t = k * probe::kTickS;
      tick.last = (k + 1 == ticks);
      dds::point_sequence(tick.live, std::span<const uint16_t>(live.ids()));
      const auto sent = std::chrono::steady_clock::now();
      tick_writer.write(tick);
      auto result = barrier.wait(k, live);
      round_trips_ns.push_back((std::chrono::steady_clock::now() - sent).count());
      for (const auto& output : result.samples) {
        records.row(k, live.size(), output->id, output->thrust._length > 0 ? output->thrust._buffer[0] : -1.0);
      }
      for (lockstep::ProducerId dead : result.exited) {
        live.erase(dead);
        spdlog::warn("tick {}: {} left; live set from tick {} is {}", k, exits.describe(dead), k + 1, live.to_string());
      }
      recorder.on_time(tick.t);
    }
    recorder.flush();
    // Wall-clock figures: kept apart from the deterministic records.
    std::ofstream timing(timing_file.empty() ? options.run_dir / "barrier_roundtrip_ns.txt" : std::filesystem::path(timing_file));
    for (int64_t ns : round_trips_ns) timing << ns << "\n";
    spdlog::info("ran {} ticks; {} duplicates, {} stale samples refused", ticks, barrier.duplicates(), barrier.stale());
    return barrier.duplicates() == 0 ? 0 : 1;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
}
