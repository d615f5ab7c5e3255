#include "shoal/common/acoustic_codec.hpp"

#include <cassert>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <stdexcept>
#include <string>

namespace shoal {
namespace {

// A value stored as a whole number of steps, offset to be non-negative
// (the header's tables, one entry per row kind).
struct QuantisedField {
  int bits;
  double steps_per_unit;  // 1 / resolution
  std::int64_t min_steps;
  std::int64_t max_steps;
  const char* unit;

  constexpr std::uint64_t max_raw() const {
    return static_cast<std::uint64_t>(max_steps - min_steps);
  }
  constexpr bool fits_its_bits() const { return max_raw() < (std::uint64_t{1} << bits); }
};

constexpr int kTagBits = 4;
constexpr std::size_t kCrcBytes = 2;
constexpr int kVehicleSeqBits = 16;
constexpr int kBroadcastSeqBits = 8;
constexpr int kFailsafeStageBits = 2;
constexpr std::uint64_t kMaxFailsafeStage = 2;
constexpr int kPassingSideBits = 2;
constexpr std::uint64_t kMaxPassingSide = 2;
constexpr int kObstacleOrdinalBits = 1;

constexpr QuantisedField kSenderIdField{8, 1.0, 0, 255, ""};
constexpr QuantisedField kObjectPositionField{17, 1000.0, -50'000, 50'000, "m"};       // 1 mm
constexpr QuantisedField kWorldPositionField{22, 1000.0, -2'000'000, 2'000'000, "m"};  // 1 mm
constexpr QuantisedField kVelocityField{14, 1000.0, -8'000, 8'000, "m/s"};             // 1 mm/s
constexpr QuantisedField kTimeField{27, 1000.0, 0, (std::int64_t{1} << 27) - 1, "s"};  // 1 ms

static_assert(kSenderIdField.fits_its_bits());
static_assert(kObjectPositionField.fits_its_bits());
static_assert(kWorldPositionField.fits_its_bits());
static_assert(kVelocityField.fits_its_bits());
static_assert(kTimeField.fits_its_bits());
// The 24 h of mission time the catalogue must cover.
static_assert(kTimeField.max_steps / kTimeField.steps_per_unit >= 24 * 3600.0);

constexpr int kVehicleStateFieldBits = kTagBits + kSenderIdField.bits +
                                       3 * kObjectPositionField.bits + kVehicleSeqBits +
                                       kTimeField.bits;
constexpr int kRosvBroadcastFieldBits = kTagBits + 3 * kWorldPositionField.bits +
                                        3 * kVelocityField.bits + kTimeField.bits +
                                        3 * kWorldPositionField.bits + kTimeField.bits +
                                        kBroadcastSeqBits;

constexpr std::size_t frame_bytes_for(int field_bits) {
  return (static_cast<std::size_t>(field_bits) + 7) / 8 + kCrcBytes;
}
static_assert(frame_bytes_for(kVehicleStateFieldBits) == kVehicleStateFrameBytes);
static_assert(frame_bytes_for(kRosvBroadcastFieldBits) == kRosvBroadcastFrameBytes);
static_assert(kVehicleStateFrameBytes <= kMaxAcousticFrameBytes);
static_assert(kRosvBroadcastFrameBytes <= kMaxAcousticFrameBytes);

constexpr char kAxisNames[] = "xyz";

std::string format_number(double value) {
  std::ostringstream out;
  out << std::setprecision(12) << value;
  return out.str();
}

std::string field_name(std::string_view message, std::string_view field, int axis) {
  std::string name(message);
  name += '.';
  name += field;
  if (axis >= 0) {
    name += '.';
    name += kAxisNames[axis];
  }
  return name;
}

// Packs fields MSB first into a zeroed frame; finish() appends the CRC.
class FrameWriter {
 public:
  explicit FrameWriter(std::size_t frame_bytes) : bytes_(frame_bytes, 0) {}

  void put(std::uint64_t value, int bits) {
    assert(bits == 64 || value < (std::uint64_t{1} << bits));
    for (int i = bits - 1; i >= 0; --i, ++bit_) {
      if ((value >> i) & 1U) bytes_[bit_ / 8] |= static_cast<std::uint8_t>(0x80U >> (bit_ % 8));
    }
  }

  std::vector<std::uint8_t> finish() && {
    const std::size_t payload_bytes = bytes_.size() - kCrcBytes;
    assert(bit_ <= payload_bytes * 8);
    const std::uint16_t crc = crc16_ccitt(std::span(bytes_).first(payload_bytes));
    bytes_[payload_bytes] = static_cast<std::uint8_t>(crc >> 8);
    bytes_[payload_bytes + 1] = static_cast<std::uint8_t>(crc & 0xFFU);
    return std::move(bytes_);
  }

 private:
  std::vector<std::uint8_t> bytes_;
  std::size_t bit_ = 0;
};

// Reads fields MSB first from a frame whose length and CRC are already checked.
class FrameReader {
 public:
  explicit FrameReader(std::span<const std::uint8_t> frame)
      : payload_(frame.first(frame.size() - kCrcBytes)) {}

  std::uint64_t get(int bits) {
    std::uint64_t value = 0;
    for (int i = 0; i < bits; ++i, ++bit_) {
      value = (value << 1) | ((payload_[bit_ / 8] >> (7 - bit_ % 8)) & 1U);
    }
    return value;
  }

  // Step count of a quantised field; marks the frame out of range when beyond it.
  double get_quantised(const QuantisedField& field) {
    const std::uint64_t raw = get(field.bits);
    if (raw > field.max_raw()) in_range_ = false;
    return static_cast<double>(static_cast<std::int64_t>(raw) + field.min_steps) /
           field.steps_per_unit;
  }

  Eigen::Vector3d get_vector(const QuantisedField& field) {
    Eigen::Vector3d v;
    for (int axis = 0; axis < 3; ++axis) v[axis] = get_quantised(field);
    return v;
  }

  bool fields_in_range() const { return in_range_; }
  // The padding bits after the last field are zero.
  bool padding_is_zero() { return get(static_cast<int>(payload_.size() * 8 - bit_)) == 0; }

 private:
  std::span<const std::uint8_t> payload_;
  std::size_t bit_ = 0;
  bool in_range_ = true;
};

// Rounds to whole steps and checks the range; never clamps.
std::uint64_t quantise(double value, const QuantisedField& field, std::string_view message,
                       std::string_view field_label, int axis = -1,
                       std::string_view relative_to = {}) {
  const double steps = std::round(value * field.steps_per_unit);
  // Written so that NaN fails too.
  if (!(steps >= static_cast<double>(field.min_steps) &&
        steps <= static_cast<double>(field.max_steps))) {
    std::string what = "acoustic codec: " + field_name(message, field_label, axis) + " = " +
                       format_number(value);
    if (*field.unit != '\0') what += std::string(" ") + field.unit;
    if (!relative_to.empty()) what += std::string(" ") + std::string(relative_to);
    what += " is outside [" + format_number(field.min_steps / field.steps_per_unit) + ", " +
            format_number(field.max_steps / field.steps_per_unit) + "]";
    if (*field.unit != '\0') what += std::string(" ") + field.unit;
    throw std::invalid_argument(what);
  }
  return static_cast<std::uint64_t>(static_cast<std::int64_t>(steps) - field.min_steps);
}

void put_vector(FrameWriter& writer, const Eigen::Vector3d& v, const QuantisedField& field,
                std::string_view message, std::string_view field_label) {
  for (int axis = 0; axis < 3; ++axis) {
    writer.put(quantise(v[axis], field, message, field_label, axis), field.bits);
  }
}

// World positions travel relative to the scenario origin (DESIGN.md, "Acoustic channel").
void put_world_position(FrameWriter& writer, const Eigen::Vector3d& p_W,
                        const CodecConfig& config, std::string_view message,
                        std::string_view field_label) {
  for (int axis = 0; axis < 3; ++axis) {
    const double p_origin = p_W[axis] - config.p_W_origin[axis];
    writer.put(quantise(p_origin, kWorldPositionField, message, field_label, axis,
                        "(relative to CodecConfig::p_W_origin)"),
               kWorldPositionField.bits);
  }
}

void require_valid(const CodecConfig& config) {
  if (!config.p_W_origin.allFinite()) {
    throw std::invalid_argument("acoustic codec: CodecConfig::p_W_origin must be finite");
  }
}

VehicleState read_vehicle_state(FrameReader& reader) {
  VehicleState m;
  m.sender_id = static_cast<std::uint16_t>(reader.get_quantised(kSenderIdField));
  m.p_obj_V = reader.get_vector(kObjectPositionField);
  m.seq = static_cast<std::uint16_t>(reader.get(kVehicleSeqBits));
  m.t_s = reader.get_quantised(kTimeField);
  m.failsafe_stage = static_cast<std::uint8_t>(reader.get(kFailsafeStageBits));
  m.passing_side = static_cast<std::uint8_t>(reader.get(kPassingSideBits));
  m.obstacle_ordinal = static_cast<std::uint8_t>(reader.get(kObstacleOrdinalBits));
  return m;
}

RosvBroadcast read_rosv_broadcast(FrameReader& reader, const CodecConfig& config) {
  RosvBroadcast m;
  m.p_W_Gd = config.p_W_origin + reader.get_vector(kWorldPositionField);
  m.v_W_Gd = reader.get_vector(kVelocityField);
  m.t_s = reader.get_quantised(kTimeField);
  m.p_W_ref = config.p_W_origin + reader.get_vector(kWorldPositionField);
  m.t_fix_s = reader.get_quantised(kTimeField);
  m.seq = static_cast<std::uint8_t>(reader.get(kBroadcastSeqBits));
  return m;
}

std::optional<AcousticMessageType> type_from_tag(unsigned tag) {
  switch (tag) {
    case static_cast<unsigned>(AcousticMessageType::kVehicleState):
      return AcousticMessageType::kVehicleState;
    case static_cast<unsigned>(AcousticMessageType::kRosvBroadcast):
      return AcousticMessageType::kRosvBroadcast;
    default:
      return std::nullopt;
  }
}

}  // namespace

AcousticMessageType message_type(const AcousticMessage& message) {
  return std::holds_alternative<VehicleState>(message) ? AcousticMessageType::kVehicleState
                                                       : AcousticMessageType::kRosvBroadcast;
}

std::vector<std::uint8_t> encode(const VehicleState& message, const CodecConfig& config) {
  require_valid(config);
  constexpr std::string_view kName = "VehicleState";
  FrameWriter writer(kVehicleStateFrameBytes);
  writer.put(static_cast<std::uint64_t>(AcousticMessageType::kVehicleState), kTagBits);
  writer.put(quantise(message.sender_id, kSenderIdField, kName, "sender_id"),
             kSenderIdField.bits);
  put_vector(writer, message.p_obj_V, kObjectPositionField, kName, "p_obj_V");
  writer.put(message.seq, kVehicleSeqBits);
  writer.put(quantise(message.t_s, kTimeField, kName, "t_s"), kTimeField.bits);
  if (message.failsafe_stage > kMaxFailsafeStage) {
    throw std::invalid_argument("VehicleState.failsafe_stage " + std::to_string(message.failsafe_stage) +
                                " is not a stage (0, 1 or 2)");
  }
  writer.put(message.failsafe_stage, kFailsafeStageBits);
  if (message.passing_side > kMaxPassingSide) {
    throw std::invalid_argument("VehicleState.passing_side " + std::to_string(message.passing_side) +
                                " is not a side (0 none, 1 starboard, 2 port)");
  }
  writer.put(message.passing_side, kPassingSideBits);
  if (message.obstacle_ordinal >= (1U << kObstacleOrdinalBits)) {
    throw std::invalid_argument("VehicleState.obstacle_ordinal " + std::to_string(message.obstacle_ordinal) +
                                " is not 0 or 1 (the ordinal travels mod 2)");
  }
  writer.put(message.obstacle_ordinal, kObstacleOrdinalBits);
  return std::move(writer).finish();
}

std::vector<std::uint8_t> encode(const RosvBroadcast& message, const CodecConfig& config) {
  require_valid(config);
  constexpr std::string_view kName = "RosvBroadcast";
  FrameWriter writer(kRosvBroadcastFrameBytes);
  writer.put(static_cast<std::uint64_t>(AcousticMessageType::kRosvBroadcast), kTagBits);
  put_world_position(writer, message.p_W_Gd, config, kName, "p_W_Gd");
  put_vector(writer, message.v_W_Gd, kVelocityField, kName, "v_W_Gd");
  writer.put(quantise(message.t_s, kTimeField, kName, "t_s"), kTimeField.bits);
  put_world_position(writer, message.p_W_ref, config, kName, "p_W_ref");
  writer.put(quantise(message.t_fix_s, kTimeField, kName, "t_fix_s"), kTimeField.bits);
  writer.put(message.seq, kBroadcastSeqBits);
  return std::move(writer).finish();
}

std::vector<std::uint8_t> encode(const AcousticMessage& message, const CodecConfig& config) {
  return std::visit([&config](const auto& m) { return encode(m, config); }, message);
}

DecodeResult decode(std::span<const std::uint8_t> frame, const CodecConfig& config) {
  require_valid(config);
  if (frame.empty()) return {DecodeStatus::kWrongLength, std::nullopt};
  const std::optional<AcousticMessageType> type = type_from_tag(frame[0] >> (8 - kTagBits));
  if (!type) return {DecodeStatus::kUnknownType, std::nullopt};
  if (frame.size() != encoded_size(*type)) return {DecodeStatus::kWrongLength, std::nullopt};

  const std::size_t payload_bytes = frame.size() - kCrcBytes;
  const auto received_crc = static_cast<std::uint16_t>((frame[payload_bytes] << 8) |
                                                       frame[payload_bytes + 1]);
  if (crc16_ccitt(frame.first(payload_bytes)) != received_crc) {
    return {DecodeStatus::kBadChecksum, std::nullopt};
  }

  FrameReader reader(frame);
  reader.get(kTagBits);
  AcousticMessage message = *type == AcousticMessageType::kVehicleState
                                ? AcousticMessage(read_vehicle_state(reader))
                                : AcousticMessage(read_rosv_broadcast(reader, config));
  if (!reader.fields_in_range()) return {DecodeStatus::kFieldOutOfRange, std::nullopt};
  if (const auto* state = std::get_if<VehicleState>(&message);
      state && (state->failsafe_stage > kMaxFailsafeStage || state->passing_side > kMaxPassingSide)) {
    return {DecodeStatus::kFieldOutOfRange, std::nullopt};
  }
  if (!reader.padding_is_zero()) return {DecodeStatus::kReservedBitsSet, std::nullopt};
  return {DecodeStatus::kOk, std::move(message)};
}

std::string_view to_string(DecodeStatus status) {
  switch (status) {
    case DecodeStatus::kOk: return "ok";
    case DecodeStatus::kWrongLength: return "wrong length";
    case DecodeStatus::kUnknownType: return "unknown message type";
    case DecodeStatus::kBadChecksum: return "bad checksum";
    case DecodeStatus::kFieldOutOfRange: return "field out of range";
    case DecodeStatus::kReservedBitsSet: return "reserved bits set";
  }
  return "invalid DecodeStatus";
}

// Bitwise MSB-first CRC: frames are at most 32 bytes, a table would buy nothing.
std::uint16_t crc16_ccitt(std::span<const std::uint8_t> bytes) {
  std::uint16_t crc = 0xFFFF;
  for (const std::uint8_t byte : bytes) {
    crc = static_cast<std::uint16_t>(crc ^ (byte << 8));
    for (int bit = 0; bit < 8; ++bit) {
      crc = static_cast<std::uint16_t>((crc & 0x8000U) ? (crc << 1) ^ 0x1021U : crc << 1);
    }
  }
  return crc;
}

}  // namespace shoal
