// The ANN tuner's surrogate (issue 12, "Benchmark"): the exhaustive search over all 4^10 grid
// points on 1 and 2 threads (target <= 1 s on 2 cores; the paper's took 52,380 s), one
// surrogate evaluation through the Eigen evaluator and through FANN's fann_run. A 10-15-1
// network (the paper's h) with seeded random weights; the figures do not depend on them.
#include <benchmark/benchmark.h>

#include <random>

#include "shoal/ann_tuner/fann_network.hpp"
#include "shoal/ann_tuner/grid_search.hpp"
#include "shoal/ann_tuner/training.hpp"

namespace at = shoal::ann_tuner;

namespace {

at::FannNetwork& network() {
  static at::FannNetwork net = [] {
    std::mt19937_64 rng(1);
    at::FannNetwork n(15);
    n.set_weights(at::random_weights(n.weight_count(), 0.5, rng));
    return n;
  }();
  return net;
}

const at::Surrogate& surrogate() {
  static const at::Surrogate s(network().export_weights(), at::table3_input_normalisation(), {2.5, 0.5});
  return s;
}

void BM_ExhaustiveSearch(benchmark::State& state) {
  at::GridSearchOptions o;
  o.l_opt_m = 2.6;
  o.threads = static_cast<unsigned>(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(at::exhaustive_search(surrogate(), o));
  state.counters["points_per_s"] = benchmark::Counter(double(at::kGridSize), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_ExhaustiveSearch)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_SurrogatePredict(benchmark::State& state) {
  const at::ParameterVector v{5, 10, 0.1, 2, 1.5, 0.8, 100, 100, 16, 10};
  for (auto _ : state) benchmark::DoNotOptimize(surrogate().predict(v));
}
BENCHMARK(BM_SurrogatePredict);

void BM_FannRun(benchmark::State& state) {
  double x[at::kParameterCount] = {0.1, -0.2, 0.3, -0.4, 0.5, -0.6, 0.7, -0.8, 0.9, 0.0};
  for (auto _ : state) benchmark::DoNotOptimize(network().run(x));
}
BENCHMARK(BM_FannRun);

}  // namespace

BENCHMARK_MAIN();
