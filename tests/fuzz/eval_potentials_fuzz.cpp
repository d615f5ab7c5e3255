// Fuzz target: `shoal-vehicle eval-potentials` (issue 15, "Fuzzing"), the whole subcommand as
// main() runs it, on any stdin. Beyond no crash, no sanitizer report and no exception escaping
// run_eval_potentials (eval_potentials.hpp: it either answers or refuses):
//   - exit 0: one JSON line on stdout with the seven force terms, every number finite, and
//     nothing on stderr;
//   - exit 2: nothing on stdout and one bounded line on stderr.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "fuzz_check.hpp"
#include "shoal/vehicle/eval_potentials.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  std::ostringstream out;
  std::ostringstream err;
  const int code = shoal::vehicle::run_eval_potentials(in, out, err);
  SHOAL_FUZZ_CHECK(code == 0 || code == shoal::kExitInvalidInput, "exit code 0 or 2");
  if (code != 0) {
    const std::string line = err.str();
    SHOAL_FUZZ_CHECK(out.str().empty(), "nothing on stdout when refused");
    SHOAL_FUZZ_CHECK(!line.empty() && line.find('\n') == line.size() - 1, "one line on stderr when refused");
    SHOAL_FUZZ_CHECK(line.size() <= 1024, "the refusal is at most 1 KiB");
    return 0;
  }
  SHOAL_FUZZ_CHECK(err.str().empty(), "nothing on stderr when answered");
  const std::string text = out.str();
  SHOAL_FUZZ_CHECK(!text.empty() && text.find('\n') == text.size() - 1, "one line on stdout");
  const nlohmann::json answer = nlohmann::json::parse(text);
  SHOAL_FUZZ_CHECK(answer.is_object() && answer.size() == 7, "seven force terms");
  for (const auto& [term, force] : answer.items()) {
    SHOAL_FUZZ_CHECK(force.is_array() && force.size() == 3, "each term a 3-vector");
    for (const auto& component : force) {
      SHOAL_FUZZ_CHECK(component.is_number() && std::isfinite(component.get<double>()), "every force component finite");
    }
  }
  return 0;
}
