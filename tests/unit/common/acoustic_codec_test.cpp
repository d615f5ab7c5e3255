// The acoustic codec (DESIGN.md, "Acoustic channel"): every message round-trips within its
// stated resolution, fits one 32-byte frame, and every truncated, over-long or corrupted
// frame is rejected with a reason.
#include "shoal/common/acoustic_codec.hpp"

#include <gtest/gtest.h>

#include <bitset>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "test_support.hpp"

namespace shoal {
namespace {

using Frame = std::vector<std::uint8_t>;

// Half a quantum of each field, plus room for the double rounding of origin + offset.
constexpr double kHalfMillimetre = 0.5e-3 + 1e-9;
constexpr double kHalfMillimetrePerSecond = 0.5e-3 + 1e-9;
constexpr double kHalfMillisecond = 0.5e-3 + 1e-9;
// Ranges from the header's tables.
constexpr double kObjectRange_m = 50.0;
constexpr double kWorldRange_m = 2000.0;
constexpr double kVelocityRange_mps = 8.0;
constexpr double kMaxTime_s = 134217.727;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

class AcousticCodecTest : public test::ShoalTest {
 protected:
  // A scenario origin with fractional parts, so that origin handling is exercised.
  CodecConfig config_{Eigen::Vector3d(1234.567, -8765.4321, 12.5)};
  std::mt19937_64 rng_{20160601};

  double uniform(double lo, double hi) { return std::uniform_real_distribution<>(lo, hi)(rng_); }
  Eigen::Vector3d uniform_vector(double half_range) {
    return {uniform(-half_range, half_range), uniform(-half_range, half_range),
            uniform(-half_range, half_range)};
  }
  template <class Int>
  Int uniform_int() {
    return static_cast<Int>(std::uniform_int_distribution<std::uint64_t>(
        0, std::numeric_limits<Int>::max())(rng_));
  }

  VehicleState random_vehicle_state() {
    VehicleState m;
    m.sender_id = std::uniform_int_distribution<std::uint16_t>(0, 255)(rng_);
    m.p_obj_V = uniform_vector(kObjectRange_m);
    m.seq = uniform_int<std::uint16_t>();
    m.t_s = uniform(0.0, kMaxTime_s);
    m.failsafe_stage = std::uniform_int_distribution<int>(0, 2)(rng_) & 0xFF;
    m.passing_side = std::uniform_int_distribution<int>(0, 2)(rng_) & 0xFF;
    m.obstacle_ordinal = std::uniform_int_distribution<int>(0, 1)(rng_) & 0xFF;
    return m;
  }

  RosvBroadcast random_rosv_broadcast() {
    RosvBroadcast m;
    m.p_W_Gd = config_.p_W_origin + uniform_vector(kWorldRange_m);
    m.v_W_Gd = uniform_vector(kVelocityRange_mps);
    m.t_s = uniform(0.0, kMaxTime_s);
    m.p_W_ref = config_.p_W_origin + uniform_vector(kWorldRange_m);
    m.t_fix_s = uniform(0.0, kMaxTime_s);
    m.seq = uniform_int<std::uint8_t>();
    return m;
  }

  // Random frames of both types, with their messages.
  std::vector<std::pair<AcousticMessage, Frame>> random_frames(int per_type) {
    std::vector<std::pair<AcousticMessage, Frame>> frames;
    for (int i = 0; i < per_type; ++i) {
      const VehicleState state = random_vehicle_state();
      frames.emplace_back(state, encode(state, config_));
      const RosvBroadcast broadcast = random_rosv_broadcast();
      frames.emplace_back(broadcast, encode(broadcast, config_));
    }
    return frames;
  }

  VehicleState decode_vehicle_state(const Frame& frame) {
    const DecodeResult result = decode(frame, config_);
    EXPECT_EQ(result.status, DecodeStatus::kOk) << to_string(result.status);
    if (!result.ok() || !std::holds_alternative<VehicleState>(*result.message)) {
      ADD_FAILURE() << "not a VehicleState";
      return {};
    }
    return std::get<VehicleState>(*result.message);
  }

  RosvBroadcast decode_rosv_broadcast(const Frame& frame) {
    const DecodeResult result = decode(frame, config_);
    EXPECT_EQ(result.status, DecodeStatus::kOk) << to_string(result.status);
    if (!result.ok() || !std::holds_alternative<RosvBroadcast>(*result.message)) {
      ADD_FAILURE() << "not a RosvBroadcast";
      return {};
    }
    return std::get<RosvBroadcast>(*result.message);
  }
};

void expect_near(const Eigen::Vector3d& expected, const Eigen::Vector3d& actual,
                 double tolerance, const char* what) {
  for (int axis = 0; axis < 3; ++axis) {
    EXPECT_NEAR(expected[axis], actual[axis], tolerance) << what << " axis " << axis;
  }
}

void expect_round_trip(const VehicleState& sent, const VehicleState& got) {
  EXPECT_EQ(sent.sender_id, got.sender_id);
  expect_near(sent.p_obj_V, got.p_obj_V, kHalfMillimetre, "p_obj_V");
  EXPECT_EQ(sent.seq, got.seq);
  EXPECT_NEAR(sent.t_s, got.t_s, kHalfMillisecond);
  EXPECT_EQ(sent.failsafe_stage, got.failsafe_stage);
  EXPECT_EQ(sent.passing_side, got.passing_side);
  EXPECT_EQ(sent.obstacle_ordinal, got.obstacle_ordinal);
}

void expect_round_trip(const RosvBroadcast& sent, const RosvBroadcast& got) {
  expect_near(sent.p_W_Gd, got.p_W_Gd, kHalfMillimetre, "p_W_Gd");
  expect_near(sent.v_W_Gd, got.v_W_Gd, kHalfMillimetrePerSecond, "v_W_Gd");
  EXPECT_NEAR(sent.t_s, got.t_s, kHalfMillisecond);
  expect_near(sent.p_W_ref, got.p_W_ref, kHalfMillimetre, "p_W_ref");
  EXPECT_NEAR(sent.t_fix_s, got.t_fix_s, kHalfMillisecond);
  EXPECT_EQ(sent.seq, got.seq);
}

// An independent packer for hand-built frames: fields as '0'/'1' text, MSB first.
void append_bits(std::string& bits, std::uint64_t value, int width) {
  bits += std::bitset<64>(value).to_string().substr(64 - width);
}

// Offset-binary raw value of a signed step count.
std::uint64_t to_raw(std::int64_t steps, std::int64_t offset) {
  return static_cast<std::uint64_t>(steps + offset);
}

// Pads the field bits with zeros to payload_bytes, then appends the CRC big-endian.
Frame frame_from_bits(std::string bits, std::size_t payload_bytes) {
  EXPECT_LE(bits.size(), payload_bytes * 8);
  bits.resize(payload_bytes * 8, '0');
  Frame frame(payload_bytes);
  for (std::size_t i = 0; i < bits.size(); ++i) {
    if (bits[i] == '1') frame[i / 8] |= static_cast<std::uint8_t>(0x80U >> (i % 8));
  }
  const std::uint16_t crc = crc16_ccitt(frame);
  frame.push_back(static_cast<std::uint8_t>(crc >> 8));
  frame.push_back(static_cast<std::uint8_t>(crc & 0xFFU));
  return frame;
}

// VehicleState bits with raw (already offset) position steps, as the header's table says.
std::string vehicle_state_bits(std::uint64_t sender, std::uint64_t x, std::uint64_t y,
                               std::uint64_t z, std::uint64_t seq, std::uint64_t t_ms,
                               std::uint64_t failsafe_stage = 0, std::uint64_t passing_side = 0,
                               std::uint64_t obstacle_ordinal = 0) {
  std::string bits;
  append_bits(bits, 1, 4);
  append_bits(bits, sender, 8);
  append_bits(bits, x, 17);
  append_bits(bits, y, 17);
  append_bits(bits, z, 17);
  append_bits(bits, seq, 16);
  append_bits(bits, t_ms, 27);
  append_bits(bits, failsafe_stage, 2);
  append_bits(bits, passing_side, 2);
  append_bits(bits, obstacle_ordinal, 1);
  return bits;
}

TEST_F(AcousticCodecTest, CrcMatchesTheCcittFalseCheckValue) {
  const std::string check = "123456789";
  const Frame bytes(check.begin(), check.end());
  EXPECT_EQ(crc16_ccitt(bytes), 0x29B1);
  EXPECT_EQ(crc16_ccitt({}), 0xFFFF);
}

TEST_F(AcousticCodecTest, EncodedSizesFitOneModemFrame) {
  static_assert(encoded_size(AcousticMessageType::kVehicleState) == kVehicleStateFrameBytes);
  static_assert(encoded_size(AcousticMessageType::kRosvBroadcast) == kRosvBroadcastFrameBytes);
  static_assert(kMaxAcousticFrameBytes == 32);
  static_assert(encoded_size(static_cast<AcousticMessageType>(7)) == 0);
  for (const auto& [message, frame] : random_frames(1000)) {
    ASSERT_LE(frame.size(), kMaxAcousticFrameBytes);
    ASSERT_EQ(frame.size(), encoded_size(message_type(message)));
  }
}

TEST_F(AcousticCodecTest, VehicleStateFrameMatchesTheDocumentedLayout) {
  VehicleState m;
  m.sender_id = 3;
  m.p_obj_V = {1.5, -2.25, 0.001};
  m.seq = 0xBEEF;
  m.t_s = 12.345;
  const Frame expected = frame_from_bits(
      vehicle_state_bits(3, 50'000 + 1'500, 50'000 - 2'250, 50'000 + 1, 0xBEEF, 12'345), 14);
  EXPECT_EQ(encode(m, CodecConfig{}), expected);
  EXPECT_EQ(encode(AcousticMessage(m), CodecConfig{}), expected);
}

// The failsafe stage takes 2 of the 6 bits that were padding: stage 0 leaves the frame as it was.
TEST_F(AcousticCodecTest, VehicleStateCarriesTheFailsafeStageInTwoBits) {
  VehicleState m;
  m.sender_id = 2;
  m.seq = 7;
  m.t_s = 1.0;
  for (std::uint8_t stage : {0, 1, 2}) {
    m.failsafe_stage = stage;
    const Frame expected = frame_from_bits(vehicle_state_bits(2, 50'000, 50'000, 50'000, 7, 1'000, stage), 14);
    ASSERT_EQ(encode(m, CodecConfig{}), expected) << "stage " << int(stage);
    EXPECT_EQ(decode_vehicle_state(expected).failsafe_stage, stage);
  }
  m.failsafe_stage = 3;
  EXPECT_THROW(encode(m, CodecConfig{}), std::invalid_argument);
  const Frame reserved = frame_from_bits(vehicle_state_bits(2, 50'000, 50'000, 50'000, 7, 1'000, 3), 14);
  EXPECT_EQ(decode(reserved, CodecConfig{}).status, DecodeStatus::kFieldOutOfRange);
}

TEST_F(AcousticCodecTest, RosvBroadcastFrameMatchesTheDocumentedLayout) {
  RosvBroadcast m;
  m.p_W_Gd = config_.p_W_origin + Eigen::Vector3d(10.0, -20.0, 5.0);
  m.v_W_Gd = {0.15, 0.0, -0.002};
  m.t_s = 100.02;
  m.p_W_ref = config_.p_W_origin + Eigen::Vector3d(-1999.999, 2000.0, 7.5);
  m.t_fix_s = 99.5;
  m.seq = 200;
  std::string bits;
  append_bits(bits, 2, 4);
  for (std::int64_t mm : {10'000, -20'000, 5'000}) append_bits(bits, to_raw(mm, 2'000'000), 22);
  for (std::int64_t mmps : {150, 0, -2}) append_bits(bits, to_raw(mmps, 8'000), 14);
  append_bits(bits, 100'020, 27);
  for (std::int64_t mm : {-1'999'999, 2'000'000, 7'500}) {
    append_bits(bits, to_raw(mm, 2'000'000), 22);
  }
  append_bits(bits, 99'500, 27);
  append_bits(bits, 200, 8);
  ASSERT_EQ(bits.size(), 240U);  // no padding: the broadcast fills its 32 bytes
  EXPECT_EQ(encode(m, config_), frame_from_bits(bits, 30));
}

TEST_F(AcousticCodecTest, RandomVehicleStatesRoundTripWithinHalfAQuantum) {
  for (int i = 0; i < 20'000; ++i) {
    const VehicleState sent = random_vehicle_state();
    const Frame frame = encode(sent, config_);
    ASSERT_EQ(frame.size(), kVehicleStateFrameBytes);
    expect_round_trip(sent, decode_vehicle_state(frame));
    if (HasFailure()) FAIL() << "message " << i;
  }
}

TEST_F(AcousticCodecTest, RandomRosvBroadcastsRoundTripWithinHalfAQuantum) {
  for (int i = 0; i < 20'000; ++i) {
    const RosvBroadcast sent = random_rosv_broadcast();
    const Frame frame = encode(sent, config_);
    ASSERT_EQ(frame.size(), kRosvBroadcastFrameBytes);
    expect_round_trip(sent, decode_rosv_broadcast(frame));
    if (HasFailure()) FAIL() << "message " << i;
  }
}

TEST_F(AcousticCodecTest, GridValuesRoundTripExactly) {
  VehicleState m;
  m.p_obj_V = {12.345, -0.001, 49.999};
  m.t_s = 86'400.123;  // 24 h of mission time
  const VehicleState got = decode_vehicle_state(encode(m, config_));
  EXPECT_EQ(got.p_obj_V, m.p_obj_V);
  EXPECT_EQ(got.t_s, m.t_s);
}

TEST_F(AcousticCodecTest, BoundaryValuesRoundTrip) {
  for (const double sign : {-1.0, 1.0}) {
    VehicleState state;
    state.sender_id = sign > 0 ? 255 : 0;
    state.p_obj_V = Eigen::Vector3d::Constant(sign * kObjectRange_m);
    state.seq = sign > 0 ? 65535 : 0;
    state.t_s = sign > 0 ? kMaxTime_s : 0.0;
    expect_round_trip(state, decode_vehicle_state(encode(state, config_)));

    RosvBroadcast broadcast;
    broadcast.p_W_Gd = config_.p_W_origin + Eigen::Vector3d::Constant(sign * kWorldRange_m);
    broadcast.v_W_Gd = Eigen::Vector3d::Constant(sign * kVelocityRange_mps);
    broadcast.t_s = sign > 0 ? kMaxTime_s : 0.0;
    broadcast.p_W_ref = config_.p_W_origin - Eigen::Vector3d::Constant(sign * kWorldRange_m);
    broadcast.t_fix_s = sign > 0 ? 0.0 : kMaxTime_s;
    broadcast.seq = sign > 0 ? 255 : 0;
    expect_round_trip(broadcast, decode_rosv_broadcast(encode(broadcast, config_)));
  }
  // Within half a quantum beyond the range rounds onto the range's end.
  VehicleState state;
  state.p_obj_V = {50.0004, -50.0004, 0.0};
  state.t_s = kMaxTime_s + 0.0004;
  const VehicleState got = decode_vehicle_state(encode(state, config_));
  EXPECT_EQ(got.p_obj_V, Eigen::Vector3d(50.0, -50.0, 0.0));
  EXPECT_EQ(got.t_s, kMaxTime_s);
}

TEST_F(AcousticCodecTest, SeqWrapsAround) {
  VehicleState state;
  state.seq = 65535;
  ++state.seq;
  EXPECT_EQ(decode_vehicle_state(encode(state, config_)).seq, 0);
  RosvBroadcast broadcast = random_rosv_broadcast();
  broadcast.seq = 255;
  ++broadcast.seq;
  EXPECT_EQ(decode_rosv_broadcast(encode(broadcast, config_)).seq, 0);
}

TEST_F(AcousticCodecTest, WorldPositionsTravelRelativeToTheOrigin) {
  RosvBroadcast broadcast;
  broadcast.p_W_Gd = config_.p_W_origin + Eigen::Vector3d(1999.0, 0.0, 0.0);
  broadcast.p_W_ref = config_.p_W_origin;
  // Within range of config_'s origin, not of the world origin.
  EXPECT_THROW(encode(broadcast, CodecConfig{}), std::invalid_argument);
  const Frame frame = encode(broadcast, config_);
  expect_round_trip(broadcast, decode_rosv_broadcast(frame));
  // The same frame read with another origin is shifted by the difference of the origins.
  const CodecConfig shifted{config_.p_W_origin + Eigen::Vector3d(1.0, 2.0, 3.0)};
  const DecodeResult result = decode(frame, shifted);
  ASSERT_TRUE(result.ok());
  expect_near(broadcast.p_W_Gd + Eigen::Vector3d(1.0, 2.0, 3.0),
              std::get<RosvBroadcast>(*result.message).p_W_Gd, 1e-9, "p_W_Gd");
}

// encode throws std::invalid_argument whose message names the field.
#define EXPECT_THROWS_NAMING(statement, field)                                   \
  do {                                                                           \
    try {                                                                        \
      statement;                                                                 \
      ADD_FAILURE() << #statement " did not throw";                              \
    } catch (const std::invalid_argument& e) {                                   \
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos)            \
          << "message '" << e.what() << "' does not name " << field;             \
    }                                                                            \
  } while (false)

TEST_F(AcousticCodecTest, OutOfRangeVehicleStateFieldsThrowNamingTheField) {
  const char* axes[] = {"VehicleState.p_obj_V.x", "VehicleState.p_obj_V.y",
                        "VehicleState.p_obj_V.z"};
  for (int axis = 0; axis < 3; ++axis) {
    for (const double bad : {50.0006, -50.0006, 1e300, kNaN, kInf, -kInf}) {
      VehicleState m;
      m.p_obj_V[axis] = bad;
      EXPECT_THROWS_NAMING(encode(m, config_), axes[axis]);
    }
  }
  for (const double bad : {-0.0006, kMaxTime_s + 0.0006, kNaN, kInf}) {
    VehicleState m;
    m.t_s = bad;
    EXPECT_THROWS_NAMING(encode(m, config_), "VehicleState.t_s");
  }
  VehicleState m;
  m.sender_id = 256;
  EXPECT_THROWS_NAMING(encode(m, config_), "VehicleState.sender_id");
}

TEST_F(AcousticCodecTest, OutOfRangeRosvBroadcastFieldsThrowNamingTheField) {
  const RosvBroadcast valid = random_rosv_broadcast();
  const char* axis_names[] = {".x", ".y", ".z"};
  for (int axis = 0; axis < 3; ++axis) {
    const std::string suffix = axis_names[axis];
    for (const double bad : {kWorldRange_m + 0.0006, -kWorldRange_m - 0.0006, kNaN, kInf}) {
      RosvBroadcast m = valid;
      m.p_W_Gd[axis] = config_.p_W_origin[axis] + bad;
      EXPECT_THROWS_NAMING(encode(m, config_), "RosvBroadcast.p_W_Gd" + suffix);
      m = valid;
      m.p_W_ref[axis] = config_.p_W_origin[axis] + bad;
      EXPECT_THROWS_NAMING(encode(m, config_), "RosvBroadcast.p_W_ref" + suffix);
    }
    for (const double bad : {kVelocityRange_mps + 0.0006, -kVelocityRange_mps - 0.0006, kNaN}) {
      RosvBroadcast m = valid;
      m.v_W_Gd[axis] = bad;
      EXPECT_THROWS_NAMING(encode(m, config_), "RosvBroadcast.v_W_Gd" + suffix);
    }
  }
  for (const double bad : {-1.0, kMaxTime_s + 0.0006, kNaN}) {
    RosvBroadcast m = valid;
    m.t_s = bad;
    EXPECT_THROWS_NAMING(encode(m, config_), "RosvBroadcast.t_s");
    m = valid;
    m.t_fix_s = bad;
    EXPECT_THROWS_NAMING(encode(m, config_), "RosvBroadcast.t_fix_s");
  }
}

TEST_F(AcousticCodecTest, NonFiniteOriginThrows) {
  const CodecConfig bad{Eigen::Vector3d(0.0, kNaN, 0.0)};
  EXPECT_THROWS_NAMING(encode(VehicleState{}, bad), "p_W_origin");
  EXPECT_THROWS_NAMING(encode(RosvBroadcast{}, bad), "p_W_origin");
  const Frame frame = encode(VehicleState{}, config_);
  EXPECT_THROWS_NAMING(decode(frame, bad), "p_W_origin");
}

TEST_F(AcousticCodecTest, EveryTruncationIsRejected) {
  for (const auto& [message, frame] : random_frames(200)) {
    for (std::size_t length = 0; length < frame.size(); ++length) {
      const DecodeResult result = decode(std::span(frame).first(length), config_);
      ASSERT_EQ(result.status, DecodeStatus::kWrongLength) << "length " << length;
      ASSERT_FALSE(result.message);
    }
  }
}

TEST_F(AcousticCodecTest, OverLongFramesAreRejected) {
  for (auto [message, frame] : random_frames(200)) {
    // Up to a padded 64-byte Nanomodem message, with random or zero filler.
    const bool zero_fill = std::bernoulli_distribution(0.5)(rng_);
    while (frame.size() < 64) {
      frame.push_back(zero_fill ? 0 : uniform_int<std::uint8_t>());
      const DecodeResult result = decode(frame, config_);
      ASSERT_EQ(result.status, DecodeStatus::kWrongLength) << "length " << frame.size();
      ASSERT_FALSE(result.message);
    }
  }
}

TEST_F(AcousticCodecTest, EverySingleBitFlipIsRejected) {
  for (const auto& [message, frame] : random_frames(200)) {
    for (std::size_t bit = 0; bit < frame.size() * 8; ++bit) {
      Frame corrupted = frame;
      corrupted[bit / 8] ^= static_cast<std::uint8_t>(0x80U >> (bit % 8));
      const DecodeResult result = decode(corrupted, config_);
      ASSERT_FALSE(result.message) << "bit " << bit;
      // The tag is the first 4 bits; no single flip turns one known tag into another.
      ASSERT_EQ(result.status, bit < 4 ? DecodeStatus::kUnknownType : DecodeStatus::kBadChecksum)
          << "bit " << bit;
    }
  }
}

TEST_F(AcousticCodecTest, EveryDoubleBitFlipIsRejected) {
  for (const auto& [message, frame] : random_frames(5)) {
    const std::size_t bits = frame.size() * 8;
    for (std::size_t first = 0; first < bits; ++first) {
      for (std::size_t second = first + 1; second < bits; ++second) {
        Frame corrupted = frame;
        corrupted[first / 8] ^= static_cast<std::uint8_t>(0x80U >> (first % 8));
        corrupted[second / 8] ^= static_cast<std::uint8_t>(0x80U >> (second % 8));
        const DecodeResult result = decode(corrupted, config_);
        ASSERT_FALSE(result.message) << "bits " << first << ", " << second;
        ASSERT_NE(result.status, DecodeStatus::kOk);
      }
    }
  }
}

TEST_F(AcousticCodecTest, OutOfRangeStepCountsAreRejectedOnDecode) {
  constexpr std::uint64_t kZero = 50'000;  // raw steps of 0 m
  // The ends of the range decode; one step beyond does not, even with a valid CRC.
  const VehicleState ends =
      decode_vehicle_state(frame_from_bits(vehicle_state_bits(1, 0, 100'000, kZero, 7, 0), 14));
  EXPECT_EQ(ends.p_obj_V, Eigen::Vector3d(-50.0, 50.0, 0.0));
  for (const std::uint64_t beyond : {100'001U, (1U << 17) - 1}) {
    const DecodeResult result =
        decode(frame_from_bits(vehicle_state_bits(1, kZero, kZero, beyond, 7, 0), 14), config_);
    EXPECT_EQ(result.status, DecodeStatus::kFieldOutOfRange);
    EXPECT_FALSE(result.message);
  }
  std::string bits;
  append_bits(bits, 2, 4);
  for (int axis = 0; axis < 3; ++axis) append_bits(bits, 2'000'000, 22);
  append_bits(bits, 8'000, 14);
  append_bits(bits, 16'001, 14);  // v_W_Gd.y one step beyond +8 m/s
  append_bits(bits, 8'000, 14);
  bits.resize(240, '0');
  const DecodeResult result = decode(frame_from_bits(bits, 30), config_);
  EXPECT_EQ(result.status, DecodeStatus::kFieldOutOfRange);
  EXPECT_FALSE(result.message);
}

// The passing side and its obstacle's ordinal take 3 of the 4 bits that were padding (issue 28):
// side 0 and ordinal 0 leave the frame as it was; side 3 is out of range, like stage 3.
TEST_F(AcousticCodecTest, VehicleStateCarriesThePassingSideAndItsObstacleOrdinal) {
  VehicleState m;
  m.sender_id = 4;
  m.seq = 9;
  m.t_s = 2.0;
  for (std::uint8_t side : {0, 1, 2}) {
    for (std::uint8_t ordinal : {0, 1}) {
      m.passing_side = side;
      m.obstacle_ordinal = ordinal;
      const Frame expected =
          frame_from_bits(vehicle_state_bits(4, 50'000, 50'000, 50'000, 9, 2'000, 0, side, ordinal), 14);
      ASSERT_EQ(encode(m, CodecConfig{}), expected) << "side " << int(side) << ", ordinal " << int(ordinal);
      const VehicleState got = decode_vehicle_state(expected);
      EXPECT_EQ(got.passing_side, side);
      EXPECT_EQ(got.obstacle_ordinal, ordinal);
    }
  }
  m.passing_side = 3;
  EXPECT_THROW(encode(m, CodecConfig{}), std::invalid_argument);
  m.passing_side = 1;
  m.obstacle_ordinal = 2;
  EXPECT_THROW(encode(m, CodecConfig{}), std::invalid_argument);
  const Frame side_3 = frame_from_bits(vehicle_state_bits(4, 50'000, 50'000, 50'000, 9, 2'000, 0, 3, 0), 14);
  EXPECT_EQ(decode(side_3, CodecConfig{}).status, DecodeStatus::kFieldOutOfRange);
}

TEST_F(AcousticCodecTest, NonZeroPaddingIsRejected) {
  std::string bits = vehicle_state_bits(1, 0, 0, 0, 0, 0);
  ASSERT_EQ(bits.size(), 111U);
  bits += "1";
  const DecodeResult result = decode(frame_from_bits(bits, 14), config_);
  EXPECT_EQ(result.status, DecodeStatus::kReservedBitsSet);
  EXPECT_FALSE(result.message);
}

TEST_F(AcousticCodecTest, UnknownTagsAreRejected) {
  Frame frame = encode(random_vehicle_state(), config_);
  for (std::uint8_t tag = 0; tag < 16; ++tag) {
    if (tag == 1 || tag == 2) continue;
    frame[0] = static_cast<std::uint8_t>((tag << 4) | (frame[0] & 0x0FU));
    EXPECT_EQ(decode(frame, config_).status, DecodeStatus::kUnknownType) << int{tag};
  }
  // A known tag on a frame of the other type's length is a wrong length.
  frame[0] = static_cast<std::uint8_t>((2U << 4) | (frame[0] & 0x0FU));
  EXPECT_EQ(decode(frame, config_).status, DecodeStatus::kWrongLength);
}

// Garbage never crashes the decoder; it decodes only when its CRC matches, and whatever
// decodes is canonical: re-encoding gives the same bytes.
TEST_F(AcousticCodecTest, RandomGarbageIsRejectedOrDecodesOnlyWithAMatchingChecksum) {
  int decoded = 0;
  for (int i = 0; i < 200'000; ++i) {
    Frame frame(std::uniform_int_distribution<std::size_t>(0, 40)(rng_));
    for (auto& byte : frame) byte = uniform_int<std::uint8_t>();
    // Half the frames get a known tag, the right length and a valid CRC over random fields.
    if (i % 2 == 1) {
      const bool vehicle = i % 4 == 1;
      frame.resize(vehicle ? kVehicleStateFrameBytes : kRosvBroadcastFrameBytes);
      frame[0] = static_cast<std::uint8_t>(((vehicle ? 1U : 2U) << 4) | (frame[0] & 0x0FU));
      const std::uint16_t crc = crc16_ccitt(std::span(frame).first(frame.size() - 2));
      frame[frame.size() - 2] = static_cast<std::uint8_t>(crc >> 8);
      frame[frame.size() - 1] = static_cast<std::uint8_t>(crc & 0xFFU);
    }
    const DecodeResult result = decode(frame, config_);
    ASSERT_EQ(result.ok(), result.message.has_value());
    ASSERT_NE(to_string(result.status), "invalid DecodeStatus");
    if (i % 2 == 1) {
      ASSERT_TRUE(result.status == DecodeStatus::kOk ||
                  result.status == DecodeStatus::kFieldOutOfRange ||
                  result.status == DecodeStatus::kReservedBitsSet)
          << to_string(result.status);
    }
    if (result.ok()) {
      ++decoded;
      ASSERT_EQ(crc16_ccitt(frame), 0) << "decoded a frame whose CRC does not match";
      ASSERT_EQ(encode(*result.message, config_), frame);
    }
  }
  EXPECT_GT(decoded, 10'000);  // the accepting path was exercised
}

}  // namespace
}  // namespace shoal
