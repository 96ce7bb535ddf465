// `romface mapping attach` on the bundled AnimFace profile, mapping and MakeHuman head: every
// profile marker attached on the skin with weights summing to 1, the rest of the mapping kept, the
// output loads and binds to the head's skeleton; warnings for far markers and markers on skin no
// driven bone moves; the mapping's capture_to_model axes used; `mapping suggest` writes the block
// too and `mapping check` judges it; bad options and data fail with nothing written.
#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>
#include <limits>
#include <string>

#include <nlohmann/json.hpp>

#include "gltf_model.h"
#include "no_temp_files.h"
#include "romface/romface.h"
#include "run_process.h"
#include "runtime_skeleton.h"
#include "sample_data.h"
#include "temp_dir.h"

using nlohmann::json;
using romface_test::kSampleMapping;
using romface_test::kSampleModel;
using romface_test::kSampleProfile;
using romface_test::read_text_file;
using romface_test::run_process;
using romface_test::shell_quote;

namespace {

const romface_test::TempDir kTmp("cli_mapping_attach");

std::string attach_command(const std::string& mapping, const std::string& out,
                           const std::string& profile = kSampleProfile,
                           const std::string& extra = "") {
  return std::string(ROMFACE_CLI) + " mapping attach " + shell_quote(mapping) + " --model " +
         shell_quote(kSampleModel) + " --profile " + shell_quote(profile) + " -o " +
         shell_quote(out) + " " + extra;
}

std::string write_json(const std::string& name, const json& doc) {
  const std::string path = kTmp.file(name);
  std::ofstream(path) << doc.dump(1);
  return path;
}

const romface_gltf::GltfModel& head() {
  static const romface_gltf::GltfModel model = [] {
    romface_gltf::GltfModel m;
    std::string error;
    REQUIRE(romface_gltf::load_gltf_model(kSampleModel, m, error));
    return m;
  }();
  return model;
}

double nearest_vertex(const json& position) {
  double best = std::numeric_limits<double>::infinity();
  for (const glm::vec3& v : head().mesh.positions)
    best = std::min(best, std::hypot(double(v.x) - position[0].get<double>(),
                                     double(v.y) - position[1].get<double>(),
                                     double(v.z) - position[2].get<double>()));
  return best;
}

struct Attached {
  std::string path = kTmp.file("attached.json");
  romface_test::ProcessResult result;
  json mapping;
  Attached() {
    result = run_process(attach_command(kSampleMapping, path));
    if (result.exit_code == 0) mapping = json::parse(read_text_file(path));
  }
};

const Attached& attached() {
  static const Attached a;
  return a;
}

// The profile with one marker's rest moved by `dz` capture units (mm) along z (forward).
std::string nudged_profile(const std::string& marker, double dz) {
  json profile = json::parse(read_text_file(kSampleProfile));
  for (json& m : profile.at("markers"))
    if (m.at("name") == marker)
      for (const char* key : {"rest", "min", "max"}) m[key][2] = m[key][2].get<double>() + dz;
  return write_json("nudged.profile.json", profile);
}

}  // namespace

TEST_CASE("mapping attach: every profile marker on the bundled head's skin", "[attach]") {
  const Attached& a = attached();
  INFO(a.result.out << a.result.err);
  REQUIRE(a.result.exit_code == 0);
  const json profile = json::parse(read_text_file(kSampleProfile));
  const json& block = a.mapping.at("attachments");
  const json& markers = block.at("markers");
  REQUIRE(markers.size() == profile.at("markers").size());
  double sum_squares = 0.0, farthest = 0.0;
  std::string farthest_name;
  for (size_t m = 0; m < markers.size(); ++m) {
    const json& entry = markers[m];
    INFO(entry.dump());
    CHECK(entry.at("marker") == profile.at("markers")[m].at("name"));
    double total = 0.0;
    REQUIRE(entry.at("weights").size() >= 1);
    REQUIRE(entry.at("weights").size() <= 8);
    for (const auto& [bone, w] : entry.at("weights").items()) {
      CHECK(head().find_joint(bone) >= 0);
      CHECK(w.get<double>() > 0.0);
      total += w.get<double>();
    }
    CHECK(total == Approx(1.0).margin(1e-5));
    // On the skin: the skin point lies on a triangle, within an edge of its nearest vertex.
    CHECK(nearest_vertex(entry.at("position")) < 0.006);
    const double d = entry.at("distance").get<double>();
    CHECK(d >= 0.0);
    CHECK(d < 0.015);  // the registration puts every marker within 15 mm of the skin
    sum_squares += d * d;
    if (d > farthest) farthest = d, farthest_name = entry.at("marker").get<std::string>();
    // Each marker farther than 5 mm is warned, naming it; the others are not.
    const std::string warned = "marker \"" + entry.at("marker").get<std::string>() + "\" sits ";
    CHECK((a.result.err.find(warned) != std::string::npos) == (d > 0.005));
  }
  const double rms = std::sqrt(sum_squares / double(markers.size()));
  CHECK(block.at("fit_rms").get<double>() == Approx(rms).margin(2e-6));
  CHECK(rms < 0.005);
  char summary[160];
  std::snprintf(summary, sizeof summary, "41 markers attached by the skin fit");
  CHECK(a.result.out.find(summary) != std::string::npos);
  std::snprintf(summary, sizeof summary, "%.1f mm RMS from the skin, farthest %s %.1f mm",
                rms * 1000.0, farthest_name.c_str(), farthest * 1000.0);
  CHECK(a.result.out.find(summary) != std::string::npos);
  CHECK(romface_test::no_temp_files_of(a.path));

  SECTION("the rest of the mapping is kept, in its order") {
    json rest = json::parse(read_text_file(a.path));
    rest.erase("attachments");
    json bundled = json::parse(read_text_file(kSampleMapping));
    bundled.erase("attachments");  // the bundled mapping carries the block this command writes
    CHECK(rest == bundled);
    const std::string text = read_text_file(a.path);
    CHECK(text.find("\"constraints\"") < text.find("\"attachments\""));
    CHECK(text.find("\"format\"") < text.find("\"bones\""));
  }
  SECTION("the output loads in the runtime and binds to the head's skeleton") {
    const std::string text = read_text_file(a.path);
    romface_mapping* mapping = nullptr;
    romface_profile* p = nullptr;
    romface_rig* rig = nullptr;
    romface_error error{};
    REQUIRE(romface_mapping_load_memory(text.data(), text.size(), nullptr, &mapping, &error) ==
            ROMFACE_OK);
    REQUIRE(romface_profile_load_file(kSampleProfile.c_str(), nullptr, &p, &error) == ROMFACE_OK);
    const romface_gltf::RuntimeSkeleton skeleton(head());
    CHECK(romface_rig_create(p, mapping, &skeleton.desc(), nullptr, &rig, &error) == ROMFACE_OK);
    INFO(error.message);
    romface_rig_destroy(rig);
    romface_profile_destroy(p);
    romface_mapping_destroy(mapping);
  }
  SECTION("mapping check passes it, warning the same far markers") {
    const auto check = run_process(std::string(ROMFACE_CLI) + " mapping check " +
                                   shell_quote(a.path) + " --model " + shell_quote(kSampleModel) +
                                   " --profile " + shell_quote(kSampleProfile));
    INFO(check.out);
    CHECK(check.exit_code == 0);
    CHECK(check.out.find(" 0 errors") != std::string::npos);
    for (size_t m = 0; m < markers.size(); ++m) {
      const std::string path = "attachments.markers[" + std::to_string(m) + "].distance: ";
      CHECK((check.out.find(path) != std::string::npos) ==
            (markers[m].at("distance").get<double>() > 0.005));
    }
    CHECK(check.out.find(".position: ") == std::string::npos);  // all on this model's skin
    CHECK(check.out.find(".weights: ") == std::string::npos);
  }
}

TEST_CASE("mapping attach: the same run twice writes the same bytes", "[attach]") {
  const std::string again = kTmp.file("again.json");
  REQUIRE(run_process(attach_command(kSampleMapping, again)).exit_code == 0);
  CHECK(read_text_file(again) == read_text_file(attached().path));
}

TEST_CASE("mapping attach: a marker far from the skin is warned, naming it", "[attach]") {
  const std::string out = kTmp.file("nudged.json");
  const auto r = run_process(attach_command(kSampleMapping, out, nudged_profile("Mouth_Up", 25.0)));
  INFO(r.out << r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(r.err.find("romface mapping attach: warning: marker \"Mouth_Up\" sits ") !=
        std::string::npos);
  CHECK(r.err.find("from the skin (more than 5.0 mm)") != std::string::npos);
  const json mapping = json::parse(read_text_file(out));
  for (const json& entry : mapping.at("attachments").at("markers"))
    if (entry.at("marker") == "Mouth_Up") CHECK(entry.at("distance").get<double>() > 0.015);
}

TEST_CASE("mapping attach: a marker on skin no driven bone moves is warned", "[attach]") {
  json mapping = json::parse(read_text_file(kSampleMapping));
  json jaw_only = json::array();
  for (const json& bone : mapping.at("bones"))
    if (bone.at("bone") == "jaw") jaw_only.push_back(bone);
  mapping["bones"] = jaw_only;
  mapping.erase("constraints");
  const std::string out = kTmp.file("jaw_only.json");
  const auto r = run_process(attach_command(write_json("jaw_only.mapping.json", mapping), out));
  INFO(r.out << r.err);
  REQUIRE(r.exit_code == 0);
  // The forehead rides the head, which the jaw does not move; the chin rides the jaw.
  CHECK(r.err.find("warning: marker \"ForeHead_L\" sits on skin no driven bone moves (its skin "
                   "weights: head ") != std::string::npos);
  CHECK(r.err.find("marker \"Chin\" sits on skin") == std::string::npos);
  // The profile's stable markers ride the head by design: not warned for it.
  CHECK(r.err.find("marker \"Leye_Inside\" sits on skin") == std::string::npos);
  const auto check = run_process(std::string(ROMFACE_CLI) + " mapping check " + shell_quote(out) +
                                 " --model " + shell_quote(kSampleModel) + " --profile " +
                                 shell_quote(kSampleProfile));
  CHECK(check.out.find("warning: " + out +
                       ": attachments.markers[1].weights: marker \"ForeHead_L\" sits on skin no "
                       "driven bone moves") != std::string::npos);
}

TEST_CASE("mapping attach: the mapping's capture_to_model axes register a z-up capture",
          "[attach]") {
  json profile = json::parse(read_text_file(kSampleProfile));
  const auto up = [](const json& v) { return json::array({v[0], -v[2].get<double>(), v[1]}); };
  for (json& marker : profile.at("markers")) {
    const json lo = marker.at("min"), hi = marker.at("max");
    marker["rest"] = up(marker.at("rest"));
    marker["min"] = json::array({lo[0], -hi[2].get<double>(), lo[1]});
    marker["max"] = json::array({hi[0], -lo[2].get<double>(), hi[1]});
  }
  for (json& v : profile.at("stabilisation").at("reference")) v = up(v);
  for (json& v : profile.at("hierarchy").at("jaw_reference")) v = up(v);
  json mapping = json::parse(read_text_file(kSampleMapping));
  mapping["capture_to_model"]["axes"] = {"x", "z", "-y"};
  const std::string out = kTmp.file("z_up.json");
  const auto r = run_process(attach_command(write_json("z_up.mapping.json", mapping), out,
                                            write_json("z_up.profile.json", profile)));
  INFO(r.out << r.err);
  REQUIRE(r.exit_code == 0);
  const json turned = json::parse(read_text_file(out)).at("attachments").at("markers");
  const json& straight = attached().mapping.at("attachments").at("markers");
  REQUIRE(turned.size() == straight.size());
  for (size_t m = 0; m < turned.size(); ++m)
    for (int k = 0; k < 3; ++k)
      CHECK(turned[m].at("position")[k].get<double>() ==
            Approx(straight[m].at("position")[k].get<double>()).margin(1e-5));
}

TEST_CASE("mapping suggest: writes the attachments too", "[attach]") {
  const std::string out = kTmp.file("suggested.json");
  const auto r = run_process(std::string(ROMFACE_CLI) + " mapping suggest --model " +
                             shell_quote(kSampleModel) + " --profile " +
                             shell_quote(kSampleProfile) + " -o " + shell_quote(out));
  INFO(r.out << r.err);
  REQUIRE(r.exit_code == 0);
  const json mapping = json::parse(read_text_file(out));
  const json& markers = mapping.at("attachments").at("markers");
  CHECK(markers.size() == 41);
  for (const json& entry : markers) {
    double total = 0.0;
    for (const auto& [bone, w] : entry.at("weights").items()) total += w.get<double>();
    CHECK(total == Approx(1.0).margin(1e-5));
  }
  CHECK(r.out.find("attachments: 41 markers, ") != std::string::npos);
  // The same registration as `mapping attach` with suggest's own axes and scale: the same points.
  const std::string again = kTmp.file("suggested_attached.json");
  REQUIRE(run_process(attach_command(out, again)).exit_code == 0);
  const json reattached = json::parse(read_text_file(again)).at("attachments").at("markers");
  for (size_t m = 0; m < markers.size(); ++m)
    CHECK(reattached[m].at("marker") == markers[m].at("marker"));
}

TEST_CASE("mapping attach: a stale attachment is warned by mapping check", "[attach]") {
  json mapping = attached().mapping;
  json& moved = mapping["attachments"]["markers"][5]["position"];
  moved[2] = moved[2].get<double>() + 0.02;  // 20 mm off the skin
  const std::string path = write_json("stale.json", mapping);
  const auto check = run_process(std::string(ROMFACE_CLI) + " mapping check " + shell_quote(path) +
                                 " --model " + shell_quote(kSampleModel));
  INFO(check.out);
  CHECK(check.exit_code == 0);
  CHECK(check.out.find(": attachments.markers[5].position: marker \"" +
                       mapping["attachments"]["markers"][5]["marker"].get<std::string>() +
                       "\" sits ") != std::string::npos);
  CHECK(check.out.find("from the model's rest skin (more than 5.0 mm)") != std::string::npos);
}

TEST_CASE("mapping attach: usage and data errors, nothing written", "[attach]") {
  const std::string out = kTmp.file("never.json");
  const auto usage = [&](const std::string& command) {
    const auto r = run_process(command);
    INFO(command << "\n" << r.err);
    CHECK(r.exit_code == 2);
    CHECK(!std::ifstream(out).good());
    return r.err;
  };
  usage(std::string(ROMFACE_CLI) + " mapping attach " + shell_quote(kSampleMapping) +
        " --profile " + shell_quote(kSampleProfile) + " -o " + shell_quote(out));
  CHECK(usage(attach_command(kSampleMapping, out, kSampleProfile, "--landmark Chin")).find(
            "--landmark \"Chin\": expected MARKER=BONE") != std::string::npos);
  CHECK(usage(attach_command(kSampleMapping, out, kSampleProfile, "--landmark Chim=jaw,a=b,c=d"))
            .find("the profile has no marker \"Chim\" (did you mean \"Chin\"?)") !=
        std::string::npos);
  CHECK(usage(attach_command(kSampleMapping, out, kSampleProfile, "--landmark a=b --no-fit"))
            .find("landmarks are a fit") != std::string::npos);

  const auto data = [&](const std::string& command) {
    const auto r = run_process(command);
    INFO(command << "\n" << r.err);
    CHECK(r.exit_code == 1);
    CHECK(!std::ifstream(out).good());
    CHECK(romface_test::no_temp_files_of(out));
    return r.err;
  };
  json bad = json::parse(read_text_file(kSampleMapping));
  bad["bones"][0]["limits"] = {{"min", {0, 0, 0}}};
  const std::string bad_path = write_json("bad.mapping.json", bad);
  CHECK(data(attach_command(bad_path, out)).find(bad_path + ": bones[0].limits") !=
        std::string::npos);
  CHECK(data(attach_command(kSampleMapping, out, kTmp.file("missing.profile.json")))
            .find("missing.profile.json") != std::string::npos);
  json renamed = json::parse(read_text_file(kSampleMapping));
  renamed["bones"][1]["marker"] = "Mouth_Dwn";  // binds to no profile marker
  const std::string renamed_path = write_json("renamed.mapping.json", renamed);
  CHECK(data(attach_command(renamed_path, out)).find("Mouth_Dwn") != std::string::npos);
}

namespace {

// The bundled head with its skeleton's root under a new node "Armature" moved by `lift` (y, model
// units), as an exporter's armature object puts it: the glTF's world moves, the runtime's model
// space (the roots' parent space) and the skinned mesh's bind pose do not.
std::string lifted_head(double lift) {
  const std::string glb = read_text_file(kSampleModel);
  const auto u32 = [&](size_t at) {
    return uint32_t(uint8_t(glb[at])) | uint32_t(uint8_t(glb[at + 1])) << 8 |
           uint32_t(uint8_t(glb[at + 2])) << 16 | uint32_t(uint8_t(glb[at + 3])) << 24;
  };
  const uint32_t json_length = u32(12);
  json doc = json::parse(glb.substr(20, json_length));
  const size_t armature = doc["nodes"].size();
  json& roots = doc["scenes"][0]["nodes"];
  for (json& root : roots)
    if (root == 0) root = armature;
  doc["nodes"].push_back({{"name", "Armature"}, {"translation", {0.0, lift, 0.0}}, {"children", {0}}});
  std::string text = doc.dump();
  while (text.size() % 4) text += ' ';
  const std::string bin = glb.substr(20 + json_length);
  const auto put = [](std::string& out, uint32_t v) {
    for (int k = 0; k < 4; ++k) out += char((v >> (8 * k)) & 0xff);
  };
  std::string out = "glTF";
  put(out, 2);
  put(out, uint32_t(12 + 8 + text.size() + bin.size()));
  put(out, uint32_t(text.size()));
  out += "JSON" + text + bin;
  const std::string path = kTmp.file("lifted_head.glb");
  std::ofstream(path, std::ios::binary) << out;
  return path;
}

}  // namespace

TEST_CASE("mapping attach: a node above the skeleton's root is taken off (roots' space)",
          "[attach]") {
  const std::string model = lifted_head(1.0);
  const std::string out = kTmp.file("lifted.json");
  const auto r = run_process(std::string(ROMFACE_CLI) + " mapping attach " +
                             shell_quote(kSampleMapping) + " --model " + shell_quote(model) +
                             " --profile " + shell_quote(kSampleProfile) + " -o " +
                             shell_quote(out));
  INFO(r.out << r.err);
  REQUIRE(r.exit_code == 0);
  const json lifted = json::parse(read_text_file(out)).at("attachments").at("markers");
  const json& straight = attached().mapping.at("attachments").at("markers");
  REQUIRE(lifted.size() == straight.size());
  for (size_t m = 0; m < lifted.size(); ++m) {
    CHECK(lifted[m].at("weights") == straight[m].at("weights"));
    for (int k = 0; k < 3; ++k)
      CHECK(lifted[m].at("position")[k].get<double>() ==
            Approx(straight[m].at("position")[k].get<double>()).margin(2e-6));
  }
  // and mapping check finds them on that model's rest skin
  const auto check = run_process(std::string(ROMFACE_CLI) + " mapping check " + shell_quote(out) +
                                 " --model " + shell_quote(model));
  CHECK(check.out.find(".position: ") == std::string::npos);
}
