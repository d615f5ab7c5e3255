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
  int line = 0;              // where the service begins
};

struct Manifest {
  std::filesystem::path file;                    // where it was read from (for messages)
  std::optional<std::filesystem::path> bin_dir;  // absolute when given
  std::vector<ServiceSpec> services;
};

// Reads and validates a manifest file; throws ConfigError.
Manifest load_manifest(const std::filesystem::path& file);

// Parses and validates manifest text; `file` names it in errors and anchors a relative bin_dir.
Manifest parse_manifest(const std::string& text, const std::filesystem::path& file);

}  // namespace shoal::deploy
