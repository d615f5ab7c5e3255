// The campaign runner against a stand-in `shoal` (a bash script that writes a run folder the
// way `shoal run` does, with l a known function of the parameters): every row arrives, a
// failed run is recorded with its reason, and a campaign killed by SIGKILL mid-way takes its
// runs with it and resumes to the same dataset.csv as an uninterrupted one, no run done twice.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <iomanip>
#include <set>
#include <sstream>
#include <thread>

#include "shoal/ann_tuner/campaign.hpp"
#include "shoal/ann_tuner/design.hpp"
#include "test_support.hpp"

namespace shoal::ann_tuner {
namespace {

// args: run SCENARIO --mode M --seed S --set k=v ... --runs-dir DIR --no-plots
const char* kFakeShoal = R"(#!/bin/bash
set -eu
runs= ; R= ; ks= ; ko=
while [ $# -gt 0 ]; do
  case "$1" in
    --runs-dir) runs=$2; shift 2 ;;
    --set) case "$2" in potentials.R=*) R=${2#*=} ;; potentials.k_s=*) ks=${2#*=} ;; potentials.k_o=*) ko=${2#*=} ;; esac; shift 2 ;;
    *) shift ;;
  esac
done
index=$(basename "$runs")
echo "start $index $$" >> "$FAKE_SHOAL_LOG"
dir="$runs/20260101-000000-fake-s1"
mkdir -p "$dir"
echo '{"finished": false}' > "$dir/manifest.json"
echo "t,x" > "$dir/truth.csv"
sleep "${FAKE_SHOAL_SLEEP:-0.05}"
if [ "$ko" = 7 ]; then echo '{"completed": false, "error": "fake failure"}' > "$dir/manifest.json"; exit 1; fi
l=$(awk "BEGIN { printf \"%.6f\", $R / 2 + $ks / 10 }")
echo '{"completed": true, "finished": true}' > "$dir/manifest.json"
echo "{\"l\": $l, \"delta\": 0.1, \"success\": true, \"failure_reasons\": [], \"passages\": [{\"l_signed\": -$l}], \"contacts\": {\"count\": 0}, \"clearance\": {\"object_obstacle_m\": 0.2, \"vehicle_obstacle_m\": 0.3}}" > "$dir/metrics.json"
)";

class CampaignTest : public ::testing::Test {
 protected:
  void SetUp() override {
    script_ = dir_.write("shoal", kFakeShoal);
    std::filesystem::permissions(script_, std::filesystem::perms::owner_all);
    command_.shoal_binary = script_;
    command_.scenario = "paper.yaml";
    DesignOptions design;
    design.size = 12;
    design.seed = 4;
    for (const auto& levels : maximin_latin_hypercube(design)) requests_.push_back({requests_.size(), values_of(levels), 1});
  }
  CampaignFiles files(const std::string& name) const {
    return {dir_.path() / name / "dataset.csv", dir_.path() / name / "runs", dir_.path() / name / "runs.log"};
  }
  static std::string slurp(const std::filesystem::path& file) {
    std::ifstream in(file);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }
  void use_log(const std::string& name) {
    log_ = dir_.path() / (name + ".log");
    ::setenv("FAKE_SHOAL_LOG", log_.c_str(), 1);
  }
  test::TempDir dir_;
  std::filesystem::path script_, log_;
  SimulationCommand command_;
  std::vector<RunRequest> requests_;
};

TEST_F(CampaignTest, EveryRowArrivesWithItsStatus) {
  use_log("all");
  LocalPool pool(3);
  const auto rows = Campaign(files("all")).run(requests_, pool, command_, "test");
  ASSERT_EQ(rows.size(), requests_.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i].request, requests_[i]);
    if (requests_[i].values[9] == 7) {
      EXPECT_EQ(rows[i].status, RunStatus::kFailed);
      EXPECT_NE(rows[i].reason.find("fake failure"), std::string::npos) << rows[i].reason;
      EXPECT_FALSE(rows[i].l_m);
    } else {
      EXPECT_EQ(rows[i].status, RunStatus::kOk) << rows[i].reason;
      EXPECT_NEAR(*rows[i].l_m, requests_[i].values[0] / 2 + requests_[i].values[1] / 10, 1e-6);
      EXPECT_NEAR(*rows[i].l_signed_m, -*rows[i].l_m, 1e-12);
    }
  }
  EXPECT_EQ(read_dataset(files("all").csv), rows);
  // The records are gone, scenario-side files kept.
  EXPECT_FALSE(std::filesystem::exists(files("all").runs_dir / "0000" / "20260101-000000-fake-s1" / "truth.csv"));
  EXPECT_TRUE(std::filesystem::exists(files("all").runs_dir / "0000" / "20260101-000000-fake-s1" / "metrics.json"));
}

bool alive(pid_t pid) {
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  if (!stat) return false;
  std::string text((std::istreambuf_iterator<char>(stat)), {});
  const auto close = text.rfind(')');
  return close != std::string::npos && text.size() > close + 2 && text[close + 2] != 'Z';
}

TEST_F(CampaignTest, KilledMidWayResumesToTheSameDatasetWithNoRunTwice) {
  ::setenv("FAKE_SHOAL_SLEEP", "0.3", 1);
  use_log("reference");
  {
    LocalPool pool(2);
    Campaign(files("reference")).run(requests_, pool, command_, "reference");
  }
  use_log("killed");
  const CampaignFiles killed = files("killed");
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    LocalPool pool(2);
    Campaign(killed).run(requests_, pool, command_, "killed");
    ::_exit(0);
  }
  // Kill the campaign once at least four rows are in (and two runs are under way).
  std::size_t rows_at_kill = 0;
  for (int i = 0; i < 400 && rows_at_kill < 4; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(25));
    if (std::filesystem::exists(killed.csv)) rows_at_kill = read_dataset(killed.csv, true).size();
  }
  ASSERT_GE(rows_at_kill, 4u);
  ::kill(child, SIGKILL);
  int status = 0;
  ::waitpid(child, &status, 0);
  const std::vector<RunResult> before = read_dataset(killed.csv, true);
  ASSERT_LT(before.size(), requests_.size()) << "the campaign finished before the kill";
  const std::string log_at_kill = slurp(log_);
  // Its runs died with it (parent-death signal).
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  std::istringstream lines(log_at_kill);
  std::string word, index;
  pid_t pid = 0;
  while (lines >> word >> index >> pid) EXPECT_FALSE(alive(pid)) << "run " << index << " (pid " << pid << ") outlived its campaign";

  LocalPool pool(2);
  Campaign(killed).run(requests_, pool, command_, "resumed");
  EXPECT_EQ(slurp(killed.csv), slurp(files("reference").csv));
  // No run that was in the CSV at the kill ran again.
  std::set<std::string> done_before;
  for (const RunResult& r : before) {
    std::ostringstream name;
    name << std::setw(4) << std::setfill('0') << r.request.index;
    done_before.insert(name.str());
  }
  std::istringstream after(slurp(log_).substr(log_at_kill.size()));
  std::size_t restarted = 0;
  while (after >> word >> index >> pid) {
    EXPECT_FALSE(done_before.count(index)) << "run " << index << " ran twice";
    ++restarted;
  }
  EXPECT_EQ(restarted, requests_.size() - before.size());
  ::unsetenv("FAKE_SHOAL_SLEEP");
}

TEST_F(CampaignTest, AnotherDesignsCsvIsRefused) {
  use_log("other");
  LocalPool pool(2);
  std::vector<RunRequest> first(requests_.begin(), requests_.begin() + 2);
  Campaign(files("other")).run(first, pool, command_, "first");
  std::vector<RunRequest> changed = first;
  changed[1].seed = 9;
  EXPECT_THROW(Campaign(files("other")).run(changed, pool, command_, "changed"), std::runtime_error);
}

}  // namespace
}  // namespace shoal::ann_tuner
