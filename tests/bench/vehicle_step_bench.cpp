// Controller step cost of one vehicle agent per tick: estimation + potentials + allocation +
// arm IK (issue 4; target under 20 µs per vehicle per tick on one core). The default scenario
// (4 vehicles), fresh sensors every tick, a peer's VehicleState every 10th tick.
#include <benchmark/benchmark.h>

#include "shoal/vehicle/vehicle_agent.hpp"

namespace {

using namespace shoal;

void BM_VehicleStep(benchmark::State& state) {
  const Scenario scenario = load_scenario_from_string("name: bench\n", "bench");
  vehicle::VehicleAgent agent(scenario, 0);
  vehicle::VehicleInputs in;
  in.sensors.imu_fresh = in.sensors.dvl_fresh = in.sensors.joints_fresh = in.sensors.obstacle_fresh = true;
  in.sensors.rpy_W_V = Eigen::Vector3d(0.01, -0.02, initial_heading_rad(scenario.track));
  in.sensors.v_V = Eigen::Vector3d(0.15, 0.0, 0.0);
  in.sensors.q << 0.3, 0.8, -0.2, -1.2, 0.4, 0.9, 0.1;
  in.sensors.p_V_obs = {Eigen::Vector3d(8.0, 2.0, 0.5)};
  VehicleState peer;
  peer.sender_id = 2;
  peer.p_obj_V = Eigen::Vector3d(1.0, 1.5, -0.9);
  comms::Delivery delivery;
  delivery.frame.src = 2;
  lockstep::TickIndex k = 0;
  for (auto _ : state) {
    in.deliveries.clear();
    if (k % 10 == 9) {
      peer.t_s = k * scenario.run.tick_s;
      delivery.frame.payload = encode(peer, CodecConfig{});
      in.deliveries.push_back(delivery);
    }
    benchmark::DoNotOptimize(agent.step(k++, in));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_VehicleStep)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
