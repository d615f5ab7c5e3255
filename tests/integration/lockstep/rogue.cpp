// A hostile participant on a running swarm's domain (issue 15, tests/integration/
// mission_forgery.sh): it says Ready as a vehicle that is already bound, then writes, ahead of
// time, one forged AgentOutput per tick for that vehicle with full thrust, three with NaN
// thrusts, one for a producer id no process has, a ProcessExit for a healthy vehicle, and a
// SensorFrame for the vehicle's partition. Nothing it writes may reach a core: the test
// compares the attacked run's truth with an unattacked one, byte for byte. With --freeze it is
// a careless observer instead: a reliable, keep-all reader of GroundTruth that stops itself
// (SIGSTOP) after its first sample, as a tool stopped under a debugger would; the test measures
// what that costs the run's wall time.
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include <csignal>
#include <chrono>
#include <cmath>
#include <limits>
#include <thread>
#include <vector>

#include "shoal/common/dds.hpp"
#include "shoal/common/lockstep_dds.hpp"
#include "shoal/common/process_exit_messages.hpp"

using namespace std::chrono_literals;
using namespace shoal;

int main(int argc, char** argv) {
  CLI::App app{"shoal-test-rogue: forges lockstep samples on a running swarm's domain"};
  std::uint32_t domain = 0;
  int target = 1;                 // the producer id forged (v0 is producer 1)
  std::string evict = "v2";       // the process a forged ProcessExit names
  std::uint32_t ticks = 500;
  std::uint32_t first_tick = 0;
  double thrust_n = 150.0;
  double wait_s = 30.0;
  double linger_s = 10.0;
  app.add_option("--domain", domain, "the run's DDS domain id")->required();
  app.add_option("--target", target, "the producer id to forge AgentOutput and SensorFrame for");
  app.add_option("--evict", evict, "the process a forged ProcessExit names");
  app.add_option("--ticks", ticks, "forged AgentOutputs and SensorFrames, one per tick");
  app.add_option("--first-tick", first_tick, "the first tick forged (the run's next ones: ahead of time)");
  app.add_option("--thrust-n", thrust_n, "[N] each forged thrust");
  app.add_option("--wait-s", wait_s, "[s] how long to wait for physics' AgentOutput reader");
  app.add_option("--linger-s", linger_s, "[s] how long to keep the writers after writing");
  bool freeze = false;
  app.add_flag("--freeze", freeze, "read GroundTruth reliably, then stop (SIGSTOP)");
  CLI11_PARSE(app, argc, argv);

  dds::Participant participant(domain, "rogue");
  const dds::Qos lockstep = dds::Qos::lockstep();
  if (freeze) {
    dds::Topic<shoal_msg_GroundTruth> truth_topic(participant);
    dds::Reader<shoal_msg_GroundTruth> truths(participant, truth_topic, lockstep);
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(wait_s);
    while (truths.take().empty()) {
      if (std::chrono::steady_clock::now() >= deadline) {
        spdlog::error("rogue: no GroundTruth within {} s", wait_s);
        return 1;
      }
      std::this_thread::sleep_for(1ms);
    }
    spdlog::info("rogue: first GroundTruth read; stopping (SIGSTOP) with the reader open");
    std::raise(SIGSTOP);
    return 0;
  }
  dds::Topic<shoal_msg_AgentOutput> output_topic(participant);
  dds::Topic<shoal_msg_ProcessExit> exit_topic(participant);
  dds::Topic<shoal_msg_SensorFrame> sensor_topic(participant);
  dds::Topic<shoal_msg_Ready> ready_topic(participant);
  // In the forged producer's own partition, where physics reads it (from-<id>).
  dds::Writer<shoal_msg_AgentOutput> outputs(participant, output_topic, lockstep,
                                             lockstep::producer_partition(static_cast<lockstep::ProducerId>(target)));
  dds::Writer<shoal_msg_ProcessExit> exits(participant, exit_topic, dds::Qos::exits());
  dds::Writer<shoal_msg_SensorFrame> sensors(participant, sensor_topic, lockstep,
                                             lockstep::receiver_partition(static_cast<lockstep::ProducerId>(target)));
  // In the partition its claim names: without DDS Security nothing stops that, and the roster
  // refuses the claim because the vehicle is bound to another participant already.
  const std::string claimed = "v" + std::to_string(target - 1);
  dds::Writer<shoal_msg_Ready> ready(participant, ready_topic, dds::Qos::ready(),
                                     lockstep::ready_partition("vehicle", static_cast<lockstep::ProducerId>(target), claimed));

  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(wait_s);
  while (outputs.matched() < 1 || sensors.matched() < 1) {
    if (std::chrono::steady_clock::now() >= deadline) {
      spdlog::error("rogue: no AgentOutput and SensorFrame reader matched within {} s", wait_s);
      return 1;
    }
    std::this_thread::sleep_for(2ms);
  }

  shoal_msg_Ready claim{};
  dds::set_string(claim.process, claimed);
  dds::set_string(claim.role, "vehicle");
  claim.producer = static_cast<std::uint16_t>(target);
  ready.write(claim);

  std::vector<double> thrust(8, thrust_n);
  shoal_msg_AgentOutput output{};
  output.id = static_cast<std::uint16_t>(target);
  dds::point_sequence(output.thrust, std::span<const double>(thrust));
  for (std::uint32_t k = first_tick; k < first_tick + ticks; ++k) {
    output.k = k;
    outputs.write(output);
  }
  std::vector<double> nan_thrust(8, std::numeric_limits<double>::quiet_NaN());
  shoal_msg_AgentOutput poisoned = output;
  dds::point_sequence(poisoned.thrust, std::span<const double>(nan_thrust));
  for (std::uint32_t k = first_tick + 1; k <= first_tick + 3; ++k) {
    poisoned.k = k;
    outputs.write(poisoned);
  }
  shoal_msg_AgentOutput stranger = output;
  stranger.id = 42;
  outputs.write(stranger);

  exits.write(to_sample(ProcessExitFrame{.process = evict, .pid = 1, .exit_code = -1, .signal = 9, .wall_ns = 0}));

  shoal_msg_SensorFrame frame{};
  frame.vehicle = static_cast<std::uint16_t>(target);
  frame.imu_fresh = frame.dvl_fresh = frame.depth_fresh = true;
  frame.depth = -50.0;
  frame.v_V[0] = 3.0;
  for (std::uint32_t k = first_tick; k < first_tick + ticks; ++k) {
    frame.k = k;
    frame.t = 0.02 * k;
    sensors.write(frame);
  }
  spdlog::info("rogue: wrote {} AgentOutputs, 3 with NaN, 1 for producer 42, a ProcessExit for {}, {} SensorFrames "
               "and a Ready as v{}",
               ticks, evict, ticks, target - 1);
  std::this_thread::sleep_for(std::chrono::duration<double>(linger_s));
  return 0;
}
