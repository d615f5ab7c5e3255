#pragma once
// Step 0 of the lockstep protocol (DESIGN.md): the Ready start gate.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "shoal/common/dds.hpp"
#include "shoal/common/lockstep_dds/barrier.hpp"

namespace shoal::lockstep {

// The DDS partition a Ready is written in: the whole claim it makes — role, producer id ("none"
// for a process without one) and process name — as in "ready/vehicle/2/v1" or
// "ready/physics/none/physics", and the one pattern its readers take every Ready with. DDS
// Security's permissions are per topic and partition, so this is what lets them give each
// identity its own claim and no other (docs/security.md): v1's identity may write Ready in
// ready/vehicle/2/v1 only, and a roster ignores a Ready whose writer's partition is not the one
// its claim names (Roster::poll), so no identity can say Ready as physics, or take a producer
// id that is not its own, before the real process does.
std::string ready_partition(const std::string& role, ProducerId producer, const std::string& process);
inline constexpr const char* kEveryReadyPartition = "ready/*";
// Why a Ready that `reader` took from `writer` is not to be believed ("" if it is): its writer
// is gone (whose it was cannot be told) or writes in another partition than its claim's.
std::string misplaced_ready(dds_entity_t reader, dds_instance_handle_t writer, const shoal_msg_Ready& ready);

// Step 0: a process says Ready once its endpoints have matched what the scenario implies;
// physics (the leader) starts tick 0 when every Ready is in.
//
// Keep the gate for the whole run. Its Ready writer is what a peer's Roster binds the Ready to
// (the writer's participant), and what serves the transient-local Ready to a reader that has not
// had it yet: a physics that dropped its gate once its own wait was over, while a vehicle under
// ASan had still to take physics' Ready, left that vehicle waiting at its gate for 60 s
// (integration.mission_determinism, about 1 run in 15 under the sanitizers).
class StartGate {
 public:
  StartGate(const dds::Participant& participant, std::string process, ProducerId producer, std::string role);

  template <class T>
  void expect(const dds::Writer<T>& writer, uint32_t readers) {
    endpoints_.push_back({dds::TopicTraits<T>::name, writer.get(), true, readers});
  }
  template <class T>
  void expect(const dds::Reader<T>& reader, uint32_t writers) {
    endpoints_.push_back({dds::TopicTraits<T>::name, reader.get(), false, writers});
  }

  // Waits until every expected endpoint has matched, then publishes Ready.
  void announce_ready(std::chrono::nanoseconds timeout);
  // Waits until every named process has published Ready; returns process -> producer id.
  std::map<std::string, ProducerId> wait_for(const std::vector<std::string>& processes,
                                             std::chrono::nanoseconds timeout);

 private:
  struct Endpoint {
    std::string topic;
    dds_entity_t entity;
    bool is_writer;
    uint32_t expected;
  };
  dds_entity_t participant_;
  dds::Topic<shoal_msg_Ready> topic_;
  dds::Writer<shoal_msg_Ready> writer_;
  dds::Reader<shoal_msg_Ready> reader_;
  std::string process_;
  ProducerId producer_;
  std::string role_;
  std::vector<Endpoint> endpoints_;
  std::map<std::string, ProducerId> seen_;
};

}  // namespace shoal::lockstep
