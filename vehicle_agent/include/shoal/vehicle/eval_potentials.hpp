#pragma once
// `shoal-vehicle eval-potentials`: a user diagnostic that evaluates one vehicle's potential
// field (potentials.hpp) for a state given as JSON on stdin and prints each term's force as
// JSON on stdout (issue 4, "Diagnostics for users").
//
// Input, one JSON object, every key required and no other key allowed:
//   {"params": {"R", "ks", "kp", "dc", "kc", "ws_min", "ws_max", "kws", "kra", "d_o", "k_o"},
//    "state":  {"self": [x,y,z], "goal": [x,y,z], "peers": [[x,y,z], ...],
//               "arm_base": [x,y,z], "ee": [x,y,z], "obstacles": [[x,y,z], ...]}}
// params are eq. 19's (ws_max is WS) plus WS_min, in SI units; R, dc, ws_min, ws_max and d_o
// are > 0, ws_min < ws_max, the six gains >= 0. state is in W [m]: `self` is the vehicle η_i,
// `goal` G_d, `peers` the other vehicles (may be empty), `arm_base` and `ee` give the workspace
// and arm-collision distance p_B − p_EE, `obstacles` the sensed obstacle points (may be empty).
// Every number is finite.
//
// Output, one line:
//   {"swarm": [x,y,z], "polygon": [...], "collision": [...], "workspace": [...],
//    "arm_collision": [...], "obstacle": [...], "total": [...]}
// each the force on the vehicle in W [N].
//
// Invalid input (not JSON, a missing, unknown or repeated key, a wrong type, a number that is
// not finite, a value out of range, a vector without 3 elements, nesting deeper than any valid
// input), or input whose forces overflow a double, gives exit code 2, nothing on stdout and one
// line on stderr that names the key (or the force term), e.g.
//   shoal-vehicle eval-potentials: params.ks: must be >= 0, got -1
//   shoal-vehicle eval-potentials: state.peers[1][2]: must be a finite number, got 1e999
#include <Eigen/Core>

#include <iosfwd>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "shoal/common/scenario.hpp"
#include "shoal/common/exit_codes.hpp"
#include "shoal/vehicle/potentials.hpp"

namespace shoal::vehicle {

// Input the diagnostic refuses. what() is one line, "<key>: <problem>", where key is a path
// such as `params.R` or `state.peers[1][2]` (`(input)` when the text is not JSON at all).
class EvalInputError : public std::runtime_error {
 public:
  EvalInputError(const std::string& key, const std::string& problem)
      : std::runtime_error(key + ": " + problem), key_(key) {}
  const std::string& key() const { return key_; }

 private:
  std::string key_;
};

// A parsed and validated eval-potentials input.
struct EvalPotentialsRequest {
  PotentialParams params;
  double ws_min_m = 0.3;
  Eigen::Vector3d p_W_V = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_W_Gd = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> p_W_peers;
  Eigen::Vector3d p_W_B = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_W_EE = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> p_W_obstacles;

  // A view of this request for PotentialField; valid while the request lives.
  PotentialInputs inputs() const;
};

// Parses and validates the input text; throws EvalInputError.
EvalPotentialsRequest parse_eval_potentials_request(std::string_view text);

// The output line (without the newline); throws EvalInputError naming the term when a force
// is not finite (the input's magnitudes overflow a double).
std::string format_eval_potentials_response(const PotentialForces& forces);

// The whole subcommand: reads all of `in`, writes the output line to `out` and returns 0, or
// writes one line to `err` and returns kExitInvalidInput. Never writes to `out` on failure.
int run_eval_potentials(std::istream& in, std::ostream& out, std::ostream& err);

// `eval-potentials --lines`: many inputs, one JSON object per line of `in`, each answered by
// its output line as soon as it is read (blank lines are skipped), so a plot of a whole grid is
// one process rather than one per point (deploy/plot_potentials.py). The first invalid line
// ends it: one line on `err` naming that line's number and the key, kExitInvalidInput; the
// lines before it have been answered.
int run_eval_potentials_lines(std::istream& in, std::ostream& out, std::ostream& err);

}  // namespace shoal::vehicle
