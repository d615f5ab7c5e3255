// The built `shoal` binary: up/down/ps/logs/compose as a user runs them, exit codes, Ctrl-C
// and SIGTERM teardown, SIGKILL reporting, and compose matching what up started.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <thread>

#include "test_support.hpp"

extern char** environ;

namespace {

using namespace std::chrono_literals;
using shoal::test::read_file;
using shoal::test::ShoalTest;
using shoal::test::TempDir;
using shoal::test::eventually;
using Clock = std::chrono::steady_clock;

std::filesystem::path shoal_binary() { return shoal::test::binary_dir() / "bin" / "shoal"; }

bool gone(pid_t pid) { return !shoal::test::process_alive(pid); }

// Starts `shoal args...` with stdout and stderr into `output`; returns its pid.
pid_t start_shoal(const std::vector<std::string>& args, const std::filesystem::path& output) {
  std::vector<std::string> argv{shoal_binary().string()};
  argv.insert(argv.end(), args.begin(), args.end());
  std::vector<char*> pointers;
  for (auto& arg : argv) pointers.push_back(arg.data());
  pointers.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, output.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  pid_t pid = 0;
  const int error = ::posix_spawn(&pid, argv[0].c_str(), &actions, nullptr, pointers.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  EXPECT_EQ(error, 0) << "cannot start " << argv[0];
  return pid;
}

// Waits for a started shoal; its exit code, or -1 (after SIGKILL) when it outlives `timeout`.
int wait_shoal(pid_t pid, std::chrono::milliseconds timeout) {
  int status = 0;
  const bool ended = eventually([&] { return ::waitpid(pid, &status, WNOHANG) == pid; }, timeout);
  if (!ended) {
    ::kill(pid, SIGKILL);
    ::waitpid(pid, &status, 0);
    ADD_FAILURE() << "shoal (pid " << pid << ") did not end in time";
    return -1;
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

struct Result {
  int exit_code = -1;
  std::string output;  // stdout and stderr
};

Result run_shoal(const std::vector<std::string>& args, const std::filesystem::path& scratch,
                 std::chrono::milliseconds timeout = 20000ms) {
  static int counter = 0;
  const auto output = scratch / ("shoal-output-" + std::to_string(counter++) + ".txt");
  const pid_t pid = start_shoal(args, output);
  Result result;
  result.exit_code = wait_shoal(pid, timeout);
  result.output = read_file(output);
  return result;
}

nlohmann::json launcher_json(const std::filesystem::path& run_dir) {
  const auto text = read_file(run_dir / "launcher.json");
  return text.empty() ? nlohmann::json() : nlohmann::json::parse(text, nullptr, false);
}

// The instance's entry in launcher.json once it is running.
nlohmann::json running_instance(const std::filesystem::path& run_dir, const std::string& name) {
  nlohmann::json found;
  eventually([&] {
    const auto state = launcher_json(run_dir);
    if (!state.is_object()) return false;
    for (const auto& instance : state["instances"]) {
      if (instance["name"] == name && instance["status"] == "running") {
        found = instance;
        return true;
      }
    }
    return false;
  });
  return found;
}

// Parent with a grandchild in its process group, one to be SIGSTOPped, one ignoring SIGTERM.
constexpr const char* kStubbornRun = R"(
services:
  - name: parent
    binary: /bin/sh
    args: [-c, "sleep 300 & echo $! > ${RUN_DIR}/grandchild.pid; wait"]
  - name: stopped
    binary: /bin/sleep
    args: ["300"]
  - name: stubborn
    binary: /bin/sh
    args: [-c, "trap '' TERM; echo ignoring > ${RUN_DIR}/stubborn.ready; while :; do sleep 0.05; done"]
    order: 1
)";

class LauncherCliTest : public ShoalTest {
 protected:
  std::filesystem::path run_dir() const { return dir_.path() / "run"; }
  std::vector<std::string> up_args(const std::filesystem::path& manifest) const {
    return {"up", "-f", manifest.string(), "--run-dir", run_dir().string(), "--domain", "7",
            "--grace-period", "0.5"};
  }

  // Waits until kStubbornRun runs, stops `stopped`, and returns every pid of the run.
  std::vector<pid_t> bring_stubborn_run_up() {
    std::vector<pid_t> pids;
    for (const char* name : {"parent", "stopped", "stubborn"}) {
      const auto instance = running_instance(run_dir(), name);
      EXPECT_TRUE(instance.is_object()) << name << " never ran";
      if (!instance.is_object()) return pids;
      pids.push_back(instance["pid"].get<pid_t>());
    }
    const auto grandchild_file = run_dir() / "grandchild.pid";
    EXPECT_TRUE(eventually([&] { return !read_file(grandchild_file).empty(); }));
    pids.push_back(std::stoi(read_file(grandchild_file)));
    // "running" means spawned: a signal before the shell's trap would end `stubborn` with SIGTERM
    // (seen once under load), so wait until it says it ignores SIGTERM.
    EXPECT_TRUE(eventually([&] { return !read_file(run_dir() / "stubborn.ready").empty(); }));
    EXPECT_EQ(::kill(pids[1], SIGSTOP), 0);
    EXPECT_TRUE(eventually([&] { return shoal::test::process_state(pids[1]) == 'T'; }));
    return pids;
  }

  void expect_all_gone(const std::vector<pid_t>& pids) {
    for (const pid_t pid : pids) {
      EXPECT_TRUE(eventually([&] { return gone(pid); }, 3000ms)) << "pid " << pid << " is alive";
      EXPECT_TRUE(eventually([&] { return ::kill(-pid, 0) != 0; }, 3000ms) || pid == pids.back())
          << "process group " << pid << " still has members";
    }
  }

  TempDir dir_;
};

TEST_F(LauncherCliTest, UnknownOptionOrSubcommandExitsWithTwo) {
  auto result = run_shoal({"up", "-f", "m.yaml", "--frobnicate"}, dir_.path());
  EXPECT_EQ(result.exit_code, 2) << result.output;
  EXPECT_NE(result.output.find("frobnicate"), std::string::npos) << result.output;
  EXPECT_EQ(run_shoal({"frobnicate"}, dir_.path()).exit_code, 2);
  EXPECT_EQ(run_shoal({}, dir_.path()).exit_code, 2);
  EXPECT_EQ(run_shoal({"down", "--run-dir"}, dir_.path()).exit_code, 2);
  EXPECT_EQ(run_shoal({"--help"}, dir_.path()).exit_code, 0);
}

// `shoal help` as `deploy/shoal help` takes it (issue 34, friction 8: it exited 2).
TEST_F(LauncherCliTest, HelpPrintsTheSubcommandsOrOnesHelpAndExitsZero) {
  auto all = run_shoal({"help"}, dir_.path());
  EXPECT_EQ(all.exit_code, 0) << all.output;
  for (const char* name : {"run", "report", "export", "validate", "experiment"}) {
    EXPECT_NE(all.output.find(name), std::string::npos) << name << " missing from:\n" << all.output;
  }
  auto run = run_shoal({"help", "run"}, dir_.path());
  EXPECT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("--mode"), std::string::npos) << run.output;
  auto bad = run_shoal({"help", "frobnicate"}, dir_.path());
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find("'frobnicate' is not a subcommand"), std::string::npos) << bad.output;
}

// An inprocess run's folder has no mission.yaml (issue 34, friction 1: compose said only that
// the file "cannot be read"): refused with what to do instead.
TEST_F(LauncherCliTest, ComposeOrUpOnAnInprocessRunSaysItHasNoMissionManifest) {
  const auto run_dir = dir_.path() / "inprocess-run";
  std::filesystem::create_directories(run_dir);
  dir_.write("inprocess-run/manifest.json", R"({"mode": "inprocess", "finished": true})");
  const std::string manifest = (run_dir / "mission.yaml").string();
  for (const std::vector<std::string> args : {std::vector<std::string>{"compose", "-f", manifest},
                                              std::vector<std::string>{"up", "-f", manifest}}) {
    auto result = run_shoal(args, dir_.path());
    EXPECT_EQ(result.exit_code, 2) << result.output;
    EXPECT_NE(result.output.find("is an inprocess run"), std::string::npos) << result.output;
    EXPECT_NE(result.output.find("--mode lockstep"), std::string::npos) << result.output;
  }
  // A lockstep run's folder without its mission.yaml is just a missing file.
  dir_.write("inprocess-run/manifest.json", R"({"mode": "lockstep", "finished": true})");
  auto missing = run_shoal({"compose", "-f", manifest}, dir_.path());
  EXPECT_EQ(missing.exit_code, 2) << missing.output;
  EXPECT_EQ(missing.output.find("is an inprocess run"), std::string::npos) << missing.output;
}

TEST_F(LauncherCliTest, BadManifestIsRefusedBeforeAnythingStarts) {
  const auto manifest = dir_.write("bad.yaml", R"(services:
  - name: a
    binary: /bin/sh
    args: [-c, "touch ${RUN_DIR}/started"]
  - name: b
    binary: /bin/sh
    replicas: -2
)");
  const auto result = run_shoal(up_args(manifest), dir_.path());
  EXPECT_EQ(result.exit_code, 2) << result.output;
  EXPECT_NE(result.output.find(manifest.string() + ":7:"), std::string::npos) << result.output;
  EXPECT_NE(result.output.find("services.1.replicas"), std::string::npos) << result.output;
  EXPECT_FALSE(std::filesystem::exists(run_dir() / "launcher.json"));
  EXPECT_FALSE(std::filesystem::exists(run_dir() / "started"));

  const auto missing = dir_.write("missing.yaml", "services:\n  - {name: a, binary: /no/such/bin}\n");
  const auto missing_result = run_shoal(up_args(missing), dir_.path());
  EXPECT_EQ(missing_result.exit_code, 2) << missing_result.output;
  EXPECT_NE(missing_result.output.find("services.0.binary"), std::string::npos);
}

TEST_F(LauncherCliTest, MalformedOrReservedVarExitsWithTwo) {
  const auto manifest = dir_.write("m.yaml", "services:\n  - {name: a, binary: /bin/true}\n");
  auto args = up_args(manifest);
  args.insert(args.end(), {"--var", "NOEQUALS"});
  EXPECT_EQ(run_shoal(args, dir_.path()).exit_code, 2);
  args.back() = "DOMAIN_ID=3";
  const auto result = run_shoal(args, dir_.path());
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_NE(result.output.find("--domain"), std::string::npos) << result.output;
}

TEST_F(LauncherCliTest, UpExitCodeFollowsTheInstances) {
  const auto good = dir_.write("good.yaml", "services:\n  - {name: a, binary: /bin/true, replicas: 2}\n");
  EXPECT_EQ(run_shoal(up_args(good), dir_.path()).exit_code, 0);
  const auto bad = dir_.write("bad.yaml", R"(services:
  - {name: a, binary: /bin/true}
  - {name: b, binary: /bin/sh, args: [-c, "exit 4"]}
)");
  const auto result = run_shoal(up_args(bad), dir_.path());
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_TRUE(std::regex_search(result.output, std::regex("shoal: b \\(pid [0-9]+\\) exited with status 4\n")))
      << result.output;
}

TEST_F(LauncherCliTest, UpAllocatesADomainWhenNoneIsGiven) {
  const auto manifest = dir_.write("m.yaml", R"(services:
  - {name: a, binary: /bin/sh, args: [-c, "echo ${DOMAIN_ID} $SHOAL_DOMAIN_ID"]}
)");
  ASSERT_EQ(run_shoal({"up", "-f", manifest.string(), "--run-dir", run_dir().string()}, dir_.path())
                .exit_code,
            0);
  const int domain = launcher_json(run_dir())["domain_id"].get<int>();
  EXPECT_GE(domain, 1);
  EXPECT_LE(domain, 232);
  EXPECT_EQ(read_file(run_dir() / "logs/a.log"), std::to_string(domain) + " " + std::to_string(domain) + "\n");
}

TEST_F(LauncherCliTest, SigkilledInstanceIsReportedWithinTwoSeconds) {
  const auto manifest = dir_.write("m.yaml", R"(services:
  - {name: follower, binary: /bin/sleep, args: ["30"], replicas: 4}
)");
  const auto output = dir_.path() / "up.txt";
  const pid_t up = start_shoal(up_args(manifest), output);
  const auto victim = running_instance(run_dir(), "follower-3");
  ASSERT_TRUE(victim.is_object());
  for (const char* other : {"follower-0", "follower-1", "follower-2"}) running_instance(run_dir(), other);
  const pid_t pid = victim["pid"].get<pid_t>();

  const std::string line =
      "shoal: follower-3 (pid " + std::to_string(pid) + ") killed by signal 9 (SIGKILL)\n";
  const auto killed_at = Clock::now();
  ASSERT_EQ(::kill(pid, SIGKILL), 0);
  EXPECT_TRUE(eventually([&] { return read_file(output).find(line) != std::string::npos; }, 2000ms))
      << read_file(output);
  EXPECT_LT(Clock::now() - killed_at, 2s);

  // The others run on until Ctrl-C.
  EXPECT_EQ(running_instance(run_dir(), "follower-0")["status"], "running");
  ASSERT_EQ(::kill(up, SIGINT), 0);
  EXPECT_EQ(wait_shoal(up, 10000ms), 128 + SIGINT);
}

class TeardownBySignal : public LauncherCliTest, public ::testing::WithParamInterface<int> {};

TEST_P(TeardownBySignal, LeavesNoProcessBehind) {
  const int signal_number = GetParam();
  const auto manifest = dir_.write("m.yaml", kStubbornRun);
  const auto output = dir_.path() / "up.txt";
  const pid_t up = start_shoal(up_args(manifest), output);
  const auto pids = bring_stubborn_run_up();
  ASSERT_EQ(pids.size(), 4u);

  ASSERT_EQ(::kill(up, signal_number), 0);
  EXPECT_EQ(wait_shoal(up, 10000ms), 128 + signal_number);
  expect_all_gone(pids);
  const std::string text = read_file(output);
  EXPECT_NE(text.find("stubborn (pid " + std::to_string(pids[2]) + ") killed by signal 9 (SIGKILL)"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("stopped (pid " + std::to_string(pids[1]) + ") killed by signal 15 (SIGTERM)"),
            std::string::npos)
      << text;
  EXPECT_EQ(launcher_json(run_dir())["phase"], "finished");
}

INSTANTIATE_TEST_SUITE_P(SigtermAndCtrlC, TeardownBySignal, ::testing::Values(SIGTERM, SIGINT),
                         [](const auto& info) { return info.param == SIGTERM ? "SIGTERM" : "SIGINT"; });

TEST_F(LauncherCliTest, DetachedUpThenPsLogsAndDown) {
  const auto manifest = dir_.write("m.yaml", kStubbornRun);
  auto args = up_args(manifest);
  args.push_back("-d");
  const auto up = run_shoal(args, dir_.path(), 10000ms);
  ASSERT_EQ(up.exit_code, 0) << up.output;
  // -d returns once every instance has started.
  const auto state = launcher_json(run_dir());
  for (const auto& instance : state["instances"]) EXPECT_EQ(instance["status"], "running") << instance;
  const pid_t supervisor = state["supervisor"]["pid"].get<pid_t>();
  const auto pids = bring_stubborn_run_up();
  ASSERT_EQ(pids.size(), 4u);

  const auto ps = run_shoal({"ps", "--run-dir", run_dir().string()}, dir_.path());
  EXPECT_EQ(ps.exit_code, 0);
  EXPECT_NE(ps.output.find("INSTANCE"), std::string::npos) << ps.output;
  EXPECT_TRUE(std::regex_search(ps.output, std::regex("stubborn +" + std::to_string(pids[2]) +
                                                      " +running +0 ")))
      << ps.output;

  const auto logs = run_shoal({"logs", "--run-dir", run_dir().string(), "parent"}, dir_.path());
  EXPECT_EQ(logs.exit_code, 0) << logs.output;
  EXPECT_EQ(run_shoal({"logs", "--run-dir", run_dir().string(), "nobody"}, dir_.path()).exit_code, 2);

  const auto down = run_shoal({"down", "--run-dir", run_dir().string()}, dir_.path(), 15000ms);
  EXPECT_EQ(down.exit_code, 0) << down.output;
  auto all = pids;
  all.push_back(supervisor);
  expect_all_gone(all);
  EXPECT_EQ(launcher_json(run_dir())["phase"], "finished");
  const auto supervisor_log = read_file(run_dir() / "supervisor.log");
  EXPECT_NE(supervisor_log.find("killed by signal 9 (SIGKILL)"), std::string::npos) << supervisor_log;

  // A second down has nothing left to do.
  EXPECT_EQ(run_shoal({"down", "--run-dir", run_dir().string()}, dir_.path()).exit_code, 0);
}

TEST_F(LauncherCliTest, DownKillsTheRunWhenTheSupervisorIsGone) {
  const auto manifest = dir_.write("m.yaml", kStubbornRun);
  auto args = up_args(manifest);
  args.push_back("-d");
  ASSERT_EQ(run_shoal(args, dir_.path(), 10000ms).exit_code, 0);
  const pid_t supervisor = launcher_json(run_dir())["supervisor"]["pid"].get<pid_t>();
  const auto pids = bring_stubborn_run_up();
  ASSERT_EQ(pids.size(), 4u);
  ASSERT_EQ(::kill(supervisor, SIGKILL), 0);
  ASSERT_TRUE(eventually([&] { return gone(supervisor); }));

  const auto down = run_shoal({"down", "--run-dir", run_dir().string()}, dir_.path(), 15000ms);
  EXPECT_EQ(down.exit_code, 0) << down.output;
  EXPECT_NE(down.output.find("is gone"), std::string::npos) << down.output;
  expect_all_gone(pids);
}

TEST_F(LauncherCliTest, UpRefusesARunDirThatIsAlreadyUp) {
  const auto manifest = dir_.write("m.yaml", "services:\n  - {name: a, binary: /bin/sleep, args: [\"30\"]}\n");
  auto args = up_args(manifest);
  args.push_back("-d");
  ASSERT_EQ(run_shoal(args, dir_.path(), 10000ms).exit_code, 0);
  const auto again = run_shoal(args, dir_.path(), 10000ms);
  EXPECT_EQ(again.exit_code, 1);
  EXPECT_NE(again.output.find("already up"), std::string::npos) << again.output;
  EXPECT_EQ(run_shoal({"down", "--run-dir", run_dir().string()}, dir_.path(), 15000ms).exit_code, 0);
}

TEST_F(LauncherCliTest, LogsArePrefixedAndFollowEndsWithTheRun) {
  const auto manifest = dir_.write("m.yaml", R"(services:
  - {name: leader, binary: /bin/sh, args: [-c, "echo hello; sleep 0.5; echo bye"]}
  - {name: w, binary: /bin/sh, replicas: 2, args: [-c, "echo i am ${INSTANCE}"]}
)");
  const auto output = dir_.path() / "up.txt";
  const pid_t up = start_shoal(up_args(manifest), output);
  ASSERT_TRUE(running_instance(run_dir(), "leader").is_object());
  const auto follow = run_shoal({"logs", "--run-dir", run_dir().string(), "-f"}, dir_.path(), 10000ms);
  EXPECT_EQ(wait_shoal(up, 10000ms), 0);
  EXPECT_EQ(follow.exit_code, 0);
  EXPECT_NE(follow.output.find("leader | hello\n"), std::string::npos) << follow.output;
  EXPECT_NE(follow.output.find("leader | bye\n"), std::string::npos) << follow.output;
  EXPECT_NE(follow.output.find("w-1    | i am w-1\n"), std::string::npos) << follow.output;

  const auto service_only = run_shoal({"logs", "--run-dir", run_dir().string(), "w"}, dir_.path());
  EXPECT_EQ(service_only.output, "w-0 | i am w-0\nw-1 | i am w-1\n");
}

// compose says what it assumed (issue 34, friction 8: the default domain and the absolute build
// context were silent).
TEST_F(LauncherCliTest, ComposeSaysWhichDomainAndBuildContextItAssumed) {
  const auto manifest = dir_.write("m.yaml", "services:\n  - name: physics\n    binary: /bin/sh\n");
  const auto compose_file = dir_.path() / "docker-compose.yml";
  auto bare = run_shoal({"compose", "-f", manifest.string(), "--run-dir", run_dir().string(), "-o",
                         compose_file.string()},
                        dir_.path());
  ASSERT_EQ(bare.exit_code, 0) << bare.output;
  EXPECT_NE(bare.output.find("no --domain: the services run on $SHOAL_DOMAIN_ID"), std::string::npos) << bare.output;
  EXPECT_NE(bare.output.find("build context is this checkout"), std::string::npos) << bare.output;
  auto given = run_shoal({"compose", "-f", manifest.string(), "--run-dir", run_dir().string(), "-o",
                          compose_file.string(), "--domain", "12"},
                         dir_.path());
  ASSERT_EQ(given.exit_code, 0) << given.output;
  EXPECT_EQ(given.output.find("no --domain"), std::string::npos) << given.output;
}

TEST_F(LauncherCliTest, ComposeHasTheInstancesAndCommandsUpStarted) {
  const auto manifest = dir_.write("m.yaml", R"(services:
  - name: physics
    binary: /bin/sh
    args: [-c, "echo ${DOMAIN_ID} ${SEED} ${ROLE}"]
  - name: follower
    binary: sh
    replicas: 3
    order: 1
    args: [-c, "echo ${INSTANCE} ${RUN_DIR}", "${REPLICA}"]
    restart: on-failure
    max_restarts: 2
)");
  std::vector<std::string> shared{"-f", manifest.string(), "--run-dir", run_dir().string(),
                                  "--domain", "11", "--seed", "5", "--var", "ROLE=lead"};
  std::vector<std::string> up{"up"};
  up.insert(up.end(), shared.begin(), shared.end());
  ASSERT_EQ(run_shoal(up, dir_.path()).exit_code, 0);

  const auto compose_file = dir_.path() / "docker-compose.yml";
  std::vector<std::string> compose{"compose", "-o", compose_file.string()};
  compose.insert(compose.end(), shared.begin(), shared.end());
  const auto result = run_shoal(compose, dir_.path());
  ASSERT_EQ(result.exit_code, 0) << result.output;

  const YAML::Node services = YAML::LoadFile(compose_file.string())["services"];
  const auto state = launcher_json(run_dir());
  ASSERT_EQ(services.size(), state["instances"].size());
  for (const auto& instance : state["instances"]) {
    const std::string name = instance["name"];
    const YAML::Node service = services[name];
    ASSERT_TRUE(service.IsMap()) << name;
    EXPECT_EQ(service["network_mode"].as<std::string>(), "host");
    EXPECT_EQ(service["image"].as<std::string>(), "shoal:bookworm");
    std::vector<std::string> command;
    for (const auto& word : service["command"]) command.push_back(word.as<std::string>());
    EXPECT_EQ(command, instance["command"].get<std::vector<std::string>>()) << name;
  }
  EXPECT_EQ(services["follower-2"]["restart"].as<std::string>(), "on-failure:2");
  EXPECT_EQ(services["follower-2"]["depends_on"][0].as<std::string>(), "physics");
  EXPECT_EQ(read_file(run_dir() / "logs/physics.log"), "11 5 lead\n");
}

// A bad scenario is refused before anything starts: exit 2, the file, the line and the key.
TEST_F(LauncherCliTest, ValidateRefusesABadScenarioNamingFileLineAndKey) {
  struct Case {
    const char* what;
    const char* yaml;
    const char* expected;
  };
  const Case cases[] = {
      {"wrong type", "name: t\npotentials:\n  k_s: abc\n", "bad.yaml:3: key 'potentials.k_s': value 'abc' is not a number"},
      {"unknown key", "name: t\nrun:\n  tick_s: 0.02\n  tik_s: 3\n", "bad.yaml:4: key 'run.tik_s' is not known"},
      {"out of range", "name: t\ncomms:\n  loss: 1.5\n", "bad.yaml:3: key 'comms.loss': value '1.5' is out of range"},
  };
  for (const auto& c : cases) {
    const auto file = dir_.write("bad.yaml", c.yaml);
    const auto result = run_shoal({"validate", file.string()}, dir_.path());
    EXPECT_EQ(result.exit_code, 2) << c.what << ": " << result.output;
    EXPECT_NE(result.output.find(c.expected), std::string::npos) << c.what << ": " << result.output;
  }
  const auto good = dir_.write("good.yaml", "name: t\ncomms:\n  loss: 0.1\n");
  const auto ok = run_shoal({"validate", good.string(), "--set", "potentials.k_o=0"}, dir_.path());
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
  EXPECT_NE(ok.output.find("k_o: 0"), std::string::npos) << ok.output;
  const auto bad_set = run_shoal({"validate", good.string(), "--set", "potentials.k_oo=0"}, dir_.path());
  EXPECT_EQ(bad_set.exit_code, 2) << bad_set.output;
  EXPECT_NE(bad_set.output.find("potentials.k_oo"), std::string::npos) << bad_set.output;
}

}  // namespace
