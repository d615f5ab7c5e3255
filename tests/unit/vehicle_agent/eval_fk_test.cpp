// shoal-vehicle eval-fk: the end-effector pose by Table 2, checked against hand-worked poses
// and an independently written DH chain; bad input refused naming the key.
#include "shoal/vehicle/eval_fk.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <numbers>
#include <random>
#include <sstream>

#include "shoal/vehicle/eval_potentials.hpp"
#include "test_support.hpp"

namespace shoal::vehicle {
namespace {

class EvalFkTest : public test::ShoalTest {};

// Rz(θ)·Tz(d)·Tx(a)·Rx(α) written with Eigen's own transforms, one link at a time.
Eigen::Isometry3d chain(const Vector7d& q, double d1, double d3, double d5, double d7) {
  const auto rows = table2_dh(d1, d3, d5, d7);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  constexpr double deg = std::numbers::pi / 180.0;
  for (int i = 0; i < 7; ++i) {
    const auto& r = rows[static_cast<size_t>(i)];
    X = X * Eigen::AngleAxisd(q(i) + r.theta_offset_deg * deg, Eigen::Vector3d::UnitZ()) *
        Eigen::Translation3d(0, 0, r.d_m) * Eigen::Translation3d(r.a_m, 0, 0) *
        Eigen::AngleAxisd(r.alpha_deg * deg, Eigen::Vector3d::UnitX());
  }
  return X;
}

std::pair<int, std::string> run(const std::string& input) {
  std::istringstream in(input);
  std::ostringstream out, err;
  const int code = run_eval_fk(in, out, err);
  return {code, code == 0 ? out.str() : err.str()};
}

TEST_F(EvalFkTest, StretchedArmByHand) {
  // q = 0: the links stack along the base z axis, d3 sideways along x (Table 2).
  const auto X = evaluate_fk(parse_eval_fk_request(R"({"q": [0, 0, 0, 0, 0, 0, 0]})"));
  EXPECT_NEAR((X.translation() - Eigen::Vector3d(0.3, 0, 0.9)).norm(), 0, 1e-12);
  const auto Y = evaluate_fk(parse_eval_fk_request(R"({"q": [0, 0, 0, 0, 0, 0, 0], "lengths": [1, 2, 3, 4]})"));
  EXPECT_NEAR((Y.translation() - Eigen::Vector3d(2, 0, 8)).norm(), 0, 1e-12);
}

TEST_F(EvalFkTest, MatchesAnIndependentChainForRandomPostures) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> angle(-std::numbers::pi, std::numbers::pi);
  std::uniform_real_distribution<double> length(0.1, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    EvalFkRequest request;
    for (int i = 0; i < 7; ++i) request.q(i) = angle(rng);
    request.d1_m = length(rng);
    request.d3_m = length(rng);
    request.d5_m = length(rng);
    request.d7_m = length(rng);
    const auto X = evaluate_fk(request);
    const auto expected = chain(request.q, request.d1_m, request.d3_m, request.d5_m, request.d7_m);
    EXPECT_LT((X.translation() - expected.translation()).norm(), 1e-12);
    EXPECT_LT((X.linear() - expected.linear()).norm(), 1e-12);
  }
}

TEST_F(EvalFkTest, OutputIsTheDocumentedJson) {
  const auto [code, text] = run(R"({"q": [0.1, -0.2, 0.3, 1.0, 0, 0.5, -1]})");
  ASSERT_EQ(code, 0) << text;
  const auto json = nlohmann::json::parse(text);
  ASSERT_EQ(json.size(), 2u);
  ASSERT_EQ(json.at("position").size(), 3u);
  ASSERT_EQ(json.at("rotation").size(), 3u);
  Eigen::Matrix3d R;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) R(r, c) = json["rotation"][r][c].get<double>();
  EXPECT_LT((R * R.transpose() - Eigen::Matrix3d::Identity()).norm(), 1e-12);
}

TEST_F(EvalFkTest, BadInputIsRefusedNamingTheKey) {
  const std::pair<const char*, const char*> cases[] = {
      {"not json", "(input)"},
      {R"({"q": [0, 0, 0]})", "q:"},
      {R"({"q": [0, 0, 0, 0, 0, 0, "x"]})", "q[6]:"},
      {R"({"q": [0, 0, 0, 0, 0, 0, 0], "lengths": [1, 2, 0, 4]})", "lengths[2]:"},
      {R"({"q": [0, 0, 0, 0, 0, 0, 0], "extra": 1})", "extra:"},
      {R"({"lengths": [1, 2, 3, 4]})", "q:"},
      {R"({"q": [0, 0, 0, 0, 0, 0, 1e999]})", "q[6]:"},
  };
  for (const auto& [input, key] : cases) {
    const auto [code, text] = run(input);
    EXPECT_EQ(code, kExitInvalidInput) << input;
    EXPECT_NE(text.find(std::string("eval-fk: ") + key), std::string::npos) << input << " -> " << text;
  }
}

}  // namespace
}  // namespace shoal::vehicle
