// The command-line plumbing shared by the subcommands: running the parsed one with the
// launcher's exit codes, and the options of the commands that expand a manifest.
#include <iostream>
#include <regex>
#include <set>

#include "shoal/common/domain_allocator.hpp"
#include "shoal/deploy/commands.hpp"
#include "shoal/deploy/manifest.hpp"

namespace shoal::deploy {

int run_cli(CLI::App& app, const std::vector<Subcommand>& subcommands, int argc, char** argv) {
  app.require_subcommand(1);
  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {
    return app.exit(e);  // --help
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  }
  for (const auto& subcommand : subcommands) {
    if (!subcommand.cli->parsed()) continue;
    try {
      return subcommand.run();
    } catch (const ConfigError& e) {
      std::cerr << "shoal: error: " << e.what() << std::endl;
      return 2;
    } catch (const UsageError& e) {
      std::cerr << "shoal: error: " << e.what() << std::endl;
      return 2;
    } catch (const std::exception& e) {
      std::cerr << "shoal: error: " << e.what() << std::endl;
      return 1;
    }
  }
  return 2;  // unreachable with require_subcommand(1)
}

void add_manifest_options(CLI::App& command, ManifestOptions& options,
                          const std::string& domain_default) {
  command.add_option("-f,--file", options.manifest, "deployment manifest (YAML)")->required();
  command.add_option("--run-dir", options.run_dir, "run folder: logs, state, ${RUN_DIR}")
      ->capture_default_str();
  command.add_option("--domain", options.domain_id,
                     "DDS domain id 1..232, ${DOMAIN_ID} (default: " + domain_default + ")")
      ->check(CLI::Range(static_cast<int>(kFirstDomainId), static_cast<int>(kLastDomainId)));
  command.add_option("--seed", options.seed, "${SEED}")->capture_default_str();
  command.add_option("--var", options.vars, "KEY=VALUE for ${KEY} in args and env (repeatable)");
  command.add_option("--bin-dir", options.bin_dir,
                     "where relative binaries are (default: the manifest's bin_dir, else the "
                     "directory of shoal)");
  command.add_option("--source-dir", options.source_dir,
                     "the shoal source tree, ${SOURCE_DIR} (default: $SHOAL_SOURCE_DIR, else "
                     "found from shoal's location)");
}

ExpansionContext make_expansion_context(const ManifestOptions& options, int domain_id) {
  static const std::regex key_pattern("[A-Za-z_][A-Za-z0-9_]*");
  const auto& builtins = builtin_variable_names();
  ExpansionContext context;
  for (const auto& assignment : options.vars) {
    const auto equals = assignment.find('=');
    const std::string key = assignment.substr(0, equals);
    if (equals == std::string::npos || !std::regex_match(key, key_pattern)) {
      throw UsageError("--var " + assignment + ": expected KEY=VALUE with KEY of letters, "
                       "digits and '_'");
    }
    if (std::find(builtins.begin(), builtins.end(), key) != builtins.end()) {
      throw UsageError("--var " + assignment + ": ${" + key +
                       "} is set by shoal (use --domain, --run-dir, --seed or --source-dir)");
    }
    if (!context.vars.emplace(key, assignment.substr(equals + 1)).second) {
      throw UsageError("--var " + assignment + ": " + key + " is given twice");
    }
  }
  context.domain_id = domain_id;
  context.run_dir = std::filesystem::absolute(options.run_dir).lexically_normal();
  context.seed = options.seed;
  context.source_dir = options.source_dir.empty()
                           ? default_source_dir()
                           : std::filesystem::absolute(options.source_dir).lexically_normal();
  context.bin_dir = default_bin_dir();
  context.dds_uri = default_dds_uri(context.source_dir);
  return context;
}

ExpandedManifest load_and_expand(const ManifestOptions& options, int domain_id,
                                 bool require_binaries) {
  ExpandedManifest result;
  result.manifest = load_manifest(options.manifest);
  if (!options.bin_dir.empty()) {
    result.manifest.bin_dir = std::filesystem::absolute(options.bin_dir).lexically_normal();
  }
  result.context = make_expansion_context(options, domain_id);
  result.context.require_binaries = require_binaries;
  result.instances = expand_instances(result.manifest, result.context);
  return result;
}

}  // namespace shoal::deploy
