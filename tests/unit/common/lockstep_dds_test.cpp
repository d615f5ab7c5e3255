// The DDS wrapper and the lockstep barrier over real Cyclone DDS on loopback, one domain id
// per test (allocated), two participants in one process.
#include "shoal/common/lockstep_dds.hpp"

#include <gtest/gtest.h>

#include <thread>

#include "shoal/common/domain_allocator.hpp"
#include "test_support.hpp"

namespace shoal::lockstep {
namespace {

using namespace std::chrono_literals;

class LockstepDdsTest : public test::ShoalTest {
 protected:
  DomainLease domain_ = allocate_domain();
  dds::Participant a_{domain_.id()};
  dds::Participant b_{domain_.id()};

  static shoal_msg_AgentOutput output(ProducerId id, TickIndex k) {
    shoal_msg_AgentOutput out{};
    out.id = id;
    out.k = k;
    return out;
  }
  template <class W, class R>
  static void wait_matched(const W& writer, const R& reader) {
    for (int i = 0; i < 2000 && (writer.matched() < 1 || reader.matched() < 1); ++i) std::this_thread::sleep_for(1ms);
    ASSERT_GE(writer.matched(), 1u);
    ASSERT_GE(reader.matched(), 1u);
  }
};

TEST_F(LockstepDdsTest, FailedCallsNameTheCallAndTheReason) {
  try {
    dds::check(DDS_RETCODE_BAD_PARAMETER, "dds_frobnicate");
    FAIL();
  } catch (const dds::DdsError& e) {
    EXPECT_EQ(std::string(e.what()), "dds_frobnicate failed: Bad Parameter (-3)");
    EXPECT_EQ(e.code(), DDS_RETCODE_BAD_PARAMETER);
  }
  EXPECT_THROW(dds::Participant(DDS_DOMAIN_DEFAULT - 1), dds::DdsError);
}

TEST_F(LockstepDdsTest, TakenSamplesOwnTheirSequences) {
  dds::Topic<shoal_msg_Tick> ta(a_), tb(b_);
  dds::Writer<shoal_msg_Tick> writer(a_, ta, dds::Qos::lockstep());
  dds::Reader<shoal_msg_Tick> reader(b_, tb, dds::Qos::lockstep());
  wait_matched(writer, reader);
  std::vector<uint16_t> live{1, 2, 3};
  shoal_msg_Tick tick{};
  tick.k = 4;
  tick.last = true;
  dds::point_sequence(tick.live, std::span<const uint16_t>(live));
  writer.write(tick);
  Barrier<shoal_msg_Tick> barrier(b_, reader, nullptr, {"Tick", 10s});
  auto result = barrier.wait(4, LiveSet{0});
  ASSERT_EQ(result.samples.size(), 1u);
  live.assign({9, 9, 9});  // the taken sample must not alias the writer's buffer
  const auto view = dds::sequence_view(result.samples[0]->live);
  EXPECT_EQ(std::vector<uint16_t>(view.begin(), view.end()), (std::vector<uint16_t>{1, 2, 3}));
  EXPECT_TRUE(result.samples[0]->last);
}

TEST_F(LockstepDdsTest, BarrierHandsOverOneTickSortedByProducer) {
  dds::Topic<shoal_msg_AgentOutput> ta(a_), tb(b_);
  dds::Writer<shoal_msg_AgentOutput> writer(a_, ta, dds::Qos::lockstep());
  dds::Reader<shoal_msg_AgentOutput> reader(b_, tb, dds::Qos::lockstep());
  wait_matched(writer, reader);
  // Tick 1 arrives before tick 0 finishes; producers out of order.
  writer.write(output(3, 0));
  writer.write(output(1, 1));
  writer.write(output(1, 0));
  writer.write(output(3, 1));
  writer.write(output(2, 0));
  writer.write(output(2, 1));
  Barrier<shoal_msg_AgentOutput> barrier(b_, reader, nullptr, {"AgentOutput", 10s});
  for (TickIndex k = 0; k < 2; ++k) {
    const auto result = barrier.wait(k, LiveSet{1, 2, 3});
    ASSERT_EQ(result.samples.size(), 3u);
    for (size_t i = 0; i < 3; ++i) {
      EXPECT_EQ(result.samples[i]->id, i + 1);
      EXPECT_EQ(result.samples[i]->k, k);
    }
  }
  EXPECT_EQ(barrier.duplicates(), 0u);
}

TEST_F(LockstepDdsTest, AnExitedProducerLeavesTheBarrier) {
  dds::Topic<shoal_msg_AgentOutput> ta(a_), tb(b_);
  dds::Writer<shoal_msg_AgentOutput> writer(a_, ta, dds::Qos::lockstep());
  dds::Reader<shoal_msg_AgentOutput> reader(b_, tb, dds::Qos::lockstep());
  Roster roster(b_);
  DropLedger ledger;
  ExitMonitor exits(b_, roster, ledger);
  wait_matched(writer, reader);
  // vehicle-2 says Ready, answers nothing, and its process exits; a_ is the launcher too.
  StartGate launcher(a_, "launcher", shoal_msg_NO_PRODUCER, kLauncherRole);
  launcher.announce_ready(1s);
  StartGate gate(a_, "vehicle-2", 2, "vehicle");
  gate.announce_ready(1s);
  dds::Topic<shoal_msg_ProcessExit> exit_topic(a_);
  dds::Writer<shoal_msg_ProcessExit> exit_writer(a_, exit_topic, dds::Qos::exits());
  shoal_msg_ProcessExit exit{};
  dds::set_string(exit.process, "vehicle-2");
  exit.signal = 9;
  exit.exit_code = -1;
  exit_writer.write(exit);
  writer.write(output(1, 0));
  Barrier<shoal_msg_AgentOutput> barrier(b_, reader, &exits, {"AgentOutput", 10s});
  const auto result = barrier.wait(0, LiveSet{1, 2});
  ASSERT_EQ(result.samples.size(), 1u);
  EXPECT_EQ(result.samples[0]->id, 1);
  EXPECT_EQ(result.exited, (std::vector<ProducerId>{2}));
}

TEST_F(LockstepDdsTest, WatchdogNamesWhoIsMissingAndNeverSubstitutes) {
  dds::Topic<shoal_msg_AgentOutput> tb(b_);
  dds::Reader<shoal_msg_AgentOutput> reader(b_, tb, dds::Qos::lockstep());
  Roster roster(b_);
  DropLedger ledger;
  ExitMonitor exits(b_, roster, ledger);
  StartGate gate(a_, "vehicle-3", 3, "vehicle");
  gate.announce_ready(1s);
  for (int i = 0; i < 200 && exits.describe(3) == "producer 3"; ++i) {
    exits.poll();
    std::this_thread::sleep_for(5ms);
  }
  Barrier<shoal_msg_AgentOutput> barrier(b_, reader, &exits, {"AgentOutput", 300ms, 50ms});
  const auto start = std::chrono::steady_clock::now();
  try {
    barrier.wait(0, LiveSet{3, 4});
    FAIL() << "the barrier returned without its samples";
  } catch (const WatchdogExpired& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("vehicle-3 (producer 3)"), std::string::npos) << what;
    EXPECT_NE(what.find("producer 4"), std::string::npos) << what;
  }
  EXPECT_GE(std::chrono::steady_clock::now() - start, 300ms);
}

TEST_F(LockstepDdsTest, StartGateWaitsForEveryReadyAndNamesTheMissing) {
  StartGate leader(b_, "physics", 0, "physics");
  StartGate follower(a_, "vehicle-1", 1, "vehicle");
  EXPECT_THROW(leader.wait_for({"physics", "vehicle-1"}, 200ms), WatchdogExpired);
  leader.announce_ready(1s);
  follower.announce_ready(1s);
  const auto seen = leader.wait_for({"physics", "vehicle-1"}, 5s);
  EXPECT_EQ(seen.at("vehicle-1"), 1);
  try {
    leader.wait_for({"physics", "vehicle-1", "vehicle-2"}, 100ms);
    FAIL();
  } catch (const WatchdogExpired& e) {
    EXPECT_NE(std::string(e.what()).find("vehicle-2"), std::string::npos);
  }
}

TEST_F(LockstepDdsTest, StartGateRefusesToAnnounceBeforeMatching) {
  dds::Topic<shoal_msg_Tick> ta(a_);
  dds::Writer<shoal_msg_Tick> writer(a_, ta, dds::Qos::lockstep());
  StartGate gate(a_, "physics", 0, "physics");
  gate.expect(writer, 1);
  try {
    gate.announce_ready(100ms);
    FAIL();
  } catch (const WatchdogExpired& e) {
    EXPECT_NE(std::string(e.what()).find("shoal_Tick writer 0/1"), std::string::npos) << e.what();
  }
  dds::Topic<shoal_msg_Tick> tb(b_);
  dds::Reader<shoal_msg_Tick> reader(b_, tb, dds::Qos::lockstep());
  gate.announce_ready(5s);
}

}  // namespace
}  // namespace shoal::lockstep
