// Fuzz target: modem payload decoding (issue 15, "Fuzzing"): the frames a receiver takes out
// of ModemDeliveries, as acoustic_codec.hpp decodes them. Any bytes give a DecodeResult —
// decode never throws on frame contents — and:
//   - a message is set exactly when the status is kOk;
//   - a decoded frame is canonical: encoding its message gives the same bytes back, so no two
//     frames decode to one message and nothing decode accepts lies outside encode's ranges.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "fuzz_check.hpp"
#include "shoal/common/acoustic_codec.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // The origin a scenario gives (scenario.hpp, `origin`), not zero, so offsets are exercised.
  shoal::CodecConfig config;
  config.p_W_origin = Eigen::Vector3d(12.5, -40.0, 3.0);
  const std::span<const std::uint8_t> frame(data, size);
  const shoal::DecodeResult result = shoal::decode(frame, config);
  SHOAL_FUZZ_CHECK(result.ok() == result.message.has_value(), "a message exactly when kOk");
  if (!result.ok()) return 0;
  const std::vector<std::uint8_t> encoded = shoal::encode(*result.message, config);
  SHOAL_FUZZ_CHECK(encoded.size() == size && std::equal(encoded.begin(), encoded.end(), data),
                   "a decoded frame encodes back to the same bytes");
  return 0;
}
