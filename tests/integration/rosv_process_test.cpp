// shoal-rosv in lockstep over DDS: the test plays physics (RosvSensors, which carries `last`:
// a lockstep agent reads no Tick) and the channel
// (ModemDeliveries) and reads AgentOutput. The process must answer every tick once, in order,
// as producer 0, with exactly what the same core computes in-process from the same inputs,
// broadcast only in the ROSV's TDMA slot, and exit 0 after the last tick. A bad scenario is
// refused with exit 2 before anything starts.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <thread>

#include <cmath>
#include <vector>

#include "shoal/common/acoustic/tdma.hpp"
#include "shoal/common/acoustic_codec.hpp"
#include "shoal/common/domain_allocator.hpp"
#include "shoal/common/lockstep_dds.hpp"
#include "shoal/common/modem_messages.hpp"
#include "shoal/rosv/rosv_agent.hpp"
#include "shoal/common/agent_output_messages.hpp"
#include "shoal/common/modem_messages.hpp"
#include "shoal/common/sensor_messages.hpp"
#include "shoal/rosv/track.hpp"
#include "test_support.hpp"

namespace shoal {
namespace {

using namespace std::chrono_literals;

class RosvProcessTest : public test::ShoalTest {};

// What physics would report at tick k: GPS along the track (a fresh fix every 50 ticks, a
// little off it), the heading every tick, and a USBL fix of the reference vehicle every
// 25 ticks, below and aft of the ROSV.
shoal_msg_RosvSensors sensors_at(const Scenario& scenario, lockstep::TickIndex k) {
  const double t_s = k * scenario.run.tick_s;
  const rosv::TrackReference track = rosv::track_reference(scenario.track, t_s);
  shoal_msg_RosvSensors s{};
  s.k = k;
  s.t = t_s;
  s.gps_fresh = k % 50 == 0;
  s.p_W_gps[0] = track.p_W.x() + 0.3 * std::sin(0.7 * k);
  s.p_W_gps[1] = track.p_W.y() - 0.2 * std::cos(0.3 * k);
  s.heading_fresh = true;
  s.heading = track.heading_rad + 0.02 * std::sin(0.05 * k);
  s.usbl_fresh = k % 25 == 0;
  s.usbl_target = static_cast<uint16_t>(scenario.vehicles.reference + 1);
  s.p_R_ref[0] = -1.5 + 0.01 * k;
  s.p_R_ref[1] = 2.0;
  s.p_R_ref[2] = 10.0 + 0.005 * k;
  return s;
}

TEST_F(RosvProcessTest, AnswersEveryTickAsTheCoreDoesAndExitsAfterTheLast) {
  test::TempDir dir;
  const auto scenario_file = dir.write("scenario.yaml", "name: rosv-process\n");
  const Scenario scenario = load_scenario(scenario_file);
  // Past the start of the second TDMA cycle, so the ROSV's slot comes twice.
  const auto ticks = static_cast<lockstep::TickIndex>(scenario.comms.schedule.cycle_s / scenario.run.tick_s) + 50;
  DomainLease domain = allocate_domain();

  dds::Participant physics(domain.id()), channel(domain.id());
  dds::Topic<shoal_msg_RosvSensors> sensor_topic(physics);
  dds::Topic<shoal_msg_AgentOutput> output_topic(physics);
  dds::Topic<shoal_msg_ModemTransmission> transmission_topic(channel);
  dds::Topic<shoal_msg_ModemDeliveries> delivery_topic(channel);
  dds::Writer<shoal_msg_RosvSensors> sensor_writer(physics, sensor_topic, dds::Qos::lockstep(),
                                                  lockstep::receiver_partition(0));
  dds::Reader<shoal_msg_AgentOutput> outputs(physics, output_topic, dds::Qos::lockstep(),
                                             lockstep::kEveryProducerPartition);
  // Physics hears the agent's dropped samples as FaultEvents (none in a run nobody attacks).
  dds::Topic<shoal_msg_FaultEvent> event_topic(physics);
  dds::Reader<shoal_msg_FaultEvent> events(physics, event_topic, dds::Qos::lockstep());
  dds::Reader<shoal_msg_ModemTransmission> transmissions(channel, transmission_topic, dds::Qos::lockstep(),
                                                         lockstep::kEveryProducerPartition);
  dds::Writer<shoal_msg_ModemDeliveries> delivery_writer(channel, delivery_topic, dds::Qos::lockstep(),
                                                          lockstep::receiver_partition(0));
  lockstep::Barrier<shoal_msg_AgentOutput> barrier(physics, outputs, nullptr, {"AgentOutput", 30s});

  test::Child rosv({(test::binary_dir() / "bin/shoal-rosv").string(), "--scenario", scenario_file.string(), "--domain",
                    std::to_string(domain.id()), "--run-dir", dir.path().string(), "--watchdog-s", "30"},
                   dir.path() / "rosv.out");
  lockstep::StartGate channel_gate(channel, "comms", shoal_msg_NO_PRODUCER, "comms");
  channel_gate.expect(delivery_writer, 1);
  channel_gate.expect(transmissions, 1);
  channel_gate.announce_ready(30s);
  lockstep::StartGate gate(physics, "physics", shoal_msg_NO_PRODUCER, "physics");
  gate.expect(sensor_writer, 1);
  gate.expect(outputs, 1);
  gate.expect(events, 1);
  gate.announce_ready(30s);
  const auto producers = gate.wait_for({"physics", "comms", "rosv"}, 30s);
  EXPECT_EQ(producers.at("rosv"), rosv::kRosvNodeId);

  rosv::RosvAgent reference(scenario);
  const double broadcast_air_s = air_time_s(scenario.comms.modem, static_cast<int>(kRosvBroadcastFrameBytes));
  std::vector<lockstep::TickIndex> broadcast_ticks;
  uint64_t frames_rejected = 0;
  std::vector<lockstep::TickIndex> transmission_ticks;
  for (lockstep::TickIndex k = 0; k < ticks; ++k) {
    shoal_msg_RosvSensors sensors = sensors_at(scenario, k);
    sensors.last = k + 1 == ticks;
    sensor_writer.write(sensors);

    // A vehicle's state arrives at tick 20, a frame that does not decode at tick 40.
    shoal_msg_ModemDeliveries deliveries{};
    deliveries.dst = rosv::kRosvNodeId;
    deliveries.k = k;
    std::vector<uint8_t> payload;
    shoal_msg_Delivery delivery{};
    if (k == 20 || k == 40) {
      VehicleState peer;
      peer.sender_id = 2;
      peer.p_obj_V = Eigen::Vector3d(1.0, -1.5, -0.9);
      peer.t_s = 0.3;
      payload = k == 20 ? encode(peer, CodecConfig{}) : std::vector<uint8_t>{0xff, 0x01, 0x02};
      delivery.frame.src = 2;
      delivery.frame.dst = comms::kBroadcast;
      dds::point_sequence(delivery.frame.payload, std::span<uint8_t>(payload));
      delivery.t_tx = sensors.t - 0.1;
      delivery.t_rx = sensors.t;
      dds::point_sequence(deliveries.deliveries, std::span<shoal_msg_Delivery>(&delivery, 1));
    }
    delivery_writer.write(deliveries);

    auto result = barrier.wait(k, lockstep::LiveSet{0});
    ASSERT_EQ(result.samples.size(), 1u);
    const shoal_msg_AgentOutput& got = *result.samples.front();
    ASSERT_EQ(got.k, k);
    ASSERT_EQ(got.id, rosv::kRosvNodeId);
    EXPECT_EQ(got.thrust._length, 0u);
    EXPECT_EQ(got.joint_velocity._length, 0u);

    // The same inputs through the core in this process: the same numbers, bit for bit.
    rosv::RosvInputs inputs;
    inputs.sensors = to_frame(sensors);
    inputs.deliveries = comms::to_deliveries(deliveries);
    const rosv::RosvOutputs expected = reference.step(k, inputs);
    for (int j = 0; j < 3; ++j) ASSERT_EQ(got.v_W_cmd[j], expected.v_W_cmd(j)) << "tick " << k;
    ASSERT_EQ(got.yaw_rate_cmd, expected.yaw_rate_cmd_rps) << "tick " << k;
    for (int j = 0; j < 3; ++j) {
      EXPECT_EQ(got.diag.p_W_V_est[j], expected.diag.p_W_rosv_est(j));
      EXPECT_EQ(got.diag.G_d_est[j], expected.diag.G_d_est(j));
    }
    EXPECT_EQ(got.diag.frames_rejected, expected.diag.counters.frames_rejected);
    frames_rejected = expected.diag.counters.frames_rejected;
    ASSERT_EQ(got.frames._length, expected.frames.size()) << "tick " << k;
    for (uint32_t f = 0; f < got.frames._length; ++f) {
      const auto& frame = got.frames._buffer[f];
      EXPECT_EQ(frame.src, rosv::kRosvNodeId);
      EXPECT_EQ(frame.dst, comms::kBroadcast);
      EXPECT_EQ(frame.seq, expected.frames[f].seq);
      EXPECT_EQ(std::vector<uint8_t>(frame.payload._buffer, frame.payload._buffer + frame.payload._length),
                expected.frames[f].payload);
      // It leaves at t_{k+1}, which must be in a ROSV slot with room for the frame.
      EXPECT_TRUE(comms::may_transmit(scenario.comms, kRosvNode, (k + 1) * scenario.run.tick_s, broadcast_air_s))
          << "broadcast at tick " << k << " outside the ROSV's slot";
      broadcast_ticks.push_back(k);
    }
    for (const auto& t : transmissions.take()) transmission_ticks.push_back(t->k);
  }
  // The default slots are the shortest allowed, so a frame may leave only at a slot's start:
  // the first cycle's starts at t = 0, which no frame leaves at (t_tx = t_{k+1}), so the one
  // RosvBroadcast comes at the start of the second cycle's.
  const auto second_slot_tick = static_cast<lockstep::TickIndex>(
      std::lround(scenario.comms.schedule.cycle_s / scenario.run.tick_s) - 1);
  EXPECT_EQ(broadcast_ticks, std::vector<lockstep::TickIndex>{second_slot_tick});
  EXPECT_EQ(frames_rejected, 1u) << "the frame of tick 40";
  EXPECT_EQ(barrier.duplicates(), 0u);
  // The channel gets the broadcast once more, as the ModemTransmission of its tick, and nothing else.
  EXPECT_TRUE(test::eventually([&] {
    for (const auto& t : transmissions.take()) transmission_ticks.push_back(t->k);
    return transmission_ticks.size() >= 1;
  }));
  std::this_thread::sleep_for(100ms);
  for (const auto& t : transmissions.take()) transmission_ticks.push_back(t->k);
  EXPECT_EQ(transmission_ticks, broadcast_ticks);
  EXPECT_TRUE(events.take().empty()) << "the ROSV dropped a sample of the test's physics or channel";
  const auto status = rosv.wait(15s);
  ASSERT_TRUE(status.has_value()) << "shoal-rosv did not exit after the last tick";
  EXPECT_TRUE(WIFEXITED(*status) && WEXITSTATUS(*status) == 0) << test::read_file(dir.path() / "rosv.out");
}

TEST_F(RosvProcessTest, RefusesABadScenarioWithExitTwo) {
  test::TempDir dir;
  const auto scenario_file = dir.write("scenario.yaml", "name: bad\nrosv:\n  no_such_key: 1\n");
  test::Child rosv({(test::binary_dir() / "bin/shoal-rosv").string(), "--scenario", scenario_file.string()},
                   dir.path() / "rosv.out");
  const auto status = rosv.wait(15s);
  ASSERT_TRUE(status.has_value()) << "shoal-rosv did not exit on a bad scenario";
  EXPECT_TRUE(WIFEXITED(*status) && WEXITSTATUS(*status) == 2) << test::read_file(dir.path() / "rosv.out");
}

}  // namespace
}  // namespace shoal
