// Live ROM refinement (romface_refine_desc): a live actor wider than the profile reaches the
// bones' limits once the refinement settles, one spike changes nothing, the range never narrows,
// reset forgets, and the solve still allocates nothing.
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "test_rigs.h"

using namespace romface_test;

namespace {

constexpr double kRate = 120.0;

// One marker with a +-10 mm profile range on y driving one bone +-10 mm (1:1 in metres/1000).
struct OneBone {
  Skeleton sk;
  Profile p;
  Mapping m;
  Rig r;
  Solver s;
  explicit OneBone(bool refine, const char* method = "rom", AllocationCounter* counter = nullptr) {
    sk.add("lip", -1, glm::vec3(0.0f, 0.1f, 0.0f));
    json markers = json::array({marker_json("m", glm::vec3(0), glm::vec3(-10), glm::vec3(10))});
    json bones = json::array({{{"bone", "lip"}, {"marker", "m"},
                               {"limits", {{"space", "local"}, {"min", {-0.01, -0.01, -0.01}},
                                           {"max", {0.01, 0.01, 0.01}}}}}});
    romface_error err{};
    REQUIRE(load_profile(profile_json(markers), &p.p, &err) == ROMFACE_OK);
    REQUIRE(load_mapping(mapping_json(bones, method), &m.m, &err) == ROMFACE_OK);
    const romface_skeleton_desc d = sk.desc();
    REQUIRE(romface_rig_create(p.p, m.m, &d, nullptr, &r.r, &err) == ROMFACE_OK);
    romface_solver_desc desc = romface_default_solver_desc();
    desc.refine.enabled = refine ? 1 : 0;
    if (counter) desc.allocator = counter->allocator();
    REQUIRE(romface_solver_create(r.r, &desc, &s.s, &err) == ROMFACE_OK);
  }
  // Solves y (mm) at frame `k`; returns the bone's offset from rest in mm.
  float solve(int k, float y) {
    const float xyz[3] = {0.0f, y, 0.0f};
    romface_frame frame{xyz, 1, double(k) / kRate, ROMFACE_FRAME_CLEANED};
    romface_transform pose;
    REQUIRE(romface_solve(s.s, &frame, &pose, 1) == ROMFACE_OK);
    return (pose.translation[1] - 0.1f) * 1000.0f;
  }
  float range_max_y() const {
    float lo[3], hi[3];
    REQUIRE(romface_solver_marker_range(s.s, 0, lo, hi) == ROMFACE_OK);
    return hi[1];
  }
  float range_min_y() const {
    float lo[3], hi[3];
    REQUIRE(romface_solver_marker_range(s.s, 0, lo, hi) == ROMFACE_OK);
    return lo[1];
  }
};

// A live take 20 % wider than the profile: y = 12 sin(2 pi 0.5 t) mm.
float wide(int k) { return 12.0f * float(std::sin(2.0 * 3.14159265358979 * 0.5 * double(k) / kRate)); }

}  // namespace

TEST_CASE("refinement: a live take 20% wider than the profile reaches its limits once settled", "[refine]") {
  for (const char* method : {"rom", "rom_thesis"}) {
    INFO("method " << method);
    OneBone plain(false, method), refined(true, method);
    const int frames = int(6.0 * kRate);  // 3 cycles of 2 s
    float plain_peak = 0, refined_peak = 0, refined_trough = 0;
    int plain_clamped = 0, refined_clamped_late = 0;
    for (int k = 0; k < frames; ++k) {
      const float y = wide(k);
      const float a = plain.solve(k, y), b = refined.solve(k, y);
      if (std::fabs(a) >= 9.999f) ++plain_clamped;
      if (k >= frames - int(2.0 * kRate)) {  // the last cycle: settled
        refined_peak = std::max(refined_peak, b);
        refined_trough = std::min(refined_trough, b);
        plain_peak = std::max(plain_peak, a);
        // Settled: the bone follows the whole excursion, clamped only at the very top.
        if (std::fabs(y) < 11.5f && std::fabs(b) >= 9.999f) ++refined_clamped_late;
      }
    }
    // Without refinement the bone sits on its limit for every sample beyond 10 mm.
    CHECK(plain_clamped > int(0.2 * frames));
    CHECK(plain_peak == Approx(10.0f).margin(1e-3));
    // With it, the live extremes map onto the limits (within 2 %: the range converges from below).
    CHECK(refined_peak == Approx(10.0f).margin(0.2));
    CHECK(refined_trough == Approx(-10.0f).margin(0.2));
    CHECK(refined_clamped_late == 0);
    // The learned range is the level the live peak held for confirm_seconds (0.1 s): 97-99 % of
    // a 0.5 Hz sine's 12 mm, never more than the peak.
    CHECK(refined.range_max_y() >= 11.6f);
    CHECK(refined.range_max_y() <= 12.0f);
    CHECK(refined.range_min_y() <= -11.6f);
    CHECK(refined.range_min_y() >= -12.0f);
    // Halfway (6 mm live) maps to half the bone's range once settled.
    const int k = frames;  // continue in time
    CHECK(refined.solve(k, 6.0f) == Approx(5.0f).margin(0.15));
  }
}

TEST_CASE("refinement: a single 10x spike, or a short burst, changes nothing", "[refine]") {
  OneBone plain(false), refined(true);
  int k = 0;
  for (; k < int(kRate); ++k) {  // a second within the profile
    const float y = 8.0f * float(std::sin(double(k) * 0.1));
    CHECK(refined.solve(k, y) == plain.solve(k, y));
  }
  // One frame at 10x the range, then 3 frames (25 ms < confirm 0.1 s) at 11 mm.
  refined.solve(k, 100.0f);
  plain.solve(k++, 100.0f);
  for (int i = 0; i < 3; ++i, ++k) {
    refined.solve(k, 11.0f);
    plain.solve(k, 11.0f);
  }
  CHECK(refined.range_max_y() == 10.0f);
  for (int i = 0; i < int(kRate); ++i, ++k) {
    const float y = 8.0f * float(std::sin(double(k) * 0.1));
    CHECK(refined.solve(k, y) == plain.solve(k, y));
  }
  // A sustained 10x (a swapped marker) is an outlier too: never widens.
  for (int i = 0; i < int(kRate); ++i, ++k) refined.solve(k, 100.0f);
  CHECK(refined.range_max_y() == 10.0f);
}

TEST_CASE("refinement: the range never narrows, the bone never jumps, reset forgets", "[refine]") {
  OneBone refined(true);
  int k = 0;
  float last = 0.0f, worst_step = 0.0f;
  // Hold at 11.5 mm for 2.5 s: the range widens to 11.5, the bone eases down from its limit.
  for (; k < int(2.5 * kRate); ++k) {
    const float b = refined.solve(k, 11.5f);
    if (k > 0) worst_step = std::max(worst_step, std::fabs(b - last));
    last = b;
  }
  CHECK(refined.range_max_y() == Approx(11.5f).margin(0.1));
  // The blend (0.5 s time constant): no step larger than 2 % of the range per frame.
  CHECK(worst_step < 0.2f);
  // A quiet second: still 11.5 (never narrows back), and never below the profile's.
  for (int i = 0; i < int(kRate); ++i, ++k) refined.solve(k, 0.0f);
  CHECK(refined.range_max_y() == Approx(11.5f).margin(0.1));
  CHECK(refined.range_min_y() == -10.0f);
  romface_solver_reset(refined.s.s);
  CHECK(refined.range_max_y() == 10.0f);
  CHECK(refined.solve(0, 10.0f) == Approx(10.0f).margin(1e-4));
}

TEST_CASE("refinement: displacement and direct bones ignore it", "[refine]") {
  for (const char* method : {"displacement", "direct"}) {
    OneBone plain(false, method), refined(true, method);
    for (int k = 0; k < int(2 * kRate); ++k)
      CHECK(refined.solve(k, wide(k)) == plain.solve(k, wide(k)));
  }
}

TEST_CASE("refinement: no allocation while solving, bad settings refused", "[refine]") {
  AllocationCounter counter;
  OneBone refined(true, "rom", &counter);
  const long before = counter.allocations;
  for (int k = 0; k < int(3 * kRate); ++k) refined.solve(k, wide(k));
  CHECK(counter.allocations == before);

  romface_solver_desc desc = romface_default_solver_desc();
  CHECK(desc.refine.enabled == 0);
  CHECK(desc.refine.confirm_seconds == 0.1f);
  CHECK(desc.refine.gate == 1.0f);
  CHECK(desc.refine.blend_seconds == 0.5f);
  desc.refine.enabled = 1;
  desc.refine.gate = 0.0f;
  romface_solver* s = nullptr;
  romface_error err{};
  CHECK(romface_solver_create(refined.r.r, &desc, &s, &err) == ROMFACE_ERROR_INVALID_VALUE);
  CHECK(std::string(err.message) == "romface_solver_desc: refine: solver setting refine is out of range");
  desc.refine.gate = 1.0f;
  desc.refine.blend_seconds = std::nanf("");
  CHECK(romface_solver_create(refined.r.r, &desc, &s, &err) == ROMFACE_ERROR_INVALID_VALUE);
  CHECK(s == nullptr);
  float lo[3], hi[3];
  CHECK(romface_solver_marker_range(refined.s.s, 1, lo, hi) == ROMFACE_ERROR_INVALID_ARGUMENT);
  CHECK(romface_solver_marker_range(nullptr, 0, lo, hi) == ROMFACE_ERROR_INVALID_ARGUMENT);
}
