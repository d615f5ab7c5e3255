#include "shoal/physics_server/physics_process.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <span>

#include "shoal/common/lockstep_dds.hpp"

namespace shoal::physics {
namespace {

using dds::set_vector3;
using dds::to_vector3;
using lockstep::ProducerId;
using lockstep::TickIndex;

shoal_msg_SensorFrame to_sample(ProducerId id, TickIndex k, double t_s, const VehicleMeasurements& m,
                                std::vector<double>& obstacle_storage) {
  shoal_msg_SensorFrame s{};
  s.vehicle = id;
  s.k = static_cast<std::uint32_t>(k);
  s.t = t_s;
  s.imu_fresh = m.imu_fresh;
  set_vector3(s.rpy_W_V, m.rpy_W_V);
  set_vector3(s.w_V, m.w_V);
  s.dvl_fresh = m.dvl_fresh;
  set_vector3(s.v_V, m.v_V);
  s.depth_fresh = m.depth_fresh;
  s.depth = m.depth_m;
  s.joints_fresh = m.joints_fresh;
  for (int j = 0; j < 7; ++j) s.q[j] = m.q(j);
  s.obstacle_fresh = m.obstacle_fresh;
  obstacle_storage.clear();
  for (const Eigen::Vector3d& p : m.p_V_obs) obstacle_storage.insert(obstacle_storage.end(), {p.x(), p.y(), p.z()});
  dds::point_sequence(s.p_V_obs, std::span<double>(obstacle_storage));
  return s;
}

shoal_msg_RosvSensors to_sample(TickIndex k, double t_s, ProducerId usbl_target, const RosvMeasurements& m) {
  shoal_msg_RosvSensors s{};
  s.k = static_cast<std::uint32_t>(k);
  s.t = t_s;
  s.gps_fresh = m.gps_fresh;
  set_vector3(s.p_W_gps, m.p_W_gps);
  s.heading_fresh = m.heading_fresh;
  s.heading = m.heading_rad;
  s.usbl_fresh = m.usbl_fresh;
  s.usbl_target = usbl_target;
  set_vector3(s.p_R_ref, m.p_R_ref);
  return s;
}

shoal_msg_BodyKind to_idl(BodyKind kind) {
  switch (kind) {
    case BodyKind::kVehicle: return shoal_msg_BODY_VEHICLE;
    case BodyKind::kRosv: return shoal_msg_BODY_ROSV;
    case BodyKind::kObject: return shoal_msg_BODY_OBJECT;
  }
  return shoal_msg_BODY_VEHICLE;
}

const char* fault_kind_name(shoal_msg_FaultKind kind) {
  switch (kind) {
    case shoal_msg_FAULT_CUT_LINK: return "cut_link";
    case shoal_msg_FAULT_SILENCE_NODE: return "silence_node";
    case shoal_msg_FAULT_OVERRIDE_LOSS: return "set_loss";
    case shoal_msg_FAULT_OVERRIDE_LATENCY: return "set_latency";
    case shoal_msg_FAULT_PARTITION: return "partition";
    case shoal_msg_FAULT_CLEAR: return "clear";
  }
  return "unknown";
}

}  // namespace

std::vector<std::string> default_peer_names(const Scenario& scenario) {
  std::vector<std::string> names{"comms", std::string(kRosvNode)};
  for (int i = 0; i < scenario.vehicles.count; ++i) names.push_back(vehicle_node(i));
  return names;
}

AgentReport to_report(const shoal_msg_AgentOutput& sample) {
  AgentReport r;
  r.id = sample.id;
  const auto thrusts = dds::sequence_view(sample.thrust);
  r.thrusts_n.assign(thrusts.begin(), thrusts.end());
  const auto qdot = dds::sequence_view(sample.joint_velocity);
  for (std::size_t j = 0; j < std::min<std::size_t>(qdot.size(), 7); ++j) r.qdot_radps(static_cast<Eigen::Index>(j)) = qdot[j];
  r.v_W_cmd = to_vector3(sample.v_W_cmd);
  r.yaw_rate_cmd_rps = sample.yaw_rate_cmd;
  if (sample.id == 0) return r;  // the ROSV's diagnostics are not estimates.csv's
  const shoal_msg_Diagnostics& d = sample.diag;
  r.p_W_V_est = to_vector3(d.p_W_V_est);
  r.p_W_V_age_s = d.p_W_V_age;
  r.G_d_est = to_vector3(d.G_d_est);
  r.G_d_age_s = d.G_d_age;
  for (const shoal_msg_PeerEstimate& peer : dds::sequence_view(d.peers)) r.peer_age_max_s = std::max(r.peer_age_max_s, peer.age);
  r.obstacle_seen = d.obstacle_seen;
  if (d.obstacle_seen) r.d_obs_W = to_vector3(d.d_obs_W);
  r.f_swarm_W = to_vector3(d.f_swarm_W);
  r.f_obstacle_W = to_vector3(d.f_obstacle_W);
  r.f_total_W = to_vector3(d.f_total_W);
  r.thrust_scale = d.thrust_scale;
  r.thrust_saturated = d.thrust_saturated;
  r.frames_rejected = d.frames_rejected;
  return r;
}

std::uint32_t run_physics_process(const Scenario& scenario, const PhysicsProcessOptions& options) {
  if (scenario.run.mode == RunMode::kRealtime) {
    // TODO(issue 3, Process): pace to the wall clock and wait for nobody.
    throw std::invalid_argument("shoal-physics: run.mode realtime is not implemented yet (lockstep only)");
  }
  const auto vehicles = static_cast<std::uint32_t>(scenario.vehicles.count);
  PhysicsCore core(scenario, options.run_dir);

  dds::Participant participant(options.domain_id);
  dds::Topic<shoal_msg_Tick> tick_topic(participant);
  dds::Topic<shoal_msg_SensorFrame> sensor_topic(participant);
  dds::Topic<shoal_msg_RosvSensors> rosv_topic(participant);
  dds::Topic<shoal_msg_GroundTruth> truth_topic(participant);
  dds::Topic<shoal_msg_AgentOutput> output_topic(participant);
  dds::Topic<shoal_msg_FaultEvent> event_topic(participant);
  const dds::Qos qos = dds::Qos::lockstep();
  dds::Writer<shoal_msg_Tick> tick_writer(participant, tick_topic, qos);
  dds::Writer<shoal_msg_SensorFrame> sensor_writer(participant, sensor_topic, qos);
  dds::Writer<shoal_msg_RosvSensors> rosv_writer(participant, rosv_topic, qos);
  dds::Writer<shoal_msg_GroundTruth> truth_writer(participant, truth_topic, qos);
  dds::Reader<shoal_msg_AgentOutput> outputs(participant, output_topic, qos);
  dds::Reader<shoal_msg_FaultEvent> events(participant, event_topic, qos);
  lockstep::ExitMonitor exits(participant);
  lockstep::Barrier<shoal_msg_AgentOutput> barrier(participant, outputs, &exits, {"AgentOutput", options.watchdog});

  // Step 0: Tick goes to every agent and the channel; SensorFrame to the vehicles; RosvSensors
  // to the ROSV; GroundTruth to the channel; AgentOutput comes from every agent; FaultEvent
  // from the channel.
  lockstep::StartGate gate(participant, options.name, ProducerId{0}, "physics");
  gate.expect(tick_writer, vehicles + 2);
  gate.expect(sensor_writer, vehicles);
  gate.expect(rosv_writer, 1);
  gate.expect(truth_writer, 1);
  gate.expect(outputs, vehicles + 1);
  gate.expect(events, 1);
  gate.announce_ready(options.watchdog);
  std::vector<std::string> names{options.name};
  const std::vector<std::string> peers = options.peers.empty() ? default_peer_names(scenario) : options.peers;
  names.insert(names.end(), peers.begin(), peers.end());
  gate.wait_for(names, options.watchdog);
  spdlog::info("start gate passed: {} vehicles, ROSV and channel; {} ticks of {} s, substep {} s", vehicles,
               core.last_tick() + 1, scenario.run.tick_s, scenario.run.substep_s);

  const auto started = std::chrono::steady_clock::now();
  lockstep::LiveSet live = core.all_producers();
  std::vector<double> obstacle_storage;
  std::vector<shoal_msg_BodyState> bodies;
  std::vector<AgentReport> reports;
  std::int64_t reported_second = -1;
  for (TickIndex k = 0;; ++k) {
    const TickSnapshot& snapshot = core.begin_tick(k, live);
    const double t_s = snapshot.t_s;

    shoal_msg_Tick tick{};
    tick.k = static_cast<std::uint32_t>(k);
    tick.t = t_s;
    tick.last = snapshot.last;
    dds::point_sequence(tick.live, std::span<const std::uint16_t>(live.ids()));
    tick_writer.write(tick);
    for (std::size_t i = 0; i < snapshot.vehicles.size(); ++i) {
      sensor_writer.write(to_sample(static_cast<ProducerId>(i + 1), k, t_s, snapshot.vehicles[i], obstacle_storage));
    }
    rosv_writer.write(to_sample(k, t_s, snapshot.usbl_target, snapshot.rosv));
    bodies.clear();
    for (const BodyTruth& body : snapshot.bodies) {
      shoal_msg_BodyState b{};
      b.kind = to_idl(body.kind);
      b.id = body.id;
      set_vector3(b.p_W, body.p_W);
      b.q_W[0] = body.q_W.w();
      b.q_W[1] = body.q_W.x();
      b.q_W[2] = body.q_W.y();
      b.q_W[3] = body.q_W.z();
      set_vector3(b.v_W, body.v_W);
      set_vector3(b.w_W, body.w_W);
      bodies.push_back(b);
    }
    shoal_msg_GroundTruth truth{};
    truth.k = static_cast<std::uint32_t>(k);
    truth.t = t_s;
    dds::point_sequence(truth.bodies, std::span<shoal_msg_BodyState>(bodies));
    truth_writer.write(truth);

    auto result = barrier.wait(k, live);
    reports.clear();
    for (const auto& sample : result.samples) reports.push_back(to_report(*sample));
    for (ProducerId dead : result.exited) {
      live.erase(dead);
      core.note_exit_reason(dead, exits.describe(dead) + " exited at tick " + std::to_string(k));
      spdlog::warn("tick {}: {} left; live set from tick {} is {}", k, exits.describe(dead), k + 1, live.to_string());
    }
    for (const auto& event : events.take()) {
      core.record_channel_fault(event->k, event->t, fault_kind_name(event->kind), event->fault_id, event->active,
                                event->description);
    }
    const auto second = static_cast<std::int64_t>(std::floor(t_s));
    if ((second != reported_second || snapshot.last) && !options.run_dir.empty()) {
      reported_second = second;
      RunProgress progress;
      progress.k = k;
      progress.t_s = t_s;
      progress.last_k = core.last_tick();
      progress.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
      progress.real_time_factor = progress.wall_s > 0 ? t_s / progress.wall_s : 0.0;
      progress.min_clearance_m = core.min_object_clearance_m();
      write_progress(options.run_dir, progress);
    }
    const bool last = snapshot.last;
    core.finish_tick(k, reports);
    if (last) {
      core.flush();
      spdlog::info("{}: last tick {} done; {} duplicate and {} stale AgentOutput samples refused", options.name, k,
                   barrier.duplicates(), barrier.stale());
      return static_cast<std::uint32_t>(k + 1);
    }
  }
}

}  // namespace shoal::physics
