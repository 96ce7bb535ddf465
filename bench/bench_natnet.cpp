// NatNet, per frame of a 41-marker face (NatNet 4.1 with the labeled-marker list, 1.7 kB):
// decode alone, the client's per-datagram work (decode, checks, occlusion, remap to a rig's
// order), and packet arrival to posed skeleton on loopback: the replay server sends a frame from
// its data socket, the client's poll() reads and decodes it, romface_solve poses 21 bones
// (live head stabilisation on). The last one reports p50/p99/max in microseconds.
//   build/bench/bench_natnet
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <string>
#include <vector>

#include "bench_scene.h"
#include "natnet_client.h"
#include "natnet_server.h"

namespace natnet = romface::tools::natnet;
using romface::tools::NatNetClient;
using romface::tools::NatNetServer;

namespace {

constexpr std::size_t kMarkers = 41;
constexpr uint32_t kLoopback = 0x7F000001;

std::vector<std::string> names() {
  std::vector<std::string> out;
  for (std::size_t m = 0; m < kMarkers; ++m) out.push_back("m" + std::to_string(m));
  return out;
}

std::vector<float> metres() {
  std::vector<float> xyz(kMarkers * 3);
  for (std::size_t i = 0; i < xyz.size(); ++i) xyz[i] = 0.1f + 0.00037f * float(i);
  return xyz;
}

// A 4.1 frame as the replay server writes it: marker set, asset, labeled list.
std::vector<uint8_t> frame_datagram(int32_t number) {
  const std::vector<float> xyz = metres();
  natnet::FrameContent f;
  f.frame_number = number;
  f.marker_sets.push_back({"Face", xyz.data(), kMarkers});
  natnet::AssetData asset;
  asset.id = 1;
  for (std::size_t i = 0; i < kMarkers; ++i) {
    natnet::AssetMarkerData m;
    m.id = int32_t(i + 1);
    asset.markers.push_back(m);
    natnet::LabeledMarker l;
    l.id = int32_t((1u << 16) | uint32_t(i + 1));
    l.params = natnet::kMarkerModelSolved | natnet::kMarkerHasModel;
    f.labeled.push_back(l);
  }
  f.assets.push_back(asset);
  std::vector<uint8_t> d;
  natnet::encode_frame(f, natnet::Layout::v4_1, d);
  return d;
}

void decode_frame(benchmark::State& state) {
  const std::vector<uint8_t> d = frame_datagram(7);
  for (auto _ : state) {
    natnet::Header h;
    const uint8_t* p = nullptr;
    natnet::FrameView f;
    if (natnet::decode_header(d.data(), d.size(), h, p) != natnet::DecodeStatus::ok ||
        natnet::decode_frame(p, h.payload_size, natnet::Layout::v4_1, f) != natnet::DecodeStatus::ok) {
      state.SkipWithError("decode failed");
      break;
    }
    natnet::MarkerSetView set;
    f.find_marker_set("Face", set);
    benchmark::DoNotOptimize(set.xyz);
  }
  state.SetItemsProcessed(int64_t(state.iterations()));  // packets per second
  state.SetBytesProcessed(int64_t(state.iterations()) * int64_t(d.size()));
}

// The client's per-datagram work, rig order reversed so every marker moves.
void client_frame(benchmark::State& state) {
  NatNetClient client;
  romface::tools::NatNetClientOptions o;
  o.server = "127.0.0.1";
  client.set_server_for_testing(o);
  std::vector<std::string> order = names();
  std::reverse(order.begin(), order.end());
  client.set_marker_order(order);
  client.set_output_units_metres(0.001);
  natnet::ServerInfo info;
  info.application = "bench";
  info.natnet_version = {4, 1, 0, 0};
  std::vector<uint8_t> d;
  natnet::encode_server_info(info, d);
  const auto now = NatNetClient::Clock::now();
  client.process_datagram(d.data(), d.size(), kLoopback, now);
  natnet::ModelDefinitions models;
  models.marker_sets.push_back({"Face", names()});
  natnet::AssetDescription asset;
  asset.name = "Face";
  asset.id = 1;
  for (std::size_t i = 0; i < kMarkers; ++i) asset.markers.push_back({"m" + std::to_string(i), int32_t(i + 1), {0, 0, 0}, 0, 0});
  models.assets.push_back(asset);
  natnet::encode_model_definitions(models, natnet::Layout::v4_1, d);
  client.process_datagram(d.data(), d.size(), kLoopback, now);
  constexpr int32_t kRing = 1024;
  std::vector<std::vector<uint8_t>> frames;
  for (int32_t i = 0; i < kRing; ++i) frames.push_back(frame_datagram(i * 1000));  // restarts each lap
  std::size_t i = 0;
  for (auto _ : state) {
    const std::vector<uint8_t>& f = frames[i++ % kRing];
    client.process_datagram(f.data(), f.size(), kLoopback, now);
    benchmark::DoNotOptimize(client.latest().markers.data());
  }
  if (client.counters().frames != uint64_t(state.iterations())) state.SkipWithError("a frame was dropped");
  state.SetItemsProcessed(int64_t(state.iterations()));
}

// Send on loopback -> poll -> solve, timed per frame with the steady clock.
void arrival_to_pose(benchmark::State& state) {
  romface_bench::Scene scene(21, false, true, 1, int(kMarkers) - 8);
  if (scene.markers != kMarkers) {
    state.SkipWithError("scene marker count");
    return;
  }
  romface::tools::NatNetServerOptions so;
  so.command_port = 0;
  so.data_port = 0;
  so.marker_names = names();
  so.frame_rate = 120.0f;
  NatNetServer server;
  std::string error;
  if (!server.open(so, error)) {
    state.SkipWithError(error.c_str());
    return;
  }
  NatNetClient client;
  romface::tools::NatNetClientOptions o;
  o.server = "127.0.0.1:" + std::to_string(server.command_port());
  client.open(o, error);
  std::vector<std::string> order;
  for (std::size_t m = 0; m < scene.markers; ++m) order.emplace_back(romface_rig_marker_name(scene.rig, m));
  client.set_marker_order(order);
  client.set_output_units_metres(0.001);  // the scene's profile is in millimetres
  for (int i = 0; i < 20000 && client.state() != romface::tools::NatNetState::streaming; ++i) {
    server.poll();
    client.poll();
  }
  if (client.state() != romface::tools::NatNetState::streaming) {
    state.SkipWithError("no NatNet handshake");
    return;
  }
  std::vector<romface_transform> poses(scene.bones);
  std::vector<float> frame_metres(kMarkers * 3);
  std::vector<double> microseconds;
  microseconds.reserve(1 << 20);
  int32_t number = 0;
  double time = 0.0;
  for (auto _ : state) {
    const std::vector<float>& mm = scene.frames[std::size_t(number) & 63];
    for (std::size_t k = 0; k < mm.size(); ++k) frame_metres[k] = mm[k] * 0.001f;
    server.send_frame(number++, time, frame_metres.data(), error);
    const auto t0 = std::chrono::steady_clock::now();
    while (client.poll(NatNetClient::Clock::now()) == 0) {
    }
    romface_frame frame{client.latest().markers.data(), client.marker_count(), time, ROMFACE_FRAME_RAW};
    romface_solve(scene.solvers[0], &frame, poses.data(), poses.size());
    const auto t1 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(poses.data());
    microseconds.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    time += 1.0 / 120.0;
    if ((number & 255) == 0) server.poll();  // keep-alives
  }
  std::sort(microseconds.begin(), microseconds.end());
  const auto at = [&](double q) { return microseconds[std::size_t(q * double(microseconds.size() - 1))]; };
  state.counters["p50_us"] = at(0.5);
  state.counters["p99_us"] = at(0.99);
  state.counters["max_us"] = microseconds.back();
  state.counters["dropped"] = double(client.counters().dropped);
}

}  // namespace

BENCHMARK(decode_frame);
BENCHMARK(client_frame);
BENCHMARK(arrival_to_pose)->Iterations(20000);

BENCHMARK_MAIN();
