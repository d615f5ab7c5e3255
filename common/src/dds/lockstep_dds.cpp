#include "shoal/common/lockstep_dds.hpp"

#include <spdlog/spdlog.h>

#include <thread>

namespace shoal::lockstep {

ExitMonitor::ExitMonitor(const dds::Participant& participant)
    : exit_topic_(participant),
      ready_topic_(participant),
      exits_(participant, exit_topic_, dds::Qos::exits()),
      ready_(participant, ready_topic_, dds::Qos::ready()) {}

std::vector<ProducerId> ExitMonitor::poll() {
  // Called on every barrier wake-up: look before taking, most wake-ups bring neither.
  if (!ready_.has_samples() && !exits_.has_samples()) return {};
  for (auto& ready : ready_.take()) {
    if (ready->producer != shoal_msg_NO_PRODUCER) producers_[ready->process] = ready->producer;
  }
  for (auto& exit : exits_.take()) exited_processes_.insert(exit->process);
  // A ProcessExit may arrive before the Ready of that process: map names on every poll.
  std::vector<ProducerId> fresh;
  for (const auto& name : exited_processes_) {
    const auto it = producers_.find(name);
    if (it != producers_.end() && exited_.insert(it->second).second) {
      spdlog::warn("{} has exited: it leaves the live set", describe(it->second));
      fresh.push_back(it->second);
    }
  }
  return fresh;
}

std::string ExitMonitor::describe(ProducerId producer) const {
  for (const auto& [name, id] : producers_) {
    if (id == producer) return name + " (producer " + std::to_string(id) + ")";
  }
  return "producer " + std::to_string(producer);
}

StartGate::StartGate(const dds::Participant& participant, std::string process, ProducerId producer,
                     std::string role)
    : participant_(participant.get()),
      topic_(participant),
      writer_(participant, topic_, dds::Qos::ready()),
      reader_(participant, topic_, dds::Qos::ready()),
      process_(std::move(process)),
      producer_(producer),
      role_(std::move(role)) {}

void StartGate::announce_ready(std::chrono::nanoseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    std::string unmatched;
    for (const auto& e : endpoints_) {
      const uint32_t have = e.is_writer ? dds::publication_matched(e.entity) : dds::subscription_matched(e.entity);
      if (have < e.expected) {
        unmatched += " " + e.topic + (e.is_writer ? " writer " : " reader ") + std::to_string(have) + "/" +
                     std::to_string(e.expected);
      }
    }
    if (unmatched.empty()) break;
    if (std::chrono::steady_clock::now() >= deadline) {
      throw WatchdogExpired(process_ + ": endpoints not matched before the start gate timed out:" + unmatched);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  shoal_msg_Ready ready{};
  dds::set_string(ready.process, process_);
  dds::set_string(ready.role, role_);
  ready.producer = producer_;
  writer_.write(ready);
  spdlog::debug("{}: ready", process_);
}

std::map<std::string, ProducerId> StartGate::wait_for(const std::vector<std::string>& processes,
                                                      std::chrono::nanoseconds timeout) {
  dds::WaitSet waitset(participant_);
  waitset.attach(reader_.condition(), 1);
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    for (auto& ready : reader_.take()) seen_[ready->process] = ready->producer;
    std::string missing;
    for (const auto& name : processes) {
      if (!seen_.contains(name)) missing += " " + name;
    }
    if (missing.empty()) return seen_;
    const auto now = std::chrono::steady_clock::now();
    if (now >= deadline) throw WatchdogExpired("start gate timed out; not ready:" + missing);
    waitset.wait(std::min<std::chrono::nanoseconds>(deadline - now, std::chrono::milliseconds(500)));
  }
}

}  // namespace shoal::lockstep
