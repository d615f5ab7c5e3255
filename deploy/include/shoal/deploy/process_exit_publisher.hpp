#pragma once
// Publishes every instance's end as ProcessExit on the run's DDS domain (DESIGN.md, "Time and
// the lockstep protocol"): physics turns it into a smaller live set, announced in Tick. It says
// Ready as the launcher (role "launcher") before any child starts: the swarm's processes hear a
// ProcessExit only from the participant that said so (lockstep_dds/admission.hpp).
#include <memory>

#include "shoal/common/dds.hpp"
#include "shoal/deploy/commands.hpp"
#include "shoal/deploy/supervisor.hpp"

namespace shoal::deploy {

class ProcessExitPublisher : public ExitObserver {
 public:
  explicit ProcessExitPublisher(int domain_id);
  void on_exit(const InstanceExit& exit) override;

 private:
  dds::Participant participant_;
  dds::Topic<shoal_msg_Ready> ready_topic_;
  dds::Writer<shoal_msg_Ready> ready_writer_;  // lives as long as the run: Ready is transient-local
  dds::Topic<shoal_msg_ProcessExit> topic_;
  dds::Writer<shoal_msg_ProcessExit> writer_;
};

// The factory `shoal up` registers: one publisher per run, on the run's domain.
ExitObserverFactory process_exit_publisher_factory();

}  // namespace shoal::deploy
