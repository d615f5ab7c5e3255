#include "shoal/physics_server/newest_outputs.hpp"

#include <algorithm>
#include <sstream>
#include <string>

#include "shoal/common/acoustic/nodes.hpp"

namespace shoal::physics {

using lockstep::LiveSet;
using lockstep::ProducerId;
using lockstep::TickIndex;

void NewestOutputs::add(TickIndex k, AgentOutputFrame frame) {
  const auto it = newest_.find(frame.id);
  if (it != newest_.end() && it->second.first >= k) return;
  const ProducerId id = frame.id;
  newest_.insert_or_assign(id, std::pair{k, std::move(frame)});
}

bool NewestOutputs::complete(TickIndex k, const LiveSet& live) const {
  return std::all_of(live.ids().begin(), live.ids().end(), [&](ProducerId id) {
    const auto it = newest_.find(id);
    return it != newest_.end() && it->second.first >= k;
  });
}

std::vector<AgentOutputFrame> NewestOutputs::for_tick(TickIndex k, const LiveSet& live, double tick_s, bool last,
                                                      std::vector<PhysicsEvent>& events) {
  std::vector<AgentOutputFrame> out;
  for (ProducerId id : live.ids()) {
    const auto it = newest_.find(id);
    if (it == newest_.end()) {
      ++missing_;
      continue;
    }
    const TickIndex output_k = it->second.first;
    const auto applied = applied_.find(id);
    const bool newer = applied == applied_.end() || output_k > applied->second;
    applied_.insert_or_assign(id, output_k);
    if (output_k >= k) {
      ++fresh_;
    } else if (newer) {
      ++late_;
      max_lag_ticks_ = std::max(max_lag_ticks_, k - output_k);
    } else {
      ++reused_;
    }
    StaleRun& run = stale_[id];
    if (!newer && run.ticks++ == 0) {
      run.first_k = k;
      run.output_k = output_k;
    }
    if ((newer || last) && run.ticks > 0) {
      if (run.ticks >= kStaleEventTicks) {
        const std::string name = comms::node_name(static_cast<comms::NodeId>(id));
        std::ostringstream text;
        text << name << "'s last output (tick " << run.output_k << ") was applied again for " << run.ticks
             << " ticks from t = " << static_cast<double>(run.first_k) * tick_s << " s"
             << (newer ? "" : " until the end of the run");
        events.push_back({.k = k, .t_s = static_cast<double>(k) * tick_s, .kind = "stale_outputs", .subject = name,
                          .description = text.str()});
      }
      run = {};
    }
    out.push_back(it->second.second);
  }
  return out;
}

void NewestOutputs::forget(ProducerId id) {
  newest_.erase(id);
  applied_.erase(id);
}

}  // namespace shoal::physics
