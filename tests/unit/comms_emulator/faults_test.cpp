// Injected faults (issue 5, "Faults" and "What it must show"): a fault window starts and ends
// at its scheduled tick, a partition cuts exactly the links between groups, a cleared fault
// restores the link; silence, loss and latency overrides; every change gives an event, and a
// command that cannot be applied is refused without changing anything.
#include "shoal/comms/faults.hpp"

#include <gtest/gtest.h>

#include <map>
#include <set>
#include <string>
#include <vector>

#include "channel_harness.hpp"
#include "shoal/comms/acoustic_channel.hpp"
#include "test_support.hpp"

namespace shoal::comms {
namespace {

using test::ChannelDriver;
using test::frame;
using test::kRosv;
using test::kV0;
using test::kV1;
using test::kV2;
using test::kV3;
using test::scenario;

class FaultsTest : public shoal::test::ShoalTest {};

// Faults and commands built field by field (the structs have many optional members).
Fault fault(FaultKind kind) {
  Fault f;
  f.kind = kind;
  return f;
}
Fault with_node(Fault f, std::string node) {
  f.node = std::move(node);
  return f;
}
Fault with_link(Fault f, std::string src, std::string dst) {
  f.src = std::move(src);
  f.dst = std::move(dst);
  return f;
}
FaultCommand start(std::uint64_t id, Fault f, std::string origin = "command") {
  FaultCommand command;
  command.fault_id = id;
  command.fault = std::move(f);
  command.origin = std::move(origin);
  return command;
}
FaultCommand clear(std::uint64_t id, std::string origin = "command") {
  FaultCommand command;
  command.fault_id = id;
  command.action = FaultCommand::Action::kClear;
  command.origin = std::move(origin);
  return command;
}

// Every node sends one frame per tick (seq = the tick of the inputs) from tick 1 to `last`.
void everyone_talks(ChannelDriver& driver, lockstep::TickIndex last,
                    const std::map<lockstep::TickIndex, std::vector<FaultCommand>>& commands = {}) {
  while (driver.next_k() <= last) {
    const lockstep::TickIndex k = driver.next_k();
    std::vector<ModemFrame> frames;
    if (k > 0) {
      for (NodeId n = 0; n < 5; ++n) frames.push_back(frame(n, k, 8));
    }
    const auto found = commands.find(k);
    driver.tick(std::move(frames),
                found == commands.end() ? std::vector<FaultCommand>{} : found->second);
  }
  driver.tick();
}

std::vector<FaultEventRecord> all_events(const ChannelDriver& driver) {
  std::vector<FaultEventRecord> events;
  for (const ChannelOutputs& out : driver.outputs()) {
    events.insert(events.end(), out.fault_events.begin(), out.fault_events.end());
  }
  return events;
}

TEST_F(FaultsTest, FaultWindowStartsAndEndsAtItsScheduledTick) {
  // One way: v0 -> rosv is cut from t = 1.0 s (tick 50) for 0.5 s (until tick 75).
  ChannelDriver driver(
      scenario("comms: {profile: ideal}\n"
               "faults:\n  - {kind: cut_link, src: v0, dst: rosv, both_ways: false, at_s: 1.0,"
               " duration_s: 0.5}\n"));
  everyone_talks(driver, 100);
  for (lockstep::TickIndex k = 1; k <= 100; ++k) {
    const FrameRecord cut = driver.record_of(kV0, k, kRosv);
    if (k >= 50 && k < 75) {
      EXPECT_EQ(cut.fate, Fate::kFault) << k;
      EXPECT_EQ(cut.cause, "cut_link (fault 1)");
    } else {
      EXPECT_EQ(cut.fate, Fate::kDelivered) << k;
    }
    EXPECT_EQ(driver.record_of(kRosv, k, kV0).fate, Fate::kDelivered) << "the other way, " << k;
    EXPECT_EQ(driver.record_of(kV0, k, kV1).fate, Fate::kDelivered) << "another link, " << k;
  }
  const std::vector<FaultEventRecord> events = all_events(driver);
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[0], (FaultEventRecord{.fault_id = 1,
                                         .k = 50,
                                         .t_s = 1.0,
                                         .kind = FaultKind::kCutLink,
                                         .active = true,
                                         .refused = false,
                                         .description = "cut_link v0->rosv (scenario)"}));
  EXPECT_EQ(events[1].k, 75u);
  EXPECT_FALSE(events[1].active);
  EXPECT_EQ(events[1].description, "ended: cut_link v0->rosv (scenario)");
}

// The ROSV downlink: every rosv -> vehicle link, nothing else; a sensor fault before it keeps
// its id (1) and is not the channel's.
TEST_F(FaultsTest, CutDownlinkCutsEveryRosvToVehicleLinkOnly) {
  ChannelDriver driver(
      scenario("comms: {profile: ideal}\n"
               "faults:\n  - {kind: sensor, at_s: 0, node: v0, sensor: dvl, mode: off}\n"
               "  - {kind: cut_downlink, at_s: 0.2, duration_s: 0.2}\n"));
  everyone_talks(driver, 30);
  int cut = 0;
  for (const FrameRecord& r : driver.records()) {
    const bool window = r.t_tx_s > 0.2 - 1e-9 && r.t_tx_s < 0.4 - 1e-9;
    if (window && r.src == kRosv) {
      EXPECT_EQ(r.fate, Fate::kFault) << node_name(r.dst);
      EXPECT_EQ(r.cause, "cut_downlink (fault 2)");
      ++cut;
    } else {
      EXPECT_EQ(r.fate, Fate::kDelivered) << node_name(r.src) << "->" << node_name(r.dst) << " at " << r.t_tx_s;
    }
  }
  EXPECT_EQ(cut, 10 * 4);
  const std::vector<FaultEventRecord> events = all_events(driver);
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[0].fault_id, 2u);
  EXPECT_EQ(events[0].description, "cut_downlink rosv->every vehicle (scenario)");
}

TEST_F(FaultsTest, PartitionCutsExactlyTheLinksBetweenGroups) {
  ChannelDriver driver(
      scenario("comms: {profile: ideal}\n"
               "faults:\n  - {kind: partition, at_s: 0.1, groups: [[rosv, v0], [v1, v2, v3]]}\n"));
  everyone_talks(driver, 20);
  const std::set<NodeId> first{kRosv, kV0};
  int cut = 0;
  for (const FrameRecord& r : driver.records()) {
    const bool between = first.contains(r.src) != first.contains(r.dst);
    if (r.t_tx_s < 0.1 - 1e-9) {
      EXPECT_EQ(r.fate, Fate::kDelivered);
    } else if (between) {
      EXPECT_EQ(r.fate, Fate::kFault) << node_name(r.src) << "->" << node_name(r.dst);
      EXPECT_EQ(r.cause, "partition (fault 1)");
      ++cut;
    } else {
      EXPECT_EQ(r.fate, Fate::kDelivered) << node_name(r.src) << "->" << node_name(r.dst);
    }
  }
  EXPECT_EQ(cut, 16 * 12);  // 12 directed links between the groups, ticks 5..20
  EXPECT_EQ(all_events(driver).front().description, "partition rosv+v0 | v1+v2+v3 (scenario)");
}

TEST_F(FaultsTest, NodesInNoGroupFormAGroupOfTheirOwn) {
  ChannelDriver driver(
      scenario("comms: {profile: ideal}\nfaults:\n  - {kind: partition, at_s: 0, groups: [[rosv], "
               "[v0]]}\n"));
  everyone_talks(driver, 2);
  EXPECT_EQ(driver.record_of(kV1, 1, kV2).fate, Fate::kDelivered);  // both in the rest
  EXPECT_EQ(driver.record_of(kV1, 1, kV0).fate, Fate::kFault);
  EXPECT_EQ(driver.record_of(kV1, 1, kRosv).fate, Fate::kFault);
  EXPECT_EQ(driver.record_of(kRosv, 1, kV0).fate, Fate::kFault);
}

TEST_F(FaultsTest, ClearedFaultRestoresTheLink) {
  // A command cuts v1 <-> v2 at tick 10 until cleared; a second command clears it at tick 20.
  ChannelDriver driver(scenario("comms: {profile: ideal}\n"));
  const FaultCommand cut =
      start(100, with_link(fault(FaultKind::kCutLink), "v1", "v2"), "shoal fault");
  everyone_talks(driver, 30, {{10, {cut}}, {20, {clear(100, "shoal fault")}}});
  for (lockstep::TickIndex k = 1; k <= 30; ++k) {
    const Fate expected = k >= 10 && k < 20 ? Fate::kFault : Fate::kDelivered;
    EXPECT_EQ(driver.record_of(kV1, k, kV2).fate, expected) << k;
    EXPECT_EQ(driver.record_of(kV2, k, kV1).fate, expected) << k;  // both ways by default
    EXPECT_EQ(driver.record_of(kV1, k, kV3).fate, Fate::kDelivered) << k;
  }
  const std::vector<FaultEventRecord> events = all_events(driver);
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[0].k, 10u);
  EXPECT_TRUE(events[0].active);
  EXPECT_EQ(events[0].description, "cut_link v1<->v2 (shoal fault)");
  EXPECT_EQ(events[1].k, 20u);
  EXPECT_FALSE(events[1].active);
  EXPECT_EQ(events[1].description, "cleared (shoal fault): cut_link v1<->v2 (shoal fault)");
}

TEST_F(FaultsTest, SilencedNodeNeitherSendsNorHearsNorInterferes) {
  // nanomodem: v0 and v1 send together; with v1 silenced, v0's frame reaches the ROSV alone.
  ChannelDriver driver(
      scenario("comms: {profile: nanomodem_640}\n"
               "faults:\n  - {kind: silence_node, node: v1, at_s: 0}\n"));
  driver.place(kRosv, {0, 0, 0});
  driver.place(kV0, {100, 0, 0});
  driver.place(kV1, {-100, 0, 0});
  driver.tick();
  driver.tick({frame(kV0, 1, 32), frame(kV1, 1, 32)});
  driver.run_until(60);
  EXPECT_EQ(driver.record_of(kV0, 1, kRosv).fate, Fate::kDelivered);
  const FrameRecord from_silenced = driver.record_of(kV1, 1, kRosv);
  EXPECT_EQ(from_silenced.fate, Fate::kFault);
  EXPECT_EQ(from_silenced.cause, "silence_node (fault 1)");
  EXPECT_EQ(driver.record_of(kV0, 1, kV1).fate, Fate::kFault);
  EXPECT_EQ(driver.channel().counters().frames_sent, 1u);
}

TEST_F(FaultsTest, LossAndLatencyOverridesActOnTheirLinksWhileActive) {
  ChannelDriver driver(
      scenario("comms: {profile: ideal, extra_latency_s: 0.01}\n"
               "faults:\n"
               "  - {kind: set_loss, loss: 1, src: v0, dst: v1, both_ways: false, at_s: 0.2,"
               " duration_s: 0.2}\n"
               "  - {kind: set_latency, extra_latency_s: 0.5, at_s: 0.2, duration_s: 0.2}\n"));
  everyone_talks(driver, 60);
  for (lockstep::TickIndex k = 1; k <= 30; ++k) {
    const bool active = k >= 10 && k < 20;
    const FrameRecord lossy = driver.record_of(kV0, k, kV1);
    EXPECT_EQ(lossy.fate, active ? Fate::kRandomLoss : Fate::kDelivered) << k;
    if (active) {
      EXPECT_EQ(lossy.cause, "bernoulli p 1");
    }
    const FrameRecord late = driver.record_of(kV2, k, kV3);
    ASSERT_EQ(late.fate, Fate::kDelivered) << k;
    EXPECT_NEAR(*late.t_rx_s - late.t_tx_s, active ? 0.5 : 0.01, 1e-12) << k;
  }
}

TEST_F(FaultsTest, ScenarioLinkOverrideDelaysOneLink) {
  ChannelDriver driver(
      scenario("comms:\n  profile: ideal\n  links:\n    - {src: v0, dst: rosv, both_ways: true,"
               " extra_latency_s: 0.3}\n"));
  everyone_talks(driver, 2);
  driver.run_until(30);
  EXPECT_DOUBLE_EQ(*driver.record_of(kV0, 1, kRosv).t_rx_s - 0.02, 0.3);
  EXPECT_DOUBLE_EQ(*driver.record_of(kRosv, 1, kV0).t_rx_s - 0.02, 0.3);
  EXPECT_DOUBLE_EQ(*driver.record_of(kV1, 1, kRosv).t_rx_s, 0.02);
}

TEST_F(FaultsTest, CommandsThatCannotBeAppliedAreRefused) {
  ChannelDriver driver(
      scenario("comms: {profile: ideal}\n"
               "faults:\n  - {kind: silence_node, node: v3, at_s: 5}\n"));
  Fault too_lossy = fault(FaultKind::kSetLoss);
  too_lossy.loss = 1.5;
  Fault overlapping = fault(FaultKind::kPartition);
  overlapping.groups = {{"v0", "v1"}, {"v1"}};
  const std::vector<FaultCommand> bad{
      start(7, with_node(fault(FaultKind::kSilenceNode), "v9")),
      start(1, with_node(fault(FaultKind::kSilenceNode), "v0")),
      clear(8),
      start(9, too_lossy),
      start(10, overlapping),
      start(11, with_link(fault(FaultKind::kCutLink), "v0", "v0")),
  };
  const std::vector<FaultEventRecord> events = driver.tick({}, bad).fault_events;
  ASSERT_EQ(events.size(), bad.size());
  for (const FaultEventRecord& e : events) {
    EXPECT_TRUE(e.refused) << e.description;
    EXPECT_FALSE(e.active);
  }
  EXPECT_EQ(events[0].description, "refused (command): node 'v9' is not a node of this scenario");
  EXPECT_EQ(events[1].description, "refused (command): fault id 1 is taken");
  EXPECT_EQ(events[2].description, "refused (command): clear of fault 8 which is not in effect");
  EXPECT_EQ(events[3].description, "refused (command): set_loss needs loss in [0, 1]");
  EXPECT_EQ(events[4].description, "refused (command): partition node 'v1' is in two groups");
  EXPECT_EQ(events[5].description, "refused (command): src and dst are the same node");
  EXPECT_EQ(driver.channel().faults().active_count(), 0);

  // Clearing the scenario's fault before it starts cancels it.
  const std::vector<FaultEventRecord> cancel = driver.tick({}, {clear(1)}).fault_events;
  ASSERT_EQ(cancel.size(), 1u);
  EXPECT_EQ(cancel[0].description,
            "cancelled before it started (command): silence_node v3 (scenario)");
  driver.run_until(300);
  EXPECT_EQ(all_events(driver).size(), bad.size() + 1);  // it never started
}

TEST_F(FaultsTest, CommandForLaterStartsAtItsTickAndRunsForItsDuration) {
  ChannelDriver driver(scenario("comms: {profile: ideal}\n"));
  Fault silence = with_node(fault(FaultKind::kSilenceNode), "v2");
  silence.at_s = 0.5;
  silence.duration_s = 0.1;
  const FaultCommand later = start(50, silence);
  everyone_talks(driver, 40, {{3, {later}}});
  const std::vector<FaultEventRecord> events = all_events(driver);
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[0].k, 25u);
  EXPECT_EQ(events[1].k, 30u);
  for (lockstep::TickIndex k = 1; k <= 40; ++k) {
    const bool active = k >= 25 && k < 30;
    EXPECT_EQ(driver.record_of(kV2, k, kRosv).fate, active ? Fate::kFault : Fate::kDelivered);
    EXPECT_EQ(driver.record_of(kRosv, k, kV2).fate, active ? Fate::kFault : Fate::kDelivered);
  }
}

}  // namespace
}  // namespace shoal::comms
