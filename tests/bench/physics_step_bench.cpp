// Physics alone, one core: wall time per simulated second for the default 4-vehicle scene
// (four arms welded to the object, hydrodynamics on every body, the default obstacle, zero
// thrust), at the default substep (run.substep_s, 5 ms: the convergence test's choice) and at
// 2 ms and 1 ms (issue 3; target at least 50x faster than real time at the default).
#include <benchmark/benchmark.h>

#include <cmath>

#include "shoal/physics_server/world.hpp"

namespace {

using namespace shoal;

// state.range(0): substep in µs.
void BM_PhysicsSimulatedSecond(benchmark::State& state) {
  const double substep_s = static_cast<double>(state.range(0)) * 1e-6;
  const Scenario scenario =
      load_scenario_from_string("name: bench\nrun:\n  substep_s: " + std::to_string(substep_s) + "\n", "bench");
  physics::World world(scenario);
  const int steps_per_second = static_cast<int>(std::lround(1.0 / substep_s));
  for (auto _ : state) world.step(steps_per_second);
  state.counters["real_time_factor"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.SetLabel("substep " + std::to_string(state.range(0)) + " us");
}
const int kDefaultSubstepUs = static_cast<int>(std::lround(RunConfig{}.substep_s * 1e6));
BENCHMARK(BM_PhysicsSimulatedSecond)
    ->Arg(kDefaultSubstepUs)
    ->Arg(2000)
    ->Arg(1000)
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);

}  // namespace

BENCHMARK_MAIN();
