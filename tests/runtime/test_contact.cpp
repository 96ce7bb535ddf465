// Contact constraints (the mapping's "constraints"): a two-bone rig whose mapped positions cross
// is pushed apart in model space after the mapping, split by the weight, within both bones'
// limits (one at its limit: the other takes all; both: as far as they allow; both clamped in the
// crossing direction under a tilted root and a turned jaw: resolved inside both boxes), flagged
// ROMFACE_BONE_CONSTRAINED and counted; no effect when the bones do not cross; every signed axis;
// binding refuses contact bones that carry other model-dependent bones.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>
#include <vector>

#include "test_check.h"
#include "test_rigs.h"

using namespace romface_test;

namespace {

const char* const kAxes[6] = {"+x", "-x", "+y", "-y", "+z", "-z"};

// Bones "upper" and "lower" under a root "head", `rest_distance` apart along the signed axis
// (upper above), each driven by its own marker (U, L: rest 0, range +-10 mm per axis) through
// local limits (default +-0.03 m per axis, so a marker at -10 mm puts its bone 0.03 m down).
struct ContactRig {
  int axis = 1;
  float sign = 1.0f;
  Skeleton skeleton;
  Profile profile;
  Mapping mapping;
  Rig rig;
  Solver solver;

  ContactRig(const char* axis_name, const json& contact_extra, float rest_distance = 0.02f,
             json upper_limits = nullptr, json lower_limits = nullptr, json mapping_extra = nullptr) {
    sign = axis_name[0] == '-' ? -1.0f : 1.0f;
    axis = axis_name[1] - 'x';
    glm::vec3 up(0.0f);
    up[axis] = sign * 0.5f * rest_distance;
    skeleton.add("head", -1, glm::vec3(0.0f, 1.6f, 0.0f));
    skeleton.add("upper", 0, up);
    skeleton.add("lower", 0, -up);
    const json markers = json::array({marker_json("U", glm::vec3(0), glm::vec3(-10), glm::vec3(10)),
                                      marker_json("L", glm::vec3(0), glm::vec3(-10), glm::vec3(10))});
    const json wide = {{"min", {-0.03, -0.03, -0.03}}, {"max", {0.03, 0.03, 0.03}}};
    json bones = json::array(
        {{{"bone", "upper"}, {"marker", "U"}, {"limits", upper_limits.is_null() ? wide : upper_limits}},
         {{"bone", "lower"}, {"marker", "L"}, {"limits", lower_limits.is_null() ? wide : lower_limits}}});
    json m = mapping_json(bones);
    json contact = {{"type", "contact"}, {"upper", "upper"}, {"lower", "lower"}, {"axis", axis_name}};
    for (const auto& [key, value] : contact_extra.items()) contact[key] = value;
    if (!contact_extra.contains("none")) m["constraints"] = json::array({contact});
    else m["constraints"] = json::array();
    if (!mapping_extra.is_null())
      for (const auto& [key, value] : mapping_extra.items()) m[key] = value;
    romface_error err{};
    REQUIRE(load_profile(profile_json(markers), &profile.p, &err) == ROMFACE_OK);
    INFO(err.message);
    REQUIRE(load_mapping(m, &mapping.m, &err) == ROMFACE_OK);
    const romface_skeleton_desc sk = skeleton.desc();
    REQUIRE(romface_rig_create(profile.p, mapping.m, &sk, nullptr, &rig.r, &err) == ROMFACE_OK);
    REQUIRE(romface_solver_create(rig.r, nullptr, &solver.s, &err) == ROMFACE_OK);
  }

  // Markers moved along the contact axis by `u_mm` and `l_mm` (capture mm, signed by the axis).
  std::vector<romface_transform> solve(float u_mm, float l_mm, double time = 0.0) {
    float markers[6] = {0, 0, 0, 0, 0, 0};
    markers[axis] = sign * u_mm;
    markers[3 + axis] = sign * l_mm;
    romface_frame frame{markers, 2, time, ROMFACE_FRAME_CLEANED};
    std::vector<romface_transform> poses(3);
    REQUIRE(romface_solve(solver.s, &frame, poses.data(), poses.size()) == ROMFACE_OK);
    return poses;
  }
  // Position along the signed axis (the parents are at rest and unrotated: local == model - head).
  float along(const std::vector<romface_transform>& poses, int bone) const {
    return sign * poses[size_t(bone)].translation[axis];
  }
  uint32_t status(int bone) const { return romface_solver_bone_status(solver.s)[bone]; }
  uint32_t constrained_count() const {
    romface_frame_info info;
    romface_solver_frame_info(solver.s, &info);
    return info.constrained_bones;
  }
};

constexpr float kTolerance = 1e-6f;

}  // namespace

TEST_CASE("contact: crossing bones meet halfway along every signed axis", "[contact]") {
  for (const char* axis : kAxes) {
    INFO("axis " << axis);
    ContactRig r(axis, json::object());
    // Upper 0.03 down from +0.01, lower 0.03 up from -0.01: crossed by 0.04.
    const auto poses = r.solve(-10.0f, 10.0f);
    CHECK(r.along(poses, 1) >= r.along(poses, 2) - kTolerance);
    CHECK(r.along(poses, 1) == Approx(0.0f).margin(kTolerance));
    CHECK(r.along(poses, 2) == Approx(0.0f).margin(kTolerance));
    // The other axes do not move.
    for (int j = 0; j < 3; ++j) {
      if (j == r.axis) continue;
      CHECK(poses[1].translation[j] == 0.0f);
      CHECK(poses[2].translation[j] == 0.0f);
    }
    CHECK((r.status(1) & ROMFACE_BONE_CONSTRAINED) != 0);
    CHECK((r.status(2) & ROMFACE_BONE_CONSTRAINED) != 0);
    CHECK((r.status(0) & ROMFACE_BONE_CONSTRAINED) == 0);
    CHECK(r.constrained_count() == 2);
  }
}

TEST_CASE("contact: the gap is kept and the weight splits the correction", "[contact]") {
  for (const char* axis : kAxes) {
    INFO("axis " << axis);
    SECTION("weight 0.25, gap 0.004") {
      ContactRig r(axis, {{"weight", 0.25}, {"gap", 0.004}});
      const auto poses = r.solve(-10.0f, 10.0f);  // mapped: upper -0.02, lower +0.02
      const float violation = 0.02f + 0.004f + 0.02f;
      CHECK(r.along(poses, 1) == Approx(-0.02f + 0.25f * violation).margin(kTolerance));
      CHECK(r.along(poses, 2) == Approx(0.02f - 0.75f * violation).margin(kTolerance));
      CHECK(r.along(poses, 1) >= r.along(poses, 2) + 0.004f - kTolerance);
    }
    SECTION("weight 1: the upper bone takes it all; weight 0: the lower one") {
      ContactRig all_up(axis, {{"weight", 1.0}});
      auto poses = all_up.solve(-10.0f, 10.0f);
      CHECK(all_up.along(poses, 1) == Approx(0.02f).margin(kTolerance));
      CHECK(all_up.along(poses, 2) == Approx(0.02f).margin(kTolerance));
      ContactRig all_down(axis, {{"weight", 0.0}});
      poses = all_down.solve(-10.0f, 10.0f);
      CHECK(all_down.along(poses, 1) == Approx(-0.02f).margin(kTolerance));
      CHECK(all_down.along(poses, 2) == Approx(-0.02f).margin(kTolerance));
    }
  }
}

TEST_CASE("contact: no effect while the bones do not cross", "[contact]") {
  for (const char* axis : kAxes) {
    INFO("axis " << axis);
    ContactRig with(axis, {{"gap", 0.001}});
    ContactRig without(axis, {{"none", true}});
    for (const auto& [u, l] : std::vector<std::pair<float, float>>{
             {0.0f, 0.0f}, {-3.0f, 3.0f}, {5.0f, -5.0f}, {-10.0f, -10.0f}, {10.0f, 10.0f}}) {
      const auto a = with.solve(u, l), b = without.solve(u, l);
      for (int bone = 0; bone < 3; ++bone)
        for (int j = 0; j < 3; ++j)
          CHECK(a[size_t(bone)].translation[j] == b[size_t(bone)].translation[j]);
      CHECK((with.status(1) & ROMFACE_BONE_CONSTRAINED) == 0);
      CHECK((with.status(2) & ROMFACE_BONE_CONSTRAINED) == 0);
      CHECK(with.constrained_count() == 0);
    }
  }
}

TEST_CASE("contact: limits win, and one bone at its limit leaves the rest to the other",
          "[contact][limits]") {
  for (const char* axis : kAxes) {
    INFO("axis " << axis);
    // The lower bone cannot go below its rest along the axis (limits [0, 0.03] there, mirrored
    // for a negative axis); the upper one drops 0.03 to 0.02 below the lower: it takes all.
    json lower_limits = {{"min", {-0.03, -0.03, -0.03}}, {"max", {0.03, 0.03, 0.03}}};
    const int k = axis[1] - 'x';
    const bool negative = axis[0] == '-';
    lower_limits[negative ? "max" : "min"][size_t(k)] = 0.0;
    ContactRig r(axis, json::object(), 0.02f, nullptr, lower_limits);
    const auto poses = r.solve(-10.0f, 0.0f);
    CHECK(r.along(poses, 2) == Approx(-0.01f).margin(kTolerance));  // lower stays at rest
    CHECK(r.along(poses, 1) == Approx(-0.01f).margin(kTolerance));  // upper took the whole 0.01
    CHECK((r.status(1) & ROMFACE_BONE_CONSTRAINED) != 0);
    CHECK((r.status(2) & ROMFACE_BONE_CONSTRAINED) != 0);
    // Still within the limits: the lower bone's offset along the axis is 0.
    CHECK(poses[2].translation[k] == Approx(-(negative ? -1.0f : 1.0f) * 0.01f).margin(kTolerance));
  }
  SECTION("both bones limited: resolved as far as the limits allow, then left") {
    // Gap 0.05 is more than the bones can ever reach: upper may rise 0.005, lower drop 0.004.
    const json upper_limits = {{"min", {-0.01, -0.01, -0.01}}, {"max", {0.005, 0.005, 0.005}}};
    const json lower_limits = {{"min", {-0.004, -0.004, -0.004}}, {"max", {0.01, 0.01, 0.01}}};
    ContactRig r("+y", {{"gap", 0.05}}, 0.02f, upper_limits, lower_limits);
    const auto poses = r.solve(0.0f, 0.0f);
    CHECK(r.along(poses, 1) == Approx(0.01f + 0.005f).margin(kTolerance));
    CHECK(r.along(poses, 2) == Approx(-0.01f - 0.004f).margin(kTolerance));
    CHECK((r.status(1) & ROMFACE_BONE_CONSTRAINED) != 0);
    CHECK((r.status(2) & ROMFACE_BONE_CONSTRAINED) != 0);
  }
}

TEST_CASE("contact: model-space limits and a rotated parent", "[contact][hierarchy]") {
  // upper on the head with model-space limits; lower on a jaw turned by a rotation channel: the
  // correction is along model +y whatever the jaw's rotation, and the outputs stay in limits.
  Skeleton skeleton;
  skeleton.add("head", -1, glm::vec3(0.0f, 1.6f, 0.0f));
  skeleton.add("jaw", 0, glm::vec3(0.0f, -0.02f, -0.05f));
  skeleton.add("upper", 0, glm::vec3(0.0f, 0.0f, 0.08f));
  skeleton.add("lower", 1, glm::vec3(0.0f, 0.0f, 0.13f));  // model (0, 1.58, 0.08)
  const json markers = json::array({marker_json("U", glm::vec3(0), glm::vec3(-10), glm::vec3(10)),
                                    marker_json("L", glm::vec3(0), glm::vec3(-10), glm::vec3(10)),
                                    marker_json("C", glm::vec3(0), glm::vec3(-10), glm::vec3(10))});
  json m = mapping_json(json::array(
      {{{"bone", "jaw"}, {"drive", "rotation"}, {"marker", "C"},
        {"rotation", json::array({{{"axis", "x"}, {"driver", "-y"}, {"min_deg", -20}, {"max_deg", 20}}})}},
       {{"bone", "upper"}, {"marker", "U"},
        {"limits", {{"space", "model"}, {"min", {-0.01, 1.55, 0.07}}, {"max", {0.01, 1.61, 0.09}}}}},
       {{"bone", "lower"}, {"marker", "L"},
        {"limits", {{"min", {-0.01, -0.03, -0.01}}, {"max", {0.01, 0.03, 0.01}}}}}}));
  m["constraints"] = json::array(
      {{{"type", "contact"}, {"upper", "upper"}, {"lower", "lower"}, {"axis", "+y"}, {"gap", 0.002}}});
  Profile profile;
  Mapping mapping;
  Rig rig;
  Solver solver;
  romface_error err{};
  REQUIRE(load_profile(profile_json(markers), &profile.p, &err) == ROMFACE_OK);
  REQUIRE(load_mapping(m, &mapping.m, &err) == ROMFACE_OK);
  const romface_skeleton_desc sk = skeleton.desc();
  INFO(err.message);
  REQUIRE(romface_rig_create(profile.p, mapping.m, &sk, nullptr, &rig.r, &err) == ROMFACE_OK);
  REQUIRE(romface_solver_create(rig.r, nullptr, &solver.s, &err) == ROMFACE_OK);
  for (float chin : {-10.0f, -4.0f, 0.0f, 6.0f}) {
    INFO("chin " << chin);
    // Upper down to its model min y 1.55; lower up by 0.03 in the jaw's axes.
    const float frame_markers[9] = {0, -10, 0, 0, 10, 0, 0, chin, 0};
    romface_frame frame{frame_markers, 3, 0.0, ROMFACE_FRAME_CLEANED};
    std::vector<romface_transform> poses(4);
    REQUIRE(romface_solve(solver.s, &frame, poses.data(), poses.size()) == ROMFACE_OK);
    const std::vector<glm::dmat4> model = compose(skeleton.parents, poses);
    const double upper_y = model[2][3][1], lower_y = model[3][3][1];
    CHECK(upper_y >= lower_y + 0.002 - 1e-6);
    CHECK(upper_y >= 1.55 - 1e-6);
    CHECK(upper_y <= 1.61 + 1e-6);
    for (int j = 0; j < 3; ++j) {
      const double offset = double(poses[3].translation[j]) - double(skeleton.rest[3].translation[j]);
      CHECK(offset >= double(j == 1 ? -0.03f : -0.01f) - 1e-6);
      CHECK(offset <= double(j == 1 ? 0.03f : 0.01f) + 1e-6);
    }
    const uint32_t* status = romface_solver_bone_status(solver.s);
    CHECK((status[2] & ROMFACE_BONE_CONSTRAINED) != 0);
    CHECK((status[3] & ROMFACE_BONE_CONSTRAINED) != 0);
  }
}

TEST_CASE("contact: binding refuses contact bones that carry model-dependent bones",
          "[contact][rig][errors]") {
  const json markers = json::array({marker_json("U", glm::vec3(0), glm::vec3(-10), glm::vec3(10)),
                                    marker_json("L", glm::vec3(0), glm::vec3(-10), glm::vec3(10)),
                                    marker_json("B", glm::vec3(0), glm::vec3(-10), glm::vec3(10))});
  const json local = {{"min", {-0.01, -0.01, -0.01}}, {"max", {0.01, 0.01, 0.01}}};
  Profile profile;
  romface_error err{};
  REQUIRE(load_profile(profile_json(markers), &profile.p, &err) == ROMFACE_OK);
  auto bind = [&](Skeleton& skeleton, const json& bones, romface_error& error) {
    json m = mapping_json(bones);
    m["constraints"] = json::array(
        {{{"type", "contact"}, {"upper", "upper"}, {"lower", "lower"}, {"axis", "+y"}}});
    Mapping mapping;
    REQUIRE(load_mapping(m, &mapping.m, &error) == ROMFACE_OK);
    const romface_skeleton_desc sk = skeleton.desc();
    Rig rig;
    const romface_result created =
        romface_rig_create(profile.p, mapping.m, &sk, nullptr, &rig.r, &error);
    romface_test::expect_check_agrees(created, error, [&](romface_problem_fn fn, void* user) {
      return romface_rig_check(profile.p, mapping.m, &sk, fn, user);
    });
    return created;
  };
  SECTION("the lower bone below the upper one") {
    Skeleton skeleton;
    skeleton.add("head", -1, glm::vec3(0.0f));
    skeleton.add("upper", 0, glm::vec3(0.0f, 0.01f, 0.0f));
    skeleton.add("lower", 1, glm::vec3(0.0f, -0.02f, 0.0f));
    const json bones = json::array({{{"bone", "upper"}, {"marker", "U"}, {"limits", local}},
                                    {{"bone", "lower"}, {"marker", "L"}, {"limits", local}}});
    romface_error error{};
    CHECK(bind(skeleton, bones, error) == ROMFACE_ERROR_INVALID_VALUE);
    CHECK(std::string(error.path) == "constraints[0].upper");
    CHECK(std::string(error.message).find("bone \"upper\" is an ancestor of \"lower\"") !=
          std::string::npos);
  }
  SECTION("a model-limit bone below the lower bone") {
    Skeleton skeleton;
    skeleton.add("head", -1, glm::vec3(0.0f));
    skeleton.add("upper", 0, glm::vec3(0.0f, 0.01f, 0.0f));
    skeleton.add("lower", 0, glm::vec3(0.0f, -0.01f, 0.0f));
    skeleton.add("tip", 2, glm::vec3(0.0f, -0.01f, 0.0f));  // model (0, -0.02, 0)
    const json bones = json::array(
        {{{"bone", "upper"}, {"marker", "U"}, {"limits", local}},
         {{"bone", "lower"}, {"marker", "L"}, {"limits", local}},
         {{"bone", "tip"}, {"marker", "B"},
          {"limits", {{"space", "model"}, {"min", {-0.01, -0.03, -0.01}}, {"max", {0.01, -0.01, 0.01}}}}}});
    romface_error error{};
    CHECK(bind(skeleton, bones, error) == ROMFACE_ERROR_INVALID_VALUE);
    CHECK(std::string(error.path) == "constraints[0].lower");
    CHECK(std::string(error.message).find("bone \"lower\" is an ancestor of \"tip\"") !=
          std::string::npos);
  }
  SECTION("a local-limit bone below a contact bone is fine (it rides along)") {
    Skeleton skeleton;
    skeleton.add("head", -1, glm::vec3(0.0f));
    skeleton.add("upper", 0, glm::vec3(0.0f, 0.01f, 0.0f));
    skeleton.add("lower", 0, glm::vec3(0.0f, -0.01f, 0.0f));
    skeleton.add("tip", 2, glm::vec3(0.0f, -0.01f, 0.0f));
    const json bones = json::array({{{"bone", "upper"}, {"marker", "U"}, {"limits", local}},
                                    {{"bone", "lower"}, {"marker", "L"}, {"limits", local}},
                                    {{"bone", "tip"}, {"marker", "B"}, {"limits", local}}});
    romface_error error{};
    INFO(error.message);
    CHECK(bind(skeleton, bones, error) == ROMFACE_OK);
  }
}

TEST_CASE("contact: smoothing and time do not let the bones cross", "[contact][smoothing]") {
  ContactRig r("+y", {{"gap", 0.001}});
  romface_solver_desc desc = romface_default_solver_desc();
  desc.smoothing.enabled = 1;
  Solver smooth;
  romface_error err{};
  REQUIRE(romface_solver_create(r.rig.r, &desc, &smooth.s, &err) == ROMFACE_OK);
  std::swap(r.solver.s, smooth.s);
  for (int f = 0; f < 240; ++f) {
    const float phase = float(f) / 30.0f;
    const auto poses = r.solve(-10.0f * std::sin(phase), 10.0f * std::sin(phase), double(f) / 60.0);
    CHECK(r.along(poses, 1) >= r.along(poses, 2) + 0.001f - kTolerance);
  }
}

namespace {

// Lips pressed beyond their ranges on a tilted head: the root "head" has a 25 degree rest turn
// about x, "upper" hangs on it, "lower" on a jaw turned by the chin marker C (-2 degrees per mm
// of C's y, limits +-20 degrees). Both lips have local limits +-0.01 m per axis (their markers'
// +-10 mm, 1:1). At rest (jaw 0) the lips are 4.5 mm apart along model +y.
struct PressedRig {
  Skeleton skeleton;
  Profile profile;
  Mapping mapping;
  Rig rig;
  Solver solver;

  explicit PressedRig(const json& constraints) {
    skeleton.add("head", -1, glm::vec3(0.0f, 1.6f, 0.0f),
                 glm::angleAxis(glm::radians(25.0f), glm::vec3(1.0f, 0.0f, 0.0f)));
    skeleton.add("jaw", 0, glm::vec3(0.0f, -0.02f, -0.05f));
    skeleton.add("upper", 0, glm::vec3(0.0f, 0.004f, 0.08f));
    skeleton.add("lower", 1, glm::vec3(0.0f, 0.02f, 0.132f));
    const json markers = json::array({marker_json("U", glm::vec3(0), glm::vec3(-10), glm::vec3(10)),
                                      marker_json("L", glm::vec3(0), glm::vec3(-10), glm::vec3(10)),
                                      marker_json("C", glm::vec3(0), glm::vec3(-10), glm::vec3(10))});
    const json box = {{"min", {-0.01, -0.01, -0.01}}, {"max", {0.01, 0.01, 0.01}}};
    json m = mapping_json(json::array(
        {{{"bone", "jaw"}, {"drive", "rotation"}, {"marker", "C"},
          {"rotation", json::array({{{"axis", "x"}, {"driver", "-y"}, {"min_deg", -20}, {"max_deg", 20}}})}},
         {{"bone", "upper"}, {"marker", "U"}, {"limits", box}},
         {{"bone", "lower"}, {"marker", "L"}, {"limits", box}}}));
    m["constraints"] = constraints;
    romface_error err{};
    REQUIRE(load_profile(profile_json(markers), &profile.p, &err) == ROMFACE_OK);
    REQUIRE(load_mapping(m, &mapping.m, &err) == ROMFACE_OK);
    const romface_skeleton_desc sk = skeleton.desc();
    INFO(err.message);
    REQUIRE(romface_rig_create(profile.p, mapping.m, &sk, nullptr, &rig.r, &err) == ROMFACE_OK);
    REQUIRE(romface_solver_create(rig.r, nullptr, &solver.s, &err) == ROMFACE_OK);
  }

  // The upper lip pressed down and back, the lower one up and forward, both 20 mm (twice their
  // range: clamped at (0, -0.01, -0.01) and (0, 0.01, 0.01)); the jaw at `jaw_deg`.
  std::vector<romface_transform> solve(float jaw_deg) {
    const float frame_markers[9] = {0, -20, -20, 0, 20, 20, 0, -0.5f * jaw_deg, 0};
    romface_frame frame{frame_markers, 3, 0.0, ROMFACE_FRAME_CLEANED};
    std::vector<romface_transform> poses(4);
    REQUIRE(romface_solve(solver.s, &frame, poses.data(), poses.size()) == ROMFACE_OK);
    return poses;
  }
  // Model-space separation along +y, upper minus lower.
  double separation(const std::vector<romface_transform>& poses) const {
    const std::vector<glm::dmat4> model = compose(skeleton.parents, poses);
    return model[2][3][1] - model[3][3][1];
  }
  double offset(const std::vector<romface_transform>& poses, int bone, int j) const {
    return double(poses[size_t(bone)].translation[j]) - double(skeleton.rest[size_t(bone)].translation[j]);
  }
  void check_in_limits(const std::vector<romface_transform>& poses) const {
    for (int bone : {2, 3})
      for (int j = 0; j < 3; ++j) {
        INFO("bone " << bone << " axis " << j);
        CHECK(offset(poses, bone, j) >= -0.01 - 1e-6);
        CHECK(offset(poses, bone, j) <= 0.01 + 1e-6);
      }
  }
};

const json kPressedContact = json::array(
    {{{"type", "contact"}, {"upper", "upper"}, {"lower", "lower"}, {"axis", "+y"}, {"gap", 0.001}}});

}  // namespace

TEST_CASE("contact: both lips clamped in the crossing direction, tilted head, turned jaw",
          "[contact][limits][hierarchy]") {
  // Moving either lip straight along model +y would push it further through the limit it is
  // clamped at on z (the head's tilt and the jaw's turn mix y and z), yet each can rise (fall)
  // by moving back from its y limit: the contact must be resolved inside both boxes.
  PressedRig free(json::array());
  PressedRig pressed(kPressedContact);
  for (float jaw_deg : {-5.0f, -2.5f, 0.0f, 2.0f}) {
    INFO("jaw " << jaw_deg << " degrees");
    const auto loose = free.solve(jaw_deg);
    const uint32_t* loose_status = romface_solver_bone_status(free.solver.s);
    REQUIRE((loose_status[2] & ROMFACE_BONE_CLAMPED) != 0);
    REQUIRE((loose_status[3] & ROMFACE_BONE_CLAMPED) != 0);
    REQUIRE(free.offset(loose, 2, 1) == Approx(-0.01).margin(1e-6));
    REQUIRE(free.offset(loose, 3, 2) == Approx(0.01).margin(1e-6));
    const double before = free.separation(loose);
    REQUIRE(before < 0.001 - 1e-4);  // crossed (beyond the gap) without the constraint

    const auto poses = pressed.solve(jaw_deg);
    const double after = pressed.separation(poses);
    WARN("jaw " << jaw_deg << " deg: lips " << 1000 * (before - 0.001) << " mm past the gap "
                << "unconstrained, " << 1000 * (after - 0.001) << " mm with the contact");
    CHECK(after >= 0.001 - 1e-6);
    CHECK(after <= 0.001 + 1e-5);  // no further than the gap needs
    pressed.check_in_limits(poses);
    const uint32_t* status = romface_solver_bone_status(pressed.solver.s);
    CHECK((status[2] & ROMFACE_BONE_CONSTRAINED) != 0);
    CHECK((status[3] & ROMFACE_BONE_CONSTRAINED) != 0);
  }
}

TEST_CASE("contact: when no pose inside both boxes meets the gap, each bone ends at its box's "
          "farthest point along the axis", "[contact][limits][hierarchy]") {
  // Jaw 10 degrees closed, gap 0.03: the most the boxes allow (upper at (0, 0.01, -0.01), lower
  // at (0, -0.01, 0.01)) leaves the lips 7 mm apart along +y, short of the gap; that pose is kept.
  json contact = kPressedContact;
  contact[0]["gap"] = 0.03;
  PressedRig r(contact);
  const auto poses = r.solve(-10.0f);
  const double expected[2][3] = {{0.0, 0.01, -0.01}, {0.0, -0.01, 0.01}};
  for (int bone : {2, 3})
    for (int j = 0; j < 3; ++j) {
      INFO("bone " << bone << " axis " << j);
      CHECK(r.offset(poses, bone, j) == Approx(expected[bone - 2][j]).margin(1e-6));
    }
  const double separation = r.separation(poses);
  CHECK(separation < 0.03);
  CHECK(separation == Approx(0.00719).margin(2e-5));
  const uint32_t* status = romface_solver_bone_status(r.solver.s);
  CHECK((status[2] & ROMFACE_BONE_CONSTRAINED) != 0);
  CHECK((status[3] & ROMFACE_BONE_CONSTRAINED) != 0);
}
