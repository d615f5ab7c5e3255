#include "shoal/physics_server/sensors.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <string>

namespace shoal::physics {

namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

// A tick counts as a sample time when the elapsed ticks reach the period up to this slack, so
// rounding in 1/(rate·tick) does not push a sample one tick late.
constexpr double kTickSlack = 1e-9;

}  // namespace

double wrap_angle_rad(double angle_rad) {
  const double two_pi = 2.0 * std::numbers::pi;
  double wrapped = std::fmod(angle_rad + std::numbers::pi, two_pi);
  if (wrapped < 0.0) wrapped += two_pi;
  return wrapped - std::numbers::pi;
}

bool segment_hits_box(const Eigen::Vector3d& a_W, const Eigen::Vector3d& b_W, const OccludingBox& box) {
  // The slab test in the box's frame, on the open segment a + t (b − a), t in (0, 1).
  const Eigen::Vector3d a = box.X_W_B.inverse() * a_W;
  const Eigen::Vector3d d = box.X_W_B.linear().transpose() * (b_W - a_W);
  constexpr double kEnds = 1e-9;  // the end points do not count
  double t_in = kEnds;
  double t_out = 1.0 - kEnds;
  for (int axis = 0; axis < 3; ++axis) {
    const double h = box.half_size_m[axis];
    if (d[axis] == 0.0) {
      if (std::abs(a[axis]) > h) return false;
      continue;
    }
    double t0 = (-h - a[axis]) / d[axis];
    double t1 = (h - a[axis]) / d[axis];
    if (t0 > t1) std::swap(t0, t1);
    t_in = std::max(t_in, t0);
    t_out = std::min(t_out, t1);
    if (t_in > t_out) return false;
  }
  return true;
}

namespace {

// Whether a point p_V (in V) lies within the sensor's beams and is seen from V past the boxes.
bool within_beams(const ObstacleSensorConfig& config, const Eigen::Vector3d& p_V) {
  if (config.fov_deg < 360.0 && std::abs(std::atan2(p_V.y(), p_V.x())) > 0.5 * config.fov_deg * kDegToRad) {
    return false;
  }
  if (config.vertical_fov_deg < 180.0 &&
      std::abs(std::atan2(-p_V.z(), p_V.head<2>().norm())) > 0.5 * config.vertical_fov_deg * kDegToRad) {
    return false;
  }
  return true;
}

bool unoccluded(const ObstacleSensorConfig& config, const Eigen::Matrix3d& R_W_V, const Eigen::Vector3d& p_W_V,
                const Eigen::Vector3d& p_V, std::span<const OccludingBox> occluders) {
  if (!config.occlusion) return true;
  const Eigen::Vector3d p_W = p_W_V + R_W_V * p_V;
  return std::none_of(occluders.begin(), occluders.end(),
                      [&](const OccludingBox& box) { return segment_hits_box(p_W_V, p_W, box); });
}

}  // namespace

std::vector<Eigen::Vector3d> visible_obstacle_points(const ObstacleSensorConfig& config,
                                                     const Eigen::Matrix3d& R_W_V,
                                                     const Eigen::Vector3d& p_W_V,
                                                     std::span<const Obstacle> obstacles,
                                                     std::span<const OccludingBox> occluders) {
  struct Seen {
    double distance_m;
    Eigen::Vector3d p_V;
  };
  const bool ideal = config.fov_deg >= 360.0 && config.vertical_fov_deg >= 180.0 && !config.occlusion;
  const auto seen_at = [&](const Eigen::Vector3d& p_V) {
    return within_beams(config, p_V) && unoccluded(config, R_W_V, p_W_V, p_V, occluders);
  };
  std::vector<Seen> seen;
  for (const Obstacle& obstacle : obstacles) {
    const Eigen::Vector3d p_V_center = R_W_V.transpose() * (obstacle.center_m - p_W_V);
    const double center_distance_m = p_V_center.norm();
    const double radius_m = 0.5 * obstacle.diameter_m;
    if (config.mode == ObstacleSensing::kCenter || center_distance_m <= radius_m) {
      // The centre; or V inside the sphere: the surface point on the line from the centre
      // through V.
      Eigen::Vector3d p_V = p_V_center;
      double distance_m = center_distance_m;
      if (config.mode == ObstacleSensing::kNearestSurface && center_distance_m > 0.0) {
        p_V = p_V_center * (1.0 - radius_m / center_distance_m);
        distance_m = center_distance_m - radius_m;
      }
      if (distance_m > config.range_m) continue;
      if (!ideal && !seen_at(p_V)) continue;
      seen.push_back({distance_m, p_V});
      continue;
    }
    // nearest_surface, V outside the sphere.
    const Eigen::Vector3d u = -p_V_center / center_distance_m;  // centre → V
    const Eigen::Vector3d nearest_V = p_V_center + radius_m * u;
    const double nearest_m = center_distance_m - radius_m;
    if (nearest_m > config.range_m) continue;
    if (ideal || seen_at(nearest_V)) {
      seen.push_back({nearest_m, nearest_V});
      continue;
    }
    // The cap facing V: directions w = cos θ u + sin θ (cos φ e1 + sin φ e2), θ up to the
    // horizon acos(r / D) (just short of it: a grazing line touches the sphere).
    const Eigen::Vector3d e1 = u.unitOrthogonal();
    const Eigen::Vector3d e2 = u.cross(e1);
    const double horizon_rad = std::acos(radius_m / center_distance_m);
    std::optional<Seen> best;
    for (int ring = 1; ring <= kCapRings; ++ring) {
      const double theta = horizon_rad * ring / (kCapRings + 0.5);
      for (int a = 0; a < kCapAzimuths; ++a) {
        const double phi = 2.0 * std::numbers::pi * a / kCapAzimuths;
        const Eigen::Vector3d w =
            std::cos(theta) * u + std::sin(theta) * (std::cos(phi) * e1 + std::sin(phi) * e2);
        const Eigen::Vector3d p_V = p_V_center + radius_m * w;
        const double distance_m = p_V.norm();
        if (distance_m > config.range_m || (best && distance_m >= best->distance_m)) continue;
        if (seen_at(p_V)) best = Seen{distance_m, p_V};
      }
    }
    if (best) seen.push_back(*best);
  }
  std::stable_sort(seen.begin(), seen.end(),
                   [](const Seen& a, const Seen& b) { return a.distance_m < b.distance_m; });
  if (seen.size() > kMaxObstaclePoints) seen.resize(kMaxObstaclePoints);
  std::vector<Eigen::Vector3d> points;
  points.reserve(seen.size());
  for (const Seen& s : seen) points.push_back(s.p_V);
  return points;
}

SampledSensor::SampledSensor(double rate_hz, double dropout, double tick_s,
                             std::uint64_t stream_seed)
    : period_ticks_(1.0 / (rate_hz * tick_s)), dropout_(dropout), stream_(stream_seed) {}

bool SampledSensor::fresh_at(std::uint64_t k) {
  const bool due =
      !sampled_ || static_cast<double>(k - last_sample_k_) >= period_ticks_ - kTickSlack;
  if (!due) return false;
  sampled_ = true;
  last_sample_k_ = k;
  return !stream_.bernoulli(dropout_);  // one draw per sample time, dropped or not
}

double SampledSensor::standard_normal() {
  // Box–Muller, the cosine branch only: two draws per normal, no cached state.
  const double u1 = 1.0 - stream_.uniform();  // (0, 1]: log stays finite
  const double u2 = stream_.uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

std::uint64_t sensor_stream_seed(std::uint64_t scenario_seed, std::string_view sensor,
                                 std::string_view node) {
  std::string purpose(sensor);
  purpose += '/';
  purpose += node;
  return derive_seed(scenario_seed, "physics", purpose);
}

// ---- I-AUV --------------------------------------------------------------------------------

namespace {

SampledSensor make_sensor(const Scenario& scenario, double rate_hz, double dropout,
                          std::string_view sensor, std::string_view node) {
  return SampledSensor(rate_hz, dropout, scenario.run.tick_s,
                       sensor_stream_seed(scenario.seed, sensor, node));
}

}  // namespace

VehicleSensorModel::VehicleSensorModel(const Scenario& scenario, int vehicle)
    : config_(scenario.sensors),
      imu_(make_sensor(scenario, config_.imu.rate_hz, config_.imu.dropout, "imu",
                       vehicle_node(vehicle))),
      dvl_(make_sensor(scenario, config_.dvl.rate_hz, config_.dvl.dropout, "dvl",
                       vehicle_node(vehicle))),
      depth_(make_sensor(scenario, config_.depth.rate_hz, config_.depth.dropout, "depth",
                         vehicle_node(vehicle))),
      joints_(make_sensor(scenario, config_.joints.rate_hz, config_.joints.dropout, "joints",
                          vehicle_node(vehicle))),
      obstacle_(make_sensor(scenario, config_.obstacle.rate_hz, config_.obstacle.dropout,
                            "obstacle", vehicle_node(vehicle))) {}

const VehicleSensorFrame& VehicleSensorModel::sample(std::uint64_t k, const VehicleTruth& truth,
                                                      std::span<const Obstacle> obstacles,
                                                      std::span<const OccludingBox> occluders) {
  const ImuConfig& imu = config_.imu;
  out_.imu_fresh = imu_.fresh_at(k);
  if (out_.imu_fresh) {
    const Eigen::Vector3d rpy =
        imu_.noisy(rpy_from_rotation(truth.R_W_V), imu.orientation_sigma_deg * kDegToRad,
                   imu.orientation_bias_deg * kDegToRad);
    for (int i = 0; i < 3; ++i) out_.rpy_W_V[i] = wrap_angle_rad(rpy[i]);
    out_.w_V = imu_.noisy(truth.w_V, imu.angular_rate_sigma_dps * kDegToRad,
                          imu.angular_rate_bias_dps * kDegToRad);
  }

  out_.dvl_fresh = dvl_.fresh_at(k);
  if (out_.dvl_fresh) out_.v_V = dvl_.noisy(truth.v_V, config_.dvl.sigma_mps, config_.dvl.bias_mps);

  out_.depth_fresh = depth_.fresh_at(k);
  if (out_.depth_fresh) {
    out_.depth_m = depth_.noisy(truth.depth_m, config_.depth.sigma_m, config_.depth.bias_m);
  }

  out_.joints_fresh = joints_.fresh_at(k);
  if (out_.joints_fresh) {
    out_.q = joints_.noisy(truth.q, config_.joints.sigma_deg * kDegToRad,
                           config_.joints.bias_deg * kDegToRad);
  }

  const ObstacleSensorConfig& sonar = config_.obstacle;
  out_.obstacle_fresh = obstacle_.fresh_at(k);
  if (out_.obstacle_fresh) {
    // Visibility and order come from the true points; the noise goes on what is reported.
    out_.p_V_obs = visible_obstacle_points(sonar, truth.R_W_V, truth.p_W_V, obstacles, occluders);
    for (Eigen::Vector3d& p_V : out_.p_V_obs)
      p_V = obstacle_.noisy(p_V, sonar.sigma_m, sonar.bias_m);
  }
  return out_;
}

// ---- ROSV ---------------------------------------------------------------------------------

RosvSensorModel::RosvSensorModel(const Scenario& scenario)
    : config_(scenario.sensors),
      gps_(make_sensor(scenario, config_.gps.rate_hz, config_.gps.dropout, "gps", kRosvNode)),
      heading_(make_sensor(scenario, config_.heading.rate_hz, config_.heading.dropout, "heading",
                           kRosvNode)),
      usbl_(make_sensor(scenario, config_.usbl.rate_hz, config_.usbl.dropout, "usbl", kRosvNode)) {}

const RosvSensorFrame& RosvSensorModel::sample(std::uint64_t k, const RosvTruth& truth) {
  out_.gps_fresh = gps_.fresh_at(k);
  if (out_.gps_fresh) {
    const Eigen::Vector2d p_NE =
        gps_.noisy(Eigen::Vector2d(truth.p_W_R.head<2>()), config_.gps.sigma_m, config_.gps.bias_m);
    out_.p_W_gps = Eigen::Vector3d(p_NE.x(), p_NE.y(), truth.p_W_R.z());
  }

  out_.heading_fresh = heading_.fresh_at(k);
  if (out_.heading_fresh) {
    out_.heading_rad = wrap_angle_rad(heading_.noisy(rpy_from_rotation(truth.R_W_R).z(),
                                                     config_.heading.sigma_deg * kDegToRad,
                                                     config_.heading.bias_deg * kDegToRad));
  }

  const UsblConfig& usbl = config_.usbl;
  out_.usbl_fresh = usbl_.fresh_at(k);
  if (out_.usbl_fresh) {
    const Eigen::Vector3d p_R_ref = truth.R_W_R.transpose() * (truth.p_W_ref - truth.p_W_R);
    const double sigma_m = usbl.sigma_m + usbl.sigma_per_range * p_R_ref.norm();
    out_.p_R_ref = usbl_.noisy(p_R_ref, sigma_m, usbl.bias_m);
  }
  return out_;
}

}  // namespace shoal::physics
