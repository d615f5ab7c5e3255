#pragma once
// The options every shoal process takes, with the launcher's environment as defaults:
// --domain (SHOAL_DOMAIN_ID), --run-dir (SHOAL_RUN_DIR), --name (SHOAL_INSTANCE).
#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <string>

namespace shoal {

struct ProcessOptions {
  uint32_t domain_id = 0;              // DDS domain of the run, 1..232
  std::filesystem::path run_dir;       // where records and logs go
  std::string name;                    // instance name, as in Ready and ProcessExit
  double watchdog_s = 60;              // no progress for this long aborts the run

  // watchdog_s as the barrier's and the gate's timeout type
  std::chrono::nanoseconds watchdog() const {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(watchdog_s));
  }
};

// Adds the options to app; default_name is used when neither --name nor SHOAL_INSTANCE is set.
void add_process_options(CLI::App& app, ProcessOptions& options, const std::string& default_name);

}  // namespace shoal
