// `romface mapping suggest` on the bundled AnimFace profile and MakeHuman head: the suggestion
// passes `mapping check`, bakes the jaw take with the jaw opening as the chin drops, agrees with
// the hand-made mapping on most of its 19 (bone, marker) pairs, says why per bone, is the same
// every run; bad options name the culprit.
#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>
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

// The bundled profile with its markers renamed (`renames`), or seen by a z-up capture
// (`z_up`: x stays, y is -z, z is y, as a capture whose up is z records the same face).
std::string profile_variant(const std::string& name, const std::map<std::string, std::string>& renames,
                            bool z_up) {
  json profile = json::parse(read_text_file(kSampleProfile));
  const auto up = [](const json& v) { return json::array({v[0], -v[2].get<double>(), v[1]}); };
  for (json& marker : profile.at("markers")) {
    const auto renamed = renames.find(marker.at("name").get<std::string>());
    if (renamed != renames.end()) marker["name"] = renamed->second;
    if (!z_up) continue;
    const json lo = marker.at("min"), hi = marker.at("max");
    marker["rest"] = up(marker.at("rest"));
    marker["min"] = json::array({lo[0], -hi[2].get<double>(), lo[1]});
    marker["max"] = json::array({hi[0], -lo[2].get<double>(), hi[1]});
  }
  for (json& child : profile.at("hierarchy").at("children")) {
    const auto renamed = renames.find(child.get<std::string>());
    if (renamed != renames.end()) child = renamed->second;
  }
  if (z_up) {
    for (json& v : profile.at("stabilisation").at("reference")) v = up(v);
    for (json& v : profile.at("hierarchy").at("jaw_reference")) v = up(v);
  }
  const std::string path = kTmp.file(name);
  std::ofstream(path) << profile.dump(1);
  return path;
}

// Four markers on the bones the hand-made mapping gives them.
const char* const kLandmarks =
    "--landmark Mouth_Up=oris05,Leye_Up=orbicularis03.L,Reye_Up=orbicularis03.R,Mouth_Down=oris01";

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

TEST_CASE("mapping suggest: most of the hand-made mapping's 19 pairs are proposed",
          "[mapping][suggest]") {
  const Suggested& s = suggested();
  REQUIRE(s.result.exit_code == 0);
  const auto hand = pairs_of(json::parse(read_text_file(kSampleMapping)));
  REQUIRE(hand.size() == 19);
  const auto proposed = pairs_of(s.mapping);
  size_t agreed = 0;
  std::string differences;
  for (const auto& pair : hand) {
    if (proposed.count(pair)) ++agreed;
    else differences += " " + pair.first + "<-" + pair.second;
  }
  INFO("agreed " << agreed << " of 19; hand-made pairs not proposed:" << differences);
  CHECK(agreed >= 18);  // measured: 18 (oculi01.L differs: the fit proposes Leyebrow_M)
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

TEST_CASE("mapping suggest: landmarks register a z-up capture, turn its axes and give the same bones",
          "[mapping][suggest]") {
  const std::string upright = kTmp.file("landmarks.json");
  const auto r = run_process(suggest_command(upright, kLandmarks));
  INFO(r.out << r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(r.out.find("registered onto the skin by 4 landmarks (") != std::string::npos);
  CHECK(r.out.find("mapping check: 0 errors") != std::string::npos);
  const json by_landmarks = json::parse(read_text_file(upright));
  CHECK(by_landmarks.at("capture_to_model").at("axes") == json::array({"x", "y", "z"}));
  CHECK(by_landmarks.at("_comment").get<std::string>().find(
            "registered by 4 landmarks (Mouth_Up on oris05, Leye_Up on orbicularis03.L") !=
        std::string::npos);
  // Most of the hand-made pairs, as the skin fit finds them.
  const auto hand = pairs_of(json::parse(read_text_file(kSampleMapping)));
  size_t agreed = 0;
  for (const auto& pair : pairs_of(by_landmarks)) agreed += hand.count(pair);
  CHECK(agreed >= 17);  // measured: 17, the brows' Leyebrow_M, Reyebrow_M (the skin fit: 18)

  // The same face captured z-up, the axes left at x,y,z: the landmark fit turns 90 degrees, so
  // the axes are wrong; they are turned to x,z,-y and the bones come out as from the y-up take.
  const std::string z_up = profile_variant("z_up.profile.json", {}, true);
  const std::string turned = kTmp.file("z_up.json");
  const auto t = run_process(std::string(ROMFACE_CLI) + " mapping suggest --model " +
                             shell_quote(kSampleModel) + " --profile " + shell_quote(z_up) +
                             " -o " + shell_quote(turned) + " " + kLandmarks);
  INFO(t.out << t.err);
  REQUIRE(t.exit_code == 0);
  CHECK(t.out.find("the capture's axes turned: capture_to_model.axes x,z,-y") != std::string::npos);
  const json from_z_up = json::parse(read_text_file(turned));
  CHECK(from_z_up.at("capture_to_model").at("axes") == json::array({"x", "z", "-y"}));
  CHECK(from_z_up.at("bones") == by_landmarks.at("bones"));
  CHECK(from_z_up.at("capture_to_model").at("scale") ==
        by_landmarks.at("capture_to_model").at("scale"));
  // Wrong axes given for the y-up take (a z-up guess, turned half way round, swapped): the
  // landmarks turn each back to x,y,z, with the same bones.
  for (const char* wrong : {"x,z,-y", "-x,-y,z", "z,x,y", "-z,y,x"}) {
    INFO("--axes " << wrong);
    const std::string path = kTmp.file("wrong_axes.json");
    const auto w = run_process(suggest_command(path, std::string("--axes=") + wrong + " " +
                                                         kLandmarks));
    REQUIRE(w.exit_code == 0);
    const json fixed = json::parse(read_text_file(path));
    CHECK(fixed.at("capture_to_model").at("axes") == json::array({"x", "y", "z"}));
    CHECK(fixed.at("bones") == by_landmarks.at("bones"));
  }
  // Without landmarks the skin fit cannot turn that far: it warns.
  const auto lost = run_process(std::string(ROMFACE_CLI) + " mapping suggest --model " +
                                shell_quote(kSampleModel) + " --profile " + shell_quote(z_up) +
                                " -o " + shell_quote(kTmp.file("z_up_fit.json")));
  CHECK(lost.exit_code == 0);
  CHECK(lost.err.find("warning: the fit turned the markers") != std::string::npos);
  CHECK(lost.err.find("x,z,-y for a z-up capture") != std::string::npos);
  CHECK(r.err.find("warning: the fit turned") == std::string::npos);  // (attachments may warn)

  // Markers named as bones are landmarks without --landmark; --no-landmark-names keeps the fit.
  const std::string named = profile_variant(
      "named.profile.json",
      {{"Mouth_Up", "oris05"}, {"Leye_Up", "orbicularis03.L"}, {"Reye_Up", "orbicularis03.R"},
       {"Mouth_Down", "oris01"}},
      false);
  const auto n = run_process(std::string(ROMFACE_CLI) + " mapping suggest --model " +
                             shell_quote(kSampleModel) + " --profile " + shell_quote(named) +
                             " -o " + shell_quote(kTmp.file("named.json")));
  INFO(n.out << n.err);
  CHECK(n.exit_code == 0);
  CHECK(n.out.find("by 4 landmarks (marker names that are bone names)") != std::string::npos);
  const auto f = run_process(std::string(ROMFACE_CLI) + " mapping suggest --model " +
                             shell_quote(kSampleModel) + " --profile " + shell_quote(named) +
                             " -o " + shell_quote(kTmp.file("named_fit.json")) +
                             " --no-landmark-names");
  CHECK(f.exit_code == 0);
  CHECK(f.out.find("by a fit (") != std::string::npos);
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
           Case{"--landmark Mouth_Up", 2, "--landmark \"Mouth_Up\": expected MARKER=BONE"},
           Case{"--landmark Mouth_Up=oris05=x", 2, "expected MARKER=BONE"},
           Case{"--landmark Mouth_Upp=oris05,Leye_Up=orbicularis03.L,Reye_Up=orbicularis03.R", 2,
                "--landmark Mouth_Upp=oris05: the profile has no marker \"Mouth_Upp\" (did you "
                "mean \"Mouth_Up\"?)"},
           Case{"--landmark Mouth_Up=oris5,Leye_Up=orbicularis03.L,Reye_Up=orbicularis03.R", 2,
                "--landmark Mouth_Up=oris5: the model has no bone or node \"oris5\" (did you "
                "mean"},
           Case{"--landmark Mouth_Up=oris05,Mouth_Up=oris01,Reye_Up=orbicularis03.R", 2,
                "--landmark Mouth_Up=oris01: marker \"Mouth_Up\" is a landmark twice"},
           Case{"--landmark Mouth_Up=oris05,Leye_Up=orbicularis03.L", 2,
                "--landmark: 2 given; registering by landmarks takes 3 or more"},
           Case{std::string(kLandmarks) + " --no-fit", 2, "--landmark and --no-fit"},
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
  // Landmarks on one line: three markers moved onto the x axis.
  json profile = json::parse(read_text_file(kSampleProfile));
  double x = 100.0;
  for (json& marker : profile.at("markers"))
    for (const char* name : {"Mouth_Up", "Leye_Up", "Reye_Up"})
      if (marker.at("name") == name) {
        marker["rest"] = marker["min"] = marker["max"] = json::array({x, 700.0, 50.0});
        x += 30.0;
      }
  const std::string line = kTmp.file("on_a_line.profile.json");
  std::ofstream(line) << profile.dump();
  const auto on_a_line = run_process(
      std::string(ROMFACE_CLI) + " mapping suggest --model " + shell_quote(kSampleModel) +
      " --profile " + shell_quote(line) + " -o " + shell_quote(out) +
      " --landmark Mouth_Up=oris05,Leye_Up=orbicularis03.L,Reye_Up=orbicularis03.R");
  CHECK(on_a_line.exit_code == 2);
  CHECK(on_a_line.err.find("--landmark: the landmarks (Mouth_Up on oris05, Leye_Up on "
                           "orbicularis03.L, Reye_Up on orbicularis03.R) lie on one line") !=
        std::string::npos);
  CHECK_FALSE(std::ifstream(out).good());
}
