// The viewer's runtime hosting, GL-free: timeline, frame lookup, playback replay after a scrub,
// marker regions and the overlay placement, the live source on loopback, the command line. The profile is made here from the jaw take (rest =
// frame 0, min/max over the take), so the tests do not depend on `romface profile`.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <catch2/catch.hpp>
#include <romface/romface.h>

#include "face_driver.h"
#include "frame_source.h"
#include "gltf_model.h"
#include "live_source.h"
#include "marker_overlay.h"
#include "natnet_server.h"
#include "playback.h"
#include "runtime_skeleton.h"
#include "sample_data.h"
#include "stream_packet.h"
#include "stream_receiver.h"
#include "take_source.h"
#include "temp_dir.h"
#include "trc.h"
#include "viewer_options.h"

using namespace romface_viewer;
using romface_test::kSampleData;
using romface_test::kSampleJawTrc;
using romface_test::kSampleMapping;
using romface_test::kSampleModel;

namespace {


// count frames at rate_hz, one marker.
class EvenSource final : public FrameSource {
 public:
  EvenSource(size_t count, double rate_hz) : count_(count), rate_(rate_hz) {}
  std::string description() const override { return "even"; }
  uint32_t frame_flags() const override { return ROMFACE_FRAME_RAW; }
  size_t marker_count() const override { return 1; }
  size_t frame_count() const override { return count_; }
  double rate_hz() const override { return rate_; }
  double frame_time(size_t frame) const override { return static_cast<double>(frame) / rate_; }
  void read_frame(size_t frame, float* markers) const override {
    markers[0] = markers[1] = markers[2] = static_cast<float>(frame);
  }

 private:
  size_t count_;
  double rate_;
};

std::string write_jaw_profile() {
  romface::tools::Take take;
  romface::tools::TakeError error;
  REQUIRE(romface::tools::load_trc(kSampleJawTrc, take, error));
  std::string json = "{\"format\": \"romface.profile\", \"version\": 1, \"units\": \"mm\", \"markers\": [";
  for (size_t marker = 0; marker < take.marker_count(); ++marker) {
    double rest[3], low[3], high[3];
    for (int axis = 0; axis < 3; ++axis) {
      rest[axis] = low[axis] = high[axis] = take.position(0, marker)[axis];
      for (size_t frame = 0; frame < take.frame_count(); ++frame) {
        const double value = take.position(frame, marker)[axis];
        if (std::isnan(value)) continue;
        low[axis] = std::fmin(low[axis], value);
        high[axis] = std::fmax(high[axis], value);
      }
    }
    char entry[512];
    std::snprintf(entry, sizeof entry,
                  "%s{\"name\": \"%s\", \"rest\": [%.6f, %.6f, %.6f], \"min\": [%.6f, %.6f, %.6f], "
                  "\"max\": [%.6f, %.6f, %.6f]}",
                  marker ? ", " : "", take.marker_names[marker].c_str(), rest[0], rest[1], rest[2],
                  low[0], low[1], low[2], high[0], high[1], high[2]);
    json += entry;
  }
  json += "]}";
  // Per process: CTest runs the cases of this file in parallel processes.
  const std::string path = romface_test::TempDir("viewer_host").file("viewer_jaw.profile.json");
  std::ofstream(path) << json;
  return path;
}

float max_pose_difference(const Face& a, const Face& b) {
  float largest = 0.0f;
  for (size_t bone = 0; bone < a.poses.size(); ++bone)
    for (int axis = 0; axis < 4; ++axis) {
      largest = std::fmax(largest, std::fabs(a.poses[bone].rotation[axis] - b.poses[bone].rotation[axis]));
      if (axis < 3)
        largest = std::fmax(largest, std::fabs(a.poses[bone].translation[axis] -
                                               b.poses[bone].translation[axis]));
    }
  return largest;
}

}  // namespace

TEST_CASE("frame_at finds the last frame at or before a time") {
  const EvenSource source(10, 10.0);
  CHECK(source.duration() == Approx(0.9));
  CHECK(source.frame_at(-1.0) == 0);
  CHECK(source.frame_at(0.0) == 0);
  CHECK(source.frame_at(0.3) == 3);  // 0.3 is not exactly 3 / 10.0 in binary
  CHECK(source.frame_at(0.349) == 3);
  CHECK(source.frame_at(5.0) == 9);
}

TEST_CASE("the timeline plays, stops or loops at the end, steps and clamps") {
  const EvenSource source(10, 10.0);
  Timeline timeline(source);
  timeline.advance(0.5);
  CHECK(timeline.time() == 0.0);  // paused
  timeline.toggle_playing();
  timeline.set_speed(2.0f);
  timeline.advance(0.2);
  CHECK(timeline.frame() == 4);
  timeline.advance(10.0);
  CHECK(timeline.time() == Approx(0.9));
  CHECK_FALSE(timeline.playing());
  timeline.toggle_playing();  // at the end without loop: from the start
  CHECK(timeline.time() == 0.0);
  timeline.set_loop(true);
  timeline.advance(0.5);  // 1.0 s at 2x wraps past 0.9
  CHECK(timeline.time() == Approx(0.1));
  CHECK(timeline.playing());
  timeline.step(-5);
  CHECK(timeline.frame() == 0);
  CHECK_FALSE(timeline.playing());
  timeline.step(3);
  CHECK(timeline.frame() == 3);
  timeline.set_speed(100.0f);
  CHECK(timeline.speed() == Timeline::kMaxSpeed);
  timeline.seek(-3.0);
  CHECK(timeline.time() == 0.0);
}

TEST_CASE("playback of the jaw take: the jaw opens, and a scrub back replays to the same pose") {
  romface_gltf::GltfModel model;
  std::string error;
  REQUIRE(romface_gltf::load_gltf_model(kSampleModel, model, error));
  const romface_gltf::RuntimeSkeleton skeleton(model);
  const std::string profile = write_jaw_profile();
  FaceDriver scrubbed, fresh;
  REQUIRE(scrubbed.create(profile, kSampleMapping, skeleton.desc(), ROMFACE_METHOD_ROM,
                          ROMFACE_METHOD_DIRECT, error));
  REQUIRE(fresh.create(profile, kSampleMapping, skeleton.desc(), ROMFACE_METHOD_ROM,
                       ROMFACE_METHOD_DIRECT, error));
  std::string warning;
  const auto source = open_take_source(kSampleJawTrc, scrubbed.rig(),
                                       romface_profile_metres_per_unit(scrubbed.profile()),
                                       warning, error);
  REQUIRE(source);
  CHECK(warning.empty());
  CHECK(source->frame_count() == 1590);
  CHECK(source->rate_hz() == 60.0);

  const int32_t jaw = romface_rig_bone_index(scrubbed.rig(), "jaw");
  REQUIRE(jaw >= 0);
  TakePlayback playback(*source, scrubbed);
  playback.show(60);
  CHECK(playback.frames_solved() == 61);
  const float neutral_w = scrubbed.face(0).poses[static_cast<size_t>(jaw)].rotation[3];
  playback.show(405);
  CHECK(playback.frames_solved() == 345);
  const float open_w = scrubbed.face(0).poses[static_cast<size_t>(jaw)].rotation[3];
  const auto degrees = [](float w) {
    return 2.0 * std::acos(std::fmin(1.0, static_cast<double>(w))) * 180.0 / M_PI;
  };
  const double open_degrees = degrees(open_w);
  const double neutral_degrees = degrees(neutral_w);
  INFO("jaw at frame 60: " << neutral_degrees << " deg, at frame 405: " << open_degrees << " deg");
  CHECK(neutral_degrees < 2.0);
  CHECK(open_degrees > 8.0);

  playback.show(100);  // back: reset and replay 0..100
  CHECK(playback.frames_solved() == 101);
  TakePlayback straight(*source, fresh);
  straight.show(100);
  CHECK(max_pose_difference(scrubbed.face(0), fresh.face(0)) == 0.0f);
  CHECK(max_pose_difference(scrubbed.face(1), fresh.face(1)) == 0.0f);
  playback.show(100);
  CHECK(playback.frames_solved() == 0);
}

TEST_CASE("a take that lacks profile markers warns, one without any fails naming the file") {
  romface_gltf::GltfModel model;
  std::string error;
  REQUIRE(romface_gltf::load_gltf_model(kSampleModel, model, error));
  const romface_gltf::RuntimeSkeleton skeleton(model);
  FaceDriver driver;
  REQUIRE(driver.create(write_jaw_profile(), kSampleMapping, skeleton.desc(), ROMFACE_METHOD_DEFAULT,
                        ROMFACE_METHOD_ROM, error));
  romface::tools::Take take;
  romface::tools::TakeError trc_error;
  REQUIRE(romface::tools::load_trc(kSampleJawTrc, take, trc_error));
  take.marker_names[0] = "Renamed_ForeHead_M";
  const std::string partial = romface_test::TempDir("viewer_host").file("viewer_partial.trc");
  REQUIRE(romface::tools::save_trc(partial, take, trc_error));
  std::string warning;
  auto source = open_take_source(partial, driver.rig(), 0.001, warning, error);
  REQUIRE(source);
  CHECK(warning.find("lacks 1 of the profile's 41 markers (ForeHead_M)") != std::string::npos);
  std::vector<float> markers(source->marker_count() * 3);
  source->read_frame(0, markers.data());
  CHECK(std::isnan(markers[0]));
  CHECK_FALSE(std::isnan(markers[3]));

  for (std::string& name : take.marker_names) name = "X_" + name;
  const std::string none = romface_test::TempDir("viewer_host").file("viewer_no_markers.trc");
  REQUIRE(romface::tools::save_trc(none, take, trc_error));
  CHECK_FALSE(open_take_source(none, driver.rig(), 0.001, warning, error));
  CHECK(error.find("viewer_no_markers.trc: none of the profile's 41 markers") != std::string::npos);
}

TEST_CASE("marker regions come from the names of both marker sets") {
  CHECK(marker_region("Leyebrow_Inside") == MarkerRegion::brow);
  CHECK(marker_region("Eyebrow_Center") == MarkerRegion::brow);
  CHECK(marker_region("FaceRobot_LEyebrowMid") == MarkerRegion::brow);
  CHECK(marker_region("Reye_Down") == MarkerRegion::eye);
  CHECK(marker_region("NoseHead_L") == MarkerRegion::nose);
  CHECK(marker_region("Lcheek_Outside") == MarkerRegion::cheek);
  CHECK(marker_region("Mouth_UpL1") == MarkerRegion::mouth);
  CHECK(marker_region("FaceRobot_LipLower") == MarkerRegion::mouth);
  CHECK(marker_region("Chin_R2") == MarkerRegion::jaw);
  CHECK(marker_region("FaceRobot_LJawEnd") == MarkerRegion::jaw);
  CHECK(marker_region("ForeHead_M") == MarkerRegion::other);
  CHECK(std::string(marker_region_name(MarkerRegion::jaw)) == "chin/jaw");
}

TEST_CASE("the overlay fits the rest markers beside the head") {
  const float rest[] = {-60.0f, 800.0f, 30.0f, 60.0f, 800.0f, 30.0f, 0.0f, 600.0f, 90.0f,
                        NAN, 0.0f, 0.0f};
  const glm::vec3 head_min(-0.1f, 1.4f, -0.1f), head_max(0.1f, 1.7f, 0.12f);
  const OverlayPlacement placement = fit_overlay(rest, 4, head_min, head_max);
  CHECK(placement.scale == Approx(0.7f * 0.3f / 200.0f));
  const glm::vec3 top = placement.to_model(&rest[0]);
  const glm::vec3 chin = placement.to_model(&rest[6]);
  CHECK(top.y - chin.y == Approx(0.21f));
  CHECK(placement.model_max.x < head_min.x);
  CHECK(placement.model_min.y < chin.y);
  CHECK(placement.model_max.y > top.y);
}

TEST_CASE("markers on the face: the profile's rest markers land on the skin, Z-up as Y-up") {
  romface_gltf::GltfModel model;
  std::string error;
  REQUIRE(romface_gltf::load_gltf_model(kSampleModel, model, error));
  romface_profile* profile = nullptr;
  romface_error runtime_error;
  REQUIRE(romface_profile_load_file(romface_test::kSampleProfile.c_str(), nullptr, &profile,
                                    &runtime_error) == ROMFACE_OK);
  const size_t count = romface_profile_marker_count(profile);
  std::vector<float> y_up(count * 3), z_up(count * 3);
  for (size_t m = 0; m < count; ++m) {
    romface_profile_marker_range(profile, m, &y_up[m * 3], nullptr, nullptr);
    // The same capture with z up: (x, y, z) -> (x, -z, y).
    z_up[m * 3] = y_up[m * 3];
    z_up[m * 3 + 1] = -y_up[m * 3 + 2];
    z_up[m * 3 + 2] = y_up[m * 3 + 1];
  }
  MappingOverlay identity, z_to_y;
  REQUIRE(read_mapping_overlay(R"({"capture_to_model": {"axes": ["x", "y", "z"]}})", identity, error));
  REQUIRE(read_mapping_overlay(R"({"capture_to_model": {"axes": ["x", "z", "-y"]}})", z_to_y, error));
  const double metres = romface_profile_metres_per_unit(profile);
  const OverlayPlacement a = place_on_face(model.mesh, y_up.data(), count, identity, metres);
  const OverlayPlacement b = place_on_face(model.mesh, z_up.data(), count, z_to_y, metres);
  CHECK(a.on_face);
  CHECK(a.fit_rms < 0.008f);  // within 8 mm of the skin on average
  for (size_t m = 0; m < count; ++m) {
    const glm::vec3 pa = a.to_model(&y_up[m * 3]), pb = b.to_model(&z_up[m * 3]);
    CHECK(glm::length(pa - pb) < 1e-4f);
    // On the head: inside its box (with a 1 cm margin), in front of its middle.
    CHECK(pa.x > model.mesh.bounds_min.x - 0.01f);
    CHECK(pa.x < model.mesh.bounds_max.x + 0.01f);
    CHECK(pa.y > model.mesh.bounds_min.y - 0.01f);
    CHECK(pa.y < model.mesh.bounds_max.y + 0.01f);
    CHECK(pa.z > 0.5f * (model.mesh.bounds_min.z + model.mesh.bounds_max.z));
  }
  // A mapping offset places them directly, with no fit.
  MappingOverlay offset;
  REQUIRE(read_mapping_overlay(
      R"({"capture_to_model": {"axes": ["x", "y", "z"], "scale": 0.001, "offset": [0, 0.1, 0]}})",
      offset, error));
  const OverlayPlacement c = place_on_face(model.mesh, y_up.data(), count, offset, metres);
  const glm::vec3 first = c.to_model(&y_up[0]);
  CHECK(first.x == Approx(0.001f * y_up[0]));
  CHECK(first.y == Approx(0.001f * y_up[1] + 0.1f));
  CHECK(first.z == Approx(0.001f * y_up[2]));
  CHECK_FALSE(read_mapping_overlay(R"({"capture_to_model": {"axes": ["x", "w", "z"]}})", offset, error));
  CHECK(error == "capture_to_model.axes[1] is not a signed axis name");
  romface_profile_destroy(profile);
}

TEST_CASE("a live source on loopback: status before and after frames, waiting, polling") {
  romface_gltf::GltfModel model;
  std::string error;
  REQUIRE(romface_gltf::load_gltf_model(kSampleModel, model, error));
  const romface_gltf::RuntimeSkeleton skeleton(model);
  FaceDriver driver;
  REQUIRE(driver.create(write_jaw_profile(), kSampleMapping, skeleton.desc(), ROMFACE_METHOD_ROM,
                        ROMFACE_METHOD_DIRECT, error));
  const romface_rig* rig = driver.rig();
  const size_t rig_markers = romface_rig_marker_count(rig);
  const auto source = open_live_source("127.0.0.1:0", rig,
                                       romface_profile_metres_per_unit(driver.profile()), error);
  INFO(error);
  REQUIRE(source);
  CHECK(source->frame_count() == 0);

  LiveStatus status;
  REQUIRE(source->live_status(status));
  REQUIRE(status.transport.rfind("udp 127.0.0.1:", 0) == 0);
  const std::string address = status.transport.substr(4);
  CHECK(address != "127.0.0.1:0");
  CHECK(status.message == "nothing received yet: is a sender running and sending to " + address +
                              " (romface stream TAKE --to " + address +
                              ", or the capture system's stream settings)? Check the port and "
                              "any firewall.");
  CHECK_FALSE(status.connected);
  CHECK_FALSE(status.has_frame);
  CHECK(std::isinf(status.seconds_since_frame));
  CHECK(status.markers_expected == rig_markers);
  CHECK(status.server.empty());
  const auto waited_from = std::chrono::steady_clock::now();
  CHECK_FALSE(source->wait_for_frame(0.05));
  CHECK(std::chrono::steady_clock::now() - waited_from >= std::chrono::milliseconds(45));

  // The rig's markers but the last, and one the rig lacks.
  std::vector<std::string> names;
  for (size_t marker = 0; marker + 1 < rig_markers; ++marker)
    names.emplace_back(romface_rig_marker_name(rig, marker));
  names.emplace_back("NotInTheRig");
  namespace stream = romface::tools::stream;
  romface::tools::StreamAddress to;
  REQUIRE(romface::tools::parse_stream_address(address, false, to, error));
  romface::tools::StreamSender sender;
  REQUIRE(sender.open(to, error));
  std::vector<uint8_t> packet;
  REQUIRE(stream::encode_names(7, names, 60.0, "mm", packet));
  REQUIRE(sender.send(packet, error));
  std::vector<float> xyz(names.size() * 3);
  for (size_t value = 0; value < xyz.size(); ++value) xyz[value] = static_cast<float>(value);
  REQUIRE(stream::encode_frame(7, 10, 0.0, xyz.data(), names.size(), 0, packet));
  REQUIRE(sender.send(packet, error));
  xyz[3 * 2 + 1] = NAN;  // marker 2 occluded in frame 12; frame 11 is lost
  REQUIRE(stream::encode_frame(7, 12, 2.0 / 60.0, xyz.data(), names.size(), 0, packet));
  REQUIRE(sender.send(packet, error));

  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (status.frames < 2 && std::chrono::steady_clock::now() < give_up) {
    CHECK(source->wait_for_frame(5.0));
    REQUIRE(source->live_status(status));
  }
  CHECK(status.connected);
  CHECK(status.has_frame);
  CHECK(status.frames == 2);
  CHECK(status.last_frame_number == 12);
  CHECK(status.dropped == 1);
  CHECK(status.occluded == 1);
  CHECK(status.occluded_total == 1);
  CHECK(status.markers_matched == rig_markers - 1);
  CHECK(status.rate_hz == 60.0);
  CHECK(status.details.find("received 3 accepted 2") != std::string::npos);
  if (!status.stale) CHECK(status.message.empty());

  std::vector<float> markers(rig_markers * 3);
  double time = -1.0;
  REQUIRE(source->poll(markers.data(), time));
  CHECK(time >= 0.0);
  CHECK(markers[0] == 0.0f);  // profile and stream are both in millimetres
  CHECK(markers[3 * 3 + 2] == 11.0f);
  CHECK(std::isnan(markers[3 * (rig_markers - 1)]));  // the marker the stream lacks
  CHECK_FALSE(source->wait_for_frame(0.0));  // delivered by poll()
  REQUIRE(stream::encode_frame(7, 13, 3.0 / 60.0, xyz.data(), names.size(), 0, packet));
  REQUIRE(sender.send(packet, error));
  CHECK(source->wait_for_frame(5.0));

  // No frame for longer than stale_seconds() (0.1 s at 60 Hz): stalled, all markers missing.
  REQUIRE(source->poll(markers.data(), time));
  std::this_thread::sleep_for(std::chrono::milliseconds(150));
  REQUIRE(source->live_status(status));
  CHECK(status.stale);
  CHECK(status.message.rfind("stalled 0.", 0) == 0);
  REQUIRE(source->poll(markers.data(), time));
  CHECK(std::isnan(markers[0]));
}

// The bundled head driven by the jaw profile (rom, direct), for the NatNet source's tests.
struct JawHead {
  romface_gltf::GltfModel model;
  std::unique_ptr<romface_gltf::RuntimeSkeleton> skeleton;
  FaceDriver driver;
  JawHead() {
    std::string error;
    REQUIRE(romface_gltf::load_gltf_model(kSampleModel, model, error));
    skeleton = std::make_unique<romface_gltf::RuntimeSkeleton>(model);
    REQUIRE(driver.create(write_jaw_profile(), kSampleMapping, skeleton->desc(),
                          ROMFACE_METHOD_ROM, ROMFACE_METHOD_DIRECT, error));
  }
  // Opens `server` on loopback (ports the system picks, the rig's marker names, 60 Hz) and the
  // viewer's NatNet source connected to it.
  std::unique_ptr<FrameSource> natnet(romface::tools::NatNetServerOptions server_options,
                                      romface::tools::NatNetServer& server) const {
    std::string error;
    const romface_rig* rig = driver.rig();
    server_options.command_port = 0;
    server_options.data_port = 0;
    server_options.marker_names.clear();
    for (size_t marker = 0; marker < romface_rig_marker_count(rig); ++marker)
      server_options.marker_names.emplace_back(romface_rig_marker_name(rig, marker));
    server_options.frame_rate = 60.0f;
    REQUIRE(server.open(server_options, error));
    NatNetSourceOptions options;
    options.address = "127.0.0.1:" + std::to_string(server.command_port());
    auto source =
        open_natnet_source(options, rig, romface_profile_metres_per_unit(driver.profile()), error);
    INFO(error);
    REQUIRE(source);
    return source;
  }
};

TEST_CASE("NatNet source on loopback: 4.0 frames with or without the precision timestamp, the form in the Live status") {
  JawHead head;
  std::string error;
  const size_t rig_markers = romface_rig_marker_count(head.driver.rig());
  // The SDK's PacketClient.cpp reads 4.0 without the precision timestamp, NatNetClient.py with it.
  for (bool precision : {false, true}) {
    INFO("NatNet 4.0 " << (precision ? "with" : "without") << " the precision timestamp");
    romface::tools::NatNetServerOptions server_options;
    server_options.bitstream = {4, 0, 0, 0};
    server_options.precision_timestamp = precision;
    romface::tools::NatNetServer server;
    const auto source = head.natnet(server_options, server);
    LiveStatus status;
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    // One thread: the server answers between the client's short waits.
    std::vector<float> metres(rig_markers * 3);
    for (size_t value = 0; value < metres.size(); ++value) metres[value] = 0.001f * float(value);
    int32_t number = 0;
    while (status.frames < 3 && std::chrono::steady_clock::now() < give_up) {
      server.poll();
      REQUIRE(source->live_status(status));
      if (status.connected && server.has_ready_client() && number < 3) {
        ++number;
        REQUIRE(server.send_frame(number, number / 60.0, metres.data(), error));
      }
      source->wait_for_frame(0.01);
      REQUIRE(source->live_status(status));
    }
    CHECK(status.connected);
    CHECK(status.server == "romface 0.0.0.0, NatNet 4.0");
    REQUIRE(status.frames == 3);
    CHECK(status.markers_matched == rig_markers);
    CHECK(status.last_frame_number == uint64_t(number));
    const std::string form = precision ? "precision timestamp 3/0 (with/without)"
                                       : "precision timestamp 0/3 (with/without)";
    CHECK(status.details.find(form) != std::string::npos);
    std::vector<float> markers(rig_markers * 3);
    double time = 0.0;
    REQUIRE(source->poll(markers.data(), time));
    CHECK(markers[4] == Approx(4.0f));  // metres streamed, millimetres for the profile
  }
}

TEST_CASE("NatNet source on loopback: when every frame is refused, the Live status says how many and why") {
  JawHead head;
  std::string error;
  romface::tools::NatNetServer server;
  const auto source = head.natnet({}, server);
  LiveStatus status;
  // A frame of data (message 7) whose size says 64 bytes, with 4 of them: truncated.
  const std::vector<uint8_t> truncated = {7, 0, 64, 0, 1, 2, 3, 4};
  int sent = 0;
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (std::chrono::steady_clock::now() < give_up) {
    server.poll();
    REQUIRE(source->live_status(status));
    if (status.connected && server.has_ready_client() && sent < 3) {
      REQUIRE(server.send_raw(truncated, error));
      ++sent;
    }
    source->wait_for_frame(0.01);
    REQUIRE(source->live_status(status));
    if (sent == 3 && status.details.find("bad 0/3/") != std::string::npos) break;
  }
  INFO(status.details);
  CHECK(status.frames == 0);
  CHECK_FALSE(status.has_frame);
  CHECK(status.message ==
        "model definitions received; every frame packet so far refused (3 truncated, 0 malformed, "
        "0 without the marker set or with another marker count): is the server's NatNet version "
        "the one it announced? (Live details)");
}

namespace {

// Parses `arguments` (after the program name) into `options`; the error when it fails.
std::string parse(std::vector<std::string> arguments, ViewerOptions& options) {
  arguments.insert(arguments.begin(), "romface_viewer");
  std::vector<const char*> argv;
  for (const std::string& argument : arguments) argv.push_back(argument.c_str());
  std::string error;
  const bool parsed = parse_viewer_options(static_cast<int>(argv.size()), argv.data(), options, error);
  return parsed ? std::string() : error;
}

}  // namespace

TEST_CASE("options: --listen renders headless, --live-timeout bounds the wait") {
  const std::vector<std::string> live = {"head.glb", "--profile", "p.json", "--mapping", "m.json",
                                         "--listen", "127.0.0.1:9763"};
  auto with = [&](std::vector<std::string> more) {
    std::vector<std::string> arguments = live;
    arguments.insert(arguments.end(), more.begin(), more.end());
    return arguments;
  };
  ViewerOptions options;
  CHECK(parse(with({"--frames", "3", "--out-dir", "out"}), options).empty());
  CHECK(options.live());
  CHECK(options.headless());
  CHECK(options.frame_count == 3);
  CHECK(options.live_timeout_seconds == 10.0f);
  CHECK(parse(with({"--screenshot", "live.png", "--live-timeout", "1.5"}), options).empty());
  CHECK(options.live_timeout_seconds == 1.5f);
  CHECK(parse(with({"--ui-screenshot", "panel.png", "--live-timeout", "5"}), options).empty());
  CHECK(parse(with({}), options).empty());
  CHECK_FALSE(options.headless());

  CHECK(parse(with({"--frames", "3", "--out-dir", "out", "--live-timeout", "0"}), options) ==
        "--live-timeout: \"0\" is not a number of seconds in (0, 3600]");
  CHECK(parse(with({"--frames", "3", "--out-dir", "out", "--live-timeout", "soon"}), options) ==
        "--live-timeout: \"soon\" is not a number of seconds in (0, 3600]");
  CHECK(parse(with({"--frames", "3", "--out-dir", "out", "--live-timeout"}), options) ==
        "--live-timeout needs a value");
  CHECK(parse(with({"--live-timeout", "2"}), options) ==
        "--live-timeout is for live renders (--listen or --natnet with --frames, --screenshot or "
        "--ui-screenshot)");
  CHECK(parse({"head.glb", "--profile", "p.json", "--mapping", "m.json", "--take", "t.trc",
               "--screenshot", "x.png", "--live-timeout", "2"},
              options) ==
        "--live-timeout is for live renders (--listen or --natnet with --frames, --screenshot or "
        "--ui-screenshot)");
  CHECK(parse(with({"--frames", "3", "--out-dir", "out", "--fps", "30"}), options) ==
        "--fps is for takes: with --listen, --frames renders one image per arriving frame");
  CHECK(parse(with({"--take", "t.trc"}), options) == "--take and --listen exclude each other");
  CHECK(parse({"head.glb", "--frames", "3", "--out-dir", "out"}, options) ==
        "--frames needs a take (--take) or a live source (--listen or --natnet)");
  CHECK(parse({"head.glb", "--listen", "127.0.0.1:9763"}, options) ==
        "--profile, --mapping and --take (or --listen or --natnet) go together");
}

TEST_CASE("options: --natnet is a live source, with its own flags") {
  const std::vector<std::string> base = {"head.glb", "--profile", "p.json", "--mapping", "m.json"};
  auto with = [&](std::vector<std::string> more) {
    std::vector<std::string> arguments = base;
    arguments.insert(arguments.end(), more.begin(), more.end());
    return arguments;
  };
  ViewerOptions options;
  CHECK(parse(with({"--natnet", "192.168.1.20", "--marker-set", "Face", "--local", "192.168.1.30",
                    "--multicast", "239.255.42.99", "--frames", "2", "--out-dir", "out"}),
              options)
            .empty());
  CHECK(options.live());
  CHECK(options.headless());
  CHECK(std::string(options.live_option()) == "--natnet");
  CHECK(options.natnet_address == "192.168.1.20");
  CHECK(options.marker_set == "Face");
  CHECK(options.natnet_local == "192.168.1.30");
  CHECK(options.natnet_multicast == "239.255.42.99");
  CHECK(parse(with({"--natnet", "127.0.0.1", "--listen", "127.0.0.1:9763"}), options) ==
        "--listen and --natnet exclude each other");
  CHECK(parse(with({"--natnet", "127.0.0.1", "--take", "t.trc"}), options) ==
        "--take and --natnet exclude each other");
  CHECK(parse(with({"--take", "t.trc", "--marker-set", "Face"}), options) == "--marker-set needs --natnet");
  CHECK(parse(with({"--take", "t.trc", "--local", "10.0.0.2"}), options) == "--local needs --natnet");
  CHECK(parse(with({"--natnet", "127.0.0.1", "--frames", "3", "--out-dir", "o", "--fps", "30"}), options) ==
        "--fps is for takes: with --natnet, --frames renders one image per arriving frame");
  CHECK(parse(with({"--natnet"}), options) == "--natnet needs a value");
  CHECK(parse(with({"--natnet", "127.0.0.1", "--refine"}), options).empty());
  CHECK(options.refine);
  CHECK(parse({"head.glb", "--refine"}, options) ==
        "--refine needs --profile, --mapping and a take or a live source");
}
