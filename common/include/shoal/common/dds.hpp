#pragma once
// A small C++ wrapper over the Cyclone DDS C API (STYLE.md: one error policy per layer, RAII
// for every C handle). Every dds_return_t is checked once, here, and turned into a DdsError
// naming the call and dds_strretcode. Entities are move-only owners that dds_delete on
// destruction and never throw from a destructor.
//
// Samples are the idlc-generated C structs. A sample taken from a reader may own heap memory
// (sequences), so readers hand out Owned<T>, which frees that memory; samples to be written
// are filled by the caller, whose sequences may point into caller-owned buffers.
#include <dds/dds.h>

#include <Eigen/Core>

#include <array>
#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <cstring>
#include <span>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "shoal/common/topics.hpp"

namespace shoal::dds {

// A failed DDS call: which call, its return code and Cyclone's text for it.
class DdsError : public std::runtime_error {
 public:
  DdsError(const std::string& call, dds_return_t code);
  dds_return_t code() const { return code_; }

 private:
  dds_return_t code_;
};

// Throws DdsError when rc is negative (a failed call or an invalid entity handle).
dds_return_t check(dds_return_t rc, const char* call);

inline dds_duration_t to_dds(std::chrono::nanoseconds d) { return static_cast<dds_duration_t>(d.count()); }

// Move-only owner of one DDS entity; deleting it deletes its children too.
class Entity {
 public:
  Entity() = default;
  explicit Entity(dds_entity_t handle) : handle_(handle) {}
  ~Entity();
  Entity(Entity&& other) noexcept : handle_(std::exchange(other.handle_, 0)) {}
  Entity& operator=(Entity&& other) noexcept;
  Entity(const Entity&) = delete;
  Entity& operator=(const Entity&) = delete;
  dds_entity_t get() const { return handle_; }
  explicit operator bool() const { return handle_ > 0; }

 private:
  dds_entity_t handle_ = 0;
};

// Owner of a dds_qos_t with the presets of DESIGN.md ("DDS rules").
class Qos {
 public:
  Qos();
  ~Qos();
  Qos(Qos&& other) noexcept : qos_(std::exchange(other.qos_, nullptr)) {}
  Qos& operator=(Qos&&) = delete;
  Qos(const Qos&) = delete;
  Qos& operator=(const Qos&) = delete;
  const dds_qos_t* get() const { return qos_; }
  dds_qos_t* get() { return qos_; }

  // Lockstep traffic as a reader takes it: reliable, keep-all, volatile, with a liveliness lease.
  static Qos lockstep();
  // Lockstep traffic as a writer sends it: the same, but keep-last kWriterDepth, so a reader that
  // stops acknowledging (a frozen observer) cannot fill the writer's history and make a write
  // wait (docs/reliability.md). In lockstep no reader of the swarm is ever more than one sample
  // behind a writer (the writer's next sample waits for that reader's answer), so the depth is
  // never reached by the swarm itself; in realtime a reader that falls further behind gets the
  // newest samples, which is what realtime acts on anyway.
  static Qos lockstep_writer();
  static constexpr int32_t kWriterDepth = 16;
  // The start gate: reliable, transient-local, keep-last 1 per process (Ready is keyed).
  static Qos ready();
  // ProcessExit: reliable, transient-local, keep-all, so an exit is never lost to a late match.
  static Qos exits();
  // The monitoring publication for outside readers (docs/topics.md): best-effort, volatile,
  // keep-last 1, so no reader, however slow or frozen, can make its writer wait.
  static Qos monitor();
  // The lease after which a silent writer counts as not alive (only ever logged).
  static constexpr std::chrono::milliseconds liveliness_lease{1000};

 private:
  dds_qos_t* qos_;
};

// The environment variable that names a process's DDS Security identity folder (docs/security.md;
// `shoal run --secure` sets it per process). Unset or empty: no security.
inline constexpr const char* kIdentityVariable = "SHOAL_DDS_IDENTITY";

class Participant {
 public:
  // Joins domain_id with the configuration CYCLONEDDS_URI names (deploy/cyclonedds-loopback.xml
  // in tests and local runs). `name`, the DDS entity name that discovery carries, says which
  // process this is to observers (`shoal topics`): "physics", "v2", ...; none for "".
  explicit Participant(dds_domainid_t domain_id, const std::string& name = {});
  dds_entity_t get() const { return entity_.get(); }
  dds_domainid_t domain_id() const { return domain_id_; }

 private:
  Entity entity_;
  dds_domainid_t domain_id_;
};

template <class T>
class Topic {
 public:
  explicit Topic(const Participant& participant) : Topic(participant, TopicTraits<T>::name) {}
  // The type under another topic name (the monitoring publication, kMonitorTopic).
  Topic(const Participant& participant, const char* name)
      : entity_(check(dds_create_topic(participant.get(), TopicTraits<T>::descriptor(), name, nullptr, nullptr),
                      "dds_create_topic")) {}
  dds_entity_t get() const { return entity_.get(); }

 private:
  Entity entity_;
};

// A sample that owns whatever the reader allocated inside it. A sample the reader never
// filled owns nothing, and its destruction costs nothing.
template <class T>
class Owned {
 public:
  Owned() { std::memset(&value_, 0, sizeof(T)); }
  ~Owned() { release(); }
  Owned(Owned&& other) noexcept : filled_(std::exchange(other.filled_, false)) {
    std::memcpy(&value_, &other.value_, sizeof(T));
    std::memset(&other.value_, 0, sizeof(T));
  }
  Owned& operator=(Owned&& other) noexcept {
    if (this != &other) {
      release();
      std::memcpy(&value_, &other.value_, sizeof(T));
      std::memset(&other.value_, 0, sizeof(T));
      filled_ = std::exchange(other.filled_, false);
    }
    return *this;
  }
  Owned(const Owned&) = delete;
  Owned& operator=(const Owned&) = delete;
  T& operator*() { return value_; }
  const T& operator*() const { return value_; }
  T* operator->() { return &value_; }
  const T* operator->() const { return &value_; }
  // For the reader: DDS has filled the value, which may own memory from now on.
  void adopt() { filled_ = true; }

 private:
  void release() {
    if (filled_) dds_sample_free(&value_, TopicTraits<T>::descriptor(), DDS_FREE_CONTENTS);
    filled_ = false;
  }
  T value_;
  bool filled_ = false;
};

uint32_t publication_matched(dds_entity_t writer);
uint32_t subscription_matched(dds_entity_t reader);

// The publisher or subscriber that puts an endpoint in one DDS partition; none (an empty
// Entity: the endpoint goes straight on the participant, in the default partition) for "".
// A writer and a reader match only when their partitions do, and a writer sends nothing to
// the readers it does not match: one partition per receiver keeps a per-receiver sample off
// every other receiver's socket.
Entity make_publisher(const Participant& participant, const std::string& partition);
Entity make_subscriber(const Participant& participant, const std::string& partition);

template <class T>
class Writer {
 public:
  Writer(const Participant& participant, const Topic<T>& topic, const Qos& qos, const std::string& partition = {})
      : publisher_(make_publisher(participant, partition)),
        entity_(check(dds_create_writer(publisher_ ? publisher_.get() : participant.get(), topic.get(), qos.get(),
                                        nullptr),
                      "dds_create_writer")) {}
  void write(const T& sample) const { check(dds_write(entity_.get(), &sample), "dds_write"); }
  // Readers matched with this writer, local ones included.
  uint32_t matched() const { return publication_matched(entity_.get()); }
  dds_entity_t get() const { return entity_.get(); }

 private:
  Entity publisher_;  // before entity_: the writer goes first
  Entity entity_;
};

// A participant's GUID, as discovery carries it (dds_guid_t).
using Guid = std::array<std::uint8_t, 16>;

// The participant of a writer matched with `reader`, by the writer's instance handle (a sample's
// publication_handle); none once that writer is no longer matched.
std::optional<Guid> writer_participant(dds_entity_t reader, dds_instance_handle_t writer);
// The partitions a QoS names (empty: the default partition, or no partition policy at all).
std::vector<std::string> qos_partitions(const dds_qos_t* qos);
// The partitions a writer matched with `reader` publishes in, as discovery carries its QoS
// (empty: the default partition); none once that writer is no longer matched.
std::optional<std::vector<std::string>> writer_partitions(dds_entity_t reader, dds_instance_handle_t writer);
// The instance handles of every writer matched with `reader` now.
std::vector<dds_instance_handle_t> matched_writers(dds_entity_t reader);
// The GUID of a local participant.
Guid participant_guid(dds_entity_t participant);

// The writers a reader has lost (DDS_SUBSCRIPTION_MATCHED, a match fewer, as Cyclone's listener
// thread reports it), by participant: a writer deleted, or one whose participant's lease ran
// out (Cyclone's Discovery/LeaseDuration, 10 s by default) — a process killed without a word, or
// on a host cut off from this one. A stop shorter than the lease loses nothing. Owns the
// reader's listener; must not outlive the reader.
class LostWriters {
 public:
  explicit LostWriters(dds_entity_t reader);
  ~LostWriters();
  LostWriters(const LostWriters&) = delete;
  LostWriters& operator=(const LostWriters&) = delete;

  // The participants of the writers lost since the last call (nullopt: one not matched at the
  // start, whose participant is no longer known).
  std::vector<std::optional<Guid>> take();

 private:
  static void on_matched(dds_entity_t reader, dds_subscription_matched_status_t status, void* arg);

  dds_entity_t reader_;
  std::map<dds_instance_handle_t, Guid> participants_;  // of the writers matched at the start
  std::mutex mutex_;
  std::vector<dds_instance_handle_t> lost_;  // guarded by mutex_
  dds_listener_t* listener_ = nullptr;
};

// Decides which of a reader's valid samples its owner may act on (lockstep_dds/admission.hpp):
// told the writer of each, it returns false for one to drop (and accounts for it).
template <class T>
class SampleFilter {
 public:
  virtual ~SampleFilter() = default;
  virtual bool admit(const T& sample, dds_instance_handle_t writer) = 0;
};

template <class T>
class Reader {
 public:
  Reader(const Participant& participant, const Topic<T>& topic, const Qos& qos, const std::string& partition = {})
      : subscriber_(make_subscriber(participant, partition)),
        entity_(check(dds_create_reader(subscriber_ ? subscriber_.get() : participant.get(), topic.get(), qos.get(),
                                        nullptr),
                      "dds_create_reader")),
        condition_(check(dds_create_readcondition(entity_.get(), DDS_ANY_STATE),
                         "dds_create_readcondition")) {}

  // From now on take() hands out only the samples `filter` admits; the rest are released.
  void filter_with(std::shared_ptr<SampleFilter<T>> filter) { filter_ = std::move(filter); }

  // Takes every valid (and admitted) sample now in the reader, in reception order; `writers`,
  // when given, gets each one's writer (its publication handle) in the same order.
  std::vector<Owned<T>> take(std::vector<dds_instance_handle_t>* writers = nullptr) const {
    std::vector<Owned<T>> out;
    constexpr size_t batch = 16;
    for (;;) {
      const size_t first = out.size();
      out.resize(first + batch);
      void* buffers[batch];
      dds_sample_info_t infos[batch];
      for (size_t i = 0; i < batch; ++i) buffers[i] = &*out[first + i];
      const auto n = static_cast<size_t>(check(dds_take(entity_.get(), buffers, infos, batch, batch), "dds_take"));
      for (size_t i = 0; i < n; ++i) out[first + i].adopt();
      // Keep the valid samples in order; the rest (unfilled, or invalid-data) are released.
      size_t kept = first;
      for (size_t i = 0; i < n; ++i) {
        if (infos[i].valid_data && (!filter_ || filter_->admit(*out[first + i], infos[i].publication_handle))) {
          if (kept != first + i) out[kept] = std::move(out[first + i]);
          if (writers != nullptr) writers->push_back(infos[i].publication_handle);
          ++kept;
        }
      }
      out.resize(kept);
      if (n < batch) return out;
    }
  }
  // Writers matched with this reader, local ones included.
  uint32_t matched() const { return subscription_matched(entity_.get()); }
  dds_entity_t get() const { return entity_.get(); }
  // Triggers while the reader holds any sample.
  dds_entity_t condition() const { return condition_.get(); }
  // Whether the reader holds any sample now (cheaper than a take that finds nothing).
  bool has_samples() const { return check(dds_triggered(condition_.get()), "dds_triggered") > 0; }

 private:
  Entity subscriber_;  // before entity_: the reader goes first
  Entity entity_;
  Entity condition_;
  std::shared_ptr<SampleFilter<T>> filter_;
};

// Waits on the conditions attached to it; the attach value says which one fired.
class WaitSet {
 public:
  explicit WaitSet(const Participant& participant) : WaitSet(participant.get()) {}
  explicit WaitSet(dds_entity_t participant);
  void attach(dds_entity_t condition, dds_attach_t value);
  // Returns the attach values of the triggered conditions; empty on timeout.
  std::vector<dds_attach_t> wait(std::chrono::nanoseconds timeout);
  // Wakes a wait() from another thread.
  void wake();

 private:
  Entity entity_;
};

// Copies a bounded C string field from a std::string, truncating to the field size.
template <size_t N>
void set_string(char (&field)[N], const std::string& value) {
  const size_t n = std::min(value.size(), N - 1);
  std::memcpy(field, value.data(), n);
  field[n] = '\0';
}

// Points a sequence at caller-owned storage (not released by DDS).
template <class Seq, class V>
void point_sequence(Seq& seq, std::span<V> values) {
  seq._buffer = const_cast<std::remove_const_t<V>*>(values.data());
  seq._length = static_cast<uint32_t>(values.size());
  seq._maximum = static_cast<uint32_t>(values.size());
  seq._release = false;
}

template <class Seq>
auto sequence_view(const Seq& seq) {
  return std::span(seq._buffer, seq._length);
}

// An IDL `double x[3]` field as an Eigen vector, and back.
inline Eigen::Vector3d to_vector3(const double (&field)[3]) { return {field[0], field[1], field[2]}; }
inline void set_vector3(double (&field)[3], const Eigen::Vector3d& value) {
  field[0] = value.x();
  field[1] = value.y();
  field[2] = value.z();
}

}  // namespace shoal::dds
