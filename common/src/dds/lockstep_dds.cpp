#include "shoal/common/lockstep_dds.hpp"

#include <spdlog/fmt/fmt.h>
#include <spdlog/spdlog.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <ctime>
#include <numeric>
#include <thread>

#include "shoal/common/lockstep_dds/admission.hpp"
#include "shoal/common/process_exit_messages.hpp"
#include "shoal/common/run_folder.hpp"

namespace shoal::lockstep {

ExitMonitor::ExitMonitor(const dds::Participant& participant, Roster& roster, DropLedger& ledger)
    : roster_(roster), exit_topic_(participant), exits_(participant, exit_topic_, dds::Qos::exits()) {
  guard(exits_, roster_, ledger);
}

std::vector<dds_entity_t> ExitMonitor::conditions() const { return {exits_.condition(), roster_.condition()}; }

std::vector<ProducerId> ExitMonitor::poll() {
  // Called on every barrier wake-up: look before taking, most wake-ups bring neither.
  roster_.poll();
  // Until the launcher's Ready is in, nobody's ProcessExit can be told from a forgery: leave
  // them in the reader (keep-all) for a later poll.
  if (exits_.has_samples() && roster_.by_role(kLauncherRole) != nullptr) {
    for (auto& exit : exits_.take()) exited_processes_.insert(to_frame(*exit).process);
  }
  // A ProcessExit may arrive before the Ready of that process: map names on every poll.
  std::vector<ProducerId> fresh;
  for (const auto& name : exited_processes_) {
    const Roster::Entry* entry = roster_.by_process(name);
    if (entry != nullptr && entry->producer != shoal_msg_NO_PRODUCER && exited_.insert(entry->producer).second) {
      spdlog::warn("{} has exited: it leaves the live set", describe(entry->producer));
      fresh.push_back(entry->producer);
    }
  }
  return fresh;
}

std::string ExitMonitor::describe(ProducerId producer) const {
  if (const Roster::Entry* entry = roster_.by_producer(producer)) {
    return entry->process + " (producer " + std::to_string(producer) + ")";
  }
  return "producer " + std::to_string(producer);
}

std::string ready_partition(const std::string& role, ProducerId producer, const std::string& process) {
  const std::string id = producer == shoal_msg_NO_PRODUCER ? std::string("none") : std::to_string(producer);
  return "ready/" + role + "/" + id + "/" + process;
}

std::string misplaced_ready(dds_entity_t reader, dds_instance_handle_t writer, const shoal_msg_Ready& ready) {
  const std::optional<std::vector<std::string>> partitions = dds::writer_partitions(reader, writer);
  if (!partitions) return "its writer is no longer matched";
  const std::string claim = ready_partition(ready.role, ready.producer, ready.process);
  if (partitions->size() == 1 && partitions->front() == claim) return "";
  std::string found;
  for (const auto& p : *partitions) found += (found.empty() ? "" : ",") + p;
  return "its writer is in partition " + (found.empty() ? std::string("(default)") : found) + ", not " + claim;
}

StartGate::StartGate(const dds::Participant& participant, std::string process, ProducerId producer,
                     std::string role)
    : participant_(participant.get()),
      topic_(participant),
      writer_(participant, topic_, dds::Qos::ready(), ready_partition(role, producer, process)),
      reader_(participant, topic_, dds::Qos::ready(), kEveryReadyPartition),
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
    std::vector<dds_instance_handle_t> writers;
    auto samples = reader_.take(&writers);
    for (std::size_t i = 0; i < samples.size(); ++i) {
      const shoal_msg_Ready& ready = *samples[i];
      if (!is_terminated(ready.process) || !is_terminated(ready.role)) continue;
      if (const std::string why = misplaced_ready(reader_.get(), writers[i], ready); !why.empty()) {
        spdlog::warn("{}: a Ready as {} not counted at the gate: {}", process_, ready.process, why);
        continue;
      }
      seen_[ready.process] = ready.producer;
    }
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

// ---- admission (issue 15) -----------------------------------------------------------------

namespace {

// Ready as the roster reads it: transient-local like every Ready, but keep-all. With keep-last 1
// (per process name) a later Ready for a bound process — a forger's, after the gate — replaced
// the real one in the reader before the roster took it, and the forger was bound (seen under
// ASan, where the roster polled late: integration.mission_forgery).
dds::Qos roster_qos() {
  dds::Qos qos = dds::Qos::ready();
  dds_qset_history(qos.get(), DDS_HISTORY_KEEP_ALL, 0);
  return qos;
}

}  // namespace

Roster::Roster(const dds::Participant& participant)
    : participant_(participant.get()),
      topic_(participant),
      reader_(participant, topic_, roster_qos(), kEveryReadyPartition) {}

std::vector<Roster::Entry> Roster::poll() {
  std::vector<Entry> bound;
  if (!reader_.has_samples()) return bound;
  std::vector<dds_instance_handle_t> writers;
  auto samples = reader_.take(&writers);
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const shoal_msg_Ready& ready = *samples[i];
    if (!is_terminated(ready.process) || !is_terminated(ready.role)) continue;
    const std::optional<dds::Guid> participant = dds::writer_participant(reader_.get(), writers[i]);
    if (!participant) {
      // Its writer has gone: whose it was cannot be told any more (start_gate.hpp).
      spdlog::warn("a Ready as {} whose writer is no longer matched: ignored", ready.process);
      continue;
    }
    // Under DDS Security only the identity the claim names may write in its partition.
    if (const std::string why = misplaced_ready(reader_.get(), writers[i], ready); !why.empty()) {
      ++refused_claims_;
      spdlog::error("a Ready as {} is ignored: {}", ready.process, why);
      continue;
    }
    Entry entry{.process = ready.process, .producer = ready.producer, .role = ready.role, .participant = *participant};
    if (const Entry* known = by_process(entry.process)) {
      if (known->participant != entry.participant) {
        ++refused_claims_;
        spdlog::error("a second participant says Ready as {}: ignored, {} stays bound to its first", entry.process,
                      entry.process);
      }
      continue;
    }
    if (entry.producer != shoal_msg_NO_PRODUCER && by_producer(entry.producer) != nullptr) {
      ++refused_claims_;
      spdlog::error("{} says Ready as producer {}, which {} holds: ignored", entry.process, entry.producer,
                    by_producer(entry.producer)->process);
      continue;
    }
    entries_.push_back(entry);
    bound.push_back(entry);
  }
  return bound;
}

namespace {

// " v2 producer 3": the keys `bound` finds nothing for, each after `prefix`.
template <class Key, class Bound>
std::string unbound(const std::vector<Key>& keys, const std::string& prefix, Bound bound) {
  std::string missing;
  for (const Key& key : keys) {
    if (bound(key) == nullptr) missing += " " + prefix + fmt::format("{}", key);
  }
  return missing;
}

}  // namespace

void Roster::wait_for_roles(const std::vector<std::string>& roles, std::chrono::nanoseconds timeout) {
  wait_until([&] { return unbound(roles, "", [&](const std::string& r) { return by_role(r); }); }, timeout);
}

void Roster::wait_for_processes(const std::vector<std::string>& processes, std::chrono::nanoseconds timeout) {
  wait_until([&] { return unbound(processes, "", [&](const std::string& p) { return by_process(p); }); }, timeout);
}

void Roster::wait_for_producers(const std::vector<ProducerId>& producers, std::chrono::nanoseconds timeout) {
  wait_until([&] { return unbound(producers, "producer ", [&](ProducerId id) { return by_producer(id); }); }, timeout);
}

void Roster::wait_until(const std::function<std::string()>& missing, std::chrono::nanoseconds timeout) {
  dds::WaitSet waitset(participant_);
  waitset.attach(reader_.condition(), 1);
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    poll();
    const std::string still_missing = missing();
    if (still_missing.empty()) return;
    const auto now = std::chrono::steady_clock::now();
    if (now >= deadline) throw WatchdogExpired("start gate timed out; no Ready from:" + still_missing);
    waitset.wait(std::min<std::chrono::nanoseconds>(deadline - now, std::chrono::milliseconds(500)));
  }
}

const Roster::Entry* Roster::by_process(const std::string& process) const {
  for (const auto& e : entries_) {
    if (e.process == process) return &e;
  }
  return nullptr;
}

const Roster::Entry* Roster::by_producer(ProducerId producer) const {
  if (producer == shoal_msg_NO_PRODUCER) return nullptr;
  for (const auto& e : entries_) {
    if (e.producer == producer) return &e;
  }
  return nullptr;
}

const Roster::Entry* Roster::by_role(const std::string& role) const {
  for (const auto& e : entries_) {
    if (e.role == role) return &e;
  }
  return nullptr;
}

const Roster::Entry* Roster::by_participant(const dds::Guid& participant) const {
  for (const auto& e : entries_) {
    if (e.participant == participant) return &e;
  }
  return nullptr;
}

std::string describe_participant(const Roster& roster, const std::optional<dds::Guid>& participant) {
  if (!participant) return "a writer no longer matched";
  if (const Roster::Entry* e = roster.by_participant(*participant)) return e->process;
  std::string hex = "participant ";
  for (std::uint8_t byte : *participant) hex += fmt::format("{:02x}", byte);
  return hex;
}

RunGuard::RunGuard(const std::filesystem::path& run_dir, DropLedger& ledger)
    : run_(run_dir.empty() ? std::string() : run_folder_identity(run_dir)), ledger_(ledger) {}

bool RunGuard::admit(const shoal_msg_FaultCommand& command, dds_instance_handle_t) {
  if (!is_terminated(command.run)) {
    file_drop(ledger_, Drop{.topic = dds::TopicTraits<shoal_msg_FaultCommand>::name,
                            .producer = shoal_msg_NO_PRODUCER,
                            .k = 0,
                            .reason = DropReason::kMalformed,
                            .detail = "run is not terminated"});
    return false;
  }
  if (command.run[0] == '\0' || run_.empty() || run_folder_identity(command.run) == run_) return true;
  file_drop(ledger_, Drop{.topic = dds::TopicTraits<shoal_msg_FaultCommand>::name,
                          .producer = shoal_msg_NO_PRODUCER,
                          .k = 0,
                          .reason = DropReason::kOtherRun,
                          .detail = "fault " + std::to_string(command.fault_id) + " is for " + command.run + ", not " + run_});
  return false;
}

shoal_msg_FaultEvent drop_event(const Drop& drop, TickIndex k, double t_s, ProducerId reporter) {
  shoal_msg_FaultEvent sample{};
  sample.fault_id = 0;
  sample.k = k;
  sample.t = t_s;
  sample.kind = shoal_msg_FAULT_SAMPLE_DROPPED;
  sample.active = true;
  sample.reporter = reporter;
  dds::set_string(sample.description, std::string(to_string(drop.reason)) + ": " + drop.topic + " for producer " +
                                          std::to_string(drop.producer) + " at tick " + std::to_string(drop.k) +
                                          ": " + drop.detail);
  return sample;
}

void file_drop(DropLedger& ledger, const Drop& drop) {
  const DropLedger::Firsts firsts = ledger.add(drop);
  if (firsts.of_topic_producer_reason) {
    spdlog::error("{} for producer {} at tick {} dropped ({}): {}; further ones of this kind are counted",
                  drop.topic, drop.producer, drop.k, to_string(drop.reason), drop.detail);
  }
}

// ---- realtime -----------------------------------------------------------------------------

std::int64_t wall_now_ns() {
  timespec now{};
  ::clock_gettime(CLOCK_REALTIME, &now);
  return static_cast<std::int64_t>(now.tv_sec) * 1'000'000'000 + now.tv_nsec;
}

std::int64_t wall_time_ns(std::int64_t epoch_ns, double t_s) { return epoch_ns + std::llround(t_s * 1e9); }

void sleep_until_wall_ns(std::int64_t wall_ns) {
  timespec deadline{};
  deadline.tv_sec = static_cast<time_t>(wall_ns / 1'000'000'000);
  deadline.tv_nsec = static_cast<long>(wall_ns % 1'000'000'000);
  // EINTR: a signal woke us early; the deadline is absolute, so sleeping again is exact.
  while (::clock_nanosleep(CLOCK_REALTIME, TIMER_ABSTIME, &deadline, nullptr) == EINTR) {
  }
}

LatenessSummary LatenessLog::summary() const {
  LatenessSummary s;
  s.count = lateness_ns_.size();
  if (lateness_ns_.empty()) return s;
  std::vector<std::int64_t> sorted = lateness_ns_;
  std::sort(sorted.begin(), sorted.end());
  const auto ms = [](std::int64_t ns) { return static_cast<double>(ns) * 1e-6; };
  // Nearest rank: the smallest value with at least p of the samples at or below it.
  const auto rank = [&](double p) {
    const auto n = static_cast<double>(sorted.size());
    const auto index = static_cast<std::size_t>(std::max(std::ceil(p * n), 1.0)) - 1;
    return ms(sorted[std::min(index, sorted.size() - 1)]);
  };
  s.mean_ms = ms(std::accumulate(sorted.begin(), sorted.end(), std::int64_t{0})) / static_cast<double>(sorted.size());
  s.p50_ms = rank(0.50);
  s.p99_ms = rank(0.99);
  s.max_ms = ms(sorted.back());
  return s;
}

std::string to_string(const LatenessSummary& s) {
  return fmt::format("mean {:.3f} ms, p50 {:.3f} ms, p99 {:.3f} ms, max {:.3f} ms over {}", s.mean_ms, s.p50_ms,
                     s.p99_ms, s.max_ms, s.count);
}

void write_lateness_json(const std::filesystem::path& file, const std::string& what, const LatenessSummary& summary,
                         const std::map<std::string, double>& extra) {
  nlohmann::json j;
  j["what"] = what;
  j["count"] = summary.count;
  j["mean_ms"] = summary.mean_ms;
  j["p50_ms"] = summary.p50_ms;
  j["p99_ms"] = summary.p99_ms;
  j["max_ms"] = summary.max_ms;
  for (const auto& [key, value] : extra) j[key] = value;
  write_file_atomically(file, j.dump(2) + "\n");
}

}  // namespace shoal::lockstep
