// `romface mapping suggest` on the bundled AnimFace profile and MakeHuman head: the suggestion
// passes `mapping check`, bakes the jaw take with the jaw opening as the chin drops, agrees with
// the hand-made mapping on most of its 21 (bone, marker) pairs, says why per bone, is the same
// every run; bad options name the culprit.
#include <catch2/catch.hpp>

#include <cmath>
#include <map>
#include <set>
#include <string>
#include <utility>

#include <nlohmann/json.hpp>

#include "gltf_model.h"
#include "run_process.h"
#include "sample_data.h"
#include "temp_dir.h"

using nlohmann::json;
using romface_test::kSampleJawTrc;
using romface_test::kSampleMapping;
using romface_test::kSampleModel;
using romface_test::kSampleProfile;
using romface_test::read_text_file;
using romface_test::run_process;
using romface_test::shell_quote;

namespace {

const romface_test::TempDir kTmp("cli_mapping_suggest");

std::string suggest_command(const std::string& out, const std::string& extra = "") {
  return std::string(ROMFACE_CLI) + " mapping suggest --model " + shell_quote(kSampleModel) +
         " --profile " + shell_quote(kSampleProfile) + " -o " + shell_quote(out) + " " + extra;
}

struct Suggested {
  std::string path = kTmp.file("suggested.json");
  romface_test::ProcessResult result;
  json mapping;
  Suggested() {
    result = run_process(suggest_command(path));
    if (result.exit_code == 0) mapping = json::parse(read_text_file(path));
  }
};

const Suggested& suggested() {
  static const Suggested s;
  return s;
}

std::set<std::pair<std::string, std::string>> pairs_of(const json& mapping) {
  std::set<std::pair<std::string, std::string>> pairs;
  for (const json& bone : mapping.at("bones"))
    pairs.insert({bone.at("bone").get<std::string>(), bone.at("marker").get<std::string>()});
  return pairs;
}

}  // namespace

TEST_CASE("mapping suggest: the suggestion passes mapping check with the model and profile",
          "[mapping][suggest]") {
  const Suggested& s = suggested();
  INFO(s.result.out << s.result.err);
  REQUIRE(s.result.exit_code == 0);
  CHECK(s.result.out.find("mapping check: 0 errors") != std::string::npos);
  const auto check = run_process(std::string(ROMFACE_CLI) + " mapping check " +
                                 shell_quote(s.path) + " --model " + shell_quote(kSampleModel) +
                                 " --profile " + shell_quote(kSampleProfile));
  INFO(check.out << check.err);
  CHECK(check.exit_code == 0);
  CHECK(check.out.find(": 0 errors") != std::string::npos);
}

TEST_CASE("mapping suggest: the jaw is rotational, driven by the chin, and opens in the bake",
          "[mapping][suggest]") {
  const Suggested& s = suggested();
  REQUIRE(s.result.exit_code == 0);
  const json& jaw = s.mapping.at("bones").at(0);
  CHECK(jaw.at("bone") == "jaw");
  CHECK(jaw.at("drive") == "rotation");
  CHECK(jaw.at("marker") == "Chin");  // the profile's first jaw marker
  const json& channel = jaw.at("rotation").at(0);
  CHECK(channel.at("axis") == "x");
  CHECK(channel.at("driver") == "-y");
  // From the chin's range (about 28 mm down, 3.5 mm up over a ~100 mm lever): near the hand-made
  // mapping's -3 and 14 degrees.
  CHECK(channel.at("min_deg").get<double>() == Approx(-2.1).margin(1.5));
  CHECK(channel.at("max_deg").get<double>() == Approx(15.6).margin(3.0));

  const std::string glb = kTmp.file("suggested.glb");
  const auto bake = run_process(std::string(ROMFACE_CLI) + " bake " + shell_quote(kSampleJawTrc) +
                                " --profile " + shell_quote(kSampleProfile) + " --mapping " +
                                shell_quote(s.path) + " --model " + shell_quote(kSampleModel) +
                                " -o " + shell_quote(glb));
  INFO(bake.out << bake.err);
  REQUIRE(bake.exit_code == 0);
  romface_gltf::GltfModel model;
  std::string error;
  REQUIRE(romface_gltf::load_gltf_model(glb, model, error));
  REQUIRE(model.animations.size() == 1);
  double widest = 0.0;
  for (const romface_gltf::AnimationChannel& c : model.animations[0].channels) {
    if (model.nodes[size_t(c.target_node)].name != "jaw") continue;
    REQUIRE(c.path == romface_gltf::AnimationPath::rotation);
    for (size_t k = 0; k < c.times.size(); ++k)
      widest = std::max(widest, 2.0 * std::atan2(double(c.values[k * 4]),
                                                 double(c.values[k * 4 + 3])) *
                                    180.0 / M_PI);
  }
  CHECK(widest > 7.0);  // the jaw take opens the mouth wide
}

TEST_CASE("mapping suggest: most of the hand-made mapping's 21 pairs are proposed",
          "[mapping][suggest]") {
  const Suggested& s = suggested();
  REQUIRE(s.result.exit_code == 0);
  const auto hand = pairs_of(json::parse(read_text_file(kSampleMapping)));
  REQUIRE(hand.size() == 21);
  const auto proposed = pairs_of(s.mapping);
  size_t agreed = 0;
  std::string differences;
  for (const auto& pair : hand) {
    if (proposed.count(pair)) ++agreed;
    else differences += " " + pair.first + "<-" + pair.second;
  }
  INFO("agreed " << agreed << " of 21; hand-made pairs not proposed:" << differences);
  CHECK(agreed >= 14);  // measured: 14 (the mouth corners and the outer brows differ)
  // No bone twice, no marker twice, no stable marker (NoseTop, NoseHead, Leye/Reye_Inside).
  std::set<std::string> bones, markers;
  for (const json& bone : s.mapping.at("bones")) {
    CHECK(bones.insert(bone.at("bone").get<std::string>()).second);
    CHECK(markers.insert(bone.at("marker").get<std::string>()).second);
    CHECK(bone.at("_comment").get<std::string>().rfind("Suggested: ", 0) == 0);
  }
  for (const char* stable : {"NoseTop", "NoseHead", "Leye_Inside", "Reye_Inside"})
    CHECK(markers.count(stable) == 0);
  CHECK(s.result.out.find("undriven: NoseTop: a stable marker") != std::string::npos);
  // Nothing the built-in list keeps off the face's skin.
  for (const std::string& bone : bones) {
    CHECK(bone.find("eye") == std::string::npos);
    CHECK(bone.find("tongue") == std::string::npos);
    CHECK(bone.find("neck") == std::string::npos);
    CHECK(bone != "head");
  }
}

TEST_CASE("mapping suggest: the same inputs give the same bytes, and --exclude is kept",
          "[mapping][suggest]") {
  const Suggested& s = suggested();
  REQUIRE(s.result.exit_code == 0);
  const std::string again = kTmp.file("again.json");
  REQUIRE(run_process(suggest_command(again)).exit_code == 0);
  CHECK(read_text_file(again) == read_text_file(s.path));
  const std::string without = kTmp.file("without.json");
  const auto r = run_process(suggest_command(without, "--exclude oris01,jaw"));
  INFO(r.out << r.err);
  REQUIRE(r.exit_code == 0);
  for (const auto& pair : pairs_of(json::parse(read_text_file(without)))) {
    CHECK(pair.first != "oris01");
    CHECK(pair.first != "jaw");
  }
  // A small --max-distance drives fewer bones, each within it.
  const std::string near = kTmp.file("near.json");
  REQUIRE(run_process(suggest_command(near, "--max-distance 8")).exit_code == 0);
  const json close = json::parse(read_text_file(near));
  CHECK(close.at("bones").size() < s.mapping.at("bones").size());
}

TEST_CASE("mapping suggest: bad options and inputs name the culprit", "[mapping][suggest]") {
  const std::string out = kTmp.file("never.json");
  struct Case {
    std::string extra;
    int exit_code;
    std::string message;
  };
  for (const Case& c : {
           Case{"--axes x,y", 2, "--axes \"x,y\": expected three names, X,Y,Z"},
           Case{"--axes x,x,z", 2, "--axes: capture axis x is named twice"},
           Case{"--axes x,y,w", 2, "--axes: \"w\" is not a signed axis name"},
           Case{"--exclude jwa", 2, "--exclude: the model has no bone \"jwa\""},
           Case{"--max-distance 0", 2, "--max-distance"},
       }) {
    INFO(c.extra);
    const auto r = run_process(suggest_command(out, c.extra));
    CHECK(r.exit_code == c.exit_code);
    CHECK(r.err.find(c.message) != std::string::npos);
    CHECK_FALSE(std::ifstream(out).good());  // nothing written
  }
  const auto missing = run_process(std::string(ROMFACE_CLI) + " mapping suggest --model " +
                                   shell_quote(kSampleModel) + " --profile nope.json -o " +
                                   shell_quote(out));
  CHECK(missing.exit_code == 1);
  CHECK(missing.err.find("nope.json") != std::string::npos);
}
