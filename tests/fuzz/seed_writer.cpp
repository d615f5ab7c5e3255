// shoal-fuzz-seeds <dir>: writes the binary half of the seed corpus (tests/fuzz/corpus/) from
// the real encoders, so that the seeds are frames and samples the swarm itself sends:
//   <dir>/modem_frame/  acoustic_codec.hpp frames, both message types
//   <dir>/dds_sample/   one serialized sample per lockstep type (dds_sample.hpp), type byte first
// The output is deterministic; the fuzz.seeds_current test checks that the committed corpus is
// what this writes today, so a change to the codec or the IDL cannot leave stale seeds behind.
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <type_traits>
#include <vector>

#include <dds/ddsi/ddsi_cdrstream.h>

#include "dds_sample.hpp"
#include "shoal/common/acoustic_codec.hpp"

namespace {

void write_file(const std::filesystem::path& path, const std::uint8_t* data, std::size_t size) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  if (!out.flush()) {
    std::fprintf(stderr, "shoal-fuzz-seeds: cannot write %s\n", path.c_str());
    std::exit(1);
  }
}

void write_frames(const std::filesystem::path& dir) {
  shoal::CodecConfig config;
  config.p_W_origin = Eigen::Vector3d(12.5, -40.0, 3.0);  // as modem_frame_fuzz.cpp
  const shoal::AcousticMessage messages[] = {
      shoal::VehicleState{.sender_id = 3, .p_obj_V = {1.25, -0.75, 0.1}, .seq = 412, .t_s = 41.2, .failsafe_stage = 0},
      shoal::VehicleState{.sender_id = 255, .p_obj_V = {-50.0, 50.0, 0.0}, .seq = 65535, .t_s = 134217.727, .failsafe_stage = 2,
                          .passing_side = 2, .obstacle_ordinal = 1},
      shoal::RosvBroadcast{.p_W_Gd = {30.0, -12.0, -20.0}, .v_W_Gd = {0.2, 0.0, 0.0}, .t_s = 60.0,
                           .p_W_ref = {28.5, -11.0, -19.5}, .t_fix_s = 58.0, .seq = 7},
  };
  int n = 0;
  for (const auto& message : messages) {
    const std::vector<std::uint8_t> frame = shoal::encode(message, config);
    write_file(dir / ("seed-" + std::to_string(n++) + ".bin"), frame.data(), frame.size());
  }
}

// A sequence of n elements made by make(), in memory the sample frees with
// dds_stream_free_sample (each element its own: frames own their payload).
template <class Seq, class Make>
void fill_with(Seq& seq, std::uint32_t n, Make make) {
  using T = std::remove_pointer_t<decltype(seq._buffer)>;
  seq._buffer = static_cast<T*>(dds_alloc(sizeof(T) * n));
  for (std::uint32_t i = 0; i < n; ++i) seq._buffer[i] = make();
  seq._length = seq._maximum = n;
  seq._release = true;
}
template <class Seq, class T>
void fill(Seq& seq, std::uint32_t n, T value) {
  fill_with(seq, n, [&] { return value; });
}

shoal_msg_ModemFrame frame_of(std::uint16_t src) {
  shoal_msg_ModemFrame frame{};
  frame.src = src;
  frame.dst = shoal_msg_BROADCAST;
  frame.seq = 9;
  fill(frame.payload, 16, std::uint8_t{0x5a});
  return frame;
}

void write_sample(const std::filesystem::path& dir, std::size_t type, void* sample) {
  const dds_topic_descriptor_t& descriptor = *shoal::fuzz::kSampleTypes[type].descriptor;
  dds_ostream_t stream;
  dds_ostream_init(&stream, 0, shoal::fuzz::kXcdrVersion);
  dds_stream_write(&stream, static_cast<const char*>(sample), descriptor.m_ops);
  std::vector<std::uint8_t> bytes{static_cast<std::uint8_t>(type)};
  bytes.insert(bytes.end(), stream.m_buffer, stream.m_buffer + stream.m_index);
  dds_ostream_fini(&stream);
  write_file(dir / (std::string("seed-") + shoal::fuzz::kSampleTypes[type].name + ".bin"), bytes.data(), bytes.size());
  dds_stream_free_sample(sample, descriptor.m_ops);
}

void write_samples(const std::filesystem::path& dir) {
  shoal_msg_AgentOutput output{};
  output.id = 2;
  output.k = 120;
  fill(output.thrust, 8, 12.5);
  fill(output.joint_velocity, shoal_msg_ARM_JOINTS, 0.01);
  fill_with(output.frames, 1, [] { return frame_of(2); });
  fill(output.diag.peers, 2, shoal_msg_PeerEstimate{.id = 1, .p_obj = {1, 0, 0}, .d_W = {0.5, 0.5, 0}, .age = 2.0});
  output.diag.thrust_scale = 1.0;
  output.diag.failsafe_peer = shoal_msg_NO_PRODUCER;
  write_sample(dir, 0, &output);

  shoal_msg_ModemTransmission transmission{};
  transmission.src = 2;
  transmission.k = 120;
  fill_with(transmission.frames, 1, [] { return frame_of(2); });
  write_sample(dir, 1, &transmission);

  shoal_msg_SensorFrame sensors{};
  sensors.vehicle = 1;
  sensors.k = 120;
  sensors.t = 12.0;
  sensors.imu_fresh = true;
  sensors.rpy_W_V[2] = 0.3;
  fill(sensors.p_V_obs, 6, 1.5);
  write_sample(dir, 2, &sensors);

  shoal_msg_RosvSensors rosv{};
  rosv.k = 120;
  rosv.t = 12.0;
  write_sample(dir, 3, &rosv);

  shoal_msg_ModemDeliveries deliveries{};
  deliveries.dst = 1;
  deliveries.k = 120;
  fill_with(deliveries.deliveries, 2, [] { return shoal_msg_Delivery{.frame = frame_of(3), .t_tx = 11.0, .t_rx = 11.6}; });
  write_sample(dir, 4, &deliveries);

  shoal_msg_GroundTruth truth{};
  truth.k = 120;
  truth.t = 12.0;
  fill(truth.live, 4, std::uint16_t{1});
  fill(truth.transmitted, 1, std::uint16_t{2});
  fill(truth.bodies, 3, shoal_msg_BodyState{.kind = shoal_msg_BODY_VEHICLE, .id = 1, .p_W = {1, 2, -20}, .q_W = {1, 0, 0, 0}, .v_W = {}, .w_W = {}});
  write_sample(dir, 5, &truth);

  shoal_msg_Tick tick{};
  tick.k = 120;
  tick.t = 12.0;
  fill(tick.live, 4, std::uint16_t{1});
  write_sample(dir, 6, &tick);

  shoal_msg_ProcessExit exit{};
  std::strcpy(exit.process, "vehicle-2");
  exit.pid = 4242;
  exit.exit_code = -1;
  exit.signal = 9;
  write_sample(dir, 7, &exit);

  shoal_msg_FaultEvent event{};
  event.fault_id = 3;
  event.k = 120;
  event.kind = shoal_msg_FAULT_CUT_LINK;
  event.active = true;
  std::strcpy(event.description, "cut_link 1 -> 2");
  event.reporter = shoal_msg_NO_PRODUCER;
  write_sample(dir, 8, &event);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: shoal-fuzz-seeds <corpus dir>\n");
    return 2;
  }
  const std::filesystem::path root(argv[1]);
  std::filesystem::create_directories(root / "modem_frame");
  std::filesystem::create_directories(root / "dds_sample");
  write_frames(root / "modem_frame");
  write_samples(root / "dds_sample");
  return 0;
}
