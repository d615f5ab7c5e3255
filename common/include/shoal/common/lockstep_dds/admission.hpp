#pragma once
// Only the real producer is heard (issue 15, docs/reliability.md): every process is bound, at
// the start gate, to the DDS participant that published its Ready, and a lockstep sample is
// admitted only from the participant of the process that may write it — AgentOutput{id} and
// ModemTransmission{src} from the process whose Ready carries that producer id, the sensor
// samples, GroundTruth and Tick from physics, ModemDeliveries and FaultEvent from the channel,
// ProcessExit from the launcher. A sample from anyone else, with a producer id no process
// has, or with a non-finite value is dropped before any core sees it, counted in the process's
// DropLedger, and logged once per (topic, producer, reason). This guards against forgery after
// the start; authenticating the Ready itself is DDS Security's (the security issue).
#include <spdlog/spdlog.h>

#include <chrono>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "shoal/common/dds.hpp"
#include "shoal/common/lockstep.hpp"
#include "shoal/common/lockstep_dds/barrier.hpp"
#include "shoal/common/lockstep_dds/start_gate.hpp"
#include "shoal/common/sample_checks.hpp"

namespace shoal::lockstep {

// The role of the launcher's Ready (it publishes one before it starts any child).
inline constexpr const char* kLauncherRole = "launcher";

// Who is who in a run: each process's producer id, role and participant, as its first Ready
// said. A later Ready for a bound process from another participant changes nothing (it is
// counted and logged); so does one that claims a producer id another process holds.
class Roster {
 public:
  struct Entry {
    std::string process;
    ProducerId producer = shoal_msg_NO_PRODUCER;
    std::string role;
    dds::Guid participant{};
  };

  explicit Roster(const dds::Participant& participant);
  // Binds what has arrived; returns the processes bound by this call.
  std::vector<Entry> poll();
  // Waits until a process of every role is bound. @throws WatchdogExpired after timeout.
  void wait_for_roles(const std::vector<std::string>& roles, std::chrono::nanoseconds timeout);
  // Waits until every named process is bound. @throws WatchdogExpired after timeout.
  void wait_for_processes(const std::vector<std::string>& processes, std::chrono::nanoseconds timeout);
  // Waits until a process holds every producer id. @throws WatchdogExpired after timeout.
  void wait_for_producers(const std::vector<ProducerId>& producers, std::chrono::nanoseconds timeout);

  const Entry* by_process(const std::string& process) const;
  const Entry* by_producer(ProducerId producer) const;
  const Entry* by_role(const std::string& role) const;
  const Entry* by_participant(const dds::Guid& participant) const;
  uint64_t refused_claims() const { return refused_claims_; }
  dds_entity_t condition() const { return reader_.condition(); }

 private:
  // Polls until missing() says "" (else what is missing). @throws WatchdogExpired after timeout.
  void wait_until(const std::function<std::string()>& missing, std::chrono::nanoseconds timeout);

  dds_entity_t participant_;
  dds::Topic<shoal_msg_Ready> topic_;
  dds::Reader<shoal_msg_Ready> reader_;
  std::vector<Entry> entries_;
  uint64_t refused_claims_ = 0;
};

// "physics", "v1", or "participant 01100d2f…" for one the roster does not know.
std::string describe_participant(const Roster& roster, const std::optional<dds::Guid>& participant);

// The process that may write each sample (nullptr: no process of the run may).
inline const Roster::Entry* rightful_writer(const Roster& r, const shoal_msg_AgentOutput& s) { return r.by_producer(s.id); }
inline const Roster::Entry* rightful_writer(const Roster& r, const shoal_msg_ModemTransmission& s) {
  return r.by_producer(s.src);
}
inline const Roster::Entry* rightful_writer(const Roster& r, const shoal_msg_SensorFrame&) { return r.by_role("physics"); }
inline const Roster::Entry* rightful_writer(const Roster& r, const shoal_msg_RosvSensors&) { return r.by_role("physics"); }
inline const Roster::Entry* rightful_writer(const Roster& r, const shoal_msg_GroundTruth&) { return r.by_role("physics"); }
inline const Roster::Entry* rightful_writer(const Roster& r, const shoal_msg_Tick&) { return r.by_role("physics"); }
inline const Roster::Entry* rightful_writer(const Roster& r, const shoal_msg_ModemDeliveries&) { return r.by_role("comms"); }
// A sensor fault is physics' to apply and answer; an agent's dropped sample the agent's (the
// producer id it reports under); every other fault the channel's.
inline const Roster::Entry* rightful_writer(const Roster& r, const shoal_msg_FaultEvent& s) {
  if (s.kind == shoal_msg_FAULT_SAMPLE_DROPPED && s.reporter != shoal_msg_NO_PRODUCER) return r.by_producer(s.reporter);
  return r.by_role(s.kind == shoal_msg_FAULT_SENSOR ? "physics" : "comms");
}
inline const Roster::Entry* rightful_writer(const Roster& r, const shoal_msg_ProcessExit&) {
  return r.by_role(kLauncherRole);
}

// The producer id and tick a drop is filed under.
inline ProducerId claimed_producer(const shoal_msg_AgentOutput& s) { return s.id; }
inline ProducerId claimed_producer(const shoal_msg_ModemTransmission& s) { return s.src; }
inline ProducerId claimed_producer(const shoal_msg_SensorFrame& s) { return s.vehicle; }
inline ProducerId claimed_producer(const shoal_msg_ModemDeliveries& s) { return s.dst; }
template <class T>
ProducerId claimed_producer(const T&) {
  return shoal_msg_NO_PRODUCER;
}
template <class T>
TickIndex claimed_tick(const T& s) {
  if constexpr (requires { s.k; }) {
    return s.k;
  } else {
    return 0;
  }
}

// The admission check of one reader (installed with Reader::filter_with): the writer's
// participant against the rightful process's, then the sample's values.
template <class T>
class WriterGuard final : public dds::SampleFilter<T> {
 public:
  // Learns the participant of every writer matched now (the run's own writers matched before
  // the gate passed), so that a sample whose writer has gone meanwhile is still recognised.
  WriterGuard(const dds::Reader<T>& reader, Roster& roster, DropLedger& ledger)
      : reader_(reader.get()), roster_(roster), ledger_(ledger) {
    for (dds_instance_handle_t writer : dds::matched_writers(reader_)) participant_of(writer);
  }

  bool admit(const T& sample, dds_instance_handle_t writer) override {
    const Roster::Entry* rightful = rightful_writer(roster_, sample);
    if (rightful == nullptr) {
      roster_.poll();  // a Ready may have come after the gate (the launcher's, in a test)
      rightful = rightful_writer(roster_, sample);
    }
    if (rightful == nullptr) return drop(sample, DropReason::kUnknownProducer, "no process of the run writes it");
    const std::optional<dds::Guid> participant = participant_of(writer);
    if (!participant || *participant != rightful->participant) {
      return drop(sample, DropReason::kForeignWriter,
                  "written by " + describe_participant(roster_, participant) + ", not " + rightful->process);
    }
    if (auto fault = sample_fault(sample)) return drop(sample, DropReason::kMalformed, *fault);
    return true;
  }

 private:
  std::optional<dds::Guid> participant_of(dds_instance_handle_t writer) {
    const auto it = participants_.find(writer);
    if (it != participants_.end()) return it->second;
    std::optional<dds::Guid> participant = dds::writer_participant(reader_, writer);
    if (participant) participants_.emplace(writer, *participant);
    return participant;
  }

  bool drop(const T& sample, DropReason reason, std::string detail) {
    file_drop(ledger_, Drop{.topic = dds::TopicTraits<T>::name,
                            .producer = claimed_producer(sample),
                            .k = claimed_tick(sample),
                            .reason = reason,
                            .detail = std::move(detail)});
    return false;
  }

  dds_entity_t reader_;
  Roster& roster_;
  DropLedger& ledger_;
  std::map<dds_instance_handle_t, dds::Guid> participants_;
};

// FaultCommands name the run folder they are for (FaultCommand.run): one for another folder —
// `shoal fault` aimed at a finished run whose domain a new run has since taken — is dropped.
class RunGuard final : public dds::SampleFilter<shoal_msg_FaultCommand> {
 public:
  RunGuard(const std::filesystem::path& run_dir, DropLedger& ledger);
  bool admit(const shoal_msg_FaultCommand& command, dds_instance_handle_t writer) override;

 private:
  std::string run_;  // canonical
  DropLedger& ledger_;
};

inline void guard_commands(dds::Reader<shoal_msg_FaultCommand>& reader, const std::filesystem::path& run_dir,
                           DropLedger& ledger) {
  reader.filter_with(std::make_shared<RunGuard>(run_dir, ledger));
}

// Installs a WriterGuard on reader (after the gate has bound the processes it hears).
template <class T>
void guard(dds::Reader<T>& reader, Roster& roster, DropLedger& ledger) {
  reader.filter_with(std::make_shared<WriterGuard<T>>(reader, roster, ledger));
}

}  // namespace shoal::lockstep
