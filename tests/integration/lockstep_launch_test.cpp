// The foundation end to end: `shoal up` launches 1 leader and 6 followers that pass the start
// gate and run the lockstep protocol over DDS on loopback (tests/integration/lockstep).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include <charconv>
#include <fstream>
#include <thread>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "probe.hpp"
#include "test_support.hpp"

namespace shoal {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;
constexpr int kFollowers = 6;

struct Row {
  uint32_t k;
  uint32_t live;
  int producer;
  std::string value;  // as written: byte-exact comparisons
};

std::vector<std::vector<std::string>> read_csv(const fs::path& path) {
  std::ifstream in(path);
  std::vector<std::vector<std::string>> rows;
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream s(line);
    for (std::string cell; std::getline(s, cell, ',');) cells.push_back(cell);
    rows.push_back(cells);
  }
  return rows;
}

std::vector<Row> leader_rows(const fs::path& run_dir) {
  std::vector<Row> rows;
  for (const auto& c : read_csv(run_dir / "leader.csv")) {
    rows.push_back({static_cast<uint32_t>(std::stoul(c.at(0))), static_cast<uint32_t>(std::stoul(c.at(1))),
                    std::stoi(c.at(2)), c.at(3)});
  }
  return rows;
}

// The outputs every follower must have produced, computed here without DDS from the seed.
std::vector<std::map<int, double>> expected_outputs(uint64_t seed, uint32_t ticks) {
  std::vector<probe::FollowerCore> cores;
  for (int r = 0; r < kFollowers; ++r) cores.emplace_back(seed, probe::follower_id(r));
  std::vector<std::map<int, double>> out(ticks);
  std::vector<double> previous;
  for (uint32_t k = 0; k < ticks; ++k) {
    for (int r = 0; r < kFollowers; ++r) out[k][probe::follower_id(r)] = cores[r].step(previous);
    previous.clear();
    for (const auto& [id, v] : out[k]) previous.push_back(v);
  }
  return out;
}

std::string format_double(double v) {
  char buffer[32];
  const auto r = std::to_chars(buffer, buffer + sizeof buffer, v);
  return std::string(buffer, r.ptr);
}

class LockstepLaunchTest : public test::ShoalTest {
 protected:
  fs::path shoal_ = test::binary_dir() / "bin" / "shoal";
  fs::path manifest_ = test::source_dir() / "deploy/manifests/probe.yaml";

  std::vector<std::string> up_args(const fs::path& run_dir, uint64_t seed, uint32_t ticks) const {
    return {shoal_.string(), "up", "-f", manifest_.string(), "--run-dir", run_dir.string(),
            "--seed", std::to_string(seed), "--var", "TICKS=" + std::to_string(ticks)};
  }

  // Runs `shoal up` to the end; returns its exit status.
  int run(const fs::path& run_dir, uint64_t seed, uint32_t ticks) const {
    test::Child up(up_args(run_dir, seed, ticks), run_dir.string() + ".launcher.log");
    const auto status = up.wait(120s);
    EXPECT_TRUE(status.has_value()) << "shoal up did not finish";
    return status ? *status : -1;
  }

  // The pids the launcher recorded in its state file.
  static std::map<std::string, pid_t> recorded_pids(const fs::path& run_dir) {
    std::ifstream in(run_dir / "launcher.json");
    const auto state = nlohmann::json::parse(in);
    std::map<std::string, pid_t> pids;
    pids["supervisor"] = state.at("supervisor").at("pid").get<pid_t>();
    for (const auto& instance : state.at("instances")) pids[instance.at("name")] = instance.at("pid").get<pid_t>();
    return pids;
  }

  static bool wait_for_rows(const fs::path& file, size_t rows, std::chrono::seconds timeout) {
    return test::eventually([&] { return fs::exists(file) && read_csv(file).size() >= rows; }, timeout);
  }

  static void expect_all_gone(const std::map<std::string, pid_t>& pids) {
    for (const auto& [name, pid] : pids) EXPECT_FALSE(test::process_alive(pid)) << name << " (pid " << pid << ") is still running";
  }
};

// Every sample arrives, none twice, in tick order, with the values the seed implies.
void expect_complete_run(const fs::path& run_dir, uint64_t seed, uint32_t ticks) {
  const auto expected = expected_outputs(seed, ticks);
  const auto rows = leader_rows(run_dir);
  ASSERT_EQ(rows.size(), static_cast<size_t>(ticks) * kFollowers);
  for (size_t i = 0; i < rows.size(); ++i) {
    const uint32_t k = static_cast<uint32_t>(i / kFollowers);
    const int producer = probe::follower_id(static_cast<int>(i % kFollowers));
    ASSERT_EQ(rows[i].k, k) << "row " << i;
    ASSERT_EQ(rows[i].producer, producer) << "row " << i;
    ASSERT_EQ(rows[i].live, static_cast<uint32_t>(kFollowers));
    ASSERT_EQ(rows[i].value, format_double(expected[k].at(producer))) << "tick " << k << " producer " << producer;
  }
  // Each follower used each other follower's output of every tick but the last, once, in order.
  for (int r = 0; r < kFollowers; ++r) {
    const auto used = read_csv(run_dir / (probe::follower_name(r) + ".csv"));
    ASSERT_EQ(used.size(), static_cast<size_t>(ticks - 1) * kFollowers) << probe::follower_name(r);
    for (size_t i = 0; i < used.size(); ++i) {
      ASSERT_EQ(std::stoul(used[i][0]), i / kFollowers);
      ASSERT_EQ(std::stoi(used[i][1]), probe::follower_id(static_cast<int>(i % kFollowers)));
    }
  }
}

TEST_F(LockstepLaunchTest, TwoThousandTicksEverySampleOnceInOrderSameBytesUnderLoad) {
  test::TempDir dir;
  const auto reference = dir.path() / "reference";
  ASSERT_EQ(run(reference, 7, 2000), 0) << test::read_file(reference.string() + ".launcher.log");
  expect_complete_run(reference, 7, 2000);

  // The same seed again, with a CPU hog on both cores and a second swarm (another seed) on
  // its own allocated domain at the same time: byte-identical records, no interference.
  test::Child hog1({"/bin/sh", "-c", "while :; do :; done"});
  test::Child hog2({"/bin/sh", "-c", "while :; do :; done"});
  const auto again = dir.path() / "again";
  const auto other = dir.path() / "other";
  test::Child other_up(up_args(other, 8, 2000), other.string() + ".launcher.log");
  ASSERT_EQ(run(again, 7, 2000), 0) << test::read_file(again.string() + ".launcher.log");
  const auto other_status = other_up.wait(120s);
  ASSERT_TRUE(other_status.has_value());
  EXPECT_EQ(*other_status, 0) << test::read_file(other.string() + ".launcher.log");
  EXPECT_NE(test::read_file(again / "launcher.json"), "");
  for (const char* file : {"leader.csv", "follower-0.csv", "follower-3.csv", "follower-5.csv"}) {
    EXPECT_EQ(test::read_file(again / file), test::read_file(reference / file)) << file << " differs between runs";
  }
  expect_complete_run(other, 8, 2000);
  EXPECT_NE(test::read_file(other / "leader.csv"), test::read_file(reference / "leader.csv"));
}

TEST_F(LockstepLaunchTest, KilledFollowerIsReportedAndTheLeaderGoesOnWithoutIt) {
  test::TempDir dir;
  const auto run_dir = dir.path() / "run";
  // Long enough that the kill lands mid-run; followers answer in about a millisecond a tick.
  test::Child up(up_args(run_dir, 3, 20000));
  ASSERT_TRUE(wait_for_rows(run_dir / "leader.csv", 300 * kFollowers, 60s));
  const auto pids = recorded_pids(run_dir);
  const auto killed_at = std::chrono::steady_clock::now();
  ASSERT_EQ(::kill(pids.at("follower-3"), SIGKILL), 0);
  // The launcher's line naming it, within 2 s.
  bool reported = false;
  while (!reported && std::chrono::steady_clock::now() - killed_at < 2s) {
    const auto line = up.read_line(100ms);
    reported = line && line->find("follower-3") != std::string::npos && line->find("signal 9") != std::string::npos;
  }
  EXPECT_TRUE(reported) << "no launcher line naming follower-3 and signal 9 within 2 s";
  // The run goes on to the last tick with the smaller live set (exit 1: one service died).
  std::optional<int> status;
  while (!(status = up.wait(100ms))) up.read_line(100ms);
  EXPECT_TRUE(WIFEXITED(*status));

  const auto rows = leader_rows(run_dir);
  ASSERT_FALSE(rows.empty());
  EXPECT_EQ(rows.back().k, 19999u) << "the leader did not reach the last tick";
  // From the tick the leader announces, follower-3 (producer 4) is gone and the live set is 5.
  uint32_t first_smaller = 0;
  for (const auto& row : rows) {
    if (row.live == kFollowers - 1) {
      first_smaller = row.k;
      break;
    }
  }
  ASSERT_GT(first_smaller, 0u);
  for (const auto& row : rows) {
    if (row.k < first_smaller) {
      EXPECT_EQ(row.live, static_cast<uint32_t>(kFollowers));
    } else {
      EXPECT_EQ(row.live, static_cast<uint32_t>(kFollowers - 1));
      EXPECT_NE(row.producer, probe::follower_id(3));
    }
  }
  expect_all_gone(pids);
}

TEST_F(LockstepLaunchTest, StoppedFollowerIsWaitedForNotDropped) {
  test::TempDir dir;
  const auto run_dir = dir.path() / "run";
  const uint32_t ticks = 1500;
  test::Child up(up_args(run_dir, 11, ticks), dir.path() / "launcher.log");
  ASSERT_TRUE(wait_for_rows(run_dir / "leader.csv", 200 * kFollowers, 60s));
  const auto pids = recorded_pids(run_dir);
  const auto stopped_at = std::chrono::steady_clock::now();
  ASSERT_EQ(::kill(pids.at("follower-2"), SIGSTOP), 0);
  std::this_thread::sleep_for(5s);
  ASSERT_EQ(::kill(pids.at("follower-2"), SIGCONT), 0);
  const auto status = up.wait(60s);
  ASSERT_TRUE(status.has_value());
  EXPECT_EQ(*status, 0) << test::read_file(dir.path() / "launcher.log");
  EXPECT_GE(std::chrono::steady_clock::now() - stopped_at, 5s);
  expect_complete_run(run_dir, 11, ticks);  // nobody dropped, every value as the seed says
}

TEST_F(LockstepLaunchTest, DownLeavesNoProcessBehind) {
  test::TempDir dir;
  const auto run_dir = dir.path() / "run";
  test::Child up({shoal_.string(), "up", "-d", "-f", manifest_.string(), "--run-dir", run_dir.string(),
                  "--seed", "1", "--var", "TICKS=100000000"},
                 dir.path() / "up.log");
  ASSERT_TRUE(up.wait(30s).has_value()) << "up -d did not return";
  ASSERT_TRUE(wait_for_rows(run_dir / "leader.csv", 100 * kFollowers, 60s));
  // A follower stopped by SIGSTOP must be torn down too.
  const auto pids = recorded_pids(run_dir);
  ::kill(pids.at("follower-1"), SIGSTOP);
  test::Child down({shoal_.string(), "down", "--run-dir", run_dir.string()}, dir.path() / "down.log");
  const auto status = down.wait(30s);
  ASSERT_TRUE(status.has_value());
  EXPECT_EQ(*status, 0) << test::read_file(dir.path() / "down.log");
  expect_all_gone(pids);
}

TEST_F(LockstepLaunchTest, CtrlCOnUpLeavesNoProcessBehind) {
  test::TempDir dir;
  const auto run_dir = dir.path() / "run";
  test::Child up(up_args(run_dir, 1, 100000000), dir.path() / "up.log");
  ASSERT_TRUE(wait_for_rows(run_dir / "leader.csv", 100 * kFollowers, 60s));
  const auto pids = recorded_pids(run_dir);
  up.signal(SIGINT);
  const auto status = up.wait(30s);
  ASSERT_TRUE(status.has_value()) << "shoal up did not end on SIGINT";
  expect_all_gone(pids);
}

}  // namespace
}  // namespace shoal
