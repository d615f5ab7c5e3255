#include "shoal/deploy/supervisor.hpp"

#include <fcntl.h>
#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <spawn.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <iostream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <stdexcept>

#include "shoal/common/process_main.hpp"
#include "shoal/deploy/process_table.hpp"

extern char** environ;

namespace shoal::deploy {
namespace {

using Clock = std::chrono::steady_clock;

// The byte request_stop() writes to the self-pipe; signals write their number.
constexpr unsigned char kStopByte = 0;
constexpr int kForwardedSignals[] = {SIGCHLD, SIGINT, SIGTERM, SIGHUP};
constexpr double kKillWait_s = 5;  // after SIGKILL, how long to wait for the kernel to finish

std::atomic<int> g_signal_write_fd{-1};
std::atomic<bool> g_supervisor_running{false};

extern "C" void forward_signal_to_pipe(int signal_number) {
  const int saved_errno = errno;
  const int fd = g_signal_write_fd.load();
  if (fd >= 0) {
    const auto byte = static_cast<unsigned char>(signal_number);
    [[maybe_unused]] const auto written = ::write(fd, &byte, 1);
  }
  errno = saved_errno;
}

// While alive, SIGCHLD, SIGINT, SIGTERM and SIGHUP become bytes on the self-pipe. A handler
// (not signalfd) is used on purpose: it works whichever thread the kernel picks, so threads
// that other code starts in this process (DDS, tests) cannot swallow a signal.
class SignalForwarding {
 public:
  explicit SignalForwarding(int write_fd) {
    if (g_supervisor_running.exchange(true)) {
      throw std::logic_error("only one shoal::deploy::Supervisor may run at a time");
    }
    g_signal_write_fd = write_fd;
    struct sigaction action {};
    action.sa_handler = forward_signal_to_pipe;
    sigemptyset(&action.sa_mask);
    for (std::size_t i = 0; i < std::size(kForwardedSignals); ++i) {
      action.sa_flags = SA_RESTART | (kForwardedSignals[i] == SIGCHLD ? SA_NOCLDSTOP : 0);
      ::sigaction(kForwardedSignals[i], &action, &previous_[i]);
    }
    sigset_t unblock;
    sigemptyset(&unblock);
    for (const int signal_number : kForwardedSignals) sigaddset(&unblock, signal_number);
    ::pthread_sigmask(SIG_UNBLOCK, &unblock, &previous_mask_);
    // A closed stderr (`shoal up | head`) must not kill the supervisor and orphan the run.
    struct sigaction ignore {};
    ignore.sa_handler = SIG_IGN;
    sigemptyset(&ignore.sa_mask);
    ::sigaction(SIGPIPE, &ignore, &previous_sigpipe_);
  }
  ~SignalForwarding() {
    ::pthread_sigmask(SIG_SETMASK, &previous_mask_, nullptr);
    ::sigaction(SIGPIPE, &previous_sigpipe_, nullptr);
    for (std::size_t i = 0; i < std::size(kForwardedSignals); ++i) {
      ::sigaction(kForwardedSignals[i], &previous_[i], nullptr);
    }
    g_signal_write_fd = -1;
    g_supervisor_running = false;
  }
  SignalForwarding(const SignalForwarding&) = delete;
  SignalForwarding& operator=(const SignalForwarding&) = delete;

 private:
  struct sigaction previous_[std::size(kForwardedSignals)] {};
  struct sigaction previous_sigpipe_ {};
  sigset_t previous_mask_{};
};

Clock::duration seconds(double s) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}

double seconds_between(Clock::time_point from, Clock::time_point to) {
  return std::chrono::duration<double>(to - from).count();
}

std::string format_seconds(double value_s) {
  std::ostringstream text;
  text << value_s << " s";
  return text.str();
}

// The environment of a start: ours, with the instance's variables set on top.
std::vector<std::string> spawn_environment(const Instance& instance) {
  std::vector<std::string> result;
  std::set<std::string> overridden;
  for (const auto& [name, value] : instance.env) overridden.insert(name);
  for (char** entry = environ; entry && *entry; ++entry) {
    const std::string text(*entry);
    const auto equals = text.find('=');
    if (equals != std::string::npos && overridden.count(text.substr(0, equals))) continue;
    result.push_back(text);
  }
  for (const auto& [name, value] : instance.env) result.push_back(name + "=" + value);
  // Who the child must not outlive (process_main: a parent-death signal and a check).
  result.push_back(std::string(kSupervisorPidVariable) + "=" + std::to_string(::getpid()));
  return result;
}

std::vector<char*> c_strings(std::vector<std::string>& strings) {
  std::vector<char*> pointers;
  for (auto& text : strings) pointers.push_back(text.data());
  pointers.push_back(nullptr);
  return pointers;
}

bool restart_allowed(const RestartPolicy& policy, bool failed, int restarts_so_far) {
  if (restarts_so_far >= policy.max_restarts) return false;
  switch (policy.mode) {
    case RestartMode::no: return false;
    case RestartMode::on_failure: return failed;
    case RestartMode::always: return true;
  }
  return false;
}

// 0.1 s, 0.2 s, 0.4 s, ... at most 5 s: a crash loop does not spin.
double restart_backoff_s(int restarts_so_far) {
  return std::min(0.1 * std::pow(2.0, std::min(restarts_so_far, 10)), 5.0);
}

}  // namespace

std::string InstanceExit::describe() const {
  if (signal) {
    return "killed by signal " + std::to_string(*signal) + " (" + signal_name(*signal) + ")";
  }
  return "exited with status " + std::to_string(exit_code.value_or(-1));
}

struct Supervisor::Impl {
  // One instance and what the supervisor knows about it.
  struct Runtime {
    Instance spec;
    InstanceRecord record;
    Clock::time_point started;                 // latest start
    std::optional<Clock::time_point> start_at;  // a start (first or restart) is due then
    InstanceStatus last_end = InstanceStatus::pending;  // restored if a restart is cancelled
    std::string last_end_text;
    bool started_once = false;
  };

  Impl(std::vector<Instance> specs, SupervisorOptions supervisor_options)
      : options(std::move(supervisor_options)) {
    int fds[2];
    if (::pipe2(fds, O_CLOEXEC | O_NONBLOCK) != 0) {
      throw std::runtime_error(std::string("pipe2 failed: ") + std::strerror(errno));
    }
    pipe_read = fds[0];
    pipe_write = fds[1];
    options.run_dir = std::filesystem::absolute(options.run_dir).lexically_normal();
    // Start groups are runs of equal order (expand_instances() already sorts; callers may not).
    std::stable_sort(specs.begin(), specs.end(),
                     [](const Instance& a, const Instance& b) { return a.order < b.order; });
    for (auto& spec : specs) {
      Runtime runtime;
      runtime.record.name = spec.name;
      runtime.record.service = spec.service;
      runtime.record.replica = spec.replica;
      runtime.record.log = options.run_dir / "logs" / (spec.name + ".log");
      runtime.record.command = spec.launch_command();
      runtime.spec = std::move(spec);
      instances.push_back(std::move(runtime));
    }
    state.run_dir = options.run_dir;
    state.manifest = options.manifest;
    state.domain_id = options.domain_id;
    state.grace_period_s = options.grace_period_s;
  }

  ~Impl() {
    ::close(pipe_read);
    ::close(pipe_write);
  }

  std::ostream& out() { return options.report ? *options.report : std::cerr; }

  void report(const std::string& line) {
    out() << "shoal: " << line << std::endl;
  }

  // --- state file --------------------------------------------------------------------------

  void publish_state() {
    state.updated_at = unix_time_now();
    rusage self{};
    if (::getrusage(RUSAGE_SELF, &self) == 0) state.supervisor_max_rss_kb = self.ru_maxrss;
    state.instances.clear();
    for (const auto& runtime : instances) state.instances.push_back(runtime.record);
    {
      std::lock_guard<std::mutex> lock(published_mutex);
      published = state;
    }
    try {
      write_launcher_state(launcher_state_path(options.run_dir), state);
    } catch (const std::exception& e) {
      if (!state_write_failed) report(std::string(e.what()) + " (supervision goes on)");
      state_write_failed = true;
    }
  }

  // --- starting ----------------------------------------------------------------------------

  // Equal orders start together; each service waits its start_delay_s after its group is
  // released, and a group is released once the previous group has started.
  void schedule_first_starts(Clock::time_point now) {
    auto group_release = now;
    std::size_t i = 0;
    while (i < instances.size()) {
      const int order = instances[i].spec.order;
      double longest_delay_s = 0;
      for (; i < instances.size() && instances[i].spec.order == order; ++i) {
        const double delay_s = instances[i].spec.start_delay_s;
        instances[i].start_at = group_release + seconds(delay_s);
        longest_delay_s = std::max(longest_delay_s, delay_s);
      }
      group_release += seconds(longest_delay_s);
    }
  }

  void start_due(Clock::time_point now) {
    for (auto& runtime : instances) {
      if (runtime.start_at && *runtime.start_at <= now) {
        runtime.start_at.reset();
        start(runtime);
      }
    }
  }

  int open_log(Runtime& runtime) {
    std::filesystem::create_directories(runtime.record.log.parent_path());
    const int flags = O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC | (runtime.started_once ? 0 : O_TRUNC);
    const int fd = ::open(runtime.record.log.c_str(), flags, 0644);
    if (fd < 0) {
      throw std::runtime_error("cannot open the log " + runtime.record.log.string() + ": " +
                               std::strerror(errno));
    }
    if (runtime.started_once) {
      const std::string marker = "--- shoal: restart " + std::to_string(runtime.record.restarts) +
                                 " of " + std::to_string(runtime.spec.restart.max_restarts) +
                                 " (previous start " + runtime.last_end_text + ") ---\n";
      [[maybe_unused]] const auto written = ::write(fd, marker.data(), marker.size());
    }
    return fd;
  }

  // posix_spawn: a new process group (setpgid(0, 0)), default signal dispositions, an empty
  // signal mask, stdin from /dev/null, stdout and stderr to the log.
  int spawn(Runtime& runtime, int log_fd, pid_t& pid) {
    posix_spawn_file_actions_t actions;
    posix_spawnattr_t attributes;
    posix_spawn_file_actions_init(&actions);
    posix_spawnattr_init(&attributes);
    posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_adddup2(&actions, log_fd, STDOUT_FILENO);
    posix_spawn_file_actions_adddup2(&actions, log_fd, STDERR_FILENO);
    posix_spawnattr_setflags(&attributes,
                             POSIX_SPAWN_SETPGROUP | POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);
    posix_spawnattr_setpgroup(&attributes, 0);
    sigset_t empty;
    sigemptyset(&empty);
    posix_spawnattr_setsigmask(&attributes, &empty);
    sigset_t all;
    sigfillset(&all);
    sigdelset(&all, SIGKILL);
    sigdelset(&all, SIGSTOP);
    posix_spawnattr_setsigdefault(&attributes, &all);

    auto argv_strings = runtime.record.command;
    auto env_strings = spawn_environment(runtime.spec);
    auto argv = c_strings(argv_strings);
    auto envp = c_strings(env_strings);
    // On another host the program is the host's exec prefix (ssh, ip), looked up on PATH.
    const int error = runtime.spec.exec.empty()
                          ? ::posix_spawn(&pid, runtime.spec.binary.c_str(), &actions, &attributes, argv.data(), envp.data())
                          : ::posix_spawnp(&pid, argv[0], &actions, &attributes, argv.data(), envp.data());
    posix_spawnattr_destroy(&attributes);
    posix_spawn_file_actions_destroy(&actions);
    return error;
  }

  void start(Runtime& runtime) {
    const bool restart = runtime.started_once;
    if (restart) ++runtime.record.restarts;
    const int log_fd = open_log(runtime);
    pid_t pid = 0;
    const int error = spawn(runtime, log_fd, pid);
    ::close(log_fd);
    runtime.started_once = true;
    runtime.started = Clock::now();
    runtime.record.started_at = unix_time_now();
    runtime.record.ended_at.reset();
    runtime.record.exit_code.reset();
    runtime.record.signal.reset();
    if (error != 0) {
      report(runtime.record.name + " could not be started: " + runtime.spec.binary.string() +
             ": " + std::strerror(error));
      runtime.record.pid = 0;
      ended(runtime, 0, std::nullopt, /*usage=*/nullptr, /*failed_to_start=*/true);
      return;
    }
    runtime.record.pid = pid;
    runtime.record.pgid = pid;
    runtime.record.pgids.push_back(pid);
    if (const auto info = read_process(pid)) runtime.record.start_ticks = info->start_ticks;
    runtime.record.status = InstanceStatus::running;
    groups.insert(pid);
    report(runtime.record.name + " (pid " + std::to_string(pid) + ") " +
           (restart ? "restarted" : "started") + ", log " + runtime.record.log.string());
    publish_state();
  }

  // --- exits -------------------------------------------------------------------------------

  Runtime* find_running(pid_t pid) {
    for (auto& runtime : instances) {
      if (runtime.record.status == InstanceStatus::running && runtime.record.pid == pid) {
        return &runtime;
      }
    }
    return nullptr;
  }

  // Reaps every child that has ended, with its resource usage (wait4: the peak RSS). With
  // adopt_orphans every child of this process is ours (instances and re-parented orphans);
  // otherwise only the instances are waited for.
  void reap() {
    int status = 0;
    rusage usage{};
    if (options.adopt_orphans) {
      for (pid_t pid; (pid = ::wait4(-1, &status, WNOHANG, &usage)) > 0;) {
        if (Runtime* runtime = find_running(pid)) ended(*runtime, status, pid, &usage);
      }
      return;
    }
    for (auto& runtime : instances) {
      if (runtime.record.status != InstanceStatus::running) continue;
      if (::wait4(runtime.record.pid, &status, WNOHANG, &usage) == runtime.record.pid) {
        ended(runtime, status, runtime.record.pid, &usage);
      }
    }
  }

  // One start ended (or could not happen): record, report, apply the restart policy, tell
  // the observers. usage: what wait4 gave for a reaped start (nullptr when none ran).
  void ended(Runtime& runtime, int wait_status, std::optional<pid_t> pid, const rusage* usage,
             bool failed_to_start = false) {
    auto& record = runtime.record;
    InstanceExit exit;
    exit.instance = record.name;
    exit.pid = pid.value_or(0);
    exit.wall_time = std::chrono::system_clock::now();
    exit.run_time_s = seconds_between(runtime.started, Clock::now());
    exit.restarts = record.restarts;
    exit.during_teardown = stopping;
    if (failed_to_start) {
      exit.exit_code = 127;
      record.status = InstanceStatus::failed;
      record.exit_code = 127;
    } else if (WIFSIGNALED(wait_status)) {
      exit.signal = WTERMSIG(wait_status);
      record.status = InstanceStatus::killed;
      record.signal = exit.signal;
    } else {
      exit.exit_code = WEXITSTATUS(wait_status);
      record.status = InstanceStatus::exited;
      record.exit_code = exit.exit_code;
    }
    record.ended_at = unix_time_now();
    if (usage) {
      record.max_rss_kb = std::max(record.max_rss_kb.value_or(0L), usage->ru_maxrss);  // Linux: kB
      // exec keeps the spawning process's high-water mark in the child's ru_maxrss: only a figure
      // above our own peak is surely the child's own (launcher_state.hpp).
      rusage self{};
      record.max_rss_exact = ::getrusage(RUSAGE_SELF, &self) == 0 && *record.max_rss_kb > self.ru_maxrss;
    }
    runtime.last_end = record.status;
    runtime.last_end_text = failed_to_start ? "could not be started" : exit.describe();

    const bool failed = failed_to_start || exit.signal || exit.exit_code != 0;
    exit.will_restart = !stopping && restart_allowed(runtime.spec.restart, failed, record.restarts);

    if (failed_to_start) {
      // The line saying why was printed by start().
    } else {
      report(record.name + " (pid " + std::to_string(exit.pid) + ") " + exit.describe());
    }
    if (exit.will_restart) {
      const double backoff_s = restart_backoff_s(record.restarts);
      record.status = InstanceStatus::restarting;
      runtime.start_at = Clock::now() + seconds(backoff_s);
      report("restarting " + record.name + " in " + format_seconds(backoff_s) + " (restart " +
             std::to_string(record.restarts + 1) + " of " +
             std::to_string(runtime.spec.restart.max_restarts) + ", restart: " +
             restart_mode_name(runtime.spec.restart.mode) + ")");
    }
    publish_state();
    for (ExitObserver* observer : observers) {
      try {
        observer->on_exit(exit);
      } catch (const std::exception& e) {
        report("an exit observer failed on " + record.name + ": " + e.what());
      }
    }
  }

  // --- the event loop ----------------------------------------------------------------------

  // Reads what the signal handlers and request_stop() wrote; a stop request is remembered.
  void drain_pipe() {
    unsigned char bytes[64];
    for (ssize_t n; (n = ::read(pipe_read, bytes, sizeof bytes)) > 0;) {
      for (ssize_t i = 0; i < n; ++i) {
        if (bytes[i] == SIGCHLD) continue;  // reap() runs on every wake-up
        ++stop_requests;
        if (!stop_signal) stop_signal = bytes[i] == kStopByte ? SIGTERM : bytes[i];
      }
    }
  }

  // Sleeps until a signal, a stop request or the timeout; timeout_s < 0 waits for an event.
  void wait_for_event(double timeout_s) {
    pollfd fd{pipe_read, POLLIN, 0};
    const int timeout_ms = timeout_s < 0 ? -1 : static_cast<int>(std::ceil(timeout_s * 1000));
    ::poll(&fd, 1, timeout_ms);
  }

  bool anything_left() const {
    return std::any_of(instances.begin(), instances.end(), [](const Runtime& runtime) {
      return runtime.record.status == InstanceStatus::running || runtime.start_at.has_value();
    });
  }

  bool instance_running() const {
    return std::any_of(instances.begin(), instances.end(), [](const Runtime& runtime) {
      return runtime.record.status == InstanceStatus::running;
    });
  }

  bool all_started_once() const {
    return std::all_of(instances.begin(), instances.end(),
                       [](const Runtime& runtime) { return runtime.started_once; });
  }

  double seconds_to_next_start(Clock::time_point now) const {
    double next_s = -1;
    for (const auto& runtime : instances) {
      if (!runtime.start_at) continue;
      const double in_s = std::max(0.0, seconds_between(now, *runtime.start_at));
      next_s = next_s < 0 ? in_s : std::min(next_s, in_s);
    }
    return next_s;
  }

  void supervise(const std::function<void()>& on_all_started) {
    schedule_first_starts(Clock::now());
    bool announced = false;
    for (;;) {
      drain_pipe();
      if (stop_signal) return;
      reap();
      start_due(Clock::now());
      if (!announced && all_started_once()) {
        announced = true;
        state.phase = "running";
        publish_state();
        if (on_all_started) on_all_started();
      }
      if (!anything_left()) return;
      wait_for_event(seconds_to_next_start(Clock::now()));
    }
  }

  // --- teardown ----------------------------------------------------------------------------

  // Orphans re-parented to us (adopt_orphans) that left the instances' process groups.
  std::vector<pid_t> strays() const {
    std::vector<pid_t> result;
    if (!options.adopt_orphans) return result;
    const pid_t self = ::getpid();
    for (const auto& process : list_processes()) {
      if (process.ppid == self && process.state != 'Z' && !groups.count(process.pgid)) {
        result.push_back(process.pid);
      }
    }
    return result;
  }

  // Forgets process groups without a living member (zombies reaped elsewhere do not count).
  void prune_groups() {
    std::set<pid_t> candidates;
    for (const pid_t group : groups) {
      if (process_group_exists(group)) candidates.insert(group);
    }
    if (!candidates.empty()) {
      std::set<pid_t> living;
      for (const auto& process : list_processes()) {
        if (candidates.count(process.pgid) && process.state != 'Z') living.insert(process.pgid);
      }
      candidates = std::move(living);
    }
    groups = std::move(candidates);
  }

  void signal_everything(int signal_number) {
    for (const pid_t group : groups) ::kill(-group, signal_number);
    for (const pid_t stray : strays()) ::kill(stray, signal_number);
  }

  // Reaps until nothing of the run lives, the deadline passes, or (interruptible) another
  // stop request arrives. Grandchildren's deaths raise no SIGCHLD here, hence the short polls.
  bool wait_until_gone(Clock::time_point deadline, bool interruptible) {
    const int requests_before = stop_requests;
    for (;;) {
      drain_pipe();
      reap();
      prune_groups();
      // An instance killed between reap() and prune_groups() is a zombie that no group
      // counts any more; wait until it is reaped, so its exit is reported.
      if (groups.empty() && strays().empty() && !instance_running()) return true;
      const auto now = Clock::now();
      if (now >= deadline || (interruptible && stop_requests > requests_before)) return false;
      wait_for_event(std::min(0.02, seconds_between(now, deadline)));
    }
  }

  // " 1234 1240": the groups still alive, for messages.
  std::string group_list() const {
    std::ostringstream text;
    for (const pid_t group : groups) text << ' ' << group;
    return text.str();
  }

  void teardown() {
    stopping = true;
    for (auto& runtime : instances) {
      if (runtime.start_at) {
        runtime.start_at.reset();
        if (runtime.record.status == InstanceStatus::restarting) runtime.record.status = runtime.last_end;
      }
    }
    reap();
    prune_groups();
    if (groups.empty() && strays().empty() && !instance_running()) return;

    state.phase = "stopping";
    publish_state();
    report("stopping " + std::to_string(groups.size()) + " process group(s): SIGTERM, SIGKILL after " +
           format_seconds(options.grace_period_s));
    // SIGCONT after SIGTERM: a stopped process gets the SIGTERM only once it runs again.
    signal_everything(SIGTERM);
    signal_everything(SIGCONT);
    const auto grace = seconds(options.grace_period_s);
    if (wait_until_gone(Clock::now() + grace, /*interruptible=*/true)) return;

    report("SIGKILL to process group(s)" + group_list());
    signal_everything(SIGKILL);
    const auto kill_wait = seconds(kKillWait_s);
    if (wait_until_gone(Clock::now() + kill_wait, /*interruptible=*/false)) return;
    report("process group(s)" + group_list() + " still alive after SIGKILL");
  }

  int exit_code() const {
    if (stop_signal) return 128 + *stop_signal;
    const bool all_ok = std::all_of(instances.begin(), instances.end(), [](const Runtime& runtime) {
      return runtime.record.status == InstanceStatus::exited && runtime.record.exit_code == 0;
    });
    return all_ok ? 0 : 1;
  }

  int run(const std::function<void()>& on_all_started) {
    SignalForwarding forwarding(pipe_write);
    if (options.adopt_orphans) ::prctl(PR_SET_CHILD_SUBREAPER, 1);
    std::filesystem::create_directories(options.run_dir / "logs");
    state.supervisor_pid = ::getpid();
    if (const auto self = read_process(state.supervisor_pid)) {
      state.supervisor_start_ticks = self->start_ticks;
    }
    state.started_at = unix_time_now();
    state.phase = "starting";
    publish_state();
    try {
      supervise(on_all_started);
    } catch (...) {
      teardown();
      state.phase = "finished";
      publish_state();
      throw;
    }
    teardown();
    state.phase = "finished";
    state.exit_code = exit_code();
    publish_state();
    return *state.exit_code;
  }

  // Last resort for the destructor: no grace, nothing thrown.
  void kill_everything() noexcept {
    try {
      for (const pid_t group : groups) ::kill(-group, SIGKILL);
      for (auto& runtime : instances) {
        if (runtime.record.status == InstanceStatus::running) ::waitpid(runtime.record.pid, nullptr, 0);
      }
    } catch (...) {
    }
  }

  SupervisorOptions options;
  std::vector<Runtime> instances;
  std::vector<ExitObserver*> observers;
  int pipe_read = -1;
  int pipe_write = -1;
  LauncherState state;
  mutable std::mutex published_mutex;
  LauncherState published;
  bool state_write_failed = false;
  bool stopping = false;
  std::optional<int> stop_signal;
  int stop_requests = 0;
  std::set<pid_t> groups;  // process groups of the run that may still have members
};

Supervisor::Supervisor(std::vector<Instance> instances, SupervisorOptions options)
    : impl_(std::make_unique<Impl>(std::move(instances), std::move(options))) {}

Supervisor::~Supervisor() { impl_->kill_everything(); }

void Supervisor::add_observer(ExitObserver& observer) { impl_->observers.push_back(&observer); }

int Supervisor::run(const std::function<void()>& on_all_started) { return impl_->run(on_all_started); }

void Supervisor::request_stop() {
  const unsigned char byte = kStopByte;
  [[maybe_unused]] const auto written = ::write(impl_->pipe_write, &byte, 1);
}

LauncherState Supervisor::state() const {
  std::lock_guard<std::mutex> lock(impl_->published_mutex);
  return impl_->published;
}

}  // namespace shoal::deploy
