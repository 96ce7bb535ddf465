// OptiTrack NatNet packets (the streaming protocol of Motive): encoding and decoding, no sockets
// (natnet_client.h and natnet_server.h have those). Byte layouts in docs/natnet.md.
//
// Every NatNet datagram is a 4-byte header (message id, payload size: little-endian uint16 each)
// and a payload. The payload layouts of NAT_FRAMEOFDATA and NAT_MODELDEF depend on the NatNet
// *bitstream* version the server announces in NAT_SERVERINFO; this file reads and writes three:
//   Layout::v3    NatNet 3.0 and 3.1 (identical frame and model layouts; the SDK's unpacking code
//                 branches on major >= 3 only)
//   Layout::v4_0  NatNet 4.0: + marker names in rigid body descriptions; the frame suffix with
//                 or without the precision timestamp (the SDK's decoders disagree:
//                 NatNetClient.py reads it from 4.0, PacketClient.cpp from 4.1), told apart by
//                 the bytes left for the suffix (decode_frame)
//   Layout::v4_1  NatNet 4.1: + a byte count after every section count of a frame and before
//                 every model description, + assets (trained markersets) in frames and models
//
// Usage (client):
//   natnet::Header header;
//   const uint8_t* payload = nullptr;
//   if (natnet::decode_header(datagram, size, header, payload) != natnet::DecodeStatus::ok) ...
//   if (header.message_id == natnet::kFrameOfData) {
//     natnet::FrameView frame;
//     if (natnet::decode_frame(payload, header.payload_size, layout, frame) == DecodeStatus::ok) {
//       natnet::MarkerSetView face;
//       if (frame.find_marker_set("Face", face)) ... face.marker(i, xyz) ...
//     }
//   }
//
// Decoding a frame never allocates and never reads outside [payload, payload + size): the whole
// frame is walked and checked before decode_frame returns ok, and views point into the datagram
// (which must outlive them). Server info and model definitions are decoded into owning structs
// (they allocate; they arrive once per connection). Encoders append to a std::vector and reuse
// its capacity. Every function is reentrant.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace romface::tools::natnet {

inline constexpr uint16_t kDefaultCommandPort = 1510;
inline constexpr uint16_t kDefaultDataPort = 1511;
inline constexpr const char* kDefaultMulticastGroup = "239.255.42.99";

// Message ids (NatNetTypes.h).
inline constexpr uint16_t kConnect = 0;
inline constexpr uint16_t kServerInfo = 1;
inline constexpr uint16_t kRequest = 2;
inline constexpr uint16_t kResponse = 3;
inline constexpr uint16_t kRequestModelDef = 4;
inline constexpr uint16_t kModelDef = 5;
inline constexpr uint16_t kRequestFrameOfData = 6;
inline constexpr uint16_t kFrameOfData = 7;
inline constexpr uint16_t kMessageString = 8;
inline constexpr uint16_t kDisconnect = 9;
inline constexpr uint16_t kKeepAlive = 10;
inline constexpr uint16_t kUnrecognizedRequest = 100;

inline constexpr std::size_t kHeaderSize = 4;
inline constexpr std::size_t kMaxPayloadSize = 65535;    // the header's size field is a uint16
inline constexpr std::size_t kNameFieldSize = 256;       // MAX_NAMELENGTH, NUL included
inline constexpr std::size_t kConnectPayloadSize = 271;  // "Ping", zeros, client version at 265
inline constexpr std::size_t kServerInfoV2PayloadSize = 264;  // name[256], app and NatNet versions
inline constexpr std::size_t kServerInfoPayloadSize = 279;  // + clock, data port, multicast (3.0+)
// Decoding limits (NatNetTypes.h's MAX_*): larger counts are malformed.
inline constexpr uint32_t kMaxMarkersPerSet = 10000;
inline constexpr uint32_t kMaxModels = 2000;
inline constexpr uint32_t kMaxItems = 100000;  // rigid bodies, labeled markers, channels, ...
// The frame suffix: timecode, subframe, timestamp f64, three u64 clock stamps, params i16; then
// the precision timestamp (2 x u32, before params) and the end-of-data tag (i32, optional).
inline constexpr std::size_t kFrameSuffixSize = 42;
inline constexpr std::size_t kPrecisionTimestampSize = 8;
inline constexpr std::size_t kEndOfDataTagSize = 4;

// Labeled marker params (sMarker.params).
inline constexpr int16_t kMarkerOccluded = 0x01;
inline constexpr int16_t kMarkerPointCloudSolved = 0x02;
inline constexpr int16_t kMarkerModelSolved = 0x04;
inline constexpr int16_t kMarkerHasModel = 0x08;
inline constexpr int16_t kMarkerUnlabeled = 0x10;
inline constexpr int16_t kMarkerActive = 0x20;
// Frame params (suffix).
inline constexpr int16_t kFrameRecording = 0x01;
inline constexpr int16_t kFrameModelsChanged = 0x02;

// Model description types (NAT_MODELDEF).
inline constexpr int32_t kDescMarkerSet = 0;
inline constexpr int32_t kDescRigidBody = 1;
inline constexpr int32_t kDescSkeleton = 2;
inline constexpr int32_t kDescForcePlate = 3;
inline constexpr int32_t kDescDevice = 4;
inline constexpr int32_t kDescCamera = 5;
inline constexpr int32_t kDescAsset = 6;  // 4.1+

struct Version {
  uint8_t major = 0, minor = 0, build = 0, revision = 0;
  bool operator==(const Version& o) const {
    return major == o.major && minor == o.minor && build == o.build && revision == o.revision;
  }
};
std::string to_string(const Version& v);     // "4.1.0.0"
std::string short_string(const Version& v);  // "4.1"
// "3.0", "3.1", "4.0", "4.1" (and "4.1.0.0"); false for anything else.
bool parse_version(std::string_view text, Version& out);

enum class Layout { v3, v4_0, v4_1 };
// The layout of a bitstream version: 3.x -> v3, 4.0 -> v4_0, 4.1 -> v4_1. False (unsupported) for
// NatNet 1.x/2.x (older layouts) and 4.2 or later (changed descriptions), and for 0.0.
bool layout_of(const Version& v, Layout& out);
// The versions this code decodes, for messages: "3.0, 3.1, 4.0 and 4.1".
const char* supported_versions_text();

enum class DecodeStatus {
  ok,
  truncated,        // shorter than its header, its payload size, or a field it announces
  bad_size,         // the datagram is longer than its header says, or a 4.1 byte count disagrees
  bad_count,        // a count is negative or above the limits (kMaxMarkersPerSet ...)
  bad_string,       // a string runs past the payload without its NUL, or is over 255 bytes
  bad_type,         // an unknown model description type
  unknown_message,  // a message id this code does not know
};
// Short English text for a status ("a count is negative or too large"). Never NULL.
const char* decode_status_text(DecodeStatus status);

struct Header {
  uint16_t message_id = 0;
  uint16_t payload_size = 0;
};
// Reads the header of a datagram and checks that it holds exactly 4 + payload_size bytes
// (truncated when shorter, bad_size when longer). `payload` points at byte 4.
DecodeStatus decode_header(const void* datagram, std::size_t size, Header& out,
                           const uint8_t*& payload);

// ---- NAT_CONNECT / NAT_SERVERINFO -----------------------------------------------------------

// The client's NatNet version sits at byte 265 of a NAT_CONNECT payload (0 when absent).
DecodeStatus decode_connect(const uint8_t* payload, std::size_t size, Version& client_version);

struct ServerInfo {
  std::string application;           // "Motive"
  Version application_version;       // e.g. 3.1.0.0
  Version natnet_version;            // the bitstream version frames are sent in
  bool has_connection_info = false;  // the 3.0+ fields below were sent (279-byte payload)
  uint64_t clock_frequency = 0;      // ticks per second of the frame suffix's timestamps
  uint16_t data_port = 0;
  bool multicast = false;
  uint32_t multicast_group = 0;  // IPv4, host byte order
};
// 264 (NatNet 2) or 279 bytes; the name must hold a NUL within its 256 bytes.
DecodeStatus decode_server_info(const uint8_t* payload, std::size_t size, ServerInfo& out);

// ---- NAT_MODELDEF ----------------------------------------------------------------------------

struct MarkerSetDescription {
  std::string name;
  std::vector<std::string> markers;  // in the order of the frames' marker set data
};
struct RigidBodyDescription {
  std::string name;
  int32_t id = 0;
  int32_t parent_id = -1;
  float offset[3] = {0, 0, 0};
  std::vector<float> marker_offsets;  // 3 per marker
  std::vector<int32_t> marker_labels;
  std::vector<std::string> marker_names;  // 4.0+ (empty names in 3.x)
};
struct SkeletonDescription {
  std::string name;
  int32_t id = 0;
  std::vector<RigidBodyDescription> bones;
};
struct AssetMarkerDescription {
  std::string name;
  int32_t id = 0;
  float position[3] = {0, 0, 0};
  float size = 0.0f;
  int16_t params = 0;
};
struct AssetDescription {  // 4.1+: a trained markerset
  std::string name;
  int32_t type = 1;
  int32_t id = 0;
  std::vector<RigidBodyDescription> rigid_bodies;
  std::vector<AssetMarkerDescription> markers;
};
struct ForcePlateDescription {
  int32_t id = 0;
  std::string serial;
  std::vector<std::string> channels;
};
struct DeviceDescription {
  int32_t id = 0;
  std::string name;
  std::string serial;
  int32_t device_type = 0;
  int32_t channel_data_type = 0;
  std::vector<std::string> channels;
};
struct CameraDescription {
  std::string name;
  float position[3] = {0, 0, 0};
  float orientation[4] = {0, 0, 0, 1};
};
struct ModelDefinitions {
  std::vector<MarkerSetDescription> marker_sets;
  std::vector<RigidBodyDescription> rigid_bodies;
  std::vector<SkeletonDescription> skeletons;
  std::vector<AssetDescription> assets;
  std::vector<ForcePlateDescription> force_plates;
  std::vector<DeviceDescription> devices;
  std::vector<CameraDescription> cameras;

  const MarkerSetDescription* find_marker_set(std::string_view name) const;
  // The id of the rigid body, skeleton or asset named `name` (the labeled markers' model id), or
  // -1 when none has that name.
  int32_t model_id(std::string_view name) const;
};
DecodeStatus decode_model_definitions(const uint8_t* payload, std::size_t size, Layout layout,
                                      ModelDefinitions& out);

// ---- NAT_FRAMEOFDATA -------------------------------------------------------------------------

struct MarkerSetView {
  std::string_view name;
  uint32_t marker_count = 0;
  const uint8_t* xyz = nullptr;  // marker_count * 3 little-endian float32, metres as sent
  // Marker `i` (< marker_count).
  void marker(std::size_t i, float out[3]) const;
};

struct LabeledMarker {
  int32_t id = 0;  // (model id << 16) | marker id within the model
  float position[3] = {0, 0, 0};
  float size = 0.0f;
  int16_t params = 0;  // kMarkerOccluded ...
  float residual = 0.0f;
  uint16_t model_id() const { return uint16_t(uint32_t(id) >> 16); }
  uint16_t marker_id() const { return uint16_t(uint32_t(id) & 0xFFFFu); }
  bool occluded() const { return (params & kMarkerOccluded) != 0; }
};

struct FrameView {
  int32_t frame_number = 0;
  uint32_t marker_set_count = 0;
  uint32_t unlabeled_count = 0;  // the legacy "other markers"
  uint32_t rigid_body_count = 0;
  uint32_t skeleton_count = 0;
  uint32_t asset_count = 0;  // 4.1+
  uint32_t labeled_count = 0;
  uint32_t force_plate_count = 0;
  uint32_t device_count = 0;
  uint32_t timecode = 0, timecode_subframe = 0;
  double timestamp = 0.0;  // seconds on the server's clock
  uint64_t stamp_mid_exposure = 0, stamp_data_received = 0, stamp_transmit = 0;  // clock ticks
  uint32_t precision_seconds = 0, precision_fraction = 0;  // 0 without the precision timestamp
  bool has_precision_timestamp = false;  // always in 4.1, never in 3.x, either way in 4.0
  int16_t params = 0;                    // kFrameRecording, kFrameModelsChanged

  bool models_changed() const { return (params & kFrameModelsChanged) != 0; }
  // Marker set `index` (< marker_set_count): a walk from the first one.
  bool marker_set(std::size_t index, MarkerSetView& out) const;
  bool find_marker_set(std::string_view name, MarkerSetView& out) const;
  // Labeled marker `i` (< labeled_count).
  LabeledMarker labeled_marker(std::size_t i) const;

  // Where the sections start (set by decode_frame).
  const uint8_t* marker_sets_begin = nullptr;
  const uint8_t* marker_sets_end = nullptr;
  const uint8_t* labeled_begin = nullptr;
};
inline constexpr std::size_t kLabeledMarkerSize = 26;  // id, xyz, size, params, residual

// The whole payload must be the frame. A 4.0 frame comes in two forms, told apart by the bytes
// left after its devices section: kFrameSuffixSize (42), or 46 with the end-of-data tag, is the
// suffix without the precision timestamp (PacketClient.cpp's 4.0); 50, or 54 with the tag, with it
// (NatNetClient.py's 4.0). Fewer than 42 bytes is truncated, any other count bad_size. A 3.x
// suffix is 42 bytes, a 4.1 one 50, each + 4 with the tag: fewer is truncated, more bad_size.
DecodeStatus decode_frame(const uint8_t* payload, std::size_t size, Layout layout, FrameView& out);

// ---- encoding (servers, tests, fuzz seeds) ---------------------------------------------------
// Every encoder writes a whole datagram (header included) into `out`, replacing its contents.
// They return false (and leave `out` unspecified) only when the payload would exceed
// kMaxPayloadSize or a string is over 255 bytes or holds a NUL.

bool encode_connect(const Version& client_version, std::vector<uint8_t>& out);
bool encode_server_info(const ServerInfo& info, std::vector<uint8_t>& out);
// Messages without a payload: NAT_REQUEST_MODELDEF, NAT_KEEPALIVE, NAT_REQUEST_FRAMEOFDATA,
// NAT_DISCONNECT.
bool encode_empty(uint16_t message_id, std::vector<uint8_t>& out);
// NAT_REQUEST ("FrameRate", "Bitstream,4.1"...) and NAT_MESSAGESTRING: a NUL-terminated string.
bool encode_string_message(uint16_t message_id, std::string_view text, std::vector<uint8_t>& out);
// NAT_RESPONSE with a 4-byte value (Motive answers "FrameRate" with a float).
bool encode_response_float(float value, std::vector<uint8_t>& out);
bool encode_response_string(std::string_view text, std::vector<uint8_t>& out);
bool encode_model_definitions(const ModelDefinitions& models, Layout layout,
                              std::vector<uint8_t>& out);

struct MarkerSetData {
  std::string_view name;
  const float* xyz = nullptr;  // marker_count * 3, metres
  std::size_t marker_count = 0;
};
struct RigidBodyData {
  int32_t id = 0;
  float position[3] = {0, 0, 0};
  float orientation[4] = {0, 0, 0, 1};
  float mean_error = 0.0f;
  int16_t params = 1;  // bit 0: tracking valid
};
struct SkeletonData {
  int32_t id = 0;
  std::vector<RigidBodyData> bones;
};
struct AssetMarkerData {
  int32_t id = 0;
  float position[3] = {0, 0, 0};
  float size = 0.0f;
  int16_t params = 0;
  float residual = 0.0f;
};
struct AssetData {
  int32_t id = 0;
  std::vector<RigidBodyData> rigid_bodies;  // 38 bytes each in a frame
  std::vector<AssetMarkerData> markers;     // 26 bytes each
};
struct AnalogData {  // a force plate or device: channels of sub-frame samples
  int32_t id = 0;
  std::vector<std::vector<float>> channels;
};
struct FrameContent {
  int32_t frame_number = 0;
  std::vector<MarkerSetData> marker_sets;
  std::vector<float> unlabeled;  // 3 per marker
  std::vector<RigidBodyData> rigid_bodies;
  std::vector<SkeletonData> skeletons;
  std::vector<AssetData> assets;  // written in 4.1 only
  std::vector<LabeledMarker> labeled;
  std::vector<AnalogData> force_plates;
  std::vector<AnalogData> devices;
  uint32_t timecode = 0, timecode_subframe = 0;
  double timestamp = 0.0;
  uint64_t stamp_mid_exposure = 0, stamp_data_received = 0, stamp_transmit = 0;
  uint32_t precision_seconds = 0, precision_fraction = 0;
  // 4.0 only: false leaves the precision timestamp out (PacketClient.cpp's form of 4.0). 3.x
  // never carries it, 4.1 always.
  bool precision_timestamp = true;
  int16_t params = 0;
};
// Writes the end-of-data tag too (as Motive).
bool encode_frame(const FrameContent& frame, Layout layout, std::vector<uint8_t>& out);

}  // namespace romface::tools::natnet
