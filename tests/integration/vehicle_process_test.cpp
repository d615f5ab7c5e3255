// shoal-vehicle in lockstep over DDS: the test plays physics (SensorFrame, which carries
// `last`: a lockstep agent reads no Tick) and the channel (ModemDeliveries) and reads
// AgentOutput. The process must answer every tick once,
// in order, with exactly what the same core computes in-process from the same inputs, send
// its state in its TDMA slot, and exit 0 after the last tick.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <thread>

#include "shoal/common/domain_allocator.hpp"
#include "shoal/common/lockstep_dds.hpp"
#include "shoal/common/agent_output_messages.hpp"
#include "shoal/common/modem_messages.hpp"
#include "shoal/common/sensor_messages.hpp"
#include "shoal/vehicle/vehicle_agent.hpp"
#include "test_support.hpp"

namespace shoal {
namespace {

using namespace std::chrono_literals;

class VehicleProcessTest : public test::ShoalTest {};

TEST_F(VehicleProcessTest, AnswersEveryTickAsTheCoreDoesAndExitsAfterTheLast) {
  test::TempDir dir;
  const auto scenario_file = dir.write("scenario.yaml", "name: vehicle-process\n");
  const Scenario scenario = load_scenario(scenario_file);
  const int id = 2;  // vehicle index 1, node v1
  const auto ticks = static_cast<lockstep::TickIndex>(scenario.comms.schedule.cycle_s / scenario.run.tick_s) + 50;
  DomainLease domain = allocate_domain();

  dds::Participant physics(domain.id()), channel(domain.id());
  dds::Topic<shoal_msg_SensorFrame> sensor_topic(physics);
  dds::Topic<shoal_msg_AgentOutput> output_topic(physics);
  dds::Topic<shoal_msg_ModemTransmission> transmission_topic(channel);
  dds::Topic<shoal_msg_ModemDeliveries> delivery_topic(channel);
  dds::Writer<shoal_msg_SensorFrame> sensor_writer(physics, sensor_topic, dds::Qos::lockstep(),
                                                   lockstep::receiver_partition(id));
  dds::Reader<shoal_msg_AgentOutput> outputs(physics, output_topic, dds::Qos::lockstep(),
                                             lockstep::kEveryProducerPartition);
  // Physics hears the agent's dropped samples as FaultEvents (none in a run nobody attacks).
  dds::Topic<shoal_msg_FaultEvent> event_topic(physics);
  dds::Reader<shoal_msg_FaultEvent> events(physics, event_topic, dds::Qos::lockstep());
  dds::Reader<shoal_msg_ModemTransmission> transmissions(channel, transmission_topic, dds::Qos::lockstep(),
                                                         lockstep::kEveryProducerPartition);
  dds::Writer<shoal_msg_ModemDeliveries> delivery_writer(channel, delivery_topic, dds::Qos::lockstep(),
                                                          lockstep::receiver_partition(id));
  lockstep::Barrier<shoal_msg_AgentOutput> barrier(physics, outputs, nullptr, {"AgentOutput", 30s});

  test::Child vehicle({(test::binary_dir() / "bin/shoal-vehicle").string(), "--id", std::to_string(id), "--scenario",
                       scenario_file.string(), "--domain", std::to_string(domain.id()), "--run-dir", dir.path().string(),
                       "--watchdog-s", "30"},
                      dir.path() / "vehicle.out");
  lockstep::StartGate channel_gate(channel, "comms", shoal_msg_NO_PRODUCER, "comms");
  channel_gate.announce_ready(30s);
  lockstep::StartGate gate(physics, "physics", shoal_msg_NO_PRODUCER, "physics");
  gate.expect(sensor_writer, 1);
  gate.expect(outputs, 1);
  gate.expect(events, 1);
  gate.announce_ready(30s);
  gate.wait_for({"physics", "vehicle-2"}, 30s);

  vehicle::VehicleAgent reference(scenario, id - 1);
  const Vector7d q = (Vector7d() << 0.3, 0.8, -0.2, -1.2, 0.4, 0.9, 0.1).finished();
  int frames_sent = 0;
  lockstep::TickIndex transmitted_at = 0;
  std::vector<uint8_t> transmitted_payload;
  for (lockstep::TickIndex k = 0; k < ticks; ++k) {
    shoal_msg_SensorFrame sensors{};
    sensors.vehicle = id;
    sensors.k = k;
    sensors.t = k * scenario.run.tick_s;
    sensors.last = k + 1 == ticks;
    sensors.imu_fresh = sensors.dvl_fresh = sensors.joints_fresh = true;
    sensors.rpy_W_V[0] = 0.01 * std::sin(0.1 * k);
    sensors.rpy_W_V[2] = initial_heading_rad(scenario.track);
    sensors.v_V[0] = 0.15;
    for (int j = 0; j < 7; ++j) sensors.q[j] = q(j) + 1e-4 * k;
    sensor_writer.write(sensors);

    // A peer's state arrives at tick 20.
    shoal_msg_ModemDeliveries deliveries{};
    deliveries.dst = id;
    deliveries.k = k;
    std::vector<uint8_t> payload;
    shoal_msg_Delivery delivery{};
    if (k == 20) {
      VehicleState peer;
      peer.sender_id = 3;
      peer.p_obj_V = Eigen::Vector3d(1.0, -1.5, -0.9);
      peer.t_s = 0.3;
      payload = encode(peer, CodecConfig{});
      delivery.frame.src = 3;
      delivery.frame.dst = comms::kBroadcast;
      dds::point_sequence(delivery.frame.payload, std::span<uint8_t>(payload));
      delivery.t_tx = 0.3;
      delivery.t_rx = 0.4;
      dds::point_sequence(deliveries.deliveries, std::span<shoal_msg_Delivery>(&delivery, 1));
    }
    delivery_writer.write(deliveries);

    auto result = barrier.wait(k, lockstep::LiveSet{static_cast<uint16_t>(id)});
    ASSERT_EQ(result.samples.size(), 1u);
    const shoal_msg_AgentOutput& got = *result.samples.front();
    ASSERT_EQ(got.k, k);
    ASSERT_EQ(got.id, id);

    // The same inputs through the core in this process: the same numbers, bit for bit.
    vehicle::VehicleInputs inputs;
    inputs.sensors = to_frame(sensors);
    inputs.deliveries = comms::to_deliveries(deliveries);
    const auto expected = reference.step(k, inputs);
    ASSERT_EQ(got.thrust._length, static_cast<uint32_t>(expected.thrusts_n.size()));
    for (uint32_t j = 0; j < got.thrust._length; ++j) ASSERT_EQ(got.thrust._buffer[j], expected.thrusts_n(j)) << "tick " << k;
    ASSERT_EQ(got.joint_velocity._length, 7u);
    for (uint32_t j = 0; j < 7; ++j) ASSERT_EQ(got.joint_velocity._buffer[j], expected.joint_velocity_radps(j));
    ASSERT_EQ(got.frames._length, expected.frames.size()) << "tick " << k;
    for (uint32_t f = 0; f < got.frames._length; ++f) {
      const auto& frame = got.frames._buffer[f];
      EXPECT_EQ(std::vector<uint8_t>(frame.payload._buffer, frame.payload._buffer + frame.payload._length),
                expected.frames[f].payload);
      ++frames_sent;
      transmitted_at = k;
      transmitted_payload = expected.frames[f].payload;
    }
    EXPECT_EQ(got.diag.f_total_W[0], expected.diag.forces.total.x());
    if (k > 20) {
      EXPECT_EQ(got.diag.peers._buffer[1].id, 3);  // the peer heard at tick 20
    }
  }
  EXPECT_EQ(frames_sent, 1) << "one VehicleState in one TDMA cycle";
  // The channel gets that frame once more, as the ModemTransmission of its tick, and nothing else.
  std::vector<dds::Owned<shoal_msg_ModemTransmission>> heard;
  EXPECT_TRUE(test::eventually([&] {
    for (auto& t : transmissions.take()) heard.push_back(std::move(t));
    return heard.size() >= 1;
  }));
  std::this_thread::sleep_for(100ms);
  for (auto& t : transmissions.take()) heard.push_back(std::move(t));
  ASSERT_EQ(heard.size(), 1u);
  EXPECT_EQ(heard.front()->src, id);
  EXPECT_EQ(heard.front()->k, transmitted_at);
  ASSERT_EQ(heard.front()->frames._length, 1u);
  EXPECT_EQ(std::vector<uint8_t>(heard.front()->frames._buffer[0].payload._buffer,
                                 heard.front()->frames._buffer[0].payload._buffer +
                                     heard.front()->frames._buffer[0].payload._length),
            transmitted_payload);
  EXPECT_EQ(barrier.duplicates(), 0u);
  EXPECT_TRUE(events.take().empty()) << "the vehicle dropped a sample of the test's physics or channel";
  const auto status = vehicle.wait(15s);
  ASSERT_TRUE(status.has_value()) << "shoal-vehicle did not exit after the last tick";
  EXPECT_TRUE(WIFEXITED(*status) && WEXITSTATUS(*status) == 0) << test::read_file(dir.path() / "vehicle.out");
}

}  // namespace
}  // namespace shoal
