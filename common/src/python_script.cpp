#include "shoal/common/python_script.hpp"

#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <stdexcept>
#include <string_view>

extern char** environ;

namespace shoal {
namespace {

// The caller's environment less what points Python at another installation.
std::vector<std::string> isolated_environment() {
  constexpr std::array<std::string_view, 3> kDropped{"PYTHONHOME=", "PYTHONPATH=", "VIRTUAL_ENV="};
  std::vector<std::string> out;
  for (char** entry = environ; *entry != nullptr; ++entry) {
    const std::string_view variable(*entry);
    bool dropped = false;
    for (const std::string_view prefix : kDropped) dropped = dropped || variable.starts_with(prefix);
    if (!dropped) out.emplace_back(variable);
  }
  return out;
}

std::vector<char*> c_strings(std::vector<std::string>& strings) {
  std::vector<char*> out;
  for (std::string& s : strings) out.push_back(s.data());
  out.push_back(nullptr);
  return out;
}

}  // namespace

int run_python_script(const std::filesystem::path& script, const std::vector<std::string>& args) {
  // Everything exec needs is built before fork: the child of a threaded process may only make
  // async-signal-safe calls.
  std::vector<std::string> argv_strings{kPythonInterpreter, "-I", script.string()};
  argv_strings.insert(argv_strings.end(), args.begin(), args.end());
  std::vector<std::string> env_strings = isolated_environment();
  const std::vector<char*> argv = c_strings(argv_strings);
  const std::vector<char*> envp = c_strings(env_strings);

  std::cout.flush();
  std::cerr.flush();
  const pid_t parent = ::getpid();
  const pid_t child = ::fork();
  if (child < 0) throw std::runtime_error(std::string("fork for ") + script.string() + ": " + std::strerror(errno));
  if (child == 0) {
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(127);  // the parent died before prctl
    ::execve(kPythonInterpreter, argv.data(), envp.data());
    static constexpr char kFailed[] = "shoal: cannot exec /usr/bin/python3\n";
    [[maybe_unused]] const auto written = ::write(STDERR_FILENO, kFailed, sizeof kFailed - 1);
    ::_exit(127);
  }
  int status = 0;
  while (::waitpid(child, &status, 0) < 0) {
    if (errno != EINTR) return 127;
  }
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 127;
}

}  // namespace shoal
