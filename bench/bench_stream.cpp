// Live stream packets, per frame of the 41-marker AnimFace set (536 bytes): encode, decode
// (header, CRC-32, body), and what the receiver does per datagram (decode + bookkeeping + remap
// to a rig's marker order, here reversed so every marker moves). No sockets: the syscall and
// loopback costs are in tests/tools/stream_latency.cpp.
#include <benchmark/benchmark.h>

#include <cstdint>
#include <string>
#include <vector>

#include "stream_packet.h"
#include "stream_receiver.h"

namespace stream = romface::tools::stream;
using romface::tools::StreamReceiver;

namespace {

constexpr std::size_t kMarkers = 41;

std::vector<std::string> marker_names() {
  std::vector<std::string> names;
  for (std::size_t m = 0; m < kMarkers; ++m) names.push_back("AnimFace_Marker_" + std::to_string(m));
  return names;
}

std::vector<float> marker_values() {
  std::vector<float> xyz(kMarkers * 3);
  for (std::size_t i = 0; i < xyz.size(); ++i) xyz[i] = 100.0f + 0.37f * float(i);
  return xyz;
}

void encode_frame(benchmark::State& state) {
  const std::vector<float> xyz = marker_values();
  std::vector<uint8_t> packet(stream::frame_packet_size(kMarkers));
  uint64_t number = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(stream::encode_frame(1, number++, 0.5, xyz.data(), kMarkers, 0, packet.data(), packet.size()));
    benchmark::ClobberMemory();
  }
  state.SetBytesProcessed(int64_t(state.iterations()) * int64_t(packet.size()));
}

void decode_frame(benchmark::State& state) {
  const std::vector<float> xyz = marker_values();
  std::vector<uint8_t> packet;
  stream::encode_frame(1, 7, 0.5, xyz.data(), kMarkers, 0, packet);
  std::vector<float> out(kMarkers * 3);
  for (auto _ : state) {
    stream::Packet p;
    if (stream::decode_packet(packet.data(), packet.size(), p) != stream::DecodeStatus::ok) {
      state.SkipWithError("decode failed");
      break;
    }
    p.frame.copy_markers(out.data());
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.SetBytesProcessed(int64_t(state.iterations()) * int64_t(packet.size()));
}

// The receiver's per-datagram work: decode, session and frame-number checks, remap. Two sessions
// of 1,024 prepared frames each take turns (a NAMES packet switches between them, so numbering
// restarts and every frame is accepted); the rebind every 1,024 frames adds a few ns a frame.
void receive_frame_remapped(benchmark::State& state) {
  const std::vector<std::string> names = marker_names();
  const std::vector<std::string> rig_order(names.rbegin(), names.rend());
  StreamReceiver receiver;
  receiver.set_marker_order(rig_order);
  constexpr std::size_t kRing = 1024;
  const std::vector<float> xyz = marker_values();
  std::vector<uint8_t> names_packet[2];
  std::vector<std::vector<uint8_t>> frames[2];
  for (uint32_t s = 0; s < 2; ++s) {
    stream::encode_names(s + 1, names, 60.0, "mm", names_packet[s]);
    frames[s].resize(kRing);
    for (std::size_t i = 0; i < kRing; ++i) stream::encode_frame(s + 1, i, 0.0, xyz.data(), kMarkers, 0, frames[s][i]);
  }
  const StreamReceiver::Clock::time_point now = StreamReceiver::Clock::now();
  uint64_t count = 0;
  for (auto _ : state) {
    const std::size_t s = (count / kRing) % 2, i = count % kRing;
    if (i == 0) receiver.process_datagram(names_packet[s].data(), names_packet[s].size(), now);
    receiver.process_datagram(frames[s][i].data(), frames[s][i].size(), now);
    benchmark::DoNotOptimize(receiver.latest().markers.data());
    ++count;
  }
  if (receiver.counters().accepted != count) state.SkipWithError("a frame was not accepted");
  state.counters["matched"] = double(receiver.matched_marker_count());
}

void crc32_frame(benchmark::State& state) {
  std::vector<uint8_t> bytes(stream::frame_packet_size(kMarkers) - stream::kCrcSize, 0x5A);
  for (auto _ : state) benchmark::DoNotOptimize(stream::crc32(bytes.data(), bytes.size()));
  state.SetBytesProcessed(int64_t(state.iterations()) * int64_t(bytes.size()));
}

}  // namespace

BENCHMARK(encode_frame);
BENCHMARK(decode_frame);
BENCHMARK(receive_frame_remapped);
BENCHMARK(crc32_frame);

BENCHMARK_MAIN();
