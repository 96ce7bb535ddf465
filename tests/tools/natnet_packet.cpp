// NatNet packets: every layout round-trips, sizes match the SDK's layouts byte for byte, and
// every malformed datagram is refused with its status (never an out-of-bounds read).
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "natnet_packet.h"

namespace natnet = romface::tools::natnet;
using natnet::DecodeStatus;
using natnet::Layout;

namespace {

const Layout kLayouts[] = {Layout::v3, Layout::v4_0, Layout::v4_1};

const char* layout_name(Layout l) {
  return l == Layout::v3 ? "3.x" : l == Layout::v4_0 ? "4.0" : "4.1";
}

// The frame forms on the wire: 4.0 comes with the precision timestamp (as the SDK's NatNetClient.py
// reads it) or without (as its PacketClient.cpp reads it).
struct Form {
  Layout layout;
  bool precision;
  const char* name;
};
const Form kForms[] = {{Layout::v3, false, "3.x"},
                       {Layout::v4_0, true, "4.0 with the precision timestamp"},
                       {Layout::v4_0, false, "4.0 without the precision timestamp"},
                       {Layout::v4_1, true, "4.1"}};

// An independent little-endian appender for hand-built packets (not the encoder under test).
struct Bytes {
  std::vector<uint8_t> b;
  template <typename T>
  Bytes& put(T v) {
    uint8_t raw[sizeof(T)];
    std::memcpy(raw, &v, sizeof(T));
    b.insert(b.end(), raw, raw + sizeof(T));
    return *this;
  }
  Bytes& str(const char* s) {
    b.insert(b.end(), s, s + std::strlen(s) + 1);
    return *this;
  }
  void set_i32(std::size_t at, int32_t v) { std::memcpy(b.data() + at, &v, 4); }
  std::size_t size() const { return b.size(); }
};

std::vector<float> face_xyz(std::size_t markers, float base) {
  std::vector<float> xyz(markers * 3);
  for (std::size_t i = 0; i < xyz.size(); ++i) xyz[i] = base + 0.001f * float(i);
  return xyz;
}

// A frame with every section filled.
natnet::FrameContent rich_frame(const std::vector<float>& face, const std::vector<float>& body) {
  natnet::FrameContent f;
  f.frame_number = 123456;
  f.marker_sets.push_back({"Face", face.data(), face.size() / 3});
  f.marker_sets.push_back({"all", body.data(), body.size() / 3});
  f.unlabeled = {0.5f, 0.6f, 0.7f, -1.0f, -2.0f, -3.0f};
  natnet::RigidBodyData rb;
  rb.id = 7;
  rb.position[0] = 1.5f;
  rb.orientation[3] = 1.0f;
  rb.mean_error = 0.0004f;
  f.rigid_bodies = {rb, rb};
  natnet::SkeletonData sk;
  sk.id = 3;
  sk.bones = {rb, rb, rb};
  f.skeletons = {sk};
  natnet::AssetData asset;
  asset.id = 9;
  asset.rigid_bodies = {rb};
  asset.markers = {natnet::AssetMarkerData{1, {0.1f, 0.2f, 0.3f}, 0.003f, 4, 0.0001f}};
  f.assets = {asset};
  natnet::LabeledMarker m;
  m.id = (9 << 16) | 2;
  m.position[1] = 0.25f;
  m.size = 0.004f;
  m.params = natnet::kMarkerOccluded;
  m.residual = 0.0003f;
  f.labeled = {m, m, m};
  f.force_plates = {natnet::AnalogData{1, {{1.0f, 2.0f}, {3.0f}}}};
  f.devices = {natnet::AnalogData{2, {{4.0f, 5.0f, 6.0f}}}};
  f.timecode = 0x01020304;
  f.timecode_subframe = 5;
  f.timestamp = 1234.5678;
  f.stamp_mid_exposure = 111;
  f.stamp_data_received = 222;
  f.stamp_transmit = 333;
  f.precision_seconds = 1234;
  f.precision_fraction = 99;
  f.params = natnet::kFrameModelsChanged;
  return f;
}

DecodeStatus decode_datagram_frame(const std::vector<uint8_t>& d, Layout layout, natnet::FrameView& out) {
  natnet::Header h;
  const uint8_t* payload = nullptr;
  const DecodeStatus s = natnet::decode_header(d.data(), d.size(), h, payload);
  if (s != DecodeStatus::ok) return s;
  REQUIRE(h.message_id == natnet::kFrameOfData);
  return natnet::decode_frame(payload, h.payload_size, layout, out);
}

}  // namespace

TEST_CASE("NatNet frames round-trip in every layout and form, every section kept") {
  const std::vector<float> face = face_xyz(41, 0.1f), body = face_xyz(5, -0.5f);
  for (const Form& form : kForms) {
    const Layout layout = form.layout;
    INFO("layout " << form.name);
    natnet::FrameContent content = rich_frame(face, body);
    content.precision_timestamp = form.precision;
    std::vector<uint8_t> datagram;
    REQUIRE(natnet::encode_frame(content, layout, datagram));
    natnet::FrameView f;
    REQUIRE(decode_datagram_frame(datagram, layout, f) == DecodeStatus::ok);
    CHECK(f.frame_number == 123456);
    CHECK(f.marker_set_count == 2);
    CHECK(f.unlabeled_count == 2);
    CHECK(f.rigid_body_count == 2);
    CHECK(f.skeleton_count == 1);
    CHECK(f.asset_count == (layout == Layout::v4_1 ? 1u : 0u));  // assets exist from 4.1
    CHECK(f.labeled_count == 3);
    CHECK(f.force_plate_count == 1);
    CHECK(f.device_count == 1);
    CHECK(f.timecode == 0x01020304u);
    CHECK(f.timecode_subframe == 5u);
    CHECK(f.timestamp == 1234.5678);
    CHECK(f.stamp_mid_exposure == 111u);
    CHECK(f.stamp_data_received == 222u);
    CHECK(f.stamp_transmit == 333u);
    CHECK(f.has_precision_timestamp == form.precision);
    CHECK(f.precision_seconds == (form.precision ? 1234u : 0u));
    CHECK(f.precision_fraction == (form.precision ? 99u : 0u));
    CHECK(f.models_changed());

    natnet::MarkerSetView set;
    REQUIRE(f.find_marker_set("Face", set));
    REQUIRE(set.marker_count == 41);
    for (std::size_t i = 0; i < 41; ++i) {
      float xyz[3];
      set.marker(i, xyz);
      CHECK(xyz[0] == face[i * 3]);
      CHECK(xyz[2] == face[i * 3 + 2]);
    }
    REQUIRE(f.marker_set(1, set));
    CHECK(set.name == "all");
    CHECK(set.marker_count == 5);
    CHECK_FALSE(f.marker_set(2, set));
    CHECK_FALSE(f.find_marker_set("Body", set));
    const natnet::LabeledMarker m = f.labeled_marker(2);
    CHECK(m.model_id() == 9);
    CHECK(m.marker_id() == 2);
    CHECK(m.occluded());
    CHECK(m.position[1] == 0.25f);
    CHECK(m.size == 0.004f);
    CHECK(m.residual == 0.0003f);
  }
}

TEST_CASE("NatNet frame sizes are the SDK's: an empty frame is 78, 86 (or 78) and 122 bytes of payload") {
  // 3.x: frame number, 7 section counts, suffix (timecode 4+4, timestamp 8, three 8-byte
  // stamps, params 2), end-of-data tag 4. 4.0 adds the precision timestamp (8), or does not. 4.1
  // adds the asset count and a byte count after each of the 8 section counts.
  const std::size_t expected[] = {4 + 7 * 4 + 42 + 4, 4 + 7 * 4 + 50 + 4, 4 + 7 * 4 + 42 + 4,
                                  4 + 8 * 4 + 8 * 4 + 50 + 4};
  for (std::size_t i = 0; i < 4; ++i) {
    INFO(kForms[i].name);
    natnet::FrameContent empty;
    empty.precision_timestamp = kForms[i].precision;
    std::vector<uint8_t> d;
    REQUIRE(natnet::encode_frame(empty, kForms[i].layout, d));
    CHECK(d.size() - natnet::kHeaderSize == expected[i]);
  }
  // The precision timestamp is 4.0's choice alone: 3.x never writes it, 4.1 always.
  for (const Form& form : {kForms[0], kForms[3]}) {
    natnet::FrameContent flipped;
    flipped.precision_timestamp = !form.precision;
    std::vector<uint8_t> d;
    REQUIRE(natnet::encode_frame(flipped, form.layout, d));
    CHECK(d.size() - natnet::kHeaderSize == expected[form.layout == Layout::v3 ? 0 : 3]);
  }
  // One marker set "F" of one marker, one labeled marker: +2 name +4 count +12, +26.
  const float xyz[3] = {1, 2, 3};
  natnet::FrameContent f;
  f.marker_sets.push_back({"F", xyz, 1});
  f.labeled.resize(1);
  std::vector<uint8_t> d;
  REQUIRE(natnet::encode_frame(f, Layout::v3, d));
  CHECK(d.size() - natnet::kHeaderSize == expected[0] + 18 + 26);
}

TEST_CASE("A NatNet 4.1 frame built by hand, byte by byte as the SDK reads it, decodes") {
  Bytes p;
  p.put<int32_t>(42);                               // frame number
  p.put<int32_t>(1).put<int32_t>(2 + 4 + 2 * 12);    // marker sets: count, bytes
  p.str("F").put<int32_t>(2).put(0.1f).put(0.2f).put(0.3f).put(0.0f).put(0.0f).put(0.0f);
  p.put<int32_t>(0).put<int32_t>(0);                 // unlabeled
  p.put<int32_t>(0).put<int32_t>(0);                 // rigid bodies
  p.put<int32_t>(0).put<int32_t>(0);                 // skeletons
  p.put<int32_t>(0).put<int32_t>(0);                 // assets
  p.put<int32_t>(1).put<int32_t>(26);                // labeled markers
  p.put<int32_t>((5 << 16) | 2).put(0.0f).put(0.0f).put(0.0f).put(0.003f).put<int16_t>(1).put(0.0f);
  p.put<int32_t>(0).put<int32_t>(0);                 // force plates
  p.put<int32_t>(0).put<int32_t>(0);                 // devices
  p.put<uint32_t>(0).put<uint32_t>(0).put(2.5).put<uint64_t>(0).put<uint64_t>(0).put<uint64_t>(0);
  p.put<uint32_t>(0).put<uint32_t>(0).put<int16_t>(0).put<int32_t>(0);
  natnet::FrameView f;
  REQUIRE(natnet::decode_frame(p.b.data(), p.size(), Layout::v4_1, f) == DecodeStatus::ok);
  CHECK(f.frame_number == 42);
  CHECK(f.timestamp == 2.5);
  natnet::MarkerSetView set;
  REQUIRE(f.find_marker_set("F", set));
  float xyz[3];
  set.marker(0, xyz);
  CHECK(xyz[1] == 0.2f);
  CHECK(f.labeled_marker(0).model_id() == 5);
  CHECK(f.labeled_marker(0).occluded());
  // The same bytes are not a 4.0 or 3.x frame (the byte counts would be read as counts).
  CHECK(natnet::decode_frame(p.b.data(), p.size(), Layout::v4_0, f) != DecodeStatus::ok);
  CHECK(natnet::decode_frame(p.b.data(), p.size(), Layout::v3, f) != DecodeStatus::ok);
  // And our encoder writes exactly these bytes.
  natnet::FrameContent content;
  const float two[6] = {0.1f, 0.2f, 0.3f, 0, 0, 0};
  content.frame_number = 42;
  content.marker_sets.push_back({"F", two, 2});
  natnet::LabeledMarker m;
  m.id = (5 << 16) | 2;
  m.size = 0.003f;
  m.params = 1;
  content.labeled = {m};
  content.timestamp = 2.5;
  std::vector<uint8_t> d;
  REQUIRE(natnet::encode_frame(content, Layout::v4_1, d));
  CHECK(std::vector<uint8_t>(d.begin() + 4, d.end()) == p.b);
}

namespace {

// A 4.0 frame by hand, as the SDK reads it: one marker set "F" of one marker, every other section
// empty, then the suffix (the precision timestamp 7 s + 0x80000000/2^32 when `precision`; params
// kFrameModelsChanged; the end-of-data tag when `tag`).
Bytes frame_4_0(bool precision, bool tag) {
  Bytes p;
  p.put<int32_t>(77);                                   // frame number
  p.put<int32_t>(1).str("F").put<int32_t>(1).put(0.1f).put(0.2f).put(0.3f);  // marker sets
  for (int section = 0; section < 6; ++section) p.put<int32_t>(0);  // unlabeled ... devices
  p.put<uint32_t>(0x01020304).put<uint32_t>(3).put(7.25);          // timecode, subframe, time
  p.put<uint64_t>(111).put<uint64_t>(222).put<uint64_t>(333);       // clock stamps
  if (precision) p.put<uint32_t>(7).put<uint32_t>(0x80000000u);
  p.put<int16_t>(natnet::kFrameModelsChanged);
  if (tag) p.put<int32_t>(0);
  return p;
}

}  // namespace

TEST_CASE("A NatNet 4.0 frame decodes with or without the precision timestamp, as the SDK's two decoders read it") {
  for (bool precision : {false, true}) {
    for (bool tag : {true, false}) {
      INFO((precision ? "with" : "without") << " the precision timestamp, " << (tag ? "with" : "without")
                                            << " the end-of-data tag");
      const Bytes p = frame_4_0(precision, tag);
      natnet::FrameView f;
      REQUIRE(natnet::decode_frame(p.b.data(), p.size(), Layout::v4_0, f) == DecodeStatus::ok);
      CHECK(f.frame_number == 77);
      CHECK(f.timecode == 0x01020304u);
      CHECK(f.timecode_subframe == 3u);
      CHECK(f.timestamp == 7.25);
      CHECK(f.stamp_transmit == 333u);
      CHECK(f.has_precision_timestamp == precision);
      CHECK(f.precision_seconds == (precision ? 7u : 0u));
      CHECK(f.precision_fraction == (precision ? 0x80000000u : 0u));
      CHECK(f.models_changed());  // params read at the right place in both forms
      natnet::MarkerSetView set;
      REQUIRE(f.find_marker_set("F", set));
      float xyz[3];
      set.marker(0, xyz);
      CHECK(xyz[2] == 0.3f);
    }
    // Our encoder writes exactly these bytes (with the tag).
    natnet::FrameContent content;
    const float one[3] = {0.1f, 0.2f, 0.3f};
    content.frame_number = 77;
    content.marker_sets.push_back({"F", one, 1});
    content.timecode = 0x01020304;
    content.timecode_subframe = 3;
    content.timestamp = 7.25;
    content.stamp_mid_exposure = 111;
    content.stamp_data_received = 222;
    content.stamp_transmit = 333;
    content.precision_seconds = 7;
    content.precision_fraction = 0x80000000u;
    content.precision_timestamp = precision;
    content.params = natnet::kFrameModelsChanged;
    std::vector<uint8_t> d;
    REQUIRE(natnet::encode_frame(content, Layout::v4_0, d));
    CHECK(std::vector<uint8_t>(d.begin() + 4, d.end()) == frame_4_0(precision, true).b);
  }
}

TEST_CASE("A NatNet 4.0 suffix of 42, 46, 50 or 54 bytes decodes, fewer is truncated, any other count bad_size") {
  // The bytes after the devices section: 42 without the precision timestamp, 50 with it, each + 4
  // with the end-of-data tag. Nothing else is a 4.0 frame, and 3.x and 4.1 keep their one form.
  const Bytes whole = frame_4_0(true, true);
  const std::size_t prefix = whole.size() - 54;
  for (std::size_t suffix = 0; suffix <= 64; ++suffix) {
    std::vector<uint8_t> p(whole.b.begin(), whole.b.begin() + long(prefix));
    p.resize(prefix + suffix, 0);  // exactly this size on the heap
    INFO(suffix << " suffix bytes");
    struct Want {
      Layout layout;
      DecodeStatus status;
    };
    const DecodeStatus by_count = suffix == 42 || suffix == 46 || suffix == 50 || suffix == 54
                                      ? DecodeStatus::ok
                                      : suffix < 42 ? DecodeStatus::truncated : DecodeStatus::bad_size;
    const DecodeStatus v3 = suffix == 42 || suffix == 46 ? DecodeStatus::ok
                            : suffix < 42                ? DecodeStatus::truncated
                                                         : DecodeStatus::bad_size;
    for (const Want& want : {Want{Layout::v4_0, by_count}, Want{Layout::v3, v3}}) {
      natnet::FrameView f;
      INFO("layout " << layout_name(want.layout));
      CHECK(natnet::decode_frame(p.data(), p.size(), want.layout, f) == want.status);
      if (want.status == DecodeStatus::ok) {
        CHECK(f.has_precision_timestamp == (suffix >= 50));
      } else {
        CHECK(f.frame_number == 0);  // nothing half-read
      }
    }
  }
}

TEST_CASE("A 3.x frame without the end-of-data tag decodes, one with stray bytes is refused") {
  std::vector<uint8_t> d;
  REQUIRE(natnet::encode_frame(natnet::FrameContent{}, Layout::v3, d));
  natnet::FrameView f;
  const std::size_t payload = d.size() - 4;
  CHECK(natnet::decode_frame(d.data() + 4, payload - 4, Layout::v3, f) == DecodeStatus::ok);
  d.push_back(0);
  CHECK(natnet::decode_frame(d.data() + 4, payload + 1, Layout::v3, f) == DecodeStatus::bad_size);
}

TEST_CASE("Every truncation of a NatNet frame is refused, never read past its end") {
  const std::vector<float> face = face_xyz(41, 0.1f), body = face_xyz(5, -0.5f);
  for (const Form& form : kForms) {
    natnet::FrameContent content = rich_frame(face, body);
    content.precision_timestamp = form.precision;
    std::vector<uint8_t> d;
    REQUIRE(natnet::encode_frame(content, form.layout, d));
    const std::vector<uint8_t> payload(d.begin() + 4, d.end());
    // A 4.0 frame with the precision timestamp cut 12 or 8 bytes short has the length of the
    // other form (without it, with or without the tag): it decodes so, as the only exceptions.
    const std::size_t other_form[2] = {payload.size() - 12, payload.size() - 8};
    for (std::size_t n = 0; n + 4 < payload.size(); ++n) {  // the last 4 bytes are the optional tag
      // Exactly n bytes on the heap: AddressSanitizer catches any read beyond.
      std::vector<uint8_t> cut(payload.begin(), payload.begin() + long(n));
      natnet::FrameView f;
      const DecodeStatus s = natnet::decode_frame(cut.data(), cut.size(), form.layout, f);
      INFO(form.name << ", " << n << " of " << payload.size() << " bytes");
      if (form.layout == Layout::v4_0 && form.precision && (n == other_form[0] || n == other_form[1])) {
        CHECK(s == DecodeStatus::ok);
        CHECK_FALSE(f.has_precision_timestamp);
        continue;
      }
      CHECK(s != DecodeStatus::ok);
      CHECK(f.frame_number == 0);  // a failed decode leaves nothing half-read
    }
  }
}

TEST_CASE("NatNet datagram headers: shorter than the header or its size is truncated, longer is bad_size") {
  std::vector<uint8_t> d;
  REQUIRE(natnet::encode_empty(natnet::kKeepAlive, d));
  natnet::Header h;
  const uint8_t* p = nullptr;
  CHECK(natnet::decode_header(d.data(), d.size(), h, p) == DecodeStatus::ok);
  CHECK(h.message_id == natnet::kKeepAlive);
  CHECK(h.payload_size == 0);
  CHECK(natnet::decode_header(d.data(), 3, h, p) == DecodeStatus::truncated);
  REQUIRE(natnet::encode_string_message(natnet::kRequest, "FrameRate", d));
  CHECK(d.size() == 4 + 10);
  CHECK(natnet::decode_header(d.data(), d.size() - 1, h, p) == DecodeStatus::truncated);
  d.push_back(7);
  CHECK(natnet::decode_header(d.data(), d.size(), h, p) == DecodeStatus::bad_size);
}

TEST_CASE("Malformed NatNet frames: each culprit gets its status") {
  const float xyz[6] = {1, 2, 3, 4, 5, 6};
  natnet::FrameContent content;
  content.marker_sets.push_back({"Face", xyz, 2});
  std::vector<uint8_t> good;
  REQUIRE(natnet::encode_frame(content, Layout::v4_1, good));
  std::vector<uint8_t> payload(good.begin() + 4, good.end());
  natnet::FrameView f;
  REQUIRE(natnet::decode_frame(payload.data(), payload.size(), Layout::v4_1, f) == DecodeStatus::ok);
  // Offsets: frame number 0, set count 4, set bytes 8, name 12 ("Face\0"), marker count 17.
  SECTION("a marker count larger than the packet") {
    int32_t huge = 5000;
    std::memcpy(payload.data() + 17, &huge, 4);
    CHECK(natnet::decode_frame(payload.data(), payload.size(), Layout::v4_1, f) == DecodeStatus::truncated);
  }
  SECTION("a negative marker count") {
    int32_t negative = -1;
    std::memcpy(payload.data() + 17, &negative, 4);
    CHECK(natnet::decode_frame(payload.data(), payload.size(), Layout::v4_1, f) == DecodeStatus::bad_count);
  }
  SECTION("a marker count above the limit") {
    int32_t over = int32_t(natnet::kMaxMarkersPerSet) + 1;
    std::memcpy(payload.data() + 17, &over, 4);
    CHECK(natnet::decode_frame(payload.data(), payload.size(), Layout::v4_1, f) == DecodeStatus::bad_count);
  }
  SECTION("a 4.1 byte count that disagrees with the section") {
    int32_t bytes = 4 + 5 + 24 - 1;
    std::memcpy(payload.data() + 8, &bytes, 4);
    CHECK(natnet::decode_frame(payload.data(), payload.size(), Layout::v4_1, f) == DecodeStatus::bad_size);
  }
  SECTION("a 4.1 byte count past the packet") {
    int32_t bytes = 100000;
    std::memcpy(payload.data() + 8, &bytes, 4);
    CHECK(natnet::decode_frame(payload.data(), payload.size(), Layout::v4_1, f) == DecodeStatus::truncated);
  }
  SECTION("a marker set name without its NUL") {
    std::vector<uint8_t> p(payload.begin(), payload.begin() + 12);
    p.insert(p.end(), 300, 'A');
    CHECK(natnet::decode_frame(p.data(), p.size(), Layout::v4_1, f) == DecodeStatus::bad_string);
  }
}

TEST_CASE("NatNet model definitions round-trip in every layout, every description type") {
  natnet::ModelDefinitions models;
  models.marker_sets.push_back({"Face", {"LBrow", "RBrow", "Chin"}});
  models.marker_sets.push_back({"all", {"Face_LBrow", "Face_RBrow", "Face_Chin"}});
  natnet::RigidBodyDescription head;
  head.name = "Head";
  head.id = 4;
  head.parent_id = -1;
  head.offset[1] = 1.7f;
  head.marker_offsets = {0.1f, 0, 0, 0, 0.1f, 0};
  head.marker_labels = {11, 12};
  head.marker_names = {"HeadL", "HeadR"};
  models.rigid_bodies.push_back(head);
  natnet::SkeletonDescription sk;
  sk.name = "Actor";
  sk.id = 2;
  sk.bones = {head, head};
  models.skeletons.push_back(sk);
  models.force_plates.push_back({1, "FP-1", {"Fx", "Fy", "Fz"}});
  models.devices.push_back({2, "EMG", "SN-2", 1, 2, {"ch1"}});
  models.cameras.push_back({"Prime 13", {1, 2, 3}, {0, 0, 0, 1}});
  natnet::AssetDescription asset;
  asset.name = "Face";
  asset.id = 9;
  asset.markers = {{"LBrow", 1, {0, 0, 0}, 0.003f, 0}, {"RBrow", 2, {0, 0, 0}, 0.003f, 0}};
  models.assets.push_back(asset);
  for (Layout layout : kLayouts) {
    INFO("layout " << layout_name(layout));
    std::vector<uint8_t> d;
    REQUIRE(natnet::encode_model_definitions(models, layout, d));
    natnet::Header h;
    const uint8_t* p = nullptr;
    REQUIRE(natnet::decode_header(d.data(), d.size(), h, p) == DecodeStatus::ok);
    CHECK(h.message_id == natnet::kModelDef);
    natnet::ModelDefinitions back;
    REQUIRE(natnet::decode_model_definitions(p, h.payload_size, layout, back) == DecodeStatus::ok);
    REQUIRE(back.marker_sets.size() == 2);
    CHECK(back.marker_sets[0].name == "Face");
    CHECK(back.marker_sets[0].markers == std::vector<std::string>{"LBrow", "RBrow", "Chin"});
    REQUIRE(back.rigid_bodies.size() == 1);
    CHECK(back.rigid_bodies[0].id == 4);
    CHECK(back.rigid_bodies[0].offset[1] == 1.7f);
    CHECK(back.rigid_bodies[0].marker_labels == std::vector<int32_t>{11, 12});
    // Marker names in rigid body descriptions exist from 4.0.
    CHECK(back.rigid_bodies[0].marker_names ==
          (layout == Layout::v3 ? std::vector<std::string>{"", ""} : std::vector<std::string>{"HeadL", "HeadR"}));
    REQUIRE(back.skeletons.size() == 1);
    CHECK(back.skeletons[0].bones.size() == 2);
    REQUIRE(back.force_plates.size() == 1);
    CHECK(back.force_plates[0].serial == "FP-1");
    CHECK(back.force_plates[0].channels.size() == 3);
    REQUIRE(back.devices.size() == 1);
    CHECK(back.devices[0].name == "EMG");
    REQUIRE(back.cameras.size() == 1);
    CHECK(back.cameras[0].position[2] == 3.0f);
    REQUIRE(back.assets.size() == 1);
    CHECK(back.assets[0].markers[1].name == "RBrow");
    CHECK(back.model_id("Face") == 9);   // the asset
    CHECK(back.model_id("Head") == 4);   // a rigid body
    CHECK(back.model_id("Actor") == 2);  // a skeleton
    CHECK(back.model_id("Nobody") == -1);
    CHECK(back.find_marker_set("all") != nullptr);
  }
}

TEST_CASE("An unknown model description type is skipped in 4.1 (sized) and refused before") {
  for (Layout layout : kLayouts) {
    Bytes p;
    p.put<int32_t>(2);
    p.put<int32_t>(77);  // a future description type
    if (layout == Layout::v4_1) p.put<int32_t>(3);
    p.put<uint8_t>(1).put<uint8_t>(2).put<uint8_t>(3);
    p.put<int32_t>(natnet::kDescMarkerSet);
    const std::size_t size_at = p.size();
    if (layout == Layout::v4_1) p.put<int32_t>(0);
    p.str("Face").put<int32_t>(1).str("Chin");
    if (layout == Layout::v4_1) p.set_i32(size_at, int32_t(p.size() - size_at - 4));
    natnet::ModelDefinitions m;
    const DecodeStatus s = natnet::decode_model_definitions(p.b.data(), p.size(), layout, m);
    if (layout == Layout::v4_1) {
      REQUIRE(s == DecodeStatus::ok);
      REQUIRE(m.marker_sets.size() == 1);
      CHECK(m.marker_sets[0].markers[0] == "Chin");
    } else {
      CHECK(s == DecodeStatus::bad_type);
    }
  }
}

TEST_CASE("Every truncation of NatNet model definitions is refused") {
  natnet::ModelDefinitions models;
  models.marker_sets.push_back({"Face", {"LBrow", "RBrow", "Chin"}});
  natnet::RigidBodyDescription head;
  head.name = "Head";
  head.marker_offsets = {0, 0, 0};
  head.marker_labels = {1};
  head.marker_names = {"M"};
  models.rigid_bodies.push_back(head);
  for (Layout layout : kLayouts) {
    std::vector<uint8_t> d;
    REQUIRE(natnet::encode_model_definitions(models, layout, d));
    for (std::size_t n = 0; n + 4 < d.size(); ++n) {
      std::vector<uint8_t> cut(d.begin() + 4, d.begin() + 4 + long(n));
      natnet::ModelDefinitions m;
      CHECK(natnet::decode_model_definitions(cut.data(), cut.size(), layout, m) != DecodeStatus::ok);
    }
  }
}

TEST_CASE("NAT_SERVERINFO: Motive's 279-byte form and the 264-byte NatNet 2 form") {
  natnet::ServerInfo info;
  info.application = "Motive";
  info.application_version = {3, 1, 0, 0};
  info.natnet_version = {4, 1, 0, 0};
  info.has_connection_info = true;
  info.clock_frequency = 10000000;
  info.data_port = 1511;
  info.multicast = true;
  info.multicast_group = 0xEFFF2A63;  // 239.255.42.99
  std::vector<uint8_t> d;
  REQUIRE(natnet::encode_server_info(info, d));
  CHECK(d.size() == 4 + natnet::kServerInfoPayloadSize);
  natnet::ServerInfo back;
  REQUIRE(natnet::decode_server_info(d.data() + 4, d.size() - 4, back) == DecodeStatus::ok);
  CHECK(back.application == "Motive");
  CHECK(back.natnet_version == natnet::Version{4, 1, 0, 0});
  CHECK(back.application_version == natnet::Version{3, 1, 0, 0});
  CHECK(back.has_connection_info);
  CHECK(back.clock_frequency == 10000000u);
  CHECK(back.data_port == 1511);
  CHECK(back.multicast);
  CHECK(back.multicast_group == 0xEFFF2A63u);
  REQUIRE(natnet::decode_server_info(d.data() + 4, 264, back) == DecodeStatus::ok);
  CHECK_FALSE(back.has_connection_info);
  CHECK(natnet::decode_server_info(d.data() + 4, 263, back) == DecodeStatus::truncated);
  std::vector<uint8_t> no_nul(279, 'M');
  CHECK(natnet::decode_server_info(no_nul.data(), no_nul.size(), back) == DecodeStatus::bad_string);
  info.application = std::string(256, 'x');
  CHECK_FALSE(natnet::encode_server_info(info, d));
}

TEST_CASE("NAT_CONNECT carries the client's NatNet version at byte 265, as the SDK sends it") {
  std::vector<uint8_t> d;
  REQUIRE(natnet::encode_connect({4, 1, 0, 0}, d));
  REQUIRE(d.size() == 4 + 271);
  CHECK(std::memcmp(d.data() + 4, "Ping", 4) == 0);
  CHECK(d[4 + 265] == 4);
  CHECK(d[4 + 266] == 1);
  natnet::Version v;
  REQUIRE(natnet::decode_connect(d.data() + 4, 271, v) == DecodeStatus::ok);
  CHECK(v == natnet::Version{4, 1, 0, 0});
}

TEST_CASE("NatNet versions: 3.0, 3.1, 4.0 and 4.1 have layouts, others do not") {
  natnet::Layout l;
  CHECK((natnet::layout_of({3, 0, 0, 0}, l) && l == Layout::v3));
  CHECK((natnet::layout_of({3, 1, 0, 0}, l) && l == Layout::v3));
  CHECK((natnet::layout_of({4, 0, 0, 0}, l) && l == Layout::v4_0));
  CHECK((natnet::layout_of({4, 1, 0, 0}, l) && l == Layout::v4_1));
  CHECK_FALSE(natnet::layout_of({2, 10, 0, 0}, l));
  CHECK_FALSE(natnet::layout_of({4, 2, 0, 0}, l));
  CHECK_FALSE(natnet::layout_of({0, 0, 0, 0}, l));
  natnet::Version v;
  CHECK((natnet::parse_version("3.1", v) && v == natnet::Version{3, 1, 0, 0}));
  CHECK((natnet::parse_version("4.1.0.0", v) && v == natnet::Version{4, 1, 0, 0}));
  CHECK_FALSE(natnet::parse_version("4.2", v));
  CHECK_FALSE(natnet::parse_version("4", v));
  CHECK(natnet::to_string({4, 1, 0, 0}) == "4.1.0.0");
  CHECK(natnet::short_string({3, 0, 1, 0}) == "3.0");
}

TEST_CASE("10,000 random byte strings decode to a status in every layout, never a crash") {
  std::mt19937 random(12345);
  const std::vector<float> face = face_xyz(41, 0.1f), body = face_xyz(5, -0.5f);
  std::vector<uint8_t> seeds[4];  // a frame in each form
  for (std::size_t i = 0; i < 4; ++i) {
    natnet::FrameContent content = rich_frame(face, body);
    content.precision_timestamp = kForms[i].precision;
    REQUIRE(natnet::encode_frame(content, kForms[i].layout, seeds[i]));
  }
  std::size_t ok = 0;
  for (int i = 0; i < 10000; ++i) {
    std::vector<uint8_t> bytes = seeds[(i / 2) % 4];
    if (i % 2) {  // random junk
      bytes.resize(random() % 600);
      for (uint8_t& b : bytes) b = uint8_t(random());
    } else {  // the seed with a few bytes flipped
      for (int k = 0; k < 3; ++k) bytes[random() % bytes.size()] = uint8_t(random());
    }
    bool v3 = false, v4_0_without = false;
    for (Layout layout : kLayouts) {
      natnet::FrameView f;
      natnet::ModelDefinitions m;
      if (bytes.size() > 4 && natnet::decode_frame(bytes.data() + 4, bytes.size() - 4, layout, f) == DecodeStatus::ok) {
        ++ok;
        if (layout == Layout::v3) v3 = true;
        if (layout == Layout::v4_0 && !f.has_precision_timestamp) v4_0_without = true;
        natnet::MarkerSetView set;
        for (std::size_t s = 0; s < f.marker_set_count; ++s) REQUIRE(f.marker_set(s, set));
      }
      (void)natnet::decode_model_definitions(bytes.data(), bytes.size(), layout, m);
    }
    // 4.0 without the precision timestamp is the 3.x layout byte for byte.
    REQUIRE(v3 == v4_0_without);
  }
  CHECK(ok > 0);  // flipped floats still decode: the walk does not depend on values
}

TEST_CASE("NatNet model definitions of the smallest items (one-letter names, no markers) decode") {
  // Regression: the pre-checks of item counts against the bytes left must use each item's
  // smallest size (a rigid body 25 bytes, an asset marker 23), or valid definitions are refused.
  natnet::ModelDefinitions models;
  natnet::RigidBodyDescription bone;
  bone.name = "b";
  natnet::SkeletonDescription sk;
  sk.name = "s";
  sk.bones = {bone, bone, bone};
  models.skeletons.push_back(sk);
  natnet::AssetDescription asset;
  asset.name = "F";
  asset.rigid_bodies = {bone};
  asset.markers = {{"A", 1, {0, 0, 0}, 0, 0}, {"B", 2, {0, 0, 0}, 0, 0}};
  models.assets.push_back(asset);
  for (Layout layout : kLayouts) {
    std::vector<uint8_t> d;
    REQUIRE(natnet::encode_model_definitions(models, layout, d));
    natnet::ModelDefinitions back;
    REQUIRE(natnet::decode_model_definitions(d.data() + 4, d.size() - 4, layout, back) == DecodeStatus::ok);
    CHECK(back.skeletons.at(0).bones.size() == 3);
    CHECK(back.assets.at(0).markers.size() == 2);
  }
}
