#include "shoal/comms/recorded_channel.hpp"

#include <spdlog/spdlog.h>

#include "shoal/comms/comms_csv.hpp"

namespace shoal::comms {

RecordedChannel::RecordedChannel(const Scenario& scenario, const std::filesystem::path& run_dir) : channel_(scenario) {
  if (run_dir.empty()) return;
  recorder_ = std::make_unique<RunRecorder>(run_dir);
  comms_csv_ = &recorder_->table("comms", comms_csv_columns());
}

ChannelOutputs RecordedChannel::step(lockstep::TickIndex k, const ChannelInputs& inputs) {
  ChannelOutputs out = channel_.step(k, inputs);
  for (const FaultEventRecord& event : out.fault_events) {
    spdlog::log(event.refused ? spdlog::level::warn : spdlog::level::info, "tick {}: fault {} {}", event.k,
                event.fault_id, event.description);
  }
  if (recorder_) {
    for (const FrameRecord& record : out.records) write_comms_row(*comms_csv_, record);
    if (!out.fault_events.empty()) recorder_->flush();
    recorder_->on_time(channel_.tick_time_s(k));
  }
  return out;
}

void RecordedChannel::flush() {
  if (recorder_) recorder_->flush();
}

}  // namespace shoal::comms
