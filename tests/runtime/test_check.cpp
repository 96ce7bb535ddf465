// The checkers (romface_mapping_check_memory, romface_profile_check_memory, romface_rig_check):
// the loaders' own walk with a sink that goes on, so every problem of a file is listed at once,
// each with the loader's code, path and message, and the first one is the loader's.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstring>
#include <dirent.h>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "romface/romface.h"
#include "sample_data.h"
#include "test_check.h"
#include "test_rigs.h"

using nlohmann::json;
using namespace romface_test;

namespace {

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<std::string> files_in(const std::string& folder, const std::string& suffix) {
  std::vector<std::string> out;
  if (DIR* dir = opendir(folder.c_str())) {
    while (const dirent* entry = readdir(dir)) {
      const std::string name = entry->d_name;
      if (name.size() > suffix.size() &&
          name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0)
        out.push_back(folder + "/" + name);
    }
    closedir(dir);
  }
  std::sort(out.begin(), out.end());
  return out;
}

// "code path" of every problem, for exact comparisons.
std::vector<std::string> summary(const std::vector<Problem>& problems) {
  std::vector<std::string> out;
  for (const Problem& p : problems)
    out.push_back(std::string(romface_result_string(p.code)) + " @ " + p.path);
  return out;
}

std::vector<Problem> check_mapping(const std::string& text, const romface_check_desc* desc,
                                   romface_result* result = nullptr) {
  std::vector<Problem> all;
  const romface_result r =
      romface_mapping_check_memory(text.data(), text.size(), desc, collect_problem, &all);
  if (result) *result = r;
  return all;
}

std::vector<Problem> check_profile(const std::string& text, romface_result* result = nullptr) {
  std::vector<Problem> all;
  romface_check_desc desc{};
  desc.source_name = "actor.profile.json";
  const romface_result r =
      romface_profile_check_memory(text.data(), text.size(), &desc, collect_problem, &all);
  if (result) *result = r;
  return all;
}

}  // namespace

TEST_CASE("check: every mapping of tests/data/mapping-cases, loader and checker agree",
          "[check]") {
  const std::string folder = std::string(ROMFACE_TEST_DATA_DIR) + "/mapping-cases";
  const std::vector<std::string> files = files_in(folder, ".json");
  REQUIRE(files.size() >= 9);
  Profile profile;
  romface_error err{};
  REQUIRE(romface_profile_load_file(romface_test::kSampleProfile.c_str(), nullptr, &profile.p,
                                    &err) == ROMFACE_OK);
  for (const std::string& file : files) {
    INFO(file);
    const std::string text = read_text(file);
    romface_load_desc load{};
    load.source_name = file.c_str();
    Mapping mapping;
    const romface_result loaded =
        romface_mapping_load_memory(text.data(), text.size(), &load, &mapping.m, &err);
    romface_check_desc check{};
    check.source_name = file.c_str();
    expect_check_agrees(loaded, err, [&](romface_problem_fn fn, void* user) {
      return romface_mapping_check_memory(text.data(), text.size(), &check, fn, user);
    });
    // With the profile: the loader's problems come first in file order; a mapping that loads
    // then fails on its marker names exactly as romface_rig_check reports them.
    check.profile = profile.p;
    std::vector<Problem> with_profile;
    romface_mapping_check_memory(text.data(), text.size(), &check, collect_problem,
                                 &with_profile);
    if (loaded != ROMFACE_OK) {
      REQUIRE(!with_profile.empty());
      CHECK(with_profile.front().full_message == std::string(err.message));
    }
  }
}

TEST_CASE("check: a mapping's problems, all at once, each abandoning only its element",
          "[check]") {
  const std::string text = read_text(std::string(ROMFACE_TEST_DATA_DIR) +
                                     "/mapping-cases/many_problems.mapping.json");
  romface_check_desc desc{};
  desc.source_name = "many.json";
  romface_result result = ROMFACE_OK;
  const std::vector<Problem> all = check_mapping(text, &desc, &result);
  CHECK(result == ROMFACE_ERROR_INVALID_VALUE);
  // limit_space is an unknown key; bones[1] and [4] are refused for their limits, each field of
  // an entry its own element: bones[4]'s negative gain is reported too; in bones[3]'s limits the
  // unknown key and the missing "max" are reported, then its second use of "oris01" (the first
  // entry naming it was refused, but it named it).
  CHECK(summary(all) == std::vector<std::string>{
                            "invalid value @ limit_space",
                            "rest pose outside the limits @ bones[1].limits.min[0]",
                            "invalid value @ bones[3].limits.maxx",
                            "required field missing @ bones[3].limits.max",
                            "bone driven twice @ bones[3].bone",
                            "minimum greater than maximum @ bones[4].limits.min[1]",
                            "invalid value @ bones[4].gain",
                        });
  CHECK(all[0].full_message.rfind("many.json: limit_space: unknown key \"limit_space\"", 0) == 0);
  CHECK(all[0].message.rfind("unknown key \"limit_space\"", 0) == 0);
  CHECK(all[0].line == 0);

  SECTION("stopping after the first problem") {
    std::vector<Problem> first;
    CHECK(romface_mapping_check_memory(text.data(), text.size(), &desc, first_problem, &first) ==
          ROMFACE_ERROR_INVALID_VALUE);
    CHECK(first.size() == 1);
  }
  SECTION("no callback: counted only, same result") {
    CHECK(romface_mapping_check_memory(text.data(), text.size(), nullptr, nullptr, nullptr) ==
          ROMFACE_ERROR_INVALID_VALUE);
  }
}

TEST_CASE("check: every field of a bone entry is read, each problem abandoning its field only",
          "[check]") {
  const std::string text = read_text(std::string(ROMFACE_TEST_DATA_DIR) +
                                     "/mapping-cases/wrong_values.mapping.json");
  const std::vector<Problem> all = check_mapping(text, nullptr);
  // bones[3]'s one rotation channel has three problems (axis, driver, max_deg); the capture's
  // axes and scale are each reported; the first is still the loader's.
  CHECK(summary(all) == std::vector<std::string>{
                            "field has the wrong type @ extras",
                            "invalid value @ method",
                            "invalid value @ capture_to_model.axes[1]",
                            "invalid value @ capture_to_model.scale",
                            "field has the wrong type @ bones[0]",
                            "invalid value @ bones[1].drive",
                            "invalid value @ bones[2].markers",
                            "field has the wrong type @ bones[2].limits.max[2]",
                            "invalid value @ bones[3].rotation[0].axis",
                            "invalid value @ bones[3].rotation[0].driver",
                            "invalid value @ bones[3].rotation[0].max_deg",
                            "invalid value @ bones[4].limits.space",
                            "invalid value @ bones[4].saturation.knee",
                            "invalid value @ bones[5].rotation",
                        });
}

TEST_CASE("check: a refused bone entry's bone and marker names are still bound", "[check]") {
  Profile profile;
  romface_error err{};
  REQUIRE(load_profile(profile_json(json::array(
                           {marker_json("A", {0, 0, 0}, {-1, -1, -1}, {1, 1, 1})})),
                       &profile.p, &err) == ROMFACE_OK);
  Skeleton skeleton;
  skeleton.add("head", -1, glm::vec3(0.0f));
  skeleton.add("brow_l", 0, glm::vec3(0.0f, 0.01f, 0.0f));
  const romface_skeleton_desc sk = skeleton.desc();
  const json limits = {{"min", {-1, -1, -1}}, {"max", {1, 1, 1}}};
  const json doc = mapping_json(json::array({
      {{"bone", "brow_x"}, {"marker", "C"}, {"limits", limits}, {"gain", -1}},  // refused
      {{"bone", 3}, {"markers", {"A", "D"}}, {"limits", limits}},               // refused
      {{"bone", "head"}, {"marker", "E"}, {"limits", limits}},                  // bound
  }));
  romface_check_desc desc{};
  desc.profile = profile.p;
  desc.skeleton = &sk;
  // The walk's problems, the binding of the entries that passed, then the names the refused
  // entries gave (an entry whose bone name was refused: its markers only).
  CHECK(summary(check_mapping(doc.dump(), &desc)) ==
        std::vector<std::string>{
            "invalid value @ bones[0].gain",
            "field has the wrong type @ bones[1].bone",
            "unknown marker @ bones[2].marker",
            "unknown bone @ bones[0].bone",
            "unknown marker @ bones[0].marker",
            "unknown marker @ bones[1].markers[1]",
        });
  SECTION("a skeleton only") {
    desc.profile = nullptr;
    CHECK(summary(check_mapping(doc.dump(), &desc)) ==
          std::vector<std::string>{
              "invalid value @ bones[0].gain",
              "field has the wrong type @ bones[1].bone",
              "unknown bone @ bones[0].bone",
          });
  }
  SECTION("an invalid skeleton ends the binding checks, the refused entries' names too") {
    std::vector<int32_t> parents = skeleton.parents;
    parents[1] = 7;
    romface_skeleton_desc bad = sk;
    bad.parents = parents.data();
    desc.skeleton = &bad;
    CHECK(summary(check_mapping(doc.dump(), &desc)) ==
          std::vector<std::string>{
              "invalid value @ bones[0].gain",
              "field has the wrong type @ bones[1].bone",
              "invalid skeleton @ bones[1].parent",
          });
  }
  SECTION("nothing to bind to: the walk only") {
    CHECK(summary(check_mapping(doc.dump(), nullptr)) ==
          std::vector<std::string>{
              "invalid value @ bones[0].gain",
              "field has the wrong type @ bones[1].bone",
          });
  }
}

TEST_CASE("check: every duplicate key, then the walk over the later values", "[check]") {
  const std::string text =
      R"({"format": "romface.mapping", "version": 1, "method": "rom", "method": "rom",
          "bones": [{"bone": "a", "bone": "b", "marker": "M",
                     "limits": {"min": [0, 0, 0], "max": [0, 0, 1], "max": [-1, 0, 1]}}]})";
  const std::vector<Problem> all = check_mapping(text, nullptr);
  CHECK(summary(all) == std::vector<std::string>{
                            "duplicate name @ method",
                            "duplicate name @ bones[0].bone",
                            "duplicate name @ bones[0].limits.max",
                            "minimum greater than maximum @ bones[0].limits.min[0]",
                        });
  CHECK(all[0].full_message == "<memory>: method: key \"method\" appears twice in the same object");
}

TEST_CASE("check: a syntax error is the only problem, with line and column", "[check]") {
  const std::string text = "{\n  \"format\": \"romface.mapping\",\n  \"version\": 1,\n  \"bones\": [,]\n}";
  romface_result result = ROMFACE_OK;
  const std::vector<Problem> all = check_mapping(text, nullptr, &result);
  CHECK(result == ROMFACE_ERROR_JSON_SYNTAX);
  REQUIRE(all.size() == 1);
  CHECK(all[0].line == 4);
  CHECK(all[0].column == 13);
  CHECK(all[0].path.empty());
}

TEST_CASE("check: a contact on a refused bone entry is not reported again", "[check]") {
  json doc = mapping_json(json::array(
      {{{"bone", "upper"}, {"marker", "A"}, {"limits", {{"min", {1, 0, 0}}, {"max", {2, 0, 0}}}}},
       {{"bone", "lower"}, {"marker", "B"}, {"limits", {{"min", {0, 0, 0}}, {"max", {0, 0, 0}}}}}}));
  doc["constraints"] = json::array(
      {{{"type", "contact"}, {"upper", "upper"}, {"lower", "lower"}, {"axis", "+y"}},
       {{"type", "contact"}, {"upper", "lower"}, {"lower", "nobody"}, {"axis", "+y"}}});
  const std::vector<Problem> all = check_mapping(doc.dump(), nullptr);
  CHECK(summary(all) == std::vector<std::string>{
                            "rest pose outside the limits @ bones[0].limits.min[0]",
                            "unknown bone @ constraints[1].lower",
                        });
}

TEST_CASE("check: binding lists every unknown bone and marker at once", "[check]") {
  Profile profile;
  romface_error err{};
  REQUIRE(load_profile(profile_json(json::array(
                           {marker_json("A", {0, 0, 0}, {-1, -1, -1}, {1, 1, 1}),
                            marker_json("B", {0, 0, 0}, {-1, -1, -1}, {1, 1, 1})})),
                       &profile.p, &err) == ROMFACE_OK);
  Skeleton skeleton;
  skeleton.add("head", -1, glm::vec3(0.0f));
  skeleton.add("brow_l", 0, glm::vec3(0.0f, 0.01f, 0.0f));
  skeleton.add("brow_r", 0, glm::vec3(0.0f, 0.01f, 0.0f));
  const romface_skeleton_desc sk = skeleton.desc();
  const json limits = {{"min", {-1, -1, -1}}, {"max", {1, 1, 1}}};
  const json model_limits = {{"space", "model"}, {"min", {-1, 0.5, -1}}, {"max", {1, 1, 1}}};
  const json doc = mapping_json(json::array({
      {{"bone", "brow_x"}, {"marker", "C"}, {"limits", limits}},           // bone and marker
      {{"bone", "brow_l"}, {"markers", {"A", "D", "E"}}, {"limits", limits}},  // two markers
      {{"bone", "brow_r"}, {"marker", "B"}, {"limits", model_limits}},     // rest outside
      {{"bone", "head"}, {"marker", "A"}, {"limits", limits}},             // fine
  }));
  const std::string text = doc.dump();
  romface_check_desc desc{};
  desc.source_name = "face.mapping.json";
  desc.profile = profile.p;
  desc.skeleton = &sk;
  romface_result result = ROMFACE_OK;
  const std::vector<Problem> all = check_mapping(text, &desc, &result);
  CHECK(result == ROMFACE_ERROR_UNKNOWN_BONE);
  CHECK(summary(all) == std::vector<std::string>{
                            "unknown bone @ bones[0].bone",
                            "unknown marker @ bones[0].marker",
                            "unknown marker @ bones[1].markers[1]",
                            "unknown marker @ bones[1].markers[2]",
                            "rest pose outside the limits @ bones[2].limits.min[1]",
                        });
  CHECK(all[0].full_message ==
        "face.mapping.json: bones[0].bone: bone \"brow_x\" is not in the skeleton (did you mean "
        "\"brow_l\"?)");

  SECTION("the same through romface_rig_check, first problem as romface_rig_create's") {
    Mapping mapping;
    romface_load_desc load{};
    load.source_name = "face.mapping.json";
    REQUIRE(romface_mapping_load_memory(text.data(), text.size(), &load, &mapping.m, &err) ==
            ROMFACE_OK);
    Rig rig;
    const romface_result created =
        romface_rig_create(profile.p, mapping.m, &sk, nullptr, &rig.r, &err);
    const std::vector<Problem> bound =
        expect_check_agrees(created, err, [&](romface_problem_fn fn, void* user) {
          return romface_rig_check(profile.p, mapping.m, &sk, fn, user);
        });
    CHECK(summary(bound) == summary(all));
  }
  SECTION("stopping inside the binding checks") {
    std::vector<Problem> first;
    CHECK(romface_mapping_check_memory(text.data(), text.size(), &desc, first_problem, &first) ==
          ROMFACE_ERROR_UNKNOWN_BONE);
    REQUIRE(first.size() == 1);
    CHECK(first[0].path == "bones[0].bone");
  }
  SECTION("a profile only: marker names") {
    desc.skeleton = nullptr;
    CHECK(summary(check_mapping(text, &desc)) == std::vector<std::string>{
                                                     "unknown marker @ bones[0].marker",
                                                     "unknown marker @ bones[1].markers[1]",
                                                     "unknown marker @ bones[1].markers[2]",
                                                 });
  }
  SECTION("a skeleton only: bone names and rest poses") {
    desc.profile = nullptr;
    CHECK(summary(check_mapping(text, &desc)) ==
          std::vector<std::string>{
              "unknown bone @ bones[0].bone",
              "rest pose outside the limits @ bones[2].limits.min[1]",
          });
  }
  SECTION("an invalid skeleton is reported with source \"skeleton\"") {
    std::vector<int32_t> parents = skeleton.parents;
    parents[2] = 7;
    romface_skeleton_desc bad = sk;
    bad.parents = parents.data();
    desc.skeleton = &bad;
    const std::vector<Problem> found = check_mapping(text, &desc);
    REQUIRE(found.size() == 1);
    CHECK(found[0].code == ROMFACE_ERROR_INVALID_SKELETON);
    CHECK(found[0].path == "bones[2].parent");
    CHECK(std::string(found[0].full_message).rfind("skeleton: bones[2].parent: ", 0) == 0);
  }
}

TEST_CASE("check: a profile's problems, all at once", "[check]") {
  const json doc = {
      {"format", "romface.profile"},
      {"version", 1},
      {"units", "inch"},
      {"rate_hz", -1},
      {"markers",
       {marker_json("A", {0, 0, 0}, {-1, -1, -1}, {1, 1, 1}),
        marker_json("B", {5, 0, 0}, {-1, -1, -1}, {1, 1, 1}),   // rest outside
        marker_json("C", {0, 1, 0}, {-1, -1, -1}, {1, 2, 1}),
        marker_json("D", {0, 0, 1}, {-1, -1, -1}, {1, 1, 2})}},
      {"stabilisation", {{"markers", {"A", "B", "C"}}}},  // B was refused: not reported again
      {"hierarchy", {{"method", "rigid"}, {"jaw_markers", {"A", "C", "X"}}, {"children", {"D"}}}},
      {"cleaning", 3}};
  romface_result result = ROMFACE_OK;
  const std::vector<Problem> all = check_profile(doc.dump(), &result);
  CHECK(result == ROMFACE_ERROR_INVALID_VALUE);
  CHECK(summary(all) == std::vector<std::string>{
                            "invalid value @ units",
                            "invalid value @ rate_hz",
                            "rest pose outside the limits @ markers[1].rest[0]",
                            "unknown marker @ hierarchy.jaw_markers[2]",
                            "field has the wrong type @ cleaning",
                        });
  // The loader stops at the first.
  Profile profile;
  romface_error err{};
  CHECK(load_profile(doc, &profile.p, &err) == ROMFACE_ERROR_INVALID_VALUE);
  CHECK(std::string(err.path) == "units");
}

TEST_CASE("check: invalid arguments", "[check]") {
  CHECK(romface_mapping_check_memory(nullptr, 3, nullptr, nullptr, nullptr) ==
        ROMFACE_ERROR_INVALID_ARGUMENT);
  CHECK(romface_profile_check_memory(nullptr, 3, nullptr, nullptr, nullptr) ==
        ROMFACE_ERROR_INVALID_ARGUMENT);
  CHECK(romface_rig_check(nullptr, nullptr, nullptr, nullptr, nullptr) ==
        ROMFACE_ERROR_INVALID_ARGUMENT);
  const std::string ok = R"({"format": "romface.mapping", "version": 1, "bones": []})";
  CHECK(romface_mapping_check_memory(ok.data(), ok.size(), nullptr, nullptr, nullptr) ==
        ROMFACE_OK);
}

TEST_CASE("check: a text cut anywhere never crashes and agrees with the loader", "[check]") {
  const std::string text = read_text(std::string(ROMFACE_TEST_DATA_DIR) +
                                     "/mapping-cases/wrong_values.mapping.json");
  for (size_t cut = 0; cut <= text.size(); cut += 7) {
    const std::string part = text.substr(0, cut);
    Mapping mapping;
    romface_error err{};
    const romface_result loaded =
        romface_mapping_load_memory(part.data(), part.size(), nullptr, &mapping.m, &err);
    std::vector<Problem> all;
    CHECK(romface_mapping_check_memory(part.data(), part.size(), nullptr, collect_problem, &all) ==
          loaded);
    if (loaded != ROMFACE_OK) {
      REQUIRE(!all.empty());
      CHECK(all.front().full_message == std::string(err.message));
    }
  }
}
