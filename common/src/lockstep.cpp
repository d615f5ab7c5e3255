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

}  // namespace shoal::lockstep
