// `shoal topics [RUN_DIR] [--domain N] [--wait-s S] [--json]`: what a running swarm has created
// on its DDS domain, as an outside observer sees it through discovery (the DCPSParticipant,
// DCPSPublication and DCPSSubscription built-in topics): every endpoint's topic, type, key,
// partition and QoS, and the process (participant entity name) that owns it. The table is the
// one docs/topics.md documents; integration.topics_doc checks the two against each other.
// Exit 0 with the table, 1 when nothing is discovered within --wait-s, 2 for a bad command line
// or a run dir without a domain id, or one whose run has finished (its domain may be another run's).
#include <dds/dds.h>

#include <algorithm>
#include <chrono>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <string_view>
#include <thread>

#include "shoal/common/dds.hpp"
#include "shoal/deploy/commands.hpp"

namespace shoal::deploy {
namespace {

struct TopicsOptions {
  std::filesystem::path run_dir;  // a `shoal run` folder (manifest.json) or a `shoal up` one
  std::optional<int> domain_id;
  double wait_s = 10.0;    // at most this long
  double settle_s = 1.5;   // done once nothing new was discovered for this long
  bool json = false;
};

// One endpoint as discovery reports it.
struct Endpoint {
  std::string direction;  // writer | reader
  std::string topic;
  std::string type;
  std::string partition;  // "" for the default partition
  std::string qos;        // "reliable, transient-local, keep-last 1"
  std::string process;    // the participant's entity name ("?" when it gives none)
};

// The key fields of the types shoal registers (from their idlc descriptors).
std::string key_of(const std::string& type_name) {
  static const std::map<std::string, const dds_topic_descriptor_t*> descriptors = {
      {"shoal::msg::Ready", &shoal_msg_Ready_desc},
      {"shoal::msg::Tick", &shoal_msg_Tick_desc},
      {"shoal::msg::ProcessExit", &shoal_msg_ProcessExit_desc},
      {"shoal::msg::SensorFrame", &shoal_msg_SensorFrame_desc},
      {"shoal::msg::RosvSensors", &shoal_msg_RosvSensors_desc},
      {"shoal::msg::AgentOutput", &shoal_msg_AgentOutput_desc},
      {"shoal::msg::ModemDeliveries", &shoal_msg_ModemDeliveries_desc},
      {"shoal::msg::ModemTransmission", &shoal_msg_ModemTransmission_desc},
      {"shoal::msg::GroundTruth", &shoal_msg_GroundTruth_desc},
      {"shoal::msg::FaultCommand", &shoal_msg_FaultCommand_desc},
      {"shoal::msg::FaultEvent", &shoal_msg_FaultEvent_desc},
  };
  const auto it = descriptors.find(type_name);
  if (it == descriptors.end()) return "?";
  std::string keys;
  for (uint32_t i = 0; i < it->second->m_nkeys; ++i) {
    if (!keys.empty()) keys += ", ";
    keys += it->second->m_keys[i].m_name;
  }
  return keys.empty() ? "-" : keys;
}

// A string dds_qget_* allocated.
struct DdsString {
  char* text = nullptr;
  ~DdsString() { dds_free(text); }
  std::string str() const { return text != nullptr ? text : ""; }
};

std::string qos_text(const dds_qos_t* qos) {
  std::string out;
  dds_reliability_kind_t reliability;
  dds_duration_t blocking;
  if (dds_qget_reliability(qos, &reliability, &blocking)) {
    out = reliability == DDS_RELIABILITY_RELIABLE ? "reliable" : "best-effort";
  }
  dds_durability_kind_t durability;
  if (dds_qget_durability(qos, &durability)) {
    const char* names[] = {"volatile", "transient-local", "transient", "persistent"};
    out += std::string(", ") + names[durability];
  }
  dds_history_kind_t history;
  int32_t depth;
  if (dds_qget_history(qos, &history, &depth)) {
    out += history == DDS_HISTORY_KEEP_ALL ? ", keep-all" : ", keep-last " + std::to_string(depth);
  }
  return out;
}

std::string partition_of(const dds_qos_t* qos) {
  std::string out;
  for (const std::string& name : dds::qos_partitions(qos)) out += (out.empty() ? "" : ",") + name;
  return out;
}

// The samples a built-in reader holds now (read, not taken: they stay for the next look),
// loaned and returned on destruction.
class Loan {
 public:
  explicit Loan(dds_entity_t reader) : reader_(reader) {
    n_ = dds_read(reader_, buffers_.data(), infos_.data(), buffers_.size(), static_cast<uint32_t>(buffers_.size()));
    dds::check(n_, "dds_read");
  }
  ~Loan() {
    if (n_ > 0) dds_return_loan(reader_, buffers_.data(), n_);
  }
  Loan(const Loan&) = delete;
  Loan& operator=(const Loan&) = delete;
  template <class F>
  void each(F&& f) const {
    for (int i = 0; i < n_; ++i) {
      if (infos_[i].valid_data && infos_[i].instance_state == DDS_IST_ALIVE) f(buffers_[i]);
    }
  }

 private:
  dds_entity_t reader_;
  std::array<void*, 1024> buffers_{};
  std::array<dds_sample_info_t, 1024> infos_{};
  dds_return_t n_ = 0;
};

std::string guid_text(const dds_guid_t& guid) {
  return std::string(reinterpret_cast<const char*>(guid.v), sizeof guid.v);
}

std::vector<Endpoint> discover(int domain_id, const TopicsOptions& options) {
  dds::Participant participant(static_cast<dds_domainid_t>(domain_id), "shoal-topics");
  const dds::Entity participants(dds::check(
      dds_create_reader(participant.get(), DDS_BUILTIN_TOPIC_DCPSPARTICIPANT, nullptr, nullptr), "dds_create_reader"));
  const dds::Entity publications(dds::check(
      dds_create_reader(participant.get(), DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, nullptr), "dds_create_reader"));
  const dds::Entity subscriptions(dds::check(
      dds_create_reader(participant.get(), DDS_BUILTIN_TOPIC_DCPSSUBSCRIPTION, nullptr, nullptr),
      "dds_create_reader"));
  const auto look = [&] {
    std::map<std::string, std::string> names;  // participant guid -> entity name
    {
      const Loan loan(participants.get());
      loan.each([&](void* sample) {
        const auto* p = static_cast<const dds_builtintopic_participant_t*>(sample);
        DdsString name;
        names[guid_text(p->key)] = dds_qget_entity_name(p->qos, &name.text) ? name.str() : "?";
      });
    }
    std::vector<Endpoint> out;
    for (const auto& [reader, kind] : {std::pair{publications.get(), "writer"}, {subscriptions.get(), "reader"}}) {
      const Loan loan(reader);
      const char* direction = kind;  // clang 14 cannot capture a structured binding
      loan.each([&](void* sample) {
        const auto* e = static_cast<const dds_builtintopic_endpoint_t*>(sample);
        if (std::string_view(e->topic_name).starts_with("DCPS")) return;  // discovery's own (ours)
        const auto name = names.find(guid_text(e->participant_key));
        out.push_back({direction, e->topic_name, e->type_name, partition_of(e->qos), qos_text(e->qos),
                       name == names.end() ? "?" : name->second});
      });
    }
    return out;
  };
  // Discovery trickles in: look until nothing new has come for settle_s (or wait_s is up).
  using clock = std::chrono::steady_clock;
  const auto start = clock::now();
  auto last_change = start;
  std::vector<Endpoint> seen;
  std::size_t named = 0;
  for (;;) {
    std::vector<Endpoint> now = look();
    const std::size_t now_named =
        static_cast<std::size_t>(std::count_if(now.begin(), now.end(), [](const Endpoint& e) { return e.process != "?"; }));
    if (now.size() != seen.size() || now_named != named) last_change = clock::now();
    seen = std::move(now);
    named = now_named;
    const auto t = clock::now();
    if (!seen.empty() && t - last_change >= std::chrono::duration<double>(options.settle_s)) break;
    if (t - start >= std::chrono::duration<double>(options.wait_s)) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return seen;
}

// docs/topics.md's names: one row stands for every vehicle and every receiver.
std::string general_process(const std::string& name) {
  static const std::regex vehicle("v[0-9]+");
  return std::regex_match(name, vehicle) ? "v<i>" : name;
}
std::string general_partition(const std::string& partition) {
  static const std::regex receiver("to-[0-9]+");
  static const std::regex producer("from-[0-9]+");
  static const std::regex ready("ready/[^*,]+");
  const std::string general = std::regex_replace(std::regex_replace(partition, receiver, "to-<id>"), producer, "from-<id>");
  return std::regex_replace(general, ready, "ready/<role>/<producer>/<process>");
}

struct Row {
  std::set<std::string> writers, readers;
};
using RowKey = std::tuple<std::string, std::string, std::string, std::string, std::string>;  // topic type key partition qos

std::map<RowKey, Row> summarise(const std::vector<Endpoint>& endpoints) {
  std::map<RowKey, Row> rows;
  for (const Endpoint& e : endpoints) {
    Row& row = rows[{e.topic, e.type, key_of(e.type), general_partition(e.partition), e.qos}];
    (e.direction == "writer" ? row.writers : row.readers).insert(general_process(e.process));
  }
  return rows;
}

std::string joined(const std::set<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out.empty() ? "-" : out;
}

int run_topics(const TopicsOptions& options) {
  if (options.domain_id.has_value() == !options.run_dir.empty()) {
    throw UsageError("shoal topics: give either RUN_DIR or --domain");
  }
  // A finished run's domain may be another run's by now: what is there is not this run's.
  if (!options.run_dir.empty()) refuse_finished_run(options.run_dir);
  const int domain_id = options.domain_id ? *options.domain_id : domain_of_run_dir(options.run_dir);
  // A secured run is seen through its `monitor` identity: authenticated, it discovers every
  // participant and endpoint, though its grant lets it read only the monitoring publication.
  const bool secured = !options.run_dir.empty() && join_run_dds(options.run_dir, "monitor");
  const std::vector<Endpoint> endpoints = discover(domain_id, options);
  if (endpoints.empty()) {
    std::cerr << "shoal topics: no swarm on domain " << domain_id << " (nothing discovered in " << options.wait_s
              << " s" << (secured ? ", joined as the run's monitor identity" : "") << ")" << std::endl;
    return 1;
  }
  const auto rows = summarise(endpoints);
  if (options.json) {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& [key, row] : rows) {
      const auto& [topic, type, keys, partition, qos] = key;
      out.push_back({{"topic", topic}, {"type", type}, {"key", keys}, {"partition", partition.empty() ? "-" : partition},
                     {"qos", qos}, {"writers", joined(row.writers)}, {"readers", joined(row.readers)}});
    }
    std::cout << out.dump(1) << std::endl;
    return 0;
  }
  std::set<std::string> processes;
  for (const Endpoint& e : endpoints) processes.insert(e.process);
  std::cout << "domain " << domain_id << ": " << processes.size() << " processes, " << endpoints.size()
            << " endpoints\n";
  std::cout << "| topic | type | key | partition | QoS | writers | readers |\n|---|---|---|---|---|---|---|\n";
  for (const auto& [key, row] : rows) {
    const auto& [topic, type, keys, partition, qos] = key;
    std::cout << "| " << topic << " | " << type << " | " << keys << " | " << (partition.empty() ? "-" : partition)
              << " | " << qos << " | " << joined(row.writers) << " | " << joined(row.readers) << " |\n";
  }
  return 0;
}

}  // namespace

Subcommand add_topics_command(CLI::App& app) {
  auto options = std::make_shared<TopicsOptions>();
  CLI::App* command = app.add_subcommand(
      "topics", "list the DDS topics, QoS and processes of a running swarm as discovery shows them");
  command->add_option("run_dir", options->run_dir, "the run's folder (its domain_id is read there)");
  command->add_option("--domain", options->domain_id, "the DDS domain id instead of a run folder")
      ->check(CLI::Range(0, 232));
  command->add_option("--wait-s", options->wait_s, "[s] look for at most this long")->capture_default_str()
      ->check(CLI::PositiveNumber);
  command->add_option("--settle-s", options->settle_s, "[s] stop once nothing new was seen for this long")
      ->capture_default_str()->check(CLI::PositiveNumber);
  command->add_flag("--json", options->json, "the rows as a JSON array");
  return {command, [options] { return run_topics(*options); }};
}

}  // namespace shoal::deploy
