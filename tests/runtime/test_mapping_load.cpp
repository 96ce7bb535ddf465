// The mapping loader: every invalid field fails with its exact code and a message naming the
// culprit; the thesis fixture loads as the thesis wrote it; resolved defaults are stored per bone;
// one allocation per mapping; truncated files never crash. Also the method names.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "../../runtime/src/model.h"  // white-box checks: the mapping has few public queries
#include "romface/romface.h"
#include "test_check.h"
#include "test_rigs.h"

using nlohmann::json;

namespace {

const std::string kThesis =
    std::string(ROMFACE_TEST_DATA_DIR) + "/fixtures/thesis_appendix_b.mapping.json";
const std::string kProfile =
    std::string(ROMFACE_TEST_DATA_DIR) + "/fixtures/facerobot.profile.json";

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A small valid mapping: a rotating jaw, a lip driven by two weighted markers, two brows.
json base_mapping() {
  return json::parse(R"({
    "format": "romface.mapping", "version": 1,
    "name": "test face", "description": "small mapping for the loader tests",
    "bones": [
      {"bone": "jaw", "drive": "rotation", "marker": "Chin",
       "rotation": [{"axis": "x", "driver": "-y", "min_deg": -5, "max_deg": 25}]},
      {"bone": "lip", "markers": ["Lip", {"name": "Chin", "weight": 2}],
       "limits": {"min": [-0.01, -0.02, -0.01], "max": [0.01, 0.005, 0.01]}},
      {"bone": "brow_l", "marker": "BrowL",
       "limits": {"min": [-0.01, -0.01, -0.01], "max": [0.01, 0.01, 0.01]}},
      {"bone": "brow_r", "marker": "BrowR",
       "limits": {"min": [-0.01, -0.01, -0.01], "max": [0.01, 0.01, 0.01]}}
    ]
  })");
}

struct Loaded {
  romface_result code;
  romface_error error;
  romface_mapping* mapping;  // owned; NULL on failure
  ~Loaded() { romface_mapping_destroy(mapping); }
};

void load_text(const std::string& text, Loaded& out) {
  romface_load_desc desc{};
  desc.source_name = "face.mapping.json";
  std::memset(&out.error, 0x5a, sizeof out.error);
  out.mapping = reinterpret_cast<romface_mapping*>(&out);  // must be reset to NULL on failure
  out.code = romface_mapping_load_memory(text.data(), text.size(), &desc, &out.mapping, &out.error);
  // Every mapping a test loads also goes through the checker: the same walk, so its first
  // problem is the loader's (code, path and message), and a mapping that loads has none.
  romface_check_desc check{};
  check.source_name = desc.source_name;
  romface_test::expect_check_agrees(
      out.code, out.error,
      [&](romface_problem_fn fn, void* user) {
        return romface_mapping_check_memory(text.data(), text.size(), &check, fn, user);
      });
}

void expect_failure(const json& doc, romface_result code, const std::string& path,
                    std::initializer_list<std::string> needles) {
  Loaded loaded{};
  load_text(doc.dump(2), loaded);
  const std::string message = loaded.error.message;
  INFO("message: " << message);
  CHECK(loaded.code == code);
  CHECK(loaded.error.code == code);
  CHECK(loaded.mapping == nullptr);
  CHECK(std::string(loaded.error.path) == path);
  const std::string prefix = "face.mapping.json: " + (path.empty() ? "" : path + ": ");
  CHECK(message.rfind(prefix, 0) == 0);
  for (const std::string& needle : needles) CHECK(message.find(needle) != std::string::npos);
}

json with(std::function<void(json&)> edit) {
  json doc = base_mapping();
  edit(doc);
  return doc;
}

const romface::MappingBone& bone_of(const Loaded& loaded, size_t index) {
  REQUIRE(loaded.code == ROMFACE_OK);
  REQUIRE(index < loaded.mapping->bone_count);
  return loaded.mapping->bones[index];
}

// Counts the calls through a user allocator.
using Counter = romface_test::AllocationCounter;

}  // namespace

// ---- method names
// --------------------------------------------------------------------------------

TEST_CASE("mapping: method names round-trip", "[mapping]") {
  const char* names[] = {"default", "rom", "rom_thesis", "displacement", "direct", "solve"};
  for (int i = 0; i < ROMFACE_METHOD_COUNT_; ++i) {
    const romface_method method = static_cast<romface_method>(i);
    CHECK(std::string(romface_method_name(method)) == names[i]);
    CHECK(romface_method_from_name(names[i]) == method);
  }
  CHECK(romface_method_from_name("rom_thesys") == ROMFACE_METHOD_COUNT_);
  CHECK(romface_method_from_name("ROM") == ROMFACE_METHOD_COUNT_);
  CHECK(romface_method_from_name("") == ROMFACE_METHOD_COUNT_);
  CHECK(romface_method_from_name(nullptr) == ROMFACE_METHOD_COUNT_);
  CHECK(std::string(romface_method_name(ROMFACE_METHOD_COUNT_)) == "unknown");
}

// ---- the thesis fixture
// --------------------------------------------------------------------------

TEST_CASE("mapping: the thesis' Appendix B fixture loads as the thesis wrote it", "[mapping]") {
  romface_mapping* mapping = nullptr;
  romface_error error;
  REQUIRE(romface_mapping_load_file(kThesis.c_str(), nullptr, &mapping, &error) == ROMFACE_OK);
  CHECK(error.code == ROMFACE_OK);
  CHECK(error.message[0] == '\0');

  // The thesis' table, row by row.
  std::ifstream table(std::string(ROMFACE_TEST_DATA_DIR) + "/thesis/appendix_b_mapping.txt");
  std::string line;
  std::getline(table, line);  // header
  size_t row = 0;
  while (std::getline(table, line)) {
    if (line.empty()) continue;
    std::istringstream fields(line);
    std::string bone, marker, positional, rotational;
    float lim[6];
    fields >> bone >> marker >> positional >> rotational;
    for (float& v : lim) fields >> v;
    INFO("row " << row << " " << bone);
    REQUIRE(row < romface_mapping_bone_count(mapping));
    CHECK(std::string(romface_mapping_bone_name(mapping, row)) == bone);
    const romface::MappingBone& b = mapping->bones[row];
    REQUIRE(b.marker_count == 1);
    CHECK(std::string(b.markers[0].name) == marker);
    CHECK(b.markers[0].weight == 1.0f);
    CHECK(b.marker_shorthand);
    CHECK(b.method == ROMFACE_METHOD_ROM_THESIS);
    CHECK(b.axes.source[0] == 0);
    CHECK(b.axes.source[1] == 1);
    CHECK(b.axes.source[2] == 2);
    if (bone == "MJaw") {
      CHECK(b.drive == romface::DRIVE_ROTATION);
      REQUIRE(b.rotation_count == 1);
      CHECK(b.rotation[0].axis[0] == 1.0f);
      CHECK(b.rotation[0].driver_axis == 1);
      CHECK(b.rotation[0].driver_sign == -1.0f);
      CHECK(b.rotation[0].min_degrees == 0.0f);
      CHECK(b.rotation[0].max_degrees == 0.0f);
    } else {
      // RInnerEyebrow is "rotational" in the thesis but kept positional, with its limits.
      CHECK(b.drive == romface::DRIVE_POSITION);
      CHECK(b.limit_space == romface::LIMITS_MODEL);
      for (int a = 0; a < 3; ++a) {
        CHECK(b.limit_min[a] == lim[2 * a]);
        CHECK(b.limit_max[a] == lim[2 * a + 1]);
      }
    }
    ++row;
  }
  CHECK(row == 21);
  CHECK(romface_mapping_bone_count(mapping) == 21);
  CHECK(mapping->scale == 0.0f);  // from the profile's units when the rig is made
  CHECK(romface_mapping_bone_name(mapping, 21) == nullptr);
  romface_mapping_destroy(mapping);
}

TEST_CASE("mapping: the thesis fixture's markers are FaceRobot markers of the profile fixture",
          "[mapping]") {
  romface_mapping* mapping = nullptr;
  romface_profile* profile = nullptr;
  REQUIRE(romface_mapping_load_file(kThesis.c_str(), nullptr, &mapping, nullptr) == ROMFACE_OK);
  REQUIRE(romface_profile_load_file(kProfile.c_str(), nullptr, &profile, nullptr) == ROMFACE_OK);
  for (uint32_t j = 0; j < mapping->bone_count; ++j) {
    INFO(mapping->bones[j].bone);
    CHECK(romface_profile_marker_index(profile, mapping->bones[j].markers[0].name) >= 0);
  }
  romface_profile_destroy(profile);
  romface_mapping_destroy(mapping);
}

TEST_CASE("mapping: queries on NULL are safe", "[mapping]") {
  CHECK(romface_mapping_bone_count(nullptr) == 0);
  CHECK(romface_mapping_bone_name(nullptr, 0) == nullptr);
  romface_mapping_destroy(nullptr);
}

// ---- resolved values
// -----------------------------------------------------------------------------

TEST_CASE("mapping: defaults are resolved per bone", "[mapping]") {
  Loaded loaded{};
  load_text(base_mapping().dump(), loaded);
  INFO(loaded.error.message);
  REQUIRE(loaded.code == ROMFACE_OK);
  const romface_mapping& m = *loaded.mapping;
  CHECK(m.default_method == ROMFACE_METHOD_ROM);
  CHECK(m.scale == 0.0f);
  CHECK(m.offset[0] == 0.0f);
  REQUIRE(m.bone_count == 4);
  CHECK(std::string(romface_mapping_bone_name(loaded.mapping, 3)) == "brow_r");
  CHECK(std::string(m.source_name) == "face.mapping.json");

  const romface::MappingBone& jaw = bone_of(loaded, 0);
  CHECK(jaw.drive == romface::DRIVE_ROTATION);
  CHECK(jaw.method == ROMFACE_METHOD_ROM);
  REQUIRE(jaw.rotation_count == 1);
  CHECK(jaw.rotation[0].axis[0] == 1.0f);
  CHECK(jaw.rotation[0].axis[1] == 0.0f);
  CHECK(jaw.rotation[0].driver_axis == 1);
  CHECK(jaw.rotation[0].driver_sign == -1.0f);
  CHECK(jaw.rotation[0].min_degrees == -5.0f);
  CHECK(jaw.rotation[0].max_degrees == 25.0f);
  CHECK(jaw.rotation[0].degrees_per_unit == 0.0f);

  const romface::MappingBone& lip = bone_of(loaded, 1);
  CHECK(lip.drive == romface::DRIVE_POSITION);
  CHECK(lip.rotation_count == 0);
  CHECK_FALSE(lip.marker_shorthand);
  REQUIRE(lip.marker_count == 2);
  CHECK(std::string(lip.markers[0].name) == "Lip");
  CHECK(lip.markers[0].weight == 1.0f);
  CHECK(std::string(lip.markers[1].name) == "Chin");
  CHECK(lip.markers[1].weight == 2.0f);
  CHECK(lip.limit_space == romface::LIMITS_LOCAL);
  CHECK(lip.limit_min[1] == -0.02f);
  CHECK(lip.limit_max[1] == 0.005f);
  for (int a = 0; a < 3; ++a) {
    CHECK(lip.gain[a] == 1.0f);
    CHECK(lip.axes.source[a] == a);
    CHECK(lip.axes.sign[a] == 1.0f);
  }
  CHECK(lip.saturation == romface::SATURATION_HARD);
  CHECK(lip.soft_knee == 0.8f);
}

TEST_CASE("mapping: every option as written", "[mapping]") {
  json doc = base_mapping();
  doc["method"] = "displacement";
  doc["limits_space"] = "model";
  doc["capture_to_model"] = json::parse(R"({"axes": ["x", "-z", "y"], "scale": 0.001,
                                            "offset": [0, 1.6, 0.1]})");
  doc["bones"][0]["drive"] = "both";
  doc["bones"][0]["limits"] = json::parse(R"({"space": "local", "min": [0, -0.01, 0],
                                              "max": [0, 0, 0]})");
  doc["bones"][0]["rotation"].push_back(json::parse(
      R"({"axis": [0, 3, 4], "driver": "+x", "min_deg": -10, "max_deg": 0, "degrees_per_unit": 1.5})"));
  doc["bones"][1]["method"] = "direct";
  doc["bones"][1]["gain"] = {1.5, 0, 2};
  doc["bones"][1]["saturation"] = {{"type", "soft"}, {"knee", 0.5}};
  doc["bones"][1]["axes"] = {"-y", "x", "z"};
  doc["bones"][2]["gain"] = 0.5;
  doc["bones"][2]["saturation"] = "soft";
  Loaded loaded{};
  load_text(doc.dump(), loaded);
  INFO(loaded.error.message);
  REQUIRE(loaded.code == ROMFACE_OK);
  const romface_mapping& m = *loaded.mapping;
  CHECK(m.default_method == ROMFACE_METHOD_DISPLACEMENT);
  CHECK(m.axes.source[0] == 0);
  CHECK(m.axes.source[1] == 2);
  CHECK(m.axes.source[2] == 1);
  CHECK(m.axes.sign[0] == 1.0f);
  CHECK(m.axes.sign[1] == -1.0f);
  CHECK(m.axes.sign[2] == 1.0f);
  CHECK(m.scale == 0.001f);
  CHECK(m.offset[1] == 1.6f);
  CHECK(m.offset[2] == 0.1f);

  const romface::MappingBone& jaw = bone_of(loaded, 0);
  CHECK(jaw.drive == (romface::DRIVE_POSITION | romface::DRIVE_ROTATION));
  CHECK(jaw.method == ROMFACE_METHOD_DISPLACEMENT);
  CHECK(jaw.limit_space == romface::LIMITS_LOCAL);  // the bone's own space wins
  REQUIRE(jaw.rotation_count == 2);
  CHECK(jaw.rotation[1].axis[0] == 0.0f);
  CHECK(jaw.rotation[1].axis[1] == Approx(0.6));
  CHECK(jaw.rotation[1].axis[2] == Approx(0.8));
  CHECK(jaw.rotation[1].driver_axis == 0);
  CHECK(jaw.rotation[1].driver_sign == 1.0f);
  CHECK(jaw.rotation[1].degrees_per_unit == 1.5f);
  CHECK(jaw.axes.source[1] == 2);  // the mapping's axes

  const romface::MappingBone& lip = bone_of(loaded, 1);
  CHECK(lip.method == ROMFACE_METHOD_DIRECT);
  CHECK(lip.limit_space == romface::LIMITS_MODEL);  // the mapping's default
  CHECK(lip.gain[0] == 1.5f);
  CHECK(lip.gain[1] == 0.0f);
  CHECK(lip.gain[2] == 2.0f);
  CHECK(lip.saturation == romface::SATURATION_SOFT);
  CHECK(lip.soft_knee == 0.5f);
  CHECK(lip.axes.source[0] == 1);
  CHECK(lip.axes.sign[0] == -1.0f);
  CHECK(lip.axes.source[1] == 0);

  const romface::MappingBone& brow = bone_of(loaded, 2);
  for (int a = 0; a < 3; ++a) CHECK(brow.gain[a] == 0.5f);
  CHECK(brow.saturation == romface::SATURATION_SOFT);
  CHECK(brow.soft_knee == 0.8f);
}

TEST_CASE("mapping: a bone's own solve prior", "[mapping]") {
  json doc = base_mapping();
  doc["bones"][1]["prior"] = 0.02;
  doc["bones"][2]["prior"] = 0;
  Loaded loaded{};
  load_text(doc.dump(), loaded);
  INFO(loaded.error.message);
  REQUIRE(loaded.code == ROMFACE_OK);
  CHECK(bone_of(loaded, 0).solve_prior < 0.0f);  // none: the mapping's solve.prior
  CHECK(bone_of(loaded, 1).solve_prior == 0.02f);
  CHECK(bone_of(loaded, 2).solve_prior == 0.0f);
  expect_failure(with([](json& d) { d["bones"][1]["prior"] = -0.5; }), ROMFACE_ERROR_INVALID_VALUE,
                 "bones[1].prior", {"prior -0.5 is negative"});
  expect_failure(with([](json& d) { d["bones"][1]["prior"] = "strong"; }),
                 ROMFACE_ERROR_WRONG_TYPE, "bones[1].prior", {"found a string"});
  expect_failure(with([](json& d) { d["bones"][1]["prior"] = 1e40; }), ROMFACE_ERROR_NOT_FINITE,
                 "bones[1].prior", {"1e+40"});
}

TEST_CASE("mapping: an empty bone list is a valid mapping", "[mapping]") {
  Loaded loaded{};
  load_text(R"({"format": "romface.mapping", "version": 1, "bones": []})", loaded);
  REQUIRE(loaded.code == ROMFACE_OK);
  CHECK(romface_mapping_bone_count(loaded.mapping) == 0);
  CHECK(romface_mapping_bone_name(loaded.mapping, 0) == nullptr);
}

// ---- syntax and header
// ---------------------------------------------------------------------------

TEST_CASE("mapping: JSON syntax errors give line and column", "[mapping]") {
  Loaded loaded{};
  load_text("{\n  \"format\": \"romface.mapping\",\n  \"version\": 1,\n  \"bones\": [,]\n}",
            loaded);
  INFO(loaded.error.message);
  CHECK(loaded.code == ROMFACE_ERROR_JSON_SYNTAX);
  CHECK(loaded.mapping == nullptr);
  CHECK(loaded.error.line == 4);
  CHECK(loaded.error.column == 13);
  CHECK(std::string(loaded.error.message).rfind("face.mapping.json:4:13: ", 0) == 0);
}

TEST_CASE("mapping: header", "[mapping]") {
  SECTION("a profile passed to the mapping loader") {
    romface_mapping* mapping = nullptr;
    romface_error error;
    CHECK(romface_mapping_load_file(kProfile.c_str(), nullptr, &mapping, &error) ==
          ROMFACE_ERROR_WRONG_FORMAT);
    CHECK(mapping == nullptr);
    CHECK(std::string(error.path) == "format");
    CHECK(std::string(error.message) ==
          kProfile + ": format: format is \"romface.profile\", expected \"romface.mapping\"");
  }
  SECTION("format missing") {
    expect_failure(with([](json& d) { d.erase("format"); }), ROMFACE_ERROR_MISSING_FIELD, "format",
                   {"\"format\""});
  }
  SECTION("version 0") {
    expect_failure(with([](json& d) { d["version"] = 0; }), ROMFACE_ERROR_UNSUPPORTED_VERSION,
                   "version", {"version 0"});
  }
  SECTION("version 1.5") {
    expect_failure(with([](json& d) { d["version"] = 1.5; }), ROMFACE_ERROR_UNSUPPORTED_VERSION,
                   "version", {"version 1.5"});
  }
}

// ---- top level
// -----------------------------------------------------------------------------------

TEST_CASE("mapping: top-level fields", "[mapping]") {
  SECTION("unknown key, with a suggestion") {
    expect_failure(with([](json& d) { d["bone"] = json::array(); }), ROMFACE_ERROR_INVALID_VALUE,
                   "bone", {"unknown key \"bone\"", "did you mean \"bones\"?"});
  }
  SECTION("comments and extras are allowed everywhere") {
    json doc = with([](json& d) {
      d["_comment"] = "x";
      d["extras"] = {{"editor", "v2"}};
      d["bones"][0]["_comment"] = "jaw";
      d["bones"][0]["rotation"][0]["extras"] = json::object();
      d["bones"][1]["limits"]["_note"] = 1;
      d["bones"][1]["markers"][1]["_why"] = true;
      d["capture_to_model"] = {{"_c", 0}};
    });
    Loaded loaded{};
    load_text(doc.dump(), loaded);
    INFO(loaded.error.message);
    CHECK(loaded.code == ROMFACE_OK);
  }
  SECTION("name not a string") {
    expect_failure(with([](json& d) { d["name"] = 5; }), ROMFACE_ERROR_WRONG_TYPE, "name",
                   {"expected a string, found a number"});
  }
  SECTION("description not a string") {
    expect_failure(with([](json& d) { d["description"] = json::array(); }),
                   ROMFACE_ERROR_WRONG_TYPE, "description", {"found an array of 0 elements"});
  }
  SECTION("method unknown, with a suggestion (the exact message)") {
    Loaded loaded{};
    load_text(with([](json& d) { d["method"] = "rom_thesys"; }).dump(), loaded);
    CHECK(loaded.code == ROMFACE_ERROR_INVALID_VALUE);
    CHECK(std::string(loaded.error.message) ==
          "face.mapping.json: method: method \"rom_thesys\" is not one of rom, rom_thesis, "
          "displacement, direct, solve (did you mean \"rom_thesis\"?)");
  }
  SECTION("method \"default\" is not a file value") {
    expect_failure(with([](json& d) { d["method"] = "default"; }), ROMFACE_ERROR_INVALID_VALUE,
                   "method", {"\"default\""});
  }
  SECTION("limits_space unknown") {
    expect_failure(with([](json& d) { d["limits_space"] = "modl"; }), ROMFACE_ERROR_INVALID_VALUE,
                   "limits_space",
                   {"\"modl\" is not one of local, model", "did you mean \"model\"?"});
  }
  SECTION("bones missing") {
    expect_failure(with([](json& d) { d.erase("bones"); }), ROMFACE_ERROR_MISSING_FIELD, "bones",
                   {"\"bones\""});
  }
  SECTION("bones not an array") {
    expect_failure(with([](json& d) { d["bones"] = json::object(); }), ROMFACE_ERROR_WRONG_TYPE,
                   "bones", {"expected an array, found an object"});
  }
  SECTION("a bone entry not an object") {
    expect_failure(with([](json& d) { d["bones"][2] = "brow_l"; }), ROMFACE_ERROR_WRONG_TYPE,
                   "bones[2]", {"expected an object, found a string"});
  }
}

TEST_CASE("mapping: capture_to_model", "[mapping]") {
  SECTION("not an object") {
    expect_failure(with([](json& d) { d["capture_to_model"] = 0.001; }), ROMFACE_ERROR_WRONG_TYPE,
                   "capture_to_model", {"expected an object"});
  }
  SECTION("unknown key") {
    expect_failure(with([](json& d) { d["capture_to_model"]["scal"] = 0.001; }),
                   ROMFACE_ERROR_INVALID_VALUE, "capture_to_model.scal",
                   {"did you mean \"scale\"?"});
  }
  SECTION("axes: a capture axis used twice") {
    expect_failure(with([](json& d) {
                     d["capture_to_model"]["axes"] = {"x", "-x", "z"};
                   }),
                   ROMFACE_ERROR_INVALID_VALUE, "capture_to_model.axes[1]",
                   {"capture axis x", "capture_to_model.axes[0]"});
  }
  SECTION("axes: an unknown axis") {
    expect_failure(with([](json& d) {
                     d["capture_to_model"]["axes"] = {"x", "w", "z"};
                   }),
                   ROMFACE_ERROR_INVALID_VALUE, "capture_to_model.axes[1]",
                   {"axis \"w\" is not one of x, y, z"});
  }
  SECTION("axes: two entries") {
    expect_failure(with([](json& d) {
                     d["capture_to_model"]["axes"] = {"x", "y"};
                   }),
                   ROMFACE_ERROR_WRONG_TYPE, "capture_to_model.axes",
                   {"expected an array of 3 axis names", "an array of 2 elements"});
  }
  SECTION("scale zero") {
    expect_failure(with([](json& d) { d["capture_to_model"]["scale"] = 0; }),
                   ROMFACE_ERROR_INVALID_VALUE, "capture_to_model.scale",
                   {"scale 0 must be greater than 0"});
  }
  SECTION("scale negative") {
    expect_failure(with([](json& d) { d["capture_to_model"]["scale"] = -0.001; }),
                   ROMFACE_ERROR_INVALID_VALUE, "capture_to_model.scale", {"-0.001"});
  }
  SECTION("scale a string") {
    expect_failure(with([](json& d) { d["capture_to_model"]["scale"] = "mm"; }),
                   ROMFACE_ERROR_WRONG_TYPE, "capture_to_model.scale", {"found a string"});
  }
  SECTION("offset malformed") {
    expect_failure(with([](json& d) {
                     d["capture_to_model"]["offset"] = {0, 1};
                   }),
                   ROMFACE_ERROR_WRONG_TYPE, "capture_to_model.offset",
                   {"expected an array of 3 numbers"});
  }
  SECTION("offset overflowing a float") {
    expect_failure(with([](json& d) {
                     d["capture_to_model"]["offset"] = {0, 1e300, 0};
                   }),
                   ROMFACE_ERROR_NOT_FINITE, "capture_to_model.offset[1]", {"1e+300"});
  }
}

// ---- bones
// ---------------------------------------------------------------------------------------

TEST_CASE("mapping: bone names", "[mapping]") {
  SECTION("bone missing") {
    expect_failure(with([](json& d) { d["bones"][1].erase("bone"); }), ROMFACE_ERROR_MISSING_FIELD,
                   "bones[1].bone", {"\"bone\""});
  }
  SECTION("bone empty") {
    expect_failure(with([](json& d) { d["bones"][1]["bone"] = ""; }), ROMFACE_ERROR_INVALID_VALUE,
                   "bones[1].bone", {"empty"});
  }
  SECTION("bone not a string") {
    expect_failure(with([](json& d) { d["bones"][1]["bone"] = 3; }), ROMFACE_ERROR_WRONG_TYPE,
                   "bones[1].bone", {"expected a string"});
  }
  SECTION("a bone driven twice") {
    expect_failure(with([](json& d) { d["bones"][3]["bone"] = "lip"; }),
                   ROMFACE_ERROR_BONE_DRIVEN_TWICE, "bones[3].bone",
                   {"bone \"lip\" is already driven by bones[1]"});
  }
  SECTION("unknown key in a bone, with a suggestion") {
    expect_failure(with([](json& d) { d["bones"][2]["limit"] = json::object(); }),
                   ROMFACE_ERROR_INVALID_VALUE, "bones[2].limit",
                   {"unknown key \"limit\"", "did you mean \"limits\"?"});
  }
  SECTION("drive unknown") {
    expect_failure(
        with([](json& d) { d["bones"][2]["drive"] = "positon"; }), ROMFACE_ERROR_INVALID_VALUE,
        "bones[2].drive",
        {"\"positon\" is not one of position, rotation, both", "did you mean \"position\"?"});
  }
  SECTION("method override unknown") {
    expect_failure(with([](json& d) { d["bones"][2]["method"] = "direkt"; }),
                   ROMFACE_ERROR_INVALID_VALUE, "bones[2].method", {"did you mean \"direct\"?"});
  }
}

TEST_CASE("mapping: bone markers", "[mapping]") {
  SECTION("both marker and markers") {
    expect_failure(with([](json& d) { d["bones"][1]["marker"] = "Lip"; }),
                   ROMFACE_ERROR_INVALID_VALUE, "bones[1].markers",
                   {"\"lip\"", "both \"marker\" and \"markers\""});
  }
  SECTION("neither marker nor markers") {
    expect_failure(with([](json& d) { d["bones"][2].erase("marker"); }),
                   ROMFACE_ERROR_MISSING_FIELD, "bones[2].marker",
                   {"\"brow_l\" needs \"marker\" or \"markers\""});
  }
  SECTION("marker empty") {
    expect_failure(with([](json& d) { d["bones"][2]["marker"] = ""; }), ROMFACE_ERROR_INVALID_VALUE,
                   "bones[2].marker", {"empty"});
  }
  SECTION("marker not a string") {
    expect_failure(with([](json& d) { d["bones"][2]["marker"] = {"BrowL"}; }),
                   ROMFACE_ERROR_WRONG_TYPE, "bones[2].marker", {"expected a string"});
  }
  SECTION("markers empty") {
    expect_failure(with([](json& d) { d["bones"][1]["markers"] = json::array(); }),
                   ROMFACE_ERROR_INVALID_VALUE, "bones[1].markers", {"at least 1"});
  }
  SECTION("markers not an array") {
    expect_failure(with([](json& d) { d["bones"][1]["markers"] = "Lip"; }),
                   ROMFACE_ERROR_WRONG_TYPE, "bones[1].markers", {"expected an array"});
  }
  SECTION("a marker entry of the wrong type") {
    expect_failure(with([](json& d) { d["bones"][1]["markers"][0] = 3; }), ROMFACE_ERROR_WRONG_TYPE,
                   "bones[1].markers[0]", {"expected a marker name or", "found a number"});
  }
  SECTION("a weighted marker without a name") {
    expect_failure(with([](json& d) { d["bones"][1]["markers"][1].erase("name"); }),
                   ROMFACE_ERROR_MISSING_FIELD, "bones[1].markers[1].name", {"\"name\""});
  }
  SECTION("a weighted marker with an unknown key") {
    expect_failure(with([](json& d) { d["bones"][1]["markers"][1]["wieght"] = 1; }),
                   ROMFACE_ERROR_INVALID_VALUE, "bones[1].markers[1].wieght",
                   {"did you mean \"weight\"?"});
  }
  SECTION("weight zero") {
    expect_failure(with([](json& d) { d["bones"][1]["markers"][1]["weight"] = 0; }),
                   ROMFACE_ERROR_INVALID_VALUE, "bones[1].markers[1].weight",
                   {"weight 0 of marker \"Chin\" must be greater than 0"});
  }
  SECTION("weight negative") {
    expect_failure(with([](json& d) { d["bones"][1]["markers"][1]["weight"] = -2; }),
                   ROMFACE_ERROR_INVALID_VALUE, "bones[1].markers[1].weight", {"-2"});
  }
  SECTION("weight a string") {
    expect_failure(with([](json& d) { d["bones"][1]["markers"][1]["weight"] = "2"; }),
                   ROMFACE_ERROR_WRONG_TYPE, "bones[1].markers[1].weight", {"found a string"});
  }
  SECTION("weight infinite") {
    json doc = with([](json& d) { d["bones"][1]["markers"][1]["weight"] = 123456.5; });
    std::string text = doc.dump();
    text.replace(text.find("123456.5"), 8, "1e999");
    Loaded loaded{};
    load_text(text, loaded);
    CHECK(loaded.code == ROMFACE_ERROR_NOT_FINITE);
    CHECK(std::string(loaded.error.path) == "bones[1].markers[1].weight");
    CHECK(loaded.error.line == 1);
  }
  SECTION("a marker twice in one bone (plain names)") {
    expect_failure(with([](json& d) {
                     d["bones"][1]["markers"] = {"Lip", "Chin", "Lip"};
                   }),
                   ROMFACE_ERROR_DUPLICATE_NAME, "bones[1].markers[2]",
                   {"marker \"Lip\" is listed twice for bone \"lip\"", "bones[1].markers[0]"});
  }
  SECTION("a marker twice in one bone (weighted)") {
    expect_failure(with([](json& d) { d["bones"][1]["markers"][0] = "Chin"; }),
                   ROMFACE_ERROR_DUPLICATE_NAME, "bones[1].markers[1].name",
                   {"\"Chin\"", "bones[1].markers[0]"});
  }
  SECTION("one marker may drive several bones") {
    json doc = with([](json& d) { d["bones"][3]["marker"] = "BrowL"; });
    Loaded loaded{};
    load_text(doc.dump(), loaded);
    CHECK(loaded.code == ROMFACE_OK);
  }
}

TEST_CASE("mapping: limits", "[mapping]") {
  SECTION("missing for a position bone") {
    expect_failure(with([](json& d) { d["bones"][2].erase("limits"); }),
                   ROMFACE_ERROR_MISSING_FIELD, "bones[2].limits",
                   {"\"brow_l\"", "needs \"limits\""});
  }
  SECTION("missing for a \"both\" bone") {
    expect_failure(with([](json& d) { d["bones"][0]["drive"] = "both"; }),
                   ROMFACE_ERROR_MISSING_FIELD, "bones[0].limits", {"\"jaw\""});
  }
  SECTION("given for a rotation-only bone") {
    expect_failure(with([](json& d) { d["bones"][0]["limits"] = d["bones"][2]["limits"]; }),
                   ROMFACE_ERROR_INVALID_VALUE, "bones[0].limits", {"\"jaw\"", "\"both\""});
  }
  SECTION("not an object") {
    expect_failure(with([](json& d) {
                     d["bones"][2]["limits"] = {0, 1};
                   }),
                   ROMFACE_ERROR_WRONG_TYPE, "bones[2].limits", {"expected an object"});
  }
  SECTION("min missing") {
    expect_failure(with([](json& d) { d["bones"][2]["limits"].erase("min"); }),
                   ROMFACE_ERROR_MISSING_FIELD, "bones[2].limits.min", {"\"min\""});
  }
  SECTION("max missing") {
    expect_failure(with([](json& d) { d["bones"][2]["limits"].erase("max"); }),
                   ROMFACE_ERROR_MISSING_FIELD, "bones[2].limits.max", {"\"max\""});
  }
  SECTION("min a string") {
    expect_failure(with([](json& d) { d["bones"][2]["limits"]["min"] = "-1"; }),
                   ROMFACE_ERROR_WRONG_TYPE, "bones[2].limits.min",
                   {"expected an array of 3 numbers, found a string"});
  }
  SECTION("a max coordinate not a number") {
    expect_failure(with([](json& d) { d["bones"][2]["limits"]["max"][2] = true; }),
                   ROMFACE_ERROR_WRONG_TYPE, "bones[2].limits.max[2]",
                   {"expected a number, found true"});
  }
  SECTION("min greater than max") {
    expect_failure(with([](json& d) {
                     d["bones"][3]["limits"]["min"][1] = 0.03;
                     d["bones"][3]["limits"]["max"][1] = 0.02;
                   }),
                   ROMFACE_ERROR_MIN_GREATER_THAN_MAX, "bones[3].limits.min[1]",
                   {"\"brow_r\"", "0.03", "0.02"});
  }
  SECTION("min greater than max in model space too") {
    expect_failure(with([](json& d) {
                     d["bones"][3]["limits"] = json::parse(
                         R"({"space": "model", "min": [0.1, 1.7, 0.1], "max": [0.1, 1.6, 0.2]})");
                   }),
                   ROMFACE_ERROR_MIN_GREATER_THAN_MAX, "bones[3].limits.min[1]", {"1.7", "1.6"});
  }
  SECTION("local limits that exclude the rest") {
    expect_failure(with([](json& d) { d["bones"][2]["limits"]["min"][0] = 0.002; }),
                   ROMFACE_ERROR_REST_OUTSIDE_LIMITS, "bones[2].limits.min[0]",
                   {"\"brow_l\"", "0.002", "rest"});
  }
  SECTION("local limits below the rest") {
    expect_failure(with([](json& d) {
                     d["bones"][2]["limits"]["min"][2] = -0.05;
                     d["bones"][2]["limits"]["max"][2] = -0.01;
                   }),
                   ROMFACE_ERROR_REST_OUTSIDE_LIMITS, "bones[2].limits.max[2]", {"-0.01"});
  }
  SECTION("model limits away from 0 are fine") {
    json doc = with([](json& d) {
      d["bones"][2]["limits"] =
          json::parse(R"({"space": "model", "min": [0.02, 1.6, 0.1], "max": [0.03, 1.7, 0.1]})");
    });
    Loaded loaded{};
    load_text(doc.dump(), loaded);
    CHECK(loaded.code == ROMFACE_OK);
  }
  SECTION("space unknown") {
    expect_failure(with([](json& d) { d["bones"][2]["limits"]["space"] = "parent"; }),
                   ROMFACE_ERROR_INVALID_VALUE, "bones[2].limits.space",
                   {"\"parent\" is not one of local, model"});
  }
  SECTION("unknown key") {
    expect_failure(with([](json& d) {
                     d["bones"][2]["limits"]["mn"] = {0, 0, 0};
                   }),
                   ROMFACE_ERROR_INVALID_VALUE, "bones[2].limits.mn", {"unknown key \"mn\""});
  }
}

TEST_CASE("mapping: gain, saturation, axes", "[mapping]") {
  SECTION("gain negative") {
    expect_failure(with([](json& d) { d["bones"][2]["gain"] = -1; }), ROMFACE_ERROR_INVALID_VALUE,
                   "bones[2].gain", {"gain -1 is negative"});
  }
  SECTION("a per-axis gain negative") {
    expect_failure(with([](json& d) {
                     d["bones"][2]["gain"] = {1, -2, 1};
                   }),
                   ROMFACE_ERROR_INVALID_VALUE, "bones[2].gain[1]", {"gain -2"});
  }
  SECTION("gain a string") {
    expect_failure(with([](json& d) { d["bones"][2]["gain"] = "big"; }), ROMFACE_ERROR_WRONG_TYPE,
                   "bones[2].gain", {"expected a number or an array of 3 numbers, found a string"});
  }
  SECTION("gain with 2 axes") {
    expect_failure(with([](json& d) {
                     d["bones"][2]["gain"] = {1, 2};
                   }),
                   ROMFACE_ERROR_WRONG_TYPE, "bones[2].gain", {"an array of 2 elements"});
  }
  SECTION("gain overflowing a float") {
    expect_failure(with([](json& d) { d["bones"][2]["gain"] = 1e40; }), ROMFACE_ERROR_NOT_FINITE,
                   "bones[2].gain", {"1e+40"});
  }
  SECTION("saturation unknown") {
    expect_failure(with([](json& d) { d["bones"][2]["saturation"] = "sofft"; }),
                   ROMFACE_ERROR_INVALID_VALUE, "bones[2].saturation",
                   {"\"sofft\" is not one of hard, soft", "did you mean \"soft\"?"});
  }
  SECTION("saturation of the wrong type") {
    expect_failure(with([](json& d) { d["bones"][2]["saturation"] = 0.8; }),
                   ROMFACE_ERROR_WRONG_TYPE, "bones[2].saturation", {"found a number"});
  }
  SECTION("saturation object without a type") {
    expect_failure(with([](json& d) {
                     d["bones"][2]["saturation"] = {{"knee", 0.5}};
                   }),
                   ROMFACE_ERROR_MISSING_FIELD, "bones[2].saturation.type", {"\"type\""});
  }
  SECTION("knee 1") {
    expect_failure(with([](json& d) {
                     d["bones"][2]["saturation"] = {{"type", "soft"}, {"knee", 1.0}};
                   }),
                   ROMFACE_ERROR_INVALID_VALUE, "bones[2].saturation.knee",
                   {"knee 1 must lie strictly between 0 and 1"});
  }
  SECTION("knee 0") {
    expect_failure(with([](json& d) {
                     d["bones"][2]["saturation"] = {{"type", "soft"}, {"knee", 0}};
                   }),
                   ROMFACE_ERROR_INVALID_VALUE, "bones[2].saturation.knee", {"knee 0"});
  }
  SECTION("saturation unknown key") {
    expect_failure(with([](json& d) {
                     d["bones"][2]["saturation"] = {{"type", "soft"}, {"kne", 0.5}};
                   }),
                   ROMFACE_ERROR_INVALID_VALUE, "bones[2].saturation.kne",
                   {"did you mean \"knee\"?"});
  }
  SECTION("per-bone axes: an axis twice") {
    expect_failure(with([](json& d) {
                     d["bones"][2]["axes"] = {"x", "x", "z"};
                   }),
                   ROMFACE_ERROR_INVALID_VALUE, "bones[2].axes[1]",
                   {"capture axis x is already used by bones[2].axes[0]"});
  }
  SECTION("per-bone axes: not an array") {
    expect_failure(with([](json& d) { d["bones"][2]["axes"] = "xyz"; }), ROMFACE_ERROR_WRONG_TYPE,
                   "bones[2].axes", {"found a string"});
  }
  SECTION("per-bone axes: an entry not a string") {
    expect_failure(with([](json& d) {
                     d["bones"][2]["axes"] = {"x", 1, "z"};
                   }),
                   ROMFACE_ERROR_WRONG_TYPE, "bones[2].axes[1]", {"expected a string"});
  }
}

TEST_CASE("mapping: rotation channels", "[mapping]") {
  SECTION("missing for a rotation bone") {
    expect_failure(with([](json& d) { d["bones"][0].erase("rotation"); }),
                   ROMFACE_ERROR_MISSING_FIELD, "bones[0].rotation",
                   {"\"jaw\"", "needs \"rotation\""});
  }
  SECTION("missing for a \"both\" bone") {
    expect_failure(with([](json& d) { d["bones"][2]["drive"] = "both"; }),
                   ROMFACE_ERROR_MISSING_FIELD, "bones[2].rotation", {"\"brow_l\""});
  }
  SECTION("given for a position bone") {
    expect_failure(with([](json& d) { d["bones"][2]["rotation"] = d["bones"][0]["rotation"]; }),
                   ROMFACE_ERROR_INVALID_VALUE, "bones[2].rotation", {"\"brow_l\"", "\"both\""});
  }
  SECTION("empty") {
    expect_failure(with([](json& d) { d["bones"][0]["rotation"] = json::array(); }),
                   ROMFACE_ERROR_INVALID_VALUE, "bones[0].rotation", {"at least 1"});
  }
  SECTION("four channels") {
    expect_failure(with([](json& d) {
                     json c = d["bones"][0]["rotation"][0];
                     d["bones"][0]["rotation"] = {c, c, c, c};
                   }),
                   ROMFACE_ERROR_INVALID_VALUE, "bones[0].rotation", {"4 channels", "at most 3"});
  }
  SECTION("a channel not an object") {
    expect_failure(with([](json& d) { d["bones"][0]["rotation"][0] = "x"; }),
                   ROMFACE_ERROR_WRONG_TYPE, "bones[0].rotation[0]", {"expected an object"});
  }
  SECTION("unknown key") {
    expect_failure(with([](json& d) { d["bones"][0]["rotation"][0]["max"] = 25; }),
                   ROMFACE_ERROR_INVALID_VALUE, "bones[0].rotation[0].max",
                   {"unknown key \"max\""});
  }
  SECTION("axis missing") {
    expect_failure(with([](json& d) { d["bones"][0]["rotation"][0].erase("axis"); }),
                   ROMFACE_ERROR_MISSING_FIELD, "bones[0].rotation[0].axis", {"\"axis\""});
  }
  SECTION("axis unknown name") {
    expect_failure(with([](json& d) { d["bones"][0]["rotation"][0]["axis"] = "pitch"; }),
                   ROMFACE_ERROR_INVALID_VALUE, "bones[0].rotation[0].axis",
                   {"axis \"pitch\" is not one of"});
  }
  SECTION("axis zero") {
    expect_failure(with([](json& d) {
                     d["bones"][0]["rotation"][0]["axis"] = {0, 0, 0};
                   }),
                   ROMFACE_ERROR_INVALID_VALUE, "bones[0].rotation[0].axis", {"zero length"});
  }
  SECTION("axis a number") {
    expect_failure(with([](json& d) { d["bones"][0]["rotation"][0]["axis"] = 1; }),
                   ROMFACE_ERROR_WRONG_TYPE, "bones[0].rotation[0].axis",
                   {"an axis name", "found a number"});
  }
  SECTION("axis with a string coordinate") {
    expect_failure(with([](json& d) {
                     d["bones"][0]["rotation"][0]["axis"] = {1, "0", 0};
                   }),
                   ROMFACE_ERROR_WRONG_TYPE, "bones[0].rotation[0].axis[1]", {"expected a number"});
  }
  SECTION("driver missing") {
    expect_failure(with([](json& d) { d["bones"][0]["rotation"][0].erase("driver"); }),
                   ROMFACE_ERROR_MISSING_FIELD, "bones[0].rotation[0].driver", {"\"driver\""});
  }
  SECTION("driver unknown") {
    expect_failure(with([](json& d) { d["bones"][0]["rotation"][0]["driver"] = "-q"; }),
                   ROMFACE_ERROR_INVALID_VALUE, "bones[0].rotation[0].driver",
                   {"driver \"-q\" is not one of"});
  }
  SECTION("min_deg missing") {
    expect_failure(with([](json& d) { d["bones"][0]["rotation"][0].erase("min_deg"); }),
                   ROMFACE_ERROR_MISSING_FIELD, "bones[0].rotation[0].min_deg", {"\"min_deg\""});
  }
  SECTION("max_deg missing") {
    expect_failure(with([](json& d) { d["bones"][0]["rotation"][0].erase("max_deg"); }),
                   ROMFACE_ERROR_MISSING_FIELD, "bones[0].rotation[0].max_deg", {"\"max_deg\""});
  }
  SECTION("min_deg greater than max_deg") {
    expect_failure(with([](json& d) {
                     d["bones"][0]["rotation"][0]["min_deg"] = 10;
                     d["bones"][0]["rotation"][0]["max_deg"] = 5;
                   }),
                   ROMFACE_ERROR_MIN_GREATER_THAN_MAX, "bones[0].rotation[0].min_deg",
                   {"\"jaw\"", "min_deg 10 is greater than max_deg 5"});
  }
  SECTION("an angle range above the rest angle") {
    expect_failure(with([](json& d) { d["bones"][0]["rotation"][0]["min_deg"] = 5; }),
                   ROMFACE_ERROR_REST_OUTSIDE_LIMITS, "bones[0].rotation[0].min_deg",
                   {"\"jaw\"", "[5, 25]"});
  }
  SECTION("an angle range below the rest angle") {
    expect_failure(with([](json& d) {
                     d["bones"][0]["rotation"][0]["min_deg"] = -20;
                     d["bones"][0]["rotation"][0]["max_deg"] = -5;
                   }),
                   ROMFACE_ERROR_REST_OUTSIDE_LIMITS, "bones[0].rotation[0].max_deg",
                   {"[-20, -5]"});
  }
  SECTION("max_deg beyond 180") {
    expect_failure(with([](json& d) { d["bones"][0]["rotation"][0]["max_deg"] = 200; }),
                   ROMFACE_ERROR_INVALID_VALUE, "bones[0].rotation[0].max_deg",
                   {"max_deg 200 is beyond +-180"});
  }
  SECTION("min_deg beyond -180") {
    expect_failure(with([](json& d) { d["bones"][0]["rotation"][0]["min_deg"] = -180.5; }),
                   ROMFACE_ERROR_INVALID_VALUE, "bones[0].rotation[0].min_deg", {"-180.5"});
  }
  SECTION("min_deg a string") {
    expect_failure(with([](json& d) { d["bones"][0]["rotation"][0]["min_deg"] = "-5"; }),
                   ROMFACE_ERROR_WRONG_TYPE, "bones[0].rotation[0].min_deg", {"found a string"});
  }
  SECTION("degrees_per_unit negative") {
    expect_failure(with([](json& d) { d["bones"][0]["rotation"][0]["degrees_per_unit"] = -1; }),
                   ROMFACE_ERROR_INVALID_VALUE, "bones[0].rotation[0].degrees_per_unit",
                   {"degrees_per_unit -1 is negative"});
  }
  SECTION("+-180 and a zero range are fine") {
    json doc = with([](json& d) {
      d["bones"][0]["rotation"][0]["min_deg"] = -180;
      d["bones"][0]["rotation"][0]["max_deg"] = 180;
      d["bones"][0]["rotation"].push_back(
          json::parse(R"({"axis": "-z", "driver": "x", "min_deg": 0, "max_deg": 0})"));
    });
    Loaded loaded{};
    load_text(doc.dump(), loaded);
    INFO(loaded.error.message);
    REQUIRE(loaded.code == ROMFACE_OK);
    CHECK(loaded.mapping->bones[0].rotation[1].axis[2] == -1.0f);
  }
}

// ---- arguments, files, memory
// --------------------------------------------------------------------

TEST_CASE("mapping: invalid arguments", "[mapping]") {
  const std::string text = base_mapping().dump();
  romface_error error;
  romface_mapping* mapping = reinterpret_cast<romface_mapping*>(&error);
  CHECK(romface_mapping_load_memory(nullptr, 3, nullptr, &mapping, &error) ==
        ROMFACE_ERROR_INVALID_ARGUMENT);
  CHECK(mapping == nullptr);
  CHECK(error.code == ROMFACE_ERROR_INVALID_ARGUMENT);
  CHECK(romface_mapping_load_memory(text.data(), text.size(), nullptr, nullptr, nullptr) ==
        ROMFACE_ERROR_INVALID_ARGUMENT);
  mapping = reinterpret_cast<romface_mapping*>(&error);
  CHECK(romface_mapping_load_file(nullptr, nullptr, &mapping, &error) ==
        ROMFACE_ERROR_INVALID_ARGUMENT);
  CHECK(mapping == nullptr);
  CHECK(romface_mapping_load_file(kThesis.c_str(), nullptr, nullptr, &error) ==
        ROMFACE_ERROR_INVALID_ARGUMENT);
}

TEST_CASE("mapping: an unreadable file is an IO error naming the path and the reason",
          "[mapping]") {
  const std::string path = std::string(ROMFACE_TEST_TMP_DIR) + "/missing/face.mapping.json";
  romface_mapping* mapping = nullptr;
  romface_error error;
  CHECK(romface_mapping_load_file(path.c_str(), nullptr, &mapping, &error) == ROMFACE_ERROR_IO);
  CHECK(mapping == nullptr);
  CHECK(std::string(error.message).find(path) != std::string::npos);
  CHECK(std::string(error.message).find("No such file") != std::string::npos);
  SECTION("a directory is not a file") {
    CHECK(romface_mapping_load_file(ROMFACE_TEST_TMP_DIR, nullptr, &mapping, &error) ==
          ROMFACE_ERROR_IO);
    CHECK(std::string(error.message).find(ROMFACE_TEST_TMP_DIR) != std::string::npos);
  }
}

TEST_CASE("mapping: load_memory names the source, or <memory>", "[mapping]") {
  const std::string text = with([](json& d) { d["bones"][1]["drive"] = "pos"; }).dump();
  romface_mapping* mapping = nullptr;
  romface_error error;
  romface_load_desc desc{};
  desc.source_name = "rigs/hero.mapping.json";
  CHECK(romface_mapping_load_memory(text.data(), text.size(), &desc, &mapping, &error) ==
        ROMFACE_ERROR_INVALID_VALUE);
  CHECK(std::string(error.message).rfind("rigs/hero.mapping.json: bones[1].drive: ", 0) == 0);
  CHECK(romface_mapping_load_memory(text.data(), text.size(), nullptr, &mapping, &error) ==
        ROMFACE_ERROR_INVALID_VALUE);
  CHECK(std::string(error.message).rfind("<memory>: bones[1].drive: ", 0) == 0);
}

TEST_CASE("mapping: one allocation through the user allocator, freed on destroy", "[mapping]") {
  Counter counter;
  romface_load_desc desc{};
  desc.allocator = counter.allocator();
  romface_mapping* mapping = nullptr;
  REQUIRE(romface_mapping_load_file(kThesis.c_str(), &desc, &mapping, nullptr) == ROMFACE_OK);
  CHECK(counter.allocations == 1);
  CHECK(counter.frees == 0);
  CHECK(counter.bytes == mapping->memory_size);
  const char* begin = reinterpret_cast<const char*>(mapping);
  const char* end = begin + mapping->memory_size;
  const char* bone = romface_mapping_bone_name(mapping, 20);
  const char* marker = mapping->bones[20].markers[0].name;
  CHECK((bone >= begin && bone < end));
  CHECK((marker >= begin && marker < end));
  romface_mapping_destroy(mapping);
  CHECK(counter.frees == 1);

  SECTION("an allocator that refuses: out of memory") {
    Counter refusing;
    refusing.refuse = true;
    desc.allocator.user_data = &refusing;
    romface_error error;
    CHECK(romface_mapping_load_file(kThesis.c_str(), &desc, &mapping, &error) ==
          ROMFACE_ERROR_OUT_OF_MEMORY);
    CHECK(mapping == nullptr);
    CHECK(error.code == ROMFACE_ERROR_OUT_OF_MEMORY);
  }
}

TEST_CASE("mapping: a file truncated anywhere fails cleanly", "[mapping]") {
  const std::string text = read_text(kThesis);
  const size_t end = text.rfind('}');
  REQUIRE(end != std::string::npos);
  size_t failures = 0;
  for (size_t length = 0; length < end; ++length) {
    const std::string cut = text.substr(0, length);
    romface_mapping* mapping = nullptr;
    romface_error error;
    const romface_result code =
        romface_mapping_load_memory(cut.data(), cut.size(), nullptr, &mapping, &error);
    if (code == ROMFACE_OK) {
      FAIL_CHECK("truncated at " << length << " loaded");
      romface_mapping_destroy(mapping);
    } else {
      ++failures;
      if (mapping != nullptr || error.code != code || error.message[0] == '\0')
        FAIL_CHECK("truncated at " << length << ": bad failure report");
    }
  }
  CHECK(failures == end);
}

TEST_CASE("mapping: the JSON Schema and the loader know the same keys", "[mapping][schema]") {
  const json schema = json::parse(read_text(std::string(ROMFACE_TEST_DATA_DIR) +
                                            "/../../runtime/schema/romface.mapping.schema.json"));
  const json& defs = schema["$defs"];
  const std::vector<std::pair<const json*, json::json_pointer>> objects = {
      {&schema, json::json_pointer("")},
      {&schema["properties"]["capture_to_model"], json::json_pointer("/capture_to_model")},
      {&defs["bone"], json::json_pointer("/bones/2")},
      {&defs["limits"], json::json_pointer("/bones/2/limits")},
      {&defs["weighted_marker"], json::json_pointer("/bones/1/markers/1")},
      {&defs["saturation"]["oneOf"][1], json::json_pointer("/bones/2/saturation")},
      {&defs["rotation_channel"], json::json_pointer("/bones/0/rotation/0")},
      {&defs["contact"], json::json_pointer("/constraints/0")}};
  for (const auto& [object_schema, where] : objects) {
    REQUIRE(object_schema->at("additionalProperties") == false);
    json base = base_mapping();
    base["capture_to_model"] = json::object();
    base["bones"][2]["saturation"] = {{"type", "soft"}};
    base["constraints"] = json::array(
        {{{"type", "contact"}, {"upper", "brow_l"}, {"lower", "lip"}, {"axis", "+y"}}});
    for (const auto& [key, unused] : object_schema->at("properties").items()) {
      json doc = base;
      if (doc[where].contains(key)) continue;
      doc[where][key] = json::array({"not", "valid", "here"});
      Loaded loaded{};
      load_text(doc.dump(), loaded);
      INFO(where.to_string() << " key " << key << ": " << loaded.error.message);
      CHECK(loaded.code != ROMFACE_OK);
      CHECK(std::string(loaded.error.message).find("unknown key") == std::string::npos);
    }
    json doc = base;
    doc[where]["not_in_the_schema"] = 1;
    Loaded loaded{};
    load_text(doc.dump(), loaded);
    CHECK(std::string(loaded.error.message).find("unknown key") != std::string::npos);
  }
}

namespace {

const std::string kConstraintCases =
    std::string(ROMFACE_TEST_DATA_DIR) + "/mapping-cases/constraints_cases.json";

romface_result result_named(const std::string& name) {
#define ROMFACE_X_NAME_(code_name, value, text) \
  if (name == #code_name) return code_name;
  ROMFACE_RESULT_LIST(ROMFACE_X_NAME_)
#undef ROMFACE_X_NAME_
  FAIL("no result code named " << name);
  return ROMFACE_OK;
}

}  // namespace

TEST_CASE("mapping: contact constraints load with their defaults", "[mapping][constraints]") {
  const json cases = json::parse(read_text(kConstraintCases));
  Loaded loaded{};
  load_text(cases["base"].dump(), loaded);
  INFO(loaded.error.message);
  REQUIRE(loaded.code == ROMFACE_OK);
  const romface_mapping& m = *loaded.mapping;
  REQUIRE(m.contact_count == 2);
  const romface::MappingContact& centre = m.contacts[0];
  CHECK(std::string(centre.upper) == "oris05");
  CHECK(std::string(centre.lower) == "oris01");
  CHECK(centre.upper_entry == 1);
  CHECK(centre.lower_entry == 2);
  CHECK(centre.axis == 1);
  CHECK(centre.sign == 1.0f);
  CHECK(centre.gap == 0.0f);     // default
  CHECK(centre.weight == 0.5f);  // default
  const romface::MappingContact& corner = m.contacts[1];
  CHECK(corner.upper_entry == 3);  // drive "both" is a positional bone
  CHECK(corner.gap == 0.001f);
  CHECK(corner.weight == 0.7f);
  SECTION("every signed axis") {
    const char* const axes[6] = {"+x", "-x", "+y", "-y", "+z", "-z"};
    for (int a = 0; a < 6; ++a) {
      json doc = cases["base"];
      doc["constraints"][0]["axis"] = axes[a];
      Loaded axis_loaded{};
      load_text(doc.dump(), axis_loaded);
      REQUIRE(axis_loaded.code == ROMFACE_OK);
      CHECK(axis_loaded.mapping->contacts[0].axis == uint8_t(a / 2));
      CHECK(axis_loaded.mapping->contacts[0].sign == (a % 2 == 0 ? 1.0f : -1.0f));
    }
  }
  SECTION("an empty array and no array are both no constraints") {
    json doc = cases["base"];
    doc["constraints"] = json::array();
    Loaded empty{};
    load_text(doc.dump(), empty);
    REQUIRE(empty.code == ROMFACE_OK);
    CHECK(empty.mapping->contact_count == 0);
    doc.erase("constraints");
    Loaded none{};
    load_text(doc.dump(), none);
    REQUIRE(none.code == ROMFACE_OK);
    CHECK(none.mapping->contact_count == 0);
  }
}

TEST_CASE("mapping: every invalid contact constraint fails with its code and path",
          "[mapping][constraints]") {
  const json cases = json::parse(read_text(kConstraintCases));
  REQUIRE(cases["cases"].size() >= 20);
  for (const json& c : cases["cases"]) {
    INFO("case: " << c["name"].get<std::string>());
    json doc = cases["base"];
    doc["constraints"] = c["constraints"];
    const std::string path = c["path"];
    expect_failure(doc, result_named(c["code"]), path,
                   {"face.mapping.json: " + path + ": " + c["message"].get<std::string>()});
  }
  SECTION("a gap that overflows a double") {
    json doc = cases["base"];
    std::string text = doc.dump();
    const std::string from = "\"axis\":\"+y\"";
    REQUIRE(text.find(from) != std::string::npos);
    text.replace(text.find(from), from.size(), "\"axis\":\"+y\",\"gap\":1e999");
    Loaded loaded{};
    load_text(text, loaded);
    CHECK(loaded.code == ROMFACE_ERROR_NOT_FINITE);
    CHECK(std::string(loaded.error.path) == "constraints[0].gap");
  }
}
