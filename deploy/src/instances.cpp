#include "shoal/deploy/instances.hpp"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <sstream>

#include "shoal/common/shell_quote.hpp"

namespace shoal::deploy {
namespace {

bool executable_file(const std::filesystem::path& path) {
  std::error_code error;
  return std::filesystem::is_regular_file(path, error) && ::access(path.c_str(), X_OK) == 0;
}

std::string known_variables_text(const std::map<std::string, std::string>& variables) {
  std::string text;
  for (const auto& [name, value] : variables) text += (text.empty() ? "" : ", ") + name;
  return text;
}

bool variable_name_char(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
}

void check_binary(const ServiceSpec& service, const std::filesystem::path& binary,
                  const std::filesystem::path& manifest_file) {
  if (executable_file(binary)) return;
  throw ConfigError({.file = manifest_file.string(),
                     .line = service.binary.line,
                     .key = service.binary.key,
                     .value = service.binary.text,
                     .problem = "is not an executable file (looked for " + binary.string() + ")",
                     .allowed = "an absolute path, a path relative to the bin dir, or a command "
                                "on PATH",
                     .set_origin = {}});
}

}  // namespace

std::vector<std::string> Instance::command() const {
  std::vector<std::string> argv{binary.string()};
  argv.insert(argv.end(), args.begin(), args.end());
  return argv;
}

std::vector<std::string> Instance::launch_command() const {
  if (exec.empty()) return command();
  std::vector<std::string> words{"env"};
  for (const auto& [name, value] : env) words.push_back(name + "=" + value);
  const std::vector<std::string> own = command();
  words.insert(words.end(), own.begin(), own.end());
  std::vector<std::string> argv = exec;
  // ssh hands the remote shell one command line, the words joined by spaces: each is quoted so
  // that it arrives as it is (ip netns exec and the like take the words themselves).
  if (std::filesystem::path(exec.front()).filename() == "ssh") {
    std::string line;
    for (const auto& word : words) {
      if (!line.empty()) line += ' ';
      line += shell_quote(word);
    }
    argv.push_back(line);
  } else {
    argv.insert(argv.end(), words.begin(), words.end());
  }
  return argv;
}

const std::vector<std::string>& builtin_variable_names() {
  static const std::vector<std::string> names{"DOMAIN_ID", "INSTANCE", "REPLICA",
                                              "RUN_DIR",   "SEED",     "SOURCE_DIR"};
  return names;
}

std::string instance_name(const std::string& service, int replicas, int replica) {
  return replicas == 1 ? service : service + "-" + std::to_string(replica);
}

std::string substitute_variables(const ManifestText& value,
                                 const std::map<std::string, std::string>& variables,
                                 const std::filesystem::path& manifest_file) {
  const std::string& text = value.text;
  std::string result;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] != '$' || i + 1 == text.size()) {
      result += text[i];
    } else if (text[i + 1] == '$') {
      result += '$';
      ++i;
    } else if (text[i + 1] == '{') {
      const auto close = text.find('}', i + 2);
      if (close == std::string::npos) {
        throw ConfigError({.file = manifest_file.string(),
                           .line = value.line,
                           .key = value.key,
                           .value = text,
                           .problem = "has a '${' without its closing '}'",
                           .allowed = "${NAME}, or '$$' for a literal '$'",
                           .set_origin = {}});
      }
      const std::string name = text.substr(i + 2, close - i - 2);
      const auto found = variables.find(name);
      if (name.empty() || !std::all_of(name.begin(), name.end(), variable_name_char) ||
          found == variables.end()) {
        throw ConfigError({.file = manifest_file.string(),
                           .line = value.line,
                           .key = value.key,
                           .value = text,
                           .problem = "uses the unknown variable ${" + name + "}",
                           .allowed = known_variables_text(variables) +
                                      " (more with --var KEY=VALUE; '$$' is a literal '$')",
                           .set_origin = {}});
      }
      result += found->second;
      i = close;
    } else {
      result += text[i];
    }
  }
  return result;
}

std::filesystem::path resolve_binary(const std::string& binary,
                                     const std::filesystem::path& bin_dir) {
  const std::filesystem::path path(binary);
  if (path.is_absolute()) return path.lexically_normal();
  const auto in_bin_dir = (bin_dir / path).lexically_normal();
  if (executable_file(in_bin_dir) || binary.find('/') != std::string::npos) return in_bin_dir;
  if (const char* search = std::getenv("PATH")) {
    std::istringstream dirs(search);
    std::string dir;
    while (std::getline(dirs, dir, ':')) {
      if (dir.empty()) continue;
      const auto candidate = std::filesystem::path(dir) / path;
      if (candidate.is_absolute() && executable_file(candidate)) return candidate;
    }
  }
  return in_bin_dir;
}

std::vector<Instance> expand_instances(const Manifest& manifest, const ExpansionContext& context) {
  const std::filesystem::path bin_dir = manifest.bin_dir.value_or(context.bin_dir);
  std::vector<Instance> instances;
  for (const auto& service : manifest.services) {
    const auto binary = resolve_binary(service.binary.text, bin_dir);
    if (context.require_binaries) check_binary(service, binary, manifest.file);

    for (int replica = 0; replica < service.replicas; ++replica) {
      Instance instance;
      instance.name = instance_name(service.name, service.replicas, replica);
      instance.service = service.name;
      instance.replica = replica;
      instance.order = service.order;
      instance.start_delay_s = service.start_delay_s;
      instance.binary = binary;
      instance.restart = service.restart;
      instance.host = service.host.empty() ? manifest.launcher_host : service.host;

      std::map<std::string, std::string> variables = context.vars;
      variables["REPLICA"] = std::to_string(replica);
      variables["INSTANCE"] = instance.name;
      variables["DOMAIN_ID"] = std::to_string(context.domain_id);
      variables["RUN_DIR"] = context.run_dir.string();
      variables["SEED"] = std::to_string(context.seed);
      variables["SOURCE_DIR"] = context.source_dir.string();

      for (const auto& arg : service.args) {
        instance.args.push_back(substitute_variables(arg, variables, manifest.file));
      }
      bool sets_dds_uri = false;
      for (const auto& [name, value] : service.env) {
        instance.env.emplace_back(name, substitute_variables(value, variables, manifest.file));
        sets_dds_uri = sets_dds_uri || name == "CYCLONEDDS_URI";
      }
      instance.env.emplace_back("SHOAL_DOMAIN_ID", variables["DOMAIN_ID"]);
      instance.env.emplace_back("SHOAL_RUN_DIR", variables["RUN_DIR"]);
      instance.env.emplace_back("SHOAL_INSTANCE", instance.name);
      if (const HostSpec* host = find_host(manifest.hosts, instance.host)) {
        for (const auto& word : host->exec) instance.exec.push_back(substitute_variables(word, variables, manifest.file));
        if (!sets_dds_uri) {
          instance.env.emplace_back("CYCLONEDDS_URI", "file://" + host_dds_config_path(context.run_dir, host->name).string());
        }
      } else if (!sets_dds_uri && !context.dds_uri.empty()) {
        instance.env.emplace_back("CYCLONEDDS_URI", context.dds_uri);
      }
      instances.push_back(std::move(instance));
    }
  }
  std::stable_sort(instances.begin(), instances.end(),
                   [](const Instance& a, const Instance& b) { return a.order < b.order; });
  return instances;
}

std::filesystem::path default_bin_dir() {
  std::error_code error;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", error);
  if (error) return std::filesystem::current_path();
  return exe.parent_path();
}

std::filesystem::path default_source_dir() {
  if (const char* dir = std::getenv("SHOAL_SOURCE_DIR"); dir && *dir) return dir;
  const auto marker = std::filesystem::path("deploy") / "cyclonedds-loopback.xml";
  std::error_code error;
  for (auto dir = default_bin_dir(); !dir.empty(); dir = dir.parent_path()) {
    if (std::filesystem::exists(dir / marker, error)) return dir;
    if (dir == dir.root_path()) break;
  }
  // This file is deploy/src/instances.cpp of the tree shoal was built from.
  return std::filesystem::path(__FILE__).parent_path().parent_path().parent_path();
}

std::string default_dds_uri(const std::filesystem::path& source_dir) {
  if (const char* uri = std::getenv("CYCLONEDDS_URI"); uri && *uri) return uri;
  return "file://" + (source_dir / "deploy" / "cyclonedds-loopback.xml").string();
}

}  // namespace shoal::deploy
