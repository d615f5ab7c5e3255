#include "shoal/common/acoustic/modem.hpp"

#include <stdexcept>

namespace shoal {

ModemConfig modem_profile(ModemProfile profile) {
  // Sources in docs/comms.md. The PSK preamble is the WHOI rate table's probe + null
  // (3.25 s signal − 2.95 s packet at rate 6).
  switch (profile) {
    case ModemProfile::kWhoiFsk80:
      return {.bitrate_bps = 80.0,
              .preamble_s = 0.0,
              .frame_bytes = 32,
              .max_frames = 1,
              .fixed_frames = true,
              .max_message_bytes = 32};
    case ModemProfile::kWhoiPsk490:
      return {.bitrate_bps = 490.0,
              .preamble_s = 0.3,
              .frame_bytes = 32,
              .max_frames = 6,
              .fixed_frames = true,
              .max_message_bytes = 192};
    case ModemProfile::kWhoiPsk5000:
      return {.bitrate_bps = 5000.0,
              .preamble_s = 0.3,
              .frame_bytes = 256,
              .max_frames = 8,
              .fixed_frames = true,
              .max_message_bytes = 2048};
    case ModemProfile::kNanomodem640:
      return {.bitrate_bps = 640.0,
              .preamble_s = 0.0,
              .frame_bytes = 64,
              .max_frames = 1,
              .fixed_frames = false,
              .max_message_bytes = 64};
    case ModemProfile::kIdeal:
      // No delay and no loss: the channel ignores air time and range for this profile.
      return {.bitrate_bps = 1e9,
              .preamble_s = 0.0,
              .frame_bytes = 32,
              .max_frames = 1024,
              .fixed_frames = false,
              .max_message_bytes = 32768};
  }
  throw std::logic_error("modem_profile: unknown profile");
}


double air_time_s(const ModemConfig& modem, int bytes) {
  const int sent = modem.fixed_frames
                       ? (bytes + modem.frame_bytes - 1) / modem.frame_bytes * modem.frame_bytes
                       : bytes;
  return modem.preamble_s + 8.0 * sent / modem.bitrate_bps;
}

}  // namespace shoal
