#include "shoal/deploy/compose.hpp"

#include <yaml-cpp/yaml.h>

#include <map>

namespace shoal::deploy {
namespace {

// compose interpolates ${VAR} and $VAR in values; `$$` is its literal `$`.
std::string escape_dollars(const std::string& text) {
  std::string result;
  for (const char c : text) {
    result += c;
    if (c == '$') result += '$';
  }
  return result;
}

// The instances of each start order, orders ascending.
std::map<int, std::vector<const Instance*>> by_order(const std::vector<Instance>& instances) {
  std::map<int, std::vector<const Instance*>> groups;
  for (const auto& instance : instances) groups[instance.order].push_back(&instance);
  return groups;
}

}  // namespace

std::string compose_restart(const RestartPolicy& policy) {
  switch (policy.mode) {
    case RestartMode::no: return "no";
    case RestartMode::on_failure: return "on-failure:" + std::to_string(policy.max_restarts);
    case RestartMode::always: return "always";
  }
  return "no";
}

std::string compose_yaml(const std::vector<Instance>& instances, const ComposeOptions& options) {
  // Each instance depends on every instance of the previous start order.
  const auto groups = by_order(instances);
  std::map<int, const std::vector<const Instance*>*> previous_group;
  const std::vector<const Instance*>* previous = nullptr;
  for (const auto& [order, members] : groups) {
    previous_group[order] = previous;
    previous = &members;
  }

  YAML::Emitter out;
  out << YAML::Comment("Written by `shoal compose`" +
                       (options.manifest.empty() ? std::string()
                                                 : " from " + options.manifest.string()) +
                       "; edit the manifest, not this file.");
  out << YAML::BeginMap << YAML::Key << "services" << YAML::Value << YAML::BeginMap;
  for (const auto& instance : instances) {
    out << YAML::Key << instance.name << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "image" << YAML::Value << options.image;
    out << YAML::Key << "network_mode" << YAML::Value << "host";
    out << YAML::Key << "command" << YAML::Value << YAML::BeginSeq;
    for (const auto& word : instance.command()) out << YAML::DoubleQuoted << escape_dollars(word);
    out << YAML::EndSeq;
    out << YAML::Key << "environment" << YAML::Value << YAML::BeginMap;
    for (const auto& [name, value] : instance.env) {
      out << YAML::Key << name << YAML::Value << YAML::DoubleQuoted << escape_dollars(value);
    }
    out << YAML::EndMap;
    out << YAML::Key << "restart" << YAML::Value << YAML::DoubleQuoted
        << compose_restart(instance.restart);
    if (const auto* before = previous_group.at(instance.order)) {
      out << YAML::Key << "depends_on" << YAML::Value << YAML::BeginSeq;
      for (const Instance* dependency : *before) out << dependency->name;
      out << YAML::EndSeq;
    }
    if (!options.run_dir.empty()) {
      out << YAML::Key << "volumes" << YAML::Value << YAML::BeginSeq
          << YAML::DoubleQuoted << (options.run_dir.string() + ":" + options.run_dir.string())
          << YAML::EndSeq;
    }
    out << YAML::EndMap;
  }
  out << YAML::EndMap << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

}  // namespace shoal::deploy
