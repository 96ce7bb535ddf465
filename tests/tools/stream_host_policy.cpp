// The recommended host behaviour of docs/stream.md, on a simulated clock: a viewer rendering at
// 144 Hz fed a 60 Hz stream. Solving the latest frame while it is fresh follows the stream; a
// stall then goes through the runtime's dropout policy (hold, then ease to rest). Solving an
// all-NaN frame on every rendered frame without a new packet would freeze the face instead.
#include <catch2/catch.hpp>

#include <chrono>
#include <cmath>
#include <limits>
#include <vector>

#include "romface/romface.h"
#include "stream_packet.h"
#include "stream_receiver.h"
#include "test_rigs.h"

namespace stream = romface::tools::stream;
using romface::tools::StreamReceiver;
using namespace romface_test;

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr double kRenderHz = 144.0;
constexpr double kStreamHz = 60.0;

// One marker "m" (range -10..10 mm) driving bone "lip" (+-10 mm): bone y = marker y / 1000.
struct OneMarkerRig {
  Profile profile;
  Mapping mapping;
  Rig rig;
  Solver solver;
  OneMarkerRig() {
    Skeleton sk;
    sk.add("lip", -1, glm::vec3(0.0f, 0.0f, 0.1f));
    json markers = json::array({marker_json("m", glm::vec3(0), glm::vec3(-10), glm::vec3(10))});
    json bones = json::array({{{"bone", "lip"}, {"marker", "m"},
                               {"limits", {{"min", {-0.01, -0.01, -0.01}}, {"max", {0.01, 0.01, 0.01}}}}}});
    romface_error err{};
    REQUIRE(load_profile(profile_json(markers), &profile.p, &err) == ROMFACE_OK);
    REQUIRE(load_mapping(mapping_json(bones), &mapping.m, &err) == ROMFACE_OK);
    const romface_skeleton_desc d = sk.desc();
    REQUIRE(romface_rig_create(profile.p, mapping.m, &d, nullptr, &rig.r, &err) == ROMFACE_OK);
    romface_solver_desc desc = romface_default_solver_desc();  // hold 0.25 s, ease 0.5 s
    REQUIRE(romface_solver_create(rig.r, &desc, &solver.s, &err) == ROMFACE_OK);
  }
};

float marker_y(uint64_t frame) { return 8.0f * float(frame) / float(kStreamHz); }  // 8 mm/s

enum class Policy { recommended, nan_without_new_packet };

struct Run {
  std::vector<float> bone_y;     // per rendered frame
  std::vector<uint32_t> status;  // bone status per rendered frame
};

// Streams frames 0..stream_frames-1 at 60 Hz, renders `seconds` at 144 Hz.
Run simulate(Policy policy, uint64_t stream_frames, double seconds) {
  OneMarkerRig r;
  StreamReceiver receiver;
  receiver.set_marker_order({romface_rig_marker_name(r.rig.r, 0)});
  const StreamReceiver::Clock::time_point t0{};
  auto at = [&](double s) {
    return t0 + std::chrono::duration_cast<StreamReceiver::Clock::duration>(std::chrono::duration<double>(s));
  };
  std::vector<uint8_t> packet;
  REQUIRE(stream::encode_names(1, {"m"}, kStreamHz, "mm", packet));
  receiver.process_datagram(packet.data(), packet.size(), t0);
  uint64_t next_frame = 0;
  uint64_t seen_sequence = 0;
  Run run;
  for (int i = 0; double(i) / kRenderHz < seconds; ++i) {
    const double t = double(i) / kRenderHz;
    while (next_frame < stream_frames && double(next_frame) / kStreamHz <= t) {  // what poll() reads
      const float xyz[3] = {0.0f, marker_y(next_frame), 0.0f};
      REQUIRE(stream::encode_frame(1, next_frame, double(next_frame) / kStreamHz, xyz, 1, 0, packet));
      receiver.process_datagram(packet.data(), packet.size(), at(double(next_frame) / kStreamHz));
      ++next_frame;
    }
    const float all_missing[3] = {kNaN, kNaN, kNaN};
    const float* markers = receiver.markers_for_solve(at(t));
    if (policy == Policy::nan_without_new_packet) {
      markers = receiver.latest().sequence != seen_sequence ? receiver.latest().markers.data() : all_missing;
      seen_sequence = receiver.latest().sequence;
    }
    romface_frame frame{markers, receiver.marker_count(), t, ROMFACE_FRAME_CLEANED};
    romface_transform pose;
    REQUIRE(romface_solve(r.solver.s, &frame, &pose, 1) == ROMFACE_OK);
    run.bone_y.push_back(pose.translation[1]);
    run.status.push_back(romface_solver_bone_status(r.solver.s)[0]);
  }
  return run;
}

std::size_t render_frame_at(double seconds) { return std::size_t(std::ceil(seconds * kRenderHz)); }

}  // namespace

TEST_CASE("recommended policy: a 144 Hz host follows a 60 Hz stream within one stream frame") {
  const Run run = simulate(Policy::recommended, 60, 1.0);
  for (std::size_t i = 0; i < run.bone_y.size(); ++i) {
    const double t = double(i) / kRenderHz;
    const uint64_t latest = uint64_t(std::floor(t * kStreamHz + 1e-9));
    INFO("render frame " << i);
    CHECK(run.bone_y[i] == Approx(double(marker_y(latest)) / 1000.0).margin(1e-6));
    CHECK((run.status[i] & (ROMFACE_BONE_HELD | ROMFACE_BONE_EASING)) == 0);
  }
}

TEST_CASE("an all-NaN frame on every rendered frame without a new packet freezes the face") {
  const Run run = simulate(Policy::nan_without_new_packet, 60, 1.0);
  // After a second the marker is at ~7.9 mm (bone 7.9 mm); the bone is still at the first frame.
  CHECK(run.bone_y.back() == Approx(0.0).margin(1e-6));
}

TEST_CASE("a stalled stream holds, then eases to rest") {
  // 0.5 s of stream (last frame 29 at 0.483 s, marker 3.87 mm), then nothing for 1.5 s.
  const Run run = simulate(Policy::recommended, 30, 2.0);
  const double last_arrival = 29.0 / kStreamHz;
  const float last = marker_y(29) / 1000.0f;
  const double stale = 0.1, hold = 0.25, ease = 0.5;
  // Fresh for 0.1 s: solved again, live.
  for (std::size_t i = render_frame_at(last_arrival); i < render_frame_at(last_arrival + stale) - 1; ++i) {
    CHECK(run.bone_y[i] == Approx(last).margin(1e-6));
    CHECK((run.status[i] & ROMFACE_BONE_HELD) == 0);
  }
  // Then held for hold_seconds ...
  for (std::size_t i = render_frame_at(last_arrival + stale) + 1; i < render_frame_at(last_arrival + stale + hold) - 1; ++i) {
    CHECK(run.bone_y[i] == Approx(last).margin(1e-6));
    CHECK((run.status[i] & ROMFACE_BONE_HELD) != 0);
  }
  // ... then eased to rest (never past it, never up again) and resting.
  float previous = last;
  for (std::size_t i = render_frame_at(last_arrival + stale + hold) + 1; i < run.bone_y.size(); ++i) {
    CHECK((run.status[i] & ROMFACE_BONE_EASING) != 0);
    CHECK(run.bone_y[i] <= previous + 1e-7f);
    CHECK(run.bone_y[i] >= 0.0f);
    previous = run.bone_y[i];
  }
  CHECK(run.bone_y[render_frame_at(last_arrival + stale + hold + ease) + 1] == Approx(0.0).margin(1e-7));
  CHECK(run.bone_y.back() == Approx(0.0).margin(1e-7));
}
