#include "shoal/vehicle/eval_potentials.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <istream>
#include <iterator>
#include <optional>
#include <ostream>
#include <span>
#include <utility>

#include "shoal/common/yaml_reader.hpp"  // Range, format_number
#include "shoal/vehicle/json_input.hpp"

namespace shoal::vehicle {
namespace {

using nlohmann::json;

using namespace json_input;

constexpr std::array<std::string_view, 2> kTopKeys{"params", "state"};
constexpr std::array<std::string_view, 11> kParamKeys{
    "R", "ks", "kp", "dc", "kc", "ws_min", "ws_max", "kws", "kra", "d_o", "k_o"};
constexpr std::array<std::string_view, 6> kStateKeys{"self",     "goal", "peers",
                                                     "arm_base", "ee",   "obstacles"};

void read_params(const json& params, EvalPotentialsRequest& request) {
  require_exact_object(params, "params", kParamKeys);
  const auto length = [&](std::string_view name) {
    return number_in(params.at(std::string(name)), child_key("params", name), Range::positive());
  };
  const auto gain = [&](std::string_view name) {
    return number_in(params.at(std::string(name)), child_key("params", name), Range::non_negative());
  };
  PotentialParams& p = request.params;
  p.R = length("R");
  p.k_s = gain("ks");
  p.k_p = gain("kp");
  p.d_c = length("dc");
  p.k_c = gain("kc");
  request.ws_min_m = length("ws_min");
  p.ws_max = length("ws_max");
  p.k_ws = gain("kws");
  p.k_ra = gain("kra");
  p.d_o = length("d_o");
  p.k_o = gain("k_o");
  // As the scenario loader: WS_min >= WS_max leaves the arm no workspace.
  if (request.ws_min_m >= p.ws_max) {
    fail("params.ws_min", "must be < params.ws_max (" + format_number(p.ws_max) + "), got " +
                              format_number(request.ws_min_m));
  }
}

void read_state(const json& state, EvalPotentialsRequest& request) {
  require_exact_object(state, "state", kStateKeys);
  request.p_W_V = vector3(state.at("self"), "state.self");
  request.p_W_Gd = vector3(state.at("goal"), "state.goal");
  request.p_W_peers = vector3_list(state.at("peers"), "state.peers");
  request.p_W_B = vector3(state.at("arm_base"), "state.arm_base");
  request.p_W_EE = vector3(state.at("ee"), "state.ee");
  request.p_W_obstacles = vector3_list(state.at("obstacles"), "state.obstacles");
}

}  // namespace

PotentialInputs EvalPotentialsRequest::inputs() const {
  return PotentialInputs{.p_W_V = p_W_V,
                         .p_W_Gd = p_W_Gd,
                         .p_W_peers = p_W_peers,
                         .p_W_B = p_W_B,
                         .p_W_EE = p_W_EE,
                         .p_W_obstacles = p_W_obstacles};
}

EvalPotentialsRequest parse_eval_potentials_request(std::string_view text) {
  const json root = parse(text);
  require_exact_object(root, "", kTopKeys);
  EvalPotentialsRequest request;
  read_params(root.at("params"), request);
  read_state(root.at("state"), request);
  return request;
}

std::string format_eval_potentials_response(const PotentialForces& forces) {
  const std::pair<const char*, const Eigen::Vector3d*> terms[] = {
      {"swarm", &forces.swarm},         {"polygon", &forces.polygon},
      {"collision", &forces.collision}, {"workspace", &forces.workspace},
      {"arm_collision", &forces.arm_collision}, {"obstacle", &forces.obstacle},
      {"total", &forces.total}};
  nlohmann::ordered_json out = nlohmann::ordered_json::object();
  for (const auto& [name, force] : terms) {
    if (!force->allFinite()) {
      fail(name, "the force is not finite: the input's distances or gains overflow a double");
    }
    // + 0.0 turns −0 into 0, so a zero force prints as 0.0.
    out[name] = {force->x() + 0.0, force->y() + 0.0, force->z() + 0.0};
  }
  return out.dump();
}

int run_eval_potentials(std::istream& in, std::ostream& out, std::ostream& err) {
  const std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  try {
    const EvalPotentialsRequest request = parse_eval_potentials_request(text);
    const PotentialField field(request.params, request.ws_min_m);
    out << format_eval_potentials_response(field.forces(request.inputs())) << '\n';
    out.flush();
    return 0;
  } catch (const EvalInputError& error) {
    err << "shoal-vehicle eval-potentials: " << error.what() << '\n';
    return kExitInvalidInput;
  }
}

int run_eval_potentials_lines(std::istream& in, std::ostream& out, std::ostream& err) {
  std::string line;
  for (std::size_t number = 1; std::getline(in, line); ++number) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    try {
      const EvalPotentialsRequest request = parse_eval_potentials_request(line);
      const PotentialField field(request.params, request.ws_min_m);
      out << format_eval_potentials_response(field.forces(request.inputs())) << '\n';
      out.flush();  // the caller may wait for each answer before it writes the next line
    } catch (const EvalInputError& error) {
      err << "shoal-vehicle eval-potentials: line " << number << ": " << error.what() << '\n';
      return kExitInvalidInput;
    }
  }
  return 0;
}

}  // namespace shoal::vehicle
