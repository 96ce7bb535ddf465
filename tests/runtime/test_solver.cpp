// Solve semantics (docs/method.md sections 4 and 5.2): rest maps to rest, extremes to limits, forward kinematics
// of the output reproduces every model-space target, garbage input stays finite and in limits,
// missing markers hold then ease, rotated parents carry their children.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "test_rigs.h"

using namespace romface_test;

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// A random rig: bones in shuffled order (children may precede parents), rotated and scaled
// parents, a marker per driven bone, model-space position limits, some rotational bones.
struct RandomRig {
  Skeleton skeleton;
  json profile_markers = json::array();
  json bones = json::array();
  struct Drive {
    size_t bone;
    size_t marker;
    bool position;
    bool rotation;
    glm::dvec3 lim_min, lim_max;
    glm::dvec3 axis;
    int driver_axis;
    double driver_sign;
    double min_rad, max_rad;
  };
  std::vector<Drive> drives;
  std::vector<glm::vec3> m_rest, m_min, m_max;

  RandomRig(uint32_t seed, size_t bone_count) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f), pos(0.0f, 1.0f);
    // Parent-first generation, then a shuffle of the storage order.
    std::vector<int32_t> gen_parent(bone_count, -1);
    for (size_t i = 1; i < bone_count; ++i)
      gen_parent[i] = int32_t(std::uniform_int_distribution<size_t>(0, i - 1)(rng));
    std::vector<size_t> slot(bone_count);
    for (size_t i = 0; i < bone_count; ++i) slot[i] = i;
    std::shuffle(slot.begin(), slot.end(), rng);
    std::vector<size_t> gen_of_slot(bone_count);
    for (size_t i = 0; i < bone_count; ++i) gen_of_slot[slot[i]] = i;
    for (size_t s = 0; s < bone_count; ++s) {
      const size_t g = gen_of_slot[s];
      const int32_t parent = gen_parent[g] < 0 ? -1 : int32_t(slot[size_t(gen_parent[g])]);
      const glm::quat r = glm::normalize(glm::quat(1.0f + pos(rng), 0.6f * u(rng), 0.6f * u(rng),
                                                   0.6f * u(rng)));
      const glm::vec3 sc(0.8f + 0.4f * pos(rng), 0.8f + 0.4f * pos(rng), 0.8f + 0.4f * pos(rng));
      skeleton.add("bone" + std::to_string(s), parent,
                   glm::vec3(0.03f * u(rng), 0.03f * u(rng), 0.03f * u(rng)), r, sc);
    }
    const std::vector<glm::dmat4> rest_model = compose(skeleton.parents, skeleton.rest);
    for (size_t b = 0; b < bone_count; ++b) {
      if (pos(rng) < 0.25f) continue;  // some bones stay undriven
      Drive d{};
      d.bone = b;
      d.marker = m_rest.size();
      const float kind = pos(rng);
      d.position = kind < 0.8f;
      d.rotation = kind >= 0.6f;
      const glm::vec3 rest(200.0f * u(rng), 200.0f * u(rng), 200.0f * u(rng));
      const glm::vec3 lo = rest - glm::vec3(1 + 9 * pos(rng), 1 + 9 * pos(rng), 1 + 9 * pos(rng));
      const glm::vec3 hi = rest + glm::vec3(1 + 9 * pos(rng), 1 + 9 * pos(rng), 1 + 9 * pos(rng));
      m_rest.push_back(rest);
      m_min.push_back(lo);
      m_max.push_back(hi);
      const std::string marker = "m" + std::to_string(d.marker);
      profile_markers.push_back(marker_json(marker, rest, lo, hi));
      json bone{{"bone", skeleton.names[b]}, {"marker", marker}};
      bone["drive"] = d.position && d.rotation ? "both" : (d.position ? "position" : "rotation");
      if (d.position) {
        const glm::dvec3 at(rest_model[b][3]);
        d.lim_min = at - glm::dvec3(0.002 + 0.01 * double(pos(rng)), 0.002 + 0.01 * double(pos(rng)),
                                    0.002 + 0.01 * double(pos(rng)));
        d.lim_max = at + glm::dvec3(0.002 + 0.01 * double(pos(rng)), 0.002 + 0.01 * double(pos(rng)),
                                    0.002 + 0.01 * double(pos(rng)));
        bone["limits"] = {{"space", "model"},
                          {"min", {d.lim_min.x, d.lim_min.y, d.lim_min.z}},
                          {"max", {d.lim_max.x, d.lim_max.y, d.lim_max.z}}};
      }
      if (d.rotation) {
        d.axis = glm::normalize(glm::dvec3(u(rng), u(rng), u(rng)) + glm::dvec3(0, 0, 0.01));
        d.driver_axis = int(std::uniform_int_distribution<int>(0, 2)(rng));
        d.driver_sign = pos(rng) < 0.5f ? -1.0 : 1.0;
        const double min_deg = -(5.0 + 25.0 * double(pos(rng)));
        const double max_deg = 5.0 + 25.0 * double(pos(rng));
        d.min_rad = glm::radians(min_deg);
        d.max_rad = glm::radians(max_deg);
        const char* axes[] = {"x", "y", "z"};
        bone["rotation"] = json::array({{{"axis", {d.axis.x, d.axis.y, d.axis.z}},
                                         {"driver", std::string(d.driver_sign < 0 ? "-" : "") +
                                                        axes[d.driver_axis]},
                                         {"min_deg", min_deg},
                                         {"max_deg", max_deg}}});
      }
      bones.push_back(bone);
      drives.push_back(d);
    }
  }

  std::vector<float> rest_frame() const {
    std::vector<float> f;
    for (const glm::vec3& r : m_rest) f.insert(f.end(), {r.x, r.y, r.z});
    return f;
  }
  // Markers spread over their range and 25% beyond it on both sides.
  std::vector<float> random_frame(std::mt19937& rng) const {
    std::uniform_real_distribution<float> t(-0.25f, 1.25f);
    std::vector<float> f;
    for (size_t m = 0; m < m_rest.size(); ++m)
      for (int k = 0; k < 3; ++k) f.push_back(m_min[m][k] + t(rng) * (m_max[m][k] - m_min[m][k]));
    return f;
  }
};

struct Built {
  Profile profile;
  Mapping mapping;
  Rig rig;
  Solver solver;
};

void build(RandomRig& rr, Built& out, const char* method = "rom",
           romface_solver_desc* desc = nullptr) {
  romface_error err{};
  INFO(err.message);
  REQUIRE(load_profile(profile_json(rr.profile_markers), &out.profile.p, &err) == ROMFACE_OK);
  REQUIRE(load_mapping(mapping_json(rr.bones, method), &out.mapping.m, &err) == ROMFACE_OK);
  const romface_skeleton_desc sk = rr.skeleton.desc();
  const romface_result r = romface_rig_create(out.profile.p, out.mapping.m, &sk, nullptr,
                                              &out.rig.r, &err);
  INFO(err.message);
  REQUIRE(r == ROMFACE_OK);
  REQUIRE(romface_solver_create(out.rig.r, desc, &out.solver.s, &err) == ROMFACE_OK);
}

romface_result solve(Built& b, const std::vector<float>& markers, double time,
                     std::vector<romface_transform>& poses, uint32_t flags = ROMFACE_FRAME_CLEANED) {
  poses.resize(romface_rig_bone_count(b.rig.r));
  romface_frame frame{markers.data(), markers.size() / 3, time, flags};
  return romface_solve(b.solver.s, &frame, poses.data(), poses.size());
}

bool same_transform(const romface_transform& a, const romface_transform& b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

glm::dquat quat_of(const romface_transform& t) {
  return glm::dquat(double(t.rotation[3]), double(t.rotation[0]), double(t.rotation[1]),
                    double(t.rotation[2]));
}

// A hand-made rig: its profile markers, mapping bones (method rom) and skeleton.
struct SmallRig {
  Profile p;
  Mapping m;
  Rig r;
  SmallRig(const json& markers, const json& bones, Skeleton sk) {
    romface_error err{};
    INFO(err.message);
    REQUIRE(load_profile(profile_json(markers), &p.p, &err) == ROMFACE_OK);
    REQUIRE(load_mapping(mapping_json(bones), &m.m, &err) == ROMFACE_OK);
    const romface_skeleton_desc d = sk.desc();
    REQUIRE(romface_rig_create(p.p, m.m, &d, nullptr, &r.r, &err) == ROMFACE_OK);
  }
};

}  // namespace

TEST_CASE("a rest frame puts every bone exactly at rest", "[solver]") {
  for (uint32_t seed = 1; seed <= 20; ++seed) {
    RandomRig rr(seed, 2 + seed * 3);
    for (const char* method : {"rom", "displacement"}) {
      Built b;
      build(rr, b, method);
      std::vector<romface_transform> poses;
      REQUIRE(solve(b, rr.rest_frame(), 0.0, poses) == ROMFACE_OK);
      for (size_t i = 0; i < poses.size(); ++i) {
        INFO("seed " << seed << " method " << method << " bone " << i);
        CHECK(same_transform(poses[i], rr.skeleton.rest[i]));
      }
    }
  }
}

TEST_CASE("the thesis formula does not anchor rest (the flaw the default fixes)", "[solver]") {
  // One bone whose rest sits at 20% of its range while the marker's rest sits at 50%.
  Skeleton sk;
  sk.add("brow", -1, glm::vec3(0.0f, 0.1f, 0.0f));
  json markers = json::array({marker_json("m", glm::vec3(0), glm::vec3(-5), glm::vec3(5))});
  json bones = json::array({{{"bone", "brow"}, {"marker", "m"},
                             {"limits", {{"space", "local"}, {"min", {-0.002, -0.002, -0.002}},
                                         {"max", {0.008, 0.008, 0.008}}}}}});
  for (const char* method : {"rom", "rom_thesis"}) {
    Profile p;
    Mapping m;
    Rig r;
    Solver s;
    romface_error err{};
    REQUIRE(load_profile(profile_json(markers), &p.p, &err) == ROMFACE_OK);
    REQUIRE(load_mapping(mapping_json(bones, method), &m.m, &err) == ROMFACE_OK);
    const romface_skeleton_desc d = sk.desc();
    REQUIRE(romface_rig_create(p.p, m.m, &d, nullptr, &r.r, &err) == ROMFACE_OK);
    REQUIRE(romface_solver_create(r.r, nullptr, &s.s, &err) == ROMFACE_OK);
    const float rest[3] = {0, 0, 0};
    romface_frame frame{rest, 1, 0.0, ROMFACE_FRAME_CLEANED};
    romface_transform pose;
    REQUIRE(romface_solve(s.s, &frame, &pose, 1) == ROMFACE_OK);
    if (std::string(method) == "rom") {
      CHECK(pose.translation[1] == 0.1f);
    } else {
      // b_min + range * 0.5 = -0.002 + 0.005 = +0.003 from rest
      CHECK(pose.translation[1] == Approx(0.103).margin(1e-6));
    }
  }
}

TEST_CASE("marker extremes put bones on their limits", "[solver]") {
  for (uint32_t seed = 100; seed < 110; ++seed) {
    RandomRig rr(seed, 24);
    Built b;
    build(rr, b);
    for (int side = 0; side < 2; ++side) {
      std::vector<float> frame;
      for (size_t m = 0; m < rr.m_rest.size(); ++m) {
        const glm::vec3 v = side == 0 ? rr.m_min[m] : rr.m_max[m];
        frame.insert(frame.end(), {v.x, v.y, v.z});
      }
      std::vector<romface_transform> poses;
      REQUIRE(solve(b, frame, double(side), poses) == ROMFACE_OK);
      const std::vector<glm::dmat4> model = compose(rr.skeleton.parents, poses);
      for (const RandomRig::Drive& d : rr.drives) {
        INFO("seed " << seed << " bone " << d.bone << " side " << side);
        if (d.position) {
          const glm::dvec3 expected = side == 0 ? d.lim_min : d.lim_max;
          for (int k = 0; k < 3; ++k) CHECK(std::fabs(model[d.bone][3][k] - expected[k]) < 1e-5);
        }
        if (d.rotation) {
          // Driver at its max (sign +) or min: the angle reaches max_deg or min_deg.
          const bool at_max = (side == 1) == (d.driver_sign > 0);
          const double angle = at_max ? d.max_rad : d.min_rad;
          const glm::dquat expected = glm::angleAxis(angle, d.axis) * quat_of(rr.skeleton.rest[d.bone]);
          CHECK(std::fabs(glm::dot(expected, quat_of(poses[d.bone]))) > 1.0 - 1e-6);
        }
      }
    }
  }
}

TEST_CASE("forward kinematics of the output reproduces every model-space target", "[solver][fk]") {
  std::mt19937 rng(7);
  size_t checked = 0;
  for (uint32_t seed = 200; seed < 240; ++seed) {
    const size_t bone_count = 1 + (seed * 7) % 64;
    RandomRig rr(seed, bone_count);
    Built b;
    build(rr, b);
    for (int f = 0; f < 8; ++f) {
      const std::vector<float> frame = rr.random_frame(rng);
      std::vector<romface_transform> poses;
      REQUIRE(solve(b, frame, f / 60.0, poses) == ROMFACE_OK);
      const std::vector<glm::dmat4> model = compose(rr.skeleton.parents, poses);
      for (const RandomRig::Drive& d : rr.drives) {
        const float* m = &frame[3 * d.marker];
        if (d.position) {
          for (int k = 0; k < 3; ++k) {
            const double target = romface_rom_map(
                ROMFACE_METHOD_ROM, double(m[k]), double(rr.m_min[d.marker][k]),
                double(rr.m_rest[d.marker][k]), double(rr.m_max[d.marker][k]), d.lim_min[k],
                glm::dvec3(compose(rr.skeleton.parents, rr.skeleton.rest)[d.bone][3])[k],
                d.lim_max[k]);
            INFO("seed " << seed << " frame " << f << " bone " << d.bone << " axis " << k);
            CHECK(std::fabs(model[d.bone][3][k] - target) < 1e-5);
            ++checked;
          }
        }
        if (d.rotation) {
          const int a = d.driver_axis;
          const double x = d.driver_sign * double(m[a]);
          const double lo = d.driver_sign > 0 ? double(rr.m_min[d.marker][a]) : -double(rr.m_max[d.marker][a]);
          const double hi = d.driver_sign > 0 ? double(rr.m_max[d.marker][a]) : -double(rr.m_min[d.marker][a]);
          const double angle = romface_rom_map(ROMFACE_METHOD_ROM, x, lo,
                                               d.driver_sign * double(rr.m_rest[d.marker][a]), hi,
                                               d.min_rad, 0.0, d.max_rad);
          const glm::dquat expected = glm::angleAxis(angle, d.axis) * quat_of(rr.skeleton.rest[d.bone]);
          CHECK(std::fabs(glm::dot(expected, quat_of(poses[d.bone]))) > 1.0 - 1e-6);
        }
      }
    }
  }
  CHECK(checked > 1000);
}

TEST_CASE("garbage frames give finite poses within limits", "[solver][robust]") {
  const float inf = std::numeric_limits<float>::infinity();
  const float garbage[] = {kNaN, inf, -inf, 1e30f, -1e30f, 3.4e38f, 0.0f, 1e7f};
  std::mt19937 rng(11);
  for (uint32_t seed = 300; seed < 310; ++seed) {
    RandomRig rr(seed, 40);
    romface_solver_desc desc = romface_default_solver_desc();
    desc.smoothing.enabled = (seed % 2) != 0;
    Built b;
    build(rr, b, "rom", &desc);
    for (int f = 0; f < 200; ++f) {
      std::vector<float> frame = rr.random_frame(rng);
      const int mode = f % 4;
      for (float& v : frame) {
        if (mode == 3 || std::uniform_int_distribution<int>(0, 2)(rng) == 0)
          v = garbage[std::uniform_int_distribution<size_t>(0, 7)(rng)];
      }
      if (mode == 2) std::fill(frame.begin(), frame.end(), kNaN);  // all markers missing
      std::vector<romface_transform> poses;
      const uint32_t flags = (f % 3 == 0) ? ROMFACE_FRAME_RAW : ROMFACE_FRAME_CLEANED;
      REQUIRE(solve(b, frame, f / 60.0, poses, flags) == ROMFACE_OK);
      const std::vector<glm::dmat4> model = compose(rr.skeleton.parents, poses);
      for (size_t i = 0; i < poses.size(); ++i) REQUIRE(finite_pose(poses[i]));
      for (const RandomRig::Drive& d : rr.drives) {
        if (!d.position) continue;
        for (int k = 0; k < 3; ++k) {
          CHECK(model[d.bone][3][k] >= d.lim_min[k] - 1e-5);
          CHECK(model[d.bone][3][k] <= d.lim_max[k] + 1e-5);
        }
      }
    }
  }
}

TEST_CASE("a missing marker holds, then eases to rest, and blends back: never a jump",
          "[solver][dropout]") {
  Skeleton sk;
  sk.add("lip", -1, glm::vec3(0.0f, 0.0f, 0.1f));
  json markers = json::array({marker_json("m", glm::vec3(0), glm::vec3(-10), glm::vec3(10))});
  json bones = json::array({{{"bone", "lip"}, {"marker", "m"},
                             {"limits", {{"min", {-0.01, -0.01, -0.01}}, {"max", {0.01, 0.01, 0.01}}}}}});
  Profile p;
  Mapping m;
  Rig r;
  Solver s;
  romface_error err{};
  REQUIRE(load_profile(profile_json(markers), &p.p, &err) == ROMFACE_OK);
  REQUIRE(load_mapping(mapping_json(bones), &m.m, &err) == ROMFACE_OK);
  const romface_skeleton_desc d = sk.desc();
  REQUIRE(romface_rig_create(p.p, m.m, &d, nullptr, &r.r, &err) == ROMFACE_OK);
  romface_solver_desc desc = romface_default_solver_desc();
  desc.hold_seconds = 0.2f;
  desc.ease_seconds = 0.5f;
  REQUIRE(romface_solver_create(r.r, &desc, &s.s, &err) == ROMFACE_OK);
  const double dt = 1.0 / 120.0;
  float previous = 0.0f;
  float max_step = 0.0f;
  int frame_index = 0;
  auto step = [&](float y, double& t) {
    const float xyz[3] = {0.0f, y, 0.0f};
    romface_frame frame{xyz, 1, t, ROMFACE_FRAME_CLEANED};
    romface_transform pose;
    REQUIRE(romface_solve(s.s, &frame, &pose, 1) == ROMFACE_OK);
    const float x = pose.translation[1];
    if (frame_index++ > 0) max_step = std::max(max_step, std::fabs(x - previous));
    previous = x;
    t += dt;
    return std::make_pair(x, romface_solver_bone_status(s.s)[0]);
  };
  double t = 0.0;
  for (int i = 0; i < 60; ++i) step(8.0f * float(i) / 60.0f, t);  // move smoothly to +8 mm
  const float held_value = previous;
  CHECK(held_value == Approx(0.01f * 7.866f / 10.0f).margin(2e-4));
  // Missing: held for 0.2 s ...
  for (int i = 0; i < 20; ++i) {
    const auto out = step(kNaN, t);
    CHECK(out.first == held_value);
    CHECK((out.second & ROMFACE_BONE_HELD) != 0);
  }
  // ... then eases to rest over 0.5 s and stays there.
  for (int i = 0; i < 100; ++i) {
    const auto out = step(kNaN, t);
    CHECK(out.first <= held_value);
    if (i > 5) CHECK((out.second & ROMFACE_BONE_EASING) != 0);
  }
  CHECK(previous == 0.0f);
  // The marker comes back far from rest: the bone blends in instead of jumping.
  for (int i = 0; i < 120; ++i) step(9.0f, t);
  CHECK(previous == Approx(0.009f).margin(1e-6));
  // Largest frame-to-frame change: well below the 9 mm (-> 9 mm of bone) jump.
  CHECK(max_step < 0.0006f);
}

// One bone driven by one marker whose profile box is [-10, 10] mm on every axis: the outlier
// gate's reach is 0.5 x 20 mm + 5 mm = 15 mm outside that box.
Skeleton one_lip() {
  Skeleton sk;
  sk.add("lip", -1, glm::vec3(0.0f, 0.0f, 0.1f));
  return sk;
}

struct GatedLip {
  SmallRig rig{json::array({marker_json("m", glm::vec3(0), glm::vec3(-10), glm::vec3(10))}),
               json::array({{{"bone", "lip"},
                             {"marker", "m"},
                             {"limits", {{"min", {-0.01, -0.01, -0.01}}, {"max", {0.01, 0.01, 0.01}}}}}}),
               one_lip()};
  Solver s;
  double t = 0.0;
  explicit GatedLip(const romface_solver_desc& desc) {
    romface_error err{};
    REQUIRE(romface_solver_create(rig.r.r, &desc, &s.s, &err) == ROMFACE_OK);
  }
  // The bone's y after a frame with the marker at (x, y, 0), and the frame's info.
  float step(float x, float y, romface_frame_info& info) {
    const float xyz[3] = {x, y, 0.0f};
    romface_frame frame{xyz, 1, t, ROMFACE_FRAME_CLEANED};
    romface_transform pose;
    REQUIRE(romface_solve(s.s, &frame, &pose, 1) == ROMFACE_OK);
    romface_solver_frame_info(s.s, &info);
    t += 1.0 / 120.0;
    return pose.translation[1];
  }
};

TEST_CASE("a marker beyond the outlier gate is held as a missing one, counted as an outlier",
          "[solver][dropout][outlier]") {
  GatedLip lip(romface_default_solver_desc());
  romface_frame_info info{};
  const float held = lip.step(0.0f, 5.0f, info);
  CHECK(held == Approx(0.005f).margin(1e-6f));
  CHECK(info.outlier_markers == 0);
  // 16 mm above the box (reach 15 mm): a ghost; held, counted missing and outlier.
  CHECK(lip.step(0.0f, 26.0f, info) == held);
  CHECK(info.missing_markers == 1);
  CHECK(info.outlier_markers == 1);
  CHECK((romface_solver_bone_status(lip.s.s)[0] & ROMFACE_BONE_HELD) != 0);
  // 11 mm outside on two axes: 15.6 mm from the box, though each axis alone is within reach.
  CHECK(lip.step(21.0f, 21.0f, info) == held);
  CHECK(info.outlier_markers == 1);
  // A NaN is missing, not an outlier.
  CHECK(lip.step(NAN, NAN, info) == held);
  CHECK(info.missing_markers == 1);
  CHECK(info.outlier_markers == 0);
  // 14 mm beyond the box: a sample (past the ROM take: the bone at its limit, after the blend).
  for (int i = 0; i < 120; ++i) lip.step(0.0f, 24.0f, info);
  CHECK(info.missing_markers == 0);
  CHECK(info.outlier_markers == 0);
  CHECK(lip.step(0.0f, 24.0f, info) == Approx(0.01f).margin(1e-6f));
}

TEST_CASE("outlier_gate 0 reads every finite sample, and a negative or NaN gate is refused",
          "[solver][outlier][errors]") {
  romface_solver_desc desc = romface_default_solver_desc();
  CHECK(desc.outlier_gate == 0.5f);
  desc.outlier_gate = 0.0f;
  GatedLip lip(desc);
  romface_frame_info info{};
  CHECK(lip.step(0.0f, 500.0f, info) == Approx(0.01f).margin(1e-6f));  // clamped, not held
  CHECK(info.outlier_markers == 0);
  CHECK(info.missing_markers == 0);
  for (const float bad : {-0.5f, NAN, INFINITY}) {
    romface_solver_desc d = romface_default_solver_desc();
    d.outlier_gate = bad;
    romface_solver* s = nullptr;
    romface_error err{};
    CHECK(romface_solver_create(lip.rig.r.r, &d, &s, &err) == ROMFACE_ERROR_INVALID_VALUE);
    CHECK(s == nullptr);
    CHECK(std::string(err.message).find("outlier_gate") != std::string::npos);
  }
}

TEST_CASE("two markers swapped are read back: each outlier within the other's gate",
          "[solver][outlier][swap]") {
  // Two lips 100 mm apart, each box [-10, 10] mm about its rest; a third marker, the chin, 50 mm
  // below. A frame with the lips' labels swapped poses every bone as the frame itself.
  Skeleton sk;
  sk.add("upper", -1, glm::vec3(0.0f, 0.0f, 0.1f));
  sk.add("lower", -1, glm::vec3(0.1f, 0.0f, 0.1f));
  sk.add("chin", -1, glm::vec3(0.05f, -0.05f, 0.1f));
  const glm::vec3 rests[3] = {glm::vec3(0), glm::vec3(100, 0, 0), glm::vec3(50, -50, 0)};
  const char* names[3] = {"a", "b", "c"};
  json markers = json::array(), bones = json::array();
  for (int i = 0; i < 3; ++i) {
    markers.push_back(marker_json(names[i], rests[i], rests[i] - glm::vec3(10), rests[i] + glm::vec3(10)));
    bones.push_back({{"bone", sk.names[size_t(i)]}, {"marker", names[i]},
                     {"limits", {{"min", {-0.01, -0.01, -0.01}}, {"max", {0.01, 0.01, 0.01}}}}});
  }
  const SmallRig rig(markers, bones, sk);
  Solver s, reference;
  romface_error err{};
  REQUIRE(romface_solver_create(rig.r.r, nullptr, &s.s, &err) == ROMFACE_OK);
  REQUIRE(romface_solver_create(rig.r.r, nullptr, &reference.s, &err) == ROMFACE_OK);
  const auto solve_frame = [](romface_solver* solver, const std::vector<float>& xyz, double t) {
    std::vector<romface_transform> poses(3);
    romface_frame frame{xyz.data(), 3, t, ROMFACE_FRAME_CLEANED};
    REQUIRE(romface_solve(solver, &frame, poses.data(), poses.size()) == ROMFACE_OK);
    romface_frame_info info{};
    romface_solver_frame_info(solver, &info);
    return std::make_pair(poses, info);
  };
  for (int f = 0; f < 30; ++f) {
    const float y = 6.0f * std::sin(0.2f * float(f));
    const std::vector<float> truth = {0, y, 0, 100, -y, 0, 50, -50 + 0.5f * y, 0};
    std::vector<float> swapped = truth;
    for (int k = 0; k < 3; ++k) std::swap(swapped[size_t(k)], swapped[size_t(3 + k)]);
    const auto expected = solve_frame(reference.s, truth, f / 60.0);
    const auto got = solve_frame(s.s, f >= 10 && f < 20 ? swapped : truth, f / 60.0);
    INFO("frame " << f);
    for (size_t b = 0; b < 3; ++b) CHECK(same_transform(got.first[b], expected.first[b]));
    CHECK(got.second.swapped_markers == (f >= 10 && f < 20 ? 2u : 0u));
    CHECK(got.second.outlier_markers == 0);
    CHECK(got.second.missing_markers == 0);
  }
  // One outlier, or two that do not fit each other's places: no swap, both held.
  const std::vector<float> ghosts = {0, 40, 0, 100, 40, 0, 50, -50, 0};
  const auto held = solve_frame(s.s, ghosts, 0.6);
  CHECK(held.second.swapped_markers == 0);
  CHECK(held.second.outlier_markers == 2);
}

TEST_CASE("children of a rotated jaw follow it", "[solver][hierarchy]") {
  // jaw (rotational, chin drives it) with a lower lip under it (local limits). Opening the jaw
  // moves the lip's model position along the jaw's arc; the lip's own local stays at rest.
  Skeleton sk;
  sk.add("head", -1, glm::vec3(0.0f, 1.6f, 0.0f));
  sk.add("lip", 2, glm::vec3(0.0f, -0.03f, 0.08f));  // child stored before its parent
  sk.add("jaw", 0, glm::vec3(0.0f, -0.05f, 0.01f));
  json markers = json::array({marker_json("chin", glm::vec3(0, -80, 90), glm::vec3(-5, -110, 80),
                                          glm::vec3(5, -78, 95)),
                              marker_json("lip", glm::vec3(0, -60, 95), glm::vec3(-5, -70, 90),
                                          glm::vec3(5, -50, 100))});
  json bones = json::array(
      {{{"bone", "jaw"}, {"drive", "rotation"}, {"marker", "chin"},
        {"rotation", json::array({{{"axis", "x"}, {"driver", "-y"}, {"min_deg", 0}, {"max_deg", 25}}})}},
       {{"bone", "lip"}, {"marker", "lip"},
        {"limits", {{"space", "local"}, {"min", {-0.01, -0.01, -0.01}}, {"max", {0.01, 0.01, 0.01}}}}}});
  Profile p;
  Mapping m;
  Rig r;
  Solver s;
  romface_error err{};
  REQUIRE(load_profile(profile_json(markers), &p.p, &err) == ROMFACE_OK);
  REQUIRE(load_mapping(mapping_json(bones), &m.m, &err) == ROMFACE_OK);
  const romface_skeleton_desc d = sk.desc();
  REQUIRE(romface_rig_create(p.p, m.m, &d, nullptr, &r.r, &err) == ROMFACE_OK);
  REQUIRE(romface_solver_create(r.r, nullptr, &s.s, &err) == ROMFACE_OK);
  const float open[6] = {0, -110, 90, 0, -60, 95};  // chin fully down, lip at its rest
  romface_frame frame{open, 2, 0.0, ROMFACE_FRAME_CLEANED};
  std::vector<romface_transform> poses(3);
  REQUIRE(romface_solve(s.s, &frame, poses.data(), 3) == ROMFACE_OK);
  const glm::dquat jaw = quat_of(poses[2]);
  CHECK(glm::degrees(glm::angle(jaw)) == Approx(25.0).margin(1e-3));
  CHECK(glm::axis(jaw).x == Approx(1.0).margin(1e-6));
  CHECK(same_transform(poses[1], sk.rest[1]));  // the lip's local is untouched
  const std::vector<glm::dmat4> model = compose(sk.parents, poses);
  const std::vector<glm::dmat4> rest = compose(sk.parents, sk.rest);
  // Opening (positive x rotation) moves the lip down and back around the jaw pivot.
  CHECK(model[1][3].y < rest[1][3].y - 0.01);
  const double radius = glm::length(glm::dvec3(0.0, -0.03, 0.08));
  CHECK(glm::length(glm::dvec3(model[1][3] - model[2][3])) == Approx(radius).margin(1e-6));
}

TEST_CASE("solve reports misuse without writing", "[solver][errors]") {
  RandomRig rr(5, 10);
  Built b;
  build(rr, b);
  std::vector<float> frame = rr.rest_frame();
  std::vector<romface_transform> poses(romface_rig_bone_count(b.rig.r));
  romface_frame f{frame.data(), frame.size() / 3, 0.0, 0};
  CHECK(romface_solve(b.solver.s, &f, poses.data(), poses.size() - 1) ==
        ROMFACE_ERROR_BUFFER_TOO_SMALL);
  romface_frame wrong{frame.data(), frame.size() / 3 - 1, 0.0, 0};
  CHECK(romface_solve(b.solver.s, &wrong, poses.data(), poses.size()) ==
        ROMFACE_ERROR_MARKER_COUNT_MISMATCH);
  CHECK(romface_solve(nullptr, &f, poses.data(), poses.size()) == ROMFACE_ERROR_INVALID_ARGUMENT);
  CHECK(romface_solve(b.solver.s, nullptr, poses.data(), poses.size()) ==
        ROMFACE_ERROR_INVALID_ARGUMENT);
}

TEST_CASE("switching the method changes the solve and switching back restores it", "[solver]") {
  RandomRig rr(9, 30);
  Built b;
  build(rr, b);
  std::mt19937 rng(3);
  const std::vector<float> frame = rr.random_frame(rng);
  std::vector<romface_transform> rom, thesis, again;
  REQUIRE(solve(b, frame, 0.0, rom) == ROMFACE_OK);
  REQUIRE(romface_solver_set_method(b.solver.s, ROMFACE_METHOD_ROM_THESIS) == ROMFACE_OK);
  REQUIRE(solve(b, frame, 0.0, thesis) == ROMFACE_OK);
  REQUIRE(romface_solver_set_method(b.solver.s, ROMFACE_METHOD_DEFAULT) == ROMFACE_OK);
  REQUIRE(solve(b, frame, 0.0, again) == ROMFACE_OK);
  size_t differ = 0;
  for (size_t i = 0; i < rom.size(); ++i) {
    differ += same_transform(rom[i], thesis[i]) ? 0 : 1;
    CHECK(same_transform(rom[i], again[i]));
  }
  CHECK(differ > 0);
  CHECK(romface_solver_set_method(b.solver.s, ROMFACE_METHOD_COUNT_) ==
        ROMFACE_ERROR_INVALID_ARGUMENT);
}

TEST_CASE("smoothing survives tiny, huge and backward time steps", "[solver][robust]") {
  // Found by fuzz_solve: a 1e-42 s step made the One-Euro filter compute 0 * inf.
  RandomRig rr(21, 12);
  romface_solver_desc desc = romface_default_solver_desc();
  desc.smoothing.enabled = 1;
  Built b;
  build(rr, b, "rom", &desc);
  std::mt19937 rng(5);
  const double times[] = {2e-320, 1e-42, 7e-304, 1e-7, 1e300, 1e300, -5.0, 0.0, 1e-300, 3.0};
  for (double t : times) {
    std::vector<romface_transform> poses;
    REQUIRE(solve(b, rr.random_frame(rng), t, poses) == ROMFACE_OK);
    for (const romface_transform& p : poses) REQUIRE(finite_pose(p));
  }
}
