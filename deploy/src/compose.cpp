#include "shoal/deploy/compose.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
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

// The files an instance's arguments name by absolute path, outside the run dir (mounted whole).
std::vector<std::string> read_only_mounts(const Instance& instance, const std::filesystem::path& run_dir) {
  std::vector<std::string> files;
  const std::string inside = run_dir.empty() ? std::string() : run_dir.string() + "/";
  for (const auto& arg : instance.args) {
    std::error_code error;
    if (arg.empty() || arg.front() != '/' || !std::filesystem::is_regular_file(arg, error)) continue;
    if (!inside.empty() && arg.rfind(inside, 0) == 0) continue;
    if (std::find(files.begin(), files.end(), arg) == files.end()) files.push_back(arg);
  }
  return files;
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
    if (!options.build_context.empty()) {
      out << YAML::Key << "build" << YAML::Value << YAML::BeginMap << YAML::Key << "context" << YAML::Value
          << options.build_context.string() << YAML::Key << "dockerfile" << YAML::Value << "deploy/Dockerfile"
          << YAML::EndMap;
    }
    out << YAML::Key << "network_mode" << YAML::Value << "host";
    out << YAML::Key << "command" << YAML::Value << YAML::BeginSeq;
    std::vector<std::string> command = instance.command();
    if (!options.bin_dir.empty() && instance.binary.parent_path() == options.bin_dir) {
      command.front() = instance.binary.filename().string();
    }
    for (const auto& word : command) out << YAML::DoubleQuoted << escape_dollars(word);
    out << YAML::EndSeq;
    out << YAML::Key << "environment" << YAML::Value << YAML::BeginMap;
    for (const auto& [name, value] : instance.env) {
      out << YAML::Key << name << YAML::Value << YAML::DoubleQuoted
          << (name == "SHOAL_DOMAIN_ID" ? "${SHOAL_DOMAIN_ID:-" + value + "}" : escape_dollars(value));
    }
    out << YAML::EndMap;
    out << YAML::Key << "restart" << YAML::Value << YAML::DoubleQuoted
        << compose_restart(instance.restart);
    if (const auto* before = previous_group.at(instance.order)) {
      out << YAML::Key << "depends_on" << YAML::Value << YAML::BeginSeq;
      for (const Instance* dependency : *before) out << dependency->name;
      out << YAML::EndSeq;
    }
    const std::vector<std::string> mounts = read_only_mounts(instance, options.run_dir);
    if (!options.run_dir.empty() || !mounts.empty()) {
      out << YAML::Key << "volumes" << YAML::Value << YAML::BeginSeq;
      if (!options.run_dir.empty()) out << YAML::DoubleQuoted << (options.run_dir.string() + ":" + options.run_dir.string());
      for (const auto& file : mounts) out << YAML::DoubleQuoted << (file + ":" + file + ":ro");
      out << YAML::EndSeq;
    }
    out << YAML::EndMap;
  }
  out << YAML::EndMap << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

}  // namespace shoal::deploy
