// process_main: the one main() of the swarm processes. Options, scenario and the process's own
// checks are refused with exit 2 before anything runs; --set reaches the scenario; the watchdog
// is the scenario's unless --watchdog-s; a failing run gives exit 1.
#include "shoal/common/process_main.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "test_support.hpp"

namespace shoal {
namespace {

struct Outcome {
  int code = -1;
  bool ran = false;
  ProcessContext context;
};

class ProcessMainTest : public ::testing::Test {
 protected:
  Outcome main_of(std::vector<std::string> args, ProcessMainSpec spec = {},
                  const std::function<int(const ProcessContext&)>& body = {}) {
    if (spec.program.empty()) spec.program = "shoal-test";
    spec.default_name = spec.default_name.empty() ? "test" : spec.default_name;
    args.insert(args.begin(), "shoal-test");
    std::vector<const char*> argv;
    for (const std::string& a : args) argv.push_back(a.c_str());
    Outcome out;
    out.code = process_main(static_cast<int>(argv.size()), argv.data(), spec, [&](const ProcessContext& c) {
      out.ran = true;
      out.context = c;
      return body ? body(c) : 0;
    });
    return out;
  }
  std::vector<std::string> good(std::vector<std::string> more = {}) const {
    std::vector<std::string> args{"--scenario", scenario_.string(), "--domain", "7", "--run-dir", dir_.path().string()};
    args.insert(args.end(), more.begin(), more.end());
    return args;
  }

  test::TempDir dir_;
  std::filesystem::path scenario_ = dir_.write("s.yaml", "name: pm\nrun: {watchdog_s: 12}\n");
};

TEST_F(ProcessMainTest, RunsWithTheScenarioItsOverridesAndItsWatchdog) {
  const Outcome out = main_of(good({"--set", "seed=7"}));
  EXPECT_EQ(out.code, 0);
  ASSERT_TRUE(out.ran);
  EXPECT_EQ(out.context.scenario.name, "pm");
  EXPECT_EQ(out.context.scenario.seed, 7u);
  EXPECT_EQ(out.context.process.domain_id, 7u);
  EXPECT_EQ(out.context.process.name, "test");
  EXPECT_EQ(out.context.process.watchdog_s, 12.0);  // the scenario's
  EXPECT_EQ(main_of(good({"--watchdog-s", "5"})).context.process.watchdog_s, 5.0);
  EXPECT_TRUE(std::filesystem::exists(dir_.path() / "logs" / "test.log"));
}

// Under the launcher a process's stderr is its log file (supervisor.cpp, spawn); each line must
// be there once, not once from stderr and once more from a file sink.
TEST_F(ProcessMainTest, EachLogLineIsInTheLogOnce) {
  const std::filesystem::path log = dir_.path() / "logs" / "test.log";
  const auto count_in_log = [&log](const std::string& needle) {
    const std::string text = test::read_file(log);
    std::size_t count = 0;
    for (auto at = text.find(needle); at != std::string::npos; at = text.find(needle, at + 1)) ++count;
    return count;
  };
  const auto log_a_line = [](const ProcessContext&) {
    spdlog::info("a line of the log");
    return 0;
  };

  // Alone (stderr elsewhere): the file sink writes the log.
  EXPECT_EQ(main_of(good(), {}, log_a_line).code, 0);
  spdlog::default_logger()->flush();
  EXPECT_EQ(count_in_log("a line of the log"), 1u);
  EXPECT_EQ(count_in_log("peak RSS (VmHWM, this process's own)"), 1u);

  // As the launcher starts it: stderr appended to the same file.
  std::filesystem::remove(log);
  const int saved = ::dup(STDERR_FILENO);
  const int file = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  ASSERT_GE(file, 0);
  ::dup2(file, STDERR_FILENO);
  ::close(file);
  const int code = main_of(good(), {}, log_a_line).code;
  spdlog::default_logger()->flush();
  ::dup2(saved, STDERR_FILENO);
  ::close(saved);
  EXPECT_EQ(code, 0);
  EXPECT_EQ(count_in_log("a line of the log"), 1u);
}

TEST_F(ProcessMainTest, BadOptionsOrScenarioExitTwoBeforeAnythingRuns) {
  for (const auto& args : std::vector<std::vector<std::string>>{
           good({"--no-such-option"}),
           {"--domain", "7"},                                       // no --scenario
           {"--scenario", scenario_.string(), "--domain", "300"},   // a domain out of range
           good({"--set", "potentials.k_s=-1"}),                    // out of its range
           good({"--set", "no_such_key=1"}),
           {"--scenario", (dir_.path() / "missing.yaml").string(), "--domain", "7"}}) {
    const Outcome out = main_of(args);
    EXPECT_EQ(out.code, kExitInvalidInput) << ::testing::PrintToString(args);
    EXPECT_FALSE(out.ran) << ::testing::PrintToString(args);
  }
  const auto bad = dir_.write("bad.yaml", "name: bad\nrosv:\n  no_such_key: 1\n");
  EXPECT_EQ(main_of({"--scenario", bad.string(), "--domain", "7"}).code, kExitInvalidInput);
}

TEST_F(ProcessMainTest, TheProcesssOwnChecksRefuseWithTwoAndMaySetItsName) {
  ProcessMainSpec spec;
  spec.prepare = [](ProcessContext& c) {
    if (c.scenario.seed == 99) throw CLI::ValidationError("--id", "not for this scenario");
    c.process.name = "vehicle-3";
  };
  const Outcome ok = main_of(good(), spec);
  EXPECT_EQ(ok.code, 0);
  EXPECT_EQ(ok.context.process.name, "vehicle-3");
  const Outcome refused = main_of(good({"--set", "seed=99"}), spec);
  EXPECT_EQ(refused.code, kExitInvalidInput);
  EXPECT_FALSE(refused.ran);
}

TEST_F(ProcessMainTest, AFailingRunExitsOneAndASubcommandRunsAlone) {
  const Outcome failed = main_of(good(), {}, [](const ProcessContext&) -> int { throw std::runtime_error("lost"); });
  EXPECT_EQ(failed.code, kExitRuntimeFailure);
  EXPECT_EQ(main_of(good(), {}, [](const ProcessContext&) { return 3; }).code, 3);

  ProcessMainSpec spec;
  CLI::App* diagnostic = nullptr;
  spec.add_options = [&](CLI::App& app) { diagnostic = app.add_subcommand("diagnose", "a diagnostic"); };
  spec.subcommand = [&]() -> std::optional<int> {
    if (*diagnostic) return 4;
    return std::nullopt;
  };
  const Outcome alone = main_of({"diagnose"}, spec);  // no scenario, no domain
  EXPECT_EQ(alone.code, 4);
  EXPECT_FALSE(alone.ran);
  EXPECT_EQ(main_of(good(), spec).code, 0);
}

}  // namespace
}  // namespace shoal
