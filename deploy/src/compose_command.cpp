// `shoal compose`: docker-compose.yml from the same expansion `shoal up` uses.
#include <fstream>
#include <iostream>

#include "shoal/deploy/commands.hpp"
#include "shoal/deploy/compose.hpp"

namespace shoal::deploy {

// DOMAIN_ID when --domain is not given: compose only writes a file, so no domain is leased.
constexpr int kComposeDefaultDomainId = 1;

int run_compose(const ComposeCommandOptions& options) {
  const auto expanded = load_and_expand(options.manifest,
                                        options.manifest.domain_id.value_or(kComposeDefaultDomainId),
                                        /*require_binaries=*/false);
  ComposeOptions compose;
  compose.image = options.image;
  compose.run_dir = expanded.context.run_dir;
  compose.manifest = options.manifest.manifest;
  const std::string text = compose_yaml(expanded.instances, compose);
  if (options.output == "-") {
    std::cout << text;
    return 0;
  }
  std::ofstream out(options.output, std::ios::binary | std::ios::trunc);
  out << text;
  out.close();
  if (!out) throw std::runtime_error("cannot write " + options.output.string());
  std::cerr << "shoal: wrote " << expanded.instances.size() << " service(s) to "
            << options.output.string() << std::endl;
  return 0;
}

Subcommand add_compose_command(CLI::App& app) {
  auto options = std::make_shared<ComposeCommandOptions>();
  CLI::App* command = app.add_subcommand(
      "compose", "write a docker-compose.yml of the manifest's instances (network_mode: host)");
  add_manifest_options(*command, options->manifest, std::to_string(kComposeDefaultDomainId));
  command->add_option("-o,--output", options->output, "compose file to write, - for stdout")
      ->capture_default_str();
  command->add_option("--image", options->image, "image of every service")->capture_default_str();
  return {command, [options] { return run_compose(*options); }};
}

}  // namespace shoal::deploy
