// The cost of "only the real producer is heard" (lockstep_dds/admission.hpp, issue 15): what the
// WriterGuard adds to every lockstep sample a reader takes, over real Cyclone DDS on loopback.
//   BM_SampleFault      sample_fault alone on a full AgentOutput (8 thrusts, 7 joint
//                       velocities, one 32-byte frame, 4 peer estimates)
//   BM_GuardAdmit       WriterGuard::admit on the same sample from its bound writer: roster
//                       lookup, the writer's participant (cached), sample_fault
//   BM_WriteTake        one write and take of that sample on one participant, unguarded and
//                       guarded (the guard then runs inside take), for scale
// Compare the per-sample figure with the lockstep tick of docs/performance.md: a tick of the
// paper scenario takes ~20 guarded samples (5 AgentOutputs at physics, sensors and deliveries
// at 5 agents, GroundTruth and ModemTransmissions at the channel).
#include <benchmark/benchmark.h>

#include <chrono>
#include <span>
#include <thread>
#include <vector>

#include "shoal/common/domain_allocator.hpp"
#include "shoal/common/lockstep_dds.hpp"
#include "shoal/common/sample_checks.hpp"

namespace shoal::lockstep {
namespace {

using namespace std::chrono_literals;

struct Swarm {
  DomainLease domain = allocate_domain();
  dds::Participant participant{domain.id(), "bench"};
  dds::Topic<shoal_msg_AgentOutput> topic{participant};
  dds::Writer<shoal_msg_AgentOutput> writer{participant, topic, dds::Qos::lockstep_writer()};
  dds::Reader<shoal_msg_AgentOutput> reader{participant, topic, dds::Qos::lockstep()};
  StartGate gate{participant, "v0", 1, "vehicle"};
  Roster roster{participant};
  DropLedger ledger;
  std::vector<double> thrust = std::vector<double>(8, 10.0);
  std::vector<double> joints = std::vector<double>(shoal_msg_ARM_JOINTS, 0.01);
  std::vector<std::uint8_t> payload = std::vector<std::uint8_t>(32, 0x5a);
  shoal_msg_ModemFrame frame{};
  std::vector<shoal_msg_PeerEstimate> peers = std::vector<shoal_msg_PeerEstimate>(4);
  shoal_msg_AgentOutput sample{};

  Swarm() {
    gate.announce_ready(5s);
    roster.wait_for_processes({"v0"}, 5s);
    for (int i = 0; i < 2000 && reader.matched() < 1; ++i) std::this_thread::sleep_for(1ms);
    sample.id = 1;
    dds::point_sequence(sample.thrust, std::span<const double>(thrust));
    dds::point_sequence(sample.joint_velocity, std::span<const double>(joints));
    dds::point_sequence(frame.payload, std::span<const std::uint8_t>(payload));
    dds::point_sequence(sample.frames, std::span<const shoal_msg_ModemFrame>(&frame, 1));
    dds::point_sequence(sample.diag.peers, std::span<const shoal_msg_PeerEstimate>(peers));
    sample.diag.thrust_scale = 1.0;
  }

  // The instance handle of the writer, as the reader sees it.
  dds_instance_handle_t writer_handle() {
    writer.write(sample);
    for (int i = 0; i < 2000; ++i) {
      std::vector<dds_instance_handle_t> writers;
      if (!reader.take(&writers).empty()) return writers.front();
      std::this_thread::sleep_for(1ms);
    }
    return 0;
  }
};

void BM_SampleFault(benchmark::State& state) {
  Swarm swarm;
  for (auto _ : state) benchmark::DoNotOptimize(sample_fault(swarm.sample));
}
BENCHMARK(BM_SampleFault);

void BM_GuardAdmit(benchmark::State& state) {
  Swarm swarm;
  const dds_instance_handle_t handle = swarm.writer_handle();
  WriterGuard<shoal_msg_AgentOutput> guard(swarm.reader, swarm.roster, swarm.ledger);
  if (handle == 0 || !guard.admit(swarm.sample, handle)) {
    state.SkipWithError("the bound writer's sample was not admitted");
    return;
  }
  for (auto _ : state) benchmark::DoNotOptimize(guard.admit(swarm.sample, handle));
}
BENCHMARK(BM_GuardAdmit);

void BM_WriteTake(benchmark::State& state) {
  Swarm swarm;
  if (state.range(0) != 0) guard(swarm.reader, swarm.roster, swarm.ledger);
  std::uint32_t k = 0;
  for (auto _ : state) {
    swarm.sample.k = k++;
    swarm.writer.write(swarm.sample);
    std::size_t taken = 0;
    while (taken == 0) taken = swarm.reader.take().size();
    benchmark::DoNotOptimize(taken);
  }
  state.SetLabel(state.range(0) != 0 ? "guarded" : "unguarded");
  if (swarm.ledger.total() != 0) state.SkipWithError("the guard dropped the bound writer's samples");
}
BENCHMARK(BM_WriteTake)->Arg(0)->Arg(1);

}  // namespace
}  // namespace shoal::lockstep

BENCHMARK_MAIN();
