// The pure barrier bookkeeping: which samples are in, which are missing, what is refused.
#include "shoal/common/lockstep.hpp"

#include <gtest/gtest.h>

#include "test_support.hpp"

namespace shoal::lockstep {
namespace {

class LockstepTest : public test::ShoalTest {};

TEST_F(LockstepTest, LiveSetIsSortedAndUnique) {
  LiveSet live{5, 1, 3, 1};
  EXPECT_EQ(live.ids(), (std::vector<ProducerId>{1, 3, 5}));
  EXPECT_TRUE(live.contains(3));
  EXPECT_TRUE(live.erase(3));
  EXPECT_FALSE(live.erase(3));
  EXPECT_FALSE(live.contains(3));
  EXPECT_EQ(live.to_string(), "{1,5}");
}

TEST_F(LockstepTest, CompletesOnlyWhenEveryExpectedProducerIsIn) {
  SampleCollector<int> c;
  const LiveSet expected{1, 2, 3};
  EXPECT_EQ(c.add(2, 0, 20), SampleCollector<int>::Admission::accepted);
  EXPECT_EQ(c.add(1, 0, 10), SampleCollector<int>::Admission::accepted);
  EXPECT_FALSE(c.complete(0, expected));
  EXPECT_EQ(c.missing(0, expected), (std::vector<ProducerId>{3}));
  EXPECT_EQ(c.add(3, 0, 30), SampleCollector<int>::Admission::accepted);
  ASSERT_TRUE(c.complete(0, expected));
  const auto samples = c.take(0, expected);
  ASSERT_EQ(samples.size(), 3u);
  // Handed over sorted by producer id, whatever the arrival order.
  EXPECT_EQ(samples[0], (std::pair<ProducerId, int>{1, 10}));
  EXPECT_EQ(samples[1], (std::pair<ProducerId, int>{2, 20}));
  EXPECT_EQ(samples[2], (std::pair<ProducerId, int>{3, 30}));
}

TEST_F(LockstepTest, SamplesOfLaterTicksWaitTheirTurn) {
  SampleCollector<int> c;
  const LiveSet expected{1};
  c.add(1, 1, 11);
  EXPECT_FALSE(c.complete(0, expected));
  c.add(1, 0, 10);
  EXPECT_EQ(c.take(0, expected).front().second, 10);
  EXPECT_TRUE(c.complete(1, expected));
  EXPECT_EQ(c.take(1, expected).front().second, 11);
}

TEST_F(LockstepTest, RefusesDuplicatesAndStaleSamples) {
  SampleCollector<int> c;
  const LiveSet expected{1, 2};
  c.add(1, 0, 10);
  EXPECT_EQ(c.add(1, 0, 99), SampleCollector<int>::Admission::duplicate);
  c.add(2, 0, 20);
  EXPECT_EQ(c.take(0, expected)[0].second, 10);  // the first sample won
  EXPECT_EQ(c.add(1, 0, 10), SampleCollector<int>::Admission::stale);
  EXPECT_EQ(c.duplicates(), 1u);
  EXPECT_EQ(c.stale(), 1u);
}

TEST_F(LockstepTest, ProducersNoLongerExpectedAreDropped) {
  SampleCollector<int> c;
  c.add(1, 0, 10);
  c.add(2, 0, 20);
  const auto samples = c.take(0, LiveSet{2});
  ASSERT_EQ(samples.size(), 1u);
  EXPECT_EQ(samples[0].first, 2);
}

}  // namespace
}  // namespace shoal::lockstep
