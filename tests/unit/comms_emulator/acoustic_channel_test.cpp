// The acoustic channel in lockstep (DESIGN.md, "Acoustic channel", "Time and the lockstep
// protocol"; issue 5, "What it must show"): delivery timing for every profile, air time with
// padding, broadcast and range, collisions, half-duplex, the transmit queue, determinism and
// bad inputs. Scenarios are inline; the default swarm is the ROSV and four vehicles.
#include "shoal/comms/acoustic_channel.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "channel_harness.hpp"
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

class AcousticChannelTest : public shoal::test::ShoalTest {};

// The tick whose interval [t_j, t_{j+1}) contains t (its positions give the range at t).
lockstep::TickIndex tick_containing(const AcousticChannel& channel, double t_s) {
  lockstep::TickIndex j =
      static_cast<lockstep::TickIndex>(std::floor(t_s / channel.tick_time_s(1)));
  while (j > 0 && channel.tick_time_s(j) > t_s) --j;
  while (channel.tick_time_s(j + 1) <= t_s) ++j;
  return j;
}

// ---- timing -------------------------------------------------------------------------------

TEST_F(AcousticChannelTest, EveryDeliveryArrivesAtTheFirstTickAtOrAfterItsDeliveryTime) {
  // Random positions (moved every tick), sizes and send times on every profile; the queue is
  // long enough that nothing overflows. Checked for every delivered frame: due by its tick and
  // not by the one before, never in the tick its agent sent it, t_rx = t_tx + air time +
  // range/c + extra latency with the range at t_tx, and never delivered twice.
  for (const char* profile :
       {"whoi_fsk_80", "whoi_psk_490", "whoi_psk_5000", "nanomodem_640", "ideal"}) {
    SCOPED_TRACE(profile);
    const Scenario s = scenario(std::string("seed: 11\ncomms: {profile: ") + profile +
                                ", range_limit_m: 5000, tx_queue_messages: 1000,"
                                " extra_latency_s: 0.013}\n");
    const bool ideal = s.comms.profile == ModemProfile::kIdeal;
    const int max_bytes = std::min(s.comms.modem.max_message_bytes, 256);
    ChannelDriver driver(s);
    const AcousticChannel& channel = driver.channel();
    std::mt19937_64 rng(20240611);
    std::uniform_real_distribution<double> coordinate(-1000.0, 1000.0);
    std::uniform_int_distribution<int> size(1, max_bytes);
    std::bernoulli_distribution sends(0.001);  // one frame per node every 20 s on average
    std::vector<std::uint32_t> seq(5, 0);

    const lockstep::TickIndex sending_ticks = 20000;
    while (driver.next_k() < sending_ticks ||
           channel.counters().decisions() < channel.counters().frames_submitted * 4) {
      ASSERT_LT(driver.next_k(), 200000u) << "frames never settled";
      for (NodeId n = 0; n < 5; ++n) {
        driver.place(n, {coordinate(rng), coordinate(rng), 10.0 + std::abs(coordinate(rng)) / 10});
      }
      std::vector<ModemFrame> frames;
      if (driver.next_k() > 0 && driver.next_k() < sending_ticks) {
        for (NodeId n = 0; n < 5; ++n) {
          if (sends(rng)) frames.push_back(frame(n, seq[n]++, size(rng)));
        }
      }
      driver.tick(std::move(frames));
    }
    EXPECT_EQ(channel.counters().count(Fate::kQueueOverflow), 0u);

    std::set<std::tuple<NodeId, std::uint32_t, NodeId>> seen;
    std::size_t delivered = 0;
    for (lockstep::TickIndex k = 0; k < driver.outputs().size(); ++k) {
      const double t_k = channel.tick_time_s(k);
      for (const ReceiverDeliveries& receiver : driver.outputs()[k].deliveries) {
        for (const Delivery& d : receiver.deliveries) {
          ++delivered;
          const NodeId src = d.frame.src;
          EXPECT_TRUE(seen.insert({src, d.frame.seq, receiver.dst}).second) << "delivered twice";
          EXPECT_LE(d.t_rx_s, t_k);
          if (k > 0) {
            EXPECT_GT(d.t_rx_s, channel.tick_time_s(k - 1));
          }
          // The agent sent it in tick submitted − 1; it cannot arrive before tick submitted.
          const lockstep::TickIndex submitted = driver.submitted_at(src, d.frame.seq);
          EXPECT_GE(k, submitted);
          EXPECT_GE(d.t_tx_s, channel.tick_time_s(submitted));
          if (ideal) {
            EXPECT_EQ(k, submitted + 1);  // t_rx = t_tx + 13 ms: the next tick
          }

          const FrameRecord r = driver.record_of(src, d.frame.seq, receiver.dst);
          EXPECT_EQ(r.fate, Fate::kDelivered);
          ASSERT_TRUE(r.t_rx_s.has_value());
          EXPECT_EQ(*r.t_rx_s, d.t_rx_s);
          const auto& p = driver.positions_at(tick_containing(channel, d.t_tx_s));
          const double range = (p[src] - p[receiver.dst]).norm();
          EXPECT_NEAR(r.range_m, range, 1e-9);
          const double air =
              ideal ? 0.0 : air_time_s(s.comms.modem, static_cast<int>(d.frame.payload.size()));
          const double flight = ideal ? 0.0 : range / s.comms.sound_speed_mps;
          EXPECT_NEAR(d.t_rx_s, d.t_tx_s + air + flight + 0.013, 1e-9);
          EXPECT_EQ(d.frame, frame(src, d.frame.seq, static_cast<int>(d.frame.payload.size())));
        }
      }
    }
    EXPECT_GT(delivered, 50u);
    // Every frame has one fate at each of the other four nodes.
    EXPECT_EQ(driver.records().size(), channel.counters().frames_submitted * 4);
  }
}

TEST_F(AcousticChannelTest, IdealFrameSentInTickKArrivesAtTickKPlusOne) {
  ChannelDriver driver(scenario("comms: {profile: ideal}\n"));
  EXPECT_EQ(driver.tick().deliveries.size(), 5u);  // k = 0: empty deliveries for everyone
  for (const ReceiverDeliveries& r : driver.outputs()[0].deliveries)
    EXPECT_TRUE(r.deliveries.empty());
  driver.run_until(9);
  // An agent's AgentOutput{9} frame reaches the channel with the inputs of tick 10.
  const ChannelOutputs& out = driver.tick({frame(kV0, 1, 16)});
  for (const ReceiverDeliveries& r : out.deliveries) {
    if (r.dst == kV0) {
      EXPECT_TRUE(r.deliveries.empty());  // the sender does not hear itself
      continue;
    }
    ASSERT_EQ(r.deliveries.size(), 1u) << node_name(r.dst);
    EXPECT_EQ(r.deliveries[0].t_tx_s, driver.channel().tick_time_s(10));
    EXPECT_EQ(r.deliveries[0].t_rx_s, driver.channel().tick_time_s(10));
  }
  for (const ReceiverDeliveries& r : driver.tick().deliveries) EXPECT_TRUE(r.deliveries.empty());
}

TEST_F(AcousticChannelTest, PaddedModemTakesTheSameAirTimeForSixAndThirtyTwoBytes) {
  const Scenario fsk = scenario("comms: {profile: whoi_fsk_80}\n");
  EXPECT_DOUBLE_EQ(air_time_s(fsk.comms.modem, 6), air_time_s(fsk.comms.modem, 32));
  EXPECT_DOUBLE_EQ(air_time_s(fsk.comms.modem, 32), 3.2);  // one 32-byte frame at 80 bps
  const Scenario nano = scenario("comms: {profile: nanomodem_640}\n");
  EXPECT_DOUBLE_EQ(air_time_s(nano.comms.modem, 6), 6 * 8 / 640.0);
  EXPECT_DOUBLE_EQ(air_time_s(nano.comms.modem, 32), 32 * 8 / 640.0);

  // The same through the channel: t_rx − t_tx at one fixed range.
  for (const Scenario* s : {&fsk, &nano}) {
    ChannelDriver driver(*s);
    driver.place(kRosv, {0, 0, 0});
    driver.place(kV0, {150, 0, 0});
    driver.tick();
    driver.tick({frame(kV0, 1, 6)});
    driver.run_until(400);
    driver.tick({frame(kV0, 2, 32)});
    driver.run_until(800);
    const FrameRecord six = driver.record_of(kV0, 1, kRosv);
    const FrameRecord thirty_two = driver.record_of(kV0, 2, kRosv);
    ASSERT_EQ(six.fate, Fate::kDelivered);
    ASSERT_EQ(thirty_two.fate, Fate::kDelivered);
    const double six_s = *six.t_rx_s - six.t_tx_s;
    const double thirty_two_s = *thirty_two.t_rx_s - thirty_two.t_tx_s;
    if (s == &fsk) {
      EXPECT_NEAR(six_s, thirty_two_s, 1e-12);
      EXPECT_NEAR(six_s, 3.2 + 0.1, 1e-9);
    } else {
      EXPECT_NEAR(thirty_two_s - six_s, 26 * 8 / 640.0, 1e-9);
    }
  }
}

// ---- who hears what -----------------------------------------------------------------------

TEST_F(AcousticChannelTest, BroadcastIsHeardByEveryNodeInRangeWhateverItsAddress) {
  ChannelDriver driver(scenario("comms: {profile: nanomodem_640, range_limit_m: 500}\n"));
  driver.place(kRosv, {0, 0, 0});
  driver.place(kV0, {100, 0, 0});
  driver.place(kV1, {0, 499, 0});
  driver.place(kV2, {0, 0, 501});
  driver.place(kV3, {-300, 0, 0});
  driver.tick();
  driver.tick({frame(kRosv, 1, 32, /*dst=*/kV0)});
  driver.run_until(100);
  EXPECT_EQ(driver.record_of(kRosv, 1, kV0).fate, Fate::kDelivered);
  EXPECT_EQ(driver.record_of(kRosv, 1, kV1).fate,
            Fate::kDelivered);  // addressed to v0, heard by v1
  EXPECT_EQ(driver.record_of(kRosv, 1, kV3).fate, Fate::kDelivered);
  const FrameRecord far = driver.record_of(kRosv, 1, kV2);
  EXPECT_EQ(far.fate, Fate::kOutOfRange);
  EXPECT_FALSE(far.t_rx_s.has_value());
  EXPECT_DOUBLE_EQ(far.range_m, 501.0);
  EXPECT_EQ(driver.records().size(), 4u);  // no row for the sender itself
}

TEST_F(AcousticChannelTest, OverlappingFramesAtOneReceiverAreBothLostThereAndApartBothArrive) {
  // nanomodem: 32 bytes take 0.4 s. v0 and v1 are 100 m either side of the ROSV.
  ChannelDriver driver(scenario("comms: {profile: nanomodem_640}\n"));
  driver.place(kRosv, {0, 0, 0});
  driver.place(kV0, {100, 0, 0});
  driver.place(kV1, {-100, 0, 0});
  driver.place(kV2, {0, 300, 0});
  driver.place(kV3, {0, -300, 0});
  driver.tick();
  driver.tick({frame(kV0, 1, 32), frame(kV1, 1, 32)});  // same time
  driver.run_until(100);
  driver.tick({frame(kV0, 2, 32)});
  driver.run_until(115);
  driver.tick({frame(kV1, 2, 32)});  // 0.3 s later: still overlapping at the ROSV
  driver.run_until(200);
  driver.tick({frame(kV0, 3, 32)});
  driver.run_until(250);
  driver.tick({frame(kV1, 3, 32)});  // 1 s later: apart
  driver.run_until(400);

  for (const std::uint32_t seq : {1u, 2u}) {
    const FrameRecord a = driver.record_of(kV0, seq, kRosv);
    const FrameRecord b = driver.record_of(kV1, seq, kRosv);
    EXPECT_EQ(a.fate, Fate::kCollision) << seq;
    EXPECT_EQ(b.fate, Fate::kCollision) << seq;
    EXPECT_EQ(a.cause, "overlaps v1 seq " + std::to_string(seq));
    EXPECT_EQ(b.cause, "overlaps v0 seq " + std::to_string(seq));
  }
  EXPECT_EQ(driver.record_of(kV0, 3, kRosv).fate, Fate::kDelivered);
  EXPECT_EQ(driver.record_of(kV1, 3, kRosv).fate, Fate::kDelivered);
  // v2 is 316 m from both: seq 1 arrives there at the same time too.
  EXPECT_EQ(driver.record_of(kV0, 1, kV2).fate, Fate::kCollision);
}

TEST_F(AcousticChannelTest, TransmittingNodeHearsNothing) {
  // The ROSV sends 64 bytes (0.8 s on nanomodem) at tick 10; what reaches it meanwhile is lost
  // to half-duplex, and v0, on air itself while the ROSV's frame arrives, loses that one.
  ChannelDriver driver(scenario("comms: {profile: nanomodem_640}\n"));
  driver.place(kRosv, {0, 0, 0});
  driver.place(kV0, {100, 0, 0});
  driver.place(kV1, {0, 100, 0});
  driver.run_until(9);
  driver.tick({frame(kRosv, 1, 64)});  // t = 0.2, on air until 1.0
  driver.run_until(19);
  driver.tick({frame(kV0, 1, 16)});  // t = 0.4: 0.2 s on air, reaches the ROSV at 0.467
  driver.run_until(29);
  driver.tick({frame(kV1, 1, 8)});  // t = 0.6
  driver.run_until(59);
  driver.tick({frame(kV1, 2, 8)});  // t = 1.2: the ROSV is done
  driver.run_until(200);

  const FrameRecord v0_at_rosv = driver.record_of(kV0, 1, kRosv);
  EXPECT_EQ(v0_at_rosv.fate, Fate::kHalfDuplex);
  EXPECT_EQ(v0_at_rosv.cause, "receiver on air (its seq 1)");
  EXPECT_EQ(driver.record_of(kV1, 1, kRosv).fate, Fate::kHalfDuplex);
  EXPECT_EQ(driver.record_of(kV1, 2, kRosv).fate, Fate::kDelivered);
  EXPECT_EQ(driver.record_of(kRosv, 1, kV0).fate, Fate::kHalfDuplex);
  // v2, 30 m away and silent, hears the ROSV's frame overlapped by v0's: both lost there.
  EXPECT_EQ(driver.record_of(kRosv, 1, kV2).cause, "overlaps v0 seq 1");
  EXPECT_EQ(driver.record_of(kV0, 1, kV2).fate, Fate::kCollision);
}

// ---- the transmit queue -------------------------------------------------------------------

TEST_F(AcousticChannelTest, NodeSendingFasterThanItsModemQueuesThenDropsAndNeverExceedsTheBitrate) {
  // nanomodem: 64 bytes take 0.8 s = 40 ticks; v0 asks to send one every tick for 8 s.
  ChannelDriver driver(scenario("comms: {profile: nanomodem_640, tx_queue_messages: 4}\n"));
  AcousticChannel& channel = driver.channel();
  driver.tick();
  int max_queued = 0;
  for (std::uint32_t seq = 0; seq < 400; ++seq) {
    driver.tick({frame(kV0, seq, 64)});
    max_queued = std::max(max_queued, channel.queued(kV0));
    EXPECT_LE(channel.queued(kV0), 4);
  }
  EXPECT_EQ(max_queued, 4);
  driver.run_until(driver.next_k() + 300);
  EXPECT_EQ(channel.queued(kV0), 0);

  // Each frame is either dropped at every receiver or goes on air.
  std::vector<FrameRecord> sent, dropped;
  for (const FrameRecord& r : driver.records_on(kV0, kRosv)) {
    (r.fate == Fate::kQueueOverflow ? dropped : sent).push_back(r);
  }
  EXPECT_EQ(sent.size() + dropped.size(), 400u);
  EXPECT_EQ(channel.counters().count(Fate::kQueueOverflow), dropped.size() * 4);
  EXPECT_EQ(dropped.front().cause, "queue full (4 waiting)");
  EXPECT_FALSE(dropped.front().t_rx_s.has_value());
  // 8 s of asking at 0.8 s a frame: about 10 frames on air plus the 4 that were waiting.
  EXPECT_GE(sent.size(), 13u);
  EXPECT_LE(sent.size(), 15u);

  // Frames went out one after another, later than asked (queued), and delivered bits over the
  // time they took never exceed the bitrate.
  const double air = air_time_s(driver.scenario().comms.modem, 64);
  for (std::size_t i = 1; i < sent.size(); ++i) {
    EXPECT_GE(sent[i].t_tx_s, sent[i - 1].t_tx_s + air - 1e-12);
    EXPECT_EQ(sent[i].fate, Fate::kDelivered);
  }
  EXPECT_GT(sent.back().t_tx_s, channel.tick_time_s(driver.submitted_at(kV0, sent.back().seq)));
  const double span_s = *sent.back().t_rx_s - sent.front().t_tx_s;
  const double bits = 8.0 * 64.0 * static_cast<double>(sent.size());
  EXPECT_LE(bits / span_s, driver.scenario().comms.modem.bitrate_bps);
  EXPECT_GT(bits / span_s, 0.9 * driver.scenario().comms.modem.bitrate_bps);  // and it is busy
}

// ---- determinism and bad input ------------------------------------------------------------

std::vector<ChannelOutputs> busy_run(std::uint64_t seed) {
  const Scenario s = scenario("seed: " + std::to_string(seed) +
                              "\ncomms:\n  profile: nanomodem_640\n  loss: 0.1\n"
                              "  loss_model: gilbert_elliott\n  tx_queue_messages: 2\n");
  ChannelDriver driver(s);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> coordinate(-300.0, 300.0);
  // v0 asks for more than its modem carries (queue overflow), the others talk now and then.
  std::bernoulli_distribution chatty(0.2);
  std::bernoulli_distribution quiet(0.01);
  std::uint32_t seq = 0;
  for (int k = 0; k < 2000; ++k) {
    std::vector<ModemFrame> frames;
    for (NodeId n = 0; n < 5; ++n) {
      driver.place(n, {coordinate(rng), coordinate(rng), 10.0});
      const bool sends = n == kV0 ? chatty(rng) : quiet(rng);
      if (k > 0 && sends) frames.push_back(frame(n, seq++, 1 + static_cast<int>(rng() % 64)));
    }
    driver.tick(std::move(frames));
  }
  return driver.outputs();
}

TEST_F(AcousticChannelTest, SameInputsGiveTheSameOutputsBitForBit) {
  const std::vector<ChannelOutputs> a = busy_run(3);
  const std::vector<ChannelOutputs> b = busy_run(3);
  EXPECT_TRUE(a == b);
  // Every fate occurs in this run, so the comparison covers them.
  std::set<Fate> fates;
  for (const ChannelOutputs& out : a) {
    for (const FrameRecord& r : out.records) fates.insert(r.fate);
  }
  for (Fate f : {Fate::kDelivered, Fate::kRandomLoss, Fate::kCollision, Fate::kHalfDuplex,
                 Fate::kQueueOverflow}) {
    EXPECT_TRUE(fates.contains(f)) << to_string(f);
  }
  EXPECT_FALSE(a == busy_run(4));  // another seed, other random losses
}

TEST_F(AcousticChannelTest, BadInputsAreRefused) {
  const Scenario s = scenario("comms: {profile: nanomodem_640}\n");
  ChannelDriver driver(s);
  AcousticChannel& channel = driver.channel();
  ChannelInputs none;
  EXPECT_THROW(channel.step(0, none), std::invalid_argument);  // no positions
  driver.tick();
  EXPECT_THROW(driver.tick({frame(kV0, 1, 65)}), std::invalid_argument);  // > max_message_bytes
  EXPECT_THROW(driver.tick({frame(kV0, 1, 0)}), std::invalid_argument);
  EXPECT_THROW(driver.tick({frame(9, 1, 8)}), std::invalid_argument);  // no node 9
  EXPECT_THROW(driver.tick({frame(kV0, 1, 8, 7)}), std::invalid_argument);
  ChannelInputs in;
  for (NodeId n = 0; n < 5; ++n) in.positions.push_back({n, Eigen::Vector3d::Zero()});
  EXPECT_THROW(channel.step(5, in), std::invalid_argument);  // tick 1 is next
  EXPECT_NO_THROW(channel.step(1, in));
  in.positions.push_back({0, Eigen::Vector3d::Zero()});
  EXPECT_THROW(channel.step(2, in), std::invalid_argument);  // rosv twice
}

}  // namespace
}  // namespace shoal::comms
