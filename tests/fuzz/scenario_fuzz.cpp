// Fuzz target: scenario parsing (issue 15, "Fuzzing"). Any text is either a scenario or a
// ConfigError — never another exception, a crash or a sanitizer report — and:
//   - the error is one line of bounded size (the message policy of yaml_reader.hpp);
//   - an accepted scenario written out as the run folder stores it (dump_scenario) loads back
//     equal (scenario.hpp: "loading it gives an equal Scenario").
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_check.hpp"
#include "shoal/common/scenario.hpp"
#include "shoal/common/yaml_reader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  shoal::Scenario scenario;
  try {
    scenario = shoal::load_scenario_from_string(text, "fuzz.yaml");
  } catch (const shoal::ConfigError& error) {
    const std::string message = error.what();
    SHOAL_FUZZ_CHECK(message.find('\n') == std::string::npos, "a ConfigError is one line");
    SHOAL_FUZZ_CHECK(message.size() <= 2048, "a ConfigError is at most 2 KiB");
    return 0;
  }
  const shoal::Scenario reloaded = shoal::load_scenario_from_string(shoal::dump_scenario(scenario), "dump.yaml");
  SHOAL_FUZZ_CHECK(reloaded == scenario, "a dumped scenario loads back equal");
  return 0;
}
