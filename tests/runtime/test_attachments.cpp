// The mapping's "attachments" block (docs/formats.md): the loader's every refusal with its exact
// code and path, the weights normalised, the check walk listing several problems at once, and rig
// creation resolving (and refusing, with a suggestion) the marker and bone names.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>
#include <vector>

#include "../../runtime/src/rig.h"  // white-box: the rig's resolved attachments
#include "romface/romface.h"
#include "test_check.h"
#include "test_rigs.h"

using nlohmann::json;
using namespace romface_test;

namespace {

json attached_mapping() {
  json doc = mapping_json(json::array({
      {{"bone", "lip"},
       {"marker", "A"},
       {"limits", {{"min", {-0.01, -0.01, -0.01}}, {"max", {0.01, 0.01, 0.01}}}}},
  }));
  doc["attachments"] = json::parse(R"({
    "_comment": "two markers on the skin",
    "fit_rms": 0.0012,
    "markers": [
      {"marker": "A", "position": [0.01, 0.02, 0.03], "weights": {"lip": 0.6, "head": 0.2},
       "distance": 0.0005},
      {"marker": "B", "position": [0, 0.01, 0.02], "weights": {"head": 1, "_comment": "rigid"}}
    ]
  })");
  return doc;
}

struct Loaded {
  romface_result code = ROMFACE_OK;
  romface_error error{};
  romface_mapping* mapping = nullptr;
  ~Loaded() { romface_mapping_destroy(mapping); }
};

// Loads `doc`; the checker's first problem agrees with the loader's.
void load(const json& doc, Loaded& out) {
  const std::string text = doc.dump();
  romface_load_desc desc{};
  desc.source_name = "face.mapping.json";
  out.code = romface_mapping_load_memory(text.data(), text.size(), &desc, &out.mapping, &out.error);
  romface_check_desc check{};
  check.source_name = desc.source_name;
  expect_check_agrees(out.code, out.error, [&](romface_problem_fn fn, void* user) {
    return romface_mapping_check_memory(text.data(), text.size(), &check, fn, user);
  });
}

void expect_refused(const json& doc, romface_result code, const std::string& path,
                    const std::string& needle) {
  Loaded loaded;
  load(doc, loaded);
  INFO("message: " << loaded.error.message);
  CHECK(loaded.code == code);
  CHECK(loaded.mapping == nullptr);
  CHECK(std::string(loaded.error.path) == path);
  CHECK(std::string(loaded.error.message).find(needle) != std::string::npos);
}

std::vector<std::string> summary(const std::vector<Problem>& problems) {
  std::vector<std::string> out;
  for (const Problem& p : problems)
    out.push_back(std::string(romface_result_string(p.code)) + " @ " + p.path);
  return out;
}

struct Face {
  Profile profile;
  Skeleton skeleton;
  Face() {
    romface_error err{};
    REQUIRE(load_profile(profile_json(json::array(
                             {marker_json("A", {0, 0, 0}, {-1, -1, -1}, {1, 1, 1}),
                              marker_json("B", {0, 0, 0}, {-1, -1, -1}, {1, 1, 1})})),
                         &profile.p, &err) == ROMFACE_OK);
    skeleton.add("head", -1, glm::vec3(0.0f));
    skeleton.add("lip", 0, glm::vec3(0.0f, 0.01f, 0.0f));
  }
};

}  // namespace

TEST_CASE("attachments: loaded into the mapping, weights normalised", "[mapping][attachments]") {
  Loaded loaded;
  load(attached_mapping(), loaded);
  REQUIRE(loaded.code == ROMFACE_OK);
  const romface_mapping& m = *loaded.mapping;
  REQUIRE(m.attachment_count == 2);
  CHECK(m.attachment_fit_rms == Approx(0.0012f));
  const romface::MappingAttachment& a = m.attachments[0];
  CHECK(std::string(a.marker) == "A");
  CHECK(a.rest[0] == 0.01f);
  CHECK(a.rest[2] == 0.03f);
  REQUIRE(a.weight_count == 2);
  CHECK(std::string(a.bones[0]) == "head");  // in name order (the weights are a JSON object)
  CHECK(std::string(a.bones[1]) == "lip");
  CHECK(a.weights[0] == Approx(0.25f));
  CHECK(a.weights[1] == Approx(0.75f));  // 0.6 / 0.8
  CHECK(a.distance == Approx(0.0005f));
  CHECK(a.entry == 0);
  const romface::MappingAttachment& b = m.attachments[1];
  REQUIRE(b.weight_count == 1);  // "_comment" is a comment, not a bone
  CHECK(b.weights[0] == 1.0f);
  CHECK(b.distance == 0.0f);  // default

  SECTION("absent: none") {
    json doc = attached_mapping();
    doc.erase("attachments");
    Loaded none;
    load(doc, none);
    REQUIRE(none.code == ROMFACE_OK);
    CHECK(none.mapping->attachment_count == 0);
    CHECK(none.mapping->attachment_fit_rms == 0.0f);
  }
}

TEST_CASE("attachments: every refusal, with its code and path", "[mapping][attachments]") {
  const auto edit = [](auto&& change) {
    json doc = attached_mapping();
    change(doc["attachments"]);
    return doc;
  };
  const std::string m0 = "attachments.markers[0]";
  expect_refused(edit([](json& a) { a["markers"][0]["weight"] = 1; }), ROMFACE_ERROR_INVALID_VALUE,
                 m0 + ".weight", "unknown key \"weight\" (did you mean \"weights\"?)");
  expect_refused(edit([](json& a) { a["fit"] = 1; }), ROMFACE_ERROR_INVALID_VALUE,
                 "attachments.fit", "unknown key \"fit\"");
  expect_refused(edit([](json& a) { a["markers"][0]["weights"]["lip"] = 0; }),
                 ROMFACE_ERROR_INVALID_VALUE, m0 + ".weights.lip",
                 "weight 0 of bone \"lip\" must be greater than 0 and at most 1");
  expect_refused(edit([](json& a) { a["markers"][0]["weights"]["lip"] = -0.5; }),
                 ROMFACE_ERROR_INVALID_VALUE, m0 + ".weights.lip", "weight -0.5 of bone \"lip\"");
  expect_refused(edit([](json& a) { a["markers"][0]["weights"]["lip"] = 1.5; }),
                 ROMFACE_ERROR_INVALID_VALUE, m0 + ".weights.lip", "weight 1.5 of bone \"lip\"");
  expect_refused(edit([](json& a) { a["markers"][0]["weights"]["lip"] = "0.5"; }),
                 ROMFACE_ERROR_WRONG_TYPE, m0 + ".weights.lip", "expected a number");
  {  // NaN cannot be written in JSON: a number that overflows a double is the non-finite one
    json doc = attached_mapping();
    std::string text = doc.dump();
    const std::string from = "\"lip\":0.6";
    REQUIRE(text.find(from) != std::string::npos);
    text.replace(text.find(from), from.size(), "\"lip\":1e999");
    romface_mapping* mapping = nullptr;
    romface_error err{};
    CHECK(romface_mapping_load_memory(text.data(), text.size(), nullptr, &mapping, &err) ==
          ROMFACE_ERROR_NOT_FINITE);
    CHECK(mapping == nullptr);
    CHECK(std::string(err.path) == m0 + ".weights.lip");
  }
  expect_refused(edit([](json& a) {
                   json& w = a["markers"][0]["weights"];
                   for (int k = 0; k < 7; ++k) w["bone" + std::to_string(k)] = 0.1;
                 }),
                 ROMFACE_ERROR_INVALID_VALUE, m0 + ".weights", "has 9 bone weights; at most 8");
  expect_refused(edit([](json& a) { a["markers"][0]["weights"] = json::object(); }),
                 ROMFACE_ERROR_INVALID_VALUE, m0 + ".weights", "has no bone weights");
  expect_refused(edit([](json& a) { a["markers"][0]["weights"] = json::array(); }),
                 ROMFACE_ERROR_WRONG_TYPE, m0 + ".weights", "expected an object");
  expect_refused(edit([](json& a) { a["markers"][1]["marker"] = "A"; }),
                 ROMFACE_ERROR_DUPLICATE_NAME, "attachments.markers[1].marker",
                 "marker \"A\" is attached twice (also attachments.markers[0].marker)");
  expect_refused(edit([](json& a) { a["markers"][0]["marker"] = ""; }),
                 ROMFACE_ERROR_INVALID_VALUE, m0 + ".marker", "");
  expect_refused(edit([](json& a) { a["markers"][0].erase("marker"); }),
                 ROMFACE_ERROR_MISSING_FIELD, m0 + ".marker", "\"marker\"");
  expect_refused(edit([](json& a) { a["markers"][0]["position"] = {1, 2}; }),
                 ROMFACE_ERROR_WRONG_TYPE, m0 + ".position", "expected an array of 3 numbers");
  expect_refused(edit([](json& a) { a["markers"][0]["position"] = {1, 2, "3"}; }),
                 ROMFACE_ERROR_WRONG_TYPE, m0 + ".position[2]", "expected a number");
  expect_refused(edit([](json& a) { a["markers"][0].erase("position"); }),
                 ROMFACE_ERROR_MISSING_FIELD, m0 + ".position", "\"position\"");
  expect_refused(edit([](json& a) { a["markers"][0]["distance"] = -0.001; }),
                 ROMFACE_ERROR_INVALID_VALUE, m0 + ".distance", "distance -0.001 is negative");
  expect_refused(edit([](json& a) { a["fit_rms"] = -1; }), ROMFACE_ERROR_INVALID_VALUE,
                 "attachments.fit_rms", "fit_rms -1 is negative");
  expect_refused(edit([](json& a) { a["markers"] = json::array(); }), ROMFACE_ERROR_INVALID_VALUE,
                 "attachments.markers", "");
  expect_refused(edit([](json& a) { a.erase("markers"); }), ROMFACE_ERROR_MISSING_FIELD,
                 "attachments.markers", "\"markers\"");
  expect_refused(edit([](json& a) { a = json::array(); }), ROMFACE_ERROR_WRONG_TYPE,
                 "attachments", "expected an object");
}

TEST_CASE("attachments: the check walk lists every problem at once", "[check][attachments]") {
  json doc = attached_mapping();
  json& markers = doc["attachments"]["markers"];
  markers[0]["weights"]["lip"] = 2;       // weight > 1
  markers[0]["weights"]["head"] = 0;      // and another in the same entry
  markers[0]["distance"] = -1;            // and another field
  markers[1]["position"] = {0, 1};        // the next entry
  markers.push_back({{"marker", "B"}, {"position", {0, 0, 0}}, {"weights", {{"head", 1}}}});
  doc["attachments"]["fit_rms"] = -0.1;
  doc["bones"][0]["limits"]["min"][0] = 1;  // a bone problem: reported too
  const std::string text = doc.dump();
  std::vector<Problem> all;
  romface_check_desc desc{};
  desc.source_name = "face.mapping.json";
  CHECK(romface_mapping_check_memory(text.data(), text.size(), &desc, collect_problem, &all) ==
        ROMFACE_ERROR_MIN_GREATER_THAN_MAX);
  CHECK(summary(all) == std::vector<std::string>{
                            "minimum greater than maximum @ bones[0].limits.min[0]",
                            "invalid value @ attachments.fit_rms",
                            "invalid value @ attachments.markers[0].weights.head",
                            "invalid value @ attachments.markers[0].weights.lip",
                            "invalid value @ attachments.markers[0].distance",
                            "field has the wrong type @ attachments.markers[1].position",
                            "duplicate name @ attachments.markers[2].marker",
                        });
}

TEST_CASE("attachments: rig creation resolves the names, or refuses them with a suggestion",
          "[rig][attachments]") {
  Face face;
  const romface_skeleton_desc sk = face.skeleton.desc();
  romface_error err{};
  SECTION("resolved into the rig") {
    Mapping mapping;
    REQUIRE(load_mapping(attached_mapping(), &mapping.m, &err) == ROMFACE_OK);
    Rig rig;
    REQUIRE(romface_rig_create(face.profile.p, mapping.m, &sk, nullptr, &rig.r, &err) ==
            ROMFACE_OK);
    REQUIRE(rig.r->attachment_count == 2);
    CHECK(rig.r->attachment_fit_rms == Approx(0.0012f));
    const romface::RigAttachment& a = rig.r->attachments[0];
    CHECK(a.marker == 0);
    REQUIRE(a.weight_count == 2);
    CHECK(a.bones[0] == 0);  // head
    CHECK(a.bones[1] == 1);  // lip
    CHECK(a.weights[1] == Approx(0.75f));
    CHECK(a.rest[1] == 0.02f);
    CHECK(a.distance == Approx(0.0005f));
    CHECK(rig.r->attachments[1].marker == 1);
  }
  json doc = attached_mapping();
  doc["attachments"]["markers"][0]["marker"] = "AA";
  doc["attachments"]["markers"][1]["weights"] = {{"hed", 0.5}, {"lips", 0.5}};
  Mapping mapping;
  REQUIRE(load_mapping(doc, &mapping.m, &err) == ROMFACE_OK);
  SECTION("a per-bone mapping: the rig keeps no attachments, the solver refuses solve") {
    Rig rig;
    REQUIRE(romface_rig_create(face.profile.p, mapping.m, &sk, nullptr, &rig.r, &err) ==
            ROMFACE_OK);
    CHECK(rig.r->attachment_count == 0);
    romface_solver_desc desc = romface_default_solver_desc();
    desc.method = ROMFACE_METHOD_SOLVE;
    Solver solver;
    CHECK(romface_solver_create(rig.r, &desc, &solver.s, &err) == ROMFACE_ERROR_INVALID_VALUE);
    CHECK(std::string(err.message).find("attachments") != std::string::npos);
  }
  SECTION("with method solve, the first unknown name stops romface_rig_create") {
    json solved = doc;
    solved["method"] = "solve";
    Mapping solve_mapping;
    REQUIRE(load_mapping(solved, &solve_mapping.m, &err) == ROMFACE_OK);
    Rig rig;
    CHECK(romface_rig_create(face.profile.p, solve_mapping.m, &sk, nullptr, &rig.r, &err) ==
          ROMFACE_ERROR_UNKNOWN_MARKER);
    CHECK(rig.r == nullptr);
    CHECK(std::string(err.path) == "attachments.markers[0].marker");
    CHECK(std::string(err.message).find("marker \"AA\" is not in the profile (did you mean "
                                        "\"A\"?)") != std::string::npos);
  }
  SECTION("the check lists them all") {
    std::vector<Problem> all;
    CHECK(romface_rig_check(face.profile.p, mapping.m, &sk, collect_problem, &all) ==
          ROMFACE_ERROR_UNKNOWN_MARKER);
    CHECK(summary(all) == std::vector<std::string>{
                              "unknown marker @ attachments.markers[0].marker",
                              "unknown bone @ attachments.markers[1].weights.hed",
                              "unknown bone @ attachments.markers[1].weights.lips",
                          });
    REQUIRE(all.size() == 3);
    CHECK(std::string(all[1].message).find("bone \"hed\" (a skin weight of marker \"B\") is not "
                                           "in the skeleton (did you mean \"head\"?)") !=
          std::string::npos);
    CHECK(std::string(all[2].message).find("(did you mean \"lip\"?)") != std::string::npos);
  }
  SECTION("the mapping checker binds them too (profile only: marker names)") {
    const std::string text = doc.dump();
    romface_check_desc desc{};
    desc.profile = face.profile.p;
    std::vector<Problem> all;
    romface_mapping_check_memory(text.data(), text.size(), &desc, collect_problem, &all);
    CHECK(summary(all) ==
          std::vector<std::string>{"unknown marker @ attachments.markers[0].marker"});
    desc.skeleton = &sk;
    all.clear();
    romface_mapping_check_memory(text.data(), text.size(), &desc, collect_problem, &all);
    CHECK(summary(all).size() == 3);
  }
}
