#pragma once
// The acoustic message catalogue and its one codec, shared by the agents and the channel
// (DESIGN.md, "Acoustic channel"): every message is bit-packed into one frame of at most
// 32 bytes, so even the WHOI Micro-Modem at rate 0 (80 bps, one 32-byte frame) carries it.
// Pure C++ (Eigen + std): no DDS here; a frame travels as ModemFrame.payload.
//
// Frame layout (both messages):
//   [ payload: fields packed MSB first, in the order of the tables below, then zero
//     padding bits up to a whole byte ][ CRC-16 of the payload bytes, big-endian, 2 bytes ]
// The frame length is fixed per message type; the first 4 bits are the type tag.
//
// Quantisation: a value is stored as round(value / resolution) (half away from zero) plus
// an offset that makes it non-negative, so the round-trip error is at most half a
// resolution step. World positions are stored relative to CodecConfig::p_W_origin (the
// scenario origin, DESIGN.md: "relative to the scenario origin"). A value whose rounded
// step count falls outside the stated range makes encode throw std::invalid_argument
// naming the field; nothing is clamped.
//
// VehicleState — 16 bytes (111 field bits + 1 padding bit + 16 CRC bits):
//   field            bits  resolution  range
//   tag                 4  -           1 (AcousticMessageType::kVehicleState)
//   sender_id           8  1           0 .. 255
//   p_obj_V.x/.y/.z  3x17  1 mm        -50.000 .. +50.000 m per axis (object frame)
//   seq                16  1           0 .. 65535, wraps (std::uint16_t)
//   t_s                27  1 ms        0 .. 134217.727 s (37.28 h)
//   failsafe_stage      2  1           0 none, 1 hold, 2 abort (3: field out of range)
//   passing_side        2  1           0 none, 1 starboard, 2 port (3: field out of range)
//   obstacle_ordinal    1  1           0 .. 1: which obstacle passing_side is for, mod 2
//   padding             1  -           must be 0
//   crc                16  -           CRC-16/CCITT-FALSE of bytes 0..13
//
// RosvBroadcast — 32 bytes (240 field bits + 16 CRC bits):
//   field            bits  resolution  range
//   tag                 4  -           2 (AcousticMessageType::kRosvBroadcast)
//   p_W_Gd.x/.y/.z   3x22  1 mm        -2000.000 .. +2000.000 m per axis from p_W_origin
//   v_W_Gd.x/.y/.z   3x14  1 mm/s      -8.000 .. +8.000 m/s per axis
//   t_s                27  1 ms        0 .. 134217.727 s (37.28 h)
//   p_W_ref.x/.y/.z  3x22  1 mm        -2000.000 .. +2000.000 m per axis from p_W_origin
//   t_fix_s            27  1 ms        0 .. 134217.727 s (37.28 h)
//   seq                 8  1           0 .. 255, wraps (std::uint8_t)
//   crc                16  -           CRC-16/CCITT-FALSE of bytes 0..29
// The broadcast has no room for a wider seq; receivers order broadcasts by t_s and use
// seq only to count losses.
//
// The frame carries no padding to the modem's 32-byte frames: the channel pads for air
// time only (DESIGN.md, "Acoustic channel"), the delivered bytes are the encoded bytes.

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>
#include <variant>
#include <vector>

namespace shoal {

// What the codec needs from the scenario.
struct CodecConfig {
  // Origin of the encoded world positions, in W [m]; default the world origin.
  // @pre finite.
  Eigen::Vector3d p_W_origin = Eigen::Vector3d::Zero();
};

// A vehicle's own position in the object frame, sent to its peers (DESIGN.md,
// "Who knows the world position": each vehicle has its peers' object-frame positions).
struct VehicleState {
  std::uint16_t sender_id = 0;                         // producer id of the sender, 0..255
  Eigen::Vector3d p_obj_V = Eigen::Vector3d::Zero();  // sender's position in the object frame [m]
  std::uint16_t seq = 0;                               // per-sender counter, wraps at 2^16
  double t_s = 0.0;                                    // mission time of p_obj_V [s]
  // the sender's own failsafe stage (vehicle_agent failsafe.hpp): 0 none, 1 hold, 2 abort
  std::uint8_t failsafe_stage = 0;
  // the side the sender passes its newest obstacle on (vehicle_agent transport.hpp): 0 none
  // (no obstacle latched, or no transport controller), 1 starboard, 2 port; and that obstacle's
  // place in the order the sender latched its obstacles, mod 2 (0 for the first)
  std::uint8_t passing_side = 0;
  std::uint8_t obstacle_ordinal = 0;
};

// The ROSV's broadcast: desired swarm centre G_d with its velocity (eq. 14), and the USBL
// fix of the reference vehicle turned into W (DESIGN.md, "G_d" and "Who knows the world
// position").
struct RosvBroadcast {
  Eigen::Vector3d p_W_Gd = Eigen::Vector3d::Zero();   // desired swarm centre G_d in W [m]
  Eigen::Vector3d v_W_Gd = Eigen::Vector3d::Zero();   // velocity of G_d in W [m/s]
  double t_s = 0.0;                                    // mission time of p_W_Gd and v_W_Gd [s]
  Eigen::Vector3d p_W_ref = Eigen::Vector3d::Zero();  // reference vehicle's position in W [m]
  double t_fix_s = 0.0;                                // mission time of the USBL fix [s]
  std::uint8_t seq = 0;                                // broadcast counter, wraps at 2^8
};

using AcousticMessage = std::variant<VehicleState, RosvBroadcast>;

// The type tag in a frame's first 4 bits. 0 and 3..15 are not in the catalogue.
enum class AcousticMessageType : std::uint8_t {
  kVehicleState = 1,
  kRosvBroadcast = 2,
};

// Encoded frame sizes [bytes]: fixed per type, every one within one 32-byte modem frame.
inline constexpr std::size_t kVehicleStateFrameBytes = 16;
inline constexpr std::size_t kRosvBroadcastFrameBytes = 32;
inline constexpr std::size_t kMaxAcousticFrameBytes = 32;  // DESIGN.md: one 32-byte frame

// Frame size of a message type [bytes]; 0 for a value that is not in the catalogue.
constexpr std::size_t encoded_size(AcousticMessageType type) {
  switch (type) {
    case AcousticMessageType::kVehicleState: return kVehicleStateFrameBytes;
    case AcousticMessageType::kRosvBroadcast: return kRosvBroadcastFrameBytes;
  }
  return 0;
}

AcousticMessageType message_type(const AcousticMessage& message);

// Encodes one message into one frame of encoded_size(type) bytes.
// @throws std::invalid_argument naming the field when a field is not finite or outside its
//   range (see the tables above), or when config.p_W_origin is not finite.
std::vector<std::uint8_t> encode(const VehicleState& message, const CodecConfig& config);
std::vector<std::uint8_t> encode(const RosvBroadcast& message, const CodecConfig& config);
std::vector<std::uint8_t> encode(const AcousticMessage& message, const CodecConfig& config);

// Why a frame was or was not decoded, in the order decode checks them.
enum class DecodeStatus : std::uint8_t {
  kOk,
  kWrongLength,      // empty, truncated or over-long for its type tag
  kUnknownType,      // type tag not in the catalogue
  kBadChecksum,      // CRC mismatch: corrupted in transit
  kFieldOutOfRange,  // a stored step count beyond its field's range
  kReservedBitsSet,  // padding bits not zero
};

std::string_view to_string(DecodeStatus status);

struct DecodeResult {
  DecodeStatus status = DecodeStatus::kWrongLength;
  std::optional<AcousticMessage> message;  // set exactly when status == kOk

  bool ok() const { return status == DecodeStatus::kOk; }
};

// Decodes one frame. Never throws on frame contents: every malformed frame gives
// a DecodeResult without a message and with the reason.
// @throws std::invalid_argument when config.p_W_origin is not finite.
DecodeResult decode(std::span<const std::uint8_t> frame, const CodecConfig& config);

// CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF, no reflection, no final xor; check value
// 0x29B1 for "123456789"). It detects every single-, double- and odd-count bit error and
// every burst up to 16 bits in frames this short.
std::uint16_t crc16_ccitt(std::span<const std::uint8_t> bytes);

}  // namespace shoal
