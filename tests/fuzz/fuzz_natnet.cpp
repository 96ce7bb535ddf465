// libFuzzer target: NatNet packets (editor_tools/io/natnet_packet.h) and the client's handling
// of a datagram sequence (natnet_client.h). Input: byte 0 picks the bitstream (3.0, 3.1, 4.0,
// 4.1); the rest is read two ways:
//  1. as one datagram: header, then the payload as a frame, model definitions and server info in
//     every layout (the decoders must never read outside it; a frame that decodes as 3.x decodes
//     as 4.0 without the precision timestamp and back, its layout being the same);
//  2. as datagrams of [uint16 length][bytes] given in turn to a client that has been handed a
//     valid server info and model definitions first: whatever arrives, its markers stay finite
//     or NaN, its counters add up, and nothing crashes.
// Seeds: natnet_seeds writes frames, models and junk of every version (see CMakeLists.txt).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "fuzz_datagrams.h"
#include "natnet_client.h"
#include "natnet_packet.h"

namespace natnet = romface::tools::natnet;

namespace {

constexpr uint32_t kServer = 0x7F000001;

const natnet::Version kVersions[4] = {{3, 0, 0, 0}, {3, 1, 0, 0}, {4, 0, 0, 0}, {4, 1, 0, 0}};

void decode_everything(const uint8_t* data, std::size_t size) {
  natnet::Header header;
  const uint8_t* payload = nullptr;
  const natnet::DecodeStatus status = natnet::decode_header(data, size, header, payload);
  const uint8_t* body = status == natnet::DecodeStatus::ok ? payload : data;
  const std::size_t body_size = status == natnet::DecodeStatus::ok ? header.payload_size : size;
  // An exact-size heap copy, so AddressSanitizer sees any read past the end.
  std::vector<uint8_t> exact(body, body + body_size);
  bool v3_frame = false, v4_0_frame_without_precision = false;
  for (natnet::Layout layout : {natnet::Layout::v3, natnet::Layout::v4_0, natnet::Layout::v4_1}) {
    natnet::FrameView frame;
    if (natnet::decode_frame(exact.data(), exact.size(), layout, frame) == natnet::DecodeStatus::ok) {
      if (frame.has_precision_timestamp != (layout == natnet::Layout::v4_1) &&
          layout != natnet::Layout::v4_0)
        std::abort();  // 3.x never has the precision timestamp, 4.1 always
      if (layout == natnet::Layout::v3) v3_frame = true;
      if (layout == natnet::Layout::v4_0 && !frame.has_precision_timestamp)
        v4_0_frame_without_precision = true;
      natnet::MarkerSetView set;
      for (std::size_t i = 0; i < frame.marker_set_count; ++i) {
        if (!frame.marker_set(i, set)) std::abort();  // a decoded frame walks again
        float xyz[3];
        for (std::size_t m = 0; m < set.marker_count; ++m) set.marker(m, xyz);
      }
      for (std::size_t i = 0; i < frame.labeled_count; ++i) (void)frame.labeled_marker(i);
    }
    natnet::ModelDefinitions models;
    (void)natnet::decode_model_definitions(exact.data(), exact.size(), layout, models);
  }
  // 4.0 without the precision timestamp is byte for byte the 3.x frame layout: the suffix's length
  // alone tells the 4.0 forms apart, so the same bytes decode in both or in neither.
  if (v3_frame != v4_0_frame_without_precision) std::abort();
  natnet::ServerInfo info;
  (void)natnet::decode_server_info(exact.data(), exact.size(), info);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const natnet::Version version = kVersions[data[0] % 4];
  natnet::Layout layout;
  if (!natnet::layout_of(version, layout)) std::abort();
  decode_everything(data + 1, size - 1);

  romface::tools::NatNetClient client;
  romface::tools::NatNetClientOptions options;
  options.server = "127.0.0.1";
  client.set_server_for_testing(options);
  client.set_marker_order({"A", "B", "C"});
  client.set_output_units_metres(0.001);
  natnet::ServerInfo info;
  info.application = "fuzz";
  info.natnet_version = version;
  std::vector<uint8_t> packet;
  natnet::encode_server_info(info, packet);
  const auto now = romface::tools::NatNetClient::Clock::now();
  client.process_datagram(packet.data(), packet.size(), kServer, now);
  natnet::ModelDefinitions models;
  models.marker_sets.push_back({"Face", {"A", "B", "C"}});
  natnet::AssetDescription asset;
  asset.name = "Face";
  asset.id = 1;
  asset.markers = {{"A", 1, {0, 0, 0}, 0, 0}, {"B", 2, {0, 0, 0}, 0, 0}, {"C", 3, {0, 0, 0}, 0, 0}};
  models.assets.push_back(asset);
  natnet::encode_model_definitions(models, layout, packet);
  client.process_datagram(packet.data(), packet.size(), kServer, now);

  const std::size_t datagrams = romface::fuzz::for_each_datagram(
      data, size, 1, [&](std::vector<uint8_t>& datagram, uint16_t) {
        client.process_datagram(datagram.data(), datagram.size(), kServer, now);
      });
  const romface::tools::NatNetCounters& c = client.counters();
  const uint64_t sorted = c.frames + c.duplicates + c.reordered + c.before_models + c.model_mismatch +
                          c.control + c.truncated + c.malformed + c.unknown + c.foreign;
  if (sorted != c.received) std::abort();  // every datagram lands in exactly one counter
  // Two datagrams (the server info and the models) before the input's.
  if (c.received != datagrams + 2) std::abort();
  for (float v : client.latest().markers)
    if (std::isinf(v)) std::abort();  // finite or NaN (missing), never infinite
  return 0;
}
