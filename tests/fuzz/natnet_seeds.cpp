// Writes fuzz_natnet seeds: for each bitstream version (byte 0 = 0..3), a frame datagram alone
// (4.0: with and without the precision timestamp), and sequences of length-prefixed datagrams
// (frames with every section, model definitions, server info, truncated and forged ones).
// Usage: natnet_seeds <out-dir>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "natnet_packet.h"

namespace natnet = romface::tools::natnet;

namespace {

void write(const std::string& path, const std::vector<uint8_t>& bytes) {
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) {
    std::perror(path.c_str());
    std::exit(1);
  }
  std::fwrite(bytes.data(), 1, bytes.size(), f);
  std::fclose(f);
}

void append_datagram(std::vector<uint8_t>& seq, const std::vector<uint8_t>& d) {
  const uint16_t n = uint16_t(d.size());
  seq.push_back(uint8_t(n));
  seq.push_back(uint8_t(n >> 8));
  seq.insert(seq.end(), d.begin(), d.end());
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: natnet_seeds <out-dir>\n");
    return 2;
  }
  const std::string out = argv[1];
  const natnet::Layout layouts[4] = {natnet::Layout::v3, natnet::Layout::v3, natnet::Layout::v4_0,
                                     natnet::Layout::v4_1};
  const float xyz[9] = {0.1f, 0.2f, 0.3f, 0, 0, 0, 0.7f, 0.8f, 0.9f};
  int written = 0;
  for (uint8_t v = 0; v < 4; ++v) {
    natnet::FrameContent f;
    f.frame_number = 10;
    f.marker_sets.push_back({"Face", xyz, 3});
    f.marker_sets.push_back({"all", xyz, 3});
    f.unlabeled = {1, 2, 3};
    f.rigid_bodies.resize(1);
    f.skeletons.push_back(natnet::SkeletonData{2, {natnet::RigidBodyData{}}});
    f.assets.push_back(natnet::AssetData{1, {}, {natnet::AssetMarkerData{1, {0.1f, 0.2f, 0.3f}, 0.003f, 4, 0}}});
    natnet::LabeledMarker m;
    m.id = (1 << 16) | 2;
    m.params = natnet::kMarkerOccluded;
    f.labeled = {m};
    f.force_plates.push_back(natnet::AnalogData{1, {{1, 2}}});
    f.devices.push_back(natnet::AnalogData{2, {{3}}});
    f.timestamp = 1.5;
    std::vector<uint8_t> frame;
    natnet::encode_frame(f, layouts[v], frame);
    std::vector<uint8_t> alone = {v};
    alone.insert(alone.end(), frame.begin(), frame.end());
    write(out + "/frame" + std::to_string(v), alone);
    ++written;
    if (layouts[v] == natnet::Layout::v4_0) {  // 4.0's other form: without the precision timestamp
      natnet::FrameContent without = f;
      without.precision_timestamp = false;
      std::vector<uint8_t> short_frame;
      natnet::encode_frame(without, layouts[v], short_frame);
      std::vector<uint8_t> short_alone = {v};
      short_alone.insert(short_alone.end(), short_frame.begin(), short_frame.end());
      write(out + "/frame" + std::to_string(v) + "_without_precision", short_alone);
      ++written;
    }

    natnet::ModelDefinitions models;
    models.marker_sets.push_back({"Face", {"A", "B", "C"}});
    natnet::RigidBodyDescription rb;
    rb.name = "Head";
    rb.marker_offsets = {0, 0, 0};
    rb.marker_labels = {1};
    rb.marker_names = {"H"};
    models.rigid_bodies.push_back(rb);
    models.cameras.push_back(natnet::CameraDescription{});
    std::vector<uint8_t> model_datagram;
    natnet::encode_model_definitions(models, layouts[v], model_datagram);
    std::vector<uint8_t> models_alone = {v};
    models_alone.insert(models_alone.end(), model_datagram.begin(), model_datagram.end());
    write(out + "/models" + std::to_string(v), models_alone);
    ++written;

    std::vector<uint8_t> seq = {v};
    append_datagram(seq, frame);
    f.frame_number = 12;
    f.params = natnet::kFrameModelsChanged;
    natnet::encode_frame(f, layouts[v], frame);
    append_datagram(seq, frame);
    append_datagram(seq, model_datagram);
    std::vector<uint8_t> cut(frame.begin(), frame.begin() + long(frame.size() / 2));
    append_datagram(seq, cut);
    std::vector<uint8_t> keepalive;
    natnet::encode_empty(natnet::kKeepAlive, keepalive);
    append_datagram(seq, keepalive);
    std::vector<uint8_t> response;
    natnet::encode_response_float(120.0f, response);
    append_datagram(seq, response);
    f.frame_number = 5;
    natnet::encode_frame(f, layouts[v], frame);
    append_datagram(seq, frame);
    write(out + "/sequence" + std::to_string(v), seq);
    ++written;
  }
  std::printf("natnet_seeds: %d seeds in %s\n", written, out.c_str());
  return 0;
}
