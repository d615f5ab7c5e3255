#pragma once
// The deployment manifest: which processes a run starts, how many of each, with which
// arguments and environment, in which order, and what happens when one ends.
//
//   bin_dir: ../build/bin          # optional; relative to this file; default: the dir of `shoal`
//   services:
//     - name: follower             # [A-Za-z0-9][A-Za-z0-9_.-]*, unique once expanded
//       binary: shoal-vehicle      # absolute, or relative to the bin dir (a bare name not
//                                  # found there is looked up on PATH)
//       args: [--id, "${REPLICA}", --run-dir, "${RUN_DIR}"]
//       env: {SHOAL_LOG_LEVEL: info}
//       replicas: 6                # >= 1, default 1; instances follower-0 .. follower-5
//       restart: on-failure        # no (default) | on-failure | always
//       max_restarts: 3            # only with on-failure/always; default 3
//       order: 1                   # start order; lower first, equal orders start together
//       start_delay_s: 0.5         # wait after the previous order's start; default 0
//       host: auv0                 # one of hosts (below); default: launcher_host
//   hosts:                         # optional (issue 16): where services run; without it, here on
//     - name: base                 #   loopback. [A-Za-z0-9][A-Za-z0-9_.-]*, unique
//       address: 10.77.0.1         # the IPv4 address of its DDS interface, unique
//       exec: []                   # the command prefix that starts a process there; [] (the
//     - name: auv0                 #   default): this machine, as the launcher
//       address: 10.77.0.10
//       exec: [ssh, -tt, -o, BatchMode=yes, auv0]   # or [ip, netns, exec, NS] for a namespace
//   launcher_host: base            # where `shoal up` itself runs; default: the first host
//
// With hosts, each host gets a Cyclone config of its own, <run-dir>/dds/<host>.xml (its
// interface, multicast off, every host's address a peer), which its instances get as
// CYCLONEDDS_URI unless their env sets one; the launcher's own participant uses its host's.
//
// Arguments and environment values may use ${REPLICA}, ${INSTANCE}, ${DOMAIN_ID}, ${RUN_DIR},
// ${SEED}, ${SOURCE_DIR} and any `--var KEY=VALUE`; `$$` is a literal `$` (see instances.hpp).
// Everything is validated on load. A bad manifest is a shoal::ConfigError (common's
// yaml_reader.hpp) naming the file, line, dotted key, the bad value and what is allowed:
//   run.yaml:7: key 'services.1.replicas': value '0' is out of range; allowed: in [1, 1000]
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "shoal/common/yaml_reader.hpp"

namespace shoal::deploy {

enum class RestartMode { no, on_failure, always };

struct RestartPolicy {
  RestartMode mode = RestartMode::no;
  int max_restarts = 3;  // restarts allowed over the whole run, >= 0; unused with `no`
};

// "no", "on-failure", "always".
const char* restart_mode_name(RestartMode mode);

// A text from the manifest with where it was, so later stages (substitution, binary lookup)
// can name the file, line and key of a bad value.
struct ManifestText {
  std::string text;
  int line = 0;
  std::string key;  // dotted, e.g. services.0.args.2
};

struct ServiceSpec {
  std::string name;
  ManifestText binary;
  std::vector<ManifestText> args;
  std::vector<std::pair<std::string, ManifestText>> env;  // in manifest order
  int replicas = 1;          // >= 1
  RestartPolicy restart;
  int order = 0;             // start order; lower first
  double start_delay_s = 0;  // [s] >= 0, after the previous order group started
  std::string host;          // one of the manifest's hosts; "" for its launcher_host
  int line = 0;              // where the service begins
};

// A machine, or a network namespace, that services run on.
struct HostSpec {
  std::string name;
  std::string address;             // dotted IPv4
  std::vector<ManifestText> exec;  // command prefix; empty: this machine
  int line = 0;
};

struct Manifest {
  std::filesystem::path file;                    // where it was read from (for messages)
  std::optional<std::filesystem::path> bin_dir;  // absolute when given
  std::vector<ServiceSpec> services;
  std::vector<HostSpec> hosts;                   // empty: every service here, on loopback
  std::string launcher_host;                     // one of hosts; "" without hosts
};

// The placement `shoal run --hosts FILE` reads: the same hosts and launcher_host as a
// manifest, and which host each of the mission's instances runs on (the rest: launcher_host).
//   hosts: [...]
//   launcher_host: base
//   place: {v0: auv0, v1: auv1}
struct HostPlacement {
  std::vector<HostSpec> hosts;
  std::string launcher_host;
  std::vector<std::pair<std::string, std::string>> place;  // instance -> host, in file order
  std::vector<int> place_lines;                            // where each was written
  std::filesystem::path file;
};

// Reads and validates a placement file; throws ConfigError.
HostPlacement load_host_placement(const std::filesystem::path& file);

// Cyclone's largest automatic participant index per domain, in every config shoal writes or
// ships (deploy/cyclonedds-loopback.xml carries the same number; a unit test checks). A run of
// kMaxVehicles vehicles is 20 participants (indices 0..19) before any observer; 32 leaves 13
// indices for observers and stays inside a domain's port range (7400 + 250·domain + 10 +
// 2·index + 1 < the next domain's base).
inline constexpr int kMaxAutoParticipantIndex = 32;

// The host's Cyclone DDS config: its address as the only interface, no multicast, unicast
// discovery to every host of the manifest.
std::string host_dds_config(const std::vector<HostSpec>& hosts, const HostSpec& host);

// Where a run keeps a host's Cyclone config: <run_dir>/dds/<host>.xml.
std::filesystem::path host_dds_config_path(const std::filesystem::path& run_dir, const std::string& host);

// Writes every host's config there (shoal up, shoal compose).
void write_host_dds_configs(const std::vector<HostSpec>& hosts, const std::filesystem::path& run_dir);

// The host named `name`, or nullptr.
const HostSpec* find_host(const std::vector<HostSpec>& hosts, const std::string& name);

// Reads and validates a manifest file; throws ConfigError.
Manifest load_manifest(const std::filesystem::path& file);

// Parses and validates manifest text; `file` names it in errors and anchors a relative bin_dir.
Manifest parse_manifest(const std::string& text, const std::filesystem::path& file);

}  // namespace shoal::deploy
