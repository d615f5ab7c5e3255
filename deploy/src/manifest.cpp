#include "shoal/deploy/manifest.hpp"

#include <arpa/inet.h>

#include <map>
#include <regex>
#include <set>
#include <sstream>

#include "shoal/common/run_folder.hpp"
#include "shoal/deploy/instances.hpp"

namespace shoal::deploy {
namespace {

constexpr std::pair<std::string_view, RestartMode> kRestartModes[] = {
    {"no", RestartMode::no}, {"on-failure", RestartMode::on_failure}, {"always", RestartMode::always}};

const char* const kServiceNameRule =
    "letters, digits, '_', '.' and '-', starting with a letter or digit, at most 63";

void check_name(const YamlReader& at, const std::string& name, const char* what) {
  static const std::regex name_pattern("[A-Za-z0-9][A-Za-z0-9_.-]{0,62}");
  if (!std::regex_match(name, name_pattern)) at.fail(std::string("is not a valid ") + what, kServiceNameRule);
}

ManifestText located(const YamlReader& at) { return {at.as<std::string>(), at.line(), at.key()}; }

ServiceSpec read_service(const YamlReader& at) {
  if (!at.is_map()) {
    at.fail("is not a service", "a map with name, binary and optionally args, env, replicas, "
                                "restart, max_restarts, order, start_delay_s");
  }
  ServiceSpec spec;
  spec.line = at.line();

  spec.name = at.require<std::string>("name");
  check_name(at.child("name"), spec.name, "service name");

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
  spec.host = at.read<std::string>("host", "");
  at.finish();
  return spec;
}

HostSpec read_host(const YamlReader& at) {
  if (!at.is_map()) at.fail("is not a host", "a map with name, address and optionally exec");
  HostSpec host;
  host.line = at.line();
  host.name = at.require<std::string>("name");
  check_name(at.child("name"), host.name, "host name");
  if (host.name == "launcher") at.child("name").fail("is reserved (dds/launcher.xml is the launcher's own config)", "another name");
  host.address = at.require<std::string>("address");
  in_addr parsed{};
  if (::inet_pton(AF_INET, host.address.c_str(), &parsed) != 1) {
    at.child("address").fail("is not an IPv4 address", "a dotted IPv4 address, e.g. 10.77.0.10");
  }
  const YamlReader exec = at.child("exec");
  if (exec.has_value() && !exec.is_sequence()) exec.fail("is not a list", "a list of strings: the command prefix");
  for (const YamlReader& word : exec.elements()) host.exec.push_back(located(word));
  at.finish();
  return host;
}

// hosts (unique names and addresses) and launcher_host (default: the first host).
void read_hosts(const YamlReader& root, std::vector<HostSpec>& hosts, std::string& launcher_host) {
  const YamlReader list = root.child("hosts");
  if (list.has_value() && !list.is_sequence()) list.fail("is not a list", "a list of hosts");
  std::set<std::string> names, addresses;
  for (const YamlReader& entry : list.elements()) {
    HostSpec host = read_host(entry);
    if (!names.insert(host.name).second) entry.child("name").fail("names a host twice", "unique host names");
    if (!addresses.insert(host.address).second) {
      entry.child("address").fail("is the address of another host", "one address per host");
    }
    hosts.push_back(std::move(host));
  }
  const YamlReader launcher = root.child("launcher_host");
  if (launcher.has_value()) {
    launcher_host = launcher.as<std::string>();
    if (find_host(hosts, launcher_host) == nullptr) launcher.fail("is not one of hosts", "the name of a host");
  } else if (!hosts.empty()) {
    launcher_host = hosts.front().name;
  }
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

  read_hosts(root, manifest.hosts, manifest.launcher_host);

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
    if (!spec.host.empty() && find_host(manifest.hosts, spec.host) == nullptr) {
      service.child("host").fail("is not one of hosts", manifest.hosts.empty() ? "no host: the manifest has no hosts"
                                                                                : "the name of a host");
    }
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

HostPlacement load_host_placement(const std::filesystem::path& file) {
  const YamlReader root(parse_yaml_file(file.string()), file.string());
  HostPlacement placement;
  placement.file = file;
  read_hosts(root, placement.hosts, placement.launcher_host);
  if (placement.hosts.empty()) root.child("hosts").fail("is missing or empty", "a list of hosts");
  const YamlReader place = root.section("place");
  if (place.has_value()) {
    for (const auto& entry : place.node()) {
      const std::string instance = entry.first.Scalar();
      const YamlReader host = place.child(instance);
      const std::string name = host.as<std::string>();
      if (find_host(placement.hosts, name) == nullptr) host.fail("is not one of hosts", "the name of a host");
      placement.place.emplace_back(instance, name);
      placement.place_lines.push_back(host.line());
    }
    place.finish();
  }
  root.finish();
  return placement;
}

const HostSpec* find_host(const std::vector<HostSpec>& hosts, const std::string& name) {
  for (const HostSpec& host : hosts) {
    if (host.name == name) return &host;
  }
  return nullptr;
}

std::filesystem::path host_dds_config_path(const std::filesystem::path& run_dir, const std::string& host) {
  return run_dir / "dds" / (host + ".xml");
}

void write_host_dds_configs(const std::vector<HostSpec>& hosts, const std::filesystem::path& run_dir) {
  for (const HostSpec& host : hosts) {
    const std::filesystem::path file = host_dds_config_path(run_dir, host.name);
    std::filesystem::create_directories(file.parent_path());
    write_file_atomically(file, host_dds_config(hosts, host));
  }
}

std::string host_dds_config(const std::vector<HostSpec>& hosts, const HostSpec& host) {
  // The loopback config's settings (deploy/cyclonedds-loopback.xml), on the host's own interface.
  std::ostringstream x;
  x << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
       "<!-- Host " << host.name << " of a shoal run, written by `shoal up` from its manifest's hosts. -->\n"
       "<CycloneDDS xmlns=\"https://cdds.io/config\">\n"
       "  <Domain Id=\"any\">\n"
       "    <General>\n"
       "      <Interfaces>\n"
       "        <NetworkInterface address=\"" << host.address << "\" multicast=\"false\"/>\n"
       "      </Interfaces>\n"
       "      <AllowMulticast>false</AllowMulticast>\n"
       "    </General>\n"
       "    <Discovery>\n"
       "      <ParticipantIndex>auto</ParticipantIndex>\n"
       "      <MaxAutoParticipantIndex>" << kMaxAutoParticipantIndex << "</MaxAutoParticipantIndex>\n"
       "      <Peers>\n";
  for (const HostSpec& peer : hosts) x << "        <Peer address=\"" << peer.address << "\"/>\n";
  x << "      </Peers>\n"
       "    </Discovery>\n"
       "    <Internal>\n"
       "      <WriterLingerDuration>250ms</WriterLingerDuration>\n"
       "    </Internal>\n"
       "    <Tracing>\n"
       "      <Verbosity>warning</Verbosity>\n"
       "      <OutputFile>stderr</OutputFile>\n"
       "    </Tracing>\n"
       "  </Domain>\n"
       "</CycloneDDS>\n";
  return x.str();
}

}  // namespace shoal::deploy
