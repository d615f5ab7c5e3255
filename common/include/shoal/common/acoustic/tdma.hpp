#pragma once
// The scenario's TDMA schedule (comms.schedule, validated at load) as the agents use it: whose
// slot it is at a time, and whether a transmission may start now. The channel does not
// enforce the schedule — a node that sends outside its slot simply risks collisions.
//
// Time t is taken modulo the cycle (slots repeat every comms.schedule.cycle_s from t = 0).
// Comparisons allow 1e-9 s, so a slot that starts on a tick contains that tick.
#include <optional>
#include <string_view>

#include "shoal/common/scenario.hpp"

namespace shoal::comms {

// The slot of `node` that contains time t_s, or nullopt when t_s is in no slot of node's.
std::optional<TdmaSlot> slot_of(const TdmaSchedule& schedule, std::string_view node, double t_s);

// [s] start of the slot of `node` that contains t_s, in absolute time (nullopt as slot_of).
std::optional<double> slot_start_s(const TdmaSchedule& schedule, std::string_view node, double t_s);

// Whether `node` may start a transmission of air_time_s at t_tx_s: t_tx_s lies in one of its
// slots, and the transmission plus the slot's allowance for propagation
// (schedule.max_range_m / sound speed) and the guard ends within that slot, so every node
// within max_range_m has heard it before the next slot begins.
bool may_transmit(const CommsConfig& comms, std::string_view node, double t_tx_s,
                  double air_time_s);

// [s] the earliest time >= t_s at which may_transmit(comms, node, ·, air_time_s) holds
// (t_s itself, a later time in the current slot's cycle, or the start of a later slot);
// nullopt when no slot of node's is long enough for air_time_s.
std::optional<double> next_transmit_time_s(const CommsConfig& comms, std::string_view node,
                                           double t_s, double air_time_s);

}  // namespace shoal::comms
