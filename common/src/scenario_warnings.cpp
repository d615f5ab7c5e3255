#include "shoal/common/scenario_warnings.hpp"

#include <cstdio>

#include "shoal/common/track_frame.hpp"

namespace shoal {

std::vector<std::string> scenario_warnings(const Scenario& scenario) {
  std::vector<std::string> warnings;
  const TrackFrame track(scenario.track);
  const double s_start_m = track.project(scenario.object.initial_position_m.head<2>()).s_m;
  int farthest = -1;
  double s_farthest_m = s_start_m;
  for (std::size_t i = 0; i < scenario.obstacles.size(); ++i) {
    const double s_m = track.project(scenario.obstacles[i].center_m.head<2>()).s_m;
    if (s_m > s_farthest_m) {
      s_farthest_m = s_m;
      farthest = static_cast<int>(i);
    }
  }
  const double speed_mps = scenario.track.speed_mps;
  if (farthest >= 0 && speed_mps > 0.0) {
    const double needed_s = (s_farthest_m - s_start_m) / speed_mps;
    if (needed_s > scenario.run.duration_s) {
      char text[512];
      std::snprintf(text, sizeof text,
                    "run.duration_s = %g s ends before the object can pass obstacle %d: it lies %.1f m along "
                    "the track from the object's start, %.0f s at the track speed (%g m/s), so the run will "
                    "end `success: false` (the object never passed it); give run.duration_s more than that "
                    "(the avoidance slows the object, and the way back is watched after the pass: paper.yaml "
                    "passes its obstacle at ~280 s and runs 480 s)",
                    scenario.run.duration_s, farthest, s_farthest_m - s_start_m, needed_s, speed_mps);
      warnings.emplace_back(text);
    }
  }
  return warnings;
}

}  // namespace shoal
