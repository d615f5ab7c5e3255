#pragma once
// The paper's parameter space (eq. 19, Table 3): ten potential-field parameters in eq. 19's
// order, four levels each, keyed by the scenario's own names (`potentials.R`, ...). The grid
// is the full factorial of the levels, 4^10 = 1,048,576 points; a grid index is the levels
// read as a base-4 number with R the most significant digit and k_O the least.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include <nlohmann/json_fwd.hpp>

namespace shoal::ann_tuner {

inline constexpr std::size_t kParameterCount = 10;
inline constexpr std::size_t kLevelCount = 4;
inline constexpr std::uint64_t kGridSize = 1u << (2 * kParameterCount);  // 4^10

using ParameterVector = std::array<double, kParameterCount>;  // eq. 19 order, scenario units
using LevelVector = std::array<std::uint8_t, kParameterCount>;  // each in [0, kLevelCount)

struct Parameter {
  std::string_view key;        // the scenario's dotted key, e.g. "potentials.ws_max"
  std::string_view name;       // the scenario's key inside `potentials`, e.g. "ws_max"
  std::string_view paper;      // the paper's symbol, e.g. "WS"
  std::string_view unit;       // e.g. "m", "N/m^2"
  std::array<double, kLevelCount> levels;  // Table 3, ascending
  double min() const { return levels.front(); }
  double max() const { return levels.back(); }
};

// Table 3, in eq. 19 order. WS is WS_max (DESIGN.md); Table 3 prints its unit as N/m^2, it is m.
const std::array<Parameter, kParameterCount>& parameters();

// The index of a parameter named by its scenario key ("potentials.k_s"), its name inside
// `potentials` ("k_s") or its paper symbol ("k_WS"); nullopt for anything else.
std::optional<std::size_t> parameter_index(std::string_view name);

LevelVector levels_of_grid_index(std::uint64_t grid_index);  // @pre grid_index < kGridSize
std::uint64_t grid_index_of(const LevelVector& levels);       // @pre every level < kLevelCount
ParameterVector values_of(const LevelVector& levels);
// The levels of a vector whose every value is one of Table 3's (to 1e-9 relative), else nullopt.
std::optional<LevelVector> levels_of_values(const ParameterVector& values);

// Throws InputError naming `where` and the parameter when a value is not finite or lies
// outside Table 3's continuous range [first level, last level].
void check_in_range(const ParameterVector& values, const std::string& where);

// A parameter vector from a JSON object keyed by any of the names parameter_index() accepts:
// all ten present, each once, numbers in range, nothing else. Throws InputError naming
// `where` (e.g. "stdin line 3") and the field.
ParameterVector parameter_vector_from_json(const nlohmann::json& object, const std::string& where);
// {"potentials.R": 5, ...} in eq. 19 order.
nlohmann::ordered_json parameter_vector_to_json(const ParameterVector& values);

// A value as the shortest decimal text that reads back to the same double ("%.17g" trimmed).
std::string exact_decimal(double value);

}  // namespace shoal::ann_tuner
