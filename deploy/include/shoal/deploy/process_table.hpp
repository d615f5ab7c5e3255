#pragma once
// What the launcher needs to know about processes it did not necessarily start: the kernel's
// process table under /proc (state, parent, process group, start time), signal names and the
// one wording of how a process ended. Linux only.
#include <sys/types.h>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace shoal::deploy {

// One line of /proc/<pid>/stat, the fields the launcher uses.
struct ProcessInfo {
  pid_t pid = 0;
  char state = '?';              // R, S, D, T (stopped), Z (zombie), ...
  pid_t ppid = 0;
  pid_t pgid = 0;
  std::uint64_t start_ticks = 0;  // start time since boot in clock ticks; tells a reused pid apart
};

// The process, or nothing when it does not exist (or has gone while being read).
std::optional<ProcessInfo> read_process(pid_t pid);

// Every process currently in /proc.
std::vector<ProcessInfo> list_processes();

// True when the process exists and is not a zombie.
bool process_alive(pid_t pid);

// True when the process exists, is not a zombie and started at start_ticks (the same process,
// not a reused pid).
bool same_process_alive(pid_t pid, std::uint64_t start_ticks);

// True while any process (zombies included) is in the process group: kill(-pgid, 0).
bool process_group_exists(pid_t pgid);

// The living (non-zombie) members of a process group.
std::vector<pid_t> process_group_members(pid_t pgid);

// The value of KEY in the process's initial environment, or nothing when unset or unreadable.
std::optional<std::string> process_environment_value(pid_t pid, const std::string& key);

// "SIGKILL" for 9; "signal 64" for one without a name.
std::string signal_name(int signal_number);

// How a process ended, from a waitpid status: "exited with status 0" or
// "killed by signal 9 (SIGKILL)" (with " (core dumped)" when it dumped core).
std::string describe_wait_status(int wait_status);

}  // namespace shoal::deploy
