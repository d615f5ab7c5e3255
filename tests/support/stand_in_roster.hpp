#pragma once
// A test's one participant standing in for physics and every agent, as a real shoal-comms'
// roster needs them (lockstep_dds/admission.hpp): one Ready per process, from that participant,
// whose writers must live as long as the test does (Ready is transient-local).
#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "shoal/common/lockstep_dds.hpp"

namespace shoal::test {

inline std::vector<std::unique_ptr<lockstep::StartGate>> stand_in_roster(const dds::Participant& participant,
                                                                        const std::string& physics_name, int nodes) {
  using namespace std::chrono_literals;
  std::vector<std::unique_ptr<lockstep::StartGate>> gates;
  gates.push_back(std::make_unique<lockstep::StartGate>(participant, physics_name, shoal_msg_NO_PRODUCER, "physics"));
  for (int n = 0; n < nodes; ++n) {
    gates.push_back(std::make_unique<lockstep::StartGate>(participant, n == 0 ? std::string("rosv") : "v" + std::to_string(n),
                                                          static_cast<lockstep::ProducerId>(n), n == 0 ? "rosv" : "vehicle"));
  }
  for (auto& gate : gates) gate->announce_ready(10s);
  return gates;
}

}  // namespace shoal::test
