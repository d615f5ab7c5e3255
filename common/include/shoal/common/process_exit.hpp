#pragma once
// A process of the run ended for good (idl/shoal.idl: ProcessExit): the launcher says so, and
// physics' exit monitor drops that process from the live set. One plain struct; its one IDL
// codec is common/process_exit_messages.hpp.
#include <cstdint>
#include <string>

namespace shoal {

struct ProcessExitFrame {
  // the instance name, as in Ready ("physics", "v2", ...)
  std::string process;
  std::int32_t pid = 0;
  // the exit status, −1 when it was killed by a signal
  std::int32_t exit_code = -1;
  // the signal that ended it, 0 for none
  std::int32_t signal = 0;
  // [ns] CLOCK_REALTIME when the launcher saw it end
  std::int64_t wall_ns = 0;
};

}  // namespace shoal
