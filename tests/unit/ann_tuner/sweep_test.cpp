// Sweeps (issue 14): the grid syntax, the plan's order, metrics flattened to columns, the summary's
// mean and 95 % interval, and — against a stand-in `shoal` that writes a run folder the way
// `shoal run` does — a 2 × 2 × 2-seed sweep that gives 8 rows with the right grid values and,
// killed mid-way, resumes to the same results.csv without running anything twice.
#include "shoal/ann_tuner/sweep.hpp"

#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <set>
#include <sstream>
#include <thread>

#include "shoal/ann_tuner/input_error.hpp"
#include "test_support.hpp"

namespace shoal::ann_tuner {
namespace {

TEST(SweepGridTest, ScalarsByCommaListsBySemicolon) {
  EXPECT_EQ(parse_grid("comms.loss=0, 0.1,0.3"), (SweepGrid{"comms.loss", {"0", "0.1", "0.3"}}));
  EXPECT_EQ(parse_grid("obstacles.0.center_m=[40,0,11];[40, 0.5, 11]"),
            (SweepGrid{"obstacles.0.center_m", {"[40,0,11]", "[40, 0.5, 11]"}}));
  EXPECT_EQ(parse_grid("comms.profile=ideal"), (SweepGrid{"comms.profile", {"ideal"}}));
  EXPECT_THROW(parse_grid("comms.loss"), InputError);
  EXPECT_THROW(parse_grid("=1,2"), InputError);
  EXPECT_THROW(parse_grid("comms.loss=0,,1"), InputError);
}

TEST(SweepPlanTest, TheLastGridVariesFastestAndTheSeedsOfAPointStayTogether) {
  const std::vector<SweepGrid> grids{{"a", {"1", "2"}}, {"b", {"x", "y", "z"}}};
  const std::vector<SweepRun> runs = sweep_runs(grids, 2, 5);
  ASSERT_EQ(runs.size(), 12u);
  EXPECT_EQ(runs[0], (SweepRun{0, {"1", "x"}, 5}));
  EXPECT_EQ(runs[1], (SweepRun{1, {"1", "x"}, 6}));
  EXPECT_EQ(runs[2], (SweepRun{2, {"1", "y"}, 5}));
  EXPECT_EQ(runs[11], (SweepRun{11, {"2", "z"}, 6}));
  EXPECT_EQ(grid_sets(grids, runs[7]), (std::vector<std::string>{"a=2", "b=x"}));
  // No grid: one point, the seeds alone.
  EXPECT_EQ(sweep_runs({}, 3, 1), (std::vector<SweepRun>{{0, {}, 1}, {1, {}, 2}, {2, {}, 3}}));
}

TEST(SweepMetricsTest, NestedObjectsAndArraysBecomeDottedColumns) {
  const auto j = nlohmann::json::parse(R"({"success": true, "l": 3.25, "failure_reasons": ["a", "b"],
      "passages": [{"l": 1.5, "side": "port"}], "contacts": {"count": 0, "first_t": null}})");
  const std::map<std::string, std::string> flat = flatten_metrics(j);
  EXPECT_EQ(flat, (std::map<std::string, std::string>{{"success", "true"},
                                                      {"l", "3.25"},
                                                      {"failure_reasons", "[a;b]"},
                                                      {"passages.0.l", "1.5"},
                                                      {"passages.0.side", "port"},
                                                      {"contacts.count", "0"},
                                                      {"contacts.first_t", ""}}));
}

TEST(SweepTableTest, CellsWithCommasOrQuotesRoundTrip) {
  test::TempDir dir;
  Table t;
  t.columns = {"run", "reason"};
  t.rows = {{{"run", "0"}, {"reason", "it got to 0.09 m, \"stuck\""}}, {{"run", "1"}}};
  write_table(dir.path() / "t.csv", t);
  const Table back = read_table(dir.path() / "t.csv");
  EXPECT_EQ(back.columns, t.columns);
  EXPECT_EQ(back.rows, t.rows);
}

TEST(SweepSummaryTest, MeanAndStudentIntervalPerGridPoint) {
  const std::vector<SweepGrid> grids{{"comms.loss", {"0", "0.5"}}};
  const std::vector<SweepRun> plan = sweep_runs(grids, 3, 1);
  Table results;
  results.columns = {"run", "comms.loss", "seed", "status", "reason", "delta", "success", "side"};
  const double deltas[] = {1.0, 2.0, 3.0, 5.0, 5.0, 5.0};
  for (std::size_t r = 0; r < plan.size(); ++r) {
    results.rows.push_back({{"run", std::to_string(r)},
                            {"comms.loss", plan[r].values[0]},
                            {"seed", std::to_string(plan[r].seed)},
                            {"status", r == 0 ? "collided" : "ok"},
                            {"delta", std::to_string(deltas[r])},
                            {"success", r < 2 ? "false" : "true"},
                            {"side", "port"}});
  }
  const Table s = summarise(grids, plan, results);
  EXPECT_EQ(s.columns, (std::vector<std::string>{"comms.loss", "runs", "ok", "delta.mean", "delta.ci95", "delta.n",
                                                 "success.mean", "success.ci95", "success.n"}));
  ASSERT_EQ(s.rows.size(), 2u);
  EXPECT_EQ(s.rows[0].at("comms.loss"), "0");
  EXPECT_EQ(s.rows[0].at("runs"), "3");
  EXPECT_EQ(s.rows[0].at("ok"), "2");
  EXPECT_EQ(s.rows[0].at("delta.mean"), "2");
  // sd 1, n 3: t(0.975, 2) · 1 / √3 = 4.303 / 1.7320508…
  EXPECT_NEAR(std::stod(s.rows[0].at("delta.ci95")), 4.303 / std::sqrt(3.0), 1e-9);
  EXPECT_NEAR(std::stod(s.rows[0].at("success.mean")), 1.0 / 3.0, 1e-9);
  EXPECT_EQ(s.rows[1].at("delta.mean"), "5");
  EXPECT_EQ(s.rows[1].at("delta.ci95"), "0");
}

// args: run SCENARIO --mode M --seed S --set k=v ... --runs-dir DIR --no-plots
const char* kFakeShoal = R"(#!/bin/bash
set -eu
runs= ; seed= ; loss= ; lat=
while [ $# -gt 0 ]; do
  case "$1" in
    --runs-dir) runs=$2; shift 2 ;;
    --seed) seed=$2; shift 2 ;;
    --set) case "$2" in comms.loss=*) loss=${2#*=} ;; comms.extra_latency_s=*) lat=${2#*=} ;; esac; shift 2 ;;
    *) shift ;;
  esac
done
index=$(basename "$runs")
echo "start $index $$" >> "$FAKE_SHOAL_LOG"
dir="$runs/20260101-000000-fake-s$seed"
mkdir -p "$dir"
echo '{"finished": false}' > "$dir/manifest.json"
sleep "${FAKE_SHOAL_SLEEP:-0.05}"
delta=$(awk "BEGIN { printf \"%.6f\", $loss + $lat / 10 + $seed / 100 }")
extra=
if [ "$lat" = 1 ]; then extra=', "late": {"count": 1}'; fi
echo '{"completed": true, "finished": true}' > "$dir/manifest.json"
echo "{\"l\": 2.6, \"delta\": $delta, \"success\": true, \"failure_reasons\": [], \"passages\": [{\"l\": 2.6}], \"contacts\": {\"count\": 0}, \"clearance\": {\"object_obstacle_m\": 0.2}$extra}" > "$dir/metrics.json"
)";

class SweepRunTest : public ::testing::Test {
 protected:
  void SetUp() override {
    script_ = dir_.write("shoal", kFakeShoal);
    std::filesystem::permissions(script_, std::filesystem::perms::owner_all);
    options_.grids = {parse_grid("comms.loss=0,0.3"), parse_grid("comms.extra_latency_s=0,1")};
    options_.seeds = 2;
    options_.simulation.shoal_binary = script_;
    options_.simulation.scenario = "paper.yaml";
    options_.plots = false;
  }
  SweepOptions in(const std::string& name) const {
    SweepOptions o = options_;
    o.dir = dir_.path() / name;
    return o;
  }
  void use_log(const std::string& name) {
    log_ = dir_.path() / (name + ".log");
    ::setenv("FAKE_SHOAL_LOG", log_.c_str(), 1);
  }
  static std::string slurp(const std::filesystem::path& file) {
    std::ifstream in(file);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }
  test::TempDir dir_;
  std::filesystem::path script_, log_;
  SweepOptions options_;
};

TEST_F(SweepRunTest, EightRowsWithTheirGridValuesSeedsAndMetrics) {
  use_log("all");
  LocalPool pool(3);
  SweepOptions all = in("all");
  all.plots = true;
  all.plot_metrics = {"delta", "no.such.metric"};
  const Table results = run_sweep(all, pool);
  EXPECT_TRUE(std::filesystem::exists(all.dir / "plots" / "delta.png"));
  EXPECT_FALSE(std::filesystem::exists(all.dir / "plots" / "no.such.metric.png"));
  ASSERT_EQ(results.rows.size(), 8u);
  const Table file = read_table(dir_.path() / "all" / "results.csv");
  ASSERT_EQ(file.rows.size(), 8u);
  EXPECT_EQ(std::vector<std::string>(file.columns.begin(), file.columns.begin() + 6),
            (std::vector<std::string>{"run", "comms.loss", "comms.extra_latency_s", "seed", "status", "reason"}));
  const char* loss[] = {"0", "0", "0", "0", "0.3", "0.3", "0.3", "0.3"};
  const char* latency[] = {"0", "0", "1", "1", "0", "0", "1", "1"};
  for (std::size_t r = 0; r < 8; ++r) {
    const auto& row = file.rows[r];
    EXPECT_EQ(row.at("run"), std::to_string(r));
    EXPECT_EQ(row.at("comms.loss"), loss[r]);
    EXPECT_EQ(row.at("comms.extra_latency_s"), latency[r]);
    EXPECT_EQ(row.at("seed"), std::to_string(1 + r % 2));
    EXPECT_EQ(row.at("status"), "ok");
    // The stand-in's delta = loss + latency / 10 + seed / 100: each run got its own values.
    EXPECT_NEAR(std::stod(row.at("delta")),
                std::stod(loss[r]) + std::stod(latency[r]) / 10 + static_cast<double>(1 + r % 2) / 100, 1e-9);
    EXPECT_EQ(row.at("passages.0.l"), "2.6");
    // A metric only some runs have widened the header; the others leave it empty.
    EXPECT_EQ(row.count("late.count"), latency[r] == std::string("1") ? 1u : 0u);
  }
  const Table summary = read_table(dir_.path() / "all" / "summary.csv");
  ASSERT_EQ(summary.rows.size(), 4u);
  EXPECT_EQ(summary.rows[3].at("comms.loss"), "0.3");
  EXPECT_EQ(summary.rows[3].at("comms.extra_latency_s"), "1");
  EXPECT_EQ(summary.rows[3].at("runs"), "2");
  EXPECT_NEAR(std::stod(summary.rows[3].at("delta.mean")), 0.3 + 0.1 + 0.015, 1e-9);
}

TEST_F(SweepRunTest, KilledMidWayResumesToTheSameRowsWithNoRunTwice) {
  ::setenv("FAKE_SHOAL_SLEEP", "0.3", 1);
  use_log("reference");
  {
    LocalPool pool(2);
    run_sweep(in("reference"), pool);
  }
  use_log("killed");
  const SweepOptions killed = in("killed");
  const std::filesystem::path csv = killed.dir / "results.csv";
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    LocalPool pool(2);
    run_sweep(killed, pool);
    ::_exit(0);
  }
  std::size_t rows_at_kill = 0;
  for (int i = 0; i < 400 && rows_at_kill < 3; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(25));
    if (std::filesystem::exists(csv)) rows_at_kill = read_table(csv, true).rows.size();
  }
  ASSERT_GE(rows_at_kill, 3u);
  ::kill(child, SIGKILL);
  int status = 0;
  ::waitpid(child, &status, 0);
  const Table before = read_table(csv, true);
  ASSERT_LT(before.rows.size(), 8u) << "the sweep finished before the kill";
  const std::string log_at_kill = slurp(log_);

  LocalPool pool(2);
  run_sweep(killed, pool);
  EXPECT_EQ(slurp(csv), slurp(in("reference").dir / "results.csv"));
  EXPECT_EQ(slurp(killed.dir / "summary.csv"), slurp(in("reference").dir / "summary.csv"));
  std::set<std::string> done_before;
  for (const auto& row : before.rows) {
    std::ostringstream name;
    name << std::setw(4) << std::setfill('0') << row.at("run");
    done_before.insert(name.str());
  }
  std::istringstream after(slurp(log_).substr(log_at_kill.size()));
  std::string word, index;
  pid_t pid = 0;
  std::size_t restarted = 0;
  while (after >> word >> index >> pid) {
    EXPECT_FALSE(done_before.count(index)) << "run " << index << " ran twice";
    ++restarted;
  }
  EXPECT_EQ(restarted + before.rows.size(), 8u);
}

TEST_F(SweepRunTest, AFolderOfAnotherSweepIsRefused) {
  use_log("other");
  LocalPool pool(2);
  run_sweep(in("other"), pool);
  SweepOptions changed = in("other");
  changed.seeds = 3;
  EXPECT_THROW(run_sweep(changed, pool), InputError);
}

}  // namespace
}  // namespace shoal::ann_tuner
