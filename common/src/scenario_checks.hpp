#pragma once
// The scenario's validation beyond each key's own range (scenario.cpp's loader runs them after
// reading every key): a usable name, and the cross-field checks — the run, vehicles, object and
// obstacles, track, sensors, comms and faults against each other. Private to common/src.
#include "shoal/common/scenario.hpp"
#include "shoal/common/yaml_reader.hpp"

namespace shoal::scenario_checks {

// @throws ConfigError at `name` when the scenario's name is not letters, digits, '_', '-', '.'.
void check_name(const Scenario& s, const YamlReader& root);
// @throws ConfigError at the first key (the one the input sets, where several are related)
// whose value contradicts another's.
void check_cross_fields(const Scenario& s, const YamlReader& root);

}  // namespace shoal::scenario_checks
