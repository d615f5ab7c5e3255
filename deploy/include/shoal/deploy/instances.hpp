#pragma once
// Expansion of a manifest's services into the instances a run starts. `shoal up` starts
// exactly these and `shoal compose` writes exactly these, through the one function
// expand_instances(), so the two never drift apart.
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "shoal/deploy/manifest.hpp"

namespace shoal::deploy {

// One process of the run: a service's replica with its arguments and environment resolved.
struct Instance {
  std::string name;     // ${INSTANCE}: the service name, or <service>-<replica> when replicas > 1
  std::string service;
  int replica = 0;      // ${REPLICA}, 0-based
  int order = 0;
  double start_delay_s = 0;  // [s]
  std::filesystem::path binary;   // resolved (see resolve_binary)
  std::vector<std::string> args;  // substituted
  // What shoal sets on top of its own environment, in this order: the manifest's env
  // (substituted), SHOAL_DOMAIN_ID, SHOAL_RUN_DIR, SHOAL_INSTANCE, and CYCLONEDDS_URI unless
  // the manifest's env sets it (with hosts: its host's config, host_dds_config_path).
  std::vector<std::pair<std::string, std::string>> env;
  RestartPolicy restart;
  std::string host;               // the manifest's host it runs on; "" without hosts
  std::vector<std::string> exec;  // that host's command prefix (substituted); empty: here

  // binary, then args: the instance's own command line (a compose service's command).
  std::vector<std::string> command() const;
  // What the launcher starts: command() here; on a host with an exec prefix, the prefix, then
  // `env` with the instance's environment (ssh does not carry it), then command() — for an ssh
  // prefix as one command line of shell-quoted words, which the remote shell splits back.
  std::vector<std::string> launch_command() const;
};

// Everything the substitution variables and binary paths depend on.
struct ExpansionContext {
  int domain_id = 0;                    // ${DOMAIN_ID}, SHOAL_DOMAIN_ID
  std::filesystem::path run_dir;        // ${RUN_DIR}, SHOAL_RUN_DIR; absolute
  std::uint64_t seed = 0;               // ${SEED}
  std::filesystem::path source_dir;     // ${SOURCE_DIR}
  std::filesystem::path bin_dir;        // relative binaries; the manifest's bin_dir wins
  std::string dds_uri;                  // CYCLONEDDS_URI for instances whose env has none
  std::map<std::string, std::string> vars;  // --var KEY=VALUE
  bool require_binaries = false;        // fail when a binary is missing or not executable
};

// The names ${...} always knows: DOMAIN_ID, INSTANCE, REPLICA, RUN_DIR, SEED, SOURCE_DIR.
const std::vector<std::string>& builtin_variable_names();

// "<service>" when replicas == 1, else "<service>-<replica>".
std::string instance_name(const std::string& service, int replicas, int replica);

// Replaces every ${NAME} in value.text; `$$` is a literal `$`, a `$` not followed by `{` or
// `$` stays as it is. Throws ConfigError (naming value's line and key) for an unknown name
// or an unterminated `${`.
std::string substitute_variables(const ManifestText& value,
                                 const std::map<std::string, std::string>& variables,
                                 const std::filesystem::path& manifest_file);

// An absolute binary as it is; a relative one under bin_dir; a bare name (no '/') that is not
// in bin_dir is looked up on PATH. When nothing is found, bin_dir/binary.
std::filesystem::path resolve_binary(const std::string& binary, const std::filesystem::path& bin_dir);

// Every instance of the manifest, sorted by start order (then manifest order, then replica).
// Throws ConfigError for an unknown variable, or (require_binaries) a missing binary.
std::vector<Instance> expand_instances(const Manifest& manifest, const ExpansionContext& context);

// Defaults for the context, for the CLI: the directory of the running executable; the source
// tree ($SHOAL_SOURCE_DIR, else the first parent of the executable holding
// deploy/cyclonedds-loopback.xml, else the tree this file was compiled from); and the DDS
// config ($CYCLONEDDS_URI, else file://<source_dir>/deploy/cyclonedds-loopback.xml).
std::filesystem::path default_bin_dir();
std::filesystem::path default_source_dir();
std::string default_dds_uri(const std::filesystem::path& source_dir);

}  // namespace shoal::deploy
