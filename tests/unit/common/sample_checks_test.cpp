// What a lockstep sample must be before a core acts on it (sample_checks.hpp), and the ledger
// of what was dropped (lockstep.hpp).
#include "shoal/common/sample_checks.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <vector>

#include "shoal/common/lockstep.hpp"

namespace shoal {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

TEST(SampleChecks, AnAgentOutputMustCommandOnlyFiniteValues) {
  std::vector<double> thrust(8, 1.0);
  shoal_msg_AgentOutput s{};
  s.thrust._buffer = thrust.data();
  s.thrust._length = s.thrust._maximum = 8;
  EXPECT_FALSE(sample_fault(s));
  thrust[5] = kInf;
  ASSERT_TRUE(sample_fault(s));
  EXPECT_EQ(*sample_fault(s), "thrust[5] is inf");
  thrust[5] = 1.0;
  s.yaw_rate_cmd = kNan;
  EXPECT_EQ(*sample_fault(s), "yaw_rate_cmd is nan");
  s.yaw_rate_cmd = 0.0;
  // The diagnostics only go to the records.
  s.diag.p_W_V_age = kInf;
  EXPECT_FALSE(sample_fault(s));
  s.thrust._length = 17;  // beyond MAX_THRUSTERS
  EXPECT_NE(sample_fault(s)->find("more than 16"), std::string::npos);
}

TEST(SampleChecks, SensorsTruthAndDeliveriesMustBeFinite) {
  shoal_msg_SensorFrame frame{};
  EXPECT_FALSE(sample_fault(frame));
  frame.q[6] = kNan;
  EXPECT_EQ(*sample_fault(frame), "q[6] is nan");

  shoal_msg_RosvSensors rosv{};
  rosv.p_R_ref[1] = -kInf;
  EXPECT_EQ(*sample_fault(rosv), "p_R_ref[1] is -inf");

  std::vector<shoal_msg_BodyState> bodies(2);
  shoal_msg_GroundTruth truth{};
  truth.bodies._buffer = bodies.data();
  truth.bodies._length = truth.bodies._maximum = 2;
  EXPECT_FALSE(sample_fault(truth));
  bodies[1].q_W[2] = kNan;
  EXPECT_EQ(*sample_fault(truth), "body q_W[2] is nan");

  std::vector<shoal_msg_Delivery> deliveries(1);
  shoal_msg_ModemDeliveries d{};
  d.deliveries._buffer = deliveries.data();
  d.deliveries._length = d.deliveries._maximum = 1;
  deliveries[0].t_rx = kNan;
  EXPECT_EQ(*sample_fault(d), "t_rx is nan");

  shoal_msg_ProcessExit exit{};
  std::fill(std::begin(exit.process), std::end(exit.process), 'x');
  EXPECT_EQ(*sample_fault(exit), "process is not terminated");
}

TEST(DropLedger, CountsPerTopicProducerAndReasonAndKeepsTheFirstOfEachReason) {
  using lockstep::Drop;
  using lockstep::DropReason;
  lockstep::DropLedger ledger;
  const auto f1 = ledger.add(Drop{.topic = "AgentOutput", .producer = 1, .k = 4, .reason = DropReason::kForeignWriter, .detail = ""});
  EXPECT_TRUE(f1.of_reason);
  EXPECT_TRUE(f1.of_topic_producer_reason);
  const auto f2 = ledger.add(Drop{.topic = "AgentOutput", .producer = 1, .k = 5, .reason = DropReason::kForeignWriter, .detail = ""});
  EXPECT_FALSE(f2.of_reason);
  EXPECT_FALSE(f2.of_topic_producer_reason);
  const auto f3 = ledger.add(Drop{.topic = "AgentOutput", .producer = 2, .k = 5, .reason = DropReason::kForeignWriter, .detail = ""});
  EXPECT_FALSE(f3.of_reason);
  EXPECT_TRUE(f3.of_topic_producer_reason);
  ledger.add(Drop{.topic = "SensorFrame", .producer = 2, .k = 9, .reason = DropReason::kMalformed, .detail = ""});
  EXPECT_EQ(ledger.count("AgentOutput", 1, DropReason::kForeignWriter), 2u);
  EXPECT_EQ(ledger.total(), 4u);
  EXPECT_EQ(ledger.summary(), "AgentOutput producer 1 foreign_writer: 2; AgentOutput producer 2 foreign_writer: 1; "
                              "SensorFrame producer 2 malformed: 1");
  const auto firsts = ledger.take_firsts_of_reason();
  ASSERT_EQ(firsts.size(), 2u);
  EXPECT_EQ(firsts[0].k, 4u);
  EXPECT_EQ(firsts[1].topic, "SensorFrame");
}

}  // namespace
}  // namespace shoal
