// `romface mapping check`: every problem of a mapping is listed with its JSON path and severity
// (not just the first), in the runtime's words with its "did you mean" suggestions; --json gives
// the same as one object; with no error the runtime loads the mapping and, with --profile, binds
// it to the model's skeleton; exit 1 on any error, 0 otherwise, 2 on usage errors.
#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "gltf_model.h"
#include "romface/romface.h"
#include "run_process.h"
#include "runtime_skeleton.h"
#include "sample_data.h"

using nlohmann::json;
using romface_test::read_text_file;
using romface_test::run_process;
using romface_test::kSampleMapping;
using romface_test::kSampleModel;
using romface_test::kSampleProfile;

namespace {

const std::string kCases = std::string(ROMFACE_TEST_DATA_DIR) + "/mapping-cases/";
const std::string kProfile = std::string(ROMFACE_TEST_DATA_DIR) + "/fixtures/facerobot.profile.json";
const std::string kTmp = std::string(ROMFACE_TEST_TMP_DIR) + "/cli_mapping_check." + std::to_string(getpid());  // per process: cases run in parallel

romface_test::ProcessResult check(const std::string& mapping, const std::string& extra = "") {
  return run_process(std::string(ROMFACE_CLI) + " mapping check '" + mapping + "' --model '" +
                     kSampleModel + "'" + extra);
}

romface_test::ProcessResult check_case(const std::string& name, const std::string& extra = "") {
  return check(kCases + name, extra);
}

bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

size_t count_of(const std::string& text, const std::string& part) {
  size_t n = 0;
  for (size_t at = text.find(part); at != std::string::npos; at = text.find(part, at + 1)) ++n;
  return n;
}

// A line of `text` that starts with `prefix` and contains `part`.
bool has_line(const std::string& text, const std::string& prefix, const std::string& part) {
  size_t start = 0;
  while (start < text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    const std::string line = text.substr(start, end - start);
    if (line.rfind(prefix, 0) == 0 && line.find(part) != std::string::npos) return true;
    start = end + 1;
  }
  return false;
}

struct Expected {
  const char* severity;
  const char* path;
  const char* message_part;
};

}  // namespace

TEST_CASE("mapping check: --help exits 0 and lists what is checked") {
  const auto r = run_process(std::string(ROMFACE_CLI) + " mapping check --help");
  CHECK(r.exit_code == 0);
  CHECK(has(r.out, "--profile"));
  CHECK(has(r.out, "--json"));
  CHECK(has(r.out, "locked axes"));
  CHECK(has(r.out, "driven bones that move no skin"));
  CHECK(has(r.out, "more than 12 mm from its weighted centre"));
}

TEST_CASE("mapping check: a valid mapping passes, and passes the runtime with the profile") {
  const std::string good = kCases + "makehuman_good.mapping.json";
  SECTION("with the profile: loaded and bound") {
    const auto r = check(good, " --profile '" + kProfile + "'");
    INFO(r.out << r.err);
    CHECK(r.exit_code == 0);
    CHECK(has(r.out, "0 errors, 2 warnings, 1 info; loads in the runtime and binds to the skeleton"));
    CHECK(has(r.out, "warning: " + good + ": bones[4].limits.min[0]: bone \"orbicularis03.L\": "
                     "axis x is locked (min == max == 0)"));
    CHECK(has(r.out, "warning: " + good + ": bones[4].limits.min[2]:"));
    CHECK(has(r.out, "info: " + good + ": bones[2].marker: marker \"FaceRobot_LipUpper\" drives 2 "
                     "bones (bones[2], bones[3])"));
  }
  SECTION("without the profile: loaded") {
    const auto r = check(good);
    INFO(r.out << r.err);
    CHECK(r.exit_code == 0);
    CHECK(has(r.out, "loads in the runtime (give --profile"));
  }
  SECTION("--verbose lists the model's bones the mapping does not drive") {
    const auto r = check(good, " --verbose");
    CHECK(r.exit_code == 0);
    CHECK(count_of(r.out, "is not driven by the mapping") == 63 - 5);
    CHECK(has(r.out, "info: " + good + ": bones: model bone \"tongue00\" is not driven by the mapping"));
  }
  SECTION("a rotation and position bone (drive both) binds too") {
    const auto r = check_case("both_drive.mapping.json", " --profile '" + kProfile + "'");
    INFO(r.out);
    CHECK(r.exit_code == 0);
    CHECK(has(r.out, "binds to the skeleton"));
  }
}

TEST_CASE("mapping check: every problem is listed with its path, severity and culprit") {
  const std::vector<Expected> expected = {
      {"error", "limit_space", "unknown key \"limit_space\" (did you mean \"limits_space\"?)"},
      {"error", "bones[0].bone", "bone \"jw\" is not in the skeleton (did you mean \"jaw\"?)"},
      {"error", "bones[0].rotation[0].max_deg", "bone \"jw\": rotation about \"x\" has no angle limits (min_deg == max_deg == 0)"},
      {"error", "bones[1].marker", "marker \"FaceRobot_LipLowr\" is not in the profile (did you mean \"FaceRobot_LipLower\"?)"},
      {"error", "bones[1].limits.min[0]", "bone \"oris01\": local limits x [0.001, 0.004] exclude the rest offset 0"},
      {"error", "bones[2].limits.min[1]", "bone \"oris05\" rests at y = 0.675020025 (model space), outside its limits [0.680000007, 0.689999998]"},
      {"error", "bones[3].bone", "bone \"oris01\" is already driven by bones[1]"},
      {"error", "bones[3].limits.maxx", "unknown key \"maxx\" (did you mean \"max\"?)"},
      {"error", "bones[3].limits.max", "required field \"max\" is missing"},
      {"error", "bones[4].limits.min[1]", "bone \"oris03.L\": min y 0.005 is greater than max y 0.004"},
      {"error", "bones[4].gain", "gain -1 is negative"},
      {"warning", "bones[3].marker", "bone \"oris01\": marker \"FaceRobot_LipUpper\" sits 21.2 mm from the centre of the skin the bone moves (far: more than 16.4 mm, that skin's RMS radius) and 8.1 mm from the skin of \"oris05\", another driven bone"},
      {"info", "bones[2].marker", "marker \"FaceRobot_LipUpper\" drives 2 bones (bones[2], bones[3])"},
  };
  const std::string file = kCases + "many_problems.mapping.json";
  SECTION("text") {
    const auto r = check(file, " --profile '" + kProfile + "'");
    INFO(r.out << r.err);
    CHECK(r.exit_code == 1);
    for (const Expected& e : expected)
      CHECK(has_line(r.out, std::string(e.severity) + ": " + file + ": " + e.path + ": ",
                     e.message_part));
    CHECK(has(r.out, "11 errors, 1 warning, 1 info"));
  }
  SECTION("--json") {
    const auto r = check(file, " --profile '" + kProfile + "' --json");
    INFO(r.out << r.err);
    CHECK(r.exit_code == 1);
    const json out = json::parse(r.out);
    CHECK(out["errors"] == 11);
    CHECK(out["warnings"] == 1);
    REQUIRE(out["problems"].size() == expected.size());
    for (const json& p : out["problems"]) {
      CHECK(p.size() == 3);
      CHECK(p.contains("severity"));
      CHECK(p.contains("path"));
      CHECK(p.contains("message"));
    }
    for (const Expected& e : expected) {
      bool found = false;
      for (const json& p : out["problems"])
        found = found || (p["severity"] == e.severity && p["path"] == e.path &&
                          has(p["message"].get<std::string>(), e.message_part));
      INFO(e.path << ": " << e.message_part);
      CHECK(found);
    }
  }
  SECTION("without --profile, marker names are not checked") {
    const auto r = check(file);
    CHECK(r.exit_code == 1);
    CHECK_FALSE(has(r.out, "is not in the profile"));
    CHECK(has(r.out, "10 errors"));
  }
}

TEST_CASE("mapping check: wrong types and values, each with its path") {
  const std::string file = kCases + "wrong_values.mapping.json";
  const auto r = check(file);
  INFO(r.out);
  CHECK(r.exit_code == 1);
  const std::vector<std::pair<const char*, const char*>> expected = {
      {"extras", "expected an object, found a number"},
      {"method", "method \"rom_thesiss\" is not one of rom, rom_thesis, displacement, direct, solve (did you mean \"rom_thesis\"?)"},
      {"capture_to_model.axes[1]", "capture axis x is already used by capture_to_model.axes[0]"},
      {"capture_to_model.scale", "scale -1 must be greater than 0"},
      {"bones[0]", "expected an object, found a string"},
      {"bones[1].drive", "drive \"rotate\" is not one of position, rotation, both"},
      {"bones[2].markers", "needs at least 1 entry, found 0"},
      {"bones[2].limits.max[2]", "expected a number, found a string"},
      {"bones[3].rotation[0].axis", "rotation axis [0, 0, 0] has no direction (zero length)"},
      {"bones[3].rotation[0].driver", "driver \"-w\" is not one of x, y, z"},
      {"bones[3].rotation[0].max_deg", "max_deg 200 is beyond +-180 degrees"},
      {"bones[4].limits.space", "space \"modle\" is not one of local, model (did you mean \"model\"?)"},
      {"bones[4].saturation.knee", "knee 1.5 must lie strictly between 0 and 1"},
      {"bones[5].rotation", "bone \"oris03.R\" has rotation channels but drive is \"position\" (use drive \"both\")"},
  };
  for (const auto& [path, message] : expected)
    CHECK(has(r.out, "error: " + file + ": " + path + ": " + message));
  CHECK(has(r.out, std::to_string(expected.size()) + " errors"));
}

TEST_CASE("mapping check: syntax, format and version errors stop the listing") {
  SECTION("JSON syntax: line and column") {
    const std::string file = kCases + "syntax_error.mapping.json";
    const auto r = check(file);
    CHECK(r.exit_code == 1);
    CHECK(has(r.out, "error: " + file + ":5:20: syntax error"));
    const json out = json::parse(check(file, " --json").out);
    CHECK(out["errors"] == 1);
  }
  SECTION("a profile is not a mapping") {
    const auto r = check_case("wrong_format.mapping.json");
    CHECK(r.exit_code == 1);
    CHECK(has(r.out, "format: format is \"romface.profile\", expected \"romface.mapping\""));
    CHECK(has(r.out, "1 error,"));
  }
  SECTION("unsupported version") {
    const auto r = check_case("wrong_version.mapping.json");
    CHECK(r.exit_code == 1);
    CHECK(has(r.out, "version: version 2 is not supported"));
  }
  SECTION("a key written twice") {
    const auto r = check_case("duplicate_key.mapping.json");
    CHECK(r.exit_code == 1);
    CHECK(has(r.out, "bones[0].bone: key \"bone\" appears twice in the same object"));
  }
}

TEST_CASE("mapping check: runtime errors are reported verbatim") {
  // A profile that does not load: the runtime's own message.
  const auto r = check(kCases + "makehuman_good.mapping.json",
                       " --profile '" + kCases + "makehuman_good.mapping.json'");
  INFO(r.out);
  CHECK(r.exit_code == 1);
  CHECK(has(r.out, "error: " + kCases + "makehuman_good.mapping.json: format: format is "
                   "\"romface.mapping\", expected \"romface.profile\""));
}

TEST_CASE("mapping check: the imported thesis mapping names its problems on the MakeHuman head") {
  std::filesystem::create_directories(kTmp);
  const std::string imported = kTmp + "/appendix_b.mapping.json";
  const auto import = run_process(std::string(ROMFACE_CLI) + " mapping import '" +
                                  std::string(ROMFACE_TEST_DATA_DIR) +
                                  "/thesis/appendix_b_mapping.txt' -o '" + imported + "'");
  REQUIRE(import.exit_code == 0);
  const auto r = check(imported, " --profile '" + kProfile + "' --json");
  CHECK(r.exit_code == 1);
  const json out = json::parse(r.out);
  // 21 bones unknown to this model, the jaw without angle limits; the locked axes warned.
  CHECK(out["errors"] == 22);
  CHECK(out["warnings"] == 10);
}

TEST_CASE("mapping check: usage and input errors") {
  SECTION("--model is required") {
    const auto r = run_process(std::string(ROMFACE_CLI) + " mapping check '" + kCases +
                               "makehuman_good.mapping.json'");
    CHECK(r.exit_code == 2);
  }
  SECTION("unknown flag") {
    CHECK(check_case("makehuman_good.mapping.json", " --bogus").exit_code == 2);
  }
  SECTION("a missing mapping file") {
    const auto r = check(kCases + "nope.json");
    CHECK(r.exit_code == 1);
    CHECK(has(r.err, "nope.json: cannot read"));
  }
  SECTION("a model that is not glTF") {
    const auto r = run_process(std::string(ROMFACE_CLI) + " mapping check '" + kCases +
                               "makehuman_good.mapping.json' --model '" + kProfile + "'");
    CHECK(r.exit_code == 1);
    CHECK(has(r.err, "facerobot.profile.json"));
  }
}

// The contact constraints cases (tests/data/mapping-cases/constraints_cases.json): the runtime
// loader and `mapping check` report each with the same path and the same words; the runtime's
// code is the one the case names (asserted in tests/runtime/test_mapping_load.cpp too).
TEST_CASE("mapping check: every invalid contact constraint is reported as the runtime reports it") {
  const json cases = json::parse(read_text_file(kCases + "constraints_cases.json"));
  std::filesystem::create_directories(kTmp);
  SECTION("the valid base passes both") {
    const std::string file = kTmp + "/constraints_base.mapping.json";
    std::ofstream(file) << cases["base"].dump(2);
    const auto r = check(file);
    INFO(r.out << r.err);
    CHECK(r.exit_code == 0);
    CHECK(has(r.out, "0 errors"));
    CHECK(has(r.out, "loads in the runtime"));
  }
  size_t index = 0;
  for (const json& c : cases["cases"]) {
    const std::string name = c["name"];
    INFO("case: " << name);
    json doc = cases["base"];
    doc["constraints"] = c["constraints"];
    const std::string text = doc.dump(2);
    // The runtime's verdict.
    romface_load_desc desc{};
    const std::string file = kTmp + "/constraints_case" + std::to_string(index++) + ".mapping.json";
    desc.source_name = file.c_str();
    romface_mapping* mapping = nullptr;
    romface_error error{};
    const romface_result code =
        romface_mapping_load_memory(text.data(), text.size(), &desc, &mapping, &error);
    romface_mapping_destroy(mapping);
    CHECK(std::string(romface_result_string(code)) != "ok");
    CHECK(std::string(error.path) == c["path"].get<std::string>());
    const std::string prefix = file + ": " + c["path"].get<std::string>() + ": ";
    REQUIRE(std::string(error.message).rfind(prefix, 0) == 0);
    const std::string runtime_words = std::string(error.message).substr(prefix.size());
    CHECK(runtime_words == c["message"].get<std::string>());
    // The checker's: exactly one problem, at the same path, in the same words.
    std::ofstream(file) << text;
    const auto r = check(file, " --json");
    INFO(r.out << r.err);
    CHECK(r.exit_code == 1);
    const json out = json::parse(r.out);
    REQUIRE(out["problems"].size() == 1);
    CHECK(out["problems"][0]["severity"] == "error");
    CHECK(out["problems"][0]["path"] == error.path);
    CHECK(out["problems"][0]["message"] == runtime_words);
  }
}

// The command takes its rules from the runtime's checker and adds only its lint; every problem
// the runtime's checker finds (here without a skeleton or profile) must be among the command's,
// at the same path and in the same words.
TEST_CASE("mapping check: every problem of the runtime's checker is among the command's") {
  size_t files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(kCases)) {
    const std::string file = entry.path().string();
    if (entry.path().extension() != ".json") continue;
    ++files;
    INFO(file);
    const std::string text = read_text_file(file);
    struct Found {
      std::string path, message, full_message;
    };
    std::vector<Found> runtime;
    romface_check_desc desc{};
    desc.source_name = file.c_str();
    romface_mapping_check_memory(
        text.data(), text.size(), &desc,
        [](void* user, const romface_problem* p) {
          static_cast<std::vector<Found>*>(user)->push_back(
              Found{p->path, p->message, p->full_message});
          return 1;
        },
        &runtime);
    const auto r = check(file, " --json");
    const json out = json::parse(r.out);
    for (const Found& f : runtime) {
      INFO("runtime: " << f.full_message);
      bool listed = false;
      for (const json& p : out["problems"])
        listed = listed || (p["severity"] == "error" && p["path"] == f.path &&
                            (p["message"] == f.message || p["message"] == f.full_message));
      CHECK(listed);
    }
  }
  CHECK(files >= 9);
}

// The command is the runtime's checker plus its own lint: with the model's skeleton and the
// profile, every problem romface_mapping_check_memory reports is listed, at the same path and in
// the same words, and what is left over is exactly the lint (advice the runtime does not refuse).
TEST_CASE("mapping check: the runtime checker's every problem verbatim and the lint besides") {
  romface_gltf::GltfModel model;
  std::string model_error;
  REQUIRE(romface_gltf::load_gltf_model(kSampleModel, model, model_error));
  const romface_gltf::RuntimeSkeleton skeleton(model);
  romface_profile* profile = nullptr;
  romface_error error{};
  REQUIRE(romface_profile_load_file(kProfile.c_str(), nullptr, &profile, &error) == ROMFACE_OK);
  struct Case {
    const char* file;
    size_t runtime_count;
    std::vector<std::vector<std::string>> lint;  // severity, path, message
  };
  const std::vector<Case> cases = {
      {"many_problems.mapping.json", 10,
       {{"error", "bones[0].rotation[0].max_deg",
         "bone \"jw\": rotation about \"x\" has no angle limits (min_deg == max_deg == 0): the "
         "bone never turns; set them (e.g. with `romface mapping limits`)"},
        {"warning", "bones[3].marker",
         "bone \"oris01\": marker \"FaceRobot_LipUpper\" sits 21.2 mm from the centre of the "
         "skin the bone moves (far: more than 16.4 mm, that skin's RMS radius) and 8.1 mm from "
         "the skin of \"oris05\", another driven bone: check which of the two bones the marker "
         "belongs to"},
        {"info", "bones[2].marker",
         "marker \"FaceRobot_LipUpper\" drives 2 bones (bones[2], bones[3])"}}},
      {"wrong_values.mapping.json", 14, {}},
      {"makehuman_good.mapping.json", 0,
       {{"warning", "bones[4].limits.min[0]",
         "bone \"orbicularis03.L\": axis x is locked (min == max == 0): the bone never moves "
         "along it"},
        {"warning", "bones[4].limits.min[2]",
         "bone \"orbicularis03.L\": axis z is locked (min == max == 0): the bone never moves "
         "along it"},
        {"info", "bones[2].marker",
         "marker \"FaceRobot_LipUpper\" drives 2 bones (bones[2], bones[3])"}}},
  };
  for (const Case& c : cases) {
    const std::string file = kCases + c.file;
    INFO(file);
    const std::string text = read_text_file(file);
    std::vector<std::vector<std::string>> runtime;
    romface_check_desc desc{};
    desc.source_name = file.c_str();
    desc.profile = profile;
    desc.skeleton = &skeleton.desc();
    romface_mapping_check_memory(
        text.data(), text.size(), &desc,
        [](void* user, const romface_problem* p) {
          static_cast<std::vector<std::vector<std::string>>*>(user)->push_back(
              {"error", p->path, p->message});
          return 1;
        },
        &runtime);
    CHECK(runtime.size() == c.runtime_count);
    const auto r = check(file, " --profile '" + kProfile + "' --json");
    INFO(r.out << r.err);
    const json out = json::parse(r.out);
    std::vector<std::vector<std::string>> listed;
    for (const json& p : out["problems"]) listed.push_back({p["severity"], p["path"], p["message"]});
    for (const auto& problem : runtime) {
      INFO("runtime: " << problem[1] << ": " << problem[2]);
      const auto at = std::find(listed.begin(), listed.end(), problem);
      REQUIRE(at != listed.end());
      listed.erase(at);
    }
    CHECK(listed == c.lint);
  }
  romface_profile_destroy(profile);
}

// The skin advice (mapping_check.h): a driven bone no vertex is weighted to, and a marker far from
// the skin its bone moves while another driven bone's is clearly nearer, the profile's rest
// markers registered onto the model as `mapping suggest` registers them. The case is the bundled
// mapping as it was (issue 24): the mouth's markers on the bones of the skin beside theirs.
TEST_CASE("mapping check --model: the old bundled mapping's swapped mouth markers and skinless brows") {
  const std::string old = kCases + "animface_swapped_mouth.mapping.json";
  const std::string check_which =
      ", another driven bone: check which of the two bones the marker belongs to";
  const std::vector<Expected> expected = {
      {"warning", "bones[5].marker",
       "bone \"oris03.L\": marker \"Mouth_Lend\" sits 20.6 mm from the centre of the skin the bone "
       "moves (far: more than 12.9 mm, that skin's RMS radius) and 7.9 mm from the skin of "
       "\"levator05.L\""},
      {"warning", "bones[6].marker",
       "bone \"oris03.R\": marker \"Mouth_Rend\" sits 24.8 mm from the centre of the skin the bone "
       "moves (far: more than 12.9 mm, that skin's RMS radius) and 12.3 mm from the skin of "
       "\"levator05.R\""},
      {"warning", "bones[7].marker",
       "bone \"levator05.L\": marker \"Mouth_UpL1\" sits 20.0 mm from the centre of the skin the "
       "bone moves (far: more than 14.6 mm, that skin's RMS radius) and 8.8 mm from the skin of "
       "\"oris03.L\""},
      {"warning", "bones[8].marker",
       "bone \"levator05.R\": marker \"Mouth_UpR1\" sits 17.7 mm from the centre of the skin the "
       "bone moves (far: more than 14.6 mm, that skin's RMS radius) and 8.6 mm from the skin of "
       "\"oris03.R\""},
      {"warning", "bones[11].bone",
       "bone \"oculi02.L\" moves no skin (no vertex of the model is weighted to it): driving it "
       "only carries the skin of the bones under it (oculi01.L)"},
      {"warning", "bones[12].bone",
       "bone \"oculi02.R\" moves no skin (no vertex of the model is weighted to it): driving it "
       "only carries the skin of the bones under it (oculi01.R)"},
  };
  SECTION("text") {
    const auto r = check(old, " --profile '" + kSampleProfile + "'");
    INFO(r.out << r.err);
    CHECK(r.exit_code == 0);
    for (const Expected& e : expected)
      CHECK(has_line(r.out, std::string(e.severity) + ": " + old + ": " + e.path + ": ",
                     e.message_part));
    CHECK(count_of(r.out, check_which) == 4);
    CHECK(has(r.out, "0 errors, 6 warnings, 0 info"));
  }
  SECTION("--json") {
    const auto r = check(old, " --profile '" + kSampleProfile + "' --json");
    INFO(r.out << r.err);
    CHECK(r.exit_code == 0);
    const json out = json::parse(r.out);
    CHECK(out["errors"] == 0);
    CHECK(out["warnings"] == 6);
    REQUIRE(out["problems"].size() == expected.size());
    for (size_t k = 0; k < expected.size(); ++k) {
      const json& p = out["problems"][k];
      INFO(p.dump());
      CHECK(p["severity"] == expected[k].severity);
      CHECK(p["path"] == expected[k].path);
      const std::string message = p["message"];
      CHECK(message.rfind(expected[k].message_part, 0) == 0);
      CHECK((k < 4 ? message.substr(message.size() - check_which.size()) == check_which : true));
    }
  }
  SECTION("without the profile the markers are not registered: the skinless bones only") {
    const auto r = check(old);
    INFO(r.out << r.err);
    CHECK(r.exit_code == 0);
    CHECK(has_line(r.out, "warning: " + old + ": bones[11].bone: ", expected[4].message_part));
    CHECK(has_line(r.out, "warning: " + old + ": bones[12].bone: ", expected[5].message_part));
    CHECK(has(r.out, "0 errors, 2 warnings, 0 info"));
  }
}

TEST_CASE("mapping check --model: the bundled mapping drives each bone from the marker on its skin") {
  const auto r = check(kSampleMapping, " --profile '" + kSampleProfile + "' --json");
  INFO(r.out << r.err);
  CHECK(r.exit_code == 0);
  const json out = json::parse(r.out);
  CHECK(out["errors"] == 0);
  // Its attachments (romface mapping attach): three markers registered more than 5 mm from the
  // head's skin (the actor's nose stands out further than the head's), nothing else.
  CHECK(out["warnings"] == 3);
  REQUIRE(out["problems"].size() == 3);
  const char* const far[] = {"NoseTop", "NoseHead", "Reye_Outside"};
  for (size_t i = 0; i < 3; ++i) {
    const std::string message = out["problems"][i]["message"].get<std::string>();
    INFO(message);
    CHECK(message.find(std::string("marker \"") + far[i] + "\" was registered") !=
          std::string::npos);
    CHECK(out["problems"][i]["path"].get<std::string>().find(".distance") != std::string::npos);
  }
}

namespace {

// A glTF of three vertices skinned to four joints: head (root) moves vertex 0 and half of 2,
// brow (under brow_root) vertex 1 and the other half of 2; brow_root and spare move none.
std::string write_synthetic_model(const std::string& folder) {
  std::filesystem::create_directories(folder);
  const float positions[3][3] = {{0.0f, 0.0f, 0.0f}, {0.01f, 0.0f, 0.0f}, {0.0f, 0.01f, 0.0f}};
  const unsigned char joints[3][4] = {{0, 0, 0, 0}, {2, 0, 0, 0}, {0, 2, 0, 0}};
  const float weights[3][4] = {{1, 0, 0, 0}, {1, 0, 0, 0}, {0.5f, 0.5f, 0, 0}};
  std::string bin(reinterpret_cast<const char*>(positions), sizeof positions);
  bin.append(reinterpret_cast<const char*>(joints), sizeof joints);
  bin.append(reinterpret_cast<const char*>(weights), sizeof weights);
  std::ofstream(folder + "/synthetic.bin", std::ios::binary) << bin;
  const json gltf = {
      {"asset", {{"version", "2.0"}}},
      {"scene", 0},
      {"scenes", {{{"nodes", {0, 1}}}}},
      {"nodes",
       {{{"name", "face"}, {"mesh", 0}, {"skin", 0}},
        {{"name", "head"}, {"children", {2, 4}}},
        {{"name", "brow_root"}, {"children", {3}}},
        {{"name", "brow"}, {"translation", {0.01, 0.0, 0.0}}},
        {{"name", "spare"}}}},
      {"skins", {{{"joints", {1, 2, 3, 4}}}}},
      {"meshes",
       {{{"primitives", {{{"attributes", {{"POSITION", 0}, {"JOINTS_0", 1}, {"WEIGHTS_0", 2}}}}}}}}},
      {"buffers", {{{"uri", "synthetic.bin"}, {"byteLength", bin.size()}}}},
      {"bufferViews",
       {{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", sizeof positions}},
        {{"buffer", 0}, {"byteOffset", sizeof positions}, {"byteLength", sizeof joints}},
        {{"buffer", 0},
         {"byteOffset", sizeof positions + sizeof joints},
         {"byteLength", sizeof weights}}}},
      {"accessors",
       {{{"bufferView", 0}, {"componentType", 5126}, {"count", 3}, {"type", "VEC3"},
         {"min", {0.0, 0.0, 0.0}}, {"max", {0.01, 0.01, 0.0}}},
        {{"bufferView", 1}, {"componentType", 5121}, {"count", 3}, {"type", "VEC4"}},
        {{"bufferView", 2}, {"componentType", 5126}, {"count", 3}, {"type", "VEC4"}}}},
  };
  const std::string path = folder + "/synthetic.gltf";
  std::ofstream(path) << gltf.dump(2);
  return path;
}

}  // namespace

TEST_CASE("mapping check --model: a driven bone that moves no skin, on a synthetic model") {
  const std::string model = write_synthetic_model(kTmp + "/synthetic");
  const std::string mapping = kTmp + "/synthetic/synthetic.mapping.json";
  const json limits = {{"min", {-0.001, -0.001, -0.001}}, {"max", {0.001, 0.001, 0.001}}};
  std::ofstream(mapping) << json{{"format", "romface.mapping"},
                                 {"version", 1},
                                 {"method", "rom"},
                                 {"limits_space", "local"},
                                 {"bones",
                                  {{{"bone", "brow"}, {"marker", "Brow"}, {"limits", limits}},
                                   {{"bone", "brow_root"}, {"marker", "BrowOut"}, {"limits", limits}},
                                   {{"bone", "spare"}, {"marker", "Spare"}, {"limits", limits}}}}}
                                .dump(2);
  const auto r = run_process(std::string(ROMFACE_CLI) + " mapping check '" + mapping +
                             "' --model '" + model + "'");
  INFO(r.out << r.err);
  CHECK(r.exit_code == 0);
  CHECK(has_line(r.out, "warning: " + mapping + ": bones[1].bone: ",
                 "bone \"brow_root\" moves no skin (no vertex of the model is weighted to it): "
                 "driving it only carries the skin of the bones under it (brow)"));
  CHECK(has_line(r.out, "warning: " + mapping + ": bones[2].bone: ",
                 "bone \"spare\" moves no skin (no vertex of the model is weighted to it): driving "
                 "it shows nothing"));
  CHECK_FALSE(has(r.out, "\"brow\" moves no skin"));
  CHECK(has(r.out, "0 errors, 2 warnings, 0 info"));
}
