#include "shoal/ann_tuner/optimisation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlopt.hpp>
#include <stdexcept>

namespace shoal::ann_tuner {
namespace {

ParameterVector from_unit(const std::vector<double>& u) {
  ParameterVector x{};
  for (std::size_t p = 0; p < kParameterCount; ++p) {
    const Parameter& parameter = parameters()[p];
    x[p] = parameter.min() + std::clamp(u[p], 0.0, 1.0) * (parameter.max() - parameter.min());
  }
  return x;
}

std::vector<double> to_unit(const ParameterVector& x) {
  std::vector<double> u(kParameterCount);
  for (std::size_t p = 0; p < kParameterCount; ++p) {
    const Parameter& parameter = parameters()[p];
    u[p] = (x[p] - parameter.min()) / (parameter.max() - parameter.min());
  }
  return u;
}

const char* result_text(nlopt::result r) {
  switch (r) {
    case nlopt::SUCCESS: return "success";
    case nlopt::STOPVAL_REACHED: return "stopval reached";
    case nlopt::FTOL_REACHED: return "ftol reached";
    case nlopt::XTOL_REACHED: return "xtol reached";
    case nlopt::MAXEVAL_REACHED: return "evaluation budget reached";
    case nlopt::MAXTIME_REACHED: return "time limit reached";
    default: return "stopped";
  }
}

struct Context {
  const LFunction* l_of;
  const OptimisationOptions* options;
  OptimisationResult* result;
};

double objective(const std::vector<double>& u, std::vector<double>& gradient, void* data) {
  auto* c = static_cast<Context*>(data);
  if (!gradient.empty()) throw std::logic_error("a derivative-free algorithm asked for a gradient");
  if (c->result->history.size() >= c->options->max_evaluations) throw nlopt::forced_stop();
  Evaluation e;
  e.values = from_unit(u);
  e.l_m = (*c->l_of)(e.values, e.note);
  e.delta_m = e.l_m ? std::abs(*e.l_m - c->options->l_opt_m) : c->options->failed_run_penalty_m;
  c->result->history.push_back(e);
  if (c->result->history.size() == 1 || e.delta_m < c->result->best_delta_m) {
    c->result->best = e.values;
    c->result->best_delta_m = e.delta_m;
  }
  return e.delta_m;
}

}  // namespace

OptimisationResult minimise_delta(const LFunction& l_of, const ParameterVector& start,
                                  const OptimisationOptions& options) {
  if (options.max_evaluations < 1) throw std::invalid_argument("the budget must be at least one evaluation");
  check_in_range(start, "the optimiser's start");
  nlopt::algorithm algorithm;
  if (options.algorithm == "bobyqa") algorithm = nlopt::LN_BOBYQA;
  else if (options.algorithm == "cobyla") algorithm = nlopt::LN_COBYLA;
  else throw std::invalid_argument("unknown algorithm " + options.algorithm + " (bobyqa | cobyla)");
  nlopt::opt opt(algorithm, kParameterCount);
  opt.set_lower_bounds(std::vector<double>(kParameterCount, 0.0));
  opt.set_upper_bounds(std::vector<double>(kParameterCount, 1.0));
  opt.set_initial_step(options.initial_step);
  opt.set_xtol_rel(options.x_tolerance);
  opt.set_maxeval(static_cast<int>(options.max_evaluations));
  OptimisationResult result;
  Context context{&l_of, &options, &result};
  opt.set_min_objective(objective, &context);
  std::vector<double> u = to_unit(start);
  double value = 0.0;
  try {
    result.stop_reason = result_text(opt.optimize(u, value));
  } catch (const nlopt::forced_stop&) {
    result.stop_reason = "evaluation budget reached";
  } catch (const nlopt::roundoff_limited&) {
    result.stop_reason = "roundoff limited";
  }
  if (result.history.empty()) throw std::runtime_error("the optimiser evaluated nothing");
  return result;
}

}  // namespace shoal::ann_tuner
