#pragma once
// docker-compose.yml from the same instances `shoal up` starts (expand_instances), so the two
// never drift apart: one compose service per instance, host networking (a container's `lo` is
// its own, DESIGN.md "DDS rules"), the instance's command and environment, its restart policy,
// and depends_on from the start order.
#include <filesystem>
#include <string>
#include <vector>

#include "shoal/deploy/instances.hpp"

namespace shoal::deploy {

struct ComposeOptions {
  std::string image = "shoal:bookworm";  // every service's image (deploy/Dockerfile)
  std::filesystem::path run_dir;         // bind-mounted at the same path when not empty
  std::filesystem::path manifest;        // named in the header comment
  // Binaries under bin_dir are written by name: the image has its build's bin on PATH.
  std::filesystem::path bin_dir;
  // When not empty, every service can build the image: build: {context, deploy/Dockerfile}.
  std::filesystem::path build_context;
};

// "no" → "no", on-failure with max_restarts N → "on-failure:N", always → "always".
std::string compose_restart(const RestartPolicy& policy);

// The compose file's text. `$` in commands and environment values is written as `$$`, so
// compose's own interpolation leaves them as they are; SHOAL_DOMAIN_ID is the one value it
// interpolates (${SHOAL_DOMAIN_ID:-<the instance's>}, so that `SHOAL_DOMAIN_ID=N docker-compose up`
// picks another domain). Besides the run dir, every absolute path in an
// instance's arguments that names an existing file outside it (a scenario) is mounted read-only
// at the same path, so command lines mean the same inside the container as outside.
std::string compose_yaml(const std::vector<Instance>& instances, const ComposeOptions& options);

}  // namespace shoal::deploy
