#include "shoal/deploy/process_table.hpp"

#include <signal.h>
#include <string.h>
#include <sys/wait.h>

#include <cerrno>
#include <charconv>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

namespace shoal::deploy {
namespace {

// A /proc file's whole text, or "" when it cannot be read. A process that ends between the open
// and the read makes read(2) fail with ESRCH, which libstdc++'s filebuf throws from underflow
// even through istreambuf_iterator: once, that ended `shoal up`'s teardown with "basic_filebuf::
// underflow error reading the file: No such process" (sanitizer pass, launcher_cli_test). A
// process gone is a process whose file is not there.
std::string read_whole(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return {};
  try {
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  } catch (const std::ios_base::failure&) {
    return {};
  }
}

}  // namespace

std::optional<ProcessInfo> read_process(pid_t pid) {
  if (pid <= 0) return std::nullopt;
  const std::string stat = read_whole("/proc/" + std::to_string(pid) + "/stat");
  // "pid (comm) state ppid pgrp session tty_nr tpgid flags minflt cminflt majflt cmajflt
  //  utime stime cutime cstime priority nice num_threads itrealvalue starttime ..."
  // comm may hold spaces and parentheses, so the fields start after the last ')'.
  const auto close = stat.rfind(')');
  if (close == std::string::npos) return std::nullopt;
  std::istringstream fields(stat.substr(close + 1));
  ProcessInfo info;
  info.pid = pid;
  long long skipped = 0;
  fields >> info.state >> info.ppid >> info.pgid;
  for (int i = 0; i < 16 && fields; ++i) fields >> skipped;  // session .. itrealvalue
  fields >> info.start_ticks;
  if (!fields) return std::nullopt;
  return info;
}

std::vector<ProcessInfo> list_processes() {
  std::vector<ProcessInfo> processes;
  std::error_code error;
  for (const auto& entry : std::filesystem::directory_iterator("/proc", error)) {
    const std::string name = entry.path().filename().string();
    pid_t pid = 0;
    const auto [end, ec] = std::from_chars(name.data(), name.data() + name.size(), pid);
    if (ec != std::errc() || end != name.data() + name.size()) continue;
    if (auto info = read_process(pid)) processes.push_back(*info);
  }
  return processes;
}

bool process_alive(pid_t pid) {
  const auto info = read_process(pid);
  return info && info->state != 'Z' && info->state != 'X';
}

bool same_process_alive(pid_t pid, std::uint64_t start_ticks) {
  const auto info = read_process(pid);
  return info && info->state != 'Z' && info->state != 'X' && info->start_ticks == start_ticks;
}

bool process_group_exists(pid_t pgid) {
  if (pgid <= 1) return false;
  return ::kill(-pgid, 0) == 0 || errno == EPERM;
}

std::vector<pid_t> process_group_members(pid_t pgid) {
  std::vector<pid_t> members;
  if (pgid <= 1) return members;
  for (const auto& process : list_processes()) {
    if (process.pgid == pgid && process.state != 'Z' && process.state != 'X') {
      members.push_back(process.pid);
    }
  }
  return members;
}

std::optional<std::string> process_environment_value(pid_t pid, const std::string& key) {
  // /proc/<pid>/environ is NUL-separated KEY=VALUE entries.
  const std::string environ = read_whole("/proc/" + std::to_string(pid) + "/environ");
  const std::string prefix = key + "=";
  std::size_t start = 0;
  while (start < environ.size()) {
    auto end = environ.find('\0', start);
    if (end == std::string::npos) end = environ.size();
    if (environ.compare(start, prefix.size(), prefix) == 0) {
      return environ.substr(start + prefix.size(), end - start - prefix.size());
    }
    start = end + 1;
  }
  return std::nullopt;
}

std::string signal_name(int signal_number) {
  if (const char* abbreviation = ::sigabbrev_np(signal_number)) {
    return std::string("SIG") + abbreviation;
  }
  return "signal " + std::to_string(signal_number);
}

std::string describe_wait_status(int wait_status) {
  if (WIFEXITED(wait_status)) {
    return "exited with status " + std::to_string(WEXITSTATUS(wait_status));
  }
  if (WIFSIGNALED(wait_status)) {
    const int signal_number = WTERMSIG(wait_status);
    std::string text = "killed by signal " + std::to_string(signal_number) + " (" +
                       signal_name(signal_number) + ")";
    if (WCOREDUMP(wait_status)) text += " (core dumped)";
    return text;
  }
  return "changed state (wait status " + std::to_string(wait_status) + ")";
}

}  // namespace shoal::deploy
