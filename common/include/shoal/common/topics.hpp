#pragma once
// The topics of DESIGN.md: each generated type with its topic name.
#include "shoal.h"

namespace shoal::dds {

template <class T>
struct TopicTraits;

#define SHOAL_TOPIC(Type, topic_name)                                                  \
  template <>                                                                          \
  struct TopicTraits<Type> {                                                           \
    static const dds_topic_descriptor_t* descriptor() { return &Type##_desc; }         \
    static constexpr const char* name = topic_name;                                    \
  }

SHOAL_TOPIC(shoal_msg_Ready, "shoal_Ready");
SHOAL_TOPIC(shoal_msg_Tick, "shoal_Tick");
SHOAL_TOPIC(shoal_msg_ProcessExit, "shoal_ProcessExit");
SHOAL_TOPIC(shoal_msg_SensorFrame, "shoal_SensorFrame");
SHOAL_TOPIC(shoal_msg_RosvSensors, "shoal_RosvSensors");
SHOAL_TOPIC(shoal_msg_AgentOutput, "shoal_AgentOutput");
SHOAL_TOPIC(shoal_msg_ModemDeliveries, "shoal_ModemDeliveries");
SHOAL_TOPIC(shoal_msg_ModemTransmission, "shoal_ModemTransmission");
SHOAL_TOPIC(shoal_msg_GroundTruth, "shoal_GroundTruth");
SHOAL_TOPIC(shoal_msg_FaultCommand, "shoal_FaultCommand");
SHOAL_TOPIC(shoal_msg_FaultEvent, "shoal_FaultEvent");

#undef SHOAL_TOPIC

// The one monitoring publication for outside readers (docs/topics.md): physics writes each
// tick's GroundTruth again under this name, in this partition, with Qos::monitor() — after
// the tick's swarm traffic, and never waited for.
inline constexpr const char* kMonitorTopic = "shoal_Monitor";
inline constexpr const char* kMonitorPartition = "monitor";

}  // namespace shoal::dds
