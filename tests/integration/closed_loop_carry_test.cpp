// Closed-loop carry with the physics (issue 4, "What it must show"): the paper scenario without
// its obstacle, 60 s, run by the in-process engine (every core: physics, channel, ROSV, four
// vehicle agents) in force mode with the stiff drives, once with the arm task of DESIGN.md ("The
// arm": v_e undoes the vehicle's own rotation, vehicles.arm.task = rigid) and once with v_e = 0
// (zero: every arm a spring held at its initial posture). From truth.csv, over every vehicle row of every tick: the
// joint tracking error |q_ref − q| (`q_err_rad`, the worst joint of the vehicle) and the weld
// force (`weld_force_n`), maximum and RMS; and the object's tilt (max |roll|, |pitch|).
//
// Two set-ups, each shared by both runs:
//   calm:       the scenario as it is, no obstacle;
//   turning:    every vehicle's IMU reads 2° off on each axis (sensors.imu.orientation_bias_deg),
//               so each attitude PID turns its vehicle by about 2° in roll, pitch and yaw while
//               it holds the object: the vehicles rotate relative to the object, where v_e matters.
//
// Measured over the whole 60 s with the paper scenario of 2026-12-13, seed 1 (seeds 2 and 3,
// counted from t = 5 s, gave the same ratios within 20 %):
//   set-up   arm task   q_err max / RMS [rad]   weld force max / RMS [N]   weld moment max / RMS [N·m]   tilt max [rad]
//   calm     DESIGN     0.0055 / 0.0031          26.3 / 16.1                5.9 / 3.0                     0.0036
//   calm     v_e = 0    0.0112 / 0.0051          26.3 / 16.1                10.1 / 5.2                    0.0192
//   turning  DESIGN     0.0065 / 0.0033          27.7 / 16.1                6.9 / 3.4                     0.0089
//   turning  v_e = 0    0.0248 / 0.0077          26.7 / 16.2                14.8 / 5.9                    0.0564
// v_e = 0 doubles the joint error or worse, loads the welds' moment 1.7–2.1 times as much and
// lets the hulls tilt the object five to six times as much. The welds' linear force is the same
// for both (it is mostly the object's net weight share, 12.5 N, and drag): an arm that fights its
// weld by turning shows in the weld's moment (`weld_torque_nm`), not its force. Under stronger
// disturbances the DESIGN.md v_e, which takes the object as not rotating, gave the higher weld
// force peaks: 81 N against 27 N with a 5° IMU bias, 126 N against 85 N with a 0.3 m/s current
// across the track, 160 N against 45 N with 3° IMU noise; with a 0.1 m/s current the two were
// equal. So the weld force is held to bounds only.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "shoal/common/scenario.hpp"
#include "shoal/deploy/inprocess_engine.hpp"
#include "test_support.hpp"

namespace shoal::deploy {
namespace {

// Bounds with the DESIGN.md v_e, from the figures above with margin.
constexpr double kQErrMax_rad = 0.01;
constexpr double kQErrRms_rad = 0.005;
constexpr double kWeldForceMax_n = 40.0;
constexpr double kWeldForceRms_n = 20.0;
constexpr double kWeldTorqueMax_nm = 10.0;
constexpr double kWeldTorqueRms_nm = 5.0;
// How much worse v_e = 0 must be (measured: q_err max ×2.0–3.8, RMS ×1.6–2.3, tilt ×5–6).
constexpr double kWorseQErrMax = 1.5;
constexpr double kWorseQErrRms = 1.3;
constexpr double kWorseTilt = 3.0;
constexpr double kWorseWeldTorqueMax = 1.4;  // measured ×1.7–2.1
constexpr double kWorseWeldTorqueRms = 1.3;  // measured ×1.7

struct CarryFigures {
  double q_err_max_rad = 0.0;
  double q_err_rms_rad = 0.0;
  double weld_force_max_n = 0.0;
  double weld_force_rms_n = 0.0;
  double weld_torque_max_nm = 0.0;
  double weld_torque_rms_nm = 0.0;
  double object_tilt_max_rad = 0.0;  // max |roll|, |pitch| of the object
};

std::vector<std::string> csv_cells(const std::string& line) {
  std::vector<std::string> cells;
  std::istringstream in(line);
  for (std::string cell; std::getline(in, cell, ',');) cells.push_back(cell);
  return cells;
}

// The figures of a run's truth.csv (columns by their names in docs/records.md).
CarryFigures carry_figures(const std::filesystem::path& truth_csv) {
  std::ifstream in(truth_csv);
  std::string line;
  if (!std::getline(in, line)) throw std::runtime_error("no header in " + truth_csv.string());
  const std::vector<std::string> header = csv_cells(line);
  const auto column = [&](const std::string& name) {
    const auto found = std::find(header.begin(), header.end(), name);
    if (found == header.end()) throw std::runtime_error("no column " + name + " in " + truth_csv.string());
    return static_cast<std::size_t>(found - header.begin());
  };
  const std::size_t body = column("body"), q_err = column("q_err_rad"), weld = column("weld_force_n"),
                    torque = column("weld_torque_nm"), roll = column("roll"), pitch = column("pitch");
  CarryFigures figures;
  double q_err_sq = 0.0, weld_sq = 0.0, torque_sq = 0.0;
  long vehicle_rows = 0;
  while (std::getline(in, line)) {
    const std::vector<std::string> cells = csv_cells(line);
    if (cells[body] == "object") {
      figures.object_tilt_max_rad = std::max(
          {figures.object_tilt_max_rad, std::abs(std::stod(cells[roll])), std::abs(std::stod(cells[pitch]))});
    }
    if (!vehicle_index(cells[body])) continue;
    const double q_err_rad = std::stod(cells[q_err]);
    const double weld_n = std::stod(cells[weld]);
    const double torque_nm = std::stod(cells[torque]);
    figures.weld_torque_max_nm = std::max(figures.weld_torque_max_nm, torque_nm);
    torque_sq += torque_nm * torque_nm;
    figures.q_err_max_rad = std::max(figures.q_err_max_rad, q_err_rad);
    figures.weld_force_max_n = std::max(figures.weld_force_max_n, weld_n);
    q_err_sq += q_err_rad * q_err_rad;
    weld_sq += weld_n * weld_n;
    ++vehicle_rows;
  }
  if (vehicle_rows == 0) throw std::runtime_error("no vehicle rows in " + truth_csv.string());
  figures.q_err_rms_rad = std::sqrt(q_err_sq / static_cast<double>(vehicle_rows));
  figures.weld_force_rms_n = std::sqrt(weld_sq / static_cast<double>(vehicle_rows));
  figures.weld_torque_rms_nm = std::sqrt(torque_sq / static_cast<double>(vehicle_rows));
  return figures;
}

const char* task_name(ArmTask task) { return task == ArmTask::kZero ? "v_e = 0" : "DESIGN.md v_e"; }

// The paper scenario without obstacles for 60 s, plus `overrides`, carried with `task`.
CarryFigures carry(const std::vector<std::string>& overrides, ArmTask task) {
  std::vector<std::string> sets = {"obstacles=[]", "run.duration_s=60", "control.mode=force",
                                   "control.transport.enabled=false",  // transport needs guidance
                                   "vehicles.arm.task=" + std::string(to_string(task))};
  sets.insert(sets.end(), overrides.begin(), overrides.end());
  const Scenario scenario = load_scenario(test::source_dir() / "deploy" / "scenarios" / "paper.yaml", sets);
  test::TempDir records;
  InprocessOptions options;
  options.run_dir = records.path();
  run_inprocess(scenario, options);
  const CarryFigures f = carry_figures(records.path() / "truth.csv");
  std::printf("%-13s q_err max %.4f rms %.4f rad; weld force max %.1f rms %.1f N; weld torque max %.1f rms %.1f "
              "N·m; object tilt max %.4f rad\n",
              task_name(task), f.q_err_max_rad, f.q_err_rms_rad, f.weld_force_max_n, f.weld_force_rms_n,
              f.weld_torque_max_nm, f.weld_torque_rms_nm, f.object_tilt_max_rad);
  return f;
}

void expect_within_bounds(const CarryFigures& f, ArmTask task) {
  SCOPED_TRACE(task_name(task));
  EXPECT_LT(f.weld_force_max_n, kWeldForceMax_n);
  EXPECT_LT(f.weld_force_rms_n, kWeldForceRms_n);
  if (task == ArmTask::kZero) return;  // its joint errors are the point of the comparison
  EXPECT_LT(f.q_err_max_rad, kQErrMax_rad);
  EXPECT_LT(f.q_err_rms_rad, kQErrRms_rad);
  EXPECT_LT(f.weld_torque_max_nm, kWeldTorqueMax_nm);
  EXPECT_LT(f.weld_torque_rms_nm, kWeldTorqueRms_nm);
}

void expect_v_e_zero_worse(const CarryFigures& design, const CarryFigures& zero) {
  EXPECT_GT(zero.q_err_max_rad, kWorseQErrMax * design.q_err_max_rad);
  EXPECT_GT(zero.q_err_rms_rad, kWorseQErrRms * design.q_err_rms_rad);
  EXPECT_GT(zero.object_tilt_max_rad, kWorseTilt * design.object_tilt_max_rad);
  EXPECT_GT(zero.weld_torque_max_nm, kWorseWeldTorqueMax * design.weld_torque_max_nm);
  EXPECT_GT(zero.weld_torque_rms_nm, kWorseWeldTorqueRms * design.weld_torque_rms_nm);
}

class ClosedLoopCarryTest : public test::ShoalTest {
 protected:
  void compare(const std::vector<std::string>& overrides) {
    const CarryFigures design = carry(overrides, ArmTask::kRigid);
    const CarryFigures zero = carry(overrides, ArmTask::kZero);
    expect_within_bounds(design, ArmTask::kRigid);
    expect_within_bounds(zero, ArmTask::kZero);
    expect_v_e_zero_worse(design, zero);
  }
};

TEST_F(ClosedLoopCarryTest, CalmCarryHoldsItsBoundsAndVeZeroDoublesTheJointError) { compare({}); }

TEST_F(ClosedLoopCarryTest, VehiclesTurningAgainstTheObjectHoldTheBoundsAndVeZeroIsWorse) {
  compare({"sensors.imu.orientation_bias_deg=2"});
}

}  // namespace
}  // namespace shoal::deploy
