// Real data end to end: the bundled AnimFace profile and mapping (samples/data) drive the
// MakeHuman head; every range-of-motion take is baked with `romface bake` and the baked curves are
// checked against the capture: the jaw opens when the chin drops and closes at the neutral
// frames, the brows move in the eyebrow take while the jaw stays shut, nothing leaves its limits.
#include <catch2/catch.hpp>

#include <glm/gtc/quaternion.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>

#include "gltf_model.h"
#include "run_process.h"
#include "sample_data.h"
#include "trc.h"

using nlohmann::json;
using romface_test::run_process;
using romface_test::kSampleData;
using romface_test::kSampleMapping;
using romface_test::kSampleModel;
using romface_test::kSampleProfile;

namespace {


struct Baked {
  romface_gltf::GltfModel model;
  // Per bone name: rotation angle about x (degrees) and translation offset from rest, per key.
  std::map<std::string, std::vector<float>> angle_x;
  std::map<std::string, std::vector<glm::vec3>> offset;
  std::vector<float> times;
};

Baked bake(const std::string& take_name) {
  const std::string out = std::string(ROMFACE_TEST_TMP_DIR) + "/real_" + take_name + "." +
                          std::to_string(getpid()) + ".glb";
  std::remove(out.c_str());
  const auto r = run_process(std::string(ROMFACE_CLI) + " bake " + kSampleData + "/animface/" +
                             take_name + ".trc --profile " + kSampleProfile + " --mapping " + kSampleMapping +
                             " --model " + kSampleModel + " -o " + out);
  INFO(r.out << r.err);
  REQUIRE(r.exit_code == 0);
  Baked b;
  std::string error;
  REQUIRE(romface_gltf::load_gltf_model(out, b.model, error));
  REQUIRE(b.model.animations.size() == 1);
  for (const romface_gltf::AnimationChannel& c : b.model.animations[0].channels) {
    const romface_gltf::Node& node = b.model.nodes[size_t(c.target_node)];
    if (b.times.empty()) b.times = c.times;
    const size_t keys = c.times.size();
    if (c.path == romface_gltf::AnimationPath::rotation) {
      std::vector<float>& a = b.angle_x[node.name];
      const glm::quat rest = node.rest_local.rotation;
      for (size_t k = 0; k < keys; ++k) {
        const glm::quat q(c.values[4 * k + 3], c.values[4 * k], c.values[4 * k + 1], c.values[4 * k + 2]);
        const glm::quat delta = q * glm::inverse(rest);
        a.push_back(glm::degrees(2.0f * std::atan2(delta.x, delta.w)));
      }
    } else if (c.path == romface_gltf::AnimationPath::translation) {
      std::vector<glm::vec3>& o = b.offset[node.name];
      for (size_t k = 0; k < keys; ++k)
        o.push_back(glm::vec3(c.values[3 * k], c.values[3 * k + 1], c.values[3 * k + 2]) -
                    node.rest_local.translation);
    }
  }
  return b;
}

json load_json(const std::string& path) {
  std::ifstream in(path);
  REQUIRE(in.good());
  return json::parse(in);
}

double correlation(const std::vector<double>& a, const std::vector<double>& b) {
  const size_t n = std::min(a.size(), b.size());
  double ma = 0, mb = 0;
  for (size_t i = 0; i < n; ++i) { ma += a[i]; mb += b[i]; }
  ma /= double(n);
  mb /= double(n);
  double sab = 0, saa = 0, sbb = 0;
  for (size_t i = 0; i < n; ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  return sab / std::sqrt(saa * sbb);
}

// Every baked value stays within the mapping's limits.
void check_limits(const Baked& b) {
  const json mapping = load_json(kSampleMapping);
  size_t checked = 0;
  for (const json& bone : mapping["bones"]) {
    const std::string name = bone["bone"];
    if (bone.contains("limits")) {
      REQUIRE(b.offset.count(name) == 1);
      for (const glm::vec3& o : b.offset.at(name))
        for (int k = 0; k < 3; ++k) {
          CHECK(o[k] >= bone["limits"]["min"][size_t(k)].get<float>() - 1e-6f);
          CHECK(o[k] <= bone["limits"]["max"][size_t(k)].get<float>() + 1e-6f);
          ++checked;
        }
    }
    if (bone.contains("rotation")) {
      REQUIRE(b.angle_x.count(name) == 1);
      for (float a : b.angle_x.at(name)) {
        CHECK(a >= bone["rotation"][0]["min_deg"].get<float>() - 1e-3f);
        CHECK(a <= bone["rotation"][0]["max_deg"].get<float>() + 1e-3f);
        ++checked;
      }
    }
  }
  CHECK(checked > 1000);
}

}  // namespace

TEST_CASE("jaw take: the jaw opens when the chin drops and rests at the neutral frames",
          "[real][bake]") {
  const Baked b = bake("AnimFace_JawMoCap");
  romface::tools::Take take;
  romface::tools::TakeError error;
  REQUIRE(romface::tools::load_trc(kSampleData + "/animface/AnimFace_JawMoCap.trc", take, error));
  const size_t chin = *take.find_marker("Chin");
  REQUIRE(b.angle_x.count("jaw") == 1);
  const std::vector<float>& jaw = b.angle_x.at("jaw");
  REQUIRE(jaw.size() == take.frame_count());
  std::vector<double> drop, angle;
  const double chin_rest = take.position(0, chin)[1];
  for (size_t f = 0; f < take.frame_count(); ++f) {
    drop.push_back(chin_rest - take.position(f, chin)[1]);
    angle.push_back(double(jaw[f]));
  }
  const double r = correlation(drop, angle);
  INFO("correlation(chin drop, jaw angle) = " << r);
  CHECK(r > 0.8);
  // Wide open at the chin's lowest frame; shut at the start (the neutral pose).
  const size_t lowest = size_t(std::max_element(drop.begin(), drop.end()) - drop.begin());
  INFO("chin lowest at frame " << lowest << " (drop " << drop[lowest] << " mm), jaw "
                               << jaw[lowest] << " deg");
  CHECK(jaw[lowest] > 8.0f);
  for (size_t f = 0; f < 30; ++f) CHECK(std::fabs(jaw[f]) < 1.0f);
  // After the opening the jaw returns: some later frame near the chin's rest is shut again.
  bool returned = false;
  for (size_t f = lowest; f < take.frame_count(); ++f)
    if (std::fabs(drop[f]) < 1.0 && std::fabs(jaw[f]) < 1.0f) returned = true;
  CHECK(returned);
  // The lower lip rides on the jaw: its bone's own offsets stay modest while the jaw turns.
  check_limits(b);
}

TEST_CASE("eyebrow take: the brows move, the jaw does not", "[real][bake]") {
  const Baked brows = bake("AnimFace_EyebrowsMoCap");
  const Baked jaw_take = bake("AnimFace_JawMoCap");
  const auto travel_y = [](const std::vector<glm::vec3>& o) {
    float lo = 1e9f, hi = -1e9f;
    for (const glm::vec3& v : o) { lo = std::min(lo, v.y); hi = std::max(hi, v.y); }
    return hi - lo;
  };
  for (const char* bone : {"oculi01.L", "oculi01.R"}) {
    INFO(bone);
    REQUIRE(brows.offset.count(bone) == 1);
    CHECK(travel_y(brows.offset.at(bone)) > 0.002f);  // metres of vertical travel
  }
  const std::vector<float>& jaw = brows.angle_x.at("jaw");
  const float brow_jaw_max = *std::max_element(jaw.begin(), jaw.end());
  const float jaw_take_max = *std::max_element(jaw_take.angle_x.at("jaw").begin(),
                                               jaw_take.angle_x.at("jaw").end());
  INFO("jaw max: eyebrow take " << brow_jaw_max << " deg, jaw take " << jaw_take_max << " deg");
  CHECK(brow_jaw_max < 3.0f);
  CHECK(brow_jaw_max < 0.25f * jaw_take_max);
  check_limits(brows);
}

TEST_CASE("cheek and nose takes bake within limits", "[real][bake]") {
  check_limits(bake("AnimFace_CheeksMoCap"));
  check_limits(bake("AnimFace_NoseMoCap"));
}

TEST_CASE("the bundled profile is the one the tools build from the four takes", "[real][profile]") {
  // The command recorded in samples/data/README.md, run from the repository root.
  const std::string out = std::string(ROMFACE_TEST_TMP_DIR) + "/rebuilt." + std::to_string(getpid()) + ".profile.json";
  const std::string takes = "samples/data/animface/AnimFace_JawMoCap.trc "
                            "samples/data/animface/AnimFace_EyebrowsMoCap.trc "
                            "samples/data/animface/AnimFace_CheeksMoCap.trc "
                            "samples/data/animface/AnimFace_NoseMoCap.trc";
  const auto r = run_process(
      "cd " + kSampleData + "/../.. && " + std::string(ROMFACE_CLI) + " profile " + takes +
      " --max-gap 10 --stable NoseTop,NoseHead,Leye_Inside,Reye_Inside"
      " --jaw Chin,Chin_L2,Chin_R2 --lower-lip Mouth_Down,Mouth_DownL,Mouth_DownR"
      " --rest-range 0:29 --range percentile:0.5 -o " + out);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const json bundled = load_json(kSampleProfile);
  const json rebuilt = load_json(out);
  REQUIRE(rebuilt["markers"].size() == bundled["markers"].size());
  for (size_t m = 0; m < bundled["markers"].size(); ++m)
    for (const char* key : {"rest", "min", "max"})
      for (size_t k = 0; k < 3; ++k)
        CHECK(rebuilt["markers"][m][key][k].get<double>() ==
              Approx(bundled["markers"][m][key][k].get<double>()).margin(1e-4));
  CHECK(rebuilt["stabilisation"] == bundled["stabilisation"]);
  CHECK(rebuilt["hierarchy"] == bundled["hierarchy"]);
  // The default low-pass (the command gives no --cutoff), and the profile says so.
  CHECK(bundled["cleaning"] == rebuilt["cleaning"]);
  CHECK(bundled["cleaning"]["filter"] ==
        json{{"type", "adaptive"}, {"order", 4}, {"cutoff_hz", 10.0}, {"zero_phase", true}});
  CHECK(bundled["provenance"]["filter"]["choice"] == "default");
  CHECK(bundled["provenance"]["filter"] == rebuilt["provenance"]["filter"]);
}
