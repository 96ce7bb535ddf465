// Live stream packets, per frame of the 41-marker AnimFace set (536 bytes): encode, decode
// (header, CRC-32, body), and what the receiver does per datagram (decode + bookkeeping + remap
// to a rig's marker order, here reversed so every marker moves), and packet arrival to posed
// skeleton on loopback: a StreamSender sends a frame, the StreamReceiver's poll() reads it,
// romface_solve poses 21 bones (live head stabilisation on); that one reports p50/p99/max in
// microseconds.
//   build/bench/bench_stream
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

#include "bench_scene.h"
#include "stream_packet.h"
#include "stream_receiver.h"

namespace stream = romface::tools::stream;
using romface::tools::StreamReceiver;
using romface::tools::StreamSender;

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

// Send on loopback -> poll -> solve, timed per frame with the steady clock (from just after the
// send returns to the posed skeleton).
void arrival_to_pose(benchmark::State& state) {
  romface_bench::Scene scene(21, false, true, 1, int(kMarkers) - 8);
  if (scene.markers != kMarkers) {
    state.SkipWithError("scene marker count");
    return;
  }
  std::vector<std::string> order;
  for (std::size_t m = 0; m < scene.markers; ++m) order.emplace_back(romface_rig_marker_name(scene.rig, m));
  StreamReceiver receiver;
  std::string error;
  romface::tools::StreamAddress to;
  StreamSender sender;
  if (!receiver.open("127.0.0.1:0", error) ||
      !romface::tools::parse_stream_address("127.0.0.1:" + std::to_string(receiver.port()), false, to, error) ||
      !sender.open(to, error)) {
    state.SkipWithError(error.c_str());
    return;
  }
  receiver.set_marker_order(order);
  std::vector<uint8_t> packet;
  stream::encode_names(1, order, 120.0, "mm", packet);
  sender.send(packet, error);
  std::vector<std::vector<uint8_t>> frames(64);  // prepared: the sender's encoding is not timed
  for (std::size_t k = 0; k < frames.size(); ++k)
    stream::encode_frame(1, k, 0.0, scene.frames[k].data(), kMarkers, 0, frames[k]);
  std::vector<romface_transform> poses(scene.bones);
  std::vector<double> microseconds;
  microseconds.reserve(1 << 20);
  uint64_t number = 0;
  for (auto _ : state) {
    std::vector<uint8_t>& f = frames[number & 63];
    stream::encode_frame(1, number, double(number) / 120.0, scene.frames[number & 63].data(), kMarkers, 0, f);
    sender.send(f, error);
    const auto t0 = std::chrono::steady_clock::now();
    while (receiver.poll(1) == 0) {
    }
    const auto now = StreamReceiver::Clock::now();
    romface_frame frame{receiver.markers_for_solve(now), receiver.marker_count(), double(number) / 120.0,
                        ROMFACE_FRAME_RAW};
    romface_solve(scene.solvers[0], &frame, poses.data(), poses.size());
    const auto t1 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(poses.data());
    microseconds.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    ++number;
  }
  if (receiver.counters().accepted != number) state.SkipWithError("a frame was dropped");
  std::sort(microseconds.begin(), microseconds.end());
  const auto at = [&](double q) { return microseconds[std::size_t(q * double(microseconds.size() - 1))]; };
  state.counters["p50_us"] = at(0.5);
  state.counters["p99_us"] = at(0.99);
  state.counters["max_us"] = microseconds.back();
}

}  // namespace

BENCHMARK(encode_frame);
BENCHMARK(decode_frame);
BENCHMARK(receive_frame_remapped);
BENCHMARK(crc32_frame);
BENCHMARK(arrival_to_pose)->Iterations(20000);

BENCHMARK_MAIN();
