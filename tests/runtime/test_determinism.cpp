// The solver never allocates, is deterministic (a golden hash of a fixed clip), and one rig can
// feed solvers on several threads.
#include <catch2/catch.hpp>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <new>
#include <thread>

#include "test_rigs.h"

using namespace romface_test;

// Every C++ heap allocation in this executable is counted, so a solve that allocated through
// operator new (std::vector, std::string, ...) would show up too, not only the allocator hook.
// (Replacing the global operators pairs malloc with free by design. The nothrow forms are
// replaced too: AddressSanitizer brings its own, which must not meet the free below.)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
static std::atomic<long> g_new_calls{0};
void* operator new(size_t size) {
  g_new_calls.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](size_t size) { return operator new(size); }
void* operator new(size_t size, const std::nothrow_t&) noexcept {
  g_new_calls.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(size ? size : 1);
}
void* operator new[](size_t size, const std::nothrow_t& tag) noexcept {
  return operator new(size, tag);
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, size_t) noexcept { std::free(p); }
void operator delete[](void* p, size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }

namespace {

// A fixed 21-bone clip: 8 stable markers moving rigidly (head motion), 21 face markers moving
// sinusoidally, dropouts on a few markers, jaw + lower-lip hierarchy, smoothing on.
struct Clip {
  Skeleton skeleton;
  json profile;
  json mapping;
  size_t marker_count = 0;

  Clip() {
    json markers = json::array();
    json stable = json::array();
    json stable_ref = json::array();
    for (int i = 0; i < 8; ++i) {
      const glm::vec3 p(80.0f * std::cos(float(i)), 60.0f * std::sin(float(i) * 1.7f),
                        -40.0f + 10.0f * float(i));
      markers.push_back(marker_json("stable" + std::to_string(i), p, p, p));
      stable.push_back("stable" + std::to_string(i));
    }
    skeleton.add("head", -1, glm::vec3(0, 1.6f, 0));
    skeleton.add("jaw", 0, glm::vec3(0, -0.05f, 0.02f));
    json bones = json::array();
    bones.push_back({{"bone", "jaw"}, {"drive", "rotation"}, {"marker", "face0"},
                     {"rotation", json::array({{{"axis", "x"}, {"driver", "-y"},
                                                 {"min_deg", -2}, {"max_deg", 20}}})}});
    for (int i = 0; i < 21; ++i) {
      const glm::vec3 rest(float(i - 10) * 6.0f, -30.0f + float(i % 5) * 12.0f, 80.0f);
      markers.push_back(marker_json("face" + std::to_string(i), rest, rest - glm::vec3(6, 8, 4),
                                    rest + glm::vec3(6, 5, 4)));
      if (i == 0) continue;
      const int parent = i < 4 ? 1 : 0;  // a few lip bones ride on the jaw
      const std::string name = "bone" + std::to_string(i);
      skeleton.add(name, parent, glm::vec3(float(i - 10) * 0.006f, -0.02f, 0.08f),
                   glm::normalize(glm::quat(1.0f, 0.05f * float(i % 3), 0.0f, 0.02f)));
      json bone{{"bone", name}, {"marker", "face" + std::to_string(i)}};
      bone["limits"] = {{"space", "local"}, {"min", {-0.006, -0.008, -0.004}},
                        {"max", {0.006, 0.005, 0.004}}};
      if (i % 4 == 0) bone["method"] = "rom_thesis";
      if (i % 5 == 0) bone["gain"] = 1.4;
      bones.push_back(bone);
    }
    marker_count = markers.size();
    profile = profile_json(markers);
    profile["stabilisation"] = {{"markers", stable}};
    profile["hierarchy"] = {{"method", "rigid"},
                            {"jaw_markers", {"face0", "face9", "face11"}},
                            {"children", {"face1", "face2", "face3"}}};
    mapping = mapping_json(bones);
  }

  // Frame f at 120 Hz: face motion, then a rigid head motion applied to everything.
  std::vector<float> frame(const json& markers, int f, bool head_motion = true) const {
    std::vector<float> out;
    const float t = float(f) / 120.0f;
    const float yaw = 0.2f * std::sin(1.3f * t), pitch = 0.1f * std::sin(0.7f * t + 1.0f);
    const glm::mat3 head = glm::mat3(glm::angleAxis(yaw, glm::vec3(0, 1, 0)) *
                                     glm::angleAxis(pitch, glm::vec3(1, 0, 0)));
    const glm::vec3 shift(15.0f * std::sin(0.5f * t), 4.0f * std::cos(0.9f * t), 0.0f);
    for (size_t m = 0; m < markers.size(); ++m) {
      const json& r = markers[m]["rest"];
      glm::vec3 p(r[0].get<float>(), r[1].get<float>(), r[2].get<float>());
      if (m >= 8) {
        const float phase = float(m) * 0.37f;
        p += glm::vec3(5.0f * std::sin(2.1f * t + phase), 6.0f * std::sin(1.7f * t + phase),
                       3.0f * std::cos(2.9f * t + phase));
      }
      if (head_motion) p = head * p + shift;
      const bool dropped = (m == 12 && f % 300 > 200) || (m == 3 && f % 97 < 5) ||
                           (m == 2 && f > 400 && f < 460);
      if (dropped) p = glm::vec3(std::numeric_limits<float>::quiet_NaN());
      out.insert(out.end(), {p.x, p.y, p.z});
    }
    return out;
  }
};

uint64_t fnv1a(uint64_t h, const void* data, size_t size) {
  const unsigned char* p = static_cast<const unsigned char*>(data);
  for (size_t i = 0; i < size; ++i) {
    h ^= p[i];
    h *= 1099511628211ull;
  }
  return h;
}

struct ClipRun {
  Profile profile;
  Mapping mapping;
  Rig rig;
  AllocationCounter counter;
  Clip clip;
  std::vector<std::vector<float>> frames;

  ClipRun() {
    romface_error err{};
    romface_load_desc load{};
    load.allocator = counter.allocator();
    REQUIRE(load_profile(clip.profile, &profile.p, &err, &load) == ROMFACE_OK);
    REQUIRE(load_mapping(clip.mapping, &mapping.m, &err, &load) == ROMFACE_OK);
    const romface_skeleton_desc sk = clip.skeleton.desc();
    romface_rig_desc rd{};
    rd.allocator = counter.allocator();
    INFO(err.message);
    REQUIRE(romface_rig_create(profile.p, mapping.m, &sk, &rd, &rig.r, &err) == ROMFACE_OK);
    for (int f = 0; f < 1000; ++f) frames.push_back(clip.frame(clip.profile["markers"], f));
  }

  // Solves `count` frames (the clip, looped) and hashes every pose and status.
  uint64_t run(romface_solver* solver, int count) const {
    uint64_t h = 1469598103934665603ull;
    std::vector<romface_transform> poses(romface_rig_bone_count(rig.r));
    for (int f = 0; f < count; ++f) {
      const std::vector<float>& markers = frames[size_t(f) % frames.size()];
      romface_frame frame{markers.data(), markers.size() / 3, double(f) / 120.0, ROMFACE_FRAME_RAW};
      if (romface_solve(solver, &frame, poses.data(), poses.size()) != ROMFACE_OK) return 0;
      h = fnv1a(h, poses.data(), sizeof(romface_transform) * poses.size());
      h = fnv1a(h, romface_solver_bone_status(solver), sizeof(uint32_t) * poses.size());
    }
    return h;
  }
};

romface_solver_desc clip_solver_desc(AllocationCounter& counter) {
  romface_solver_desc d = romface_default_solver_desc();
  d.allocator = counter.allocator();
  d.smoothing.enabled = 1;
  return d;
}

}  // namespace

TEST_CASE("10,000 solves allocate nothing", "[solver][alloc]") {
  ClipRun run;
  romface_solver_desc desc = clip_solver_desc(run.counter);
  Solver solver;
  romface_error err{};
  REQUIRE(romface_solver_create(run.rig.r, &desc, &solver.s, &err) == ROMFACE_OK);
  CHECK(run.counter.allocations == 4);  // profile, mapping, rig, solver: one block each
  std::vector<romface_transform> poses(romface_rig_bone_count(run.rig.r));
  const long hook_before = run.counter.allocations;
  const long new_before = g_new_calls.load();
  for (int f = 0; f < 10000; ++f) {
    const std::vector<float>& markers = run.frames[size_t(f) % run.frames.size()];
    romface_frame frame{markers.data(), markers.size() / 3, double(f) / 120.0, ROMFACE_FRAME_RAW};
    REQUIRE(romface_solve(solver.s, &frame, poses.data(), poses.size()) == ROMFACE_OK);
  }
  romface_solver_reset(solver.s);
  CHECK(run.counter.allocations - hook_before == 0);
  CHECK(g_new_calls.load() - new_before == 0);
  romface_frame_info info;
  romface_solver_frame_info(solver.s, &info);
  CHECK(info.stabilised == 0);  // reset cleared it
}

TEST_CASE("10,000 solves with contact constraints allocate nothing and repeat exactly",
          "[solver][alloc][contact]") {
  ClipRun run;
  // Lip bones on the jaw (bone2, bone3) against bones on the head, all resting at the same
  // height: the gap makes every frame resolve something.
  run.clip.mapping["constraints"] = json::array(
      {{{"type", "contact"}, {"upper", "bone5"}, {"lower", "bone2"}, {"axis", "+y"}, {"gap", 0.05}},
       {{"type", "contact"}, {"upper", "bone6"}, {"lower", "bone3"}, {"axis", "+y"}, {"gap", 0.05}, {"weight", 0.8}},
       {{"type", "contact"}, {"upper", "bone7"}, {"lower", "bone8"}, {"axis", "-x"}, {"gap", 0.004}}});
  Mapping mapping;
  Rig rig;
  romface_error err{};
  romface_load_desc load{};
  load.allocator = run.counter.allocator();
  REQUIRE(load_mapping(run.clip.mapping, &mapping.m, &err, &load) == ROMFACE_OK);
  const romface_skeleton_desc sk = run.clip.skeleton.desc();
  romface_rig_desc rd{};
  rd.allocator = run.counter.allocator();
  INFO(err.message);
  REQUIRE(romface_rig_create(run.profile.p, mapping.m, &sk, &rd, &rig.r, &err) == ROMFACE_OK);
  romface_solver_desc desc = clip_solver_desc(run.counter);
  Solver solver, again;
  REQUIRE(romface_solver_create(rig.r, &desc, &solver.s, &err) == ROMFACE_OK);
  REQUIRE(romface_solver_create(rig.r, &desc, &again.s, &err) == ROMFACE_OK);
  std::vector<romface_transform> poses(romface_rig_bone_count(rig.r));
  const long hook_before = run.counter.allocations;
  const long new_before = g_new_calls.load();
  uint32_t constrained_frames = 0;
  for (int f = 0; f < 10000; ++f) {
    const std::vector<float>& markers = run.frames[size_t(f) % run.frames.size()];
    romface_frame frame{markers.data(), markers.size() / 3, double(f) / 120.0, ROMFACE_FRAME_RAW};
    REQUIRE(romface_solve(solver.s, &frame, poses.data(), poses.size()) == ROMFACE_OK);
    romface_frame_info info;
    romface_solver_frame_info(solver.s, &info);
    constrained_frames += info.constrained_bones > 0 ? 1u : 0u;
  }
  CHECK(run.counter.allocations - hook_before == 0);
  CHECK(g_new_calls.load() - new_before == 0);
  CHECK(constrained_frames > 1000);  // the constraints really ran
  // Deterministic: a second solver over the same frames gives the same bytes.
  auto hash = [&](romface_solver* s) {
    uint64_t h = 1469598103934665603ull;
    romface_solver_reset(s);
    for (int f = 0; f < 1000; ++f) {
      const std::vector<float>& markers = run.frames[size_t(f)];
      romface_frame frame{markers.data(), markers.size() / 3, double(f) / 120.0, ROMFACE_FRAME_RAW};
      if (romface_solve(s, &frame, poses.data(), poses.size()) != ROMFACE_OK) return uint64_t(0);
      h = fnv1a(h, poses.data(), sizeof(romface_transform) * poses.size());
      h = fnv1a(h, romface_solver_bone_status(s), sizeof(uint32_t) * poses.size());
    }
    return h;
  };
  const uint64_t first = hash(solver.s);
  CHECK(first != 0);
  CHECK(first == hash(again.s));
  CHECK(first == hash(solver.s));
}

TEST_CASE("a fixed clip always gives the same output (golden hash)", "[solver][determinism]") {
  ClipRun run;
  romface_solver_desc desc = clip_solver_desc(run.counter);
  Solver a, b;
  romface_error err{};
  REQUIRE(romface_solver_create(run.rig.r, &desc, &a.s, &err) == ROMFACE_OK);
  REQUIRE(romface_solver_create(run.rig.r, &desc, &b.s, &err) == ROMFACE_OK);
  const uint64_t first = run.run(a.s, 1000);
  romface_solver_reset(a.s);
  const uint64_t after_reset = run.run(a.s, 1000);
  const uint64_t other = run.run(b.s, 1000);
  CHECK(first != 0);
  CHECK(first == after_reset);
  CHECK(first == other);
  // The golden value: any change to the solve's arithmetic changes it. Update it only for an
  // intended change of results, and say so in the commit.
  std::printf("golden clip hash: 0x%016llx\n", static_cast<unsigned long long>(first));
  CHECK(first == 0xc1d44f744aafdb0bull);
}

TEST_CASE("one rig, solvers on two threads, same results as one thread", "[solver][threads]") {
  ClipRun run;
  romface_solver_desc desc = clip_solver_desc(run.counter);
  Solver single;
  romface_error err{};
  REQUIRE(romface_solver_create(run.rig.r, &desc, &single.s, &err) == ROMFACE_OK);
  const uint64_t expected = run.run(single.s, 2000);
  uint64_t results[2] = {0, 0};
  Solver solvers[2];
  for (Solver& s : solvers)
    REQUIRE(romface_solver_create(run.rig.r, &desc, &s.s, &err) == ROMFACE_OK);
  std::thread threads[2];
  for (int i = 0; i < 2; ++i)
    threads[i] = std::thread([&, i] { results[i] = run.run(solvers[i].s, 2000); });
  for (std::thread& t : threads) t.join();
  CHECK(results[0] == expected);
  CHECK(results[1] == expected);
}

TEST_CASE("live head stabilisation removes rigid head motion", "[solver][stabilise]") {
  ClipRun run;
  romface_solver_desc desc = romface_default_solver_desc();
  Solver moving, still;
  romface_error err{};
  REQUIRE(romface_solver_create(run.rig.r, &desc, &moving.s, &err) == ROMFACE_OK);
  REQUIRE(romface_solver_create(run.rig.r, &desc, &still.s, &err) == ROMFACE_OK);
  const size_t bones = romface_rig_bone_count(run.rig.r);
  std::vector<romface_transform> a(bones), b(bones);
  const int jaw = romface_rig_bone_index(run.rig.r, "jaw");
  REQUIRE(jaw >= 0);
  int jaw_open_frames = 0;
  double worst = 0.0;
  for (int f = 0; f < 600; ++f) {
    const std::vector<float> with_head = run.clip.frame(run.clip.profile["markers"], f, true);
    const std::vector<float> without = run.clip.frame(run.clip.profile["markers"], f, false);
    romface_frame fa{with_head.data(), with_head.size() / 3, f / 120.0, ROMFACE_FRAME_RAW};
    romface_frame fb{without.data(), without.size() / 3, f / 120.0, ROMFACE_FRAME_RAW};
    REQUIRE(romface_solve(moving.s, &fa, a.data(), bones) == ROMFACE_OK);
    romface_frame_info info;
    romface_solver_frame_info(moving.s, &info);
    REQUIRE(info.stabilised == 1);
    CHECK(info.stabilise_rms < 1e-3f);  // the head markers move rigidly: only float noise
    REQUIRE(romface_solve(still.s, &fb, b.data(), bones) == ROMFACE_OK);
    for (size_t i = 0; i < bones; ++i)
      for (int k = 0; k < 3; ++k)
        worst = std::max(worst, double(std::fabs(a[i].translation[k] - b[i].translation[k])));
    if (std::fabs(a[size_t(jaw)].rotation[0]) > 0.01f) ++jaw_open_frames;
  }
  CHECK(worst < 2e-6);       // metres: the head's 15 mm sway and 11 degree turn are gone
  CHECK(jaw_open_frames > 100);  // and the clip really moves the jaw
}
