#include "shoal/common/process_exit_messages.hpp"

#include <cstring>

namespace shoal {

shoal_msg_ProcessExit to_sample(const ProcessExitFrame& frame) {
  shoal_msg_ProcessExit sample{};
  dds::set_string(sample.process, frame.process);
  sample.pid = frame.pid;
  sample.exit_code = frame.exit_code;
  sample.signal = frame.signal;
  sample.wall_ns = frame.wall_ns;
  return sample;
}

ProcessExitFrame to_frame(const shoal_msg_ProcessExit& sample) {
  return {.process = std::string(sample.process, strnlen(sample.process, sizeof sample.process)),
          .pid = sample.pid,
          .exit_code = sample.exit_code,
          .signal = sample.signal,
          .wall_ns = sample.wall_ns};
}

}  // namespace shoal
