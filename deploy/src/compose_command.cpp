// `shoal compose`: docker-compose.yml from the same expansion `shoal up` uses.
#include <fstream>
#include <iostream>

#include "shoal/deploy/commands.hpp"
#include "shoal/deploy/compose.hpp"
#include "shoal/common/run_folder.hpp"

namespace shoal::deploy {

// DOMAIN_ID when --domain is not given: compose only writes a file, so no domain is leased.
constexpr int kComposeDefaultDomainId = 1;

namespace {

// What the compose file takes that the user did not say (issue 34, friction 8: it was silent).
void say_what_compose_assumed(const ComposeCommandOptions& options, const ExpansionContext& context) {
  if (!options.manifest.domain_id) {
    std::cerr << "shoal: no --domain: the services run on $SHOAL_DOMAIN_ID when `docker compose up` sees it, "
              << "else on domain " << kComposeDefaultDomainId << std::endl;
  }
  std::cerr << "shoal: the image's build context is this checkout, " << context.source_dir.string()
            << " (an absolute path: the compose file builds on this machine)" << std::endl;
}

}  // namespace

int run_compose(const ComposeCommandOptions& options) {
  auto expanded = load_and_expand(options.manifest, options.manifest.domain_id.value_or(kComposeDefaultDomainId),
                                  /*require_binaries=*/false);
  const ExpansionContext& context = expanded.context;
  // The DDS configs go in the run dir, which every service mounts at the same path: the
  // loopback one (for instances on the default) and, with hosts, each host's.
  std::filesystem::create_directories(context.run_dir / "dds");
  const std::filesystem::path loopback = context.run_dir / "dds" / "loopback.xml";
  std::filesystem::copy_file(context.source_dir / "deploy" / "cyclonedds-loopback.xml", loopback,
                             std::filesystem::copy_options::overwrite_existing);
  write_host_dds_configs(expanded.manifest.hosts, context.run_dir);
  for (Instance& instance : expanded.instances) {
    for (auto& [name, value] : instance.env) {
      if (name == "CYCLONEDDS_URI" && value == context.dds_uri) value = "file://" + loopback.string();
    }
  }
  ComposeOptions compose;
  compose.image = options.image;
  compose.run_dir = context.run_dir;
  compose.manifest = options.manifest.manifest;
  compose.bin_dir = expanded.manifest.bin_dir.value_or(context.bin_dir);
  compose.build_context = context.source_dir;
  const std::string text = compose_yaml(expanded.instances, compose);
  if (options.output == "-") {
    std::cout << text;
    say_what_compose_assumed(options, context);
    return 0;
  }
  write_file_atomically(options.output, text);
  say_what_compose_assumed(options, context);
  std::cerr << "shoal: wrote " << expanded.instances.size() << " service(s) to " << options.output.string()
            << " (image " << options.image << ", built from " << (context.source_dir / "deploy" / "Dockerfile").string()
            << "; DDS configs in " << (context.run_dir / "dds").string() << ")" << std::endl;
  return 0;
}

Subcommand add_compose_command(CLI::App& app) {
  auto options = std::make_shared<ComposeCommandOptions>();
  CLI::App* command = app.add_subcommand(
      "compose", "write a docker-compose.yml of the manifest's instances (image from deploy/Dockerfile, "
                 "network_mode: host)");
  add_manifest_options(*command, options->manifest, std::to_string(kComposeDefaultDomainId));
  command->add_option("-o,--output", options->output, "compose file to write, - for stdout")
      ->capture_default_str();
  command->add_option("--image", options->image, "image of every service")->capture_default_str();
  return {command, [options] { return run_compose(*options); }};
}

}  // namespace shoal::deploy
