#include "shoal/ann_tuner/parameter_space.hpp"

#include <charconv>
#include <cmath>
#include <set>

#include <nlohmann/json.hpp>

#include "shoal/ann_tuner/input_error.hpp"

namespace shoal::ann_tuner {

const std::array<Parameter, kParameterCount>& parameters() {
  // Table 3 of the paper; units as in the scenario (DESIGN.md, "Reading the paper").
  static const std::array<Parameter, kParameterCount> table{{
      {"potentials.R", "R", "R", "m", {4.0, 4.5, 5.0, 5.5}},
      {"potentials.k_s", "k_s", "k_s", "N/m^2", {7.0, 8.0, 9.0, 10.0}},
      {"potentials.k_p", "k_p", "k_p", "N m^2", {0.08, 0.10, 0.12, 0.14}},
      {"potentials.d_c", "d_c", "d_c", "m", {1.0, 1.5, 2.0, 2.5}},
      {"potentials.k_c", "k_c", "k_c", "N m^2", {0.9, 1.2, 1.5, 1.8}},
      {"potentials.ws_max", "ws_max", "WS", "m", {0.4, 0.6, 0.8, 1.0}},
      {"potentials.k_ws", "k_ws", "k_WS", "N/m^2", {80.0, 100.0, 120.0, 140.0}},
      {"potentials.k_ra", "k_ra", "k_RA", "N m^2", {80.0, 100.0, 120.0, 140.0}},
      {"potentials.d_o", "d_o", "d_O", "m", {15.0, 16.0, 17.0, 18.0}},
      {"potentials.k_o", "k_o", "k_O", "N m^2", {7.0, 8.0, 9.0, 10.0}},
  }};
  return table;
}

std::optional<std::size_t> parameter_index(std::string_view name) {
  const auto& table = parameters();
  for (std::size_t i = 0; i < kParameterCount; ++i) {
    if (name == table[i].key || name == table[i].name || name == table[i].paper) return i;
  }
  return std::nullopt;
}

LevelVector levels_of_grid_index(std::uint64_t grid_index) {
  LevelVector levels{};
  for (std::size_t p = kParameterCount; p-- > 0;) {
    levels[p] = static_cast<std::uint8_t>(grid_index & 3u);
    grid_index >>= 2;
  }
  return levels;
}

std::uint64_t grid_index_of(const LevelVector& levels) {
  std::uint64_t index = 0;
  for (std::size_t p = 0; p < kParameterCount; ++p) index = (index << 2) | levels[p];
  return index;
}

ParameterVector values_of(const LevelVector& levels) {
  ParameterVector values{};
  for (std::size_t p = 0; p < kParameterCount; ++p) values[p] = parameters()[p].levels[levels[p]];
  return values;
}

std::optional<LevelVector> levels_of_values(const ParameterVector& values) {
  LevelVector levels{};
  for (std::size_t p = 0; p < kParameterCount; ++p) {
    bool found = false;
    for (std::size_t j = 0; j < kLevelCount && !found; ++j) {
      const double level = parameters()[p].levels[j];
      if (std::abs(values[p] - level) <= 1e-9 * std::abs(level)) {
        levels[p] = static_cast<std::uint8_t>(j);
        found = true;
      }
    }
    if (!found) return std::nullopt;
  }
  return levels;
}

void check_in_range(const ParameterVector& values, const std::string& where) {
  for (std::size_t p = 0; p < kParameterCount; ++p) {
    const Parameter& parameter = parameters()[p];
    if (!std::isfinite(values[p]) || values[p] < parameter.min() || values[p] > parameter.max()) {
      throw InputError(where + ": field " + std::string(parameter.key) + " = " + exact_decimal(values[p]) +
                       " is outside Table 3's range [" + exact_decimal(parameter.min()) + ", " +
                       exact_decimal(parameter.max()) + "] " + std::string(parameter.unit));
    }
  }
}

ParameterVector parameter_vector_from_json(const nlohmann::json& object, const std::string& where) {
  if (!object.is_object()) {
    throw InputError(where + ": expected a JSON object keyed by the potentials (e.g. {\"potentials.R\": 5, ...}), got " +
                     std::string(object.type_name()));
  }
  ParameterVector values{};
  std::set<std::size_t> seen;
  for (const auto& [key, value] : object.items()) {
    const auto index = parameter_index(key);
    if (!index) throw InputError(where + ": field \"" + key + "\" is not one of Table 3's parameters");
    if (!seen.insert(*index).second) {
      throw InputError(where + ": field \"" + key + "\" gives " + std::string(parameters()[*index].key) + " twice");
    }
    if (!value.is_number()) {
      throw InputError(where + ": field \"" + key + "\" must be a number, got " + std::string(value.type_name()));
    }
    values[*index] = value.get<double>();
  }
  for (std::size_t p = 0; p < kParameterCount; ++p) {
    if (!seen.count(p)) throw InputError(where + ": field " + std::string(parameters()[p].key) + " is missing");
  }
  check_in_range(values, where);
  return values;
}

nlohmann::ordered_json parameter_vector_to_json(const ParameterVector& values) {
  nlohmann::ordered_json object;
  for (std::size_t p = 0; p < kParameterCount; ++p) object[std::string(parameters()[p].key)] = values[p];
  return object;
}

std::string exact_decimal(double value) {
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);  // shortest round trip
  return std::string(buffer, result.ptr);
}

}  // namespace shoal::ann_tuner
