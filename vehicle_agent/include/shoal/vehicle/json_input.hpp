#pragma once
// Strict reading of the JSON that the agent's diagnostics take on stdin (eval-potentials,
// eval-fk): every key known, none missing or repeated, numbers finite, vectors of the right
// length. Every refusal is an EvalInputError whose what() is one line "<key>: <problem>".
#include <nlohmann/json.hpp>

#include <Eigen/Core>

#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "shoal/common/yaml_reader.hpp"  // Range
#include "shoal/vehicle/eval_potentials.hpp"  // EvalInputError

namespace shoal::vehicle::json_input {

using nlohmann::json;
using Keys = std::span<const std::string_view>;

// The key shown for the input as a whole.
inline constexpr const char* kInputKey = "(input)";

[[noreturn]] void fail(const std::string& key, const std::string& problem);
// Any text shown in a message, made one printable ASCII line.
std::string printable(std::string_view text);
// `parent.key`, with a key that is not a plain name quoted; `parent[index]`.
std::string child_key(const std::string& parent, std::string_view key);
std::string index_key(const std::string& parent, std::size_t index);

// Parses text into a DOM; refuses invalid JSON, a key given twice, nesting deeper than 32
// levels and number literals beyond a double, naming the key.
json parse(std::string_view text);

// An object with exactly `keys` (and maybe some of `optional`): an unknown key is refused
// first (it is usually a misspelt one), then a missing one.
void require_exact_object(const json& value, const std::string& key, Keys keys, Keys optional = {});

double number(const json& value, const std::string& key);
double number_in(const json& value, const std::string& key, const Range& range);
Eigen::Vector3d vector3(const json& value, const std::string& key);
std::vector<Eigen::Vector3d> vector3_list(const json& value, const std::string& key);
// An array of exactly n finite numbers.
Eigen::VectorXd vector_n(const json& value, const std::string& key, std::size_t n);

}  // namespace shoal::vehicle::json_input
