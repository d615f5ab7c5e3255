#include "shoal/common/process_options.hpp"

#include <cstdlib>
#include <exception>

#include "shoal/common/domain_allocator.hpp"
#include "shoal/common/scenario.hpp"

namespace shoal {
namespace {

std::string env_or(const char* key, const std::string& fallback) {
  const char* value = std::getenv(key);
  return value != nullptr && *value != '\0' ? value : fallback;
}

}  // namespace

void add_process_options(CLI::App& app, ProcessOptions& options, const std::string& default_name) {
  // A SHOAL_DOMAIN_ID that is not a number leaves 0, which the check below refuses by name.
  try {
    options.domain_id = static_cast<uint32_t>(std::stoul(env_or("SHOAL_DOMAIN_ID", "0")));
  } catch (const std::exception&) {
    options.domain_id = 0;
  }
  options.run_dir = env_or("SHOAL_RUN_DIR", ".");
  options.name = env_or("SHOAL_INSTANCE", default_name);
  app.add_option("--domain", options.domain_id, "DDS domain id of the run (default: $SHOAL_DOMAIN_ID)")
      ->check(CLI::Range(kFirstDomainId, kLastDomainId));
  app.add_option("--run-dir", options.run_dir, "run folder for records and logs (default: $SHOAL_RUN_DIR)");
  app.add_option("--name", options.name, "instance name (default: $SHOAL_INSTANCE)");
  app.add_option("--watchdog-s", options.watchdog_s, "abort after this long without progress [s]")
      ->check(CLI::PositiveNumber)
      ->check(CLI::Range(0.0, kMaxWatchdogS));  // its nanoseconds must fit (scenario.hpp)
  // A subcommand (a diagnostic of the same binary) runs without a swarm: no domain needed.
  app.final_callback([&options, &app] {
    if (!app.get_subcommands().empty()) return;
    if (options.domain_id < kFirstDomainId || options.domain_id > kLastDomainId) {
      throw CLI::ValidationError("--domain", "a DDS domain id from 1 to 232 is required (or SHOAL_DOMAIN_ID)");
    }
  });
}

}  // namespace shoal
