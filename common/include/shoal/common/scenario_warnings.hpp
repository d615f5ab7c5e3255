#pragma once
// Advice on a valid scenario that will not do what its user most likely wants: printed by
// `shoal run` and `shoal validate` before anything starts, never refused (issue 34, friction 3:
// a short run ended `success: false ... never passed obstacle 0` with nothing said before).
#include <string>
#include <vector>

#include "shoal/common/scenario.hpp"

namespace shoal {

// One sentence per problem, each naming the key to change:
//   run.duration_s ends before the object, carried at the track speed from its start, reaches the
//   farthest obstacle on the track (its along-track place, the way metrics judge a passage).
// @pre scenario validated
std::vector<std::string> scenario_warnings(const Scenario& scenario);

}  // namespace shoal
