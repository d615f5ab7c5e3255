// `shoal-vehicle eval-potentials`: known inputs against hand-computed forces, every kind of
// invalid input refused with exit code 2 and its key, in-process and through the binary.
#include "shoal/vehicle/eval_potentials.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sys/wait.h>

#include <cstdio>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "eval_potentials_test_support.hpp"
#include "test_support.hpp"

namespace shoal::vehicle {
namespace {

using nlohmann::json;
using test_support::EvalRun;
using test_support::run_binary;
using test_support::run_in_process;
using test_support::valid_input;

// Each output term as [x, y, z].
std::vector<double> term(const json& output, const char* name) {
  return output.at(name).get<std::vector<double>>();
}

void expect_vector(const json& output, const char* name, std::vector<double> expected) {
  const std::vector<double> actual = term(output, name);
  ASSERT_EQ(actual.size(), 3u) << name;
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(actual[i], expected[i], 1e-12 * std::max(1.0, std::abs(expected[i])))
        << name << "[" << i << "]";
  }
}

class EvalPotentialsTest : public shoal::test::ShoalTest {};

// eq. 24's parameters; the vehicle at the origin. By hand (d̂ = d/|d|):
//   swarm:     d = self − goal = (−8, 0, 0), |d| = 8 >= R = 5:
//              −10·(8 − 5)²·(−1, 0, 0) = (90, 0, 0)
//   polygon:   peer (0, 1, 0): d = (0, −1, 0), |d| = 1 < 2R: 0.1·(1 − 1/100) = 0.099 → (0, −0.099, 0);
//              peer (0, 0, 20): |d| = 20 >= 10 → 0
//   collision: peer (0, 1, 0): 1 < d_c = 2: 1.5·(1 − 1/4) = 1.125 → (0, −1.125, 0); far peer 0
//   workspace: d = arm_base − ee = (−1, 0, 0), |d| = 1 >= 0.8: −99.5·0.2²·(−1, 0, 0) = (3.98, 0, 0)
//   arm coll.: |d| = 1 >= ws_min = 0.3 → 0
//   obstacle:  point (0, 0, 10): d = (0, 0, −10), 10 < 16: 10·(1/100 − 1/256) = 0.0609375
//              → (0, 0, −0.0609375); point (30, 0, 0): |d| = 30 >= 16 → 0
//   total:     (93.98, −1.224, −0.0609375)
TEST_F(EvalPotentialsTest, KnownInputGivesTheHandComputedForces) {
  const EvalRun run = run_in_process(valid_input().dump());
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(run.err, "");
  ASSERT_EQ(run.out.back(), '\n');
  EXPECT_EQ(run.out.find('\n'), run.out.size() - 1) << "one line";
  const json output = json::parse(run.out);
  expect_vector(output, "swarm", {90.0, 0.0, 0.0});
  expect_vector(output, "polygon", {0.0, -0.099, 0.0});
  expect_vector(output, "collision", {0.0, -1.125, 0.0});
  expect_vector(output, "workspace", {3.98, 0.0, 0.0});
  expect_vector(output, "arm_collision", {0.0, 0.0, 0.0});
  expect_vector(output, "obstacle", {0.0, 0.0, -0.0609375});
  expect_vector(output, "total", {93.98, -1.224, -0.0609375});
}

// The end-effector folded back to 0.2 m from the base, nothing else active:
//   arm coll.: d = (−0.2, 0, 0): 100.5·(1/0.04 − 1/0.09) = 100.5·125/9 = 1395.8333… → along −x
TEST_F(EvalPotentialsTest, ArmCollisionPushesTheVehicleOffItsEndEffector) {
  json input = valid_input();
  input["state"]["goal"] = {1, 0, 0};
  input["state"]["peers"] = json::array();
  input["state"]["obstacles"] = json::array();
  input["state"]["ee"] = {0.7, 0, 0};
  const EvalRun run = run_in_process(input.dump());
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const json output = json::parse(run.out);
  const double f = 100.5 * 125.0 / 9.0;
  expect_vector(output, "arm_collision", {-f, 0.0, 0.0});
  expect_vector(output, "total", {-f, 0.0, 0.0});
  for (const char* zero : {"swarm", "polygon", "collision", "workspace", "obstacle"}) {
    expect_vector(output, zero, {0.0, 0.0, 0.0});
  }
}

TEST_F(EvalPotentialsTest, OutputHasTheSevenTermsInTheIssuesOrder) {
  const EvalRun run = run_in_process(valid_input().dump());
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::ordered_json output = nlohmann::ordered_json::parse(run.out);
  std::vector<std::string> keys;
  for (const auto& item : output.items()) keys.push_back(item.key());
  EXPECT_EQ(keys, (std::vector<std::string>{"swarm", "polygon", "collision", "workspace",
                                            "arm_collision", "obstacle", "total"}));
  // Zero forces print as 0.0, never -0.0.
  EXPECT_EQ(run.out.find("-0.0,"), std::string::npos) << run.out;
}

TEST_F(EvalPotentialsTest, EveryKeyReachesItsField) {
  json input = valid_input();
  input["params"] = {{"R", 1.5},   {"ks", 2.5},   {"kp", 3.5},     {"dc", 4.5},
                     {"kc", 5.5},  {"ws_min", 0.25}, {"ws_max", 6.5}, {"kws", 7.5},
                     {"kra", 8.5}, {"d_o", 9.5},  {"k_o", 10.5}};
  input["state"] = {{"self", {1, 2, 3}},     {"goal", {4, 5, 6}},   {"peers", {{7, 8, 9}}},
                    {"arm_base", {10, 11, 12}}, {"ee", {13, 14, 15}}, {"obstacles", json::array()}};
  const EvalPotentialsRequest r = parse_eval_potentials_request(input.dump());
  EXPECT_EQ(r.params.R, 1.5);
  EXPECT_EQ(r.params.k_s, 2.5);
  EXPECT_EQ(r.params.k_p, 3.5);
  EXPECT_EQ(r.params.d_c, 4.5);
  EXPECT_EQ(r.params.k_c, 5.5);
  EXPECT_EQ(r.ws_min_m, 0.25);
  EXPECT_EQ(r.params.ws_max, 6.5);
  EXPECT_EQ(r.params.k_ws, 7.5);
  EXPECT_EQ(r.params.k_ra, 8.5);
  EXPECT_EQ(r.params.d_o, 9.5);
  EXPECT_EQ(r.params.k_o, 10.5);
  EXPECT_EQ(r.p_W_V, Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(r.p_W_Gd, Eigen::Vector3d(4, 5, 6));
  ASSERT_EQ(r.p_W_peers.size(), 1u);
  EXPECT_EQ(r.p_W_peers[0], Eigen::Vector3d(7, 8, 9));
  EXPECT_EQ(r.p_W_B, Eigen::Vector3d(10, 11, 12));
  EXPECT_EQ(r.p_W_EE, Eigen::Vector3d(13, 14, 15));
  EXPECT_TRUE(r.p_W_obstacles.empty());
}

TEST_F(EvalPotentialsTest, AcceptsEmptyListsZeroGainsAndIntegers) {
  json input = valid_input();
  input["state"]["peers"] = json::array();
  input["state"]["obstacles"] = json::array();
  for (const char* gain : {"ks", "kp", "kc", "kws", "kra", "k_o"}) input["params"][gain] = 0;
  const EvalRun run = run_in_process(input.dump());
  ASSERT_EQ(run.exit_code, 0) << run.err;
  expect_vector(json::parse(run.out), "total", {0.0, 0.0, 0.0});
}

// --lines: each line answered as a single input would be; the first bad line ends it, named.
TEST_F(EvalPotentialsTest, LinesModeAnswersEachLineAsASingleInputWould) {
  json near = valid_input();
  json far = valid_input();
  far["state"]["self"] = {30.0, -4.0, 10.0};
  const EvalRun one = run_in_process(near.dump());
  const EvalRun two = run_in_process(far.dump());
  ASSERT_EQ(one.exit_code, 0) << one.err;
  ASSERT_EQ(two.exit_code, 0) << two.err;
  std::istringstream in(near.dump() + "\n\n" + far.dump() + "\n");
  std::ostringstream out, err;
  ASSERT_EQ(run_eval_potentials_lines(in, out, err), 0) << err.str();
  EXPECT_EQ(out.str(), one.out + two.out);
  EXPECT_EQ(err.str(), "");

  json bad = valid_input();
  bad["params"]["ks"] = -1;
  std::istringstream bad_in(near.dump() + "\n" + bad.dump() + "\n" + far.dump() + "\n");
  std::ostringstream bad_out, bad_err;
  EXPECT_EQ(run_eval_potentials_lines(bad_in, bad_out, bad_err), kExitInvalidInput);
  EXPECT_EQ(bad_out.str(), one.out);  // the first line was answered, the third never read
  EXPECT_NE(bad_err.str().find("line 2: params.ks"), std::string::npos) << bad_err.str();
}

// One invalid input: what to do to a valid one (or the raw text), and the key it must name.
struct InvalidCase {
  const char* what;
  std::function<std::string()> text;
  const char* key;
};

std::string edited(const std::function<void(json&)>& edit) {
  json input = valid_input();
  edit(input);
  return input.dump();
}

std::string with_raw_value(const char* section, const char* key, const char* raw) {
  // A literal the JSON library would never write (1e999) goes in as text.
  json input = valid_input();
  input[section][key] = "@@RAW@@";
  std::string text = input.dump();
  text.replace(text.find("\"@@RAW@@\""), 9, raw);
  return text;
}

std::vector<InvalidCase> invalid_cases() {
  return {
      // not JSON
      {"empty input", [] { return std::string(); }, "(input)"},
      {"not JSON", [] { return std::string("potentials please"); }, "(input)"},
      {"truncated", [] { return valid_input().dump().substr(0, 40); }, "(input)"},
      {"trailing garbage", [] { return valid_input().dump() + " x"; }, "(input)"},
      {"not an object", [] { return std::string("[1, 2, 3]"); }, "(input)"},
      // missing keys
      {"missing params", [] { return edited([](json& j) { j.erase("params"); }); }, "params"},
      {"missing state", [] { return edited([](json& j) { j.erase("state"); }); }, "state"},
      {"missing kc", [] { return edited([](json& j) { j["params"].erase("kc"); }); }, "params.kc"},
      {"missing ws_min", [] { return edited([](json& j) { j["params"].erase("ws_min"); }); },
       "params.ws_min"},
      {"missing ee", [] { return edited([](json& j) { j["state"].erase("ee"); }); }, "state.ee"},
      {"missing obstacles", [] { return edited([](json& j) { j["state"].erase("obstacles"); }); },
       "state.obstacles"},
      // extra keys
      {"extra top-level key", [] { return edited([](json& j) { j["seed"] = 1; }); }, "seed"},
      {"extra param", [] { return edited([](json& j) { j["params"]["k_s"] = 10; }); }, "params.k_s"},
      {"extra state key", [] { return edited([](json& j) { j["state"]["velocity"] = {0, 0, 0}; }); },
       "state.velocity"},
      {"odd extra key", [] { return edited([](json& j) { j["params"]["a\nb"] = 1; }); },
       "params.\"a\\nb\""},
      {"key given twice", [] { return with_raw_value("params", "R", "5, \"R\": 6"); }, "params.R"},
      // wrong types
      {"params not an object", [] { return edited([](json& j) { j["params"] = {1, 2}; }); }, "params"},
      {"state not an object", [] { return edited([](json& j) { j["state"] = "here"; }); }, "state"},
      {"R a string", [] { return edited([](json& j) { j["params"]["R"] = "5"; }); }, "params.R"},
      {"ks a boolean", [] { return edited([](json& j) { j["params"]["ks"] = true; }); }, "params.ks"},
      {"d_o null", [] { return edited([](json& j) { j["params"]["d_o"] = nullptr; }); }, "params.d_o"},
      {"self an object", [] { return edited([](json& j) { j["state"]["self"] = {{"x", 0}}; }); },
       "state.self"},
      {"goal element a string",
       [] { return edited([](json& j) { j["state"]["goal"][1] = "0"; }); }, "state.goal[1]"},
      {"peers a vector", [] { return edited([](json& j) { j["state"]["peers"] = {1, 2, 3}; }); },
       "state.peers[0]"},
      {"obstacles a number", [] { return edited([](json& j) { j["state"]["obstacles"] = 3; }); },
       "state.obstacles"},
      {"peer element null",
       [] { return edited([](json& j) { j["state"]["peers"][1][2] = nullptr; }); },
       "state.peers[1][2]"},
      // non-finite
      {"R overflows", [] { return with_raw_value("params", "R", "1e999"); }, "params.R"},
      {"kws overflows negative", [] { return with_raw_value("params", "kws", "-1e400"); },
       "params.kws"},
      {"self element overflows", [] { return with_raw_value("state", "self", "[0, 1e999, 0]"); },
       "state.self[1]"},
      {"obstacle element overflows",
       [] { return with_raw_value("state", "obstacles", "[[1, 2, 3], [0, 0, 1e309]]"); },
       "state.obstacles[1][2]"},
      // out of range
      {"negative ks", [] { return edited([](json& j) { j["params"]["ks"] = -1; }); }, "params.ks"},
      {"negative kp", [] { return edited([](json& j) { j["params"]["kp"] = -0.1; }); }, "params.kp"},
      {"negative kc", [] { return edited([](json& j) { j["params"]["kc"] = -1.5; }); }, "params.kc"},
      {"negative kws", [] { return edited([](json& j) { j["params"]["kws"] = -99.5; }); },
       "params.kws"},
      {"negative kra", [] { return edited([](json& j) { j["params"]["kra"] = -100.5; }); },
       "params.kra"},
      {"negative k_o", [] { return edited([](json& j) { j["params"]["k_o"] = -10; }); }, "params.k_o"},
      {"zero R", [] { return edited([](json& j) { j["params"]["R"] = 0; }); }, "params.R"},
      {"negative dc", [] { return edited([](json& j) { j["params"]["dc"] = -2; }); }, "params.dc"},
      {"zero d_o", [] { return edited([](json& j) { j["params"]["d_o"] = 0.0; }); }, "params.d_o"},
      {"zero ws_min", [] { return edited([](json& j) { j["params"]["ws_min"] = 0; }); },
       "params.ws_min"},
      {"ws_min above ws_max", [] { return edited([](json& j) { j["params"]["ws_min"] = 0.9; }); },
       "params.ws_min"},
      // wrong vector lengths
      {"self of 2", [] { return edited([](json& j) { j["state"]["self"] = {0, 0}; }); }, "state.self"},
      {"goal of 4", [] { return edited([](json& j) { j["state"]["goal"] = {0, 0, 0, 0}; }); },
       "state.goal"},
      {"arm_base empty", [] { return edited([](json& j) { j["state"]["arm_base"] = json::array(); }); },
       "state.arm_base"},
      {"a peer of 4", [] { return edited([](json& j) { j["state"]["peers"][1] = {1, 2, 3, 4}; }); },
       "state.peers[1]"},
      {"an obstacle of 1",
       [] { return edited([](json& j) { j["state"]["obstacles"][0] = {1}; }); }, "state.obstacles[0]"},
      // deeper than any valid input
      {"deep nesting", [] { return std::string(100000, '['); }, "nested deeper"},
      // forces beyond a double
      {"polygon force overflows",
       [] {
         return edited([](json& j) {
           j["params"]["kp"] = 1e300;
           j["state"]["peers"][0] = {0, 1e-10, 0};
         });
       },
       "polygon"},
  };
}

TEST_F(EvalPotentialsTest, EveryKindOfInvalidInputExitsTwoNamingTheKey) {
  for (const InvalidCase& c : invalid_cases()) {
    const EvalRun run = run_in_process(c.text());
    EXPECT_EQ(run.exit_code, kExitInvalidInput) << c.what;
    EXPECT_EQ(run.out, "") << c.what;
    ASSERT_FALSE(run.err.empty()) << c.what;
    EXPECT_EQ(run.err.find('\n'), run.err.size() - 1) << c.what << ": one line: " << run.err;
    EXPECT_NE(run.err.find(c.key), std::string::npos)
        << c.what << ": expected '" << c.key << "' in: " << run.err;
  }
}

TEST_F(EvalPotentialsTest, ParserThrowsTheKeyItRefuses) {
  try {
    parse_eval_potentials_request(edited([](json& j) { j["params"]["kra"] = -1; }));
    FAIL() << "no throw";
  } catch (const EvalInputError& error) {
    EXPECT_EQ(error.key(), "params.kra");
    EXPECT_EQ(std::string(error.what()), "params.kra: must be >= 0, got -1");
  }
}

// ---- the built binary ---------------------------------------------------------------------

TEST_F(EvalPotentialsTest, BinaryPrintsTheSameForcesAsTheLibrary) {
  const EvalRun in_process = run_in_process(valid_input().dump());
  const EvalRun binary = run_binary({"eval-potentials"}, valid_input().dump());
  ASSERT_EQ(binary.exit_code, 0) << binary.err;
  EXPECT_EQ(binary.out, in_process.out);
  EXPECT_EQ(binary.err, "");
}

TEST_F(EvalPotentialsTest, BinaryExitsTwoOnInvalidInput) {
  for (const InvalidCase& c : invalid_cases()) {
    const std::string what = c.what;
    if (what != "not JSON" && what != "missing kc" && what != "extra param" &&
        what != "R a string" && what != "self element overflows" && what != "negative ks" &&
        what != "a peer of 4") {
      continue;  // a sample; the library test covers them all
    }
    const EvalRun run = run_binary({"eval-potentials"}, c.text());
    EXPECT_EQ(run.exit_code, kExitInvalidInput) << c.what << ": " << run.err;
    EXPECT_EQ(run.out, "") << c.what;
    EXPECT_NE(run.err.find(c.key), std::string::npos) << c.what << ": " << run.err;
    EXPECT_EQ(run.err.find('\n'), run.err.size() - 1) << c.what << ": " << run.err;
  }
}

TEST_F(EvalPotentialsTest, BinaryWantsASubcommand) {
  EXPECT_EQ(run_binary({}, "").exit_code, 2);
  EXPECT_EQ(run_binary({"eval-nothing"}, "").exit_code, 2);
  const EvalRun help = run_binary({"--help"}, "");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.out.find("eval-potentials"), std::string::npos) << help.out;
}

}  // namespace
}  // namespace shoal::vehicle
