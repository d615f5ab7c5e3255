#include "shoal/common/scenario.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <numbers>
#include <utility>

#include "shoal/common/frames.hpp"
#include "shoal/common/thruster_allocation.hpp"
#include "shoal/common/yaml_reader.hpp"

namespace shoal {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

// ---- enum names ---------------------------------------------------------------------------

template <class E, std::size_t N>
using Table = std::array<std::pair<std::string_view, E>, N>;

constexpr Table<RunMode, 3> kRunModes{{{"lockstep", RunMode::kLockstep},
                                       {"realtime", RunMode::kRealtime},
                                       {"inprocess", RunMode::kInprocess}}};
constexpr Table<ObstacleSensing, 2> kObstacleSensing{
    {{"nearest_surface", ObstacleSensing::kNearestSurface}, {"center", ObstacleSensing::kCenter}}};
constexpr Table<ModemProfile, 5> kModemProfiles{{{"whoi_fsk_80", ModemProfile::kWhoiFsk80},
                                                 {"whoi_psk_490", ModemProfile::kWhoiPsk490},
                                                 {"whoi_psk_5000", ModemProfile::kWhoiPsk5000},
                                                 {"nanomodem_640", ModemProfile::kNanomodem640},
                                                 {"ideal", ModemProfile::kIdeal}}};
constexpr Table<LossModel, 3> kLossModels{{{"bernoulli", LossModel::kBernoulli},
                                           {"gilbert_elliott", LossModel::kGilbertElliott},
                                           {"snr", LossModel::kSnr}}};
constexpr Table<FaultKind, 5> kFaultKinds{{{"cut_link", FaultKind::kCutLink},
                                           {"silence_node", FaultKind::kSilenceNode},
                                           {"set_loss", FaultKind::kSetLoss},
                                           {"set_latency", FaultKind::kSetLatency},
                                           {"partition", FaultKind::kPartition}}};

constexpr Table<ArmTask, 4> kArmTasks{{{"compliant", ArmTask::kCompliant},
                                        {"rigid", ArmTask::kRigid},
                                        {"object_twist", ArmTask::kObjectTwist},
                                        {"zero", ArmTask::kZero}}};
constexpr Table<ControlMode, 2> kControlModes{
    {{"force", ControlMode::kForce}, {"guidance", ControlMode::kGuidance}}};

const Range kProbability = Range::closed(0.0, 1.0);

// ---- the two visitors ---------------------------------------------------------------------
//
// Each struct lists its keys once, in a `fields(visitor, struct)` function below. Loading runs
// it with a Load visitor (read every key with its default and check, then refuse unknown
// keys); dumping runs it with a Dump visitor (write every key). So the loader and the dump can
// never disagree about a key, and loading a dump gives back the same values.

class Load {
 public:
  static constexpr bool kLoading = true;
  explicit Load(YamlReader reader) : reader_(std::move(reader)) {}
  const YamlReader& reader() const { return reader_; }

  template <class T>
  void field(std::string_view name, T& value, const Range& range = {}) {
    value = reader_.read(name, value, range);
  }
  template <class T>
  void required(std::string_view name, T& value, const Range& range = {}) {
    value = reader_.require<T>(name, range);
  }
  template <class T>
  void required(std::string_view name, std::optional<T>& value, const Range& range = {}) {
    value = reader_.require<T>(name, range);
  }
  template <class T>
  void optional(std::string_view name, std::optional<T>& value, const Range& range = {},
                std::string_view none_word = {}) {
    if (reader_.child(name).present()) value = reader_.read_optional<T>(name, range, none_word);
  }
  template <class E, std::size_t N>
  void choice(std::string_view name, E& value, const Table<E, N>& table, bool required = false) {
    if (required && !reader_.has(name)) {
      std::vector<std::string> names;
      for (const auto& entry : table) names.emplace_back(entry.first);
      reader_.child(name).fail("is missing", YamlReader::join(names));
    }
    value = reader_.choice(name, value, Choices<E>(table));
  }
  template <class S>
  void section(std::string_view name, S& value) {
    Load child(reader_.section(name));
    fields(child, value);
    child.reader_.finish();
  }
  template <class S>
  void list(std::string_view name, std::vector<S>& values) {
    const YamlReader at = reader_.child(name);
    if (!at.present()) return;
    if (!at.is_sequence()) {
      at.fail(at.has_value() ? "is not a list" : "has no value",
              "a list of sections (`- key: ...`)");
    }
    values.clear();
    for (const YamlReader& item : at.elements()) {
      if (!item.is_map()) item.fail("is not a section", "a map of keys (`- key: ...`)");
      S value{};
      Load child(item);
      fields(child, value);
      item.finish();
      values.push_back(std::move(value));
    }
  }

 private:
  YamlReader reader_;
};

// Scalars are written as text so that doubles get their shortest exact form ("0.1").
YAML::Node encode(double value) { return YAML::Node(format_number(value)); }
YAML::Node encode(int value) { return YAML::Node(std::to_string(value)); }
YAML::Node encode(unsigned long value) { return YAML::Node(std::to_string(value)); }
YAML::Node encode(bool value) { return YAML::Node(value ? "true" : "false"); }
YAML::Node encode(const std::string& value) { return YAML::Node(value); }
template <int N>
YAML::Node encode(const Eigen::Matrix<double, N, 1>& value) {
  YAML::Node out(YAML::NodeType::Sequence);
  for (int i = 0; i < N; ++i) out.push_back(encode(value[i]));
  out.SetStyle(YAML::EmitterStyle::Flow);
  return out;
}
template <class T>
YAML::Node encode(const std::vector<T>& values) {
  YAML::Node out(YAML::NodeType::Sequence);
  for (const T& value : values) out.push_back(encode(value));
  out.SetStyle(YAML::EmitterStyle::Flow);  // lists of numbers, vectors or names: one line
  return out;
}

// A list element whose values are all scalars or lists is written on one line.
void flow_if_flat(YAML::Node& map) {
  for (auto it = map.begin(); it != map.end(); ++it) {
    if (!it->second.IsScalar() && !it->second.IsSequence()) return;
  }
  map.SetStyle(YAML::EmitterStyle::Flow);
}

class Dump {
 public:
  static constexpr bool kLoading = false;
  YAML::Node node{YAML::NodeType::Map};

  template <class T>
  void field(std::string_view name, const T& value, const Range& = {}) {
    node[std::string(name)] = encode(value);
  }
  template <class T>
  void required(std::string_view name, const T& value, const Range& range = {}) {
    field(name, value, range);
  }
  template <class T>
  void required(std::string_view name, const std::optional<T>& value, const Range& range = {}) {
    if (value) field(name, *value, range);
  }
  template <class T>
  void optional(std::string_view name, const std::optional<T>& value, const Range& range = {},
                std::string_view none_word = {}) {
    if (value) {
      field(name, *value, range);
    } else if (!none_word.empty()) {
      node[std::string(name)] = std::string(none_word);
    }
  }
  template <class E, std::size_t N>
  void choice(std::string_view name, const E& value, const Table<E, N>& table, bool = false) {
    node[std::string(name)] = std::string(choice_name(value, Choices<E>(table)));
  }
  template <class S>
  void section(std::string_view name, S& value) {
    Dump child;
    fields(child, value);
    node[std::string(name)] = child.node;
  }
  template <class S>
  void list(std::string_view name, std::vector<S>& values) {
    YAML::Node out(YAML::NodeType::Sequence);
    for (S& value : values) {
      Dump child;
      fields(child, value);
      flow_if_flat(child.node);
      out.push_back(child.node);
    }
    if (values.empty()) out.SetStyle(YAML::EmitterStyle::Flow);  // `faults: []`
    node[std::string(name)] = out;
  }
};

// ---- the keys of every section ------------------------------------------------------------

template <class V>
void fields(V& v, RunConfig& c) {
  v.field("tick_s", c.tick_s, Range::positive());
  v.field("substep_s", c.substep_s, Range::positive());
  v.field("duration_s", c.duration_s, Range::positive());
  v.choice("mode", c.mode, kRunModes);
  v.field("watchdog_s", c.watchdog_s, Range::positive());
}

template <class V>
void fields(V& v, PoseConfig& c) {
  v.field("position_m", c.position_m);
  v.field("rpy_deg", c.rpy_deg);
}

template <class V>
void fields(V& v, HydrodynamicsConfig& c) {
  v.field("added_mass_ratio", c.added_mass_ratio, Range::closed(0.0, 5.0));
  v.field("added_inertia_ratio", c.added_inertia_ratio, Range::closed(0.0, 5.0));
  v.field("linear_damping", c.linear_damping, Range::non_negative());
  v.field("quadratic_damping", c.quadratic_damping, Range::non_negative());
}

template <class V>
void fields(V& v, HullConfig& c) {
  v.field("size_m", c.size_m, Range::positive());
  v.optional("displaced_volume_m3", c.displaced_volume_m3, Range::positive(), "auto");
  v.field("net_buoyancy_n", c.net_buoyancy_n);
  v.field("cb_above_cg_m", c.cb_above_cg_m, Range::non_negative());
}

template <class V>
void fields(V& v, ThrusterConfig& c) {
  v.required("position_m", c.position_m);
  v.required("direction", c.direction);
}

template <class V>
void fields(V& v, ThrustersConfig& c) {
  v.field("max_thrust_n", c.max_thrust_n, Range::positive());
  v.field("time_constant_s", c.time_constant_s, Range::non_negative());
  v.list("layout", c.layout);
}

template <class V>
void fields(V& v, DhRow& c) {
  v.field("theta_offset_deg", c.theta_offset_deg);
  v.field("d_m", c.d_m);
  v.field("a_m", c.a_m);
  v.field("alpha_deg", c.alpha_deg);
}

template <class V>
void fields(V& v, ArmConfig& c) {
  v.choice("task", c.task, kArmTasks);
  v.section("mount", c.mount);
  v.list("dh", c.dh);
  v.field("joint_lower_deg", c.joint_lower_deg, Range::closed(-360.0, 360.0));
  v.field("joint_upper_deg", c.joint_upper_deg, Range::closed(-360.0, 360.0));
  v.field("link_masses_kg", c.link_masses_kg, Range::positive());
  v.field("link_diameter_m", c.link_diameter_m, Range::positive());
  v.field("joint_stiffness_nm_per_rad", c.joint_stiffness_nm_per_rad, Range::positive());
  v.field("joint_damping_nms_per_rad", c.joint_damping_nms_per_rad, Range::non_negative());
  v.field("compliant_stiffness_nm_per_rad", c.compliant_stiffness_nm_per_rad, Range::positive());
  v.field("compliant_damping_nms_per_rad", c.compliant_damping_nms_per_rad, Range::non_negative());
  v.field("max_joint_torque_nm", c.max_joint_torque_nm, Range::positive());
  v.field("max_joint_speed_dps", c.max_joint_speed_dps, Range::positive());
}

template <class V>
void fields(V& v, VehiclesConfig& c) {
  v.field("count", c.count, Range::closed(1, 16));
  v.field("reference", c.reference, Range::non_negative());
  v.field("mass_kg", c.mass_kg, Range::positive());
  v.section("hull", c.hull);
  v.section("hydrodynamics", c.hydrodynamics);
  v.section("thrusters", c.thrusters);
  v.section("arm", c.arm);
  v.field("ws_min_m", c.ws_min_m, Range::positive());
}

template <class V>
void fields(V& v, ObjectConfig& c) {
  v.field("size_m", c.size_m, Range::positive());
  v.field("mass_kg", c.mass_kg, Range::positive());
  v.field("net_weight_n", c.net_weight_n);
  v.section("hydrodynamics", c.hydrodynamics);
  v.field("initial_position_m", c.initial_position_m);
  v.list("connection_points", c.connection_points);
  v.section("grasp", c.grasp);
}

template <class V>
void fields(V& v, Obstacle& c) {
  v.required("center_m", c.center_m);
  if constexpr (V::kLoading) {
    // radius_m is accepted as the other way to give the size; the dump writes diameter_m.
    const YamlReader& at = v.reader();
    if (at.has("radius_m")) {
      if (at.has("diameter_m")) {
        at.child("radius_m")
            .fail_no_value("is given together with diameter_m", "one of radius_m or diameter_m");
      }
      c.diameter_m = 2.0 * at.require<double>("radius_m", Range::positive());
      return;
    }
  }
  v.field("diameter_m", c.diameter_m, Range::positive());
}

template <class V>
void fields(V& v, TrackConfig& c) {
  v.field("waypoints_m", c.waypoints_m);
  v.field("speed_mps", c.speed_mps, Range::positive());
}

template <class V>
void fields(V& v, PotentialParams& c) {
  v.field("R", c.R, Range::positive());
  v.field("k_s", c.k_s, Range::positive());
  v.field("k_p", c.k_p, Range::non_negative());
  v.field("d_c", c.d_c, Range::positive());
  v.field("k_c", c.k_c, Range::non_negative());
  v.field("ws_max", c.ws_max, Range::positive());
  v.field("k_ws", c.k_ws, Range::non_negative());
  v.field("k_ra", c.k_ra, Range::non_negative());
  v.field("d_o", c.d_o, Range::positive());
  v.field("k_o", c.k_o, Range::non_negative());
}

// rate_hz and dropout, common to every sensor.
template <class V, class S>
void sampling_fields(V& v, S& c) {
  v.field("rate_hz", c.rate_hz, Range::positive());
  v.field("dropout", c.dropout, kProbability);
}

template <class V>
void fields(V& v, ImuConfig& c) {
  sampling_fields(v, c);
  v.field("orientation_sigma_deg", c.orientation_sigma_deg, Range::non_negative());
  v.field("orientation_bias_deg", c.orientation_bias_deg);
  v.field("angular_rate_sigma_dps", c.angular_rate_sigma_dps, Range::non_negative());
  v.field("angular_rate_bias_dps", c.angular_rate_bias_dps);
}

template <class V>
void fields(V& v, DvlConfig& c) {
  sampling_fields(v, c);
  v.field("sigma_mps", c.sigma_mps, Range::non_negative());
  v.field("bias_mps", c.bias_mps);
}

template <class V>
void fields(V& v, DepthConfig& c) {
  sampling_fields(v, c);
  v.field("sigma_m", c.sigma_m, Range::non_negative());
  v.field("bias_m", c.bias_m);
}

template <class V>
void fields(V& v, JointEncoderConfig& c) {
  sampling_fields(v, c);
  v.field("sigma_deg", c.sigma_deg, Range::non_negative());
  v.field("bias_deg", c.bias_deg);
}

template <class V>
void fields(V& v, ObstacleSensorConfig& c) {
  sampling_fields(v, c);
  v.field("sigma_m", c.sigma_m, Range::non_negative());
  v.field("bias_m", c.bias_m);
  v.field("range_m", c.range_m, Range::positive());
  v.field("fov_deg", c.fov_deg, Range::left_open(0.0, 360.0));
  v.choice("mode", c.mode, kObstacleSensing);
}

template <class V>
void fields(V& v, GpsConfig& c) {
  sampling_fields(v, c);
  v.field("sigma_m", c.sigma_m, Range::non_negative());
  v.field("bias_m", c.bias_m);
}

template <class V>
void fields(V& v, HeadingConfig& c) {
  sampling_fields(v, c);
  v.field("sigma_deg", c.sigma_deg, Range::non_negative());
  v.field("bias_deg", c.bias_deg);
}

template <class V>
void fields(V& v, UsblConfig& c) {
  sampling_fields(v, c);
  v.field("sigma_m", c.sigma_m, Range::non_negative());
  v.field("sigma_per_range", c.sigma_per_range, Range::non_negative());
  v.field("bias_m", c.bias_m);
}

template <class V>
void fields(V& v, SensorsConfig& c) {
  v.section("imu", c.imu);
  v.section("dvl", c.dvl);
  v.section("depth", c.depth);
  v.section("joints", c.joints);
  v.section("obstacle", c.obstacle);
  v.section("gps", c.gps);
  v.section("heading", c.heading);
  v.section("usbl", c.usbl);
}

template <class V>
void fields(V& v, ModemConfig& c) {
  v.field("bitrate_bps", c.bitrate_bps, Range::positive());
  v.field("preamble_s", c.preamble_s, Range::non_negative());
  v.field("frame_bytes", c.frame_bytes, Range::at_least(1));
  v.field("max_frames", c.max_frames, Range::at_least(1));
  v.field("fixed_frames", c.fixed_frames);
  v.field("max_message_bytes", c.max_message_bytes, Range::at_least(1));
}

template <class V>
void fields(V& v, GilbertElliottConfig& c) {
  v.field("p_good_to_bad", c.p_good_to_bad, kProbability);
  v.field("p_bad_to_good", c.p_bad_to_good, kProbability);
  v.field("loss_good", c.loss_good, kProbability);
  v.field("loss_bad", c.loss_bad, kProbability);
}

template <class V>
void fields(V& v, SnrLossConfig& c) {
  v.field("source_level_db", c.source_level_db);
  v.field("noise_level_db", c.noise_level_db);
  v.field("frequency_hz", c.frequency_hz, Range::positive());
  v.field("bandwidth_hz", c.bandwidth_hz, Range::positive());
  v.field("spreading_exponent", c.spreading_exponent, Range::closed(1.0, 2.0));
}

template <class V>
void fields(V& v, TdmaSlot& c) {
  v.required("node", c.node);
  v.required("start_s", c.start_s, Range::non_negative());
  v.required("length_s", c.length_s, Range::positive());
}

template <class V>
void fields(V& v, TdmaSchedule& c) {
  v.field("cycle_s", c.cycle_s, Range::non_negative());
  v.field("guard_s", c.guard_s, Range::non_negative());
  v.field("message_bytes", c.message_bytes, Range::at_least(1));
  v.field("max_range_m", c.max_range_m, Range::positive());
  v.list("slots", c.slots);
}

template <class V>
void fields(V& v, LinkOverride& c) {
  v.required("src", c.src);
  v.required("dst", c.dst);
  v.field("both_ways", c.both_ways);
  v.optional("extra_latency_s", c.extra_latency_s, Range::non_negative());
  v.optional("loss", c.loss, kProbability);
}

template <class V>
void fields(V& v, CommsConfig& c) {
  v.choice("profile", c.profile, kModemProfiles);
  // The modem's figures default to the chosen profile's, then each may be overridden.
  if constexpr (V::kLoading) c.modem = modem_profile(c.profile);
  v.section("modem", c.modem);
  v.field("extra_latency_s", c.extra_latency_s, Range::non_negative());
  v.field("loss", c.loss, kProbability);
  v.field("sound_speed_mps", c.sound_speed_mps, Range::closed(1300.0, 1800.0));
  v.field("range_limit_m", c.range_limit_m, Range::positive());
  v.choice("loss_model", c.loss_model, kLossModels);
  v.section("gilbert_elliott", c.gilbert_elliott);
  v.section("snr", c.snr);
  v.field("tx_queue_messages", c.tx_queue_messages, Range::at_least(1));
  v.section("schedule", c.schedule);
  v.list("links", c.links);
}

template <class V>
void fields(V& v, GuidanceConfig& c) {
  v.field("speed_per_force_mps_per_n", c.speed_per_force_mps_per_n, Range::positive());
  v.field("max_speed_mps", c.max_speed_mps, Range::positive());
  v.field("velocity_gain_n_s_per_m", c.velocity_gain_n_s_per_m, Range::positive());
  v.field("integral_gain_n_per_m", c.integral_gain_n_per_m, Range::non_negative());
  v.field("integral_limit_m", c.integral_limit_m, Range::positive());
  v.field("depth_gain_per_s", c.depth_gain_per_s, Range::positive());
  v.field("max_depth_speed_mps", c.max_depth_speed_mps, Range::positive());
  v.field("feed_forward_gd", c.feed_forward_gd);
}

template <class V>
void fields(V& v, ControlConfig& c) {
  v.choice("mode", c.mode, kControlModes);
  v.section("guidance", c.guidance);
}

template <class V>
void fields(V& v, RosvConfig& c) {
  v.field("depth_offset_m", c.depth_offset_m, Range::positive());
  v.field("p_gain_per_s", c.p_gain_per_s, Range::non_negative());
  v.field("max_speed_mps", c.max_speed_mps, Range::positive());
}

// A fault takes only the keys of its kind; any other key is refused as unknown.
template <class V>
void fields(V& v, Fault& c) {
  v.choice("kind", c.kind, kFaultKinds, /*required=*/true);
  v.required("at_s", c.at_s, Range::non_negative());
  v.optional("duration_s", c.duration_s, Range::positive());
  switch (c.kind) {
    case FaultKind::kCutLink:
      v.required("src", c.src);
      v.required("dst", c.dst);
      v.field("both_ways", c.both_ways);
      break;
    case FaultKind::kSilenceNode:
      v.required("node", c.node);
      break;
    case FaultKind::kSetLoss:
      v.required("loss", c.loss, kProbability);
      v.optional("src", c.src);
      v.optional("dst", c.dst);
      v.field("both_ways", c.both_ways);
      break;
    case FaultKind::kSetLatency:
      v.required("extra_latency_s", c.extra_latency_s, Range::non_negative());
      v.optional("src", c.src);
      v.optional("dst", c.dst);
      v.field("both_ways", c.both_ways);
      break;
    case FaultKind::kPartition:
      v.required("groups", c.groups);
      break;
  }
}

template <class V>
void fields(V& v, OceanConfig& c) {
  v.field("current_mps", c.current_mps);
  v.field("density_kg_m3", c.density_kg_m3, Range::positive());
  v.field("gravity_mps2", c.gravity_mps2, Range::positive());
}

template <class V>
void fields(V& v, MetricsConfig& c) {
  v.field("epsilon_m", c.epsilon_m, Range::non_negative());
  v.field("back_on_track_error_m", c.back_on_track_error_m, Range::positive());
  v.field("back_on_track_within_s", c.back_on_track_within_s, Range::positive());
  v.field("back_on_track_per_deflection_s_per_m", c.back_on_track_per_deflection_s_per_m, Range::non_negative());
}

template <class V>
void fields(V& v, Scenario& c) {
  v.field("name", c.name);
  v.field("seed", c.seed);
  v.section("run", c.run);
  v.section("vehicles", c.vehicles);
  v.section("object", c.object);
  v.list("obstacles", c.obstacles);
  v.section("track", c.track);
  v.section("potentials", c.potentials);
  v.section("control", c.control);
  v.section("sensors", c.sensors);
  v.section("comms", c.comms);
  v.section("rosv", c.rosv);
  v.list("faults", c.faults);
  v.section("ocean", c.ocean);
  v.section("metrics", c.metrics);
}

// ---- derived defaults ---------------------------------------------------------------------

// Fills what the scenario leaves to be derived from other values (see scenario.hpp).
void resolve(Scenario& s, const YamlReader& root) {
  if (s.object.connection_points.empty()) {
    if (s.vehicles.count != 4) {
      // Pointed at vehicles.count when the input sets it: that is what asks for other points.
      const YamlReader count = root.at_path("vehicles.count");
      (count.present() ? count : root.at_path("object.connection_points"))
          .fail("leaves object.connection_points to be given",
                "one connection point per vehicle (vehicles.count = " +
                    std::to_string(s.vehicles.count) +
                    "); the four top corners are the default only for 4 vehicles");
    }
    s.object.connection_points = default_connection_points(s.object.size_m);
  }

  TdmaSchedule& schedule = s.comms.schedule;
  if (schedule.slots.empty()) {
    // One slot per node, back to back, each the shortest allowed length in whole ticks.
    const double ticks = std::ceil(min_slot_length_s(s.comms) / s.run.tick_s - 1e-9);
    const double length_s = std::max(1.0, ticks) * s.run.tick_s;
    double start_s = 0.0;
    for (const std::string& node : node_names(s.vehicles.count)) {
      schedule.slots.push_back({node, start_s, length_s});
      start_s += length_s;
    }
  }
  if (schedule.cycle_s == 0.0) {
    for (const TdmaSlot& slot : schedule.slots) {
      schedule.cycle_s = std::max(schedule.cycle_s, slot.start_s + slot.length_s);
    }
  }
}

// ---- cross-field validation ---------------------------------------------------------------

class Checks {
 public:
  Checks(const Scenario& s, const YamlReader& root) : s_(s), root_(root) {}

  void all() {
    run();
    vehicles();
    object_and_obstacles();
    track();
    sensors();
    comms();
    faults();
    if (s_.rosv.max_speed_mps < s_.track.speed_mps) {
      at("rosv.max_speed_mps")
          .fail("is below track.speed_mps",
                ">= track.speed_mps (" + format_number(s_.track.speed_mps) + ")");
    }
  }

 private:
  YamlReader at(const std::string& key) const { return root_.at_path(key); }
  // The first of several related keys that the input sets, so the message points at a line
  // the user wrote; the first key when none is set.
  YamlReader either(const std::string& first, const std::string& second) const {
    const YamlReader a = at(first);
    return a.present() || !at(second).present() ? a : at(second);
  }
  std::string nodes_allowed() const { return YamlReader::join(node_names(s_.vehicles.count)); }
  bool known_node(const std::string& node) const {
    if (node == kRosvNode) return true;
    const std::optional<int> index = vehicle_index(node);
    return index && *index < s_.vehicles.count;
  }
  void check_node(const std::string& key, const std::string& node) const {
    if (!known_node(node)) at(key).fail("is not a node of this scenario", nodes_allowed(), node);
  }

  void run() const {
    const RunConfig& r = s_.run;
    if (r.substep_s > r.tick_s) {
      at("run.substep_s")
          .fail("is longer than run.tick_s", "<= tick_s (" + format_number(r.tick_s) + ")");
    }
    const double substeps = r.tick_s / r.substep_s;
    if (std::abs(substeps - std::round(substeps)) > 1e-9 * substeps) {
      at("run.substep_s")
          .fail("does not divide run.tick_s into whole substeps",
                "tick_s / n for a whole n, e.g. " + format_number(r.tick_s / std::ceil(substeps)));
    }
    if (r.duration_s < r.tick_s) {
      at("run.duration_s")
          .fail("is shorter than one tick", ">= tick_s (" + format_number(r.tick_s) + ")");
    }
  }

  void vehicles() const {
    const VehiclesConfig& v = s_.vehicles;
    if (v.reference >= v.count) {
      either("vehicles.reference", "vehicles.count")
          .fail("leaves no reference vehicle",
                "vehicles.reference in [0, " + std::to_string(v.count - 1) + "]");
    }
    if (v.ws_min_m >= s_.potentials.ws_max) {
      either("potentials.ws_max", "vehicles.ws_min_m")
          .fail("leaves an empty workspace: vehicles.ws_min_m (" + format_number(v.ws_min_m) +
                    ") >= potentials.ws_max (" + format_number(s_.potentials.ws_max) + ")",
                "vehicles.ws_min_m < potentials.ws_max");
    }

    // An `auto` hull volume is trimmed to displace what hull + arm weigh plus net_buoyancy_n:
    // that must be something. (The world's trim also needs more than the arm's own volume, which
    // depends on its geometry; it refuses that naming the same key.)
    if (!v.hull.displaced_volume_m3.has_value()) {
      const double weight_n = (v.mass_kg + v.arm.link_masses_kg.sum()) * s_.ocean.gravity_mps2;
      if (weight_n + v.hull.net_buoyancy_n <= 0.0) {
        either("vehicles.hull.net_buoyancy_n", "vehicles.mass_kg")
            .fail("leaves the vehicle no displaced volume",
                  "vehicles.hull.net_buoyancy_n > −(hull + arm weight) (" +
                      format_number(-weight_n) + " N)");
      }
    }

    const ArmConfig& arm = v.arm;
    if (arm.dh.size() != 7) {
      at("vehicles.arm.dh")
          .fail("has " + std::to_string(arm.dh.size()) + " rows", "7 rows, one per joint (Table 2)",
                std::string());
    }
    for (int i = 0; i < 7; ++i) {
      if (arm.joint_lower_deg[i] >= arm.joint_upper_deg[i]) {
        either("vehicles.arm.joint_upper_deg." + std::to_string(i),
               "vehicles.arm.joint_lower_deg." + std::to_string(i))
            .fail("gives joint " + std::to_string(i + 1) + " an empty range (lower " +
                      format_number(arm.joint_lower_deg[i]) + ", upper " +
                      format_number(arm.joint_upper_deg[i]) + ")",
                  "joint_lower_deg < joint_upper_deg");
      }
    }

    // 6-DOF authority: the thrust matrix H (τ = H·S) must have rank 6.
    const std::vector<ThrusterConfig>& layout = v.thrusters.layout;
    for (std::size_t i = 0; i < layout.size(); ++i) {
      if (!(layout[i].direction.norm() > 1e-9)) {
        at("vehicles.thrusters.layout." + std::to_string(i) + ".direction")
            .fail("is a zero vector", "a non-zero thrust direction");
      }
    }
    const int rank = layout.empty() ? 0 : thruster_matrix_rank(thruster_matrix(layout));
    if (rank < 6) {
      at("vehicles.thrusters.layout")
          .fail("has no full 6-DOF authority (" + std::to_string(layout.size()) +
                    " thrusters, rank of H " + std::to_string(rank) + ")",
                "a layout whose thrust matrix H has rank 6", std::string());
    }
  }

  void object_and_obstacles() const {
    const ObjectConfig& o = s_.object;
    const double weight_n = o.mass_kg * s_.ocean.gravity_mps2;
    if (o.net_weight_n >= weight_n) {
      either("object.net_weight_n", "object.mass_kg")
          .fail("leaves the object no displaced volume",
                "object.net_weight_n < mass_kg·gravity (" + format_number(weight_n) + " N)");
    }
    if (o.connection_points.size() != static_cast<std::size_t>(s_.vehicles.count)) {
      either("object.connection_points", "vehicles.count")
          .fail("gives " + std::to_string(o.connection_points.size()) + " connection points for " +
                    std::to_string(s_.vehicles.count) + " vehicles",
                "one connection point per vehicle", std::string());
    }
    const Eigen::Vector3d half = o.size_m / 2.0;
    for (std::size_t i = 0; i < o.connection_points.size(); ++i) {
      const Eigen::Vector3d& p = o.connection_points[i].position_m;
      if ((p.cwiseAbs() - half).maxCoeff() > 1e-9) {
        at("object.connection_points." + std::to_string(i) + ".position_m")
            .fail("lies outside the object",
                  "|x| <= " + format_number(half.x()) + ", |y| <= " + format_number(half.y()) +
                      ", |z| <= " + format_number(half.z()) + " (half of object.size_m)");
      }
    }

    // No obstacle may start inside the object (level, x_obj along the first leg).
    const Eigen::Matrix3d R_W_obj = R_W_track(s_.track);
    for (std::size_t i = 0; i < s_.obstacles.size(); ++i) {
      const Obstacle& obstacle = s_.obstacles[i];
      const Eigen::Vector3d p_obj_c =
          R_W_obj.transpose() * (obstacle.center_m - o.initial_position_m);
      const Eigen::Vector3d nearest = p_obj_c.cwiseMax(-half).cwiseMin(half);
      if ((p_obj_c - nearest).norm() <= obstacle.diameter_m / 2.0) {
        at("obstacles." + std::to_string(i) + ".center_m")
            .fail("puts the obstacle inside the object at t = 0",
                  "a sphere clear of the object box at object.initial_position_m");
      }
    }
  }

  void track() const {
    const std::vector<Eigen::Vector2d>& waypoints = s_.track.waypoints_m;
    if (waypoints.size() < 2) {
      at("track.waypoints_m")
          .fail("has " + std::to_string(waypoints.size()) + " waypoints",
                "at least 2 waypoints [north, east]");
    }
    for (std::size_t i = 1; i < waypoints.size(); ++i) {
      if ((waypoints[i] - waypoints[i - 1]).norm() < 1e-6) {
        at("track.waypoints_m." + std::to_string(i))
            .fail("repeats the waypoint before it", "consecutive waypoints at least 1e-6 m apart");
      }
    }
  }

  void sensors() const {
    const SensorsConfig& c = s_.sensors;
    if (c.obstacle.range_m < s_.potentials.d_o) {
      const std::string problem =
          "puts the obstacle zone beyond the obstacle sensor: "
          "sensors.obstacle.range_m (" +
          format_number(c.obstacle.range_m) + ") < potentials.d_o (" +
          format_number(s_.potentials.d_o) + ")";
      either("sensors.obstacle.range_m", "potentials.d_o")
          .fail(problem, "sensors.obstacle.range_m >= potentials.d_o");
    }
    const double max_rate_hz = 1.0 / s_.run.tick_s;
    const std::pair<const char*, double> rates[] = {
        {"imu", c.imu.rate_hz},           {"dvl", c.dvl.rate_hz},
        {"depth", c.depth.rate_hz},       {"joints", c.joints.rate_hz},
        {"obstacle", c.obstacle.rate_hz}, {"gps", c.gps.rate_hz},
        {"heading", c.heading.rate_hz},   {"usbl", c.usbl.rate_hz}};
    for (const auto& [sensor, rate_hz] : rates) {
      if (rate_hz > max_rate_hz * (1.0 + 1e-9)) {
        either("sensors." + std::string(sensor) + ".rate_hz", "run.tick_s")
            .fail("is faster than the ticks (" + format_number(max_rate_hz) + " Hz)",
                  "sensors." + std::string(sensor) + ".rate_hz <= 1 / run.tick_s");
      }
    }
  }

  void comms() const {
    const CommsConfig& c = s_.comms;
    const ModemConfig& m = c.modem;
    if (m.fixed_frames && m.max_message_bytes > m.frame_bytes * m.max_frames) {
      at("comms.modem.max_message_bytes")
          .fail("does not fit in max_frames frames",
                "<= frame_bytes·max_frames (" + std::to_string(m.frame_bytes * m.max_frames) + ")",
                std::to_string(m.max_message_bytes));
    }
    if (c.schedule.message_bytes > m.max_message_bytes) {
      at("comms.schedule.message_bytes")
          .fail("is longer than the modem's largest message",
                "<= comms.modem.max_message_bytes (" + std::to_string(m.max_message_bytes) + ")",
                std::to_string(c.schedule.message_bytes));
    }

    // TDMA: known nodes, long enough, inside the cycle, no overlap, everyone has a slot.
    const std::vector<TdmaSlot>& slots = c.schedule.slots;
    const double min_length_s = min_slot_length_s(c);
    for (std::size_t i = 0; i < slots.size(); ++i) {
      const std::string key = "comms.schedule.slots." + std::to_string(i);
      check_node(key + ".node", slots[i].node);
      if (slots[i].length_s < min_length_s - 1e-9) {
        at(key + ".length_s")
            .fail("is too short for one message",
                  ">= " + format_number(min_length_s) + " s (air time of " +
                      std::to_string(c.schedule.message_bytes) +
                      " bytes + max_range_m / sound speed + guard_s)");
      }
      if (slots[i].start_s + slots[i].length_s > c.schedule.cycle_s + 1e-9) {
        either("comms.schedule.cycle_s", key + ".length_s")
            .fail("ends after the cycle (slot " + std::to_string(i) + " ends at " +
                      format_number(slots[i].start_s + slots[i].length_s) + " s)",
                  "start_s + length_s <= comms.schedule.cycle_s (" +
                      format_number(c.schedule.cycle_s) + ")");
      }
    }
    std::vector<std::size_t> order(slots.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::sort(order.begin(), order.end(),
              [&](std::size_t a, std::size_t b) { return slots[a].start_s < slots[b].start_s; });
    for (std::size_t k = 1; k < order.size(); ++k) {
      const TdmaSlot& before = slots[order[k - 1]];
      const TdmaSlot& slot = slots[order[k]];
      if (slot.start_s < before.start_s + before.length_s - 1e-9) {
        at("comms.schedule.slots." + std::to_string(order[k]) + ".start_s")
            .fail("overlaps slot " + std::to_string(order[k - 1]) + " (" + before.node + ", " +
                      format_number(before.start_s) + " to " +
                      format_number(before.start_s + before.length_s) + " s)",
                  ">= " + format_number(before.start_s + before.length_s));
      }
    }
    for (const std::string& node : node_names(s_.vehicles.count)) {
      const bool has_slot = std::any_of(slots.begin(), slots.end(),
                                        [&](const TdmaSlot& slot) { return slot.node == node; });
      if (!has_slot) {
        at("comms.schedule.slots")
            .fail("gives node " + node + " no slot",
                  "at least one slot for each of " + nodes_allowed(), std::string());
      }
    }

    for (std::size_t i = 0; i < c.links.size(); ++i) {
      const std::string key = "comms.links." + std::to_string(i);
      check_node(key + ".src", c.links[i].src);
      check_node(key + ".dst", c.links[i].dst);
      if (c.links[i].src == c.links[i].dst) {
        at(key + ".dst").fail("is the same node as src", "a node other than " + c.links[i].src);
      }
    }
  }

  void faults() const {
    for (std::size_t i = 0; i < s_.faults.size(); ++i) {
      const Fault& f = s_.faults[i];
      const std::string key = "faults." + std::to_string(i);
      if (f.at_s > s_.run.duration_s) {
        at(key + ".at_s")
            .fail("is after the end of the run",
                  "<= run.duration_s (" + format_number(s_.run.duration_s) + ")");
      }
      if (f.src) check_node(key + ".src", *f.src);
      if (f.dst) check_node(key + ".dst", *f.dst);
      if (f.node) check_node(key + ".node", *f.node);
      if (f.src && f.dst && *f.src == *f.dst) {
        at(key + ".dst").fail("is the same node as src", "a node other than " + *f.src);
      }
      if (f.src.has_value() != f.dst.has_value()) {
        at(key + (f.src ? ".src" : ".dst"))
            .fail("is given without its other end", "both src and dst, or neither (every link)");
      }
      if (f.kind == FaultKind::kPartition) partition(key, f.groups);
    }
  }

  void partition(const std::string& key,
                 const std::vector<std::vector<std::string>>& groups) const {
    if (groups.size() < 2) {
      at(key + ".groups")
          .fail("has " + std::to_string(groups.size()) + " groups",
                "at least 2 groups of node names");
    }
    std::vector<std::string> seen;
    for (std::size_t g = 0; g < groups.size(); ++g) {
      const std::string group_key = key + ".groups." + std::to_string(g);
      if (groups[g].empty()) at(group_key).fail("is empty", "at least one node name");
      for (std::size_t n = 0; n < groups[g].size(); ++n) {
        const std::string& node = groups[g][n];
        const std::string node_key = group_key + "." + std::to_string(n);
        check_node(node_key, node);
        if (std::find(seen.begin(), seen.end(), node) != seen.end()) {
          at(node_key).fail("is in two groups", "each node in at most one group");
        }
        seen.push_back(node);
      }
    }
  }

  const Scenario& s_;
  const YamlReader& root_;
};

void check_name(const Scenario& s, const YamlReader& root) {
  const bool ok = !s.name.empty() && std::all_of(s.name.begin(), s.name.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.';
  });
  if (!ok) {
    root.at_path("name").fail("is not a usable name", "letters, digits, '_', '-' and '.'", s.name);
  }
}

// ---- loading ------------------------------------------------------------------------------

Scenario read_tree(const YAML::Node& root, std::shared_ptr<const YamlSource> source) {
  const YamlReader reader(root, std::move(source));
  Scenario scenario;
  Load load(reader);
  fields(load, scenario);
  reader.finish();
  check_name(scenario, reader);
  resolve(scenario, reader);
  Checks(scenario, reader).all();
  return scenario;
}

Scenario load_tree(YAML::Node root, const std::string& file,
                   const std::vector<std::string>& overrides) {
  auto source = std::make_shared<YamlSource>();
  source->file = file;
  if (!overrides.empty()) {
    // A list an override edits but the file does not write is taken from the scenario
    // resolved so far, so `comms.schedule.slots.0.length_s=2` edits the derived schedule.
    const FillMissing fill = [&](const std::string& key) {
      const Scenario so_far = read_tree(YAML::Clone(root), std::make_shared<YamlSource>(*source));
      const YAML::Node resolved = resolved_scenario(so_far);
      return YamlReader(resolved, file).at_path(key).node();
    };
    apply_overrides(root, overrides, *source, fill);
  }
  return read_tree(root, source);
}

}  // namespace

// ---- public API ---------------------------------------------------------------------------

Scenario load_scenario(const std::filesystem::path& path,
                       const std::vector<std::string>& overrides) {
  const std::string file = path.string();
  return load_tree(parse_yaml_file(file), file, overrides);
}

Scenario load_scenario_from_string(const std::string& text, const std::string& name,
                                   const std::vector<std::string>& overrides) {
  return load_tree(parse_yaml(text, name), name, overrides);
}

Scenario validated_scenario(const Scenario& scenario, const std::string& name) {
  return load_scenario_from_string(dump_scenario(scenario), name);
}

YAML::Node resolved_scenario(const Scenario& scenario) {
  Scenario copy = scenario;  // the visitor takes non-const references; Dump only reads them
  Dump dump;
  fields(dump, copy);
  return dump.node;
}

std::string dump_scenario(const Scenario& scenario) {
  YAML::Emitter out;
  out.SetIndent(2);
  out << resolved_scenario(scenario);
  return std::string(out.c_str()) + "\n";
}

std::string_view to_string(RunMode mode) { return choice_name(mode, Choices<RunMode>(kRunModes)); }
std::string_view to_string(ObstacleSensing mode) {
  return choice_name(mode, Choices<ObstacleSensing>(kObstacleSensing));
}
std::string_view to_string(ModemProfile profile) {
  return choice_name(profile, Choices<ModemProfile>(kModemProfiles));
}
std::string_view to_string(ArmTask task) { return choice_name(task, Choices<ArmTask>(kArmTasks)); }
std::string_view to_string(ControlMode mode) {
  return choice_name(mode, Choices<ControlMode>(kControlModes));
}
std::string_view to_string(LossModel model) {
  return choice_name(model, Choices<LossModel>(kLossModels));
}
std::string_view to_string(FaultKind kind) {
  return choice_name(kind, Choices<FaultKind>(kFaultKinds));
}

Eigen::Isometry3d to_isometry(const PoseConfig& pose) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = rotation_zyx(pose.rpy_deg * kDegToRad);
  X.translation() = pose.position_m;
  return X;
}

std::vector<ThrusterConfig> default_thruster_layout() {
  const double c = std::sqrt(0.5);
  // Horizontal at (±0.3, ±0.2, 0) at ±45°: surge, sway and yaw; vertical at (±0.3, ±0.25, 0):
  // heave, roll and pitch. Positions are in V, relative to the hull centre.
  return {
      {Eigen::Vector3d(0.3, -0.2, 0.0), Eigen::Vector3d(c, c, 0.0)},
      {Eigen::Vector3d(0.3, 0.2, 0.0), Eigen::Vector3d(c, -c, 0.0)},
      {Eigen::Vector3d(-0.3, -0.2, 0.0), Eigen::Vector3d(c, -c, 0.0)},
      {Eigen::Vector3d(-0.3, 0.2, 0.0), Eigen::Vector3d(c, c, 0.0)},
      {Eigen::Vector3d(0.3, -0.25, 0.0), Eigen::Vector3d(0.0, 0.0, 1.0)},
      {Eigen::Vector3d(0.3, 0.25, 0.0), Eigen::Vector3d(0.0, 0.0, 1.0)},
      {Eigen::Vector3d(-0.3, -0.25, 0.0), Eigen::Vector3d(0.0, 0.0, 1.0)},
      {Eigen::Vector3d(-0.3, 0.25, 0.0), Eigen::Vector3d(0.0, 0.0, 1.0)},
  };
}

std::vector<DhRow> table2_dh(double d1_m, double d3_m, double d5_m, double d7_m) {
  // Table 2: a = 0 throughout; θ offsets of +90° on joints 2 and 4.
  return {{0.0, d1_m, 0.0, 90.0}, {90.0, 0.0, 0.0, 90.0},  {0.0, d3_m, 0.0, -90.0},
          {90.0, 0.0, 0.0, 90.0}, {0.0, d5_m, 0.0, -90.0}, {0.0, 0.0, 0.0, 90.0},
          {0.0, d7_m, 0.0, 0.0}};
}

std::vector<PoseConfig> default_connection_points(const Eigen::Vector3d& object_size_m) {
  const Eigen::Vector3d h = object_size_m / 2.0;
  return {{Eigen::Vector3d(h.x(), h.y(), -h.z()), Eigen::Vector3d::Zero()},
          {Eigen::Vector3d(h.x(), -h.y(), -h.z()), Eigen::Vector3d::Zero()},
          {Eigen::Vector3d(-h.x(), -h.y(), -h.z()), Eigen::Vector3d::Zero()},
          {Eigen::Vector3d(-h.x(), h.y(), -h.z()), Eigen::Vector3d::Zero()}};
}

JointDriveGains joint_drive_gains(const ArmConfig& arm) {
  if (arm.task == ArmTask::kCompliant) {
    return {arm.compliant_stiffness_nm_per_rad, arm.compliant_damping_nms_per_rad};
  }
  return {arm.joint_stiffness_nm_per_rad, arm.joint_damping_nms_per_rad};
}

double min_slot_length_s(const CommsConfig& comms) {
  return air_time_s(comms.modem, comms.schedule.message_bytes) +
         comms.schedule.max_range_m / comms.sound_speed_mps + comms.schedule.guard_s;
}

double initial_heading_rad(const TrackConfig& track) {
  if (track.waypoints_m.size() < 2) return 0.0;
  const Eigen::Vector2d leg = track.waypoints_m[1] - track.waypoints_m[0];
  return std::atan2(leg.y(), leg.x());
}

Eigen::Vector3d initial_G_d(const Scenario& scenario) {
  const Eigen::Vector2d& start = scenario.track.waypoints_m.front();
  return Eigen::Vector3d(start.x(), start.y(), scenario.rosv.depth_offset_m);
}

double l_opt_m(const Scenario& scenario, std::size_t index) {
  return (scenario.obstacles.at(index).diameter_m + scenario.object.size_m.y()) / 2.0 +
         scenario.metrics.epsilon_m;
}

}  // namespace shoal
