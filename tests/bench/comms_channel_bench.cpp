// Acoustic channel core in-process: (frame, receiver) decisions per second (issue 5,
// "Benchmark"; target >= 1,000,000/s). One iteration is one AcousticChannel::step; the
// `decisions` counter is the rate of settled (frame, receiver) fates. Inputs are made before
// the timed loop and reused, so only the channel is measured.
//
//   BM_IdealEveryNodeEveryTick/<vehicles>  every node sends one 32-byte frame per tick on
//       `ideal`: N·(N−1) decisions a tick, the most the core can be asked.
//   BM_NanomodemBusy/<vehicles>  nanomodem_640 with 10 % loss, each node asking for a 16-byte
//       frame in 1 tick out of 10 (more than its modem carries: queues, overflows, collisions,
//       half-duplex), positions moving every tick.
#include <benchmark/benchmark.h>

#include <random>
#include <string>
#include <vector>

#include "shoal/common/scenario.hpp"
#include "shoal/comms/acoustic_channel.hpp"

namespace {

using shoal::comms::AcousticChannel;
using shoal::comms::ChannelInputs;
using shoal::comms::ModemFrame;
using shoal::comms::NodeId;

// A swarm of `vehicles` (grasp points on a grid on the object's top) on `profile`.
shoal::Scenario swarm(int vehicles, const std::string& comms) {
  std::string yaml = "seed: 1\nvehicles: {count: " + std::to_string(vehicles) + "}\n";
  yaml += "object:\n  connection_points:\n";
  for (int i = 0; i < vehicles; ++i) {
    const double x = -1.5 + 3.0 * (i % 4) / 3.0;
    const double y = -1.0 + 2.0 * (i / 4) / 3.0;
    yaml += "    - {position_m: [" + std::to_string(x) + ", " + std::to_string(y) + ", -0.15]}\n";
  }
  yaml += "comms: " + comms + "\n";
  return shoal::load_scenario_from_string(yaml, "bench.yaml");
}

// `ticks` inputs to cycle through: nodes within 400 m, moving; frames per `send_probability`.
std::vector<ChannelInputs> make_inputs(int nodes, int ticks, double send_probability, int bytes,
                                       bool move) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> coordinate(-200.0, 200.0);
  std::bernoulli_distribution sends(send_probability);
  std::vector<ChannelInputs> inputs(static_cast<std::size_t>(ticks));
  std::vector<Eigen::Vector3d> p(static_cast<std::size_t>(nodes));
  for (auto& position : p) position = {coordinate(rng), coordinate(rng), 10.0};
  std::uint32_t seq = 0;
  for (ChannelInputs& in : inputs) {
    for (int n = 0; n < nodes; ++n) {
      if (move) p[n] += Eigen::Vector3d(0.01 * coordinate(rng), 0.01 * coordinate(rng), 0.0);
      in.positions.push_back({static_cast<NodeId>(n), p[n]});
      if (sends(rng)) {
        ModemFrame frame{.src = static_cast<NodeId>(n),
                         .dst = shoal::comms::kBroadcast,
                         .seq = seq++,
                         .payload = std::vector<std::uint8_t>(bytes, 0x5A)};
        in.frames.push_back(std::move(frame));
      }
    }
  }
  return inputs;
}

void run(benchmark::State& state, const shoal::Scenario& scenario,
         const std::vector<ChannelInputs>& inputs) {
  AcousticChannel channel(scenario);
  shoal::lockstep::TickIndex k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(channel.step(k, inputs[k % inputs.size()]));
    ++k;
  }
  state.counters["decisions"] = benchmark::Counter(
      static_cast<double>(channel.counters().decisions()), benchmark::Counter::kIsRate);
  state.counters["decisions_per_tick"] =
      static_cast<double>(channel.counters().decisions()) / static_cast<double>(k);
}

void BM_IdealEveryNodeEveryTick(benchmark::State& state) {
  const int vehicles = static_cast<int>(state.range(0));
  const shoal::Scenario scenario = swarm(vehicles, "{profile: ideal}");
  run(state, scenario, make_inputs(vehicles + 1, 1000, 1.0, 32, false));
}
BENCHMARK(BM_IdealEveryNodeEveryTick)->Arg(4)->Arg(16);

void BM_NanomodemBusy(benchmark::State& state) {
  const int vehicles = static_cast<int>(state.range(0));
  const shoal::Scenario scenario = swarm(vehicles, "{profile: nanomodem_640, loss: 0.1}");
  run(state, scenario, make_inputs(vehicles + 1, 5000, 0.1, 16, true));
}
BENCHMARK(BM_NanomodemBusy)->Arg(4)->Arg(16);

}  // namespace

BENCHMARK_MAIN();
