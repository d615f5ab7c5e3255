// What realtime physics applies of the agents' outputs (physics_server newest_outputs.hpp): a
// fresh output, a late one (an agent behind a slow link, answering every tick a couple of ticks
// late), the last one again (an agent that stalled), none; and the one `stale_outputs` event a
// stall of 25 ticks or more becomes.
#include "shoal/physics_server/newest_outputs.hpp"

#include <gtest/gtest.h>

#include "test_support.hpp"

namespace shoal::physics {
namespace {

using lockstep::LiveSet;
using lockstep::TickIndex;

constexpr double kTickS = 0.02;

AgentOutputFrame output_of(lockstep::ProducerId id, double thrust_n) {
  AgentOutputFrame frame;
  frame.id = id;
  frame.thrusts_n = {thrust_n};
  return frame;
}

class NewestOutputsTest : public test::ShoalTest {
 protected:
  // Applies tick k (not the last) and returns the thrust applied to producer 1.
  double apply(TickIndex k, bool last = false) {
    const auto applied = outputs_.for_tick(k, live_, kTickS, last, events_);
    EXPECT_EQ(applied.size(), 1u);
    return applied.empty() ? -1.0 : applied.front().thrusts_n.front();
  }
  NewestOutputs outputs_;
  LiveSet live_{1};
  std::vector<PhysicsEvent> events_;
};

TEST_F(NewestOutputsTest, AnAgentOnTimeIsFreshEveryTick) {
  for (TickIndex k = 0; k < 100; ++k) {
    outputs_.add(k, output_of(1, k));
    EXPECT_TRUE(outputs_.complete(k, live_));
    EXPECT_EQ(apply(k), static_cast<double>(k));
  }
  EXPECT_EQ(outputs_.fresh(), 100u);
  EXPECT_EQ(outputs_.late() + outputs_.reused() + outputs_.missing(), 0u);
  EXPECT_TRUE(events_.empty());
}

// Behind a link that takes two ticks for the round trip, tick k applies the output of k − 2: a
// new one every tick, so late, never reused, and no stall.
TEST_F(NewestOutputsTest, AnAgentTwoTicksBehindIsLateNotReused) {
  outputs_.add(0, output_of(1, 0.0));
  for (TickIndex k = 2; k < 200; ++k) {
    EXPECT_FALSE(outputs_.complete(k, live_));
    EXPECT_EQ(apply(k), static_cast<double>(k - 2));
    outputs_.add(k - 1, output_of(1, k - 1));
  }
  EXPECT_EQ(outputs_.late(), 198u);
  EXPECT_EQ(outputs_.max_lag_ticks(), 2u);
  EXPECT_EQ(outputs_.reused(), 0u);
  EXPECT_EQ(outputs_.fresh(), 0u);
  EXPECT_TRUE(events_.empty());
}

// An agent that stops answering at tick 10 for 30 ticks: its output of tick 9 is applied again
// 30 times, one event when its next output comes (which ends the stall even though it is late).
TEST_F(NewestOutputsTest, AStallIsReusedAndBecomesOneEventWhenItEnds) {
  for (TickIndex k = 0; k < 10; ++k) {
    outputs_.add(k, output_of(1, k));
    apply(k);
  }
  for (TickIndex k = 10; k < 40; ++k) EXPECT_EQ(apply(k), 9.0);
  EXPECT_TRUE(events_.empty());
  outputs_.add(12, output_of(1, 12.0));  // the backlog's first answer
  EXPECT_EQ(apply(40), 12.0);
  EXPECT_EQ(outputs_.reused(), 30u);
  EXPECT_EQ(outputs_.late(), 1u);
  EXPECT_EQ(outputs_.max_lag_ticks(), 28u);
  ASSERT_EQ(events_.size(), 1u);
  EXPECT_EQ(events_[0].kind, "stale_outputs");
  EXPECT_EQ(events_[0].subject, "v0");
  EXPECT_EQ(events_[0].k, 40u);
  EXPECT_EQ(events_[0].description, "v0's last output (tick 9) was applied again for 30 ticks from t = 0.2 s");
}

TEST_F(NewestOutputsTest, AShortStallIsCountedButNoEvent) {
  outputs_.add(0, output_of(1, 0.0));
  apply(0);
  for (TickIndex k = 1; k < NewestOutputs::kStaleEventTicks; ++k) apply(k);
  outputs_.add(NewestOutputs::kStaleEventTicks, output_of(1, 1.0));
  apply(NewestOutputs::kStaleEventTicks);
  EXPECT_EQ(outputs_.reused(), NewestOutputs::kStaleEventTicks - 1);
  EXPECT_TRUE(events_.empty());
}

TEST_F(NewestOutputsTest, AStallUntilTheLastTickIsAnEventThen) {
  outputs_.add(0, output_of(1, 0.0));
  apply(0);
  for (TickIndex k = 1; k < 50; ++k) apply(k, /*last=*/k == 49);
  ASSERT_EQ(events_.size(), 1u);
  EXPECT_EQ(events_[0].description,
            "v0's last output (tick 0) was applied again for 49 ticks from t = 0.02 s until the end of the run");
}

TEST_F(NewestOutputsTest, AProducerWithoutAnOutputIsMissingAndOneForgottenIsToo) {
  LiveSet two{1, 2};
  outputs_.add(0, output_of(1, 0.0));
  EXPECT_FALSE(outputs_.complete(0, two));
  EXPECT_EQ(outputs_.for_tick(0, two, kTickS, false, events_).size(), 1u);
  EXPECT_EQ(outputs_.missing(), 1u);
  outputs_.forget(1);
  EXPECT_TRUE(outputs_.for_tick(1, two, kTickS, false, events_).empty());
  EXPECT_EQ(outputs_.missing(), 3u);
  EXPECT_EQ(outputs_.reused(), 0u);
}

// An older output that arrives after a newer one (reordered) is not kept.
TEST_F(NewestOutputsTest, AnOlderOutputDoesNotReplaceANewerOne) {
  outputs_.add(5, output_of(1, 5.0));
  outputs_.add(3, output_of(1, 3.0));
  EXPECT_EQ(apply(5), 5.0);
  EXPECT_EQ(outputs_.fresh(), 1u);
}

}  // namespace
}  // namespace shoal::physics
