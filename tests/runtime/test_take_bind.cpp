// Binding a take to a rig: the remap from rig marker order to take marker order, and playing a
// take into a solver through it. (Separate from test_take.cpp: it needs the rig.)
#include <catch2/catch.hpp>

#include <cmath>
#include <string>
#include <vector>

#include "test_rigs.h"

using namespace romface_test;

namespace {

struct Take {
  romface_take* t = nullptr;
  ~Take() { romface_take_destroy(t); }
};

// A rig over profile markers chin, lip, brow_l, brow_r (in that order), driving one bone.
void build_rig(Profile& profile, Mapping& mapping, Rig& rig) {
  const json markers = json::array(
      {marker_json("chin", glm::vec3(0, -50, 0), glm::vec3(-5, -60, -5), glm::vec3(5, -40, 5)),
       marker_json("lip", glm::vec3(0, -30, 5), glm::vec3(-5, -35, 0), glm::vec3(5, -25, 10)),
       marker_json("brow_l", glm::vec3(20, 30, 0), glm::vec3(15, 25, -5), glm::vec3(25, 35, 5)),
       marker_json("brow_r", glm::vec3(-20, 30, 0), glm::vec3(-25, 25, -5),
                   glm::vec3(-15, 35, 5))});
  const json bones = json::array(
      {{{"bone", "jaw"},
        {"marker", "chin"},
        {"limits",
         {{"space", "local"}, {"min", {-0.01, -0.01, -0.01}}, {"max", {0.01, 0.01, 0.01}}}}}});
  Skeleton skeleton;
  skeleton.add("head", -1, glm::vec3(0.0f, 1.6f, 0.0f));
  skeleton.add("jaw", 0, glm::vec3(0.0f, -0.05f, 0.02f));
  romface_error error{};
  INFO(error.message);
  REQUIRE(load_profile(profile_json(markers), &profile.p, &error) == ROMFACE_OK);
  REQUIRE(load_mapping(mapping_json(bones), &mapping.m, &error) == ROMFACE_OK);
  const romface_skeleton_desc desc = skeleton.desc();
  REQUIRE(romface_rig_create(profile.p, mapping.m, &desc, nullptr, &rig.r, &error) == ROMFACE_OK);
  REQUIRE(romface_rig_marker_count(rig.r) == 4);
}

// A take with markers brow_r, extra, chin, brow_l: marker m of frame f at (100 f + 10 m, ...).
void build_take(Take& take) {
  const char* names[] = {"brow_r", "extra", "chin", "brow_l"};
  std::vector<float> markers;
  for (int f = 0; f < 3; ++f)
    for (int m = 0; m < 4; ++m)
      for (int k = 0; k < 3; ++k) markers.push_back(static_cast<float>(100 * f + 10 * m + k));
  romface_take_desc desc{};
  desc.marker_count = 4;
  desc.marker_names = names;
  desc.frame_count = 3;
  desc.rate_hz = 10.0;
  desc.markers = markers.data();
  desc.flags = ROMFACE_TAKE_CLEANED;
  romface_error error{};
  INFO(error.message);
  REQUIRE(romface_take_create(&desc, &take.t, &error) == ROMFACE_OK);
}

}  // namespace

TEST_CASE("take: bind_rig maps rig markers to take markers by name", "[take][rig]") {
  Profile profile;
  Mapping mapping;
  Rig rig;
  build_rig(profile, mapping, rig);
  Take take;
  build_take(take);

  int32_t remap[4] = {99, 99, 99, 99};
  CHECK(romface_take_bind_rig(take.t, rig.r, remap) == 3);
  CHECK(remap[0] == 2);   // chin
  CHECK(remap[1] == -1);  // lip: not in the take
  CHECK(remap[2] == 3);   // brow_l
  CHECK(remap[3] == 0);   // brow_r

  // Sampling through the remap puts every take marker in its rig slot.
  float out[12];
  REQUIRE(romface_take_sample_remapped(take.t, 0.15, remap, out, 4) == ROMFACE_OK);
  CHECK(out[0] == 170.0f);  // chin (take marker 2) halfway between frames 1 and 2: 120 + 50
  CHECK(out[2] == 172.0f);
  CHECK(std::isnan(out[3]));
  CHECK(std::isnan(out[5]));
  CHECK(out[6] == 180.0f);  // brow_l (take marker 3)
  CHECK(out[9] == 150.0f);  // brow_r (take marker 0)

  // Without a take every slot is unbound; without a rig or remap nothing happens.
  int32_t unbound[4] = {5, 5, 5, 5};
  CHECK(romface_take_bind_rig(nullptr, rig.r, unbound) == 0);
  for (int32_t r : unbound) CHECK(r == -1);
  CHECK(romface_take_bind_rig(take.t, nullptr, unbound) == 0);
  CHECK(romface_take_bind_rig(take.t, rig.r, nullptr) == 0);
}

TEST_CASE("take: a bound take plays into a solver", "[take][rig]") {
  Profile profile;
  Mapping mapping;
  Rig rig;
  build_rig(profile, mapping, rig);
  Take take;
  build_take(take);
  std::vector<int32_t> remap(romface_rig_marker_count(rig.r));
  REQUIRE(romface_take_bind_rig(take.t, rig.r, remap.data()) == 3);
  Solver solver;
  romface_error error{};
  REQUIRE(romface_solver_create(rig.r, nullptr, &solver.s, &error) == ROMFACE_OK);
  std::vector<float> markers(remap.size() * 3);
  std::vector<romface_transform> poses(romface_rig_bone_count(rig.r));
  for (int i = 0; i <= 20; ++i) {
    const double time = 0.01 * i;
    REQUIRE(romface_take_sample_remapped(take.t, time, remap.data(), markers.data(),
                                         remap.size()) == ROMFACE_OK);
    const romface_frame frame{markers.data(), remap.size(), time,
                              (romface_take_flags(take.t) & ROMFACE_TAKE_CLEANED)
                                  ? static_cast<uint32_t>(ROMFACE_FRAME_CLEANED)
                                  : static_cast<uint32_t>(ROMFACE_FRAME_RAW)};
    REQUIRE(romface_solve(solver.s, &frame, poses.data(), poses.size()) == ROMFACE_OK);
    for (const romface_transform& pose : poses) REQUIRE(finite_pose(pose));
  }
}
