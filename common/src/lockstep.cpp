#include "shoal/common/lockstep.hpp"

namespace shoal::lockstep {

bool LiveSet::erase(ProducerId id) {
  const auto it = std::lower_bound(ids_.begin(), ids_.end(), id);
  if (it == ids_.end() || *it != id) return false;
  ids_.erase(it);
  return true;
}

std::string LiveSet::to_string() const {
  std::string out = "{";
  for (size_t i = 0; i < ids_.size(); ++i) {
    if (i > 0) out += ",";
    out += std::to_string(ids_[i]);
  }
  return out + "}";
}

void LiveSet::normalise() {
  std::sort(ids_.begin(), ids_.end());
  ids_.erase(std::unique(ids_.begin(), ids_.end()), ids_.end());
}

const char* to_string(DropReason reason) {
  switch (reason) {
    case DropReason::kForeignWriter: return "foreign_writer";
    case DropReason::kUnknownProducer: return "unknown_producer";
    case DropReason::kMalformed: return "malformed";
    case DropReason::kOutsideWindow: return "outside_window";
    case DropReason::kOtherRun: return "other_run";
  }
  return "unknown";
}

DropLedger::Firsts DropLedger::add(const Drop& drop) {
  Firsts firsts;
  ++total_;
  firsts.of_topic_producer_reason = ++counts_[{drop.topic, drop.producer, drop.reason}] == 1;
  if (std::find(reasons_seen_.begin(), reasons_seen_.end(), drop.reason) == reasons_seen_.end()) {
    reasons_seen_.push_back(drop.reason);
    untaken_firsts_.push_back(drop);
    firsts.of_reason = true;
  }
  return firsts;
}

uint64_t DropLedger::count(const std::string& topic, ProducerId producer, DropReason reason) const {
  const auto it = counts_.find({topic, producer, reason});
  return it == counts_.end() ? 0 : it->second;
}

std::string DropLedger::summary() const {
  std::string out;
  for (const auto& [key, n] : counts_) {
    if (!out.empty()) out += "; ";
    out += std::get<0>(key) + " producer " + std::to_string(std::get<1>(key)) + " " + to_string(std::get<2>(key)) +
           ": " + std::to_string(n);
  }
  return out.empty() ? "none" : out;
}

std::vector<Drop> DropLedger::take_firsts_of_reason() { return std::exchange(untaken_firsts_, {}); }

}  // namespace shoal::lockstep
