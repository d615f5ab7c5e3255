// scenario_warnings (issue 34, friction 3): a run too short to reach the last obstacle is said
// before it starts, naming the key.
#include "shoal/common/scenario_warnings.hpp"

#include <gtest/gtest.h>

#include "test_support.hpp"

namespace shoal {
namespace {

class ScenarioWarningsTest : public test::ShoalTest {};

TEST_F(ScenarioWarningsTest, ARunThatEndsBeforeTheLastObstacleIsSaidNamingTheKey) {
  // The default scene: the object starts at x = 0 on a track due north at 0.15 m/s; obstacles at
  // 40 m and 55 m along it: 367 s to the farther one.
  const std::string text =
      "name: short\n"
      "obstacles:\n"
      "  - {center_m: [40.0, 0.0, 11.0], diameter_m: 2.0}\n"
      "  - {center_m: [55.0, 1.0, 11.0], diameter_m: 2.0}\n";
  const Scenario long_enough = load_scenario_from_string(text + "run: {duration_s: 420}\n", "inline");
  EXPECT_TRUE(scenario_warnings(long_enough).empty());
  const Scenario short_run = load_scenario_from_string(text + "run: {duration_s: 300}\n", "inline");
  const std::vector<std::string> warnings = scenario_warnings(short_run);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("run.duration_s = 300 s"), std::string::npos) << warnings[0];
  EXPECT_NE(warnings[0].find("obstacle 1"), std::string::npos) << warnings[0];
  EXPECT_NE(warnings[0].find("367 s"), std::string::npos) << warnings[0];
  // An obstacle behind the start is never on the way.
  const Scenario behind = load_scenario_from_string(
      "name: behind\nrun: {duration_s: 10}\nobstacles: [{center_m: [-20.0, 0.0, 11.0], diameter_m: 2.0}]\n", "inline");
  EXPECT_TRUE(scenario_warnings(behind).empty());
}

}  // namespace
}  // namespace shoal
