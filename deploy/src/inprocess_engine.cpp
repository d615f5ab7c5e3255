#include "shoal/deploy/inprocess_engine.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <memory>
#include <vector>

#include "shoal/common/runner.hpp"
#include "shoal/comms/recorded_channel.hpp"
#include "shoal/deploy/inprocess_transport.hpp"
#include "shoal/physics_server/physics_step.hpp"

namespace shoal::deploy {

InprocessResult run_inprocess(const Scenario& scenario, const InprocessOptions& options) {
  // The wall clock of progress.json and the result starts before the cores are built.
  physics::ProgressReporter progress(options.run_dir, options.on_progress);
  physics::PhysicsCore physics(scenario, options.run_dir);
  physics::PhysicsStep physics_step(physics, progress);
  comms::RecordedChannel channel(scenario, options.run_dir);
  rosv::RosvAgent rosv_agent(scenario);
  rosv::RosvStep rosv_step(rosv_agent, scenario.run.tick_s);
  std::vector<vehicle::VehicleAgent> vehicles;
  std::vector<vehicle::VehicleStep> vehicle_steps;
  vehicles.reserve(static_cast<std::size_t>(scenario.vehicles.count));
  vehicle_steps.reserve(vehicles.capacity());
  for (int i = 0; i < scenario.vehicles.count; ++i) {
    vehicle_steps.emplace_back(vehicles.emplace_back(scenario, i, options.agent));
  }

  // Every core on its in-process port, each behind the same runner as in its process.
  InprocessBus bus(static_cast<std::size_t>(scenario.vehicles.count + 1));
  InprocessBus::PhysicsPort physics_port(bus, physics.all_producers(), physics_step.last_step());
  InprocessBus::ChannelPort channel_port(bus);
  InprocessBus::RosvPort rosv_port(bus);
  std::vector<std::unique_ptr<InprocessBus::VehiclePort>> vehicle_ports;
  lockstep::Runner<physics::PhysicsStep> physics_runner("physics", physics_step, physics_port);
  lockstep::Runner<comms::RecordedChannel> channel_runner("comms", channel, channel_port);
  lockstep::Runner<rosv::RosvStep> rosv_runner(std::string(kRosvNode), rosv_step, rosv_port);
  std::vector<std::unique_ptr<lockstep::Runner<vehicle::VehicleStep>>> vehicle_runners;
  std::vector<lockstep::Steppable*> runners{&physics_runner, &channel_runner, &rosv_runner};
  for (int i = 0; i < scenario.vehicles.count; ++i) {
    auto& port = *vehicle_ports.emplace_back(std::make_unique<InprocessBus::VehiclePort>(bus, i));
    runners.push_back(vehicle_runners
                          .emplace_back(std::make_unique<lockstep::Runner<vehicle::VehicleStep>>(
                              vehicle_node(i), vehicle_steps[static_cast<std::size_t>(i)], port))
                          .get());
  }
  lockstep::run_in_turn(runners);
  channel.flush();

  InprocessResult result;
  result.ticks = physics.last_tick() + 1;
  result.simulated_s = static_cast<double>(physics.last_tick()) * scenario.run.tick_s;
  result.wall_s = progress.wall_s();
  result.min_object_clearance_m = physics.min_object_clearance_m();
  result.contact_rows = physics.contact_rows();
  spdlog::info("inprocess: {} ticks, {:.1f} s simulated in {:.1f} s wall ({:.1f}x real time)", result.ticks,
               result.simulated_s, result.wall_s, result.simulated_s / std::max(result.wall_s, 1e-9));
  return result;
}

}  // namespace shoal::deploy
