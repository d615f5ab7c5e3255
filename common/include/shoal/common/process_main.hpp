#pragma once
// The main() of every swarm process (shoal-physics, shoal-comms, shoal-rosv, shoal-vehicle):
// the same options, the same exit codes, the same order of refusal.
//
//   PROGRAM --scenario FILE [--set KEY=VALUE ...] [--domain N --run-dir DIR --name NAME
//           --watchdog-s S] [the process's own options]
//
// Exit codes: 0 the run ended, kExitInvalidInput (2) bad options or a bad scenario (one line on
// stderr, nothing started), kExitRuntimeFailure (1) the run failed (logged). The watchdog is the
// scenario's run.watchdog_s unless --watchdog-s says otherwise.
#include <CLI/CLI.hpp>

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "shoal/common/exit_codes.hpp"
#include "shoal/common/process_options.hpp"
#include "shoal/common/scenario.hpp"

namespace shoal {

struct ProcessMainSpec {
  // "shoal-physics": the prefix of its messages
  std::string program{};
  // one line for --help
  std::string description{};
  // the instance name without --name or SHOAL_INSTANCE ("" lets `run` choose one)
  std::string default_name{};
  // adds the process's own options and subcommands (may be empty)
  std::function<void(CLI::App&)> add_options{};
  // after parsing, before the scenario: a subcommand that runs alone returns its exit code
  std::function<std::optional<int>()> subcommand{};
  // the process's own checks of its options against the scenario, and its defaults that depend
  // on them (e.g. the instance name); throws CLI::Error or ConfigError to refuse (exit 2)
  std::function<void(struct ProcessContext&)> prepare{};
};

struct ProcessContext {
  ProcessOptions process;  // watchdog_s resolved
  Scenario scenario;       // loaded with the --set overrides
};

// The environment variable with the pid of the supervisor that started this process (set by
// deploy/supervisor.cpp for every child it starts).
inline constexpr const char* kSupervisorPidVariable = "SHOAL_SUPERVISOR_PID";

// A process started by a supervisor dies with it: SIGTERM when the supervisor dies (a parent-
// death signal), and an exit at once when it is already gone (it died before the signal was
// asked for). Nothing without kSupervisorPidVariable. Returns false when the supervisor is gone.
bool die_with_supervisor();

// Dies with its supervisor (die_with_supervisor), parses, loads and validates (exit 2 on any
// refusal), starts logging, then returns `run`'s
// exit code; an exception out of `run` is logged and gives kExitRuntimeFailure.
int process_main(int argc, const char* const* argv, const ProcessMainSpec& spec,
                 const std::function<int(const ProcessContext&)>& run);

}  // namespace shoal
