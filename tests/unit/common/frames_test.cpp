// frames.hpp's angle wrap, the one the vehicle agent and the transport controller share.
#include "shoal/common/frames.hpp"

#include <gtest/gtest.h>

#include <numbers>

#include "test_support.hpp"

namespace shoal {
namespace {

constexpr double kPi = std::numbers::pi;

class FramesTest : public test::ShoalTest {};

TEST_F(FramesTest, WrapPiGivesTheShortestTurn) {
  EXPECT_EQ(wrap_pi(0.1), 0.1);  // inside [−π, π]: unchanged, bit for bit
  EXPECT_EQ(wrap_pi(-0.1), -0.1);
  EXPECT_NEAR(wrap_pi(1.5 * kPi), -0.5 * kPi, 1e-15);
  EXPECT_NEAR(wrap_pi(-1.5 * kPi), 0.5 * kPi, 1e-15);
  EXPECT_NEAR(wrap_pi(7.0 * kPi + 0.25), -kPi + 0.25, 1e-14);
  // A heading difference across ±π: 179° to −179° is a 2° turn, not 358°.
  const double from = 179.0 * kPi / 180.0;
  const double to = -179.0 * kPi / 180.0;
  EXPECT_NEAR(wrap_pi(to - from), 2.0 * kPi / 180.0, 1e-14);
}

}  // namespace
}  // namespace shoal
