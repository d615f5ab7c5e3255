#pragma once
// The lockstep protocol over DDS (DESIGN.md, "Time and the lockstep protocol"), one file per
// reason to change:
//   lockstep_dds/barrier.hpp      (producer, tick) of each sample, receiver partitions, the exit
//                                 monitor and the barrier
//   lockstep_dds/start_gate.hpp   step 0: the Ready start gate
//   lockstep_dds/agent_links.hpp  the DDS entities of an agent shell
//   lockstep_dds/realtime.hpp     realtime: wall clock, lateness log, the follower loop
//   lockstep_dds/admission.hpp    who may write what: the roster, the writer guard
// A shell includes this header, or only the parts it uses.
#include "shoal/common/lockstep_dds/admission.hpp"
#include "shoal/common/lockstep_dds/agent_links.hpp"
#include "shoal/common/lockstep_dds/barrier.hpp"
#include "shoal/common/lockstep_dds/realtime.hpp"
#include "shoal/common/lockstep_dds/start_gate.hpp"
