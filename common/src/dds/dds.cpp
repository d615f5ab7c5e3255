#include "shoal/common/dds.hpp"

#include <spdlog/spdlog.h>

#include <dds/security/dds_security_api_defs.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <set>

#include "shoal/common/loopback_config.hpp"

namespace shoal::dds {

DdsError::DdsError(const std::string& call, dds_return_t code)
    : std::runtime_error(call + " failed: " + dds_strretcode(code) + " (" + std::to_string(code) + ")"),
      code_(code) {}

dds_return_t check(dds_return_t rc, const char* call) {
  if (rc < 0) throw DdsError(call, rc);
  return rc;
}

Entity::~Entity() {
  if (handle_ > 0) {
    const dds_return_t rc = dds_delete(handle_);
    // Deleting a child after its parent is gone is harmless; anything else is worth a line.
    if (rc < 0 && rc != DDS_RETCODE_BAD_PARAMETER && rc != DDS_RETCODE_ALREADY_DELETED) {
      spdlog::warn("dds_delete({}) failed: {}", handle_, dds_strretcode(rc));
    }
  }
}

Entity& Entity::operator=(Entity&& other) noexcept {
  if (this != &other) {
    Entity dying(handle_);
    handle_ = std::exchange(other.handle_, 0);
  }
  return *this;
}

Qos::Qos() : qos_(dds_create_qos()) {
  if (qos_ == nullptr) throw DdsError("dds_create_qos", DDS_RETCODE_OUT_OF_RESOURCES);
}

Qos::~Qos() {
  if (qos_ != nullptr) dds_delete_qos(qos_);
}

Qos Qos::lockstep() {
  Qos qos;
  dds_qset_reliability(qos.get(), DDS_RELIABILITY_RELIABLE, DDS_SECS(10));
  dds_qset_history(qos.get(), DDS_HISTORY_KEEP_ALL, 0);
  dds_qset_durability(qos.get(), DDS_DURABILITY_VOLATILE);
  dds_qset_liveliness(qos.get(), DDS_LIVELINESS_AUTOMATIC, to_dds(liveliness_lease));
  return qos;
}

Qos Qos::lockstep_writer() {
  Qos qos = lockstep();
  dds_qset_history(qos.get(), DDS_HISTORY_KEEP_LAST, kWriterDepth);
  return qos;
}

Qos Qos::ready() {
  Qos qos;
  dds_qset_reliability(qos.get(), DDS_RELIABILITY_RELIABLE, DDS_SECS(10));
  dds_qset_history(qos.get(), DDS_HISTORY_KEEP_LAST, 1);
  dds_qset_durability(qos.get(), DDS_DURABILITY_TRANSIENT_LOCAL);
  return qos;
}

Qos Qos::exits() {
  Qos qos;
  dds_qset_reliability(qos.get(), DDS_RELIABILITY_RELIABLE, DDS_SECS(10));
  dds_qset_history(qos.get(), DDS_HISTORY_KEEP_ALL, 0);
  dds_qset_durability(qos.get(), DDS_DURABILITY_TRANSIENT_LOCAL);
  return qos;
}

Qos Qos::monitor() {
  Qos qos;
  dds_qset_reliability(qos.get(), DDS_RELIABILITY_BEST_EFFORT, 0);
  dds_qset_history(qos.get(), DDS_HISTORY_KEEP_LAST, 1);
  dds_qset_durability(qos.get(), DDS_DURABILITY_VOLATILE);
  return qos;
}

namespace {

Qos partition_qos(const std::string& partition) {
  Qos qos;
  dds_qset_partition1(qos.get(), partition.c_str());
  return qos;
}

}  // namespace

Entity make_publisher(const Participant& participant, const std::string& partition) {
  if (partition.empty()) return Entity{};
  return Entity(check(dds_create_publisher(participant.get(), partition_qos(partition).get(), nullptr),
                      "dds_create_publisher"));
}

Entity make_subscriber(const Participant& participant, const std::string& partition) {
  if (partition.empty()) return Entity{};
  return Entity(check(dds_create_subscriber(participant.get(), partition_qos(partition).get(), nullptr),
                      "dds_create_subscriber"));
}

namespace {

// Without CYCLONEDDS_URI, Cyclone would pick an interface by itself and use multicast on it.
// A shoal process never does that: it creates the domain with the loopback configuration
// first. The domain is made once per id and kept for the life of the process (deleting it
// would delete every participant on it).
dds_domainid_t pinned_domain(dds_domainid_t domain_id) {
  const char* uri = std::getenv("CYCLONEDDS_URI");
  if (uri != nullptr && *uri != '\0') return domain_id;
  static std::mutex mutex;
  static std::set<dds_domainid_t> created;
  std::lock_guard<std::mutex> lock(mutex);
  if (created.contains(domain_id)) return domain_id;
  const dds_entity_t domain = dds_create_domain(domain_id, kLoopbackConfigXml);
  // PRECONDITION_NOT_MET: the domain exists already in this process (made elsewhere).
  if (domain < 0 && domain != DDS_RETCODE_PRECONDITION_NOT_MET) check(domain, "dds_create_domain");
  created.insert(domain_id);
  return domain_id;
}

}  // namespace

namespace {

// DDS Security (docs/security.md): a process started with SHOAL_DDS_IDENTITY=<folder> joins
// with that folder's identity, its CA, the domain's governance and its own permissions, through
// Cyclone's builtin plugins (Debian ships them beside libddsc). A folder that lacks a file is
// refused here, naming it, rather than by the plugins' less telling "create participant failed".
void add_security(dds_qos_t* qos, const std::filesystem::path& dir) {
  static constexpr const char* kFiles[] = {"ca.pem", "identity.pem", "identity_key.pem", "governance.p7s",
                                           "permissions.p7s"};
  for (const char* file : kFiles) {
    std::error_code error;
    if (!std::filesystem::is_regular_file(dir / file, error)) {
      throw std::runtime_error("SHOAL_DDS_IDENTITY=" + dir.string() + ": no " + file + " there");
    }
  }
  const std::string plugins = SHOAL_DDS_SECURITY_PLUGIN_DIR;
  const auto uri = [&dir](const char* file) { return "file:" + (dir / file).string(); };
  dds_qset_prop(qos, DDS_SEC_PROP_AUTH_LIBRARY_PATH, (plugins + "/libdds_security_auth.so").c_str());
  dds_qset_prop(qos, DDS_SEC_PROP_AUTH_LIBRARY_INIT, "init_authentication");
  dds_qset_prop(qos, DDS_SEC_PROP_AUTH_LIBRARY_FINALIZE, "finalize_authentication");
  dds_qset_prop(qos, DDS_SEC_PROP_CRYPTO_LIBRARY_PATH, (plugins + "/libdds_security_crypto.so").c_str());
  dds_qset_prop(qos, DDS_SEC_PROP_CRYPTO_LIBRARY_INIT, "init_crypto");
  dds_qset_prop(qos, DDS_SEC_PROP_CRYPTO_LIBRARY_FINALIZE, "finalize_crypto");
  dds_qset_prop(qos, DDS_SEC_PROP_ACCESS_LIBRARY_PATH, (plugins + "/libdds_security_ac.so").c_str());
  dds_qset_prop(qos, DDS_SEC_PROP_ACCESS_LIBRARY_INIT, "init_access_control");
  dds_qset_prop(qos, DDS_SEC_PROP_ACCESS_LIBRARY_FINALIZE, "finalize_access_control");
  dds_qset_prop(qos, DDS_SEC_PROP_AUTH_IDENTITY_CA, uri("ca.pem").c_str());
  dds_qset_prop(qos, DDS_SEC_PROP_AUTH_IDENTITY_CERT, uri("identity.pem").c_str());
  dds_qset_prop(qos, DDS_SEC_PROP_AUTH_PRIV_KEY, uri("identity_key.pem").c_str());
  dds_qset_prop(qos, DDS_SEC_PROP_ACCESS_PERMISSIONS_CA, uri("ca.pem").c_str());
  dds_qset_prop(qos, DDS_SEC_PROP_ACCESS_GOVERNANCE, uri("governance.p7s").c_str());
  dds_qset_prop(qos, DDS_SEC_PROP_ACCESS_PERMISSIONS, uri("permissions.p7s").c_str());
}

Qos participant_qos(const std::string& name) {
  Qos qos;
  if (!name.empty()) dds_qset_entity_name(qos.get(), name.c_str());
  if (const char* identity = std::getenv(kIdentityVariable); identity != nullptr && *identity != '\0') {
    add_security(qos.get(), identity);
  }
  return qos;
}

}  // namespace

Participant::Participant(dds_domainid_t domain_id, const std::string& name)
    : entity_(check(dds_create_participant(pinned_domain(domain_id), participant_qos(name).get(), nullptr),
                    "dds_create_participant")),
      domain_id_(domain_id) {}

uint32_t publication_matched(dds_entity_t writer) {
  dds_publication_matched_status_t status;
  check(dds_get_publication_matched_status(writer, &status), "dds_get_publication_matched_status");
  return status.current_count;
}

uint32_t subscription_matched(dds_entity_t reader) {
  dds_subscription_matched_status_t status;
  check(dds_get_subscription_matched_status(reader, &status), "dds_get_subscription_matched_status");
  return status.current_count;
}

std::optional<Guid> writer_participant(dds_entity_t reader, dds_instance_handle_t writer) {
  dds_builtintopic_endpoint_t* endpoint = dds_get_matched_publication_data(reader, writer);
  if (endpoint == nullptr) return std::nullopt;
  Guid guid;
  std::memcpy(guid.data(), endpoint->participant_key.v, guid.size());
  dds_builtintopic_free_endpoint(endpoint);
  return guid;
}

std::vector<std::string> qos_partitions(const dds_qos_t* qos) {
  std::vector<std::string> partitions;
  uint32_t n = 0;
  char** names = nullptr;
  if (qos != nullptr && dds_qget_partition(qos, &n, &names)) {
    for (uint32_t i = 0; i < n; ++i) {
      partitions.emplace_back(names[i]);
      dds_free(names[i]);
    }
    dds_free(names);
  }
  return partitions;
}

std::optional<std::vector<std::string>> writer_partitions(dds_entity_t reader, dds_instance_handle_t writer) {
  dds_builtintopic_endpoint_t* endpoint = dds_get_matched_publication_data(reader, writer);
  if (endpoint == nullptr) return std::nullopt;
  std::vector<std::string> partitions = qos_partitions(endpoint->qos);
  dds_builtintopic_free_endpoint(endpoint);
  return partitions;
}

std::vector<dds_instance_handle_t> matched_writers(dds_entity_t reader) {
  // Ask for the count first, then for the handles; a writer that matched in between is found
  // by writer_participant() when its first sample comes.
  const auto count = static_cast<size_t>(check(dds_get_matched_publications(reader, nullptr, 0), "dds_get_matched_publications"));
  std::vector<dds_instance_handle_t> handles(count);
  if (count == 0) return handles;
  const auto n = static_cast<size_t>(
      check(dds_get_matched_publications(reader, handles.data(), handles.size()), "dds_get_matched_publications"));
  handles.resize(std::min(n, count));
  return handles;
}

LostWriters::LostWriters(dds_entity_t reader) : reader_(reader) {
  // Known now, while matched: a lost writer is unmatched by the time it is taken.
  for (dds_instance_handle_t writer : matched_writers(reader_)) {
    if (auto participant = writer_participant(reader_, writer)) participants_.emplace(writer, *participant);
  }
  listener_ = dds_create_listener(this);
  if (listener_ == nullptr) throw DdsError("dds_create_listener", DDS_RETCODE_OUT_OF_RESOURCES);
  dds_lset_subscription_matched(listener_, &LostWriters::on_matched);
  const dds_return_t rc = dds_set_listener(reader_, listener_);
  if (rc < 0) {
    dds_delete_listener(listener_);
    throw DdsError("dds_set_listener", rc);
  }
}

LostWriters::~LostWriters() {
  dds_set_listener(reader_, nullptr);  // returns once no callback of ours runs
  dds_delete_listener(listener_);
}

void LostWriters::on_matched(dds_entity_t, dds_subscription_matched_status_t status, void* arg) {
  if (status.current_count_change >= 0) return;
  auto* self = static_cast<LostWriters*>(arg);
  const std::lock_guard lock(self->mutex_);
  self->lost_.push_back(status.last_publication_handle);
}

std::vector<std::optional<Guid>> LostWriters::take() {
  std::vector<dds_instance_handle_t> handles;
  {
    const std::lock_guard lock(mutex_);
    handles.swap(lost_);
  }
  std::vector<std::optional<Guid>> out;
  for (dds_instance_handle_t writer : handles) {
    const auto known = participants_.find(writer);
    out.push_back(known != participants_.end() ? std::optional<Guid>(known->second) : writer_participant(reader_, writer));
  }
  return out;
}

Guid participant_guid(dds_entity_t participant) {
  dds_guid_t guid;
  check(dds_get_guid(participant, &guid), "dds_get_guid");
  Guid out;
  std::memcpy(out.data(), guid.v, out.size());
  return out;
}

WaitSet::WaitSet(dds_entity_t participant)
    : entity_(check(dds_create_waitset(participant), "dds_create_waitset")) {}

void WaitSet::attach(dds_entity_t condition, dds_attach_t value) {
  check(dds_waitset_attach(entity_.get(), condition, value), "dds_waitset_attach");
}

std::vector<dds_attach_t> WaitSet::wait(std::chrono::nanoseconds timeout) {
  dds_attach_t triggered[16];
  const dds_return_t n = check(dds_waitset_wait(entity_.get(), triggered, 16, to_dds(timeout)), "dds_waitset_wait");
  return {triggered, triggered + std::min<dds_return_t>(n, 16)};
}

void WaitSet::wake() { check(dds_waitset_set_trigger(entity_.get(), true), "dds_waitset_set_trigger"); }

}  // namespace shoal::dds
