#pragma once
// The acoustic modems (DESIGN.md, "Acoustic channel"; docs/comms.md): the named profiles and a
// frame's air time. The scenario's comms.modem holds one ModemConfig; the agents use the air
// time to keep their frames within their TDMA slots, the channel to time them.

namespace shoal {

enum class ModemProfile { kWhoiFsk80, kWhoiPsk490, kWhoiPsk5000, kNanomodem640, kIdeal };

// A modem's figures (DESIGN.md, "Acoustic channel"). A profile gives all of them; the
// scenario may override any one under comms.modem.
struct ModemConfig {
  // [bit/s] > 0
  double bitrate_bps = 490.0;
  // [s] probe + preamble before the data; >= 0
  double preamble_s = 0.3;
  // [byte] frame size; >= 1
  int frame_bytes = 32;
  // [1] frames per packet; >= 1
  int max_frames = 6;
  // packets padded to whole frames (WHOI) or not (Nanomodem)
  bool fixed_frames = true;
  // [byte] largest message; >= 1; <= frame_bytes·max_frames with fixed frames
  int max_message_bytes = 192;
  bool operator==(const ModemConfig&) const = default;
};
// The figures of a named profile; docs/comms.md gives each one's public source (and says
// which are placeholders).
ModemConfig modem_profile(ModemProfile profile);
// preamble + 8·(fixed frames ? ⌈bytes/frame_bytes⌉·frame_bytes : bytes)/bitrate (DESIGN.md).
double air_time_s(const ModemConfig& modem, int bytes);

}  // namespace shoal
