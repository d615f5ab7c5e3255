// shoal-comms in lockstep over DDS on loopback: this test plays physics (GroundTruth, which
// carries Tick's last and names the agents that transmitted) and the five agents
// (ModemTransmission, ModemDeliveries) on its own allocated domain, against the real process.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "shoal/common/domain_allocator.hpp"
#include "shoal/common/lockstep_dds.hpp"
#include "stand_in_roster.hpp"
#include "test_support.hpp"

namespace shoal {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;

constexpr int kVehicles = 4;
constexpr int kNodes = kVehicles + 1;  // ROSV 0, vehicles 1..4 (channel names rosv, v0..v3)
constexpr uint32_t kTicks = 10;        // k = 0 .. 9, the last one with last = true
constexpr double kTickS = 0.02;
constexpr uint16_t kSender = 1;        // the first vehicle ("v0" on the channel)
constexpr uint32_t kSendTick = 3;      // its frame is in AgentOutput{3}: it leaves at t_4
constexpr uint32_t kSeq = 42;
constexpr double kTxS = (kSendTick + 1) * kTickS;
const std::vector<uint16_t> kEveryone{0, 1, 2, 3, 4};

// A frame as one agent's ModemDeliveries reader saw it, for its own dst.
struct Received {
  uint32_t k;
  uint16_t src;
  uint32_t seq;
  double t_tx;
  double t_rx;
  std::vector<uint8_t> payload;
};

struct CsvFile {
  std::string header;
  std::vector<std::vector<std::string>> rows;
};

CsvFile read_csv(const fs::path& path) {
  CsvFile csv;
  std::ifstream in(path);
  std::getline(in, csv.header);
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> cells;
    std::stringstream s(line);
    for (std::string cell; std::getline(s, cell, ',');) cells.push_back(cell);
    if (!line.empty() && line.back() == ',') cells.emplace_back();
    csv.rows.push_back(cells);
  }
  return csv;
}

// Physics and the five agents on one participant, with as many endpoints as the real swarm in
// lockstep (one ModemTransmission writer and one ModemDeliveries reader per agent), and
// shoal-comms started against them on a domain of the test's own.
class CommsProcessTest : public test::ShoalTest {
 protected:
  void SetUp() override {
    test::ShoalTest::SetUp();
    scenario_ = dir_.write("scenario.yaml", "comms: {profile: ideal}\nrun: {tick_s: 0.02}\n");
    fs::create_directories(run_dir_);
    participant_.emplace(domain_.id());
    auto& p = *participant_;
    truth_topic_.emplace(p);
    transmission_topic_.emplace(p);
    deliveries_topic_.emplace(p);
    command_topic_.emplace(p);
    event_topic_.emplace(p);
    truth_writer_.emplace(p, *truth_topic_, qos_);
    command_writer_.emplace(p, *command_topic_, qos_);
    event_reader_.emplace(p, *event_topic_, qos_);
    for (int n = 0; n < kNodes; ++n) {
      transmission_writers_.emplace_back(p, *transmission_topic_, qos_,
                                         lockstep::producer_partition(static_cast<lockstep::ProducerId>(n)));
      delivery_readers_.emplace_back(p, *deliveries_topic_, qos_,
                                     lockstep::receiver_partition(static_cast<lockstep::ProducerId>(n)));
    }
    for (int n = 0; n < kNodes; ++n) {
      bodies_[n].kind = n == 0 ? shoal_msg_BODY_ROSV : shoal_msg_BODY_VEHICLE;
      bodies_[n].id = static_cast<uint16_t>(n);
      bodies_[n].p_W[0] = 10.0 * n;  // 10 m apart along north
      bodies_[n].p_W[2] = n == 0 ? 0.0 : 20.0;
      bodies_[n].q_W[0] = 1.0;
    }
  }

  std::string log() const { return test::read_file(dir_.path() / "comms.log"); }

  // Starts shoal-comms and waits for its Ready and for our writers to see its readers.
  void start() {
    gates_ = test::stand_in_roster(*participant_, "test-physics", kNodes);
    lockstep::StartGate& gate = *gates_.front();
    const fs::path comms = test::binary_dir() / "bin" / "shoal-comms";
    child_ = std::make_unique<test::Child>(
        std::vector<std::string>{comms.string(), "--scenario", scenario_.string(), "--domain",
                                 std::to_string(domain_.id()), "--run-dir", run_dir_.string(), "--name", "comms"},
        dir_.path() / "comms.log");
    ASSERT_NO_THROW(gate.wait_for({"comms"}, 60s)) << log();
    ASSERT_TRUE(test::eventually([&] {
      if (truth_writer_->matched() < 1 || command_writer_->matched() < 1) return false;
      for (const auto& w : transmission_writers_) {
        if (w.matched() < 1) return false;
      }
      return true;
    }, 30s));
  }

  // Takes what every agent's reader holds. Each reader is in its receiver's partition, as an
  // agent's is, so it must never see another receiver's deliveries.
  void drain() {
    for (int n = 0; n < kNodes; ++n) {
      for (const auto& sample : delivery_readers_[static_cast<size_t>(n)].take()) {
        EXPECT_EQ(sample->dst, n) << "the reader in " << lockstep::receiver_partition(static_cast<uint16_t>(n))
                                  << " got ModemDeliveries for " << sample->dst;
        if (sample->dst != n) continue;
        ++messages_[sample->dst][sample->k];
        for (const shoal_msg_Delivery& d : dds::sequence_view(sample->deliveries)) {
          const auto payload = dds::sequence_view(d.frame.payload);
          received_[sample->dst].push_back(
              {sample->k, d.frame.src, d.frame.seq, d.t_tx, d.t_rx, {payload.begin(), payload.end()}});
        }
      }
    }
    for (const auto& sample : event_reader_->take()) {
      events_.push_back({sample->fault_id, sample->k, sample->kind, static_cast<bool>(sample->active),
                         sample->description});
    }
  }

  void write_transmission() {
    shoal_msg_ModemFrame frame{};
    frame.src = kSender;
    frame.dst = shoal_msg_BROADCAST;
    frame.seq = kSeq;
    dds::point_sequence(frame.payload, std::span<uint8_t>(payload_));
    shoal_msg_ModemTransmission transmission{};
    transmission.src = kSender;
    transmission.k = kSendTick;
    dds::point_sequence(transmission.frames, std::span<shoal_msg_ModemFrame>(&frame, 1));
    transmission_writers_[kSender].write(transmission);
  }

  // Every agent in `nodes` has its ModemDeliveries{k}.
  template <class Nodes>
  bool deliveries_in(uint32_t k, const Nodes& nodes) {
    drain();
    for (uint16_t dst : nodes) {
      if (messages_[dst][k] < 1) return false;
    }
    return true;
  }

  // Runs ticks 0 .. kTicks−1 like physics and the agents in lockstep: GroundTruth{k} (naming
  // kSender at kSendTick + 1), wait for every agent's deliveries, then `before_outputs(k)` and
  // vehicle kSender's ModemTransmission{kSendTick} with one 6-byte frame — at once, or with
  // `late_transmission` only once GroundTruth{kSendTick + 1} is out, after `while_waiting()`.
  // live(k): tick k's live set (GroundTruth{k}.live), whose agents are waited for.
  void run(const std::function<void(uint32_t)>& before_outputs = [](uint32_t) {}, bool late_transmission = false,
           const std::function<void()>& while_waiting = [] {},
           const std::function<std::vector<uint16_t>(uint32_t)>& live = [](uint32_t) { return kEveryone; }) {
    for (uint32_t k = 0; k < kTicks; ++k) {
      std::vector<uint16_t> live_ids = live(k);
      std::vector<uint16_t> transmitted;
      if (k == kSendTick + 1) transmitted.push_back(kSender);
      shoal_msg_GroundTruth truth{};
      truth.k = k;
      truth.t = k * kTickS;
      truth.last = k + 1 == kTicks;
      dds::point_sequence(truth.live, std::span<uint16_t>(live_ids));
      dds::point_sequence(truth.transmitted, std::span<uint16_t>(transmitted));
      dds::point_sequence(truth.bodies, std::span<shoal_msg_BodyState>(bodies_));
      truth_writer_->write(truth);
      if (late_transmission && k == kSendTick + 1) {
        while_waiting();
        write_transmission();
      }
      ASSERT_TRUE(test::eventually([&] { return deliveries_in(k, live_ids); }, 30s))
          << "ModemDeliveries of tick " << k << "\n" << log();
      before_outputs(k);
      if (k == kSendTick && !late_transmission) write_transmission();
    }
    const auto status = child_->wait(30s);
    ASSERT_TRUE(status.has_value()) << "shoal-comms did not exit after the last tick\n" << log();
    EXPECT_TRUE(WIFEXITED(*status) && WEXITSTATUS(*status) == 0) << log();
    drain();
  }

  // The frame of kSender reached exactly `dsts`, once each, at tick kSendTick + 1.
  void expect_frame_at(const std::vector<uint16_t>& dsts) {
    for (uint16_t dst = 0; dst < kNodes; ++dst) {
      const bool expected = std::find(dsts.begin(), dsts.end(), dst) != dsts.end();
      if (!expected) {
        EXPECT_TRUE(received_[dst].empty()) << "dst " << dst;
        continue;
      }
      ASSERT_EQ(received_[dst].size(), 1u) << "dst " << dst;
      const Received& r = received_[dst].front();
      EXPECT_EQ(r.k, kSendTick + 1) << "dst " << dst;  // one tick later, never in the sender's tick
      EXPECT_EQ(r.src, kSender);
      EXPECT_EQ(r.seq, kSeq);
      EXPECT_DOUBLE_EQ(r.t_tx, kTxS);
      EXPECT_DOUBLE_EQ(r.t_rx, kTxS);  // ideal: no air time, no flight time
      EXPECT_EQ(r.payload, std::vector<uint8_t>(payload_.begin(), payload_.end()));
    }
  }

  // comms.csv has the documented header and one row per receiver of the frame, by dst name.
  std::map<std::string, std::vector<std::string>> comms_rows() const {
    const CsvFile csv = read_csv(run_dir_ / "comms.csv");
    EXPECT_EQ(csv.header, "t_tx,t_rx,src,dst,seq,bytes,range_m,fate,cause");
    std::map<std::string, std::vector<std::string>> by_dst;
    for (const auto& row : csv.rows) {
      EXPECT_EQ(row.size(), 9u);
      if (row.size() != 9u) continue;
      EXPECT_TRUE(by_dst.emplace(row[3], row).second) << "two rows for " << row[3];
      EXPECT_EQ(row[2], "v0");
      EXPECT_EQ(row[4], std::to_string(kSeq));
      EXPECT_EQ(row[5], "6");
      EXPECT_DOUBLE_EQ(std::stod(row[0]), kTxS);
    }
    return by_dst;
  }

  static void expect_delivered(const std::vector<std::string>& row) {
    ASSERT_EQ(row.size(), 9u);
    EXPECT_DOUBLE_EQ(std::stod(row[1]), kTxS);
    EXPECT_EQ(row[7], "delivered");
    EXPECT_EQ(row[8], "");
  }

  // Runs every tick with everyone live; `commands` are written at tick 1, and their
  // `events` FaultEvents are in before the frame is handed over (it leaves at t_4).
  void run_with_commands(const std::vector<shoal_msg_FaultCommand>& commands, size_t events) {
    run([&](uint32_t k) {
      if (k == 1) {
        for (const auto& c : commands) command_writer_->write(c);
      }
      if (k == kSendTick) {
        ASSERT_TRUE(test::eventually([&] { drain(); return events_.size() >= events; }, 10s)) << log();
      }
    });
  }

  static shoal_msg_FaultCommand command(uint32_t fault_id, shoal_msg_FaultKind kind, uint16_t src, uint16_t dst) {
    shoal_msg_FaultCommand c{};
    c.fault_id = fault_id;
    c.kind = kind;
    c.src = src;
    c.dst = dst;
    c.both_ways = false;
    c.start_t = -1.0;     // at once
    c.duration_s = -1.0;  // until cleared
    dds::set_string(c.origin, "test");
    return c;
  }

  struct Event {
    uint32_t fault_id;
    uint32_t k;
    shoal_msg_FaultKind kind;
    bool active;
    std::string description;
  };

  test::TempDir dir_;
  fs::path scenario_;
  fs::path run_dir_ = dir_.path() / "run";
  DomainLease domain_ = allocate_domain();
  dds::Qos qos_ = dds::Qos::lockstep();
  std::optional<dds::Participant> participant_;
  std::optional<dds::Topic<shoal_msg_GroundTruth>> truth_topic_;
  std::optional<dds::Topic<shoal_msg_ModemTransmission>> transmission_topic_;
  std::optional<dds::Topic<shoal_msg_ModemDeliveries>> deliveries_topic_;
  std::optional<dds::Topic<shoal_msg_FaultCommand>> command_topic_;
  std::optional<dds::Topic<shoal_msg_FaultEvent>> event_topic_;
  std::optional<dds::Writer<shoal_msg_GroundTruth>> truth_writer_;
  std::optional<dds::Writer<shoal_msg_FaultCommand>> command_writer_;
  std::optional<dds::Reader<shoal_msg_FaultEvent>> event_reader_;
  std::vector<dds::Writer<shoal_msg_ModemTransmission>> transmission_writers_;
  std::vector<std::unique_ptr<lockstep::StartGate>> gates_;
  std::vector<dds::Reader<shoal_msg_ModemDeliveries>> delivery_readers_;
  std::array<shoal_msg_BodyState, kNodes> bodies_{};
  std::array<uint8_t, 6> payload_{1, 2, 3, 4, 5, 6};
  std::unique_ptr<test::Child> child_;

  std::map<uint16_t, std::map<uint32_t, int>> messages_;  // dst -> k -> ModemDeliveries samples
  std::map<uint16_t, std::vector<Received>> received_;    // dst -> frames delivered to it
  std::vector<Event> events_;
};

TEST_F(CommsProcessTest, IdealFrameArrivesOneTickLaterAtEveryOtherNodeOnceAndIsRecorded) {
  ASSERT_NO_FATAL_FAILURE(start());
  ASSERT_NO_FATAL_FAILURE(run());

  // One ModemDeliveries per receiver and tick, nothing twice; tick 0's are all empty.
  for (uint16_t dst = 0; dst < kNodes; ++dst) {
    ASSERT_EQ(messages_[dst].size(), kTicks) << "dst " << dst;
    for (const auto& [k, count] : messages_[dst]) EXPECT_EQ(count, 1) << "dst " << dst << " tick " << k;
  }
  expect_frame_at({0, 2, 3, 4});
  const auto rows = comms_rows();
  ASSERT_EQ(rows.size(), static_cast<size_t>(kNodes - 1));
  for (const std::string dst : {"rosv", "v1", "v2", "v3"}) {
    ASSERT_TRUE(rows.contains(dst)) << dst;
    expect_delivered(rows.at(dst));
  }
  EXPECT_TRUE(events_.empty());
}

// A FaultCommand cutting v0 -> rosv takes effect (FaultEvent) before the frame leaves, so the
// ROSV does not get it and comms.csv says why; a command naming a node the scenario does not
// have is refused with a FaultEvent, and changes nothing.
TEST_F(CommsProcessTest, FaultCommandCutsTheLinkAndIsAnnouncedRefusedCommandChangesNothing) {
  ASSERT_NO_FATAL_FAILURE(start());
  ASSERT_NO_FATAL_FAILURE(run_with_commands({command(100, shoal_msg_FAULT_CUT_LINK, kSender, 0),
                                              // no node 9 in a swarm of four
                                              command(101, shoal_msg_FAULT_CUT_LINK, kSender, 9)},
                                             2));
  ASSERT_EQ(events_.size(), 2u);
  std::map<uint32_t, Event> by_id;
  for (const Event& e : events_) by_id.emplace(e.fault_id, e);
  ASSERT_TRUE(by_id.contains(100) && by_id.contains(101));
  EXPECT_TRUE(by_id.at(100).active);
  EXPECT_EQ(by_id.at(100).kind, shoal_msg_FAULT_CUT_LINK);
  EXPECT_LE(by_id.at(100).k, kSendTick);
  EXPECT_FALSE(by_id.at(101).active);
  EXPECT_NE(by_id.at(101).description.find("refused"), std::string::npos) << by_id.at(101).description;

  expect_frame_at({2, 3, 4});
  const auto rows = comms_rows();
  ASSERT_EQ(rows.size(), static_cast<size_t>(kNodes - 1));
  ASSERT_TRUE(rows.contains("rosv"));
  EXPECT_EQ(rows.at("rosv")[7], "fault");
  EXPECT_EQ(rows.at("rosv")[1], "");
  for (const std::string dst : {"v1", "v2", "v3"}) {
    ASSERT_TRUE(rows.contains(dst)) << dst;
    expect_delivered(rows.at(dst));
  }
}

// A partition {rosv, v0} | {v1, v2, v3} (groups[i] = group of node i) keeps v0's frame on
// its side.
TEST_F(CommsProcessTest, PartitionCommandCutsExactlyTheLinksBetweenGroups) {
  ASSERT_NO_FATAL_FAILURE(start());
  auto partition = command(7, shoal_msg_FAULT_PARTITION, 0, 0);
  std::array<uint16_t, kNodes> groups{0, 0, 1, 1, 1};
  dds::point_sequence(partition.groups, std::span<uint16_t>(groups));
  ASSERT_NO_FATAL_FAILURE(run_with_commands({partition}, 1));
  ASSERT_EQ(events_.size(), 1u);
  EXPECT_TRUE(events_[0].active);
  EXPECT_EQ(events_[0].kind, shoal_msg_FAULT_PARTITION);
  expect_frame_at({0});
  const auto rows = comms_rows();
  ASSERT_EQ(rows.size(), static_cast<size_t>(kNodes - 1));
  expect_delivered(rows.at("rosv"));
  for (const std::string dst : {"v1", "v2", "v3"}) {
    ASSERT_TRUE(rows.contains(dst)) << dst;
    EXPECT_EQ(rows.at(dst)[7], "fault") << dst;
  }
}

// A loss override with src = BROADCAST acts on every link: loss 1 loses the frame everywhere.
TEST_F(CommsProcessTest, LossOverrideOnEveryLinkLosesTheFrameEverywhere) {
  ASSERT_NO_FATAL_FAILURE(start());
  auto loss = command(8, shoal_msg_FAULT_OVERRIDE_LOSS, shoal_msg_BROADCAST, shoal_msg_BROADCAST);
  loss.value = 1.0;
  ASSERT_NO_FATAL_FAILURE(run_with_commands({loss}, 1));
  ASSERT_EQ(events_.size(), 1u);
  EXPECT_TRUE(events_[0].active);
  EXPECT_EQ(events_[0].kind, shoal_msg_FAULT_OVERRIDE_LOSS);
  expect_frame_at({});
  const auto rows = comms_rows();
  ASSERT_EQ(rows.size(), static_cast<size_t>(kNodes - 1));
  for (const auto& [dst, row] : rows) {
    EXPECT_EQ(row[7], "random_loss") << dst;
    EXPECT_EQ(row[1], "") << dst;
  }
}

// The channel waits for the ModemTransmission that GroundTruth names, however late it comes:
// no ModemDeliveries{kSendTick + 1} goes out before it, and then the frame is delivered as if it
// had come in time. In every other tick nobody is named and nothing is waited for.
TEST_F(CommsProcessTest, WaitsForTheTransmissionGroundTruthNames) {
  ASSERT_NO_FATAL_FAILURE(start());
  bool sent_early = false;
  ASSERT_NO_FATAL_FAILURE(run([](uint32_t) {}, true, [&] {
    std::this_thread::sleep_for(300ms);
    sent_early = deliveries_in(kSendTick + 1, std::array<uint16_t, 1>{0});
  }));
  EXPECT_FALSE(sent_early) << "ModemDeliveries{" << kSendTick + 1 << "} went out before the transmission it waits for";
  for (uint16_t dst = 0; dst < kNodes; ++dst) EXPECT_EQ(messages_[dst].size(), kTicks) << "dst " << dst;
  expect_frame_at({0, 2, 3, 4});
}

// An agent out of the live set (vehicle 4 from tick 2 on, as after its ProcessExit) is sent no
// more ModemDeliveries — its reader stays matched until its lease runs out, and samples it
// cannot acknowledge would fill the writer's history — while comms.csv still has its fates.
TEST_F(CommsProcessTest, NoDeliveriesToAnAgentOutOfTheLiveSet) {
  ASSERT_NO_FATAL_FAILURE(start());
  const std::vector<uint16_t> without_last{0, 1, 2, 3};
  ASSERT_NO_FATAL_FAILURE(run([](uint32_t) {}, false, [] {},
                              [&](uint32_t k) { return k < 2 ? kEveryone : without_last; }));
  for (uint16_t dst : without_last) EXPECT_EQ(messages_[dst].size(), kTicks) << "dst " << dst;
  EXPECT_EQ(messages_[4].size(), 2u) << "ModemDeliveries of ticks 0 and 1 only";
  expect_frame_at({0, 2, 3});
  const auto rows = comms_rows();
  ASSERT_TRUE(rows.contains("v3")) << "comms.csv records the frame's fate at v3 (node 4) too";
  expect_delivered(rows.at("v3"));
}

// The same refusals as every swarm process (process_main): a bad scenario, or a bad --set, exits 2
// before anything starts; --set is taken. (It used to exit 1 here, and 105 for a missing file.)
TEST(CommsProcessRefusalTest, BadScenarioSetOrFileExitsTwo) {
  test::TempDir dir;
  const auto bad = dir.write("bad.yaml", "name: bad\nrosv:\n  no_such_key: 1\n");
  const auto good = dir.write("good.yaml", "name: good\n");
  const fs::path comms = test::binary_dir() / "bin" / "shoal-comms";
  for (const auto& args : std::vector<std::vector<std::string>>{
           {"--scenario", bad.string()},
           {"--scenario", good.string(), "--set", "comms.loss=2"},
           {"--scenario", (dir.path() / "missing.yaml").string()}}) {
    std::vector<std::string> argv{comms.string(), "--domain", "1"};
    argv.insert(argv.end(), args.begin(), args.end());
    test::Child child(argv, dir.path() / "comms.out");
    const auto status = child.wait(15s);
    ASSERT_TRUE(status.has_value()) << "shoal-comms did not exit";
    EXPECT_TRUE(WIFEXITED(*status) && WEXITSTATUS(*status) == 2)
        << ::testing::PrintToString(args) << ": " << test::read_file(dir.path() / "comms.out");
  }
}

}  // namespace
}  // namespace shoal
