#pragma once
// The one IDL codec of ProcessExit (common/process_exit.hpp): the launcher writes to_sample,
// physics' exit monitor reads to_frame. Only the types generated from idl/shoal.idl.
#include "shoal/common/dds.hpp"
#include "shoal/common/process_exit.hpp"

namespace shoal {

// The process name is cut to the IDL's 64 characters.
shoal_msg_ProcessExit to_sample(const ProcessExitFrame& frame);
ProcessExitFrame to_frame(const shoal_msg_ProcessExit& sample);

}  // namespace shoal
