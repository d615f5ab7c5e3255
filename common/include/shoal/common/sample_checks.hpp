#pragma once
// What a lockstep sample must be before a core may act on it (issue 15, docs/reliability.md):
// every value a core reads finite, every sequence no longer than the IDL bound. Each check
// returns why a sample fails, or nothing. Only the types generated from idl/shoal.idl; no DDS
// entity is touched. The sensor models may mark a measurement missing only through its *_fresh
// flag, never by NaN, so a non-finite value is always a fault.
#include <cstddef>
#include <cstring>
#include <optional>
#include <string>

#include "shoal.h"

namespace shoal {

// Whether an IDL string<N> (a char array) ends within its bound; one from a writer that bypasses
// the generated code may not.
template <std::size_t N>
bool is_terminated(const char (&field)[N]) {
  return std::memchr(field, '\0', N) != nullptr;
}

// Why this sample must not be acted on ("thrust[3] is nan"), or nothing.
std::optional<std::string> sample_fault(const shoal_msg_AgentOutput& sample);
std::optional<std::string> sample_fault(const shoal_msg_ModemTransmission& sample);
std::optional<std::string> sample_fault(const shoal_msg_SensorFrame& sample);
std::optional<std::string> sample_fault(const shoal_msg_RosvSensors& sample);
std::optional<std::string> sample_fault(const shoal_msg_ModemDeliveries& sample);
std::optional<std::string> sample_fault(const shoal_msg_GroundTruth& sample);
std::optional<std::string> sample_fault(const shoal_msg_Tick& sample);
std::optional<std::string> sample_fault(const shoal_msg_ProcessExit& sample);
std::optional<std::string> sample_fault(const shoal_msg_FaultEvent& sample);

}  // namespace shoal
