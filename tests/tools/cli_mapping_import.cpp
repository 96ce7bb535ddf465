// `romface mapping import`: the thesis' Appendix B text becomes a mapping equivalent to the
// hand-converted fixture (same bones, markers, drives and limits) that loads in the runtime, with
// a warning for each quirk; bad lines are data errors naming line, column and culprit; usage
// errors exit 2; an input is never overwritten.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "romface/romface.h"
#include "run_process.h"

using nlohmann::json;
using romface_test::read_text_file;
using romface_test::run_process;

namespace {

const std::string kTmp = std::string(ROMFACE_TEST_TMP_DIR) + "/cli_mapping_import." + std::to_string(getpid());  // per process: cases run in parallel
const std::string kLegacy = std::string(ROMFACE_TEST_DATA_DIR) + "/thesis/appendix_b_mapping.txt";
const std::string kFixture =
    std::string(ROMFACE_TEST_DATA_DIR) + "/fixtures/thesis_appendix_b.mapping.json";
const std::string kHeader =
    "BoneNames\tMarkerNames\tPositional\tRotational\tminX\tmaxX\tminY\tmaxY\tminZ\tmaxZ\n";

std::string temp_path(const std::string& name) {
  std::filesystem::create_directories(kTmp);
  return kTmp + "/" + name;
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  REQUIRE(out.good());
}

romface_test::ProcessResult import(const std::string& input, const std::string& output,
                                   const std::string& extra = "") {
  return run_process(std::string(ROMFACE_CLI) + " mapping import '" + input + "' -o '" + output +
                     "'" + extra);
}

// Imports `text` (a header is prepended) and expects a data error.
std::string import_error(const std::string& body) {
  const std::string input = temp_path("bad.txt"), output = temp_path("bad.mapping.json");
  std::remove(output.c_str());
  write_text(input, kHeader + body);
  const auto r = import(input, output);
  INFO(r.err);
  CHECK(r.exit_code == 1);
  CHECK_FALSE(std::filesystem::exists(output));
  return r.err;
}

bool runtime_loads(const std::string& text, std::string& message) {
  romface_mapping* mapping = nullptr;
  romface_error error{};
  const romface_result result =
      romface_mapping_load_memory(text.data(), text.size(), nullptr, &mapping, &error);
  message = error.message;
  romface_mapping_destroy(mapping);
  return result == ROMFACE_OK;
}

size_t count_of(const std::string& text, const std::string& part) {
  size_t n = 0;
  for (size_t at = text.find(part); at != std::string::npos; at = text.find(part, at + 1)) ++n;
  return n;
}

const std::string kBrow = "LBrow\tFaceRobot_LEyebrowMid\ttrue\tfalse\t0.01\t0.02\t1.6\t1.7\t0.1\t0.2\n";

}  // namespace

TEST_CASE("mapping import: --help exits 0 and describes the legacy format") {
  const auto r = run_process(std::string(ROMFACE_CLI) + " mapping import --help");
  CHECK(r.exit_code == 0);
  CHECK(r.out.find("BoneNames MarkerNames Positional Rotational") != std::string::npos);
  CHECK(r.out.find("--output") != std::string::npos);
}

TEST_CASE("mapping import: Appendix B gives the fixture's mapping, which loads in the runtime") {
  const std::string output = temp_path("appendix_b.mapping.json");
  std::remove(output.c_str());
  const auto r = import(kLegacy, output);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const std::string text = read_text_file(output);
  std::string message;
  CHECK(runtime_loads(text, message));
  INFO(message);

  const json imported = json::parse(text), fixture = json::parse(read_text_file(kFixture));
  CHECK(imported["format"] == "romface.mapping");
  CHECK(imported["version"] == 1);
  CHECK(imported["limits_space"] == fixture["limits_space"]);
  CHECK(imported["method"] == fixture["method"]);
  CHECK(imported["capture_to_model"] == fixture["capture_to_model"]);
  REQUIRE(imported["bones"].size() == fixture["bones"].size());
  for (size_t i = 0; i < fixture["bones"].size(); ++i) {
    const json& a = imported["bones"][i];
    const json& b = fixture["bones"][i];
    INFO("bone " << i << " " << b["bone"]);
    CHECK(a["bone"] == b["bone"]);
    CHECK(a["marker"] == b["marker"]);
    CHECK(a["drive"] == b["drive"]);
    CHECK(a.contains("limits") == b.contains("limits"));
    if (b.contains("limits"))
      for (const char* key : {"min", "max"})
        for (size_t axis = 0; axis < 3; ++axis)
          CHECK(a["limits"][key][axis].get<double>() == b["limits"][key][axis].get<double>());
    CHECK(a.contains("rotation") == b.contains("rotation"));
    if (b.contains("rotation")) CHECK(a["rotation"] == b["rotation"]);
  }
  CHECK(r.out.find("21 bones") != std::string::npos);
}

TEST_CASE("mapping import: warns about each quirk of the thesis' data") {
  const std::string output = temp_path("quirks.mapping.json");
  const auto r = import(kLegacy, output);
  REQUIRE(r.exit_code == 0);
  INFO(r.err);
  // The rotational RInnerEyebrow whose mirror is positional.
  CHECK(r.err.find("appendix_b_mapping.txt:3: bone \"RInnerEyebrow\": marked rotational but its "
                   "mirror \"LInnerEyebrow\" (line 7) is positional: imported as positional") !=
        std::string::npos);
  // Locked axes, per bone and axis: x and z of the four eyelids, z of MMiddleEyebrow and MNose.
  CHECK(count_of(r.err, "is locked (min == max") == 10);
  CHECK(r.err.find("bone \"REyeBlinkBottom\": axis x is locked (min == max == -0.0341108)") !=
        std::string::npos);
  CHECK(r.err.find("bone \"MNose\": axis z is locked") != std::string::npos);
  // The all-zero jaw.
  CHECK(r.err.find(":14: bone \"MJaw\": rotational with all limits zero") != std::string::npos);
  CHECK(r.err.find("set its angle limits") != std::string::npos);
  // The converted bones say so in the file.
  const json imported = json::parse(read_text_file(output));
  CHECK(imported["bones"][1].contains("_comment"));
  CHECK(imported["bones"][12].contains("_comment"));
}

TEST_CASE("mapping import: a rotational bone without a positional mirror keeps a rotation") {
  const std::string input = temp_path("lonely.txt"), output = temp_path("lonely.mapping.json");
  write_text(input, kHeader + "MBrow\tFaceRobot_NoseBridge\tfalse\ttrue\t0.01\t0.02\t1.6\t1.7\t0.1\t0.2\n" +
                        "RBrow\tFaceRobot_REyebrowMid\tfalse\ttrue\t-0.02\t-0.01\t1.6\t1.7\t0.1\t0.2\n" +
                        "LBrow\tFaceRobot_LEyebrowMid\tfalse\ttrue\t0.01\t0.02\t1.6\t1.7\t0.1\t0.2\n");
  const auto r = import(input, output);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const json m = json::parse(read_text_file(output));
  for (size_t i = 0; i < 3; ++i) {
    CHECK(m["bones"][i]["drive"] == "rotation");
    CHECK_FALSE(m["bones"][i].contains("limits"));
  }
  CHECK(count_of(r.err, "its limits were dropped") == 3);
  std::string message;
  CHECK(runtime_loads(read_text_file(output), message));
}

TEST_CASE("mapping import: mirrors are found by L/R prefix, .L/.R suffix and Left/Right") {
  const std::string input = temp_path("mirrors.txt"), output = temp_path("mirrors.mapping.json");
  write_text(input,
             "oris03.L\tA\ttrue\tfalse\t0.01\t0.02\t1.6\t1.7\t0.1\t0.2\n"
             "oris03.R\tB\tfalse\ttrue\t-0.02\t-0.01\t1.6\t1.7\t0.1\t0.2\n"
             "LeftCheek\tC\ttrue\tfalse\t0.01\t0.02\t1.6\t1.7\t0.1\t0.2\n"
             "RightCheek\tD\tfalse\ttrue\t-0.02\t-0.01\t1.6\t1.7\t0.1\t0.2\n");
  const auto r = import(input, output);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const json m = json::parse(read_text_file(output));
  CHECK(m["bones"][1]["drive"] == "position");
  CHECK(m["bones"][3]["drive"] == "position");
  CHECK(r.err.find("\"oris03.R\": marked rotational but its mirror \"oris03.L\"") != std::string::npos);
  CHECK(r.err.find("\"RightCheek\": marked rotational but its mirror \"LeftCheek\"") != std::string::npos);
}

TEST_CASE("mapping import: spaces instead of tabs, CRLF and trailing tabs are read") {
  const std::string input = temp_path("variants.txt"), output = temp_path("variants.mapping.json");
  write_text(input, "BoneNames MarkerNames Positional Rotational minX maxX minY maxY minZ maxZ\r\n"
                    "LBrow  FaceRobot_LEyebrowMid true false 0.01 0.02 1.6 1.7 0.1 0.2\r\n"
                    "\r\n"
                    "RBrow\tFaceRobot_REyebrowMid\ttrue\tfalse\t-0.02\t-0.01\t1.6\t1.7\t0.1\t0.2\t\t\r\n");
  const auto r = import(input, output);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const json m = json::parse(read_text_file(output));
  REQUIRE(m["bones"].size() == 2);
  CHECK(m["bones"][1]["limits"]["min"][0].get<double>() == -0.02);
}

TEST_CASE("mapping import: bad lines are data errors with line, column and culprit") {
  SECTION("wrong field count") {
    const std::string err = import_error(kBrow + "RBrow\tFaceRobot_REyebrowMid\ttrue\tfalse\t0.01\t0.02\t1.6\t1.7\t0.1\n");
    CHECK(err.find("bad.txt:3:") != std::string::npos);
    CHECK(err.find("expected 10 tab-separated fields") != std::string::npos);
    CHECK(err.find("found 9 (bone \"RBrow\")") != std::string::npos);
  }
  SECTION("too many fields point at the first extra one") {
    const std::string err = import_error("A\tM\ttrue\tfalse\t0\t1\t0\t1\t0\t1\textra\n");
    CHECK(err.find("bad.txt:2:28: expected 10") != std::string::npos);
  }
  SECTION("non-numeric limit") {
    const std::string err = import_error("A\tM\ttrue\tfalse\t0\t1\tabc\t1\t0\t1\n");
    CHECK(err.find("bad.txt:2:20: minY of bone \"A\" is \"abc\": not a number") != std::string::npos);
  }
  SECTION("non-finite limit") {
    const std::string err = import_error("A\tM\ttrue\tfalse\t0\t1e999\t0\t1\t0\t1\n");
    CHECK(err.find("bad.txt:2:18: maxX of bone \"A\" is \"1e999\": not a finite number") != std::string::npos);
  }
  SECTION("min > max") {
    const std::string err = import_error("A\tM\ttrue\tfalse\t0\t1\t0\t1\t0.5\t0.2\n");
    CHECK(err.find("bad.txt:2:24: bone \"A\": minZ 0.5 is greater than maxZ 0.2") != std::string::npos);
  }
  SECTION("true/true") {
    const std::string err = import_error("A\tM\ttrue\ttrue\t0\t1\t0\t1\t0\t1\n");
    CHECK(err.find("bad.txt:2:5: bone \"A\" has Positional true and Rotational true: exactly one "
                   "must be true") != std::string::npos);
  }
  SECTION("false/false") {
    const std::string err = import_error("A\tM\tfalse\tfalse\t0\t1\t0\t1\t0\t1\n");
    CHECK(err.find("bad.txt:2:5: bone \"A\" has Positional false and Rotational false") != std::string::npos);
  }
  SECTION("a flag that is not a boolean") {
    const std::string err = import_error("A\tM\tyes\tfalse\t0\t1\t0\t1\t0\t1\n");
    CHECK(err.find("bad.txt:2:5: Positional of bone \"A\" is \"yes\": expected true or false") != std::string::npos);
  }
  SECTION("a bone listed twice") {
    const std::string err = import_error(kBrow + kBrow);
    CHECK(err.find("bad.txt:3:1: bone \"LBrow\" is listed twice (also on line 2)") != std::string::npos);
  }
  SECTION("no bones") {
    const std::string err = import_error("");
    CHECK(err.find("bad.txt: no bone lines") != std::string::npos);
  }
}

TEST_CASE("mapping import: usage errors exit 2, inputs are never overwritten") {
  SECTION("missing -o") {
    const auto r = run_process(std::string(ROMFACE_CLI) + " mapping import '" + kLegacy + "'");
    CHECK(r.exit_code == 2);
  }
  SECTION("unknown flag") {
    const auto r = import(kLegacy, temp_path("x.json"), " --bogus");
    CHECK(r.exit_code == 2);
  }
  SECTION("unknown method") {
    const auto r = import(kLegacy, temp_path("x.json"), " --method romm");
    CHECK(r.exit_code == 2);
  }
  SECTION("output is the input") {
    const std::string input = temp_path("same.txt");
    write_text(input, kHeader + kBrow);
    const auto r = import(input, input);
    CHECK(r.exit_code == 2);
    CHECK(r.err.find("refusing to overwrite") != std::string::npos);
    CHECK(read_text_file(input) == kHeader + kBrow);
  }
  SECTION("a missing input is a data error") {
    const auto r = import(temp_path("does_not_exist.txt"), temp_path("x.json"));
    CHECK(r.exit_code == 1);
    CHECK(r.err.find("does_not_exist.txt: cannot read") != std::string::npos);
  }
}
