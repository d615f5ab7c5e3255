#include "shoal/deploy/manifest.hpp"

#include <map>
#include <regex>

#include "shoal/deploy/instances.hpp"

namespace shoal::deploy {
namespace {

constexpr std::pair<std::string_view, RestartMode> kRestartModes[] = {
    {"no", RestartMode::no}, {"on-failure", RestartMode::on_failure}, {"always", RestartMode::always}};

const char* const kServiceNameRule =
    "letters, digits, '_', '.' and '-', starting with a letter or digit, at most 63";

ManifestText located(const YamlReader& at) { return {at.as<std::string>(), at.line(), at.key()}; }

ServiceSpec read_service(const YamlReader& at) {
  if (!at.is_map()) {
    at.fail("is not a service", "a map with name, binary and optionally args, env, replicas, "
                                "restart, max_restarts, order, start_delay_s");
  }
  ServiceSpec spec;
  spec.line = at.line();

  spec.name = at.require<std::string>("name");
  static const std::regex name_pattern("[A-Za-z0-9][A-Za-z0-9_.-]{0,62}");
  if (!std::regex_match(spec.name, name_pattern)) {
    at.child("name").fail("is not a valid service name", kServiceNameRule);
  }

  at.require<std::string>("binary");
  spec.binary = located(at.child("binary"));
  if (spec.binary.text.empty()) {
    at.child("binary").fail("is empty", "a path to an executable");
  }

  const YamlReader args = at.child("args");
  if (args.has_value() && !args.is_sequence()) {
    args.fail("is not a list", "a list of strings, one per argument");
  }
  for (const YamlReader& arg : args.elements()) spec.args.push_back(located(arg));

  const YamlReader env = at.section("env");
  if (env.has_value()) {
    static const std::regex variable_pattern("[A-Za-z_][A-Za-z0-9_]*");
    for (const auto& entry : env.node()) {
      const std::string variable = entry.first.Scalar();
      const YamlReader value = env.child(variable);
      if (!std::regex_match(variable, variable_pattern)) {
        value.fail("is not a valid environment variable name", "letters, digits and '_', "
                   "not starting with a digit", variable);
      }
      if (!value.node().IsScalar()) value.fail("is not a string", "a string value");
      spec.env.emplace_back(variable, located(value));
    }
    env.finish();  // refuses a variable written twice
  }

  spec.replicas = at.read<int>("replicas", 1, Range::closed(1, 1000));
  spec.restart.mode = at.choice<RestartMode>("restart", RestartMode::no, kRestartModes);
  if (at.has("max_restarts") && spec.restart.mode == RestartMode::no) {
    at.child("max_restarts").fail("is only allowed with restart: on-failure or always",
                                  "no max_restarts with restart: no");
  }
  spec.restart.max_restarts =
      at.read<int>("max_restarts", spec.restart.max_restarts, Range::closed(0, 1000000));
  spec.order = at.read<int>("order", 0, Range::closed(-1000000, 1000000));
  spec.start_delay_s = at.read<double>("start_delay_s", 0.0, Range::closed(0, 3600));
  at.finish();
  return spec;
}

Manifest read_manifest(const YAML::Node& document, const std::filesystem::path& file) {
  const YamlReader root(document, file.string());
  Manifest manifest;
  manifest.file = file;

  if (const auto bin_dir = root.read_optional<std::string>("bin_dir")) {
    const std::filesystem::path dir(*bin_dir);
    manifest.bin_dir = dir.is_absolute()
                           ? dir
                           : (std::filesystem::absolute(file).parent_path() / dir).lexically_normal();
  }

  const YamlReader services = root.child("services");
  if (!services.has_value()) services.fail("is missing", "a list of services");
  if (!services.is_sequence()) services.fail("is not a list", "a list of services");
  const auto elements = services.elements();
  if (elements.empty()) services.fail("is empty", "at least one service");

  // Instance names must stay unique once replicas expand: they name log files and compose
  // services.
  std::map<std::string, std::string> defined_by;
  for (const YamlReader& service : elements) {
    ServiceSpec spec = read_service(service);
    for (int replica = 0; replica < spec.replicas; ++replica) {
      const std::string instance = instance_name(spec.name, spec.replicas, replica);
      const auto [owner, inserted] = defined_by.emplace(instance, service.key());
      if (!inserted) {
        service.child("name").fail("gives instance '" + instance + "', which " + owner->second +
                                       " already defines",
                                   "names that stay unique once replicas expand to "
                                   "<name>-<replica>");
      }
    }
    manifest.services.push_back(std::move(spec));
  }
  root.finish();
  return manifest;
}

}  // namespace

const char* restart_mode_name(RestartMode mode) {
  return choice_name<RestartMode>(mode, kRestartModes).data();
}

Manifest parse_manifest(const std::string& text, const std::filesystem::path& file) {
  return read_manifest(parse_yaml(text, file.string()), file);
}

Manifest load_manifest(const std::filesystem::path& file) {
  return read_manifest(parse_yaml_file(file.string()), file);
}

}  // namespace shoal::deploy
