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
  std::string image = "shoal:latest";  // every service's image
  std::filesystem::path run_dir;       // bind-mounted at the same path when not empty
  std::filesystem::path manifest;      // named in the header comment
};

// "no" → "no", on-failure with max_restarts N → "on-failure:N", always → "always".
std::string compose_restart(const RestartPolicy& policy);

// The compose file's text. `$` in commands and environment values is written as `$$`, so
// compose's own interpolation leaves them as they are.
std::string compose_yaml(const std::vector<Instance>& instances, const ComposeOptions& options);

}  // namespace shoal::deploy
