#pragma once
// Out-of-line template members of lockstep_dds.hpp.
#include <spdlog/spdlog.h>

namespace shoal::lockstep {

template <class T>
void Barrier<T>::note_refused(typename SampleCollector<dds::Owned<T>>::Admission admission) {
  // A sample for a tick already handed over comes from a producer dropped from the live set
  // (it answered after its exit was seen); a second sample for one key is a protocol bug.
  if (admission == SampleCollector<dds::Owned<T>>::Admission::duplicate) {
    spdlog::error("{} barrier: a second sample for one (producer, tick) was refused", options_.what);
  } else {
    // The first one is worth a line; the rest are counted (stale()), not logged one by one.
    if (collector_.stale() == 1) {
      spdlog::info("{} barrier: a sample for a tick already handed over was dropped (further ones are counted)",
                   options_.what);
    }
  }
}

template <class T>
std::string Barrier<T>::watchdog_message(TickIndex k, const std::vector<ProducerId>& missing,
                                         std::chrono::nanoseconds waited) const {
  std::string names;
  for (ProducerId id : missing) {
    if (!names.empty()) names += ", ";
    names += exits_ != nullptr ? exits_->describe(id) : "producer " + std::to_string(id);
  }
  return options_.what + " barrier at tick " + std::to_string(k) + ": no progress for " +
         std::to_string(std::chrono::duration_cast<std::chrono::seconds>(waited).count()) +
         " s, still missing " + names;
}

}  // namespace shoal::lockstep
