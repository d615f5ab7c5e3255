#pragma once
// What the eval-potentials tests share: a valid input, and running the diagnostic in-process
// (the library function) or as the built binary with the text on its stdin.
#include <nlohmann/json.hpp>
#include <sys/wait.h>

#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "shoal/vehicle/eval_potentials.hpp"
#include "test_support.hpp"

namespace shoal::vehicle::test_support {

// eq. 24's parameters with WS_min = 0.3 m, and a state where every term but arm collision
// is active for one of its points and idle for another (the hand computation is in
// eval_potentials_test.cpp).
inline nlohmann::json valid_input() {
  return nlohmann::json::parse(R"({
    "params": {"R": 5, "ks": 10, "kp": 0.1, "dc": 2, "kc": 1.5, "ws_min": 0.3, "ws_max": 0.8,
               "kws": 99.5, "kra": 100.5, "d_o": 16, "k_o": 10},
    "state": {"self": [0, 0, 0], "goal": [8, 0, 0], "peers": [[0, 1, 0], [0, 0, 20]],
              "arm_base": [0.5, 0, 0], "ee": [1.5, 0, 0], "obstacles": [[0, 0, 10], [30, 0, 0]]}
  })");
}

struct EvalRun {
  int exit_code = -1;      // the exit status, or 128 + signal when killed by one
  bool signalled = false;  // killed by a signal (a crash)
  std::string out;
  std::string err;
};

inline EvalRun run_in_process(const std::string& text) {
  std::istringstream in(text);
  std::ostringstream out;
  std::ostringstream err;
  EvalRun run;
  run.exit_code = run_eval_potentials(in, out, err);
  run.out = out.str();
  run.err = err.str();
  return run;
}

// Runs bin/shoal-vehicle with `args` (plain words, no quotes) and `text` on stdin.
inline EvalRun run_binary(const std::vector<std::string>& args, const std::string& text) {
  const shoal::test::TempDir dir;
  const auto input = dir.write("stdin", text);
  const auto errors = dir.path() / "stderr";
  // Appended piece by piece: GCC 12 warns falsely (-Wrestrict) on "'" + std::string.
  const auto quoted = [](std::string& to, const std::string& word) {
    to.append(1, '\'').append(word).append(1, '\'');
  };
  std::string command;
  quoted(command, (shoal::test::binary_dir() / "bin/shoal-vehicle").string());
  for (const std::string& arg : args) quoted(command.append(1, ' '), arg);
  quoted(command.append(" < "), input.string());
  quoted(command.append(" 2> "), errors.string());
  EvalRun run;
  FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) {
    ADD_FAILURE() << "popen failed: " << command;
    return run;
  }
  char buffer[4096];
  for (std::size_t n; (n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0;) run.out.append(buffer, n);
  const int status = ::pclose(pipe);
  if (WIFEXITED(status)) {
    run.exit_code = WEXITSTATUS(status);
    // The shell reports a child killed by a signal as 128 + signal.
    run.signalled = run.exit_code > 128;
  } else if (WIFSIGNALED(status)) {
    run.exit_code = 128 + WTERMSIG(status);
    run.signalled = true;
  }
  run.err = shoal::test::read_file(errors);
  return run;
}

}  // namespace shoal::vehicle::test_support
