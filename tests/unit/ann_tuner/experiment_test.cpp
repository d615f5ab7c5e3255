// Fault campaigns (ann_tuner experiment.hpp): the campaign file's keys and its refusals, each
// case's `--set`s, and the table from results.csv rows (a fault that did nothing shows as NO).
#include "shoal/ann_tuner/experiment.hpp"

#include <gtest/gtest.h>

#include "shoal/ann_tuner/input_error.hpp"
#include "test_support.hpp"

namespace shoal::ann_tuner {
namespace {

class ExperimentTest : public test::ShoalTest {
 protected:
  test::TempDir dir_;
  std::filesystem::path scenario_ = dir_.write("s.yaml", "name: s\n");

  ExperimentPlan load(const std::string& text) const { return load_experiment(dir_.write("c.yaml", text)); }
  std::string error(const std::string& text) const {
    try {
      load(text);
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  }
};

TEST_F(ExperimentTest, ReadsACampaign) {
  const ExperimentPlan plan = load(
      "scenario: s.yaml\nseeds: 2\nfirst_seed: 5\nset: [run.duration_s=20]\n"
      "cases:\n  - name: baseline\n"
      "  - name: cut\n    faults: [{kind: cut_downlink, at_s: 2}]\n    set: [failsafe.enabled=true]\n");
  EXPECT_EQ(plan.name, "c");
  EXPECT_EQ(plan.scenario, std::filesystem::weakly_canonical(scenario_));
  EXPECT_EQ(plan.mode, "inprocess");
  EXPECT_EQ(plan.seeds, 2);
  EXPECT_EQ(plan.first_seed, 5u);
  ASSERT_EQ(plan.cases.size(), 2u);
  EXPECT_EQ(plan.cases[0].faults_yaml, "[]");
  EXPECT_EQ(case_sets(plan, plan.cases[0]), (std::vector<std::string>{"run.duration_s=20", "faults=[]"}));
  EXPECT_EQ(case_sets(plan, plan.cases[1]),
            (std::vector<std::string>{"run.duration_s=20", "faults=[{kind: cut_downlink, at_s: 2}]",
                                      "failsafe.enabled=true"}));
}

TEST_F(ExperimentTest, RefusesWhatIsNotACampaign) {
  EXPECT_NE(error("cases: [{name: a}]\n").find("'scenario' is missing"), std::string::npos);
  EXPECT_NE(error("scenario: nowhere.yaml\ncases: [{name: a}]\n").find("is not a file"), std::string::npos);
  EXPECT_NE(error("scenario: s.yaml\ncases: []\n").find("cases: a list of at least one case"), std::string::npos);
  EXPECT_NE(error("scenario: s.yaml\ncases: [{name: a}, {name: a}]\n").find("given twice"), std::string::npos);
  EXPECT_NE(error("scenario: s.yaml\ncases: [{name: 'a b'}]\n").find("letters, digits"), std::string::npos);
  EXPECT_NE(error("scenario: s.yaml\nmode: fast\ncases: [{name: a}]\n").find("inprocess, lockstep or realtime"),
            std::string::npos);
  EXPECT_NE(error("scenario: s.yaml\nseed: 3\ncases: [{name: a}]\n").find("key 'seed' is not known"), std::string::npos);
  EXPECT_NE(error("scenario: s.yaml\ncases: [{name: a, fault: []}]\n").find("cases.0: key 'fault' is not known"),
            std::string::npos);
  EXPECT_NE(error("scenario: s.yaml\nset: [nokey]\ncases: [{name: a}]\n").find("KEY=VALUE"), std::string::npos);
}

TEST_F(ExperimentTest, TheTableSaysWhichCasesHadAFaultThatDidNothing) {
  const ExperimentPlan plan =
      load("scenario: s.yaml\ncases:\n  - name: base\n  - name: cut\n    faults: [{kind: cut_downlink, at_s: 2}]\n");
  Table results;
  results.rows = {
      {{"case", "base"}, {"success", "true"}, {"fault_checks.all_took_effect", "true"}, {"delta", "0.6"}},
      {{"case", "cut"}, {"success", "false"}, {"fault_checks.all_took_effect", "true"},
       {"failsafe.tripped", "true"}, {"fault_checks.faults.0.detected_after_s", "19"},
       {"fault_checks.faults.0.max_lateral_after_m", "0.04"}},
      {{"case", "cut"}, {"success", "true"}, {"fault_checks.all_took_effect", "false"},
       {"fault_checks.faults.0.detected_after_s", "21"}, {"delta", "0.7"}},
  };
  const Table table = experiment_table(plan, results);
  ASSERT_EQ(table.rows.size(), 2u);
  EXPECT_EQ(table.rows[0].at("faults_took_effect"), "n/a");
  EXPECT_EQ(table.rows[0].at("succeeded"), "1");
  EXPECT_EQ(table.rows[0].at("delta_m"), "0.600");
  EXPECT_EQ(table.rows[1].at("runs"), "2");
  EXPECT_EQ(table.rows[1].at("faults_took_effect"), "NO: 1 of 2 runs");
  EXPECT_EQ(table.rows[1].at("failsafe_runs"), "1");
  EXPECT_EQ(table.rows[1].at("detected_after_s"), "20.00 (2 runs)");
  EXPECT_NE(experiment_markdown(plan, table).find("| cut | 1 | 2 | 1 | NO: 1 of 2 runs |"), std::string::npos);
}

}  // namespace
}  // namespace shoal::ann_tuner
