// The sensor models (issue 3, "Sensors"): noise statistics against the configured σ and bias,
// rates, dropout, the obstacle sensor's range, field of view and order, the USBL's σ growing
// with slant range, and the random streams (same seed → same samples; every sensor its own).
#include "shoal/physics_server/sensors.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "test_support.hpp"

namespace shoal::physics {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr int kSamples = 10000;

// Two vehicles, every sensor at 50 Hz (one sample per tick) with distinct σ and bias.
Scenario sensor_scenario(const std::vector<std::string>& overrides = {}) {
  const std::string text = R"(name: sensors
seed: 7
vehicles:
  count: 2
object:
  connection_points:
    - position_m: [1.5, 1.0, -0.15]
    - position_m: [-1.5, -1.0, -0.15]
obstacles: []
sensors:
  imu:
    rate_hz: 50
    orientation_sigma_deg: 0.5
    orientation_bias_deg: 0.1
    angular_rate_sigma_dps: 0.2
    angular_rate_bias_dps: -0.05
  dvl:
    rate_hz: 50
    sigma_mps: 0.01
    bias_mps: 0.002
  depth:
    rate_hz: 50
    sigma_m: 0.03
    bias_m: -0.01
  joints:
    rate_hz: 50
    sigma_deg: 0.02
    bias_deg: 0.005
  obstacle:
    rate_hz: 50
    sigma_m: 0.1
    bias_m: 0.03
  gps:
    rate_hz: 50
    sigma_m: 0.5
    bias_m: 0.2
  heading:
    rate_hz: 50
    sigma_deg: 0.3
    bias_deg: -0.1
  usbl:
    rate_hz: 50
    sigma_m: 0.05
    sigma_per_range: 0.01
    bias_m: 0.02
)";
  return load_scenario_from_string(text, "sensors.yaml", overrides);
}

Eigen::Matrix3d rotation_rpy(double roll, double pitch, double yaw) {
  return rotation_zyx(Eigen::Vector3d(roll, pitch, yaw));
}

VehicleTruth vehicle_truth() {
  VehicleTruth truth;
  truth.R_W_V = rotation_rpy(10.0 * kDeg, -5.0 * kDeg, 30.0 * kDeg);
  truth.p_W_V = Eigen::Vector3d(3.0, -2.0, 11.0);
  truth.v_V = Eigen::Vector3d(0.15, -0.02, 0.01);
  truth.w_V = Eigen::Vector3d(0.01, -0.02, 0.03);
  truth.depth_m = 11.0;
  truth.q << 0.1, -0.2, 0.3, -0.4, 0.5, -0.6, 0.7;
  return truth;
}

// Mean within 3σ/√n of the bias and sample standard deviation within 3 standard errors
// (SE(s) ≈ σ/√(2(n−1))) of σ.
void expect_noise(const std::vector<double>& errors, double sigma, double bias,
                  const std::string& label) {
  const double n = static_cast<double>(errors.size());
  double mean = 0.0;
  for (double e : errors) mean += e;
  mean /= n;
  double sum_sq = 0.0;
  for (double e : errors) sum_sq += (e - mean) * (e - mean);
  const double s = std::sqrt(sum_sq / (n - 1.0));
  EXPECT_NEAR(mean, bias, 3.0 * sigma / std::sqrt(n)) << label << ": mean";
  EXPECT_NEAR(s, sigma, 3.0 * sigma / std::sqrt(2.0 * (n - 1.0))) << label << ": std";
}

// errors[axis] over the samples.
using AxisErrors = std::vector<std::vector<double>>;
AxisErrors axes(int count) { return AxisErrors(static_cast<std::size_t>(count)); }

class SensorsTest : public shoal::test::ShoalTest {};

// ---- noise statistics ---------------------------------------------------------------------

TEST_F(SensorsTest, ImuNoiseMatchesConfiguredSigmaAndBias) {
  const Scenario scenario = sensor_scenario();
  VehicleSensorModel model(scenario, 0);
  const VehicleTruth truth = vehicle_truth();
  const Eigen::Vector3d rpy_true(10.0 * kDeg, -5.0 * kDeg, 30.0 * kDeg);
  AxisErrors rpy = axes(3), w = axes(3);
  for (int k = 0; k < kSamples; ++k) {
    const VehicleSensorFrame& m = model.sample(static_cast<std::uint64_t>(k), truth, {});
    ASSERT_TRUE(m.imu_fresh);
    for (int i = 0; i < 3; ++i) {
      rpy[i].push_back(wrap_angle_rad(m.rpy_W_V[i] - rpy_true[i]));
      w[i].push_back(m.w_V[i] - truth.w_V[i]);
    }
  }
  const ImuConfig& imu = scenario.sensors.imu;
  for (int i = 0; i < 3; ++i) {
    expect_noise(rpy[i], imu.orientation_sigma_deg * kDeg, imu.orientation_bias_deg * kDeg,
                 "rpy axis " + std::to_string(i));
    expect_noise(w[i], imu.angular_rate_sigma_dps * kDeg, imu.angular_rate_bias_dps * kDeg,
                 "w_V axis " + std::to_string(i));
  }
}

TEST_F(SensorsTest, DvlDepthAndJointNoiseMatchConfiguredSigmaAndBias) {
  const Scenario scenario = sensor_scenario();
  VehicleSensorModel model(scenario, 1);
  const VehicleTruth truth = vehicle_truth();
  AxisErrors v = axes(3), depth = axes(1), q = axes(7);
  for (int k = 0; k < kSamples; ++k) {
    const VehicleSensorFrame& m = model.sample(static_cast<std::uint64_t>(k), truth, {});
    ASSERT_TRUE(m.dvl_fresh && m.depth_fresh && m.joints_fresh);
    for (int i = 0; i < 3; ++i) v[i].push_back(m.v_V[i] - truth.v_V[i]);
    depth[0].push_back(m.depth_m - truth.depth_m);
    for (int j = 0; j < 7; ++j) q[j].push_back(m.q[j] - truth.q[j]);
  }
  const SensorsConfig& c = scenario.sensors;
  for (int i = 0; i < 3; ++i) {
    expect_noise(v[i], c.dvl.sigma_mps, c.dvl.bias_mps, "v_V axis " + std::to_string(i));
  }
  expect_noise(depth[0], c.depth.sigma_m, c.depth.bias_m, "depth");
  for (int j = 0; j < 7; ++j) {
    expect_noise(q[j], c.joints.sigma_deg * kDeg, c.joints.bias_deg * kDeg,
                 "q joint " + std::to_string(j + 1));
  }
}

TEST_F(SensorsTest, ObstacleNoiseMatchesConfiguredSigmaAndBias) {
  const Scenario scenario = sensor_scenario();
  VehicleSensorModel model(scenario, 0);
  const VehicleTruth truth = vehicle_truth();
  const std::vector<Obstacle> obstacles{Obstacle{Eigen::Vector3d(10.0, 4.0, 12.0), 2.0}};
  const std::vector<Eigen::Vector3d> expected =
      visible_obstacle_points(scenario.sensors.obstacle, truth.R_W_V, truth.p_W_V, obstacles);
  ASSERT_EQ(expected.size(), 1u);
  AxisErrors p = axes(3);
  for (int k = 0; k < kSamples; ++k) {
    const VehicleSensorFrame& m = model.sample(static_cast<std::uint64_t>(k), truth, obstacles);
    ASSERT_TRUE(m.obstacle_fresh);
    ASSERT_EQ(m.p_V_obs.size(), 1u);
    for (int i = 0; i < 3; ++i) p[i].push_back(m.p_V_obs[0][i] - expected[0][i]);
  }
  for (int i = 0; i < 3; ++i) {
    expect_noise(p[i], scenario.sensors.obstacle.sigma_m, scenario.sensors.obstacle.bias_m,
                 "p_V_obs axis " + std::to_string(i));
  }
}

RosvTruth rosv_truth(const Eigen::Vector3d& p_R_ref) {
  RosvTruth truth;
  truth.R_W_R = rotation_rpy(0.0, 0.0, 120.0 * kDeg);
  truth.p_W_R = Eigen::Vector3d(20.0, -5.0, 0.0);
  truth.p_W_ref = truth.p_W_R + truth.R_W_R * p_R_ref;
  return truth;
}

TEST_F(SensorsTest, GpsHeadingAndUsblNoiseMatchConfiguredSigmaAndBias) {
  const Scenario scenario = sensor_scenario();
  RosvSensorModel model(scenario);
  const Eigen::Vector3d p_R_ref(3.0, 4.0, 12.0);  // slant range 13 m
  const RosvTruth truth = rosv_truth(p_R_ref);
  AxisErrors gps = axes(2), heading = axes(1), usbl = axes(3);
  for (int k = 0; k < kSamples; ++k) {
    const RosvSensorFrame& m = model.sample(static_cast<std::uint64_t>(k), truth);
    ASSERT_TRUE(m.gps_fresh && m.heading_fresh && m.usbl_fresh);
    for (int i = 0; i < 2; ++i) gps[i].push_back(m.p_W_gps[i] - truth.p_W_R[i]);
    ASSERT_EQ(m.p_W_gps.z(), truth.p_W_R.z());
    heading[0].push_back(wrap_angle_rad(m.heading_rad - 120.0 * kDeg));
    for (int i = 0; i < 3; ++i) usbl[i].push_back(m.p_R_ref[i] - p_R_ref[i]);
  }
  const SensorsConfig& c = scenario.sensors;
  for (int i = 0; i < 2; ++i) {
    expect_noise(gps[i], c.gps.sigma_m, c.gps.bias_m, "p_W_gps axis " + std::to_string(i));
  }
  expect_noise(heading[0], c.heading.sigma_deg * kDeg, c.heading.bias_deg * kDeg, "heading");
  const double usbl_sigma_m = c.usbl.sigma_m + c.usbl.sigma_per_range * 13.0;
  for (int i = 0; i < 3; ++i) {
    expect_noise(usbl[i], usbl_sigma_m, c.usbl.bias_m, "p_R_ref axis " + std::to_string(i));
  }
}

TEST_F(SensorsTest, UsblSigmaGrowsWithSlantRange) {
  const Scenario scenario = sensor_scenario();
  const UsblConfig& usbl = scenario.sensors.usbl;
  std::vector<double> measured_sigma;
  for (const double range_m : {10.0, 400.0}) {
    RosvSensorModel model(scenario);
    const Eigen::Vector3d p_R_ref = Eigen::Vector3d(0.6, 0.0, 0.8) * range_m;
    const RosvTruth truth = rosv_truth(p_R_ref);
    AxisErrors errors = axes(1);
    for (int k = 0; k < kSamples; ++k) {
      const RosvSensorFrame& m = model.sample(static_cast<std::uint64_t>(k), truth);
      errors[0].push_back(m.p_R_ref.x() - p_R_ref.x());
    }
    const double sigma_m = usbl.sigma_m + usbl.sigma_per_range * range_m;
    expect_noise(errors[0], sigma_m, usbl.bias_m, "usbl at " + std::to_string(range_m) + " m");
    double sum_sq = 0.0;
    for (double e : errors[0]) sum_sq += (e - usbl.bias_m) * (e - usbl.bias_m);
    measured_sigma.push_back(std::sqrt(sum_sq / kSamples));
  }
  EXPECT_GT(measured_sigma[1], 10.0 * measured_sigma[0]);  // 4.05 m against 0.15 m
}

// ---- rates and dropout --------------------------------------------------------------------

TEST_F(SensorsTest, TenHertzSensorAtFiftyHertzTicksIsFreshExactlyEveryFifthTick) {
  // The defaults: depth and obstacle sensor 10 Hz, DVL 5 Hz, IMU and joints 50 Hz; GPS 1 Hz.
  const Scenario scenario =
      sensor_scenario({"sensors.depth.rate_hz=10", "sensors.obstacle.rate_hz=10",
                       "sensors.dvl.rate_hz=5", "sensors.gps.rate_hz=1"});
  ASSERT_DOUBLE_EQ(scenario.run.tick_s, 0.02);
  VehicleSensorModel vehicle(scenario, 0);
  RosvSensorModel rosv(scenario);
  for (std::uint64_t k = 0; k < 1000; ++k) {
    const VehicleSensorFrame& m = vehicle.sample(k, vehicle_truth(), {});
    const RosvSensorFrame& r = rosv.sample(k, rosv_truth(Eigen::Vector3d(0, 0, 10)));
    EXPECT_EQ(m.depth_fresh, k % 5 == 0) << "k " << k;
    EXPECT_EQ(m.obstacle_fresh, k % 5 == 0) << "k " << k;
    EXPECT_EQ(m.dvl_fresh, k % 10 == 0) << "k " << k;
    EXPECT_TRUE(m.imu_fresh && m.joints_fresh) << "k " << k;
    EXPECT_EQ(r.gps_fresh, k % 50 == 0) << "k " << k;
    EXPECT_TRUE(r.heading_fresh && r.usbl_fresh) << "k " << k;
  }
}

TEST_F(SensorsTest, DropoutRateMatchesConfiguredProbability) {
  const double p = 0.3;
  const Scenario scenario =
      sensor_scenario({"sensors.depth.dropout=0.3", "sensors.usbl.dropout=0.3",
                       "sensors.imu.rate_hz=10", "sensors.imu.dropout=0.3"});
  VehicleSensorModel vehicle(scenario, 0);
  RosvSensorModel rosv(scenario);
  int depth_missing = 0, usbl_missing = 0, imu_missing = 0;
  const VehicleTruth truth = vehicle_truth();
  double last_depth_m = 0.0;
  for (int k = 0; k < 5 * kSamples; ++k) {
    const VehicleSensorFrame& m = vehicle.sample(static_cast<std::uint64_t>(k), truth, {});
    if (k < kSamples) {
      if (!m.depth_fresh) {
        ++depth_missing;
        EXPECT_EQ(m.depth_m, last_depth_m) << "a missing sample keeps the last value";
      }
      last_depth_m = m.depth_m;
      usbl_missing +=
          rosv.sample(static_cast<std::uint64_t>(k), rosv_truth({1, 2, 3})).usbl_fresh ? 0 : 1;
    }
    // The 10 Hz IMU: 10,000 sample times in 50,000 ticks; never fresh off them.
    if (k % 5 == 0) {
      imu_missing += m.imu_fresh ? 0 : 1;
    } else {
      EXPECT_FALSE(m.imu_fresh) << "k " << k;
    }
  }
  const double tolerance = 3.0 * std::sqrt(p * (1.0 - p) / kSamples);
  EXPECT_NEAR(depth_missing / static_cast<double>(kSamples), p, tolerance);
  EXPECT_NEAR(usbl_missing / static_cast<double>(kSamples), p, tolerance);
  EXPECT_NEAR(imu_missing / static_cast<double>(kSamples), p, tolerance);
}

// ---- the obstacle sensor ------------------------------------------------------------------

// A vehicle heading east (yaw 90°) at 11 m with obstacles (radius 1 m) placed in V: abeam to
// starboard at 10 m, astern at 15 m, ahead at 20.5 m (surface 19.5 m: inside the 20 m range
// for nearest_surface, beyond it for center) and ahead-port at 30 m (beyond either).
struct ObstacleScene {
  VehicleTruth truth;
  std::vector<Eigen::Vector3d> p_V_centers{
      {0.0, 10.0, 0.0}, {-15.0, 0.0, 0.0}, {20.5, 0.0, 0.0}, {21.0, -21.0, 1.0}};
  std::vector<Obstacle> obstacles;
  ObstacleScene() {
    truth.R_W_V = rotation_rpy(0.0, 0.0, 90.0 * kDeg);
    truth.p_W_V = Eigen::Vector3d(5.0, 7.0, 11.0);
    // Listed far to near, so the order reported is the sensor's own.
    for (auto it = p_V_centers.rbegin(); it != p_V_centers.rend(); ++it) {
      obstacles.push_back(Obstacle{truth.p_W_V + truth.R_W_V * *it, 2.0});
    }
  }
  // The surface point of obstacle i in V.
  Eigen::Vector3d surface(int i) const {
    const Eigen::Vector3d& c = p_V_centers[static_cast<std::size_t>(i)];
    return c * (1.0 - 1.0 / c.norm());
  }
};

void expect_points(const std::vector<Eigen::Vector3d>& actual,
                   const std::vector<Eigen::Vector3d>& expected) {
  ASSERT_EQ(actual.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_LT((actual[i] - expected[i]).norm(), 1e-9)
        << "point " << i << ": " << actual[i].transpose() << " vs " << expected[i].transpose();
  }
}

TEST_F(SensorsTest, ObstacleAbeamAndAsternAreSeenNearestFirstAndOneBeyondRangeIsNot) {
  const Scenario scenario =
      sensor_scenario({"sensors.obstacle.sigma_m=0", "sensors.obstacle.bias_m=0"});
  ASSERT_EQ(scenario.sensors.obstacle.fov_deg, 360.0);
  ASSERT_EQ(scenario.sensors.obstacle.range_m, 20.0);
  const ObstacleScene scene;
  VehicleSensorModel model(scenario, 0);
  const VehicleSensorFrame& m = model.sample(0, scene.truth, scene.obstacles);
  ASSERT_TRUE(m.obstacle_fresh);
  expect_points(m.p_V_obs, {scene.surface(0), scene.surface(1), scene.surface(2)});
}

TEST_F(SensorsTest, CenterModeReportsCentresWithinRangeOfTheCentre) {
  const Scenario scenario = sensor_scenario(
      {"sensors.obstacle.sigma_m=0", "sensors.obstacle.bias_m=0", "sensors.obstacle.mode=center"});
  const ObstacleScene scene;
  expect_points(visible_obstacle_points(scenario.sensors.obstacle, scene.truth.R_W_V,
                                        scene.truth.p_W_V, scene.obstacles),
                {scene.p_V_centers[0], scene.p_V_centers[1]});
}

TEST_F(SensorsTest, NarrowerFieldOfViewExcludesAstern) {
  const ObstacleScene scene;
  ObstacleSensorConfig config = sensor_scenario().sensors.obstacle;
  config.fov_deg = 200.0;  // ±100°: abeam (90°) seen, astern not
  expect_points(
      visible_obstacle_points(config, scene.truth.R_W_V, scene.truth.p_W_V, scene.obstacles),
      {scene.surface(0), scene.surface(2)});
  config.fov_deg = 120.0;  // ±60°: ahead only
  expect_points(
      visible_obstacle_points(config, scene.truth.R_W_V, scene.truth.p_W_V, scene.obstacles),
      {scene.surface(2)});
}

// ---- beams and occlusion (issue 28, item 4) -------------------------------------------------

TEST_F(SensorsTest, ASegmentHitsABoxWhereItCrossesItAndNotAtItsEnds) {
  OccludingBox box;
  box.X_W_B.translation() = Eigen::Vector3d(5.0, 0.0, 0.0);
  box.X_W_B.linear() = rotation_rpy(0.0, 0.0, 45.0 * kDeg);
  box.half_size_m = Eigen::Vector3d(0.5, 0.5, 0.5);
  EXPECT_TRUE(segment_hits_box(Eigen::Vector3d::Zero(), Eigen::Vector3d(10.0, 0.0, 0.0), box));
  // The corner of the turned box reaches 0.707 m across: 0.6 m off the line it is hit, 0.75 m not.
  EXPECT_TRUE(segment_hits_box(Eigen::Vector3d(0.0, 0.6, 0.0), Eigen::Vector3d(10.0, 0.6, 0.0), box));
  EXPECT_FALSE(segment_hits_box(Eigen::Vector3d(0.0, 0.75, 0.0), Eigen::Vector3d(10.0, 0.75, 0.0), box));
  // Short of the box, or a segment that ends on its face: not hidden.
  EXPECT_FALSE(segment_hits_box(Eigen::Vector3d::Zero(), Eigen::Vector3d(4.0, 0.0, 0.0), box));
  EXPECT_FALSE(segment_hits_box(Eigen::Vector3d::Zero(), Eigen::Vector3d(5.0 - std::sqrt(0.5), 0.0, 0.0), box));
  // Parallel to a face, outside it.
  EXPECT_FALSE(segment_hits_box(Eigen::Vector3d(0.0, 0.0, 1.0), Eigen::Vector3d(10.0, 0.0, 1.0), box));
}

// A sphere of radius 1 m, 10 m ahead; a 0.5 m box halfway hides its nearest point, so the sonar
// reports the nearest point of the cap it still sees, past the box's shadow; a box wider than the
// sphere's disc hides it all, and a hidden centre is not reported.
TEST_F(SensorsTest, OcclusionHidesTheNearestPointAndTheSonarReportsTheNearestSeenPoint) {
  ObstacleSensorConfig config = sensor_scenario().sensors.obstacle;
  config.occlusion = true;
  const std::vector<Obstacle> sphere{Obstacle{Eigen::Vector3d(11.0, 0.0, 0.0), 2.0}};
  OccludingBox box;
  box.X_W_B.translation() = Eigen::Vector3d(5.0, 0.0, 0.0);
  box.half_size_m = Eigen::Vector3d(0.25, 0.25, 0.25);  // 3.0–4.3° seen from V; the sphere 5.2°
  const std::vector<OccludingBox> boxes{box};
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  // Without occluders, or with occlusion off: the nearest point.
  expect_points(visible_obstacle_points(config, I, Eigen::Vector3d::Zero(), sphere), {Eigen::Vector3d(10.0, 0, 0)});
  ObstacleSensorConfig ideal = config;
  ideal.occlusion = false;
  expect_points(visible_obstacle_points(ideal, I, Eigen::Vector3d::Zero(), sphere, boxes), {Eigen::Vector3d(10.0, 0, 0)});
  // Behind the box: a point off the axis, on the sphere, seen past the box, and farther.
  const auto seen = visible_obstacle_points(config, I, Eigen::Vector3d::Zero(), sphere, boxes);
  ASSERT_EQ(seen.size(), 1u);
  EXPECT_NEAR((seen[0] - sphere[0].center_m).norm(), 1.0, 1e-12);
  EXPECT_GT(seen[0].norm(), 10.0);
  EXPECT_GT(seen[0].tail<2>().norm(), 0.5);  // outside the box's shadow (0.25 × 10/4.75 = 0.53)
  EXPECT_FALSE(segment_hits_box(Eigen::Vector3d::Zero(), seen[0], box));
  // A box across the whole disc.
  OccludingBox wall = box;
  wall.half_size_m = Eigen::Vector3d(0.5, 1.5, 1.5);
  const std::vector<OccludingBox> walls{wall};
  EXPECT_TRUE(visible_obstacle_points(config, I, Eigen::Vector3d::Zero(), sphere, walls).empty());
  // center: the centre behind the small box is hidden; off the line it is seen.
  config.mode = ObstacleSensing::kCenter;
  EXPECT_TRUE(visible_obstacle_points(config, I, Eigen::Vector3d::Zero(), sphere, boxes).empty());
  expect_points(visible_obstacle_points(config, I, Eigen::Vector3d(0.0, 2.0, 0.0), sphere, boxes),
                {Eigen::Vector3d(11.0, -2.0, 0.0)});
}

// A sphere 5 m below the sonar's plane at 10 m: its nearest point lies at −26.6° elevation and
// its disc spans about ±5.1° around it. A 20° beam misses it; a 50° beam (±25°) sees its upper
// rim, the nearest point of the cap within the beam.
TEST_F(SensorsTest, AVerticalBeamSeesOnlyWhatLiesWithinItsElevation) {
  ObstacleSensorConfig config = sensor_scenario().sensors.obstacle;
  const std::vector<Obstacle> below{Obstacle{Eigen::Vector3d(10.0, 0.0, 5.0), 2.0}};
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  const auto elevation_deg = [](const Eigen::Vector3d& p_V) {
    return std::atan2(-p_V.z(), p_V.head<2>().norm()) / kDeg;
  };
  const auto ring = visible_obstacle_points(config, I, Eigen::Vector3d::Zero(), below);
  ASSERT_EQ(ring.size(), 1u);
  EXPECT_NEAR(elevation_deg(ring[0]), -std::atan2(5.0, 10.0) / kDeg, 1e-9);
  config.vertical_fov_deg = 20.0;
  EXPECT_TRUE(visible_obstacle_points(config, I, Eigen::Vector3d::Zero(), below).empty());
  config.vertical_fov_deg = 50.0;
  const auto rim = visible_obstacle_points(config, I, Eigen::Vector3d::Zero(), below);
  ASSERT_EQ(rim.size(), 1u);
  EXPECT_GE(elevation_deg(rim[0]), -25.0);
  EXPECT_NEAR((rim[0] - below[0].center_m).norm(), 1.0, 1e-12);
  EXPECT_GT(rim[0].norm(), ring[0].norm());
  // The hull's pitch turns the beam: pitched 26.6° nose down, the 20° beam sees the nearest point.
  config.vertical_fov_deg = 20.0;
  const Eigen::Matrix3d nose_down = rotation_rpy(0.0, -std::atan2(5.0, 10.0), 0.0);
  const auto pitched = visible_obstacle_points(config, nose_down, Eigen::Vector3d::Zero(), below);
  ASSERT_EQ(pitched.size(), 1u);
  EXPECT_NEAR((nose_down * pitched[0] - ring[0]).norm(), 0.0, 1e-9);
}

// The physics gives every sonar the object's box and the other hulls; the own hull is left out.
TEST_F(SensorsTest, TheSensorModelPassesItsOccludersOnlyUnderOcclusion) {
  const std::vector<Obstacle> sphere{Obstacle{Eigen::Vector3d(11.0, 0.0, 0.0), 2.0}};
  OccludingBox wall;
  wall.X_W_B.translation() = Eigen::Vector3d(5.0, 0.0, 0.0);
  wall.half_size_m = Eigen::Vector3d(0.5, 1.5, 1.5);
  const std::vector<OccludingBox> walls{wall};
  VehicleTruth truth;
  for (const bool occlusion : {false, true}) {
    const Scenario scenario = sensor_scenario({"sensors.obstacle.sigma_m=0", "sensors.obstacle.bias_m=0",
                                               std::string("sensors.obstacle.occlusion=") + (occlusion ? "true" : "false")});
    VehicleSensorModel model(scenario, 0);
    const VehicleSensorFrame& m = model.sample(0, truth, sphere, walls);
    ASSERT_TRUE(m.obstacle_fresh);
    EXPECT_EQ(m.p_V_obs.size(), occlusion ? 0u : 1u) << "occlusion " << occlusion;
  }
}

TEST_F(SensorsTest, AtMostEightObstaclesNearestFirst) {
  const ObstacleSensorConfig config = sensor_scenario().sensors.obstacle;
  std::vector<Obstacle> obstacles;
  const int order[] = {7, 2, 11, 0, 5, 9, 1, 10, 3, 8, 6, 4};
  for (int i : order) {
    const double bearing = 0.5 * i;
    obstacles.push_back(Obstacle{
        Eigen::Vector3d((3.0 + i) * std::cos(bearing), (3.0 + i) * std::sin(bearing), 0.0), 1.0});
  }
  const auto points = visible_obstacle_points(config, Eigen::Matrix3d::Identity(),
                                              Eigen::Vector3d::Zero(), obstacles);
  ASSERT_EQ(points.size(), kMaxObstaclePoints);
  for (std::size_t i = 0; i < points.size(); ++i) {
    EXPECT_NEAR(points[i].norm(), 3.0 + static_cast<double>(i) - 0.5, 1e-12) << "point " << i;
  }
}

// ---- random streams -----------------------------------------------------------------------

std::vector<double> depth_samples(const Scenario& scenario, int vehicle, int count) {
  VehicleSensorModel model(scenario, vehicle);
  std::vector<double> samples;
  for (int k = 0; k < count; ++k) {
    samples.push_back(model.sample(static_cast<std::uint64_t>(k), vehicle_truth(), {}).depth_m);
  }
  return samples;
}

TEST_F(SensorsTest, SameSeedGivesSameSamplesAndAnotherSeedDifferentOnes) {
  const std::vector<double> a = depth_samples(sensor_scenario(), 0, 100);
  const std::vector<double> b = depth_samples(sensor_scenario(), 0, 100);
  const std::vector<double> other = depth_samples(sensor_scenario({"seed=8"}), 0, 100);
  EXPECT_EQ(a, b);
  int equal = 0;
  for (std::size_t i = 0; i < a.size(); ++i) equal += a[i] == other[i] ? 1 : 0;
  EXPECT_EQ(equal, 0);

  RosvSensorModel r1(sensor_scenario()), r2(sensor_scenario());
  for (std::uint64_t k = 0; k < 100; ++k) {
    const RosvTruth truth = rosv_truth({3, 4, 12});
    const RosvSensorFrame m1 = r1.sample(k, truth);
    const RosvSensorFrame& m2 = r2.sample(k, truth);
    ASSERT_EQ(m1.p_W_gps, m2.p_W_gps);
    ASSERT_EQ(m1.heading_rad, m2.heading_rad);
    ASSERT_EQ(m1.p_R_ref, m2.p_R_ref);
  }
}

// Pearson correlation of two equally long sequences.
double correlation(const std::vector<double>& x, const std::vector<double>& y) {
  const double n = static_cast<double>(x.size());
  double mx = 0.0, my = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    mx += x[i] / n;
    my += y[i] / n;
  }
  double sxy = 0.0, sxx = 0.0, syy = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sxy += (x[i] - mx) * (y[i] - my);
    sxx += (x[i] - mx) * (x[i] - mx);
    syy += (y[i] - my) * (y[i] - my);
  }
  return sxy / std::sqrt(sxx * syy);
}

TEST_F(SensorsTest, EverySensorHasItsOwnStream) {
  // Equal σ and no bias on depth and DVL: shared streams would give equal draws.
  const Scenario scenario =
      sensor_scenario({"sensors.depth.sigma_m=0.01", "sensors.depth.bias_m=0",
                       "sensors.dvl.sigma_mps=0.01", "sensors.dvl.bias_mps=0"});
  VehicleSensorModel v0(scenario, 0), v1(scenario, 1);
  const VehicleTruth truth = vehicle_truth();
  std::vector<double> depth0, dvl0, depth1;
  for (int k = 0; k < kSamples; ++k) {
    const VehicleSensorFrame& m0 = v0.sample(static_cast<std::uint64_t>(k), truth, {});
    depth0.push_back(m0.depth_m - truth.depth_m);
    dvl0.push_back(m0.v_V.x() - truth.v_V.x());
    depth1.push_back(v1.sample(static_cast<std::uint64_t>(k), truth, {}).depth_m - truth.depth_m);
  }
  EXPECT_NE(depth0, dvl0);
  EXPECT_NE(depth0, depth1);
  const double bound = 3.0 / std::sqrt(static_cast<double>(kSamples));
  EXPECT_LT(std::abs(correlation(depth0, dvl0)), bound) << "depth vs DVL on one vehicle";
  EXPECT_LT(std::abs(correlation(depth0, depth1)), bound) << "depth on two vehicles";
  EXPECT_NE(sensor_stream_seed(7, "imu", "v0"), sensor_stream_seed(7, "imu", "v1"));
  EXPECT_NE(sensor_stream_seed(7, "imu", "v0"), sensor_stream_seed(7, "dvl", "v0"));
}

// ---- frames -------------------------------------------------------------------------------

TEST_F(SensorsTest, RollPitchYawRoundTripAndWrap) {
  for (const Eigen::Vector3d& rpy :
       {Eigen::Vector3d(0.3, -0.4, 2.9), Eigen::Vector3d(-3.0, 1.2, -3.1),
        Eigen::Vector3d(0.0, 0.0, 0.0)}) {
    EXPECT_LT((rpy_from_rotation(rotation_rpy(rpy.x(), rpy.y(), rpy.z())) - rpy).norm(), 1e-12);
  }
  EXPECT_NEAR(wrap_angle_rad(std::numbers::pi + 0.1), -std::numbers::pi + 0.1, 1e-12);
  EXPECT_NEAR(wrap_angle_rad(-std::numbers::pi - 0.1), std::numbers::pi - 0.1, 1e-12);
  EXPECT_NEAR(wrap_angle_rad(0.5), 0.5, 1e-15);
}

}  // namespace
}  // namespace shoal::physics
