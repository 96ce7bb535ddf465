// NatNet packet layouts (docs/natnet.md): a bounds-checked little-endian reader and writer, and
// the message walks built on them.
#include "natnet_packet.h"

#include <cstdio>
#include <cstring>

namespace romface::tools::natnet {
namespace {

// ---- reading ---------------------------------------------------------------------------------

// Every read checks the bytes left; the first failure sticks (status) and later reads fail too.
struct Reader {
  const uint8_t* p;
  const uint8_t* end;
  DecodeStatus status = DecodeStatus::ok;

  Reader(const uint8_t* data, std::size_t size) : p(data), end(data + size) {}
  bool ok() const { return status == DecodeStatus::ok; }
  std::size_t left() const { return std::size_t(end - p); }
  bool fail(DecodeStatus s) {
    if (status == DecodeStatus::ok) status = s;
    return false;
  }
  bool skip(std::size_t n) {
    if (!ok()) return false;
    if (n > left()) return fail(DecodeStatus::truncated);
    p += n;
    return true;
  }
  template <typename T>
  bool value(T& out) {
    if (!ok()) return false;
    if (sizeof(T) > left()) return fail(DecodeStatus::truncated);
    std::memcpy(&out, p, sizeof(T));  // the wire is little-endian, as is every host we build on
    p += sizeof(T);
    return true;
  }
  // A count: int32 in [0, limit].
  bool count(uint32_t limit, uint32_t& out) {
    int32_t n = 0;
    if (!value(n)) return false;
    if (n < 0 || uint32_t(n) > limit) return fail(DecodeStatus::bad_count);
    out = uint32_t(n);
    return true;
  }
  // A NUL-terminated string of at most 255 bytes.
  bool string(std::string_view& out) {
    if (!ok()) return false;
    const std::size_t scan = left() < kNameFieldSize ? left() : kNameFieldSize;
    const void* nul = std::memchr(p, 0, scan);
    if (!nul) return fail(scan == left() ? DecodeStatus::truncated : DecodeStatus::bad_string);
    const std::size_t length = std::size_t(static_cast<const uint8_t*>(nul) - p);
    out = std::string_view(reinterpret_cast<const char*>(p), length);
    p += length + 1;
    return true;
  }
  bool string(std::string& out) {
    std::string_view view;
    if (!string(view)) return false;
    out.assign(view);
    return true;
  }
  bool floats(float* out, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i)
      if (!value(out[i])) return false;
    return true;
  }
};

// 4.1's byte count after a section count (or before a description): where the section must end.
bool section_size(Reader& r, Layout layout, const uint8_t*& section_end) {
  section_end = nullptr;
  if (layout != Layout::v4_1) return r.ok();
  int32_t bytes = 0;
  if (!r.value(bytes)) return false;
  if (bytes < 0) return r.fail(DecodeStatus::bad_size);
  if (std::size_t(bytes) > r.left()) return r.fail(DecodeStatus::truncated);
  section_end = r.p + bytes;
  return true;
}
bool section_end_matches(Reader& r, const uint8_t* section_end) {
  if (!r.ok()) return false;
  if (section_end && r.p != section_end) return r.fail(DecodeStatus::bad_size);
  return true;
}

constexpr std::size_t kRigidBodyFrameSize = 38;  // id, xyz, quaternion, error, params

bool read_rigid_body_description(Reader& r, Layout layout, RigidBodyDescription& out) {
  uint32_t markers = 0;
  if (!r.string(out.name) || !r.value(out.id) || !r.value(out.parent_id) ||
      !r.floats(out.offset, 3) || !r.count(kMaxItems, markers))
    return false;
  if (std::size_t(markers) * 16 > r.left()) return r.fail(DecodeStatus::truncated);
  out.marker_offsets.resize(std::size_t(markers) * 3);
  out.marker_labels.resize(markers);
  out.marker_names.assign(markers, std::string());
  if (!r.floats(out.marker_offsets.data(), out.marker_offsets.size())) return false;
  for (uint32_t i = 0; i < markers; ++i)
    if (!r.value(out.marker_labels[i])) return false;
  if (layout != Layout::v3)
    for (uint32_t i = 0; i < markers; ++i)
      if (!r.string(out.marker_names[i])) return false;
  return true;
}

bool read_names(Reader& r, uint32_t limit, std::vector<std::string>& out) {
  uint32_t n = 0;
  if (!r.count(limit, n)) return false;
  if (n > r.left()) return r.fail(DecodeStatus::truncated);  // every name takes >= 1 byte
  out.assign(n, std::string());
  for (uint32_t i = 0; i < n; ++i)
    if (!r.string(out[i])) return false;
  return true;
}

bool read_description(Reader& r, int32_t type, Layout layout, ModelDefinitions& out,
                      const uint8_t* description_end) {
  switch (type) {
    case kDescMarkerSet: {
      MarkerSetDescription& set = out.marker_sets.emplace_back();
      return r.string(set.name) && read_names(r, kMaxMarkersPerSet, set.markers);
    }
    case kDescRigidBody:
      return read_rigid_body_description(r, layout, out.rigid_bodies.emplace_back());
    case kDescSkeleton: {
      SkeletonDescription& skeleton = out.skeletons.emplace_back();
      uint32_t bones = 0;
      if (!r.string(skeleton.name) || !r.value(skeleton.id) || !r.count(kMaxItems, bones))
        return false;
      if (std::size_t(bones) * 25 > r.left()) return r.fail(DecodeStatus::truncated);
      skeleton.bones.resize(bones);
      for (uint32_t i = 0; i < bones; ++i)
        if (!read_rigid_body_description(r, layout, skeleton.bones[i])) return false;
      return true;
    }
    case kDescForcePlate: {
      ForcePlateDescription& plate = out.force_plates.emplace_back();
      // width, length, origin, 12x12 calibration matrix, 4 corners, plate type, data type
      return r.value(plate.id) && r.string(plate.serial) &&
             r.skip(4 + 4 + 12 + 12 * 12 * 4 + 12 * 4 + 4 + 4) &&
             read_names(r, kMaxItems, plate.channels);
    }
    case kDescDevice: {
      DeviceDescription& device = out.devices.emplace_back();
      return r.value(device.id) && r.string(device.name) && r.string(device.serial) &&
             r.value(device.device_type) && r.value(device.channel_data_type) &&
             read_names(r, kMaxItems, device.channels);
    }
    case kDescCamera: {
      CameraDescription& camera = out.cameras.emplace_back();
      return r.string(camera.name) && r.floats(camera.position, 3) &&
             r.floats(camera.orientation, 4);
    }
    case kDescAsset: {
      AssetDescription& asset = out.assets.emplace_back();
      uint32_t bodies = 0, markers = 0;
      if (!r.string(asset.name) || !r.value(asset.type) || !r.value(asset.id) ||
          !r.count(kMaxItems, bodies))
        return false;
      if (std::size_t(bodies) * 25 > r.left()) return r.fail(DecodeStatus::truncated);
      asset.rigid_bodies.resize(bodies);
      for (uint32_t i = 0; i < bodies; ++i)
        if (!read_rigid_body_description(r, layout, asset.rigid_bodies[i])) return false;
      if (!r.count(kMaxItems, markers)) return false;
      if (std::size_t(markers) * 23 > r.left()) return r.fail(DecodeStatus::truncated);
      asset.markers.resize(markers);
      for (AssetMarkerDescription& m : asset.markers)
        if (!r.string(m.name) || !r.value(m.id) || !r.floats(m.position, 3) || !r.value(m.size) ||
            !r.value(m.params))
          return false;
      return true;
    }
    default:
      // 4.1 gives every description's size: a newer server's types are skipped, not fatal.
      if (description_end) return r.skip(std::size_t(description_end - r.p));
      return r.fail(DecodeStatus::bad_type);
  }
}

// ---- writing ---------------------------------------------------------------------------------

struct Writer {
  std::vector<uint8_t>& out;
  bool ok = true;

  Writer(std::vector<uint8_t>& buffer, uint16_t message_id) : out(buffer) {
    out.clear();
    value(message_id);
    value(uint16_t(0));  // payload size, patched by finish()
  }
  template <typename T>
  void value(T v) {
    const std::size_t at = out.size();
    out.resize(at + sizeof(T));
    std::memcpy(out.data() + at, &v, sizeof(T));
  }
  void count(std::size_t n) { value(int32_t(n)); }
  void floats(const float* v, std::size_t n) {
    const std::size_t at = out.size();
    out.resize(at + n * sizeof(float));
    if (n) std::memcpy(out.data() + at, v, n * sizeof(float));
  }
  void zeros(std::size_t n) { out.resize(out.size() + n, 0); }
  void string(std::string_view s) {
    if (s.size() >= kNameFieldSize || s.find('\0') != std::string_view::npos) ok = false;
    out.insert(out.end(), s.begin(), s.end());
    out.push_back(0);
  }
  // 4.1: a byte count placeholder; returns its offset for end_section (npos before 4.1).
  std::size_t begin_section(Layout layout) {
    if (layout != Layout::v4_1) return std::string::npos;
    const std::size_t at = out.size();
    value(int32_t(0));
    return at;
  }
  void end_section(std::size_t at) {
    if (at == std::string::npos) return;
    const int32_t bytes = int32_t(out.size() - at - 4);
    std::memcpy(out.data() + at, &bytes, 4);
  }
  bool finish() {
    const std::size_t payload = out.size() - kHeaderSize;
    if (!ok || payload > kMaxPayloadSize) return false;
    const uint16_t size = uint16_t(payload);
    std::memcpy(out.data() + 2, &size, 2);
    return true;
  }
};

void write_rigid_body_description(Writer& w, Layout layout, const RigidBodyDescription& rb) {
  const std::size_t markers = rb.marker_labels.size();
  w.string(rb.name);
  w.value(rb.id);
  w.value(rb.parent_id);
  w.floats(rb.offset, 3);
  w.count(markers);
  if (rb.marker_offsets.size() != markers * 3) w.ok = false;
  if (!w.ok) return;
  w.floats(rb.marker_offsets.data(), markers * 3);
  for (int32_t label : rb.marker_labels) w.value(label);
  if (layout != Layout::v3)
    for (std::size_t i = 0; i < markers; ++i)
      w.string(i < rb.marker_names.size() ? std::string_view(rb.marker_names[i])
                                          : std::string_view());
}

void write_rigid_body_frame(Writer& w, const RigidBodyData& rb) {
  w.value(rb.id);
  w.floats(rb.position, 3);
  w.floats(rb.orientation, 4);
  w.value(rb.mean_error);
  w.value(rb.params);
}

void write_labeled(Writer& w, const LabeledMarker& m) {
  w.value(m.id);
  w.floats(m.position, 3);
  w.value(m.size);
  w.value(m.params);
  w.value(m.residual);
}

void write_analog(Writer& w, Layout layout, const std::vector<AnalogData>& items) {
  w.count(items.size());
  const std::size_t section = w.begin_section(layout);
  for (const AnalogData& item : items) {
    w.value(item.id);
    w.count(item.channels.size());
    for (const std::vector<float>& channel : item.channels) {
      w.count(channel.size());
      w.floats(channel.data(), channel.size());
    }
  }
  w.end_section(section);
}

void write_names(Writer& w, const std::vector<std::string>& names) {
  w.count(names.size());
  for (const std::string& name : names) w.string(name);
}

}  // namespace

// ---- versions --------------------------------------------------------------------------------

std::string to_string(const Version& v) {
  char text[32];
  std::snprintf(text, sizeof text, "%u.%u.%u.%u", unsigned(v.major), unsigned(v.minor),
                unsigned(v.build), unsigned(v.revision));
  return text;
}

std::string short_string(const Version& v) {
  char text[16];
  std::snprintf(text, sizeof text, "%u.%u", unsigned(v.major), unsigned(v.minor));
  return text;
}

bool parse_version(std::string_view text, Version& out) {
  static const char* const kAccepted[] = {"3.0", "3.1", "4.0", "4.1"};
  for (const char* accepted : kAccepted) {
    const std::string_view a(accepted);
    if (text == a || text == std::string(a) + ".0.0") {
      out = Version{uint8_t(a[0] - '0'), uint8_t(a[2] - '0'), 0, 0};
      return true;
    }
  }
  return false;
}

bool layout_of(const Version& v, Layout& out) {
  if (v.major == 3) {
    out = Layout::v3;
    return true;
  }
  if (v.major == 4 && v.minor == 0) {
    out = Layout::v4_0;
    return true;
  }
  if (v.major == 4 && v.minor == 1) {
    out = Layout::v4_1;
    return true;
  }
  return false;
}

const char* supported_versions_text() { return "3.0, 3.1, 4.0 and 4.1"; }

const char* decode_status_text(DecodeStatus status) {
  switch (status) {
    case DecodeStatus::ok:
      return "ok";
    case DecodeStatus::truncated:
      return "truncated (shorter than its sizes and counts say)";
    case DecodeStatus::bad_size:
      return "wrong size (longer than its header, or a byte count that disagrees)";
    case DecodeStatus::bad_count:
      return "a count is negative or too large";
    case DecodeStatus::bad_string:
      return "a name without its NUL within 256 bytes";
    case DecodeStatus::bad_type:
      return "an unknown model description type";
    case DecodeStatus::unknown_message:
      return "an unknown message id";
  }
  return "unknown status";
}

// ---- decoding --------------------------------------------------------------------------------

DecodeStatus decode_header(const void* datagram, std::size_t size, Header& out,
                           const uint8_t*& payload) {
  if (size < kHeaderSize) return DecodeStatus::truncated;
  const uint8_t* bytes = static_cast<const uint8_t*>(datagram);
  std::memcpy(&out.message_id, bytes, 2);
  std::memcpy(&out.payload_size, bytes + 2, 2);
  payload = bytes + kHeaderSize;
  if (size - kHeaderSize < out.payload_size) return DecodeStatus::truncated;
  if (size - kHeaderSize > out.payload_size) return DecodeStatus::bad_size;
  return DecodeStatus::ok;
}

DecodeStatus decode_connect(const uint8_t* payload, std::size_t size, Version& client_version) {
  client_version = Version{};
  if (size >= 269) {
    client_version.major = payload[265];
    client_version.minor = payload[266];
    client_version.build = payload[267];
    client_version.revision = payload[268];
  }
  return DecodeStatus::ok;
}

DecodeStatus decode_server_info(const uint8_t* payload, std::size_t size, ServerInfo& out) {
  out = ServerInfo{};
  if (size < kServerInfoV2PayloadSize) return DecodeStatus::truncated;
  const void* nul = std::memchr(payload, 0, kNameFieldSize);
  if (!nul) return DecodeStatus::bad_string;
  out.application.assign(reinterpret_cast<const char*>(payload),
                         std::size_t(static_cast<const uint8_t*>(nul) - payload));
  const uint8_t* v = payload + kNameFieldSize;
  out.application_version = Version{v[0], v[1], v[2], v[3]};
  out.natnet_version = Version{v[4], v[5], v[6], v[7]};
  if (size >= kServerInfoPayloadSize) {
    const uint8_t* c = payload + kServerInfoV2PayloadSize;
    out.has_connection_info = true;
    std::memcpy(&out.clock_frequency, c, 8);
    std::memcpy(&out.data_port, c + 8, 2);
    out.multicast = c[10] != 0;
    out.multicast_group =
        uint32_t(c[11]) << 24 | uint32_t(c[12]) << 16 | uint32_t(c[13]) << 8 | c[14];
  }
  return DecodeStatus::ok;
}

const MarkerSetDescription* ModelDefinitions::find_marker_set(std::string_view name) const {
  for (const MarkerSetDescription& set : marker_sets)
    if (set.name == name) return &set;
  return nullptr;
}

int32_t ModelDefinitions::model_id(std::string_view name) const {
  for (const AssetDescription& a : assets)
    if (a.name == name) return a.id;
  for (const SkeletonDescription& s : skeletons)
    if (s.name == name) return s.id;
  for (const RigidBodyDescription& rb : rigid_bodies)
    if (rb.name == name) return rb.id;
  return -1;
}

DecodeStatus decode_model_definitions(const uint8_t* payload, std::size_t size, Layout layout,
                                      ModelDefinitions& out) {
  out = ModelDefinitions{};
  Reader r(payload, size);
  uint32_t count = 0;
  if (!r.count(kMaxModels, count)) return r.status;
  for (uint32_t i = 0; i < count && r.ok(); ++i) {
    int32_t type = 0;
    const uint8_t* description_end = nullptr;
    if (!r.value(type) || !section_size(r, layout, description_end)) break;
    if (!read_description(r, type, layout, out, description_end)) break;
    section_end_matches(r, description_end);
  }
  if (r.ok() && r.left() != 0) r.fail(DecodeStatus::bad_size);
  return r.status;
}

void MarkerSetView::marker(std::size_t i, float out[3]) const {
  std::memcpy(out, xyz + i * 12, 12);
}

bool FrameView::marker_set(std::size_t index, MarkerSetView& out) const {
  if (index >= marker_set_count || !marker_sets_begin) return false;
  // decode_frame checked the walk: no bounds checks needed beyond its end pointer.
  Reader r(marker_sets_begin, std::size_t(marker_sets_end - marker_sets_begin));
  for (std::size_t i = 0;; ++i) {
    std::string_view name;
    uint32_t markers = 0;
    if (!r.string(name) || !r.count(kMaxMarkersPerSet, markers)) return false;
    if (i == index) {
      out.name = name;
      out.marker_count = markers;
      out.xyz = r.p;
      return true;
    }
    if (!r.skip(std::size_t(markers) * 12)) return false;
  }
}

bool FrameView::find_marker_set(std::string_view name, MarkerSetView& out) const {
  if (!marker_sets_begin) return false;
  Reader r(marker_sets_begin, std::size_t(marker_sets_end - marker_sets_begin));
  for (uint32_t i = 0; i < marker_set_count; ++i) {
    std::string_view set_name;
    uint32_t markers = 0;
    if (!r.string(set_name) || !r.count(kMaxMarkersPerSet, markers)) return false;
    if (set_name == name) {
      out.name = set_name;
      out.marker_count = markers;
      out.xyz = r.p;
      return true;
    }
    if (!r.skip(std::size_t(markers) * 12)) return false;
  }
  return false;
}

LabeledMarker FrameView::labeled_marker(std::size_t i) const {
  LabeledMarker m;
  const uint8_t* p = labeled_begin + i * kLabeledMarkerSize;
  std::memcpy(&m.id, p, 4);
  std::memcpy(m.position, p + 4, 12);
  std::memcpy(&m.size, p + 16, 4);
  std::memcpy(&m.params, p + 20, 2);
  std::memcpy(&m.residual, p + 22, 4);
  return m;
}

namespace {

// One section of a frame: its count (at most `max`) and, in 4.1, its byte size; the items
// walked by `items`; the size checked. A failed read leaves the reader failed (every later
// read is a no-op), so the sections run one after the other without checks between them.
template <typename Items>
inline void frame_section(Reader& r, Layout layout, uint32_t max, uint32_t& count,
                          const Items& items) {
  const uint8_t* section_end = nullptr;
  r.count(max, count);
  section_size(r, layout, section_end);
  items();
  section_end_matches(r, section_end);
}

// Marker sets: name, count, xyz per marker.
inline void skip_marker_sets(Reader& r, uint32_t count) {
  for (uint32_t i = 0; i < count && r.ok(); ++i) {
    std::string_view name;
    uint32_t markers = 0;
    if (r.string(name) && r.count(kMaxMarkersPerSet, markers)) r.skip(std::size_t(markers) * 12);
  }
}

// Skeletons: id, bone count, bones as rigid bodies.
inline void skip_skeletons(Reader& r, uint32_t count) {
  for (uint32_t i = 0; i < count && r.ok(); ++i) {
    int32_t id = 0;
    uint32_t bones = 0;
    if (r.value(id) && r.count(kMaxItems, bones)) r.skip(std::size_t(bones) * kRigidBodyFrameSize);
  }
}

// Assets (4.1): id, rigid bodies, markers.
inline void skip_assets(Reader& r, uint32_t count) {
  for (uint32_t i = 0; i < count && r.ok(); ++i) {
    int32_t id = 0;
    uint32_t bodies = 0, markers = 0;
    if (r.value(id) && r.count(kMaxItems, bodies) &&
        r.skip(std::size_t(bodies) * kRigidBodyFrameSize) && r.count(kMaxItems, markers))
      r.skip(std::size_t(markers) * kLabeledMarkerSize);
  }
}

// Force plates or devices: id, channels of sub-frame samples.
inline void skip_devices(Reader& r, uint32_t count) {
  for (uint32_t i = 0; i < count && r.ok(); ++i) {
    int32_t id = 0;
    uint32_t channels = 0;
    if (!r.value(id) || !r.count(kMaxItems, channels)) break;
    for (uint32_t c = 0; c < channels && r.ok(); ++c) {
      uint32_t samples = 0;
      if (r.count(kMaxItems, samples)) r.skip(std::size_t(samples) * 4);
    }
  }
}

// Whether the suffix carries the precision timestamp. 4.0 frames come either way (the SDK's
// NatNetClient.py reads it from 4.0, PacketClient.cpp from 4.1); the suffix is the only part left,
// and its two forms with or without the end tag are 42, 46, 50 and 54 bytes: exact, no guessing.
inline bool suffix_has_precision_timestamp(Reader& r, Layout layout) {
  if (layout != Layout::v4_0) return layout == Layout::v4_1;
  const std::size_t without = kFrameSuffixSize, with = kFrameSuffixSize + kPrecisionTimestampSize;
  const std::size_t left = r.left();
  if (left == with || left == with + kEndOfDataTagSize) return true;
  if (left > without && left != without + kEndOfDataTagSize) r.fail(DecodeStatus::bad_size);
  return false;  // fewer than 42 bytes: the reads below say truncated
}

// Suffix: timecode, timestamps, parameters; then the payload's end.
inline void read_frame_suffix(Reader& r, Layout layout, FrameView& out) {
  if (!r.ok()) return;
  const bool precision = suffix_has_precision_timestamp(r, layout);
  r.value(out.timecode);
  r.value(out.timecode_subframe);
  r.value(out.timestamp);
  r.value(out.stamp_mid_exposure);
  r.value(out.stamp_data_received);
  r.value(out.stamp_transmit);
  if (precision) {
    r.value(out.precision_seconds);
    r.value(out.precision_fraction);
  }
  r.value(out.params);
  out.has_precision_timestamp = precision;
  // The SDK's PacketClient reads a 4-byte end-of-data tag; servers that leave it out are fine.
  if (r.ok() && r.left() == kEndOfDataTagSize) r.skip(kEndOfDataTagSize);
  if (r.ok() && r.left() != 0) r.fail(DecodeStatus::bad_size);
}

}  // namespace

DecodeStatus decode_frame(const uint8_t* payload, std::size_t size, Layout layout, FrameView& out) {
  out = FrameView{};
  Reader r(payload, size);
  r.value(out.frame_number);
  frame_section(r, layout, kMaxModels, out.marker_set_count, [&] {
    out.marker_sets_begin = r.p;
    skip_marker_sets(r, out.marker_set_count);
    out.marker_sets_end = r.p;
  });
  // Legacy unlabeled ("other") markers, then rigid bodies.
  frame_section(r, layout, kMaxItems, out.unlabeled_count,
                [&] { r.skip(std::size_t(out.unlabeled_count) * 12); });
  frame_section(r, layout, kMaxItems, out.rigid_body_count,
                [&] { r.skip(std::size_t(out.rigid_body_count) * kRigidBodyFrameSize); });
  frame_section(r, layout, kMaxItems, out.skeleton_count,
                [&] { skip_skeletons(r, out.skeleton_count); });
  if (layout == Layout::v4_1)
    frame_section(r, layout, kMaxItems, out.asset_count, [&] { skip_assets(r, out.asset_count); });
  frame_section(r, layout, kMaxItems, out.labeled_count, [&] {
    out.labeled_begin = r.p;
    r.skip(std::size_t(out.labeled_count) * kLabeledMarkerSize);
  });
  for (uint32_t* count : {&out.force_plate_count, &out.device_count})
    frame_section(r, layout, kMaxItems, *count, [&] { skip_devices(r, *count); });
  read_frame_suffix(r, layout, out);
  if (!r.ok()) {
    const DecodeStatus status = r.status;
    out = FrameView{};
    return status;
  }
  return DecodeStatus::ok;
}

// ---- encoding --------------------------------------------------------------------------------

bool encode_connect(const Version& client_version, std::vector<uint8_t>& out) {
  Writer w(out, kConnect);
  w.zeros(kConnectPayloadSize);
  uint8_t* payload = out.data() + kHeaderSize;
  std::memcpy(payload, "Ping", 4);
  payload[265] = client_version.major;
  payload[266] = client_version.minor;
  payload[267] = client_version.build;
  payload[268] = client_version.revision;
  return w.finish();
}

bool encode_server_info(const ServerInfo& info, std::vector<uint8_t>& out) {
  Writer w(out, kServerInfo);
  if (info.application.size() >= kNameFieldSize || info.application.find('\0') != std::string::npos)
    return false;
  w.zeros(kNameFieldSize);
  std::memcpy(out.data() + kHeaderSize, info.application.data(), info.application.size());
  const Version* versions[2] = {&info.application_version, &info.natnet_version};
  for (const Version* v : versions) {
    w.value(v->major);
    w.value(v->minor);
    w.value(v->build);
    w.value(v->revision);
  }
  if (info.has_connection_info) {
    w.value(info.clock_frequency);
    w.value(info.data_port);
    w.value(uint8_t(info.multicast ? 1 : 0));
    for (int shift = 24; shift >= 0; shift -= 8) w.value(uint8_t(info.multicast_group >> shift));
  }
  return w.finish();
}

bool encode_empty(uint16_t message_id, std::vector<uint8_t>& out) {
  Writer w(out, message_id);
  return w.finish();
}

bool encode_string_message(uint16_t message_id, std::string_view text, std::vector<uint8_t>& out) {
  Writer w(out, message_id);
  if (text.find('\0') != std::string_view::npos) return false;
  out.insert(out.end(), text.begin(), text.end());
  out.push_back(0);
  return w.finish();
}

bool encode_response_float(float value, std::vector<uint8_t>& out) {
  Writer w(out, kResponse);
  w.value(value);
  return w.finish();
}

bool encode_response_string(std::string_view text, std::vector<uint8_t>& out) {
  return encode_string_message(kResponse, text, out);
}

bool encode_model_definitions(const ModelDefinitions& models, Layout layout,
                              std::vector<uint8_t>& out) {
  Writer w(out, kModelDef);
  const std::size_t count = models.marker_sets.size() + models.rigid_bodies.size() +
                            models.skeletons.size() + models.force_plates.size() +
                            models.devices.size() + models.cameras.size() + models.assets.size();
  w.count(count);
  auto begin = [&](int32_t type) {
    w.value(type);
    return w.begin_section(layout);
  };
  for (const MarkerSetDescription& set : models.marker_sets) {
    const std::size_t at = begin(kDescMarkerSet);
    w.string(set.name);
    write_names(w, set.markers);
    w.end_section(at);
  }
  for (const RigidBodyDescription& rb : models.rigid_bodies) {
    const std::size_t at = begin(kDescRigidBody);
    write_rigid_body_description(w, layout, rb);
    w.end_section(at);
  }
  for (const SkeletonDescription& skeleton : models.skeletons) {
    const std::size_t at = begin(kDescSkeleton);
    w.string(skeleton.name);
    w.value(skeleton.id);
    w.count(skeleton.bones.size());
    for (const RigidBodyDescription& bone : skeleton.bones)
      write_rigid_body_description(w, layout, bone);
    w.end_section(at);
  }
  for (const ForcePlateDescription& plate : models.force_plates) {
    const std::size_t at = begin(kDescForcePlate);
    w.value(plate.id);
    w.string(plate.serial);
    w.zeros(4 + 4 + 12 + 12 * 12 * 4 + 12 * 4 + 4 + 4);
    write_names(w, plate.channels);
    w.end_section(at);
  }
  for (const DeviceDescription& device : models.devices) {
    const std::size_t at = begin(kDescDevice);
    w.value(device.id);
    w.string(device.name);
    w.string(device.serial);
    w.value(device.device_type);
    w.value(device.channel_data_type);
    write_names(w, device.channels);
    w.end_section(at);
  }
  for (const CameraDescription& camera : models.cameras) {
    const std::size_t at = begin(kDescCamera);
    w.string(camera.name);
    w.floats(camera.position, 3);
    w.floats(camera.orientation, 4);
    w.end_section(at);
  }
  for (const AssetDescription& asset : models.assets) {
    const std::size_t at = begin(kDescAsset);
    w.string(asset.name);
    w.value(asset.type);
    w.value(asset.id);
    w.count(asset.rigid_bodies.size());
    for (const RigidBodyDescription& rb : asset.rigid_bodies)
      write_rigid_body_description(w, layout, rb);
    w.count(asset.markers.size());
    for (const AssetMarkerDescription& m : asset.markers) {
      w.string(m.name);
      w.value(m.id);
      w.floats(m.position, 3);
      w.value(m.size);
      w.value(m.params);
    }
    w.end_section(at);
  }
  return w.finish();
}

bool encode_frame(const FrameContent& frame, Layout layout, std::vector<uint8_t>& out) {
  Writer w(out, kFrameOfData);
  w.value(frame.frame_number);

  w.count(frame.marker_sets.size());
  std::size_t section = w.begin_section(layout);
  for (const MarkerSetData& set : frame.marker_sets) {
    w.string(set.name);
    w.count(set.marker_count);
    w.floats(set.xyz, set.marker_count * 3);
  }
  w.end_section(section);

  w.count(frame.unlabeled.size() / 3);
  section = w.begin_section(layout);
  w.floats(frame.unlabeled.data(), frame.unlabeled.size() / 3 * 3);
  w.end_section(section);

  w.count(frame.rigid_bodies.size());
  section = w.begin_section(layout);
  for (const RigidBodyData& rb : frame.rigid_bodies) write_rigid_body_frame(w, rb);
  w.end_section(section);

  w.count(frame.skeletons.size());
  section = w.begin_section(layout);
  for (const SkeletonData& skeleton : frame.skeletons) {
    w.value(skeleton.id);
    w.count(skeleton.bones.size());
    for (const RigidBodyData& bone : skeleton.bones) write_rigid_body_frame(w, bone);
  }
  w.end_section(section);

  if (layout == Layout::v4_1) {
    w.count(frame.assets.size());
    section = w.begin_section(layout);
    for (const AssetData& asset : frame.assets) {
      w.value(asset.id);
      w.count(asset.rigid_bodies.size());
      for (const RigidBodyData& rb : asset.rigid_bodies) write_rigid_body_frame(w, rb);
      w.count(asset.markers.size());
      for (const AssetMarkerData& m : asset.markers) {
        w.value(m.id);
        w.floats(m.position, 3);
        w.value(m.size);
        w.value(m.params);
        w.value(m.residual);
      }
    }
    w.end_section(section);
  }

  w.count(frame.labeled.size());
  section = w.begin_section(layout);
  for (const LabeledMarker& m : frame.labeled) write_labeled(w, m);
  w.end_section(section);

  write_analog(w, layout, frame.force_plates);
  write_analog(w, layout, frame.devices);

  w.value(frame.timecode);
  w.value(frame.timecode_subframe);
  w.value(frame.timestamp);
  w.value(frame.stamp_mid_exposure);
  w.value(frame.stamp_data_received);
  w.value(frame.stamp_transmit);
  if (layout == Layout::v4_1 || (layout == Layout::v4_0 && frame.precision_timestamp)) {
    w.value(frame.precision_seconds);
    w.value(frame.precision_fraction);
  }
  w.value(frame.params);
  w.value(int32_t(0));  // end-of-data tag
  return w.finish();
}

}  // namespace romface::tools::natnet
