// The supervisor in-process: exits reported at once to the observers, restart policies, start
// order, and a teardown that leaves no process behind (stopped ones and grandchildren too).
#include "shoal/deploy/supervisor.hpp"

#include <gtest/gtest.h>

#include <signal.h>
#include <sys/stat.h>

#include <chrono>
#include <condition_variable>
#include <fstream>
#include <future>
#include <mutex>
#include <sstream>
#include <thread>

#include "test_support.hpp"

namespace shoal::deploy {
namespace {

using namespace std::chrono_literals;
using shoal::test::ShoalTest;
using shoal::test::TempDir;
using shoal::test::eventually;
using Clock = std::chrono::steady_clock;

bool gone(pid_t pid) { return !shoal::test::process_alive(pid); }

// Records every exit, with when it was seen.
class RecordingObserver : public ExitObserver {
 public:
  void on_exit(const InstanceExit& exit) override {
    std::lock_guard<std::mutex> lock(mutex_);
    exits_.push_back(exit);
    seen_at_.push_back(Clock::now());
    changed_.notify_all();
  }
  // Waits for the first exit of `instance`; its moment of observation in `seen_at`.
  std::optional<InstanceExit> wait_for(const std::string& instance, std::chrono::milliseconds timeout,
                                       Clock::time_point* seen_at = nullptr) {
    std::unique_lock<std::mutex> lock(mutex_);
    std::optional<InstanceExit> found;
    changed_.wait_for(lock, timeout, [&] {
      for (std::size_t i = 0; i < exits_.size(); ++i) {
        if (exits_[i].instance == instance) {
          found = exits_[i];
          if (seen_at) *seen_at = seen_at_[i];
          return true;
        }
      }
      return false;
    });
    return found;
  }
  std::vector<InstanceExit> exits() {
    std::lock_guard<std::mutex> lock(mutex_);
    return exits_;
  }

 private:
  std::mutex mutex_;
  std::condition_variable changed_;
  std::vector<InstanceExit> exits_;
  std::vector<Clock::time_point> seen_at_;
};

// A supervisor of an inline manifest, running on its own thread; stopped and joined at the end.
class SupervisorRun {
 public:
  SupervisorRun(const std::string& manifest, const std::filesystem::path& run_dir,
                double grace_period_s = 1.0) {
    ExpansionContext context;
    context.run_dir = run_dir;
    context.domain_id = 3;
    context.bin_dir = "/bin";
    instances_ = expand_instances(parse_manifest(manifest, "test.yaml"), context);
    SupervisorOptions options;
    options.run_dir = run_dir;
    options.grace_period_s = grace_period_s;
    options.report = &report_;
    supervisor_ = std::make_unique<Supervisor>(instances_, options);
    supervisor_->add_observer(observer_);
  }
  ~SupervisorRun() { stop_and_join(); }

  void start() {
    thread_ = std::thread([this] { exit_code_.set_value(supervisor_->run()); });
  }
  // The exit code once run() returns, or nothing after `timeout`.
  std::optional<int> wait_exit(std::chrono::milliseconds timeout) {
    if (!thread_.joinable()) return std::nullopt;
    auto future = exit_code_.get_future();
    if (future.wait_for(timeout) != std::future_status::ready) return std::nullopt;
    thread_.join();
    return future.get();
  }
  void stop_and_join() {
    if (!thread_.joinable()) return;
    supervisor_->request_stop();
    thread_.join();
  }

  // The instance's record once it is running (pid known).
  InstanceRecord running(const std::string& name) {
    InstanceRecord found;
    eventually([&] {
      for (const auto& record : supervisor_->state().instances) {
        if (record.name == name && record.status == InstanceStatus::running) {
          found = record;
          return true;
        }
      }
      return false;
    });
    return found;
  }
  InstanceRecord record(const std::string& name) {
    for (const auto& record : supervisor_->state().instances) {
      if (record.name == name) return record;
    }
    return {};
  }

  Supervisor& supervisor() { return *supervisor_; }
  RecordingObserver& observer() { return observer_; }
  // Only after run() has returned: the report stream is written by the supervisor's thread.
  std::string report() const { return report_.str(); }

 private:
  std::vector<Instance> instances_;
  std::ostringstream report_;
  RecordingObserver observer_;
  std::unique_ptr<Supervisor> supervisor_;
  std::promise<int> exit_code_;
  std::thread thread_;
};

class SupervisorTest : public ShoalTest {
 protected:
  TempDir dir_;
};

TEST_F(SupervisorTest, SigkilledInstanceIsReportedWithinTwoSeconds) {
  SupervisorRun run(R"(
services:
  - {name: follower, binary: /bin/sleep, args: ["30"], replicas: 2}
)",
                    dir_.path());
  run.start();
  const auto victim = run.running("follower-1");
  ASSERT_GT(victim.pid, 0);
  run.running("follower-0");

  const auto killed_at = Clock::now();
  ASSERT_EQ(::kill(victim.pid, SIGKILL), 0);
  Clock::time_point seen_at;
  const auto exit = run.observer().wait_for("follower-1", 2000ms, &seen_at);
  ASSERT_TRUE(exit) << "no exit observed within 2 s";
  EXPECT_LT(seen_at - killed_at, 2s);
  EXPECT_LT(seen_at - killed_at, 500ms) << "reporting should take far less than 2 s";
  EXPECT_EQ(exit->pid, victim.pid);
  ASSERT_TRUE(exit->signal);
  EXPECT_EQ(*exit->signal, SIGKILL);
  EXPECT_FALSE(exit->exit_code);
  EXPECT_FALSE(exit->will_restart);
  EXPECT_FALSE(exit->during_teardown);
  EXPECT_GT(exit->run_time_s, 0);
  EXPECT_EQ(exit->describe(), "killed by signal 9 (SIGKILL)");

  // The other one runs on; the state file says who died and how.
  EXPECT_EQ(run.record("follower-0").status, InstanceStatus::running);
  const auto state = read_launcher_state(launcher_state_path(dir_.path()));
  ASSERT_EQ(state.instances.size(), 2u);
  EXPECT_EQ(state.instances[1].status, InstanceStatus::killed);
  EXPECT_EQ(state.instances[1].signal, SIGKILL);
  EXPECT_EQ(state.supervisor_pid, ::getpid());

  run.stop_and_join();
  EXPECT_NE(run.report().find("shoal: follower-1 (pid " + std::to_string(victim.pid) +
                              ") killed by signal 9 (SIGKILL)\n"),
            std::string::npos)
      << run.report();
}

TEST_F(SupervisorTest, AStoppedInstanceIsWaitedForNotDropped) {
  SupervisorRun run("services:\n  - {name: slow, binary: /bin/sleep, args: [\"30\"]}\n", dir_.path());
  run.start();
  const auto slow = run.running("slow");
  ASSERT_EQ(::kill(slow.pid, SIGSTOP), 0);
  ASSERT_TRUE(eventually([&] { return shoal::test::process_state(slow.pid) == 'T'; }));
  EXPECT_FALSE(run.observer().wait_for("slow", 300ms)) << "a stop is not an exit";
  ASSERT_EQ(::kill(slow.pid, SIGCONT), 0);
  EXPECT_FALSE(run.observer().wait_for("slow", 100ms));
  EXPECT_EQ(run.record("slow").status, InstanceStatus::running);
  EXPECT_EQ(run.record("slow").pid, slow.pid);
}

TEST_F(SupervisorTest, OnFailureRestartsUpToMaxRestarts) {
  SupervisorRun run(R"(
services:
  - name: flaky
    binary: /bin/sh
    args: [-c, "echo run >> ${RUN_DIR}/flaky.runs; exit 3"]
    restart: on-failure
    max_restarts: 2
  - name: clean
    binary: /bin/sh
    args: [-c, "echo run >> ${RUN_DIR}/clean.runs; exit 0"]
    restart: on-failure
)",
                    dir_.path());
  run.start();
  const auto exit_code = run.wait_exit(10s);
  ASSERT_TRUE(exit_code) << "the run did not end by itself";
  EXPECT_EQ(*exit_code, 1);  // flaky's last start failed

  std::vector<InstanceExit> flaky;
  for (const auto& exit : run.observer().exits()) {
    if (exit.instance == "flaky") flaky.push_back(exit);
  }
  ASSERT_EQ(flaky.size(), 3u);  // the first start and two restarts
  for (std::size_t i = 0; i < flaky.size(); ++i) {
    EXPECT_EQ(flaky[i].exit_code, 3);
    EXPECT_EQ(flaky[i].restarts, static_cast<int>(i));
    EXPECT_EQ(flaky[i].will_restart, i < 2);
  }
  EXPECT_NE(flaky[0].pid, flaky[1].pid);
  EXPECT_EQ(shoal::test::read_file(dir_.path() / "flaky.runs"), "run\nrun\nrun\n");
  EXPECT_EQ(shoal::test::read_file(dir_.path() / "clean.runs"), "run\n");  // exit 0: no restart
  EXPECT_EQ(run.record("flaky").restarts, 2);
  EXPECT_EQ(run.record("flaky").status, InstanceStatus::exited);
  EXPECT_EQ(run.record("flaky").pgids.size(), 3u);
  EXPECT_NE(run.report().find("restarting flaky"), std::string::npos);
  // The log keeps every start, with a marker before each restart.
  const auto log = shoal::test::read_file(dir_.path() / "logs/flaky.log");
  EXPECT_NE(log.find("--- shoal: restart 2 of 2"), std::string::npos) << log;
}

TEST_F(SupervisorTest, AlwaysRestartsCleanExitsToo) {
  SupervisorRun run(R"(
services:
  - name: ticker
    binary: /bin/sh
    args: [-c, "echo run >> ${RUN_DIR}/ticker.runs"]
    restart: always
    max_restarts: 2
)",
                    dir_.path());
  run.start();
  const auto exit_code = run.wait_exit(10s);
  ASSERT_TRUE(exit_code);
  EXPECT_EQ(*exit_code, 0);
  EXPECT_EQ(shoal::test::read_file(dir_.path() / "ticker.runs"), "run\nrun\nrun\n");
}

TEST_F(SupervisorTest, ExitCodeIsZeroOnlyWhenEveryInstanceExitedCleanly) {
  {
    SupervisorRun run("services:\n  - {name: a, binary: /bin/true, replicas: 3}\n", dir_.path());
    run.start();
    EXPECT_EQ(run.wait_exit(10s), 0);
    const auto state = read_launcher_state(launcher_state_path(dir_.path()));
    EXPECT_EQ(state.phase, "finished");
    EXPECT_EQ(state.exit_code, 0);
  }
  SupervisorRun run("services:\n  - {name: a, binary: /bin/true}\n  - {name: b, binary: /bin/false}\n",
                    dir_.path());
  run.start();
  EXPECT_EQ(run.wait_exit(10s), 1);
  EXPECT_NE(run.report().find("shoal: b (pid "), std::string::npos);
  EXPECT_NE(run.report().find(") exited with status 1\n"), std::string::npos) << run.report();
}

TEST_F(SupervisorTest, TeardownLeavesNoProcessBehind) {
  SupervisorRun run(R"(
services:
  - name: parent
    binary: /bin/sh
    args: [-c, "sleep 300 & echo $! > ${RUN_DIR}/grandchild.pid; wait"]
  - name: stopped
    binary: /bin/sleep
    args: ["300"]
  - name: stubborn
    binary: /bin/sh
    args: [-c, "trap '' TERM; while :; do sleep 0.05; done"]
)",
                    dir_.path(), /*grace_period_s=*/0.5);
  run.start();
  const auto parent = run.running("parent");
  const auto stopped = run.running("stopped");
  const auto stubborn = run.running("stubborn");
  const auto grandchild_file = dir_.path() / "grandchild.pid";
  ASSERT_TRUE(eventually([&] { return !shoal::test::read_file(grandchild_file).empty(); }));
  const pid_t grandchild = std::stoi(shoal::test::read_file(grandchild_file));
  ASSERT_EQ(::kill(stopped.pid, SIGSTOP), 0);
  ASSERT_TRUE(eventually([&] { return shoal::test::process_state(stopped.pid) == 'T'; }));
  ASSERT_FALSE(gone(grandchild));

  run.supervisor().request_stop();
  const auto exit_code = run.wait_exit(10s);
  ASSERT_TRUE(exit_code) << "teardown did not finish";
  EXPECT_EQ(*exit_code, 128 + SIGTERM);

  for (const pid_t pid : {parent.pid, stopped.pid, stubborn.pid, grandchild}) {
    EXPECT_TRUE(eventually([&] { return gone(pid); }, 2000ms)) << "pid " << pid << " is alive";
  }
  for (const pid_t group : {parent.pgid, stopped.pgid, stubborn.pgid}) {
    EXPECT_TRUE(eventually([&] { return ::kill(-group, 0) != 0; }, 2000ms))
        << "process group " << group << " still has members";
  }
  const auto exits = run.observer().exits();
  EXPECT_EQ(exits.size(), 3u);
  for (const auto& exit : exits) {
    EXPECT_TRUE(exit.during_teardown) << exit.instance;
    EXPECT_FALSE(exit.will_restart);
    ASSERT_TRUE(exit.signal) << exit.instance;
    EXPECT_EQ(*exit.signal, exit.instance == "stubborn" ? SIGKILL : SIGTERM) << exit.instance;
  }
  EXPECT_EQ(read_launcher_state(launcher_state_path(dir_.path())).phase, "finished");
}

TEST_F(SupervisorTest, TeardownCancelsPendingRestarts) {
  SupervisorRun run(R"(
services:
  - {name: flaky, binary: /bin/sh, args: [-c, "sleep 0.1; exit 1"], restart: always, max_restarts: 1000}
)",
                    dir_.path());
  run.start();
  ASSERT_TRUE(run.observer().wait_for("flaky", 2000ms));
  run.supervisor().request_stop();
  ASSERT_TRUE(run.wait_exit(5s));
  EXPECT_NE(run.record("flaky").status, InstanceStatus::running);
  EXPECT_NE(run.record("flaky").status, InstanceStatus::restarting);
}

TEST_F(SupervisorTest, StartOrderAndDelays) {
  SupervisorRun run(R"(
services:
  - {name: late, binary: /bin/sleep, args: ["5"], order: 2}
  - {name: first, binary: /bin/sleep, args: ["5"], order: 0}
  - {name: second, binary: /bin/sleep, args: ["5"], order: 1, start_delay_s: 0.3}
)",
                    dir_.path());
  run.start();
  const auto first = run.running("first");
  const auto second = run.running("second");
  const auto late = run.running("late");
  ASSERT_TRUE(first.started_at && second.started_at && late.started_at);
  EXPECT_GE(*second.started_at - *first.started_at, 0.29);
  EXPECT_GE(*late.started_at, *second.started_at);
}

TEST_F(SupervisorTest, OutputGoesToTheLogAndTheEnvironmentNamesTheRun) {
  SupervisorRun run(R"(
services:
  - name: talker
    binary: /bin/sh
    args: [-c, "echo out; echo err >&2; read x || echo no-stdin; echo $SHOAL_INSTANCE $SHOAL_DOMAIN_ID $SHOAL_RUN_DIR"]
)",
                    dir_.path());
  run.start();
  ASSERT_EQ(run.wait_exit(5s), 0);
  EXPECT_EQ(shoal::test::read_file(dir_.path() / "logs/talker.log"),
            "out\nerr\nno-stdin\ntalker 3 " + dir_.path().string() + "\n");
}

TEST_F(SupervisorTest, AnInstanceThatCannotStartIsReportedAsFailed) {
  const auto not_executable = dir_.write("not-executable", "#!/bin/sh\n");
  ::chmod(not_executable.c_str(), 0644);
  SupervisorRun run("services:\n  - {name: broken, binary: " + not_executable.string() + "}\n",
                    dir_.path());
  run.start();
  ASSERT_EQ(run.wait_exit(5s), 1);
  EXPECT_EQ(run.record("broken").status, InstanceStatus::failed);
  const auto exits = run.observer().exits();
  ASSERT_EQ(exits.size(), 1u);
  EXPECT_EQ(exits[0].exit_code, 127);
  EXPECT_NE(run.report().find("broken could not be started"), std::string::npos) << run.report();
}

}  // namespace
}  // namespace shoal::deploy
