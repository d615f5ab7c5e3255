// Injected sensor faults (physics_server sensor_faults.hpp): the window in ticks, off / stuck /
// garbage on a vehicle's sensor and on the ROSV's USBL, only the named sensor and node touched,
// the count of altered samples in the end event, the garbage finite and seeded, and
// PhysicsCore writing the events to faults.csv.
#include "shoal/physics_server/sensor_faults.hpp"

#include <gtest/gtest.h>

#include "shoal/common/yaml_reader.hpp"
#include "shoal/physics_server/physics_core.hpp"
#include "test_support.hpp"

namespace shoal::physics {
namespace {

class SensorFaultsTest : public test::ShoalTest {
 protected:
  static Scenario with_faults(const std::string& faults) {
    return load_scenario_from_string("name: sensor-faults\nfaults:\n" + faults, "inline");
  }
  static VehicleSensorFrame fresh_frame(double value) {
    VehicleSensorFrame f;
    f.imu_fresh = f.dvl_fresh = f.depth_fresh = f.joints_fresh = f.obstacle_fresh = true;
    f.rpy_W_V.setConstant(value);
    f.w_V.setConstant(value);
    f.v_V.setConstant(value);
    f.depth_m = value;
    f.q.setConstant(value);
    f.p_V_obs = {Eigen::Vector3d::Constant(value)};
    return f;
  }
};

TEST_F(SensorFaultsTest, OffDropsTheNamedSensorOnlyInsideItsWindow) {
  SensorFaultSchedule faults(with_faults("  - {kind: sensor, at_s: 0.1, duration_s: 0.1, node: v1, sensor: dvl, mode: off}\n"));
  int off = 0;
  for (lockstep::TickIndex k = 0; k < 20; ++k) {
    const auto events = faults.advance(k);
    if (k == 5) {
      ASSERT_EQ(events.size(), 1u);
      EXPECT_TRUE(events[0].active);
      EXPECT_EQ(events[0].description, "started: sensor dvl of v1 off (scenario)");
    }
    if (k == 10) {
      ASSERT_EQ(events.size(), 1u);
      EXPECT_EQ(events[0].description, "ended: sensor dvl of v1 off (scenario); 5 samples altered");
    }
    VehicleSensorFrame v0 = fresh_frame(1.0), v1 = fresh_frame(1.0);
    faults.apply(0, v0);
    faults.apply(1, v1);
    EXPECT_TRUE(v0.dvl_fresh) << "another vehicle";
    EXPECT_TRUE(v1.imu_fresh && v1.depth_fresh && v1.joints_fresh && v1.obstacle_fresh) << "other sensors";
    EXPECT_EQ(v1.dvl_fresh, !(k >= 5 && k < 10)) << k;
    off += v1.dvl_fresh ? 0 : 1;
  }
  EXPECT_EQ(off, 5);
  EXPECT_EQ(faults.altered(1), 5u);
}

TEST_F(SensorFaultsTest, StuckRepeatsTheFirstTicksValuesAndStaysFresh) {
  SensorFaultSchedule faults(with_faults("  - {kind: sensor, at_s: 0, node: v0, sensor: imu, mode: stuck}\n"));
  for (lockstep::TickIndex k = 0; k < 10; ++k) {
    faults.advance(k);
    VehicleSensorFrame f = fresh_frame(static_cast<double>(k));
    faults.apply(0, f);
    EXPECT_TRUE(f.imu_fresh);
    EXPECT_EQ(f.rpy_W_V, Eigen::Vector3d::Zero()) << k;
    EXPECT_EQ(f.v_V, Eigen::Vector3d::Constant(static_cast<double>(k))) << "the DVL is not stuck";
  }
  const auto events = faults.finish(9);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].description, "run ended: sensor imu of v0 stuck (scenario); 10 samples altered");
}

TEST_F(SensorFaultsTest, GarbageIsFiniteSeededAndNotTheTruth) {
  const Scenario scenario =
      with_faults("  - {kind: sensor, at_s: 0, node: v2, sensor: obstacle, mode: garbage}\n"
                  "  - {kind: sensor, at_s: 0, node: rosv, sensor: usbl, mode: garbage}\n");
  SensorFaultSchedule a(scenario), b(scenario);
  for (lockstep::TickIndex k = 0; k < 50; ++k) {
    a.advance(k);
    b.advance(k);
    VehicleSensorFrame fa = fresh_frame(1.0), fb = fresh_frame(1.0);
    a.apply(2, fa);
    b.apply(2, fb);
    ASSERT_FALSE(fa.p_V_obs.empty());
    ASSERT_LE(fa.p_V_obs.size(), 8u);
    ASSERT_EQ(fa.p_V_obs, fb.p_V_obs) << "the same seed gives the same garbage";
    for (const auto& p : fa.p_V_obs) {
      EXPECT_TRUE(p.allFinite());
      EXPECT_LE(p.cwiseAbs().maxCoeff(), scenario.sensors.obstacle.range_m);
      EXPECT_NE(p, Eigen::Vector3d::Constant(1.0));
    }
    RosvSensorFrame rosv;
    rosv.usbl_fresh = true;
    rosv.p_R_ref = {0.0, 0.0, 10.0};
    a.apply_rosv(rosv);
    EXPECT_TRUE(rosv.usbl_fresh);
    EXPECT_TRUE(rosv.p_R_ref.allFinite());
    EXPECT_NE(rosv.p_R_ref, Eigen::Vector3d(0.0, 0.0, 10.0));
  }
}

TEST_F(SensorFaultsTest, AFaultOnASensorThatIsNeverFreshAltersNothing) {
  SensorFaultSchedule faults(with_faults("  - {kind: sensor, at_s: 0, node: rosv, sensor: usbl, mode: off}\n"));
  for (lockstep::TickIndex k = 0; k < 10; ++k) {
    faults.advance(k);
    RosvSensorFrame rosv;  // no fix this tick
    faults.apply_rosv(rosv);
  }
  EXPECT_EQ(faults.altered(1), 0u);
  EXPECT_EQ(faults.finish(9).at(0).description, "run ended: sensor usbl of rosv off (scenario); 0 samples altered");
}

TEST_F(SensorFaultsTest, TheLoaderRefusesASensorTheNodeDoesNotHave) {
  EXPECT_THROW(with_faults("  - {kind: sensor, at_s: 0, node: v0, sensor: usbl, mode: off}\n"), ConfigError);
  EXPECT_THROW(with_faults("  - {kind: sensor, at_s: 0, node: rosv, sensor: dvl, mode: off}\n"), ConfigError);
  EXPECT_THROW(with_faults("  - {kind: sensor, at_s: 0, node: v0, sensor: dvl, mode: broken}\n"), ConfigError);
  EXPECT_THROW(with_faults("  - {kind: sensor, at_s: 0, node: v0, sensor: dvl}\n"), ConfigError);
}

TEST_F(SensorFaultsTest, PhysicsCoreAppliesThemAndWritesFaultsCsv) {
  Scenario scenario = with_faults("  - {kind: sensor, at_s: 0.04, duration_s: 0.04, node: v0, sensor: imu, mode: off}\n");
  scenario.run.duration_s = 0.2;
  const test::TempDir temp;
  const auto& dir = temp.path();
  {
    PhysicsCore core(scenario, dir);
    const lockstep::LiveSet live = core.all_producers();
    for (lockstep::TickIndex k = 0; k <= core.last_tick(); ++k) {
      const TickSnapshot& snapshot = core.begin_tick(k, live);
      EXPECT_EQ(snapshot.vehicles[0].imu_fresh, !(k == 2 || k == 3)) << k;
      EXPECT_TRUE(snapshot.vehicles[1].imu_fresh);
      std::vector<AgentOutputFrame> outputs;
      for (lockstep::ProducerId id = 0; id <= 4; ++id) {
        AgentOutputFrame out;
        out.id = id;
        if (id > 0) out.thrusts_n.assign(scenario.vehicles.thrusters.layout.size(), 0.0);
        outputs.push_back(out);
      }
      core.finish_tick(k, outputs);
    }
  }
  const std::string text = test::read_file(dir / "faults.csv");
  EXPECT_NE(text.find("2,0.04,physics,sensor,1,started: sensor imu of v0 off (scenario)"), std::string::npos) << text;
  EXPECT_NE(text.find("4,0.08,physics,sensor,1,ended: sensor imu of v0 off (scenario); 2 samples altered"),
            std::string::npos) << text;
}

}  // namespace
}  // namespace shoal::physics
