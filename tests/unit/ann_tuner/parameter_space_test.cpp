// Table 3's space: grid index <-> levels, the scenario's own keys (each accepted by the
// scenario loader), JSON vectors keyed by those names, and out-of-range values refused.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "shoal/ann_tuner/input_error.hpp"
#include "shoal/ann_tuner/parameter_space.hpp"
#include "shoal/common/scenario.hpp"
#include "test_support.hpp"

namespace shoal::ann_tuner {
namespace {

TEST(ParameterSpace, GridIndexRoundTripsAndOrdersByEq19) {
  EXPECT_EQ(kGridSize, 1048576u);
  for (std::uint64_t i : std::vector<std::uint64_t>{0, 1, 4, 262144, 999999, kGridSize - 1}) {
    EXPECT_EQ(grid_index_of(levels_of_grid_index(i)), i);
  }
  EXPECT_EQ(levels_of_grid_index(1)[9], 1);        // k_O is the least significant digit
  EXPECT_EQ(levels_of_grid_index(262144)[0], 1);   // R the most (4^9)
  const auto v = values_of(levels_of_grid_index(kGridSize - 1));
  EXPECT_EQ(v[0], 5.5);
  EXPECT_EQ(v[5], 1.0);
  EXPECT_EQ(*levels_of_values(v), levels_of_grid_index(kGridSize - 1));
}

TEST(ParameterSpace, KeysAreTheScenarioOwn) {
  // Every key, at every level, is a value the scenario loader accepts under that name.
  const std::string scenario = std::string(SHOAL_SOURCE_DIR) + "/deploy/scenarios/paper.yaml";
  for (std::size_t p = 0; p < kParameterCount; ++p) {
    for (double level : parameters()[p].levels) {
      const std::string set = std::string(parameters()[p].key) + "=" + exact_decimal(level);
      EXPECT_NO_THROW(load_scenario(scenario, {set})) << set;
    }
  }
  const Scenario s = load_scenario(scenario, {"potentials.ws_max=0.6", "potentials.k_o=7"});
  EXPECT_EQ(s.potentials.ws_max, 0.6);
  EXPECT_EQ(s.potentials.k_o, 7.0);
}

TEST(ParameterSpace, JsonVectorsByScenarioOrShortNames) {
  const auto full = nlohmann::json::parse(R"({"potentials.R": 5, "potentials.k_s": 10, "potentials.k_p": 0.1,
    "potentials.d_c": 2, "potentials.k_c": 1.5, "potentials.ws_max": 0.8, "potentials.k_ws": 99.5,
    "potentials.k_ra": 100.5, "potentials.d_o": 16, "potentials.k_o": 10})");
  const auto v = parameter_vector_from_json(full, "test");
  EXPECT_EQ(v, (ParameterVector{5, 10, 0.1, 2, 1.5, 0.8, 99.5, 100.5, 16, 10}));
  const auto short_names = nlohmann::json::parse(
      R"({"R": 5, "k_s": 10, "k_p": 0.1, "d_c": 2, "k_c": 1.5, "ws_max": 0.8, "k_ws": 99.5, "k_ra": 100.5, "d_o": 16, "k_o": 10})");
  EXPECT_EQ(parameter_vector_from_json(short_names, "test"), v);
}

void expect_refused(const std::string& text, const std::string& needle) {
  try {
    parameter_vector_from_json(nlohmann::json::parse(text), "stdin line 3");
    ADD_FAILURE() << "accepted " << text;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("stdin line 3"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(ParameterSpace, BadVectorsAreRefusedNamingTheField) {
  const std::string rest = R"("k_p": 0.1, "d_c": 2, "k_c": 1.5, "ws_max": 0.8, "k_ws": 99.5, "k_ra": 100.5, "d_o": 16, "k_o": 10)";
  expect_refused(R"({"R": 6, "k_s": 10, )" + rest + "}", "potentials.R = 6 is outside");
  expect_refused(R"({"R": 5, "k_s": 6.9, )" + rest + "}", "potentials.k_s");
  expect_refused(R"({"R": 5, )" + rest + "}", "potentials.k_s is missing");
  expect_refused(R"({"R": 5, "k_s": "ten", )" + rest + "}", "\"k_s\" must be a number");
  expect_refused(R"({"R": 5, "k_s": 10, "gain": 1, )" + rest + "}", "\"gain\" is not one of");
  expect_refused(R"({"R": 5, "potentials.R": 5, "k_s": 10, )" + rest + "}", "twice");
  expect_refused("[1, 2]", "expected a JSON object");
}

}  // namespace
}  // namespace shoal::ann_tuner
