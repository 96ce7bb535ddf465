// Binding a profile and a mapping to a skeleton: every binding error with its exact code and
// culprit, the rig's queries, and the thesis' own mapping (Appendix B) bound and solved.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "test_check.h"
#include "test_rigs.h"

using namespace romface_test;

namespace {

std::string fixture(const char* name) {
  return std::string(ROMFACE_TEST_DATA_DIR) + "/fixtures/" + name;
}

// A two-marker profile and a small skeleton: head -> jaw -> lip, plus a brow.
struct Small {
  Skeleton skeleton;
  json markers = json::array({marker_json("Chin", glm::vec3(0, -80, 90), glm::vec3(-5, -110, 85),
                                          glm::vec3(5, -78, 95)),
                              marker_json("LEyebrowMid", glm::vec3(30, 40, 80),
                                          glm::vec3(28, 36, 78), glm::vec3(32, 46, 82))});
  Small() {
    skeleton.add("head", -1, glm::vec3(0, 1.6f, 0));
    skeleton.add("jaw", 0, glm::vec3(0, -0.05f, 0.01f));
    skeleton.add("brow_l", 0, glm::vec3(0.03f, 0.04f, 0.08f));
  }
  json brow(const std::string& bone = "brow_l", const std::string& marker = "LEyebrowMid") {
    return {{"bone", bone}, {"marker", marker},
            {"limits", {{"min", {-0.002, -0.004, -0.002}}, {"max", {0.002, 0.006, 0.002}}}}};
  }
  romface_result bind(const json& bones, romface_error& err, romface_rig** rig) {
    Profile p;
    Mapping m;
    REQUIRE(load_profile(profile_json(markers), &p.p, &err) == ROMFACE_OK);
    romface_load_desc desc{};
    desc.source_name = "face.mapping.json";
    const romface_result loaded = load_mapping(mapping_json(bones), &m.m, &err, &desc);
    INFO(err.message);
    REQUIRE(loaded == ROMFACE_OK);
    const romface_skeleton_desc sk = skeleton.desc();
    const romface_result created = romface_rig_create(p.p, m.m, &sk, nullptr, rig, &err);
    // The binding check is the same walk: its first problem is romface_rig_create's.
    romface_test::expect_check_agrees(created, err, [&](romface_problem_fn fn, void* user) {
      return romface_rig_check(p.p, m.m, &sk, fn, user);
    });
    // And so is a mapping check given the profile and the skeleton.
    const std::string text = mapping_json(bones).dump();
    romface_check_desc check{};
    check.source_name = "face.mapping.json";
    check.profile = p.p;
    check.skeleton = &sk;
    romface_test::expect_check_agrees(created, err, [&](romface_problem_fn fn, void* user) {
      return romface_mapping_check_memory(text.data(), text.size(), &check, fn, user);
    });
    return created;
  }
};

bool contains(const char* message, const char* part) { return std::strstr(message, part) != nullptr; }

}  // namespace

TEST_CASE("binding errors name the culprit", "[rig][errors]") {
  Small s;
  romface_error err{};
  Rig rig;

  SECTION("unknown bone, with a suggestion") {
    CHECK(s.bind(json::array({s.brow("brow_L1")}), err, &rig.r) == ROMFACE_ERROR_UNKNOWN_BONE);
    CHECK(std::string(err.path) == "bones[0].bone");
    CHECK(contains(err.message,
                   "face.mapping.json: bones[0].bone: bone \"brow_L1\" is not in the skeleton "
                   "(did you mean \"brow_l\"?)"));
  }
  SECTION("unknown marker, with a suggestion (the issue's example)") {
    json bones = json::array({s.brow(), s.brow("jaw", "LEyebrowMidd")});
    bones[1]["markers"] = json::array({"LEyebrowMidd"});
    bones[1].erase("marker");
    CHECK(s.bind(bones, err, &rig.r) == ROMFACE_ERROR_UNKNOWN_MARKER);
    CHECK(std::string(err.path) == "bones[1].markers[0]");
    CHECK(contains(err.message,
                   "face.mapping.json: bones[1].markers[0]: marker \"LEyebrowMidd\" is not in the "
                   "profile (did you mean \"LEyebrowMid\"?)"));
  }
  SECTION("unknown marker without a plausible suggestion") {
    CHECK(s.bind(json::array({s.brow("brow_l", "Zygomatic")}), err, &rig.r) ==
          ROMFACE_ERROR_UNKNOWN_MARKER);
    CHECK(std::string(err.path) == "bones[0].marker");
    CHECK(contains(err.message, "marker \"Zygomatic\" is not in the profile"));
    CHECK(!contains(err.message, "did you mean"));
  }
  SECTION("model-space limits that do not contain the bone's rest") {
    json brow = s.brow();
    // brow_l rests at model (0.03, 1.64, 0.08); these limits stop at y = 1.63.
    brow["limits"] = {{"space", "model"}, {"min", {0.02, 1.62, 0.07}}, {"max", {0.04, 1.63, 0.09}}};
    CHECK(s.bind(json::array({brow}), err, &rig.r) == ROMFACE_ERROR_REST_OUTSIDE_LIMITS);
    CHECK(std::string(err.path) == "bones[0].limits.max[1]");
    CHECK(contains(err.message, "bone \"brow_l\" rests at y = 1.64"));
  }
  SECTION("skeleton: a parent cycle") {
    s.skeleton.parents = {2, 0, 1};
    CHECK(s.bind(json::array({s.brow()}), err, &rig.r) == ROMFACE_ERROR_INVALID_SKELETON);
    CHECK(contains(err.message, "is on a parent cycle"));
  }
  SECTION("skeleton: a parent index out of range") {
    s.skeleton.parents[2] = 7;
    CHECK(s.bind(json::array({s.brow()}), err, &rig.r) == ROMFACE_ERROR_INVALID_SKELETON);
    CHECK(std::string(err.path) == "bones[2].parent");
    CHECK(contains(err.message, "bone \"brow_l\" has parent index 7"));
  }
  SECTION("skeleton: duplicate bone names") {
    s.skeleton.names[2] = "jaw";
    CHECK(s.bind(json::array({s.brow("jaw")}), err, &rig.r) == ROMFACE_ERROR_DUPLICATE_NAME);
    CHECK(contains(err.message, "bone name \"jaw\" is used twice (bones 1 and 2)"));
  }
  SECTION("skeleton: a rest pose that is not a unit quaternion") {
    s.skeleton.rest[1].rotation[3] = 2.0f;
    CHECK(s.bind(json::array({s.brow()}), err, &rig.r) == ROMFACE_ERROR_INVALID_SKELETON);
    CHECK(std::string(err.path) == "bones[1].rest_pose");
  }
  SECTION("skeleton: a NaN in the rest pose") {
    s.skeleton.rest[0].translation[1] = std::numeric_limits<float>::quiet_NaN();
    CHECK(s.bind(json::array({s.brow()}), err, &rig.r) == ROMFACE_ERROR_INVALID_SKELETON);
    CHECK(contains(err.message, "bone \"head\""));
  }
  CHECK(rig.r == nullptr);
  CHECK(err.code != ROMFACE_OK);
}

TEST_CASE("rig queries", "[rig]") {
  Small s;
  romface_error err{};
  Rig rig;
  REQUIRE(s.bind(json::array({s.brow()}), err, &rig.r) == ROMFACE_OK);
  CHECK(err.code == ROMFACE_OK);
  CHECK(romface_rig_marker_count(rig.r) == 2);
  CHECK(romface_rig_marker_index(rig.r, "Chin") == 0);
  CHECK(romface_rig_marker_index(rig.r, "chin") == -1);
  CHECK(std::string(romface_rig_marker_name(rig.r, 1)) == "LEyebrowMid");
  CHECK(romface_rig_marker_name(rig.r, 2) == nullptr);
  CHECK(romface_rig_bone_count(rig.r) == 3);
  CHECK(romface_rig_bone_index(rig.r, "brow_l") == 2);
  CHECK(romface_rig_bone_parent(rig.r, 2) == 0);
  CHECK(romface_rig_bone_parent(rig.r, 0) == -1);
  CHECK(romface_rig_bone_is_driven(rig.r, 2) == 1);
  CHECK(romface_rig_bone_is_driven(rig.r, 1) == 0);
  CHECK(romface_rig_memory_size(rig.r) > 0);
  romface_rig* none = nullptr;
  CHECK(romface_rig_create(nullptr, nullptr, nullptr, nullptr, &none, &err) ==
        ROMFACE_ERROR_INVALID_ARGUMENT);
}

TEST_CASE("the thesis' own mapping binds to a FaceRobot profile and solves", "[rig][thesis]") {
  Profile profile;
  Mapping mapping;
  romface_error err{};
  REQUIRE(romface_profile_load_file(fixture("facerobot.profile.json").c_str(), nullptr,
                                    &profile.p, &err) == ROMFACE_OK);
  REQUIRE(romface_mapping_load_file(fixture("thesis_appendix_b.mapping.json").c_str(), nullptr,
                                    &mapping.m, &err) == ROMFACE_OK);
  // The thesis' model is not available: a flat skeleton whose bones rest in the middle of their
  // model-space limits (on the limit for locked axes), the jaw at the origin.
  std::ifstream in(fixture("thesis_appendix_b.mapping.json"));
  const json j = json::parse(in);
  Skeleton sk;
  std::vector<std::pair<glm::dvec3, glm::dvec3>> limits;
  for (const json& bone : j["bones"]) {
    glm::vec3 rest(0.0f);
    if (bone.contains("limits")) {
      for (int k = 0; k < 3; ++k)
        rest[k] = 0.5f * (bone["limits"]["min"][size_t(k)].get<float>() +
                          bone["limits"]["max"][size_t(k)].get<float>());
      limits.emplace_back(
          glm::dvec3(bone["limits"]["min"][0], bone["limits"]["min"][1], bone["limits"]["min"][2]),
          glm::dvec3(bone["limits"]["max"][0], bone["limits"]["max"][1], bone["limits"]["max"][2]));
    } else {
      limits.emplace_back(glm::dvec3(0), glm::dvec3(0));
    }
    sk.add(bone["bone"].get<std::string>(), -1, rest);
  }
  REQUIRE(sk.names.size() == 21);
  const romface_skeleton_desc desc = sk.desc();
  Rig rig;
  Solver solver;
  const romface_result bound = romface_rig_create(profile.p, mapping.m, &desc, nullptr, &rig.r, &err);
  INFO(err.message);
  REQUIRE(bound == ROMFACE_OK);
  REQUIRE(romface_solver_create(rig.r, nullptr, &solver.s, &err) == ROMFACE_OK);
  const size_t markers = romface_rig_marker_count(rig.r);
  REQUIRE(markers == 37);
  // Sweep every marker from its min to its max: every bone stays within the thesis' limits,
  // locked axes never move, and the bones do move.
  std::vector<romface_transform> poses(21);
  double travel = 0.0;
  for (int step = 0; step <= 20; ++step) {
    std::vector<float> frame(3 * markers);
    for (size_t m = 0; m < markers; ++m) {
      float rest[3], lo[3], hi[3];
      REQUIRE(romface_profile_marker_range(profile.p, m, rest, lo, hi) == ROMFACE_OK);
      for (int k = 0; k < 3; ++k) frame[3 * m + size_t(k)] = lo[k] + (hi[k] - lo[k]) * float(step) / 20.0f;
    }
    romface_frame f{frame.data(), markers, step / 120.0, ROMFACE_FRAME_CLEANED};
    REQUIRE(romface_solve(solver.s, &f, poses.data(), poses.size()) == ROMFACE_OK);
    for (size_t b = 0; b < 21; ++b) {
      INFO("bone " << sk.names[b] << " step " << step);
      REQUIRE(finite_pose(poses[b]));
      for (int k = 0; k < 3; ++k) {
        const double v = double(poses[b].translation[k]);
        if (!j["bones"][b].contains("limits")) continue;
        CHECK(v >= limits[b].first[k] - 1e-6);
        CHECK(v <= limits[b].second[k] + 1e-6);
        if (limits[b].first[k] == limits[b].second[k]) CHECK(poses[b].translation[k] == sk.rest[b].translation[k]);
        travel += std::fabs(v - double(sk.rest[b].translation[k]));
      }
    }
  }
  CHECK(travel > 0.01);
  // The thesis left the jaw's limits at zero: it never turns.
  const int32_t jaw = romface_rig_bone_index(rig.r, "MJaw");
  REQUIRE(jaw >= 0);
  CHECK(poses[size_t(jaw)].rotation[3] == 1.0f);
}

TEST_CASE("romface_suggest_name is the rule behind the runtime's suggestions", "[rig][suggest]") {
  const char* names[] = {"FaceRobot_LEyebrowMid", nullptr, "FaceRobot_LEyebrowEnd", "jaw"};
  CHECK(romface_suggest_name("FaceRobot_LEyebrowMidd", names, 4) == 0);
  CHECK(romface_suggest_name("FaceRobot_LEyebrwoEnd", names, 4) == 2);  // swapped letters
  CHECK(romface_suggest_name("JAW", names, 4) == 3);                    // case-insensitive
  CHECK(romface_suggest_name("Zygomatic", names, 4) == -1);
  CHECK(romface_suggest_name(nullptr, names, 4) == -1);
  // An empty name or candidate is never a suggestion.
  const char* with_empty[] = {"", "j"};
  CHECK(romface_suggest_name("", with_empty, 2) == -1);
  CHECK(romface_suggest_name("a", with_empty, 2) == 1);
  // The first of two equally close candidates; an exact match ends the search.
  const char* twins[] = {"lid_L", "lid_R", "LID_l"};
  CHECK(romface_suggest_name("lid_X", twins, 3) == 0);
  CHECK(romface_suggest_name("lid_r", twins, 3) == 1);
  CHECK(romface_suggest_name("lid_l", twins, 3) == 0);
  // Exactly a third of the name away is close enough; one more edit is not.
  const char* nine[] = {"abcdefghi"};
  CHECK(romface_suggest_name("abcdefXYZ", nine, 1) == 0);   // 3 of 9
  CHECK(romface_suggest_name("abcdeWXYZ", nine, 1) == -1);  // 4 of 9
  // Lengths alone decide: more than a third longer or shorter is never suggested.
  const char* short_one[] = {"jaw"};
  CHECK(romface_suggest_name("jawbone", short_one, 1) == -1);
  // Long names (past 256 bytes) are not typos of a name and get no suggestion, however close.
  const std::string long_name(300, 'a');
  const std::string long_typo = std::string(299, 'a') + "b";
  const char* long_names[] = {long_typo.c_str(), "jaw"};
  CHECK(romface_suggest_name(long_name.c_str(), long_names, 2) == -1);
  const std::string near_limit(256, 'a');
  const std::string near_typo = std::string(255, 'a') + "b";
  const char* near_names[] = {near_typo.c_str()};
  CHECK(romface_suggest_name(near_limit.c_str(), near_names, 1) == 0);
}

TEST_CASE("romface_suggest_name agrees with the full edit distance on every pair", "[rig][suggest]") {
  // A plain full-matrix optimal string alignment distance, the reference for the bounded one.
  const auto reference = [](const std::string& a, const std::string& b) {
    std::vector<std::vector<size_t>> d(a.size() + 1, std::vector<size_t>(b.size() + 1));
    for (size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
    for (size_t j = 0; j <= b.size(); ++j) d[0][j] = j;
    const auto same = [](char x, char y) { return std::tolower(x) == std::tolower(y); };
    for (size_t i = 1; i <= a.size(); ++i)
      for (size_t j = 1; j <= b.size(); ++j) {
        d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1,
                            d[i - 1][j - 1] + (same(a[i - 1], b[j - 1]) ? 0 : 1)});
        if (i > 1 && j > 1 && same(a[i - 1], b[j - 2]) && same(a[i - 2], b[j - 1]))
          d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
      }
    return d[a.size()][b.size()];
  };
  // Every name against every other of a small alphabet's words, and the expected answer by the
  // rule: the first candidate of least distance, when it is within a third of the name's length.
  std::vector<std::string> words;
  for (const char* w : {"", "a", "ab", "ba", "abc", "acb", "bca", "abcd", "abdc", "dcba", "aabb",
                        "abab", "bbaa", "abcde", "edcba", "abced", "aXcde", "abcdef", "Abcdef",
                        "abcdefghi", "abcXefghY", "bacdefgih", "lid_L", "lid_R"})
    words.emplace_back(w);
  std::vector<const char*> pointers;
  for (const std::string& w : words) pointers.push_back(w.c_str());
  for (const std::string& name : words) {
    INFO(name);
    int32_t expected = -1;
    size_t best = SIZE_MAX;
    for (size_t i = 0; i < words.size(); ++i) {
      if (words[i].empty()) continue;  // never suggested
      const size_t d = reference(name, words[i]);
      if (d < best) {
        best = d;
        expected = int32_t(i);
      }
    }
    if (name.empty() || best > std::max<size_t>(1, name.size() / 3)) expected = -1;
    CHECK(romface_suggest_name(name.c_str(), pointers.data(), pointers.size()) == expected);
    // And against each word alone: the same verdict as the reference distance.
    for (size_t i = 0; i < words.size(); ++i) {
      const bool close = !name.empty() && !words[i].empty() &&
                         reference(name, words[i]) <= std::max<size_t>(1, name.size() / 3);
      CHECK((romface_suggest_name(name.c_str(), &pointers[i], 1) == 0) == close);
    }
  }
}
