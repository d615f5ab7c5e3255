#pragma once
// `shoal-vehicle eval-fk`: a user diagnostic that prints the end-effector pose of one arm in
// its base frame B by Table 2's standard DH (issue 4, "Diagnostics for users").
//
// Input, one JSON object:  {"q": [7 joint angles, rad], "lengths": [d1, d3, d5, d7]}
// ("lengths" [m] is optional, default 0.3 each, every one > 0; angles finite, not limited).
// Output, one line:        {"position": [x, y, z], "rotation": [[r00, r01, r02], [...], [...]]}
// i.e. p_B_EE [m] and R_B_EE (rows). Invalid input gives exit code 2, nothing on stdout and one
// line on stderr naming the key, as eval-potentials does.
#include <Eigen/Geometry>

#include <iosfwd>
#include <string>
#include <string_view>

#include "shoal/common/exit_codes.hpp"
#include "shoal/common/scenario.hpp"

namespace shoal::vehicle {

struct EvalFkRequest {
  Vector7d q = Vector7d::Zero();  // [rad]
  double d1_m = 0.3, d3_m = 0.3, d5_m = 0.3, d7_m = 0.3;
};

// Parses and validates the input text; throws EvalInputError.
EvalFkRequest parse_eval_fk_request(std::string_view text);
// X_B_EE of the request by Table 2.
Eigen::Isometry3d evaluate_fk(const EvalFkRequest& request);
std::string format_eval_fk_response(const Eigen::Isometry3d& X_B_EE);
// stdin → stdout; returns 0, or kExitInvalidInput after one line on err.
int run_eval_fk(std::istream& in, std::ostream& out, std::ostream& err);

}  // namespace shoal::vehicle
