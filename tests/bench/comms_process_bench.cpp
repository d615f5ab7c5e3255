// shoal-comms over DDS on loopback, driven as hard as lockstep allows (issue 5, "Benchmark":
// target >= 10,000 frames/s through the process). Like tests/integration/comms_process_test.cpp
// this program plays physics (GroundTruth, with Tick's last and the agents that transmitted) and the five agents (one ModemTransmission writer
// and one ModemDeliveries reader each) on one participant, against the real process on a
// domain of its own. Every agent puts MAX_FRAMES_PER_OUTPUT broadcast frames (of the codec's
// sizes) in every ModemTransmission, and GroundTruth{k+1} is written only once every agent's barrier has
// its ModemDeliveries{k}. Prints its figures; asserts nothing about speed, only that `ideal`
// delivered every frame to the four other nodes (docs/performance.md says how it was run).
//   comms_process_bench [--ticks N] [--warmup W] [--profile P]...
#include <CLI/CLI.hpp>
#include <spdlog/fmt/fmt.h>
#include <spdlog/spdlog.h>
#include <sys/resource.h>
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <sstream>
#include <string>
#include <vector>

#include "shoal/common/acoustic_codec.hpp"
#include "shoal/common/domain_allocator.hpp"
#include "shoal/common/lockstep_dds.hpp"
#include "stand_in_roster.hpp"
#include "test_support.hpp"

namespace shoal {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr int kVehicles = 4;
constexpr int kNodes = kVehicles + 1;  // ROSV 0, vehicles 1..4
constexpr int kFramesPerOutput = shoal_msg_MAX_FRAMES_PER_OUTPUT;
constexpr int kReceiversPerFrame = kNodes - 1;  // frames are broadcasts
constexpr double kTickS = 0.02;
constexpr auto kWatchdog = 30s;

// The scenario of one run: `ideal` has no air time, so its transmit queue never holds a frame
// past t_k; the queue is raised anyway so that only the process, not the channel model,
// limits the rate. Other profiles keep every default, as a real run would.
std::string scenario_yaml(const std::string& profile) {
  std::string comms = "profile: " + profile;
  if (profile == "ideal") comms += ", tx_queue_messages: 1000";
  return "comms: {" + comms + "}\nrun: {tick_s: " + std::to_string(kTickS) + "}\n";
}

// [s] CPU time (user + system) of RUSAGE_SELF or RUSAGE_CHILDREN (the reaped ones).
double cpu_s(int who) {
  rusage usage{};
  getrusage(who, &usage);
  const auto seconds = [](const timeval& t) { return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec); };
  return seconds(usage.ru_utime) + seconds(usage.ru_stime);
}

// Nearest rank; @pre sorted is sorted and not empty.
double percentile(const std::vector<double>& sorted, double q) {
  const auto rank = static_cast<std::size_t>(q * static_cast<double>(sorted.size()));
  return sorted[std::min(rank, sorted.size() - 1)];
}

struct Figures {
  std::string profile;
  uint32_t ticks = 0;                 // measured, after the warm-up
  double wall_s = 0.0;                // [s] over the measured ticks
  uint64_t frames = 0;                // taken in by shoal-comms in them (ModemTransmission{k−1} at tick k)
  uint64_t deliveries = 0;            // (frame, receiver) deliveries the agents got in them
  std::vector<double> round_trip_us;  // [µs] GroundTruth{k} written -> every ModemDeliveries{k} in; sorted
  double comms_cpu_s = 0.0;           // [s] the whole shoal-comms run, start gate included
  double bench_cpu_s = 0.0;           // [s] this process over the measured ticks
  uint64_t stale_dropped = 0;         // other receivers' ModemDeliveries the agents' barriers dropped late
  std::string channel_summary;        // shoal-comms' "channel done" log line
};

// Physics and the five agents on one participant, with the endpoints of the real swarm, and
// shoal-comms started against them; each agent waits for its own ModemDeliveries with the
// barrier the real agents use.
class SwarmStandIn {
 public:
  SwarmStandIn(const std::string& profile, uint32_t ticks)
      : ticks_(ticks),
        scenario_(dir_.write("scenario.yaml", scenario_yaml(profile))),
        participant_(domain_.id()),
        truth_topic_(participant_),
        output_topic_(participant_),
        deliveries_topic_(participant_),
        truth_writer_(participant_, truth_topic_, qos_) {
    for (int n = 0; n < kNodes; ++n) {
      agents_.push_back(std::make_unique<Agent>(participant_, output_topic_, deliveries_topic_, qos_, n));
      bodies_[n].kind = n == 0 ? shoal_msg_BODY_ROSV : shoal_msg_BODY_VEHICLE;
      bodies_[n].id = static_cast<uint16_t>(n);
      bodies_[n].p_W[0] = 10.0 * n;  // 10 m apart along north
      bodies_[n].p_W[2] = n == 0 ? 0.0 : 20.0;
      bodies_[n].q_W[0] = 1.0;
    }
  }

  // Starts shoal-comms and waits for its Ready and for our writers to see its readers.
  void start() {
    gates_ = test::stand_in_roster(participant_, "bench-physics", kNodes);
    lockstep::StartGate& gate = *gates_.front();
    fs::create_directories(run_dir_);
    const fs::path comms = test::binary_dir() / "bin" / "shoal-comms";
    child_ = std::make_unique<test::Child>(
        std::vector<std::string>{comms.string(), "--scenario", scenario_.string(), "--domain",
                                 std::to_string(domain_.id()), "--run-dir", run_dir_.string(), "--name", "comms"},
        log_path());
    gate.wait_for({"comms"}, 60s);
    const bool matched = test::eventually([&] {
      if (truth_writer_.matched() < 1) return false;
      return std::all_of(agents_.begin(), agents_.end(), [](const auto& a) { return a->output.matched() >= 1; });
    }, 30s);
    if (!matched) throw std::runtime_error("shoal-comms' readers never matched\n" + log());
  }

  // Tick k as physics and the agents play it in lockstep: GroundTruth, every agent's
  // ModemDeliveries{k}, then every agent's ModemTransmission{k}. Returns the deliveries the agents
  // got, each its own.
  uint64_t tick(uint32_t k) {
    shoal_msg_GroundTruth truth{};
    truth.k = k;
    truth.t = k * kTickS;
    truth.last = k + 1 == ticks_;
    dds::point_sequence(truth.live, std::span<const uint16_t>(kEveryone));
    // Every agent transmitted in tick k − 1.
    if (k > 0) dds::point_sequence(truth.transmitted, std::span<const uint16_t>(kEveryone));
    dds::point_sequence(truth.bodies, std::span<shoal_msg_BodyState>(bodies_));
    truth_writer_.write(truth);

    uint64_t delivered = 0;
    for (auto& agent : agents_) {
      delivered += agent->barrier.wait(k, agent->self).samples.front()->deliveries._length;
    }
    for (auto& agent : agents_) agent->write_output(k);
    return delivered;
  }

  // Frames in one tick's ModemTransmissions, all agents together.
  static uint64_t frames_per_tick() { return static_cast<uint64_t>(kNodes) * kFramesPerOutput; }

  // Waits for shoal-comms to exit 0 after the last tick; returns its "channel done" line.
  std::string finish() {
    const auto status = child_->wait(30s);
    if (!status) throw std::runtime_error("shoal-comms did not exit after the last tick\n" + log());
    if (!WIFEXITED(*status) || WEXITSTATUS(*status) != 0) throw std::runtime_error("shoal-comms failed\n" + log());
    std::istringstream lines(log());
    for (std::string line; std::getline(lines, line);) {
      if (const auto at = line.find("channel done"); at != std::string::npos) return line.substr(at);
    }
    return "(no \"channel done\" line in comms.log)";
  }

  uint64_t stale_dropped() const {
    uint64_t n = 0;
    for (const auto& agent : agents_) n += agent->barrier.stale();
    return n;
  }

 private:
  // One agent's endpoints and its modem's frames: the ROSV sends RosvBroadcast-sized frames,
  // the vehicles VehicleState-sized ones (acoustic_codec.hpp), content irrelevant here.
  struct Agent {
    Agent(const dds::Participant& p, const dds::Topic<shoal_msg_ModemTransmission>& outputs,
          const dds::Topic<shoal_msg_ModemDeliveries>& deliveries_topic, const dds::Qos& qos, int n)
        : id(static_cast<uint16_t>(n)),
          self{id},
          output(p, outputs, qos, lockstep::producer_partition(id)),
          deliveries(p, deliveries_topic, qos, lockstep::receiver_partition(id)),
          barrier(p, deliveries, nullptr, {"ModemDeliveries", kWatchdog}),
          payload(n == 0 ? kRosvBroadcastFrameBytes : kVehicleStateFrameBytes, static_cast<uint8_t>(n)) {}

    void write_output(uint32_t k) {
      for (int i = 0; i < kFramesPerOutput; ++i) {
        shoal_msg_ModemFrame& f = frames[static_cast<std::size_t>(i)];
        f.src = id;
        f.dst = shoal_msg_BROADCAST;
        f.seq = k * kFramesPerOutput + static_cast<uint32_t>(i);
        dds::point_sequence(f.payload, std::span<uint8_t>(payload));
      }
      shoal_msg_ModemTransmission out{};
      out.src = id;
      out.k = k;
      dds::point_sequence(out.frames, std::span<shoal_msg_ModemFrame>(frames));
      output.write(out);
    }

    const uint16_t id;
    const lockstep::LiveSet self;
    dds::Writer<shoal_msg_ModemTransmission> output;
    dds::Reader<shoal_msg_ModemDeliveries> deliveries;
    lockstep::Barrier<shoal_msg_ModemDeliveries> barrier;
    std::vector<uint8_t> payload;
    std::array<shoal_msg_ModemFrame, kFramesPerOutput> frames{};
  };

  fs::path log_path() const { return dir_.path() / "comms.log"; }
  std::string log() const { return test::read_file(log_path()); }

  static constexpr std::array<uint16_t, kNodes> kEveryone{0, 1, 2, 3, 4};
  const uint32_t ticks_;
  test::TempDir dir_;
  fs::path scenario_;
  fs::path run_dir_ = dir_.path() / "run";
  DomainLease domain_ = allocate_domain();
  dds::Qos qos_ = dds::Qos::lockstep();
  dds::Participant participant_;
  dds::Topic<shoal_msg_GroundTruth> truth_topic_;
  dds::Topic<shoal_msg_ModemTransmission> output_topic_;
  dds::Topic<shoal_msg_ModemDeliveries> deliveries_topic_;
  dds::Writer<shoal_msg_GroundTruth> truth_writer_;
  std::vector<std::unique_ptr<Agent>> agents_;  // by producer id; Barrier holds its reader by reference
  std::array<shoal_msg_BodyState, kNodes> bodies_{};
  std::unique_ptr<test::Child> child_;
  std::vector<std::unique_ptr<lockstep::StartGate>> gates_;
};

// One run of `ticks` ticks on `profile`; the first `warmup` ticks are not measured. Tick k's
// deliveries are the frames of ModemTransmission{k−1} (k >= 1; none at tick 0).
Figures run(const std::string& profile, uint32_t ticks, uint32_t warmup) {
  const double comms_cpu_before = cpu_s(RUSAGE_CHILDREN);
  SwarmStandIn swarm(profile, ticks);
  swarm.start();
  Figures f;
  f.profile = profile;
  f.round_trip_us.reserve(ticks);
  Clock::time_point start;
  double bench_cpu_before = 0.0;
  for (uint32_t k = 0; k < ticks; ++k) {
    if (k == warmup) {
      start = Clock::now();
      bench_cpu_before = cpu_s(RUSAGE_SELF);
    }
    const auto t0 = Clock::now();
    const uint64_t delivered = swarm.tick(k);
    if (k < warmup) continue;
    f.round_trip_us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
    f.deliveries += delivered;
    if (k > 0) f.frames += SwarmStandIn::frames_per_tick();
  }
  f.wall_s = std::chrono::duration<double>(Clock::now() - start).count();
  f.bench_cpu_s = cpu_s(RUSAGE_SELF) - bench_cpu_before;
  f.ticks = ticks - warmup;
  f.stale_dropped = swarm.stale_dropped();
  f.channel_summary = swarm.finish();
  f.comms_cpu_s = cpu_s(RUSAGE_CHILDREN) - comms_cpu_before;
  std::sort(f.round_trip_us.begin(), f.round_trip_us.end());
  return f;
}

void print(const Figures& f) {
  const double per_s = 1.0 / f.wall_s;
  fmt::print("shoal-comms, profile {}: {} ticks in {:.3f} s (after the warm-up)\n", f.profile, f.ticks, f.wall_s);
  fmt::print("  frames submitted      {:10.0f} /s  ({} frames, {} per tick)\n", f.frames * per_s, f.frames,
             SwarmStandIn::frames_per_tick());
  fmt::print("  receiver-deliveries   {:10.0f} /s  ({} deliveries)\n", f.deliveries * per_s, f.deliveries);
  fmt::print("  ticks                 {:10.0f} /s\n", f.ticks * per_s);
  fmt::print("  round trip per tick   p50 {:.1f} us  p99 {:.1f} us  max {:.1f} us\n", percentile(f.round_trip_us, 0.50),
             percentile(f.round_trip_us, 0.99), f.round_trip_us.back());
  fmt::print("  CPU                   shoal-comms {:.2f} s (whole run), this process {:.2f} s (measured ticks)\n",
             f.comms_cpu_s, f.bench_cpu_s);
  fmt::print("  late samples of other receivers dropped by the agents' barriers: {}\n", f.stale_dropped);
  fmt::print("  {}\n", f.channel_summary);
}

}  // namespace
}  // namespace shoal

int main(int argc, char** argv) {
  CLI::App app{"comms_process_bench: frames per second through shoal-comms over DDS on loopback"};
  uint32_t ticks = 2000;
  uint32_t warmup = 100;
  std::vector<std::string> profiles{"ideal", "whoi_psk_490"};
  app.add_option("--ticks", ticks, "ticks per run, the last with last = true")->check(CLI::Range(2u, 1000000u));
  app.add_option("--warmup", warmup, "leading ticks left out of the figures");
  app.add_option("--profile", profiles, "comms.profile of a run (repeatable)");
  CLI11_PARSE(app, argc, argv);
  if (warmup >= ticks) {
    fmt::print(stderr, "--warmup must be below --ticks\n");
    return 2;
  }
  // A barrier's note about a dropped late sample is info: keep it out of the figures.
  spdlog::set_level(spdlog::level::warn);
  // Run from the command line as from ctest: loopback only.
  setenv("CYCLONEDDS_URI", ("file://" + shoal::test::dds_config().string()).c_str(), 0);

  int status = 0;
  try {
    for (const std::string& profile : profiles) {
      const shoal::Figures f = shoal::run(profile, ticks, warmup);
      shoal::print(f);
      const uint64_t expected = f.frames * shoal::kReceiversPerFrame;
      if (profile == "ideal" && f.deliveries != expected) {
        fmt::print("  ERROR: ideal delivered {} of {} (frame, receiver) pairs\n", f.deliveries, expected);
        status = 1;
      }
    }
  } catch (const std::exception& e) {
    fmt::print(stderr, "comms_process_bench: {}\n", e.what());
    return 1;
  }
  return status;
}
