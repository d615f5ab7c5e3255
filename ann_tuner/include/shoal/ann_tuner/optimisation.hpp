#pragma once
// Direct optimisation past the paper (issue 12): NLopt's BOBYQA (derivative-free, bound
// constrained) minimises delta = |l - l_opt| over Table 3's continuous ranges, once on the
// surrogate and once on the simulator through a callback, within an evaluation budget. The
// search runs on the unit cube (each parameter's range mapped to [0, 1]) from a given start.
//
// A simulation that fails, never passes the obstacle, or collides scores delta = the stated
// penalty (default 10 m, above any delta of a run that passes on the paper's geometry), so
// the optimiser steers away from it without the objective becoming undefined.
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "shoal/ann_tuner/parameter_space.hpp"

namespace shoal::ann_tuner {

struct OptimisationOptions {
  double l_opt_m = 2.6;              // [m] eq. 22
  std::size_t max_evaluations = 100; // the budget; >= 1
  double initial_step = 0.25;        // BOBYQA's initial trust radius on the unit cube, (0, 0.5]
  double x_tolerance = 1e-4;         // relative, on the unit cube
  double failed_run_penalty_m = 10.0;
  std::string algorithm = "bobyqa";  // bobyqa | cobyla
};

// One evaluation's outcome: l when the run measured it safely, else nullopt (penalised).
struct Evaluation {
  ParameterVector values{};
  std::optional<double> l_m;
  double delta_m = 0.0;  // |l - l_opt| or the penalty
  std::string note;      // e.g. the failed run's status
};

struct OptimisationResult {
  ParameterVector best{};
  double best_delta_m = 0.0;
  std::vector<Evaluation> history;  // in evaluation order
  std::string stop_reason;          // NLopt's result code
};

// What the optimiser calls: l for a parameter vector, or nullopt with a note for a failure.
using LFunction = std::function<std::optional<double>(const ParameterVector&, std::string& note)>;

OptimisationResult minimise_delta(const LFunction& l_of, const ParameterVector& start,
                                  const OptimisationOptions& options);

}  // namespace shoal::ann_tuner
