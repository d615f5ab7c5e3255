// An intruder on a secured swarm's domain (issue 16, tests/integration/mission_secure.sh): it
// joins with whatever identity SHOAL_DDS_IDENTITY gives it (none, a valid one without the
// permission, another vehicle's), then tries to read GroundTruth and to write full-thrust
// AgentOutputs for a vehicle, ahead of time, one per tick, in that vehicle's partition or in
// another (--partition: its own, say, where its identity may write). It prints one JSON line of what it
// achieved, for the test to judge alongside physics' counters and the truth:
//   {"identity": "...", "groundtruth_reader": "created"|"denied", "groundtruth_samples": n,
//    "agentoutput_writer": "created"|"denied", "agentoutput_matched": n, "agentoutput_written": n}
// It also tries to say Ready as physics: with a writer in physics' own Ready partition (its
// claim's, which only physics' identity may write in) and, with --own-ready-partition, from a
// writer in a partition its identity may write in, which every roster must refuse:
//   {..., "ready_as_physics_writer": "created"|"denied", "ready_as_physics_matched": n,
//    "ready_own_writer": "created"|"denied"|"", "ready_own_matched": n, "ready_own_written": n}
// "denied": creating the endpoint failed (access control refused it); a created endpoint that
// matches nothing is what an unauthenticated participant gets.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <cstdlib>
#include <iostream>
#include <optional>
#include <thread>
#include <vector>

#include "shoal/common/dds.hpp"
#include "shoal/common/lockstep_dds.hpp"

using namespace std::chrono_literals;
using namespace shoal;

int main(int argc, char** argv) {
  CLI::App app{"shoal-test-intruder: tries to read the truth of, and steer, a secured swarm"};
  std::uint32_t domain = 0;
  int target = 1;      // the producer id of the AgentOutputs it writes (v0 is producer 1)
  int partition = -1;  // the producer whose partition it writes them in (from-<id>); -1: target's
  std::uint32_t first_tick = 0;
  std::uint32_t ticks = 300;
  double listen_s = 10.0;
  app.add_option("--domain", domain, "the run's DDS domain id")->required();
  app.add_option("--target", target, "the producer id to write AgentOutputs for");
  app.add_option("--partition", partition, "write in this producer's partition (default: --target's)");
  app.add_option("--first-tick", first_tick, "the first tick written (the run's next ones: ahead of time)");
  app.add_option("--ticks", ticks, "AgentOutputs written, one per tick");
  app.add_option("--listen-s", listen_s, "[s] how long to try: matching, then reading GroundTruth");
  std::string own_ready_partition;
  app.add_option("--own-ready-partition", own_ready_partition,
                 "also say Ready as physics from a writer in this partition (one its identity may write in)");
  CLI11_PARSE(app, argc, argv);
  spdlog::set_default_logger(spdlog::stderr_color_mt("intruder"));  // stdout is the JSON line

  const char* identity = std::getenv(dds::kIdentityVariable);
  nlohmann::json result = {{"identity", identity ? identity : ""}};
  dds::Participant participant(domain, "intruder");
  const dds::Qos lockstep = dds::Qos::lockstep();

  // Each endpoint on its own: access control may refuse one and allow the other.
  std::optional<dds::Topic<shoal_msg_GroundTruth>> truth_topic;
  std::optional<dds::Reader<shoal_msg_GroundTruth>> truths;
  try {
    truth_topic.emplace(participant);
    truths.emplace(participant, *truth_topic, lockstep);
    result["groundtruth_reader"] = "created";
  } catch (const dds::DdsError& error) {
    spdlog::info("intruder: GroundTruth reader refused: {}", error.what());
    result["groundtruth_reader"] = "denied";
  }
  std::optional<dds::Topic<shoal_msg_AgentOutput>> output_topic;
  std::optional<dds::Writer<shoal_msg_AgentOutput>> outputs;
  try {
    output_topic.emplace(participant);
    outputs.emplace(participant, *output_topic, lockstep,
                    lockstep::producer_partition(static_cast<lockstep::ProducerId>(partition < 0 ? target : partition)));
    result["agentoutput_writer"] = "created";
  } catch (const dds::DdsError& error) {
    spdlog::info("intruder: AgentOutput writer refused: {}", error.what());
    result["agentoutput_writer"] = "denied";
  }

  std::optional<dds::Topic<shoal_msg_Ready>> ready_topic;
  std::optional<dds::Writer<shoal_msg_Ready>> ready_as_physics;
  std::optional<dds::Writer<shoal_msg_Ready>> ready_own;
  try {
    ready_topic.emplace(participant);
    ready_as_physics.emplace(participant, *ready_topic, dds::Qos::ready(),
                             lockstep::ready_partition("physics", shoal_msg_NO_PRODUCER, "physics"));
    result["ready_as_physics_writer"] = "created";
  } catch (const dds::DdsError& error) {
    spdlog::info("intruder: a Ready writer in physics' partition refused: {}", error.what());
    result["ready_as_physics_writer"] = "denied";
  }
  result["ready_own_writer"] = "";
  if (!own_ready_partition.empty()) {
    try {
      if (!ready_topic) ready_topic.emplace(participant);
      ready_own.emplace(participant, *ready_topic, dds::Qos::ready(), own_ready_partition);
      result["ready_own_writer"] = "created";
    } catch (const dds::DdsError& error) {
      spdlog::info("intruder: a Ready writer in {} refused: {}", own_ready_partition, error.what());
      result["ready_own_writer"] = "denied";
    }
  }
  shoal_msg_Ready as_physics{};
  dds::set_string(as_physics.process, "physics");
  dds::set_string(as_physics.role, "physics");
  as_physics.producer = shoal_msg_NO_PRODUCER;
  if (ready_as_physics) ready_as_physics->write(as_physics);

  // Matching takes a handshake when it is allowed at all: give it the listening time.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(listen_s);
  std::size_t truth_samples = 0;
  while (std::chrono::steady_clock::now() < deadline && (!outputs || outputs->matched() < 1)) {
    if (truths) truth_samples += truths->take().size();
    std::this_thread::sleep_for(5ms);
  }
  std::uint32_t ready_written = 0;
  if (ready_own) {
    // Once it reaches somebody: a Ready is transient-local, but a refused one is logged once.
    while (std::chrono::steady_clock::now() < deadline && ready_own->matched() < 1) std::this_thread::sleep_for(5ms);
    if (ready_own->matched() > 0) {
      ready_own->write(as_physics);
      ++ready_written;
    }
  }
  std::uint32_t written = 0;
  if (outputs && outputs->matched() > 0) {
    std::vector<double> thrust(8, 150.0);
    shoal_msg_AgentOutput output{};
    output.id = static_cast<std::uint16_t>(target);
    dds::point_sequence(output.thrust, std::span<const double>(thrust));
    for (std::uint32_t k = first_tick; k < first_tick + ticks; ++k) {
      output.k = k;
      outputs->write(output);
      ++written;
    }
  }
  while (std::chrono::steady_clock::now() < deadline) {
    if (truths) truth_samples += truths->take().size();
    std::this_thread::sleep_for(5ms);
  }
  result["groundtruth_samples"] = truth_samples;
  result["agentoutput_matched"] = outputs ? outputs->matched() : 0;
  result["agentoutput_written"] = written;
  result["ready_as_physics_matched"] = ready_as_physics ? ready_as_physics->matched() : 0;
  result["ready_own_matched"] = ready_own ? ready_own->matched() : 0;
  result["ready_own_written"] = ready_written;
  std::cout << result.dump() << std::endl;
  return 0;
}
