#pragma once
// Realtime mode over DDS (DESIGN.md, "Modes"): the wall clock of Tick, the lateness log, and the
// follower loop of a process that acts on each sample as it comes.
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "shoal/common/dds.hpp"
#include "shoal/common/lockstep_dds/barrier.hpp"

namespace shoal::lockstep {

// ---- realtime (DESIGN.md, "Modes") ---------------------------------------------------------
// Physics paces to the wall clock and waits for nobody; Tick carries the wall epoch
// (CLOCK_REALTIME of t = 0), so every process on the host turns t_sim into wall time exactly.

// [ns] CLOCK_REALTIME now, the clock of Tick.wall_epoch_ns.
std::int64_t wall_now_ns();
// [ns] the wall time of simulated time t_s for a run whose t = 0 is at epoch_ns.
std::int64_t wall_time_ns(std::int64_t epoch_ns, double t_s);
// Sleeps until CLOCK_REALTIME reaches wall_ns: an absolute deadline, so a loop of deadlines
// does not drift. Returns at once for a deadline in the past.
void sleep_until_wall_ns(std::int64_t wall_ns);

// How late realtime events were (wall time of the event − its due wall time), in ms.
struct LatenessSummary {
  std::size_t count = 0;
  double mean_ms = 0.0;
  double p50_ms = 0.0;
  double p99_ms = 0.0;  // nearest rank
  double max_ms = 0.0;
};

// Collects the lateness of one kind of event over a run.
class LatenessLog {
 public:
  void add(std::int64_t lateness_ns) { lateness_ns_.push_back(lateness_ns); }
  std::size_t size() const { return lateness_ns_.size(); }
  LatenessSummary summary() const;

 private:
  std::vector<std::int64_t> lateness_ns_;
};

// "mean 0.08 ms, p50 0.06 ms, p99 0.41 ms, max 1.20 ms over 1001"
std::string to_string(const LatenessSummary& summary);
// Writes {"what", "count", "mean_ms", "p50_ms", "p99_ms", "max_ms"} plus `extra` to file
// (atomically, so a reader never sees half of it).
void write_lateness_json(const std::filesystem::path& file, const std::string& what, const LatenessSummary& summary,
                         const std::map<std::string, double>& extra = {});

// Realtime: every sample of `producer` that has arrived, in arrival order, without waiting
// (possibly none); samples of other producers are dropped.
template <class T>
std::vector<dds::Owned<T>> take_of(const dds::Reader<T>& reader, ProducerId producer) {
  std::vector<dds::Owned<T>> out;
  for (auto& sample : reader.take()) {
    if (producer_of(*sample) == producer) out.push_back(std::move(sample));
  }
  return out;
}

// An agent's side of realtime: hands out the newest tick whose Tick and sensor sample (of
// sensor_producer) are both in, never one older than the last handed out. Ticks that were
// overtaken before the agent got to them are skipped and counted; nothing blocks on the
// channel.
template <class Sensor>
class RealtimeFollower {
 public:
  struct Step {
    TickIndex k = 0;
    bool last = false;
    dds::Owned<Sensor> sensors;
    std::int64_t wall_epoch_ns = 0;
    TickIndex skipped = 0;  // ticks passed over just before this one
  };

  RealtimeFollower(const dds::Participant& participant, const dds::Reader<shoal_msg_Tick>& ticks,
                   const dds::Reader<Sensor>& sensors, ProducerId sensor_producer, std::chrono::nanoseconds watchdog)
      : ticks_(ticks), sensors_(sensors), producer_(sensor_producer), watchdog_(watchdog), waitset_(participant) {
    waitset_.attach(ticks_.condition(), 1);
    waitset_.attach(sensors_.condition(), 2);
  }

  // Blocks until a newer tick is complete. @throws WatchdogExpired after `watchdog` without one.
  Step next() {
    const auto started = std::chrono::steady_clock::now();
    for (;;) {
      for (auto& tick : ticks_.take()) {
        if (is_new(tick->k)) ticks_seen_[tick->k] = {tick->last, tick->wall_epoch_ns};
      }
      for (auto& sample : sensors_.take()) {
        if (producer_of(*sample) == producer_ && is_new(tick_of(*sample))) {
          pending_sensors_.insert_or_assign(tick_of(*sample), std::move(sample));
        }
      }
      for (auto it = pending_sensors_.rbegin(); it != pending_sensors_.rend(); ++it) {
        const auto tick = ticks_seen_.find(it->first);
        if (tick == ticks_seen_.end()) continue;
        Step step;
        step.k = it->first;
        step.last = tick->second.first;
        step.wall_epoch_ns = tick->second.second;
        step.sensors = std::move(it->second);
        step.skipped = last_k_ ? step.k - *last_k_ - 1 : step.k;
        skipped_ += step.skipped;
        last_k_ = step.k;
        ticks_seen_.erase(ticks_seen_.begin(), ticks_seen_.upper_bound(step.k));
        pending_sensors_.erase(pending_sensors_.begin(), pending_sensors_.upper_bound(step.k));
        return step;
      }
      const auto waited = std::chrono::steady_clock::now() - started;
      if (waited >= watchdog_) {
        throw WatchdogExpired("realtime: no new Tick with its " + std::string(dds::TopicTraits<Sensor>::name) +
                              " for " + std::to_string(std::chrono::duration_cast<std::chrono::seconds>(waited).count()) +
                              " s");
      }
      waitset_.wait(std::min<std::chrono::nanoseconds>(std::chrono::milliseconds(500), watchdog_ - waited));
    }
  }

  // Ticks skipped so far.
  std::uint64_t skipped() const { return skipped_; }

 private:
  bool is_new(TickIndex k) const { return !last_k_ || k > *last_k_; }

  const dds::Reader<shoal_msg_Tick>& ticks_;
  const dds::Reader<Sensor>& sensors_;
  ProducerId producer_;
  std::chrono::nanoseconds watchdog_;
  dds::WaitSet waitset_;
  std::map<TickIndex, std::pair<bool, std::int64_t>> ticks_seen_;  // k → (last, wall epoch)
  std::map<TickIndex, dds::Owned<Sensor>> pending_sensors_;
  std::optional<TickIndex> last_k_;
  std::uint64_t skipped_ = 0;
};

}  // namespace shoal::lockstep
