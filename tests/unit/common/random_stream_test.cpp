// The random streams (the channel's losses, physics' sensor noise): derived from (seed, component, purpose), reproducible on every
// build, distinct for distinct names, uniform in [0, 1).
#include "shoal/common/acoustic/random_stream.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "test_support.hpp"

namespace shoal {
namespace {

class RandomStreamTest : public shoal::test::ShoalTest {};

TEST_F(RandomStreamTest, SameSeedAndNamesGiveTheSameDraws) {
  RandomStream a(42, "comms", "loss/rosv->v0");
  RandomStream b(42, "comms", "loss/rosv->v0");
  for (int i = 0; i < 1000; ++i) ASSERT_EQ(a.next(), b.next());
}

TEST_F(RandomStreamTest, KnownFirstDrawsPinTheAlgorithm) {
  // xoshiro256** seeded by SplitMix64(0): the reference implementation's first outputs. A
  // change here changes every run's records.
  RandomStream stream(0);
  EXPECT_EQ(stream.next(), 0x99EC5F36CB75F2B4ULL);
  EXPECT_EQ(stream.next(), 0xBF6E1F784956452AULL);
}

TEST_F(RandomStreamTest, DistinctNamesAndSeedsGiveDistinctStreams) {
  std::set<std::uint64_t> firsts;
  for (const std::uint64_t seed : {1ULL, 2ULL}) {
    for (const char* purpose : {"loss/rosv->v0", "loss/v0->rosv", "loss/rosv->v1", "a"}) {
      firsts.insert(RandomStream(seed, "comms", purpose).next());
    }
    firsts.insert(RandomStream(seed, "physics", "loss/rosv->v0").next());
  }
  EXPECT_EQ(firsts.size(), 10u);
  // The separator keeps ("ab", "c") and ("a", "bc") apart.
  EXPECT_NE(derive_seed(1, "ab", "c"), derive_seed(1, "a", "bc"));
}

TEST_F(RandomStreamTest, UniformIsInTheUnitIntervalWithTheRightMean) {
  RandomStream stream(7, "comms", "test");
  double sum = 0.0;
  const int n = 100000;
  for (int i = 0; i < n; ++i) {
    const double u = stream.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
  }
  EXPECT_NEAR(sum / n, 0.5, 3.0 * std::sqrt(1.0 / 12.0 / n));
  EXPECT_FALSE(stream.bernoulli(0.0));
  EXPECT_TRUE(stream.bernoulli(1.0));
}

}  // namespace
}  // namespace shoal
