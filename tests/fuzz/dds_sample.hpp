#pragma once
// The lockstep sample types the DDS sample checks cover (sample_checks.hpp), each with the
// topic descriptor idlc generated for it: the fuzz target and the seed writer share the list,
// so the first byte of a dds_sample input names the same type in both.
#include <array>
#include <cstdint>

#include "shoal.h"

namespace shoal::fuzz {

struct SampleType {
  const char* name;
  const dds_topic_descriptor_t* descriptor;
};

inline constexpr std::array<SampleType, 9> kSampleTypes{{
    {"AgentOutput", &shoal_msg_AgentOutput_desc},
    {"ModemTransmission", &shoal_msg_ModemTransmission_desc},
    {"SensorFrame", &shoal_msg_SensorFrame_desc},
    {"RosvSensors", &shoal_msg_RosvSensors_desc},
    {"ModemDeliveries", &shoal_msg_ModemDeliveries_desc},
    {"GroundTruth", &shoal_msg_GroundTruth_desc},
    {"Tick", &shoal_msg_Tick_desc},
    {"ProcessExit", &shoal_msg_ProcessExit_desc},
    {"FaultEvent", &shoal_msg_FaultEvent_desc},
}};

// Serialized data in a dds_sample input: XCDR1 in the machine's byte order, without the
// 4-byte encapsulation header, as Cyclone hands it to the deserializer.
inline constexpr std::uint32_t kXcdrVersion = 1;  // CDR_ENC_VERSION_1 (ddsi/q_protocol.h)

}  // namespace shoal::fuzz
