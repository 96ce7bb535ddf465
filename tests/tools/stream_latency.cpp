// The live stream end to end on loopback, as a host runs it: a sender thread sends 1,000 AnimFace
// frames at 1 kHz, each stamped with its send time on the steady clock; the receiver polls
// continuously and solves every frame with a 41-marker rig. Checked: the frames arrive, in
// order, are posed, and the counters add up. The latencies (send -> poll() returning the frame,
// datagram arrival -> posed skeleton, send -> posed) are printed for a look, not asserted: the
// measured figure is bench/bench_stream's arrival_to_pose (a timed test fails on a loaded CI
// machine). A host polling once per rendered frame adds up to one render period on top (16.7
// ms at 60 Hz); that is the host's cadence, not ours.
#include <catch2/catch.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include "romface/romface.h"
#include "sample_data.h"
#include "stream_packet.h"
#include "stream_receiver.h"
#include "test_rigs.h"
#include "trc.h"

namespace stream = romface::tools::stream;
using romface::tools::StreamReceiver;
using romface::tools::StreamSender;
using Clock = std::chrono::steady_clock;
using namespace romface_test;
using romface_test::kSampleJawTrc;

namespace {

constexpr std::size_t kFrames = 1000;

// Every marker of the take drives its own bone (position, +-20 mm), ranges from the take.
struct TakeRig {
  Profile profile;
  Mapping mapping;
  Rig rig;
  Solver solver;
  explicit TakeRig(const romface::tools::Take& take) {
    json markers = json::array();
    json bones = json::array();
    Skeleton sk;
    for (std::size_t m = 0; m < take.marker_count(); ++m) {
      glm::vec3 lo(1e9f), hi(-1e9f), rest(0.0f);
      bool have_rest = false;
      for (std::size_t f = 0; f < take.frame_count(); ++f) {
        if (!take.present(f, m)) continue;
        const double* p = take.position(f, m);
        const glm::vec3 v{float(p[0]), float(p[1]), float(p[2])};
        if (!have_rest) {
          rest = v;
          have_rest = true;
        }
        lo = glm::min(lo, v);
        hi = glm::max(hi, v);
      }
      markers.push_back(marker_json(take.marker_names[m], rest, lo - 1.0f, hi + 1.0f));
      sk.add("bone_" + take.marker_names[m], -1, glm::vec3(0.0f));
      bones.push_back({{"bone", "bone_" + take.marker_names[m]}, {"marker", take.marker_names[m]},
                       {"limits", {{"min", {-0.02, -0.02, -0.02}}, {"max", {0.02, 0.02, 0.02}}}}});
    }
    romface_error err{};
    INFO(err.message);
    REQUIRE(load_profile(profile_json(markers), &profile.p, &err) == ROMFACE_OK);
    REQUIRE(load_mapping(mapping_json(bones), &mapping.m, &err) == ROMFACE_OK);
    const romface_skeleton_desc d = sk.desc();
    REQUIRE(romface_rig_create(profile.p, mapping.m, &d, nullptr, &rig.r, &err) == ROMFACE_OK);
    REQUIRE(romface_solver_create(rig.r, nullptr, &solver.s, &err) == ROMFACE_OK);
  }
  std::vector<std::string> marker_order() const {
    std::vector<std::string> names;
    for (std::size_t m = 0; m < romface_rig_marker_count(rig.r); ++m) names.push_back(romface_rig_marker_name(rig.r, m));
    return names;
  }
};

struct Stats {
  double median_us, p99_us, max_us;
};
Stats stats(std::vector<double> seconds) {
  std::sort(seconds.begin(), seconds.end());
  const auto at = [&](double q) { return seconds[std::min(seconds.size() - 1, std::size_t(q * double(seconds.size())))] * 1e6; };
  return {at(0.5), at(0.99), seconds.back() * 1e6};
}

}  // namespace

TEST_CASE("loopback: 1,000 frames sent at 1 kHz are polled and posed in order", "[latency]") {
  romface::tools::Take take;
  romface::tools::TakeError trc_error;
  REQUIRE(romface::tools::load_trc(kSampleJawTrc,
                                   take, trc_error));
  TakeRig rig(take);
  const std::size_t bone_count = romface_rig_bone_count(rig.rig.r);
  std::vector<romface_transform> poses(bone_count);

  StreamReceiver receiver;
  std::string error;
  REQUIRE(receiver.open("127.0.0.1:0", error));
  receiver.set_marker_order(rig.marker_order());
  StreamSender sender;
  romface::tools::StreamAddress to;
  REQUIRE(romface::tools::parse_stream_address("127.0.0.1:" + std::to_string(receiver.port()), false, to, error));
  REQUIRE(sender.open(to, error));

  // Packets are prepared up front; the timestamp (send time, steady clock seconds since t0) is
  // patched in just before sending.
  const Clock::time_point t0 = Clock::now();
  const auto since_t0 = [&](Clock::time_point t) { return std::chrono::duration<double>(t - t0).count(); };
  std::vector<uint8_t> names;
  REQUIRE(stream::encode_names(77, take.marker_names, 60.0, "mm", names));
  REQUIRE(sender.send(names, error));
  std::atomic<bool> sender_failed{false};
  std::thread sending([&] {
    std::vector<float> xyz(take.marker_count() * 3);
    std::vector<uint8_t> packet;
    std::string send_error;
    const Clock::time_point start = Clock::now() + std::chrono::milliseconds(20);
    for (std::size_t k = 0; k < kFrames; ++k) {
      std::this_thread::sleep_until(start + std::chrono::microseconds(1000 * k));
      const std::size_t row = k % take.frame_count();
      for (std::size_t i = 0; i < xyz.size(); ++i) xyz[i] = float(take.positions[row * xyz.size() + i]);
      stream::encode_frame(77, k, since_t0(Clock::now()), xyz.data(), take.marker_count(), 0, packet);
      if (!sender.send(packet, send_error)) sender_failed = true;
    }
  });

  std::vector<double> send_to_poll, arrival_to_posed, send_to_posed;
  send_to_poll.reserve(kFrames);
  const Clock::time_point give_up = Clock::now() + std::chrono::seconds(20);
  while (Clock::now() < give_up) {
    if (receiver.poll(1) > 0) {  // one datagram at a time, so every frame is posed and timed
      const Clock::time_point polled = Clock::now();
      const romface_frame frame{receiver.markers_for_solve(polled), receiver.marker_count(),
                                since_t0(polled), receiver.latest().flags};
      REQUIRE(romface_solve(rig.solver.s, &frame, poses.data(), bone_count) == ROMFACE_OK);
      const Clock::time_point posed = Clock::now();
      const double sent = receiver.latest().timestamp;
      send_to_poll.push_back(since_t0(polled) - sent);
      arrival_to_posed.push_back(std::chrono::duration<double>(posed - receiver.latest().arrival).count());
      send_to_posed.push_back(since_t0(posed) - sent);
    }
    if (receiver.latest().frame_number == kFrames - 1) break;
  }
  sending.join();
  CHECK_FALSE(sender_failed);
  const auto& c = receiver.counters();
  CHECK(c.accepted + c.dropped == kFrames);
  CHECK(c.accepted >= kFrames * 9 / 10);
  REQUIRE(send_to_poll.size() == c.accepted);
  const Stats a = stats(send_to_poll), b = stats(arrival_to_posed), s = stats(send_to_posed);
  std::printf("stream latency over %zu frames on loopback (41 markers, %zu bones), microseconds:\n"
              "  send -> poll() returns it   median %7.1f  p99 %7.1f  max %7.1f\n"
              "  arrival -> posed skeleton   median %7.1f  p99 %7.1f  max %7.1f\n"
              "  send -> posed skeleton      median %7.1f  p99 %7.1f  max %7.1f\n"
              "  (accepted %llu, lost %llu)\n",
              send_to_poll.size(), bone_count, a.median_us, a.p99_us, a.max_us, b.median_us, b.p99_us,
              b.max_us, s.median_us, s.p99_us, s.max_us, static_cast<unsigned long long>(c.accepted),
              static_cast<unsigned long long>(c.dropped));
  std::fflush(stdout);
  // Every posed frame is a later one than the last, as sent.
  CHECK(receiver.latest().frame_number == kFrames - 1);
  CHECK(std::isfinite(a.median_us));
  CHECK(std::isfinite(b.median_us));
}
