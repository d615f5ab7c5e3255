#include "shoal/common/acoustic/tdma.hpp"

#include <algorithm>
#include <cmath>

namespace shoal::comms {
namespace {

constexpr double kTolerance_s = 1e-9;

// The cycle that contains t and t's phase in it.
struct CyclePosition {
  double cycle_start_s = 0.0;
  double phase_s = 0.0;
};

CyclePosition position_in_cycle(const TdmaSchedule& schedule, double t_s) {
  const double n = std::floor((t_s + kTolerance_s) / schedule.cycle_s);
  const double cycle_start_s = n * schedule.cycle_s;
  return {cycle_start_s, std::max(0.0, t_s - cycle_start_s)};
}

const TdmaSlot* find_slot(const TdmaSchedule& schedule, std::string_view node, double phase_s) {
  for (const TdmaSlot& slot : schedule.slots) {
    if (slot.node == node && phase_s >= slot.start_s - kTolerance_s &&
        phase_s < slot.start_s + slot.length_s - kTolerance_s) {
      return &slot;
    }
  }
  return nullptr;
}

// [s] what a transmission needs of its slot beyond its start.
double needed_s(const CommsConfig& comms, double air_time_s) {
  return air_time_s + comms.schedule.max_range_m / comms.sound_speed_mps + comms.schedule.guard_s;
}

}  // namespace

std::optional<TdmaSlot> slot_of(const TdmaSchedule& schedule, std::string_view node, double t_s) {
  if (!(schedule.cycle_s > 0.0)) return std::nullopt;
  const TdmaSlot* slot = find_slot(schedule, node, position_in_cycle(schedule, t_s).phase_s);
  if (slot == nullptr) return std::nullopt;
  return *slot;
}

std::optional<double> slot_start_s(const TdmaSchedule& schedule, std::string_view node,
                                   double t_s) {
  if (!(schedule.cycle_s > 0.0)) return std::nullopt;
  const CyclePosition at = position_in_cycle(schedule, t_s);
  const TdmaSlot* slot = find_slot(schedule, node, at.phase_s);
  if (slot == nullptr) return std::nullopt;
  return at.cycle_start_s + slot->start_s;
}

bool may_transmit(const CommsConfig& comms, std::string_view node, double t_tx_s,
                  double air_time_s) {
  const TdmaSchedule& schedule = comms.schedule;
  if (!(schedule.cycle_s > 0.0)) return false;
  const CyclePosition at = position_in_cycle(schedule, t_tx_s);
  const TdmaSlot* slot = find_slot(schedule, node, at.phase_s);
  return slot != nullptr &&
         at.phase_s + needed_s(comms, air_time_s) <= slot->start_s + slot->length_s + kTolerance_s;
}

std::optional<double> next_transmit_time_s(const CommsConfig& comms, std::string_view node,
                                           double t_s, double air_time_s) {
  const TdmaSchedule& schedule = comms.schedule;
  if (!(schedule.cycle_s > 0.0)) return std::nullopt;
  if (may_transmit(comms, node, t_s, air_time_s)) return t_s;
  // Otherwise the next start of a slot of node's that is long enough, this cycle or the next.
  const CyclePosition at = position_in_cycle(schedule, t_s);
  std::optional<double> best;
  for (const TdmaSlot& slot : schedule.slots) {
    if (slot.node != node || needed_s(comms, air_time_s) > slot.length_s + kTolerance_s) continue;
    double start_s = at.cycle_start_s + slot.start_s;
    if (start_s < t_s - kTolerance_s) start_s += schedule.cycle_s;
    if (!best || start_s < *best) best = start_s;
  }
  return best;
}

}  // namespace shoal::comms
