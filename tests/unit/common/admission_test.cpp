// Only the real producer is heard (lockstep_dds/admission.hpp, issue 15), over real Cyclone DDS
// on loopback: one participant is vehicle-1 (its Ready binds it), one is physics (the reader),
// one is a stranger on the same domain.
#include "shoal/common/lockstep_dds/admission.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <thread>

#include "shoal/common/domain_allocator.hpp"
#include "shoal/common/lockstep_dds.hpp"
#include "shoal/common/sample_checks.hpp"
#include "test_support.hpp"

namespace shoal::lockstep {
namespace {

using namespace std::chrono_literals;

class AdmissionTest : public test::ShoalTest {
 protected:
  DomainLease domain_ = allocate_domain();
  dds::Participant vehicle_{domain_.id(), "v0"};
  dds::Participant physics_{domain_.id(), "physics"};
  dds::Participant stranger_{domain_.id(), "stranger"};
  dds::Topic<shoal_msg_AgentOutput> vehicle_topic_{vehicle_}, physics_topic_{physics_}, stranger_topic_{stranger_};
  dds::Writer<shoal_msg_AgentOutput> real_{vehicle_, vehicle_topic_, dds::Qos::lockstep()};
  dds::Writer<shoal_msg_AgentOutput> forger_{stranger_, stranger_topic_, dds::Qos::lockstep()};
  dds::Reader<shoal_msg_AgentOutput> reader_{physics_, physics_topic_, dds::Qos::lockstep()};
  StartGate gate_{vehicle_, "v0", 1, "vehicle"};
  Roster roster_{physics_};
  DropLedger ledger_;
  std::vector<double> thrust_ = std::vector<double>(8, 10.0);

  void SetUp() override {
    test::ShoalTest::SetUp();
    expect_error_logs();  // every drop is logged as an error
    gate_.announce_ready(5s);
    roster_.wait_for_processes({"v0"}, 5s);
    for (int i = 0; i < 2000 && (real_.matched() < 1 || forger_.matched() < 1 || reader_.matched() < 2); ++i) {
      std::this_thread::sleep_for(1ms);
    }
    ASSERT_EQ(reader_.matched(), 2u);
    guard(reader_, roster_, ledger_);
  }

  shoal_msg_AgentOutput output(ProducerId id, TickIndex k) {
    shoal_msg_AgentOutput out{};
    out.id = id;
    out.k = k;
    dds::point_sequence(out.thrust, std::span<const double>(thrust_));
    return out;
  }
};

TEST_F(AdmissionTest, OnlyTheBoundParticipantIsHeardForItsProducer) {
  // The stranger writes first, for the same producer and ticks, with full thrust.
  thrust_.assign(8, 150.0);
  for (TickIndex k = 0; k < 3; ++k) forger_.write(output(1, k));
  Barrier<shoal_msg_AgentOutput> barrier(physics_, reader_, nullptr, {.what = "AgentOutput", .watchdog = 10s});
  for (TickIndex k = 0; k < 3; ++k) {
    thrust_.assign(8, 10.0);
    real_.write(output(1, k));
    const auto result = barrier.wait(k, LiveSet{1});
    ASSERT_EQ(result.samples.size(), 1u);
    EXPECT_EQ(result.samples[0]->thrust._buffer[0], 10.0) << "tick " << k;
  }
  EXPECT_EQ(barrier.duplicates(), 0u);
  EXPECT_EQ(ledger_.count("shoal_AgentOutput", 1, DropReason::kForeignWriter), 3u);
  EXPECT_EQ(ledger_.total(), 3u);
}

TEST_F(AdmissionTest, TheRealWritersNonFiniteSamplesAndUnknownIdsAreDroppedAndCounted) {
  thrust_[3] = std::numeric_limits<double>::quiet_NaN();
  real_.write(output(1, 0));
  real_.write(output(7, 0));  // a producer id no process has
  thrust_[3] = 10.0;
  real_.write(output(1, 0));  // the real answer for tick 0
  Barrier<shoal_msg_AgentOutput> barrier(physics_, reader_, nullptr, {.what = "AgentOutput", .watchdog = 10s});
  const auto result = barrier.wait(0, LiveSet{1});
  ASSERT_EQ(result.samples.size(), 1u);
  EXPECT_TRUE(std::isfinite(result.samples[0]->thrust._buffer[3]));
  EXPECT_EQ(ledger_.count("shoal_AgentOutput", 1, DropReason::kMalformed), 1u);
  EXPECT_EQ(ledger_.count("shoal_AgentOutput", 7, DropReason::kUnknownProducer), 1u);
  const auto firsts = ledger_.take_firsts_of_reason();
  ASSERT_EQ(firsts.size(), 2u);
  EXPECT_EQ(firsts[0].reason, DropReason::kMalformed);
  EXPECT_NE(firsts[0].detail.find("thrust[3] is nan"), std::string::npos) << firsts[0].detail;
  EXPECT_TRUE(ledger_.take_firsts_of_reason().empty());
}

TEST_F(AdmissionTest, ABarrierDropsTicksBeyondItsWindowAndCountsThem) {
  real_.write(output(1, 1'000'000));
  real_.write(output(1, 1));  // one ahead: kept for its turn
  real_.write(output(1, 0));
  Barrier<shoal_msg_AgentOutput> barrier(physics_, reader_, nullptr,
                                         {.what = "AgentOutput", .watchdog = 10s, .ledger = &ledger_});
  EXPECT_EQ(barrier.wait(0, LiveSet{1}).samples.size(), 1u);
  EXPECT_EQ(barrier.wait(1, LiveSet{1}).samples.size(), 1u);
  EXPECT_EQ(ledger_.count("shoal_AgentOutput", 1, DropReason::kOutsideWindow), 1u);
}

TEST_F(AdmissionTest, ALaterReadyForABoundProcessIsRefused) {
  StartGate impostor(stranger_, "v0", 1, "vehicle");
  impostor.announce_ready(5s);
  for (int i = 0; i < 2000 && roster_.refused_claims() == 0; ++i) {
    roster_.poll();
    std::this_thread::sleep_for(1ms);
  }
  EXPECT_EQ(roster_.refused_claims(), 1u);
  ASSERT_NE(roster_.by_producer(1), nullptr);
  EXPECT_EQ(roster_.by_producer(1)->participant, dds::participant_guid(vehicle_.get()));
}

// What DDS Security's permissions let v1's identity write (ready/vehicle/2/v1 only) cannot make a
// roster bind it as physics, nor as the holder of v0's producer id, before the real ones say Ready.
TEST_F(AdmissionTest, AReadyWhoseWriterIsNotInItsClaimsPartitionIsRefused) {
  Roster roster(physics_);
  dds::Topic<shoal_msg_Ready> ready_topic(stranger_);
  dds::Writer<shoal_msg_Ready> v1s_own(stranger_, ready_topic, dds::Qos::ready(), ready_partition("vehicle", 2, "v1"));
  for (int i = 0; i < 2000 && v1s_own.matched() < 2; ++i) std::this_thread::sleep_for(1ms);
  ASSERT_GE(v1s_own.matched(), 2u);  // the fixture's roster and this one
  shoal_msg_Ready as_physics{};
  dds::set_string(as_physics.process, "physics");
  dds::set_string(as_physics.role, "physics");
  as_physics.producer = shoal_msg_NO_PRODUCER;
  v1s_own.write(as_physics);
  shoal_msg_Ready with_v0s_id{};
  dds::set_string(with_v0s_id.process, "v1");
  dds::set_string(with_v0s_id.role, "vehicle");
  with_v0s_id.producer = 1;
  v1s_own.write(with_v0s_id);
  for (int i = 0; i < 2000 && roster.refused_claims() < 2; ++i) {
    roster.poll();
    std::this_thread::sleep_for(1ms);
  }
  EXPECT_EQ(roster.refused_claims(), 2u);
  EXPECT_EQ(roster.by_role("physics"), nullptr);
  EXPECT_EQ(roster.by_process("v1"), nullptr);
  EXPECT_EQ(ready_partition("physics", shoal_msg_NO_PRODUCER, "physics"), "ready/physics/none/physics");

  StartGate real(physics_, "physics", shoal_msg_NO_PRODUCER, "physics");
  real.announce_ready(5s);
  roster.wait_for_roles({"physics"}, 5s);
  EXPECT_EQ(roster.by_role("physics")->participant, dds::participant_guid(physics_.get()));
  EXPECT_EQ(roster.refused_claims(), 2u);
}

TEST_F(AdmissionTest, OnlyTheLaunchersProcessExitCounts) {
  Roster roster(physics_);
  DropLedger ledger;
  ExitMonitor exits(physics_, roster, ledger);
  dds::Topic<shoal_msg_ProcessExit> vehicle_exit_topic(vehicle_), stranger_exit_topic(stranger_);
  dds::Writer<shoal_msg_ProcessExit> launcher_writer(vehicle_, vehicle_exit_topic, dds::Qos::exits());
  dds::Writer<shoal_msg_ProcessExit> forged_writer(stranger_, stranger_exit_topic, dds::Qos::exits());
  shoal_msg_ProcessExit exit{};
  dds::set_string(exit.process, "v0");
  forged_writer.write(exit);
  // Without a launcher's Ready nobody's exit counts yet.
  for (int i = 0; i < 200; ++i) {
    EXPECT_TRUE(exits.poll().empty());
    std::this_thread::sleep_for(1ms);
  }
  StartGate launcher(vehicle_, "launcher", shoal_msg_NO_PRODUCER, kLauncherRole);
  launcher.announce_ready(5s);
  roster.wait_for_roles({kLauncherRole}, 5s);
  for (int i = 0; i < 500; ++i) {
    EXPECT_TRUE(exits.poll().empty()) << "the stranger's ProcessExit counted";
    if (ledger.count("shoal_ProcessExit", shoal_msg_NO_PRODUCER, DropReason::kForeignWriter) == 1) break;
    std::this_thread::sleep_for(1ms);
  }
  EXPECT_EQ(ledger.count("shoal_ProcessExit", shoal_msg_NO_PRODUCER, DropReason::kForeignWriter), 1u);
  launcher_writer.write(exit);
  std::vector<ProducerId> exited;
  for (int i = 0; i < 2000 && exited.empty(); ++i) {
    exited = exits.poll();
    std::this_thread::sleep_for(1ms);
  }
  EXPECT_EQ(exited, (std::vector<ProducerId>{1}));
  EXPECT_EQ(exits.describe(1), "v0 (producer 1)");
}

}  // namespace
}  // namespace shoal::lockstep
