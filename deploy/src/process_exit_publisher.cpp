#include "shoal/deploy/process_exit_publisher.hpp"

#include <chrono>

#include "shoal/common/lockstep_dds/admission.hpp"
#include "shoal/common/process_exit_messages.hpp"

namespace shoal::deploy {

ProcessExitPublisher::ProcessExitPublisher(int domain_id)
    : participant_(static_cast<dds_domainid_t>(domain_id), "shoal"),
      ready_topic_(participant_),
      ready_writer_(participant_, ready_topic_, dds::Qos::ready(),
                    lockstep::ready_partition(lockstep::kLauncherRole, shoal_msg_NO_PRODUCER, "launcher")),
      topic_(participant_),
      writer_(participant_, topic_, dds::Qos::exits()) {
  shoal_msg_Ready ready{};
  dds::set_string(ready.process, "launcher");
  dds::set_string(ready.role, lockstep::kLauncherRole);
  ready.producer = shoal_msg_NO_PRODUCER;
  ready_writer_.write(ready);
}

void ProcessExitPublisher::on_exit(const InstanceExit& exit) {
  // A restarting instance is not gone: only a final end leaves the live set.
  if (exit.will_restart) return;
  writer_.write(to_sample(ProcessExitFrame{
      .process = exit.instance,
      .pid = exit.pid,
      .exit_code = exit.exit_code.value_or(-1),
      .signal = exit.signal.value_or(0),
      .wall_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(exit.wall_time.time_since_epoch()).count()}));
}

ExitObserverFactory process_exit_publisher_factory() {
  return [](const UpSession& session) -> std::unique_ptr<ExitObserver> {
    return std::make_unique<ProcessExitPublisher>(session.domain_id);
  };
}

}  // namespace shoal::deploy
