// The profile loader: every invalid field fails with its exact code and a message naming the
// culprit; the fixture loads and every query returns what the file says; one allocation per
// profile; truncated files never crash.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "../../runtime/src/model.h"  // white-box checks of what the queries do not expose
#include "romface/romface.h"
#include "test_check.h"
#include "test_rigs.h"

using nlohmann::json;

namespace {

const std::string kFixture =
    std::string(ROMFACE_TEST_DATA_DIR) + "/fixtures/facerobot.profile.json";

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A small valid profile: three stable markers, a jaw of three and one lip child.
json base_profile() {
  return json::parse(R"({
    "format": "romface.profile", "version": 1, "units": "mm", "rate_hz": 120,
    "axes": {"up": "+y", "forward": "+z", "left": "+x"},
    "markers": [
      {"name": "A",    "rest": [0, 0, 0],   "min": [-1, -1, -1],  "max": [1, 1, 1]},
      {"name": "B",    "rest": [10, 0, 0],  "min": [9, -1, -1],   "max": [11, 1, 1]},
      {"name": "C",    "rest": [0, 10, 0],  "min": [-1, 9, -1],   "max": [1, 11, 1]},
      {"name": "Chin", "rest": [0, -10, 5], "min": [-2, -30, 3],  "max": [2, -9, 7]},
      {"name": "JawL", "rest": [5, -5, 0],  "min": [4, -7, -1],   "max": [6, -4, 1]},
      {"name": "JawR", "rest": [-5, -5, 0], "min": [-6, -7, -1],  "max": [-4, -4, 1]},
      {"name": "Lip",  "rest": [0, -8, 1],  "min": [-3, -20, -1], "max": [3, -6, 3]}
    ],
    "stabilisation": {"markers": ["A", "B", "C"]},
    "hierarchy": {"method": "rigid", "jaw_markers": ["Chin", "JawL", "JawR"], "children": ["Lip"]}
  })");
}

struct Loaded {
  romface_result code;
  romface_error error;
  romface_profile* profile;  // owned; NULL on failure
  ~Loaded() { romface_profile_destroy(profile); }
};

void load_text(const std::string& text, Loaded& out, const char* source = "actor.profile.json") {
  romface_load_desc desc{};
  desc.source_name = source;
  std::memset(&out.error, 0x5a, sizeof out.error);         // the loader must write every field
  out.profile = reinterpret_cast<romface_profile*>(&out);  // must be reset to NULL on failure
  out.code = romface_profile_load_memory(text.data(), text.size(), &desc, &out.profile, &out.error);
  // Every profile a test loads also goes through the checker: the same walk, so its first
  // problem is the loader's (code, path and message), and a profile that loads has none.
  romface_check_desc check{};
  check.source_name = source;
  romface_test::expect_check_agrees(
      out.code, out.error,
      [&](romface_problem_fn fn, void* user) {
        return romface_profile_check_memory(text.data(), text.size(), &check, fn, user);
      });
}

// Loads `doc` and requires failure with `code`, the JSON path `path` and every `needle` in the
// message (which must start with the source name and the path).
void expect_failure(const json& doc, romface_result code, const std::string& path,
                    std::initializer_list<std::string> needles) {
  Loaded loaded{};
  load_text(doc.dump(2), loaded);
  const std::string message = loaded.error.message;
  INFO("message: " << message);
  CHECK(loaded.code == code);
  CHECK(loaded.error.code == code);
  CHECK(loaded.profile == nullptr);
  CHECK(std::string(loaded.error.path) == path);
  const std::string prefix = "actor.profile.json: " + (path.empty() ? "" : path + ": ");
  CHECK(message.rfind(prefix, 0) == 0);
  for (const std::string& needle : needles) CHECK(message.find(needle) != std::string::npos);
}

json with(std::function<void(json&)> edit) {
  json doc = base_profile();
  edit(doc);
  return doc;
}

// Counts the calls through a user allocator.
using Counter = romface_test::AllocationCounter;

}  // namespace

// ---- the fixture
// ---------------------------------------------------------------------------------

TEST_CASE("profile: the FaceRobot fixture loads and every query returns what the file says",
          "[profile]") {
  const json file = json::parse(read_text(kFixture));
  romface_profile* profile = nullptr;
  romface_error error;
  REQUIRE(romface_profile_load_file(kFixture.c_str(), nullptr, &profile, &error) == ROMFACE_OK);
  REQUIRE(profile != nullptr);
  CHECK(error.code == ROMFACE_OK);
  CHECK(error.message[0] == '\0');

  CHECK(std::string(romface_profile_units(profile)) == "mm");
  CHECK(romface_profile_metres_per_unit(profile) == 0.001);
  CHECK(romface_profile_rate_hz(profile) == 120.0);
  REQUIRE(romface_profile_marker_count(profile) == 37);
  REQUIRE(file["markers"].size() == 37);
  for (size_t i = 0; i < 37; ++i) {
    const json& m = file["markers"][i];
    const std::string name = m["name"].get<std::string>();
    INFO("marker " << i << " " << name);
    CHECK(std::string(romface_profile_marker_name(profile, i)) == name);
    CHECK(romface_profile_marker_index(profile, name.c_str()) == int32_t(i));
    float rest[3], min[3], max[3];
    REQUIRE(romface_profile_marker_range(profile, i, rest, min, max) == ROMFACE_OK);
    for (size_t a = 0; a < 3; ++a) {
      CHECK(rest[a] == m["rest"][a].get<float>());
      CHECK(min[a] == m["min"][a].get<float>());
      CHECK(max[a] == m["max"][a].get<float>());
    }
  }
  // The marker order of the thesis' take, first and last.
  CHECK(std::string(romface_profile_marker_name(profile, 0)) == "FaceRobot_LEar");
  CHECK(std::string(romface_profile_marker_name(profile, 36)) == "FaceRobot_RJawEnd");

  REQUIRE(romface_profile_stable_marker_count(profile) == 8);
  const char* stable[8] = {"FaceRobot_LEar",       "FaceRobot_REar",      "FaceRobot_RBHD",
                           "FaceRobot_LBHD",       "FaceRobot_LForehead", "FaceRobot_RForehead",
                           "FaceRobot_NoseBridge", "FaceRobot_NoseTip"};
  for (size_t k = 0; k < 8; ++k) {
    INFO("stable " << k);
    const uint32_t index = profile->stable_markers[k];
    CHECK(std::string(profile->markers[index].name) == stable[k]);
    for (size_t a = 0; a < 3; ++a)  // references = the rests, in the file as written
      CHECK(profile->stable_reference[3 * k + a] ==
            file["stabilisation"]["reference"][k][a].get<double>());
  }
  CHECK(profile->hierarchy_method == romface::HIERARCHY_RIGID);
  REQUIRE(profile->jaw_count == 3);
  CHECK(std::string(profile->markers[profile->jaw_markers[0]].name) == "FaceRobot_Chin");
  CHECK(std::string(profile->markers[profile->jaw_markers[1]].name) == "FaceRobot_LJawEnd");
  CHECK(std::string(profile->markers[profile->jaw_markers[2]].name) == "FaceRobot_RJawEnd");
  REQUIRE(profile->child_count == 3);
  CHECK(std::string(profile->markers[profile->child_markers[0]].name) == "FaceRobot_LipLower");
  CHECK(std::string(profile->markers[profile->child_markers[1]].name) == "FaceRobot_LLipLowerBend");
  CHECK(std::string(profile->markers[profile->child_markers[2]].name) == "FaceRobot_RLipLowerBend");
  CHECK(std::string(profile->source_name) == kFixture);

  // Out of range and unknown.
  CHECK(romface_profile_marker_name(profile, 37) == nullptr);
  CHECK(romface_profile_marker_index(profile, "FaceRobot_Nope") == -1);
  CHECK(romface_profile_marker_index(profile, nullptr) == -1);
  float v[3] = {7, 7, 7};
  CHECK(romface_profile_marker_range(profile, 37, v, v, v) == ROMFACE_ERROR_INVALID_ARGUMENT);
  CHECK(v[0] == 7.0f);
  CHECK(romface_profile_marker_range(profile, 3, nullptr, nullptr, v) == ROMFACE_OK);
  romface_profile_destroy(profile);
}

TEST_CASE("profile: queries on NULL are safe", "[profile]") {
  CHECK(romface_profile_marker_count(nullptr) == 0);
  CHECK(romface_profile_marker_name(nullptr, 0) == nullptr);
  CHECK(romface_profile_marker_index(nullptr, "A") == -1);
  CHECK(romface_profile_marker_range(nullptr, 0, nullptr, nullptr, nullptr) ==
        ROMFACE_ERROR_INVALID_ARGUMENT);
  CHECK(romface_profile_units(nullptr) == nullptr);
  CHECK(romface_profile_metres_per_unit(nullptr) == 0.0);
  CHECK(romface_profile_rate_hz(nullptr) == 0.0);
  CHECK(romface_profile_stable_marker_count(nullptr) == 0);
  romface_profile_destroy(nullptr);
}

TEST_CASE("profile: optional fields take their defaults", "[profile]") {
  json doc = base_profile();
  doc.erase("rate_hz");
  doc.erase("axes");
  doc.erase("stabilisation");
  doc["hierarchy"] = nullptr;
  doc["units"] = "cm";
  Loaded loaded{};
  load_text(doc.dump(), loaded);
  INFO(loaded.error.message);
  REQUIRE(loaded.code == ROMFACE_OK);
  CHECK(romface_profile_rate_hz(loaded.profile) == 0.0);
  CHECK(romface_profile_metres_per_unit(loaded.profile) == 0.01);
  CHECK(std::string(romface_profile_units(loaded.profile)) == "cm");
  CHECK(romface_profile_stable_marker_count(loaded.profile) == 0);
  CHECK(loaded.profile->hierarchy_method == romface::HIERARCHY_NONE);
  CHECK(loaded.profile->jaw_count == 0);
  CHECK(loaded.profile->child_count == 0);

  SECTION("stabilisation: null is none too; units m") {
    doc["stabilisation"] = nullptr;
    doc["units"] = "m";
    Loaded again{};
    load_text(doc.dump(), again);
    REQUIRE(again.code == ROMFACE_OK);
    CHECK(romface_profile_stable_marker_count(again.profile) == 0);
    CHECK(romface_profile_metres_per_unit(again.profile) == 1.0);
  }
}

TEST_CASE("profile: references default to the rests, or are read as written", "[profile]") {
  SECTION("default") {
    Loaded loaded{};
    load_text(base_profile().dump(), loaded);
    REQUIRE(loaded.code == ROMFACE_OK);
    const double expected_stable[9] = {0, 0, 0, 10, 0, 0, 0, 10, 0};
    for (int i = 0; i < 9; ++i) CHECK(loaded.profile->stable_reference[i] == expected_stable[i]);
    const double expected_jaw[9] = {0, -10, 5, 5, -5, 0, -5, -5, 0};
    for (int i = 0; i < 9; ++i) CHECK(loaded.profile->jaw_reference[i] == expected_jaw[i]);
    REQUIRE(loaded.profile->child_weights != nullptr);
    CHECK(loaded.profile->child_weights[0] == 1.0f);  // rigid: the whole jaw motion
  }
  SECTION("explicit") {
    json doc = base_profile();
    doc["stabilisation"]["reference"] = json::parse("[[0.5,0,0],[10,0.25,0],[0,10,0.125]]");
    doc["hierarchy"]["jaw_reference"] = json::parse("[[0,-11,5],[5,-5,0.5],[-5,-5,-0.5]]");
    Loaded loaded{};
    load_text(doc.dump(), loaded);
    REQUIRE(loaded.code == ROMFACE_OK);
    CHECK(loaded.profile->stable_reference[0] == 0.5);
    CHECK(loaded.profile->stable_reference[4] == 0.25);
    CHECK(loaded.profile->stable_reference[8] == 0.125);
    CHECK(loaded.profile->jaw_reference[1] == -11.0);
    CHECK(loaded.profile->jaw_reference[5] == 0.5);
    CHECK(loaded.profile->jaw_reference[8] == -0.5);
  }
}

TEST_CASE("profile: thesis hierarchy weights", "[profile]") {
  json doc = base_profile();
  doc["markers"].push_back(json::parse(
      R"({"name": "Far", "rest": [0, -20, 0], "min": [-1, -21, -1], "max": [1, -19, 1]})"));
  doc["hierarchy"] = json::parse(
      R"({"method": "thesis", "jaw_markers": ["Chin", "JawL", "JawR"], "children": ["Lip", "Far"]})");
  SECTION("default: every child follows the whole jaw") {
    Loaded loaded{};
    load_text(doc.dump(), loaded);
    INFO(loaded.error.message);
    REQUIRE(loaded.code == ROMFACE_OK);
    CHECK(loaded.profile->hierarchy_method == romface::HIERARCHY_THESIS);
    REQUIRE(loaded.profile->child_count == 2);
    CHECK(loaded.profile->child_weights[0] == 1.0f);
    CHECK(loaded.profile->child_weights[1] == 1.0f);
  }
  SECTION("a chin on the hinge through the jaw ends") {
    doc["hierarchy"]["jaw_reference"] = {{0, -5, 3}, {-5, -5, 3}, {5, -5, 3}};
    expect_failure(doc, ROMFACE_ERROR_DEGENERATE, "hierarchy.jaw_reference",
                   {"hinge axis", "\"rigid\""});
  }
  SECTION("explicit weights") {
    doc["hierarchy"]["child_weights"] = {0.25, 0.0};
    Loaded loaded{};
    load_text(doc.dump(), loaded);
    REQUIRE(loaded.code == ROMFACE_OK);
    CHECK(loaded.profile->child_weights[0] == 0.25f);
    CHECK(loaded.profile->child_weights[1] == 0.0f);
  }
  SECTION("a weight outside 0..1") {
    doc["hierarchy"]["child_weights"] = {0.25, 1.5};
    expect_failure(doc, ROMFACE_ERROR_INVALID_VALUE, "hierarchy.child_weights[1]",
                   {"1.5", "\"Far\"", "[0, 1]"});
  }
  SECTION("weights count differs from children") {
    doc["hierarchy"]["child_weights"] = {0.25};
    expect_failure(doc, ROMFACE_ERROR_INVALID_VALUE, "hierarchy.child_weights", {"1 weights", "2"});
  }
  SECTION("weights not numbers") {
    doc["hierarchy"]["child_weights"] = {0.25, "half"};
    expect_failure(doc, ROMFACE_ERROR_WRONG_TYPE, "hierarchy.child_weights[1]",
                   {"expected a number, found a string"});
  }
  SECTION("jaw ends coincide: no hinge to derive weights from") {
    doc["hierarchy"]["jaw_reference"] = json::parse("[[0,-10,5],[1,-5,0],[1,-5,0]]");
    expect_failure(doc, ROMFACE_ERROR_DEGENERATE, "hierarchy.jaw_reference", {"hinge"});
  }
}

// ---- syntax, header, top level
// -------------------------------------------------------------------

TEST_CASE("profile: the thesis removal undoes a hinged turn of the jaw", "[profile][prepare]") {
  // Hinge: the x axis through (0, -5, 0), the line through JawL and JawR. The jaw turns 25 degrees
  // about it; Lip rides it rigidly. (One marker cannot tell a turn from a slide: a jaw that also
  // slides leaves the slide's share in the children; the rigid method has no such limit.)
  json doc = base_profile();
  doc["hierarchy"]["method"] = "thesis";
  const double angle = 25.0 * 3.14159265358979 / 180.0;
  const auto on_jaw = [&](double y, double z, float* out) {
    const double dy = y + 5.0, dz = z;
    out[1] = float(-5.0 + dy * std::cos(angle) - dz * std::sin(angle));
    out[2] = float(dy * std::sin(angle) + dz * std::cos(angle));
  };
  // Markers A, B, C, Chin, JawL, JawR, Lip (no stabilisation is asked for).
  std::vector<float> frame = {0, 0, 0, 10, 0, 0, 0, 10, 0, 0, 0, 0, 5, -5, 0, -5, -5, 0, 0, 0, 0};
  on_jaw(-10, 5, &frame[3 * 3]);
  on_jaw(-8, 1, &frame[3 * 6]);
  const float lip_moved[3] = {frame[18], frame[19], frame[20]};
  // The thesis' own formula (the chin's displacement times a distance weight) leaves 40 % of the
  // lip's travel in it: a translation cannot undo a turn.
  const double weight = std::sqrt(10.0 / 50.0);
  const double old_y = double(lip_moved[1]) - weight * (double(frame[10]) + 10.0);
  const double old_z = double(lip_moved[2]) - weight * (double(frame[11]) - 5.0);
  const double lip_travel = std::hypot(double(lip_moved[1]) + 8.0, double(lip_moved[2]) - 1.0);
  CHECK(lip_travel > 1.3);
  CHECK(std::hypot(old_y + 8.0, old_z - 1.0) > 0.4 * lip_travel);

  // The frame prepared by the profile `profile_doc` loads to (no stabilisation).
  const auto prepared = [&frame](const json& profile_doc) {
    Loaded loaded{};
    load_text(profile_doc.dump(), loaded);
    REQUIRE(loaded.code == ROMFACE_OK);
    std::vector<float> out(frame.size());
    REQUIRE(romface_profile_prepare_frame(loaded.profile, frame.data(), out.data(), 7, 0, nullptr) ==
            ROMFACE_OK);
    return out;
  };

  SECTION("weight 1 (the default): the lip back at its rest") {
    const std::vector<float> out = prepared(doc);
    CHECK(out[18] == Approx(0.0).margin(1e-4));
    CHECK(out[19] == Approx(-8.0).margin(1e-4));
    CHECK(out[20] == Approx(1.0).margin(1e-4));
    for (size_t i = 0; i < 18; ++i) CHECK(out[i] == frame[i]);  // only the children change
  }
  SECTION("weight 0: untouched, weight 0.5: half the turn") {
    doc["hierarchy"]["children"] = {"Lip"};
    doc["hierarchy"]["child_weights"] = {0.0};
    const std::vector<float> none = prepared(doc);
    for (size_t i = 0; i < frame.size(); ++i) CHECK(none[i] == frame[i]);
    doc["hierarchy"]["child_weights"] = {0.5};
    const std::vector<float> out = prepared(doc);
    // Back by half the turn about the hinge.
    const double y = double(lip_moved[1]) + 5.0, z = double(lip_moved[2]);
    const double back = -0.5 * angle;
    CHECK(out[19] == Approx(-5.0 + y * std::cos(back) - z * std::sin(back)).margin(1e-4));
    CHECK(out[20] == Approx(y * std::sin(back) + z * std::cos(back)).margin(1e-4));
  }
  SECTION("a missing chin leaves the children missing") {
    frame[9] = NAN;
    const std::vector<float> out = prepared(doc);
    CHECK(std::isnan(out[18]));
    CHECK(out[12] == frame[12]);
  }
}

TEST_CASE("profile: JSON syntax errors give line and column", "[profile]") {
  SECTION("a bad token on line 4") {
    Loaded loaded{};
    load_text("{\n  \"format\": \"romface.profile\",\n  \"version\": 1,\n  oops: 3\n}", loaded);
    INFO(loaded.error.message);
    CHECK(loaded.code == ROMFACE_ERROR_JSON_SYNTAX);
    CHECK(loaded.profile == nullptr);
    CHECK(loaded.error.line == 4);
    CHECK(loaded.error.column == 3);
    CHECK(std::string(loaded.error.message).rfind("actor.profile.json:4:3: ", 0) == 0);
  }
  SECTION("a missing comma") {
    Loaded loaded{};
    load_text("{\"format\": \"romface.profile\"\n \"version\": 1}", loaded);
    CHECK(loaded.code == ROMFACE_ERROR_JSON_SYNTAX);
    CHECK(loaded.error.line == 2);
    CHECK(loaded.error.column == 2);
  }
  SECTION("trailing garbage") {
    Loaded loaded{};
    load_text(base_profile().dump() + " x", loaded);
    CHECK(loaded.code == ROMFACE_ERROR_JSON_SYNTAX);
    CHECK(loaded.error.line == 1);
  }
  SECTION("empty input") {
    Loaded loaded{};
    load_text("", loaded);
    CHECK(loaded.code == ROMFACE_ERROR_JSON_SYNTAX);
    CHECK(loaded.error.line == 1);
  }
  SECTION("invalid UTF-8 in a string") {
    Loaded loaded{};
    load_text("{\"format\": \"romface.pro\xff\"}", loaded);
    CHECK(loaded.code == ROMFACE_ERROR_JSON_SYNTAX);
  }
  SECTION("a key twice in one object") {
    json doc = base_profile();
    std::string text = doc.dump();
    text.insert(1, "\"units\": \"cm\", ");
    Loaded loaded{};
    load_text(text, loaded);
    INFO(loaded.error.message);
    CHECK(loaded.code == ROMFACE_ERROR_DUPLICATE_NAME);
    CHECK(std::string(loaded.error.path) == "units");
    CHECK(std::string(loaded.error.message).find("\"units\" appears twice") != std::string::npos);
  }
}

TEST_CASE("profile: numbers that are not finite", "[profile]") {
  SECTION("1e999 overflows a double: found while parsing, with its path and place") {
    json doc = base_profile();
    doc["markers"][0]["rest"][2] = 123456.5;
    std::string text = doc.dump();
    text.replace(text.find("123456.5"), 8, "1e999");
    Loaded loaded{};
    load_text(text, loaded);
    INFO(loaded.error.message);
    CHECK(loaded.code == ROMFACE_ERROR_NOT_FINITE);
    CHECK(std::string(loaded.error.path) == "markers[0].rest[2]");
    CHECK(std::string(loaded.error.message).find("1e999") != std::string::npos);
    CHECK(loaded.error.line == 1);
    CHECK(loaded.error.column > 1);
  }
  SECTION("-1e999 in min") {
    json doc = base_profile();
    doc["markers"][4]["min"][0] = 123456.5;
    std::string text = doc.dump();
    text.replace(text.find("123456.5"), 8, "-1e999");
    Loaded loaded{};
    load_text(text, loaded);
    CHECK(loaded.code == ROMFACE_ERROR_NOT_FINITE);
    CHECK(std::string(loaded.error.path) == "markers[4].min[0]");
  }
  SECTION("1e39 overflows a float") {
    expect_failure(with([](json& d) { d["markers"][1]["max"][0] = 1e39; }),
                   ROMFACE_ERROR_NOT_FINITE, "markers[1].max[0]", {"1e+39", "float"});
  }
}

TEST_CASE("profile: header", "[profile]") {
  SECTION("top level not an object") {
    expect_failure(json::array({1, 2}), ROMFACE_ERROR_WRONG_TYPE, "",
                   {"expected a JSON object at the top level, found an array of 2 elements"});
  }
  SECTION("format missing") {
    expect_failure(with([](json& d) { d.erase("format"); }), ROMFACE_ERROR_MISSING_FIELD, "format",
                   {"\"format\"", "romface.profile"});
  }
  SECTION("format not a string") {
    expect_failure(with([](json& d) { d["format"] = 1; }), ROMFACE_ERROR_WRONG_TYPE, "format",
                   {"expected a string, found a number"});
  }
  SECTION("a mapping is not a profile") {
    expect_failure(with([](json& d) { d["format"] = "romface.mapping"; }),
                   ROMFACE_ERROR_WRONG_FORMAT, "format",
                   {"format is \"romface.mapping\", expected \"romface.profile\""});
  }
  SECTION("version 2") {
    expect_failure(with([](json& d) { d["version"] = 2; }), ROMFACE_ERROR_UNSUPPORTED_VERSION,
                   "version", {"version 2"});
  }
  SECTION("version missing") {
    expect_failure(with([](json& d) { d.erase("version"); }), ROMFACE_ERROR_MISSING_FIELD,
                   "version", {"\"version\""});
  }
  SECTION("version as a string") {
    expect_failure(with([](json& d) { d["version"] = "1"; }), ROMFACE_ERROR_WRONG_TYPE, "version",
                   {"found a string"});
  }
}

TEST_CASE("profile: top-level fields", "[profile]") {
  SECTION("unknown key, with a suggestion") {
    expect_failure(with([](json& d) { d["stabilization"] = nullptr; }), ROMFACE_ERROR_INVALID_VALUE,
                   "stabilization",
                   {"unknown key \"stabilization\"", "did you mean \"stabilisation\"?"});
  }
  SECTION("comments and extras are allowed everywhere") {
    json doc = with([](json& d) {
      d["_comment"] = "top";
      d["extras"] = {{"anything", {1, 2}}};
      d["markers"][0]["_why"] = 3;
      d["markers"][0]["extras"] = json::object();
      d["stabilisation"]["_note"] = "x";
      d["hierarchy"]["extras"] = json::object();
      d["axes"]["_"] = nullptr;
    });
    Loaded loaded{};
    load_text(doc.dump(), loaded);
    INFO(loaded.error.message);
    CHECK(loaded.code == ROMFACE_OK);
  }
  SECTION("extras must be an object") {
    expect_failure(with([](json& d) { d["markers"][2]["extras"] = 3; }), ROMFACE_ERROR_WRONG_TYPE,
                   "markers[2].extras", {"expected an object"});
  }
  SECTION("units missing") {
    expect_failure(with([](json& d) { d.erase("units"); }), ROMFACE_ERROR_MISSING_FIELD, "units",
                   {"\"units\""});
  }
  SECTION("units unknown, with a suggestion") {
    expect_failure(with([](json& d) { d["units"] = "mn"; }), ROMFACE_ERROR_INVALID_VALUE, "units",
                   {"units \"mn\" is not one of mm, cm, m", "did you mean \"mm\"?"});
  }
  SECTION("units not a string") {
    expect_failure(with([](json& d) { d["units"] = 0.001; }), ROMFACE_ERROR_WRONG_TYPE, "units",
                   {"found a number"});
  }
  SECTION("rate_hz negative") {
    expect_failure(with([](json& d) { d["rate_hz"] = -5; }), ROMFACE_ERROR_INVALID_VALUE, "rate_hz",
                   {"-5"});
  }
  SECTION("rate_hz a string") {
    expect_failure(with([](json& d) { d["rate_hz"] = "120"; }), ROMFACE_ERROR_WRONG_TYPE, "rate_hz",
                   {"found a string"});
  }
  SECTION("axes not an object") {
    expect_failure(with([](json& d) { d["axes"] = "+y"; }), ROMFACE_ERROR_WRONG_TYPE, "axes",
                   {"expected an object, found a string"});
  }
  SECTION("axes.up not a string") {
    expect_failure(with([](json& d) { d["axes"]["up"] = 1; }), ROMFACE_ERROR_WRONG_TYPE, "axes.up",
                   {"expected a string"});
  }
  SECTION("axes unknown key") {
    expect_failure(with([](json& d) { d["axes"]["upp"] = "+y"; }), ROMFACE_ERROR_INVALID_VALUE,
                   "axes.upp", {"did you mean \"up\"?"});
  }
  SECTION("cleaning not an object") {
    expect_failure(with([](json& d) { d["cleaning"] = 5; }), ROMFACE_ERROR_WRONG_TYPE, "cleaning",
                   {"expected an object"});
  }
  SECTION("provenance not an object") {
    expect_failure(with([](json& d) { d["provenance"] = "tool"; }), ROMFACE_ERROR_WRONG_TYPE,
                   "provenance", {"expected an object"});
  }
}

// ---- markers
// -------------------------------------------------------------------------------------

TEST_CASE("profile: markers", "[profile]") {
  SECTION("missing") {
    expect_failure(with([](json& d) { d.erase("markers"); }), ROMFACE_ERROR_MISSING_FIELD,
                   "markers", {"\"markers\""});
  }
  SECTION("empty") {
    json doc = base_profile();
    doc["markers"] = json::array();
    doc.erase("stabilisation");
    doc.erase("hierarchy");
    expect_failure(doc, ROMFACE_ERROR_INVALID_VALUE, "markers", {"at least 1"});
  }
  SECTION("not an array") {
    expect_failure(with([](json& d) { d["markers"] = json::object(); }), ROMFACE_ERROR_WRONG_TYPE,
                   "markers", {"expected an array, found an object"});
  }
  SECTION("an entry not an object") {
    expect_failure(with([](json& d) { d["markers"][1] = "B"; }), ROMFACE_ERROR_WRONG_TYPE,
                   "markers[1]", {"expected an object, found a string"});
  }
  SECTION("name missing") {
    expect_failure(with([](json& d) { d["markers"][2].erase("name"); }),
                   ROMFACE_ERROR_MISSING_FIELD, "markers[2].name", {"\"name\""});
  }
  SECTION("name empty") {
    expect_failure(with([](json& d) { d["markers"][2]["name"] = ""; }), ROMFACE_ERROR_INVALID_VALUE,
                   "markers[2].name", {"empty"});
  }
  SECTION("name not a string") {
    expect_failure(with([](json& d) { d["markers"][2]["name"] = 7; }), ROMFACE_ERROR_WRONG_TYPE,
                   "markers[2].name", {"expected a string, found a number"});
  }
  SECTION("name with a NUL") {
    expect_failure(with([](json& d) { d["markers"][2]["name"] = std::string("C\0D", 3); }),
                   ROMFACE_ERROR_INVALID_VALUE, "markers[2].name", {"NUL"});
  }
  SECTION("name twice") {
    expect_failure(with([](json& d) { d["markers"][5]["name"] = "B"; }),
                   ROMFACE_ERROR_DUPLICATE_NAME, "markers[5].name",
                   {"marker \"B\" is already defined by markers[1]"});
  }
  SECTION("unknown key in a marker") {
    expect_failure(with([](json& d) {
                     d["markers"][3]["maxx"] = {1, 2, 3};
                   }),
                   ROMFACE_ERROR_INVALID_VALUE, "markers[3].maxx", {"did you mean \"max\"?"});
  }
  SECTION("rest missing") {
    expect_failure(with([](json& d) { d["markers"][3].erase("rest"); }),
                   ROMFACE_ERROR_MISSING_FIELD, "markers[3].rest", {"\"rest\""});
  }
  SECTION("min missing") {
    expect_failure(with([](json& d) { d["markers"][3].erase("min"); }), ROMFACE_ERROR_MISSING_FIELD,
                   "markers[3].min", {"\"min\""});
  }
  SECTION("max missing") {
    expect_failure(with([](json& d) { d["markers"][3].erase("max"); }), ROMFACE_ERROR_MISSING_FIELD,
                   "markers[3].max", {"\"max\""});
  }
  SECTION("rest a string") {
    expect_failure(with([](json& d) { d["markers"][0]["rest"] = "0 0 0"; }),
                   ROMFACE_ERROR_WRONG_TYPE, "markers[0].rest",
                   {"expected an array of 3 numbers, found a string"});
  }
  SECTION("rest with 2 numbers") {
    expect_failure(with([](json& d) {
                     d["markers"][0]["rest"] = {0, 0};
                   }),
                   ROMFACE_ERROR_WRONG_TYPE, "markers[0].rest",
                   {"expected an array of 3 numbers, found an array of 2 elements"});
  }
  SECTION("a coordinate not a number") {
    expect_failure(with([](json& d) { d["markers"][0]["min"][1] = "-1"; }),
                   ROMFACE_ERROR_WRONG_TYPE, "markers[0].min[1]",
                   {"expected a number, found a string"});
  }
  SECTION("a coordinate null") {
    expect_failure(with([](json& d) { d["markers"][6]["max"][2] = nullptr; }),
                   ROMFACE_ERROR_WRONG_TYPE, "markers[6].max[2]",
                   {"expected a number, found null"});
  }
  SECTION("min greater than max") {
    expect_failure(with([](json& d) {
                     d["markers"][3]["min"][1] = -8.5;
                     d["markers"][3]["max"][1] = -9.25;
                   }),
                   ROMFACE_ERROR_MIN_GREATER_THAN_MAX, "markers[3].min[1]",
                   {"\"Chin\"", "-8.5", "-9.25"});
  }
  SECTION("rest outside its limits") {
    expect_failure(with([](json& d) { d["markers"][2]["rest"][0] = 1.5; }),
                   ROMFACE_ERROR_REST_OUTSIDE_LIMITS, "markers[2].rest[0]",
                   {"\"C\"", "1.5", "[-1, 1]"});
  }
  SECTION("min == rest == max is fine (a locked axis)") {
    json doc = with([](json& d) {
      d["markers"][0]["min"][0] = 0;
      d["markers"][0]["max"][0] = 0;
    });
    Loaded loaded{};
    load_text(doc.dump(), loaded);
    CHECK(loaded.code == ROMFACE_OK);
  }
}

// ---- stabilisation
// -------------------------------------------------------------------------------

TEST_CASE("profile: stabilisation", "[profile]") {
  SECTION("not an object") {
    expect_failure(with([](json& d) {
                     d["stabilisation"] = {"A", "B", "C"};
                   }),
                   ROMFACE_ERROR_WRONG_TYPE, "stabilisation", {"expected an object"});
  }
  SECTION("markers missing") {
    expect_failure(with([](json& d) { d["stabilisation"].erase("markers"); }),
                   ROMFACE_ERROR_MISSING_FIELD, "stabilisation.markers", {"\"markers\""});
  }
  SECTION("fewer than 3 markers") {
    expect_failure(with([](json& d) {
                     d["stabilisation"]["markers"] = {"A", "B"};
                   }),
                   ROMFACE_ERROR_INVALID_VALUE, "stabilisation.markers", {"at least 3", "found 2"});
  }
  SECTION("a marker not in the profile, with a suggestion") {
    expect_failure(with([](json& d) { d["stabilisation"]["markers"][2] = "Chim"; }),
                   ROMFACE_ERROR_UNKNOWN_MARKER, "stabilisation.markers[2]",
                   {"marker \"Chim\" is not in the profile", "did you mean \"Chin\"?"});
  }
  SECTION("a marker listed twice") {
    expect_failure(with([](json& d) {
                     d["stabilisation"]["markers"] = {"A", "B", "A"};
                   }),
                   ROMFACE_ERROR_DUPLICATE_NAME, "stabilisation.markers[2]",
                   {"\"A\"", "stabilisation.markers[0]"});
  }
  SECTION("a marker name not a string") {
    expect_failure(with([](json& d) { d["stabilisation"]["markers"][1] = 1; }),
                   ROMFACE_ERROR_WRONG_TYPE, "stabilisation.markers[1]", {"expected a string"});
  }
  SECTION("reference count differs") {
    expect_failure(
        with([](json& d) { d["stabilisation"]["reference"] = json::parse("[[0,0,0],[1,0,0]]"); }),
        ROMFACE_ERROR_INVALID_VALUE, "stabilisation.reference", {"2 positions", "3 markers"});
  }
  SECTION("a reference position malformed") {
    expect_failure(with([](json& d) {
                     d["stabilisation"]["reference"] = json::parse("[[0,0,0],[1,0],[0,1,0]]");
                   }),
                   ROMFACE_ERROR_WRONG_TYPE, "stabilisation.reference[1]",
                   {"expected an array of 3 numbers"});
  }
  SECTION("collinear references") {
    expect_failure(with([](json& d) {
                     d["stabilisation"]["reference"] = json::parse("[[0,0,0],[1,1,1],[2,2,2]]");
                   }),
                   ROMFACE_ERROR_DEGENERATE, "stabilisation.reference", {"collinear"});
  }
  SECTION("unknown key") {
    expect_failure(with([](json& d) { d["stabilisation"]["references"] = json::array(); }),
                   ROMFACE_ERROR_INVALID_VALUE, "stabilisation.references",
                   {"did you mean \"reference\"?"});
  }
}

// A rigid fit takes at most 64 points: the loader refuses more stable or jaw markers (the fit
// would otherwise be refused on every frame).
TEST_CASE("profile: at most 64 markers take part in a rigid fit", "[profile]") {
  // `count` extra markers P0.. on a circle (so any three of them span a plane).
  const auto with_markers = [](size_t count, const char* list) {
    return with([count, list](json& d) {
      json names = json::array();
      for (size_t i = 0; i < count; ++i) {
        const std::string name = "P" + std::to_string(i);
        const double a = 0.1 * double(i);
        const double x = 20.0 * std::cos(a), y = 20.0 * std::sin(a);
        d["markers"].push_back({{"name", name},
                                {"rest", {x, y, 0.0}},
                                {"min", {x - 1, y - 1, -1.0}},
                                {"max", {x + 1, y + 1, 1.0}}});
        names.push_back(name);
      }
      if (std::string(list) == "stabilisation")
        d["stabilisation"]["markers"] = names;
      else
        d["hierarchy"]["jaw_markers"] = names;
    });
  };
  SECTION("64 stable markers load") {
    Loaded loaded{};
    load_text(with_markers(64, "stabilisation").dump(), loaded);
    INFO(loaded.error.message);
    REQUIRE(loaded.code == ROMFACE_OK);
    CHECK(romface_profile_stable_marker_count(loaded.profile) == 64);
  }
  SECTION("65 stable markers") {
    expect_failure(with_markers(65, "stabilisation"), ROMFACE_ERROR_INVALID_VALUE,
                   "stabilisation.markers",
                   {"has 65 markers; at most 64 may take part in a rigid fit"});
  }
  SECTION("64 jaw markers load") {
    Loaded loaded{};
    load_text(with_markers(64, "hierarchy").dump(), loaded);
    INFO(loaded.error.message);
    REQUIRE(loaded.code == ROMFACE_OK);
  }
  SECTION("65 jaw markers") {
    expect_failure(with_markers(65, "hierarchy"), ROMFACE_ERROR_INVALID_VALUE,
                   "hierarchy.jaw_markers",
                   {"has 65 markers; at most 64 may take part in a rigid fit"});
  }
}

// ---- hierarchy
// -----------------------------------------------------------------------------------

TEST_CASE("profile: hierarchy", "[profile]") {
  SECTION("not an object") {
    expect_failure(with([](json& d) { d["hierarchy"] = "rigid"; }), ROMFACE_ERROR_WRONG_TYPE,
                   "hierarchy", {"expected an object"});
  }
  SECTION("method missing") {
    expect_failure(with([](json& d) { d["hierarchy"].erase("method"); }),
                   ROMFACE_ERROR_MISSING_FIELD, "hierarchy.method", {"\"method\""});
  }
  SECTION("method unknown, with a suggestion") {
    expect_failure(with([](json& d) { d["hierarchy"]["method"] = "rigd"; }),
                   ROMFACE_ERROR_INVALID_VALUE, "hierarchy.method",
                   {"method \"rigd\" is not one of rigid, thesis", "did you mean \"rigid\"?"});
  }
  SECTION("jaw_markers missing") {
    expect_failure(with([](json& d) { d["hierarchy"].erase("jaw_markers"); }),
                   ROMFACE_ERROR_MISSING_FIELD, "hierarchy.jaw_markers", {"\"jaw_markers\""});
  }
  SECTION("fewer than 3 jaw markers") {
    expect_failure(with([](json& d) {
                     d["hierarchy"]["jaw_markers"] = {"Chin", "JawL"};
                   }),
                   ROMFACE_ERROR_INVALID_VALUE, "hierarchy.jaw_markers", {"at least 3"});
  }
  SECTION("a jaw marker not in the profile") {
    expect_failure(with([](json& d) { d["hierarchy"]["jaw_markers"][1] = "JawLL"; }),
                   ROMFACE_ERROR_UNKNOWN_MARKER, "hierarchy.jaw_markers[1]",
                   {"\"JawLL\"", "did you mean \"JawL\"?"});
  }
  SECTION("a jaw marker twice") {
    expect_failure(with([](json& d) {
                     d["hierarchy"]["jaw_markers"] = {"Chin", "JawL", "Chin"};
                   }),
                   ROMFACE_ERROR_DUPLICATE_NAME, "hierarchy.jaw_markers[2]", {"\"Chin\""});
  }
  SECTION("jaw_reference count differs") {
    expect_failure(
        with([](json& d) { d["hierarchy"]["jaw_reference"] = json::parse("[[0,0,0]]"); }),
        ROMFACE_ERROR_INVALID_VALUE, "hierarchy.jaw_reference", {"1 positions", "3 markers"});
  }
  SECTION("rigid with collinear jaw references") {
    expect_failure(with([](json& d) {
                     d["hierarchy"]["jaw_reference"] = json::parse("[[0,0,0],[0,1,0],[0,2,0]]");
                   }),
                   ROMFACE_ERROR_DEGENERATE, "hierarchy.jaw_reference", {"collinear"});
  }
  SECTION("children missing") {
    expect_failure(with([](json& d) { d["hierarchy"].erase("children"); }),
                   ROMFACE_ERROR_MISSING_FIELD, "hierarchy.children", {"\"children\""});
  }
  SECTION("children empty") {
    expect_failure(with([](json& d) { d["hierarchy"]["children"] = json::array(); }),
                   ROMFACE_ERROR_INVALID_VALUE, "hierarchy.children", {"at least 1"});
  }
  SECTION("a child not in the profile") {
    expect_failure(with([](json& d) { d["hierarchy"]["children"] = {"Lipp"}; }),
                   ROMFACE_ERROR_UNKNOWN_MARKER, "hierarchy.children[0]",
                   {"\"Lipp\"", "did you mean \"Lip\"?"});
  }
  SECTION("a jaw marker as a child") {
    expect_failure(with([](json& d) {
                     d["hierarchy"]["children"] = {"Lip", "JawR"};
                   }),
                   ROMFACE_ERROR_INVALID_VALUE, "hierarchy.children[1]",
                   {"\"JawR\"", "hierarchy.jaw_markers[2]"});
  }
  SECTION("child_weights with the rigid method") {
    expect_failure(with([](json& d) { d["hierarchy"]["child_weights"] = {0.5}; }),
                   ROMFACE_ERROR_INVALID_VALUE, "hierarchy.child_weights", {"\"thesis\""});
  }
  SECTION("unknown key") {
    expect_failure(with([](json& d) { d["hierarchy"]["child"] = {"Lip"}; }),
                   ROMFACE_ERROR_INVALID_VALUE, "hierarchy.child", {"unknown key \"child\""});
  }
}

// ---- arguments, files, memory
// --------------------------------------------------------------------

TEST_CASE("profile: invalid arguments", "[profile]") {
  const std::string text = base_profile().dump();
  romface_error error;
  romface_profile* profile = reinterpret_cast<romface_profile*>(&error);
  CHECK(romface_profile_load_memory(nullptr, 10, nullptr, &profile, &error) ==
        ROMFACE_ERROR_INVALID_ARGUMENT);
  CHECK(profile == nullptr);
  CHECK(error.code == ROMFACE_ERROR_INVALID_ARGUMENT);
  CHECK(romface_profile_load_memory(text.data(), text.size(), nullptr, nullptr, &error) ==
        ROMFACE_ERROR_INVALID_ARGUMENT);
  CHECK(romface_profile_load_file(nullptr, nullptr, &profile, nullptr) ==
        ROMFACE_ERROR_INVALID_ARGUMENT);
  CHECK(romface_profile_load_file(kFixture.c_str(), nullptr, nullptr, nullptr) ==
        ROMFACE_ERROR_INVALID_ARGUMENT);
  // A NULL error is fine, on failure and on success.
  CHECK(romface_profile_load_memory("{", 1, nullptr, &profile, nullptr) ==
        ROMFACE_ERROR_JSON_SYNTAX);
  REQUIRE(romface_profile_load_memory(text.data(), text.size(), nullptr, &profile, nullptr) ==
          ROMFACE_OK);
  romface_profile_destroy(profile);
}

TEST_CASE("profile: an unreadable file is an IO error naming the path and the reason",
          "[profile]") {
  const std::string path = std::string(ROMFACE_TEST_TMP_DIR) + "/no_such_dir/actor.profile.json";
  romface_profile* profile = nullptr;
  romface_error error;
  CHECK(romface_profile_load_file(path.c_str(), nullptr, &profile, &error) == ROMFACE_ERROR_IO);
  CHECK(profile == nullptr);
  const std::string message = error.message;
  INFO(message);
  CHECK(message.find(path) != std::string::npos);
  CHECK(message.find("No such file") != std::string::npos);
}

TEST_CASE("profile: load_file messages name the path", "[profile]") {
  const std::string path = std::string(ROMFACE_TEST_TMP_DIR) + "/bad_units.profile.json";
  {
    std::ofstream out(path, std::ios::binary);
    out << with([](json& d) { d["units"] = "inches"; }).dump(2);
  }
  romface_profile* profile = nullptr;
  romface_error error;
  CHECK(romface_profile_load_file(path.c_str(), nullptr, &profile, &error) ==
        ROMFACE_ERROR_INVALID_VALUE);
  CHECK(std::string(error.message).rfind(path + ": units: units \"inches\"", 0) == 0);
}

TEST_CASE("profile: load_memory names the source, or <memory>", "[profile]") {
  const std::string text = with([](json& d) { d["units"] = "mmm"; }).dump();
  romface_profile* profile = nullptr;
  romface_error error;
  romface_load_desc desc{};
  desc.source_name = "studio/actor_a.json";
  CHECK(romface_profile_load_memory(text.data(), text.size(), &desc, &profile, &error) ==
        ROMFACE_ERROR_INVALID_VALUE);
  CHECK(std::string(error.message).rfind("studio/actor_a.json: units: ", 0) == 0);
  CHECK(romface_profile_load_memory(text.data(), text.size(), nullptr, &profile, &error) ==
        ROMFACE_ERROR_INVALID_VALUE);
  CHECK(std::string(error.message).rfind("<memory>: units: ", 0) == 0);
}

TEST_CASE("profile: one allocation through the user allocator, freed on destroy", "[profile]") {
  Counter counter;
  romface_load_desc desc{};
  desc.allocator = counter.allocator();
  romface_profile* profile = nullptr;
  REQUIRE(romface_profile_load_file(kFixture.c_str(), &desc, &profile, nullptr) == ROMFACE_OK);
  CHECK(counter.allocations == 1);
  CHECK(counter.frees == 0);
  CHECK(counter.bytes == profile->memory_size);
  // Names and arrays live inside the block.
  const char* begin = reinterpret_cast<const char*>(profile);
  const char* end = begin + profile->memory_size;
  const char* name = romface_profile_marker_name(profile, 36);
  CHECK((name >= begin && name < end));
  CHECK((reinterpret_cast<const char*>(profile->stable_reference) >= begin &&
         reinterpret_cast<const char*>(profile->stable_reference) < end));
  romface_profile_destroy(profile);
  CHECK(counter.allocations == 1);
  CHECK(counter.frees == 1);

  SECTION("a failed load allocates nothing") {
    Counter failing;
    desc.allocator.user_data = &failing;
    const std::string text = with([](json& d) { d["units"] = "ft"; }).dump();
    CHECK(romface_profile_load_memory(text.data(), text.size(), &desc, &profile, nullptr) ==
          ROMFACE_ERROR_INVALID_VALUE);
    CHECK(failing.allocations == 0);
  }
  SECTION("an allocator that refuses: out of memory") {
    Counter refusing;
    refusing.refuse = true;
    desc.allocator.user_data = &refusing;
    romface_error error;
    CHECK(romface_profile_load_file(kFixture.c_str(), &desc, &profile, &error) ==
          ROMFACE_ERROR_OUT_OF_MEMORY);
    CHECK(profile == nullptr);
    CHECK(error.code == ROMFACE_ERROR_OUT_OF_MEMORY);
  }
}

TEST_CASE("profile: a file truncated anywhere fails cleanly", "[profile]") {
  const std::string text = read_text(kFixture);
  const size_t end = text.rfind('}');
  REQUIRE(end != std::string::npos);
  size_t failures = 0;
  for (size_t length = 0; length < end; ++length) {
    const std::string cut = text.substr(0, length);  // its own buffer: reads past it are caught
    romface_profile* profile = nullptr;
    romface_error error;
    const romface_result code =
        romface_profile_load_memory(cut.data(), cut.size(), nullptr, &profile, &error);
    if (code == ROMFACE_OK) {
      FAIL_CHECK("truncated at " << length << " loaded");
      romface_profile_destroy(profile);
    } else {
      ++failures;
      if (profile != nullptr || error.code != code || error.message[0] == '\0')
        FAIL_CHECK("truncated at " << length << ": bad failure report");
    }
  }
  CHECK(failures == end);
}

TEST_CASE("profile: the JSON Schema and the loader know the same keys", "[profile][schema]") {
  const json schema = json::parse(read_text(std::string(ROMFACE_TEST_DATA_DIR) +
                                            "/../../runtime/schema/romface.profile.schema.json"));
  // For every object of the format: its properties in the schema, and where it sits in a document.
  const json& hierarchy = schema["properties"]["hierarchy"]["oneOf"][1];
  const json& stabilisation = schema["properties"]["stabilisation"]["oneOf"][1];
  const std::vector<std::pair<const json*, json::json_pointer>> objects = {
      {&schema, json::json_pointer("")},
      {&schema["$defs"]["marker"], json::json_pointer("/markers/2")},
      {&schema["properties"]["axes"], json::json_pointer("/axes")},
      {&stabilisation, json::json_pointer("/stabilisation")},
      {&hierarchy, json::json_pointer("/hierarchy")}};
  for (const auto& [object_schema, where] : objects) {
    REQUIRE(object_schema->at("additionalProperties") == false);
    for (const auto& [key, unused] : object_schema->at("properties").items()) {
      json doc = base_profile();
      if (doc[where].contains(key)) continue;  // already valid in the base document
      doc[where][key] = json::array({"not", "valid", "here"});
      Loaded loaded{};
      load_text(doc.dump(), loaded);
      INFO(where.to_string() << " key " << key << ": " << loaded.error.message);
      CHECK(loaded.code != ROMFACE_OK);
      CHECK(std::string(loaded.error.message).find("unknown key") == std::string::npos);
    }
    json doc = base_profile();
    doc[where]["not_in_the_schema"] = 1;
    Loaded loaded{};
    load_text(doc.dump(), loaded);
    CHECK(std::string(loaded.error.message).find("unknown key") != std::string::npos);
  }
}
