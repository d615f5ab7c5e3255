// Random garbage on eval-potentials' stdin never crashes it (issue 4): 10,000 seeded inputs
// (random bytes, truncated valid JSON, mutated valid JSON) through the library function, and
// a sample of them through the built binary. Every run either succeeds with a well-formed
// answer or refuses with exit code 2 and one line on stderr.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <array>
#include <cctype>
#include <cmath>
#include <random>
#include <string>

#include "eval_potentials_test_support.hpp"
#include "shoal/vehicle/eval_potentials.hpp"
#include "test_support.hpp"

namespace shoal::vehicle {
namespace {

using nlohmann::json;
using test_support::EvalRun;

constexpr std::uint64_t kSeed = 0x5eed'f00d;
constexpr int kInputs = 10'000;

std::size_t index_below(std::mt19937_64& rng, std::size_t n) {
  return std::uniform_int_distribution<std::size_t>(0, n - 1)(rng);
}

std::string random_bytes(std::mt19937_64& rng) {
  std::string out(index_below(rng, 300), '\0');
  for (char& c : out) c = static_cast<char>(index_below(rng, 256));
  return out;
}

std::string truncated(std::mt19937_64& rng, const std::string& valid) {
  return valid.substr(0, index_below(rng, valid.size()));
}

// Byte edits and token swaps that keep much of the structure, so the parser gets deep into
// the input before something is wrong (or nothing is).
std::string mutated(std::mt19937_64& rng, std::string text) {
  static constexpr std::array<const char*, 20> kTokens{
      "0", "-1", "1e999", "-1e999", "1e308", "1e-320", "null", "true", "[]", "{}",
      "[0,0]", "[0,0,0,0]", "\"x\"", "[[0,0,0]]", "1e-10", "\"R\":1,", ",", "]", "}", "\\u0000"};
  const int edits = 1 + static_cast<int>(index_below(rng, 4));
  for (int e = 0; e < edits && !text.empty(); ++e) {
    const std::size_t at = index_below(rng, text.size());
    switch (index_below(rng, 5)) {
      case 0:  // flip a byte
        text[at] = static_cast<char>(index_below(rng, 256));
        break;
      case 1:  // delete a run
        text.erase(at, 1 + index_below(rng, 8));
        break;
      case 2:  // duplicate a run
        text.insert(at, text.substr(at, 1 + index_below(rng, 16)));
        break;
      case 3: {  // replace a number literal (or whatever is there) by a token
        std::size_t end = at;
        while (end < text.size() && (std::isdigit(static_cast<unsigned char>(text[end])) ||
                                     text[end] == '.' || text[end] == '-' || text[end] == 'e')) {
          ++end;
        }
        text.replace(at, end - at, kTokens[index_below(rng, kTokens.size())]);
        break;
      }
      default:  // insert a token
        text.insert(at, kTokens[index_below(rng, kTokens.size())]);
        break;
    }
  }
  return text;
}

// Valid inputs with random values, some of them extreme, as the seeds for truncation and
// mutation.
std::string random_valid(std::mt19937_64& rng) {
  json input = test_support::valid_input();
  std::uniform_real_distribution<double> coordinate(-30.0, 30.0);
  const auto point = [&] { return json{coordinate(rng), coordinate(rng), coordinate(rng)}; };
  input["state"]["self"] = point();
  input["state"]["goal"] = point();
  input["state"]["arm_base"] = point();
  input["state"]["ee"] = point();
  json peers = json::array();
  for (std::size_t j = index_below(rng, 6); j > 0; --j) peers.push_back(point());
  input["state"]["peers"] = peers;
  if (index_below(rng, 4) == 0) input["params"]["kp"] = std::pow(10.0, index_below(rng, 309));
  return input.dump(index_below(rng, 2) == 0 ? -1 : 2);
}

// A run that did not crash behaved: success with seven finite 3-vectors, or a refusal.
void expect_well_behaved(const EvalRun& run, const std::string& input, int index) {
  const auto shown = [&] { return json(input).dump(-1, ' ', true, json::error_handler_t::replace); };
  ASSERT_FALSE(run.signalled) << "input " << index << " crashed: " << shown();
  if (run.exit_code == 0) {
    ASSERT_TRUE(run.err.empty()) << run.err;
    const json output = json::parse(run.out, nullptr, false);
    ASSERT_FALSE(output.is_discarded()) << run.out;
    ASSERT_EQ(output.size(), 7u) << run.out;
    for (const auto& item : output.items()) {
      ASSERT_TRUE(item.value().is_array() && item.value().size() == 3) << run.out;
      for (const json& x : item.value()) ASSERT_TRUE(x.is_number() && std::isfinite(x.get<double>()));
    }
  } else {
    ASSERT_EQ(run.exit_code, kExitInvalidInput) << "input " << index << ": " << shown();
    ASSERT_TRUE(run.out.empty()) << run.out;
    ASSERT_FALSE(run.err.empty());
    ASSERT_EQ(run.err.find('\n'), run.err.size() - 1) << "one line: " << run.err;
    for (const char c : run.err.substr(0, run.err.size() - 1)) {
      ASSERT_TRUE(c >= 0x20 && c <= 0x7e) << "printable: " << run.err;
    }
  }
}

std::string fuzz_input(std::mt19937_64& rng, int index) {
  switch (index % 3) {
    case 0:
      return random_bytes(rng);
    case 1:
      return truncated(rng, random_valid(rng));
    default:
      return mutated(rng, random_valid(rng));
  }
}

class EvalPotentialsFuzzTest : public shoal::test::ShoalTest {};

TEST_F(EvalPotentialsFuzzTest, GarbageNeverCrashesTheParser) {
  std::mt19937_64 rng(kSeed);
  int accepted = 0;
  for (int i = 0; i < kInputs; ++i) {
    const std::string input = fuzz_input(rng, i);
    const EvalRun run = test_support::run_in_process(input);
    expect_well_behaved(run, input, i);
    if (HasFatalFailure()) return;
    accepted += run.exit_code == 0;
  }
  RecordProperty("accepted", accepted);
  // The mutations leave some inputs valid, so the accepting path is exercised too.
  EXPECT_GT(accepted, 0);
  EXPECT_LT(accepted, kInputs / 3);
}

TEST_F(EvalPotentialsFuzzTest, GarbageNeverCrashesTheBinary) {
  std::mt19937_64 rng(kSeed + 1);
  for (int i = 0; i < 24; ++i) {
    const std::string input = fuzz_input(rng, i);
    const EvalRun run = test_support::run_binary({"eval-potentials"}, input);
    expect_well_behaved(run, input, i);
    if (HasFatalFailure()) return;
    EXPECT_EQ(run.exit_code, test_support::run_in_process(input).exit_code) << "input " << i;
  }
}

}  // namespace
}  // namespace shoal::vehicle
