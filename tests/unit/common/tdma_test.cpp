// The TDMA helpers the agents use with the scenario's comms.schedule: whose slot it is, and
// whether and when a node may start a transmission so that it is heard before its slot ends.
#include "shoal/common/acoustic/tdma.hpp"

#include <gtest/gtest.h>

#include <string>

#include "shoal/common/scenario.hpp"
#include "test_support.hpp"

namespace shoal::comms {
namespace {

// The default swarm (ROSV + 4 vehicles) with `yaml` on top.
Scenario scenario(const std::string& yaml) { return load_scenario_from_string(yaml, "scenario.yaml"); }

class TdmaTest : public shoal::test::ShoalTest {};

TEST_F(TdmaTest, DerivedScheduleGivesEveryNodeItsSlotInTurn) {
  // whoi_psk_490: the shortest slot, 0.822 s air + 100 m / 1500 m/s + 0.1 s guard = 0.989 s,
  // in whole ticks is 1 s; rosv, v0 .. v3 back to back, a 5 s cycle.
  const CommsConfig comms = scenario("").comms;
  ASSERT_DOUBLE_EQ(comms.schedule.cycle_s, 5.0);
  const TdmaSchedule& schedule = comms.schedule;
  EXPECT_EQ(slot_of(schedule, "rosv", 0.0)->start_s, 0.0);
  EXPECT_EQ(slot_of(schedule, "v0", 1.0)->start_s, 1.0);
  EXPECT_FALSE(slot_of(schedule, "v0", 0.999).has_value());
  EXPECT_EQ(slot_of(schedule, "v3", 4.98)->node, "v3");
  EXPECT_EQ(slot_of(schedule, "v1", 2.0 + 5.0 * 7)->start_s, 2.0);  // the 8th cycle
  EXPECT_DOUBLE_EQ(*slot_start_s(schedule, "v1", 37.5), 37.0);
  EXPECT_FALSE(slot_of(schedule, "rosv", 5.0 * 3 - 0.01).has_value());

  // At every tick of two cycles exactly one node owns the time.
  for (int k = 0; k < 500; ++k) {
    const double t = k * 0.02;
    int owners = 0;
    for (const std::string& node : node_names(4)) owners += slot_of(schedule, node, t) ? 1 : 0;
    EXPECT_EQ(owners, 1) << t;
  }
}

TEST_F(TdmaTest, MayTransmitOnlyWhenTheFrameIsHeardBeforeTheSlotEnds) {
  const CommsConfig comms = scenario("").comms;
  const double air = air_time_s(comms.modem, 32);  // 0.822 s
  EXPECT_TRUE(may_transmit(comms, "v0", 1.0, air));
  EXPECT_TRUE(may_transmit(comms, "v0", 1.0 + 5.0 * 100, air));
  EXPECT_TRUE(may_transmit(comms, "v0", 1.0, 0.0));
  // 1 s − (air + range/c + guard) = 0.0109 s of slack.
  EXPECT_TRUE(may_transmit(comms, "v0", 1.01, air));
  EXPECT_FALSE(may_transmit(comms, "v0", 1.02, air));
  EXPECT_FALSE(may_transmit(comms, "v1", 1.0, air));  // not its slot
  EXPECT_FALSE(may_transmit(comms, "v0", 1.0, 2.0));  // longer than the slot
  EXPECT_TRUE(may_transmit(comms, "v0", 1.5, 0.3));
}

TEST_F(TdmaTest, NextTransmitTimeIsTheNextSlotThatFits) {
  const CommsConfig comms = scenario("").comms;
  const double air = air_time_s(comms.modem, 32);
  EXPECT_DOUBLE_EQ(*next_transmit_time_s(comms, "v0", 1.0, air), 1.0);  // now
  EXPECT_DOUBLE_EQ(*next_transmit_time_s(comms, "v0", 0.3, air), 1.0);
  EXPECT_DOUBLE_EQ(*next_transmit_time_s(comms, "v0", 1.5, air), 6.0);  // too late in this one
  EXPECT_DOUBLE_EQ(*next_transmit_time_s(comms, "rosv", 4.2, air), 5.0);
  EXPECT_DOUBLE_EQ(*next_transmit_time_s(comms, "v0", 1.5, 0.3), 1.5);
  EXPECT_FALSE(next_transmit_time_s(comms, "v0", 0.0, 5.0).has_value());
}

TEST_F(TdmaTest, WrittenScheduleWithGapsAndTwoSlotsForOneNode) {
  const CommsConfig comms =
      scenario(
          "comms:\n  profile: nanomodem_640\n  schedule:\n    cycle_s: 4\n    slots:\n"
          "      - {node: rosv, start_s: 0, length_s: 0.6}\n"
          "      - {node: v0, start_s: 0.6, length_s: 0.6}\n"
          "      - {node: v1, start_s: 1.2, length_s: 0.6}\n"
          "      - {node: v2, start_s: 1.8, length_s: 0.6}\n"
          "      - {node: v3, start_s: 2.4, length_s: 0.6}\n"
          "      - {node: rosv, start_s: 3.2, length_s: 0.6}\n")
          .comms;
  EXPECT_EQ(slot_of(comms.schedule, "rosv", 3.3)->start_s, 3.2);
  EXPECT_FALSE(slot_of(comms.schedule, "rosv", 3.1).has_value());  // the gap
  for (const std::string& node : node_names(4)) {
    EXPECT_FALSE(slot_of(comms.schedule, node, 3.05).has_value()) << node;
  }
  EXPECT_DOUBLE_EQ(*next_transmit_time_s(comms, "rosv", 0.5, 0.4), 3.2);
  EXPECT_DOUBLE_EQ(*next_transmit_time_s(comms, "rosv", 3.9, 0.4), 4.0);
}

}  // namespace
}  // namespace shoal::comms
