#pragma once
// The acoustic channel as the runner steps it (common/runner.hpp), in every mode: each step's
// fates go to comms.csv, its fault events to the log (and the table is flushed after any, so a
// crash loses none of them). The transports carry the deliveries and the FaultEvents.
#include <filesystem>
#include <memory>

#include "shoal/common/run_recorder.hpp"
#include "shoal/comms/acoustic_channel.hpp"

namespace shoal::comms {

class RecordedChannel final : public lockstep::StepCore<ChannelInputs, ChannelOutputs> {
 public:
  // @pre scenario validated. run_dir empty: no comms.csv (benchmarks, tests).
  RecordedChannel(const Scenario& scenario, const std::filesystem::path& run_dir);

  // AcousticChannel::step, recorded.
  ChannelOutputs step(lockstep::TickIndex k, const ChannelInputs& inputs) override;
  void flush();

  const AcousticChannel& channel() const { return channel_; }

 private:
  AcousticChannel channel_;
  std::unique_ptr<RunRecorder> recorder_;
  CsvTable* comms_csv_ = nullptr;
};

}  // namespace shoal::comms
