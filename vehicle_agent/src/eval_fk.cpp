#include "shoal/vehicle/eval_fk.hpp"

#include <array>
#include <istream>
#include <iterator>
#include <ostream>

#include "shoal/common/arm_kinematics.hpp"
#include "shoal/vehicle/json_input.hpp"

namespace shoal::vehicle {
namespace {

using namespace json_input;

constexpr std::array<std::string_view, 1> kRequired{"q"};
constexpr std::array<std::string_view, 1> kOptional{"lengths"};

}  // namespace

EvalFkRequest parse_eval_fk_request(std::string_view text) {
  const json root = parse(text);
  require_exact_object(root, "", kRequired, kOptional);
  EvalFkRequest request;
  request.q = vector_n(root.at("q"), "q", 7);
  if (root.contains("lengths")) {
    const Eigen::VectorXd lengths = vector_n(root.at("lengths"), "lengths", 4);
    for (Eigen::Index i = 0; i < 4; ++i) {
      if (!(lengths(i) > 0)) fail(index_key("lengths", static_cast<size_t>(i)), "must be > 0, got " + format_number(lengths(i)));
    }
    request.d1_m = lengths(0);
    request.d3_m = lengths(1);
    request.d5_m = lengths(2);
    request.d7_m = lengths(3);
  }
  return request;
}

Eigen::Isometry3d evaluate_fk(const EvalFkRequest& request) {
  // FK takes any angle: the limits below only satisfy the constructor, they clamp nothing here.
  const ArmKinematics arm(table2_dh(request.d1_m, request.d3_m, request.d5_m, request.d7_m),
                          Vector7d::Constant(-1e9), Vector7d::Constant(1e9), 1.0);
  return arm.end_effector(request.q);
}

std::string format_eval_fk_response(const Eigen::Isometry3d& X_B_EE) {
  nlohmann::ordered_json out = nlohmann::ordered_json::object();
  const Eigen::Vector3d p = X_B_EE.translation();
  out["position"] = {p.x() + 0.0, p.y() + 0.0, p.z() + 0.0};
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  for (int r = 0; r < 3; ++r) {
    rows.push_back({X_B_EE.linear()(r, 0) + 0.0, X_B_EE.linear()(r, 1) + 0.0, X_B_EE.linear()(r, 2) + 0.0});
  }
  out["rotation"] = rows;
  return out.dump();
}

int run_eval_fk(std::istream& in, std::ostream& out, std::ostream& err) {
  const std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  try {
    out << format_eval_fk_response(evaluate_fk(parse_eval_fk_request(text))) << '\n';
    out.flush();
    return 0;
  } catch (const EvalInputError& error) {
    err << "shoal-vehicle eval-fk: " << error.what() << '\n';
    return kExitInvalidInput;
  }
}

}  // namespace shoal::vehicle
