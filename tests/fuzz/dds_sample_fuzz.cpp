// Fuzz target: the DDS sample checks (issue 15, "Fuzzing"), fed the way a rogue writer feeds
// them. Input: one byte naming the sample type (dds_sample.hpp, modulo the list), then the
// serialized sample. The bytes go through Cyclone's own receive path — dds_stream_normalize_data
// refuses what a reader would refuse, dds_stream_read builds the sample — and then through
// shoal::sample_fault, the check every lockstep reader applies before a core sees the sample.
// Beyond no crash and no sanitizer report:
//   - a fault message is one short line (it goes to the log and to faults.csv);
//   - an AgentOutput the checks pass is one physics can apply: at most MAX_THRUSTERS thrusts
//     and ARM_JOINTS joint velocities, every one finite (three NaN thrusts once crashed physics).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <string>
#include <vector>

#include <dds/ddsi/ddsi_cdrstream.h>

#include "dds_sample.hpp"
#include "fuzz_check.hpp"
#include "shoal/common/sample_checks.hpp"

namespace {

template <class Sample>
std::optional<std::string> fault_of(const void* sample) {
  return shoal::sample_fault(*static_cast<const Sample*>(sample));
}

std::optional<std::string> check(std::size_t type, const void* sample) {
  switch (type) {
    case 0: return fault_of<shoal_msg_AgentOutput>(sample);
    case 1: return fault_of<shoal_msg_ModemTransmission>(sample);
    case 2: return fault_of<shoal_msg_SensorFrame>(sample);
    case 3: return fault_of<shoal_msg_RosvSensors>(sample);
    case 4: return fault_of<shoal_msg_ModemDeliveries>(sample);
    case 5: return fault_of<shoal_msg_GroundTruth>(sample);
    case 6: return fault_of<shoal_msg_Tick>(sample);
    case 7: return fault_of<shoal_msg_ProcessExit>(sample);
    default: return fault_of<shoal_msg_FaultEvent>(sample);
  }
}

void check_applicable(const shoal_msg_AgentOutput& output) {
  SHOAL_FUZZ_CHECK(output.thrust._length <= shoal_msg_MAX_THRUSTERS, "a passed AgentOutput has at most MAX_THRUSTERS thrusts");
  SHOAL_FUZZ_CHECK(output.joint_velocity._length <= shoal_msg_ARM_JOINTS, "a passed AgentOutput has at most ARM_JOINTS joint velocities");
  for (std::uint32_t i = 0; i < output.thrust._length; ++i) {
    SHOAL_FUZZ_CHECK(std::isfinite(output.thrust._buffer[i]), "a passed AgentOutput's thrusts are finite");
  }
  for (std::uint32_t i = 0; i < output.joint_velocity._length; ++i) {
    SHOAL_FUZZ_CHECK(std::isfinite(output.joint_velocity._buffer[i]), "a passed AgentOutput's joint velocities are finite");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1 || size > (1u << 20)) return 0;
  const std::size_t type = data[0] % shoal::fuzz::kSampleTypes.size();
  const dds_topic_descriptor_t& descriptor = *shoal::fuzz::kSampleTypes[type].descriptor;
  // Cyclone normalises in place, in an 8-byte aligned buffer of exactly the data's size.
  const auto cdr_size = static_cast<std::uint32_t>(size - 1);
  std::vector<std::uint64_t> aligned((cdr_size + 7) / 8 + 1);
  char* cdr = reinterpret_cast<char*>(aligned.data());
  std::memcpy(cdr, data + 1, cdr_size);
  std::uint32_t offset = 0;
  if (dds_stream_normalize_data(cdr, &offset, cdr_size, false, shoal::fuzz::kXcdrVersion, descriptor.m_ops) == nullptr) {
    return 0;  // a reader refuses it before any shoal code runs
  }
  void* sample = std::calloc(1, descriptor.m_size);
  dds_istream_t stream;
  dds_istream_init(&stream, cdr_size, cdr, shoal::fuzz::kXcdrVersion);
  dds_stream_read(&stream, static_cast<char*>(sample), descriptor.m_ops);
  dds_istream_fini(&stream);

  const std::optional<std::string> fault = check(type, sample);
  if (fault) {
    SHOAL_FUZZ_CHECK(fault->find('\n') == std::string::npos, "a fault message is one line");
    SHOAL_FUZZ_CHECK(fault->size() <= 200, "a fault message is at most 200 bytes");
  } else if (type == 0) {
    check_applicable(*static_cast<const shoal_msg_AgentOutput*>(sample));
  }
  dds_stream_free_sample(sample, descriptor.m_ops);
  std::free(sample);
  return 0;
}
