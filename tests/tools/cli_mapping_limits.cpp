// `romface mapping limits`: a GLB with a range-of-motion clip of known extremes is built from the
// bundled MakeHuman head (tinygltf: a jaw rotation with a swing, a lip translation, a model-space
// lip translation); the derived limits match those extremes within 1e-5, bones the clip does not
// move keep theirs and are reported, --margin widens, everything else in the mapping is kept, the
// result loads and binds; errors name the culprit with the right exit code.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <unistd.h>

#include <nlohmann/json.hpp>
#include <tiny_gltf.h>

#include "romface/romface.h"
#include "run_process.h"
#include "sample_data.h"

using nlohmann::json;
using romface_test::read_text_file;
using romface_test::run_process;
using romface_test::kSampleModel;

namespace {

constexpr double kPi = 3.14159265358979323846;
const std::string kProfile = std::string(ROMFACE_TEST_DATA_DIR) + "/fixtures/facerobot.profile.json";
const std::string kTmp = std::string(ROMFACE_TEST_TMP_DIR) + "/cli_mapping_limits." + std::to_string(getpid());  // per process: cases run in parallel

// Offsets of the lip bones at their keys (metres): oris01 local, oris05 model space (its
// parents do not rotate, so a local offset is a model offset).
const double kOris01A[3] = {0.002, -0.003, 0.001}, kOris01B[3] = {-0.001, 0.004, -0.002};
const double kOris05A[3] = {0.0015, 0.0025, -0.0005}, kOris05B[3] = {-0.0005, -0.001, 0.003};
constexpr double kJawOpen = 20.0, kJawClose = -5.0, kJawSwing = 10.0;  // degrees

int node_index(const tinygltf::Model& model, const std::string& name) {
  for (size_t i = 0; i < model.nodes.size(); ++i)
    if (model.nodes[i].name == name) return int(i);
  FAIL("no node " << name);
  return -1;
}

// Appends floats to buffer 0 and returns an accessor over them.
int add_accessor(tinygltf::Model& model, const std::vector<float>& values, int type,
                 bool with_bounds) {
  std::vector<unsigned char>& data = model.buffers[0].data;
  while (data.size() % 4) data.push_back(0);
  tinygltf::BufferView view;
  view.buffer = 0;
  view.byteOffset = data.size();
  view.byteLength = values.size() * sizeof(float);
  data.resize(data.size() + view.byteLength);
  std::memcpy(data.data() + view.byteOffset, values.data(), view.byteLength);
  model.bufferViews.push_back(view);
  tinygltf::Accessor accessor;
  accessor.bufferView = int(model.bufferViews.size()) - 1;
  accessor.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
  accessor.type = type;
  const size_t components = type == TINYGLTF_TYPE_SCALAR ? 1 : type == TINYGLTF_TYPE_VEC3 ? 3 : 4;
  accessor.count = values.size() / components;
  if (with_bounds) {
    double lo = double(values[0]), hi = double(values[0]);
    for (float v : values) lo = std::min(lo, double(v)), hi = std::max(hi, double(v));
    accessor.minValues = {lo};
    accessor.maxValues = {hi};
  }
  model.accessors.push_back(accessor);
  return int(model.accessors.size()) - 1;
}

void add_channel(tinygltf::Model& model, tinygltf::Animation& animation, int node,
                 const std::string& path, const std::vector<float>& times,
                 const std::vector<float>& values) {
  tinygltf::AnimationSampler sampler;
  sampler.input = add_accessor(model, times, TINYGLTF_TYPE_SCALAR, true);
  sampler.output = add_accessor(
      model, values, path == "rotation" ? TINYGLTF_TYPE_VEC4 : TINYGLTF_TYPE_VEC3, false);
  sampler.interpolation = "LINEAR";
  animation.samplers.push_back(sampler);
  tinygltf::AnimationChannel channel;
  channel.sampler = int(animation.samplers.size()) - 1;
  channel.target_node = node;
  channel.target_path = path;
  animation.channels.push_back(channel);
}

std::vector<float> translations(const std::vector<double>& rest,
                                const std::vector<const double*>& offsets) {
  std::vector<float> out;
  for (const double* offset : offsets)
    for (int a = 0; a < 3; ++a) out.push_back(float(rest[size_t(a)] + (offset ? offset[a] : 0.0)));
  return out;
}

// Quaternion (x, y, z, w) of a rotation by `degrees` about a unit axis.
std::vector<double> axis_angle(double x, double y, double z, double degrees) {
  const double half = degrees * kPi / 360.0;
  return {x * std::sin(half), y * std::sin(half), z * std::sin(half), std::cos(half)};
}
std::vector<double> multiply(const std::vector<double>& a, const std::vector<double>& b) {
  return {a[3] * b[0] + a[0] * b[3] + a[1] * b[2] - a[2] * b[1],
          a[3] * b[1] - a[0] * b[2] + a[1] * b[3] + a[2] * b[0],
          a[3] * b[2] + a[0] * b[1] - a[1] * b[0] + a[2] * b[3],
          a[3] * b[3] - a[0] * b[0] - a[1] * b[1] - a[2] * b[2]};
}

// Model-space rest translation of a node (the head's nodes carry translations only).
std::vector<double> model_rest(const tinygltf::Model& model, int node) {
  std::vector<double> p = {0, 0, 0};
  for (int at = node; at >= 0;) {
    const std::vector<double>& t = model.nodes[size_t(at)].translation;
    if (t.size() == 3)
      for (size_t a = 0; a < 3; ++a) p[a] += t[a];
    int parent = -1;
    for (size_t i = 0; i < model.nodes.size(); ++i)
      for (int child : model.nodes[i].children)
        if (child == at) parent = int(i);
    at = parent;
  }
  return p;
}

struct RomModel {
  std::string path;
  std::vector<double> oris05_rest;  // model space
};

// The bundled head with a clip "rom": the jaw opens 20 degrees (with a 10 degree swing about z),
// closes to -5; oris01 and oris05 move to known offsets.
const RomModel& rom_model() {
  static RomModel built = [] {
    std::filesystem::create_directories(kTmp);
    tinygltf::TinyGLTF loader;
    tinygltf::Model model;
    std::string error, warning;
    REQUIRE(loader.LoadBinaryFromFile(&model, &error, &warning, kSampleModel));
    const int jaw = node_index(model, "jaw"), oris01 = node_index(model, "oris01"),
              oris05 = node_index(model, "oris05");
    tinygltf::Animation animation;
    animation.name = "rom";
    const std::vector<double> open =
        multiply(axis_angle(0, 0, 1, kJawSwing), axis_angle(1, 0, 0, kJawOpen));
    const std::vector<double> close = axis_angle(1, 0, 0, kJawClose);
    std::vector<float> rotations = {0, 0, 0, 1};
    for (double v : open) rotations.push_back(float(v));
    for (double v : close) rotations.push_back(float(v));
    rotations.insert(rotations.end(), {0, 0, 0, 1});
    add_channel(model, animation, jaw, "rotation", {0.0f, 0.5f, 1.0f, 1.5f}, rotations);
    add_channel(model, animation, oris01, "translation", {0.0f, 0.25f, 1.0f},
                translations(model.nodes[size_t(oris01)].translation, {nullptr, kOris01A, kOris01B}));
    add_channel(model, animation, oris05, "translation", {0.1f, 0.6f, 1.2f},
                translations(model.nodes[size_t(oris05)].translation, {nullptr, kOris05A, kOris05B}));
    model.animations.push_back(animation);
    RomModel result;
    // One file per process: CTest runs the test cases in parallel.
    result.path = kTmp + "/head_with_rom." + std::to_string(getpid()) + ".glb";
    result.oris05_rest = model_rest(model, oris05);
    REQUIRE(loader.WriteGltfSceneToFile(&model, result.path, true, true, false, true));
    return result;
  }();
  return built;
}

const char* const kMapping = R"({
  "$schema": "../../runtime/schema/romface.mapping.schema.json",
  "format": "romface.mapping",
  "version": 1,
  "_comment": "kept as it is",
  "method": "rom",
  "limits_space": "local",
  "bones": [
    {"_comment": "the jaw", "bone": "jaw", "drive": "rotation", "marker": "FaceRobot_Chin",
     "rotation": [{"axis": "x", "driver": "-y", "min_deg": 0, "max_deg": 0}]},
    {"bone": "oris01", "marker": "FaceRobot_LipLower", "gain": 1.5,
     "limits": {"min": [-0.001, -0.001, -0.001], "max": [0.001, 0.001, 0.001]}},
    {"bone": "oris05", "marker": "FaceRobot_LipUpper",
     "limits": {"space": "model", "min": [-0.01, 0.66, 0.15], "max": [0.01, 0.69, 0.16]}},
    {"bone": "risorius03.L", "marker": "FaceRobot_LMouthCorner", "extras": {"tool": "x"},
     "limits": {"min": [-0.002, -0.002, -0.002], "max": [0.002, 0.002, 0.002]}}
  ]
}
)";

std::string mapping_file() {
  std::filesystem::create_directories(kTmp);
  const std::string path = kTmp + "/input." + std::to_string(getpid()) + ".mapping.json";
  std::ofstream(path, std::ios::binary) << kMapping;
  return path;
}

romface_test::ProcessResult limits(const std::string& mapping, const std::string& model,
                                   const std::string& output, const std::string& extra = "") {
  return run_process(std::string(ROMFACE_CLI) + " mapping limits '" + mapping + "' --model '" +
                     model + "' -o '" + output + "'" + extra);
}

double at(const json& v, size_t i) { return v[i].get<double>(); }

}  // namespace

TEST_CASE("mapping limits: --help exits 0") {
  const auto r = run_process(std::string(ROMFACE_CLI) + " mapping limits --help");
  CHECK(r.exit_code == 0);
  CHECK(r.out.find("--margin") != std::string::npos);
  CHECK(r.out.find("--clip") != std::string::npos);
}

TEST_CASE("mapping limits: limits derived from a ROM clip match its extremes") {
  const RomModel& rom = rom_model();
  const std::string input = mapping_file(), output = kTmp + "/derived." + std::to_string(getpid()) + ".mapping.json";
  std::remove(output.c_str());
  const auto r = limits(input, rom.path, output, " --clip rom");
  INFO(r.out << r.err);
  REQUIRE(r.exit_code == 0);
  const json m = json::parse(read_text_file(output));
  const json& bones = m["bones"];

  // Jaw: the twist about x, the swing about z ignored; rest (0) within.
  CHECK(std::fabs(bones[0]["rotation"][0]["min_deg"].get<double>() - kJawClose) < 1e-5);
  CHECK(std::fabs(bones[0]["rotation"][0]["max_deg"].get<double>() - kJawOpen) < 1e-5);
  // oris01: local offsets, min/max over the keys and the rest.
  for (size_t a = 0; a < 3; ++a) {
    INFO("axis " << a);
    const double lo = std::min({0.0, kOris01A[a], kOris01B[a]});
    const double hi = std::max({0.0, kOris01A[a], kOris01B[a]});
    CHECK(std::fabs(at(bones[1]["limits"]["min"], a) - lo) < 1e-5);
    CHECK(std::fabs(at(bones[1]["limits"]["max"], a) - hi) < 1e-5);
  }
  // oris05: model-space positions.
  for (size_t a = 0; a < 3; ++a) {
    INFO("axis " << a);
    const double lo = rom.oris05_rest[a] + std::min({0.0, kOris05A[a], kOris05B[a]});
    const double hi = rom.oris05_rest[a] + std::max({0.0, kOris05A[a], kOris05B[a]});
    CHECK(std::fabs(at(bones[2]["limits"]["min"], a) - lo) < 1e-5);
    CHECK(std::fabs(at(bones[2]["limits"]["max"], a) - hi) < 1e-5);
  }
  // risorius03.L does not move: its limits are kept, and the report says so.
  CHECK(bones[3]["limits"] == json::parse(kMapping)["bones"][3]["limits"]);
  CHECK(r.out.find("bones[3] \"risorius03.L\": not moved by the clip: position limits kept") !=
        std::string::npos);
  CHECK(r.out.find("bones[0] \"jaw\": rotation[0] about \"x\": [0, 0] -> [-5, 20] deg") !=
        std::string::npos);
  CHECK(r.out.find("3 bones changed, 1 not moved by the clip") != std::string::npos);

  // Everything else is kept, comments, extras and the editor's "$schema" (still first) included.
  const json original = json::parse(kMapping);
  CHECK(read_text_file(output).rfind(
            "{\n  \"$schema\": \"../../runtime/schema/romface.mapping.schema.json\",\n", 0) == 0);
  CHECK(m["_comment"] == original["_comment"]);
  CHECK(bones[0]["_comment"] == "the jaw");
  CHECK(bones[1]["gain"] == 1.5);
  CHECK(bones[3]["extras"] == original["bones"][3]["extras"]);
  CHECK(bones[2]["limits"]["space"] == "model");
  CHECK(m.size() == original.size());
  // And the result passes the check, binding to the skeleton with the profile.
  const auto c = run_process(std::string(ROMFACE_CLI) + " mapping check '" + output +
                             "' --model '" + rom.path + "' --profile '" + kProfile + "'");
  INFO(c.out);
  CHECK(c.exit_code == 0);
  // The input was left alone.
  CHECK(read_text_file(input) == kMapping);
}

TEST_CASE("mapping limits: --margin widens every derived range by a share of itself") {
  const RomModel& rom = rom_model();
  const std::string output = kTmp + "/margin." + std::to_string(getpid()) + ".mapping.json";
  const auto r = limits(mapping_file(), rom.path, output, " --clip 0 --margin 10");
  INFO(r.out << r.err);
  REQUIRE(r.exit_code == 0);
  const json bones = json::parse(read_text_file(output))["bones"];
  CHECK(std::fabs(bones[0]["rotation"][0]["min_deg"].get<double>() - (kJawClose - 2.5)) < 1e-5);
  CHECK(std::fabs(bones[0]["rotation"][0]["max_deg"].get<double>() - (kJawOpen + 2.5)) < 1e-5);
  for (size_t a = 0; a < 3; ++a) {
    const double lo = std::min({0.0, kOris01A[a], kOris01B[a]});
    const double hi = std::max({0.0, kOris01A[a], kOris01B[a]});
    CHECK(std::fabs(at(bones[1]["limits"]["min"], a) - (lo - 0.1 * (hi - lo))) < 1e-5);
    CHECK(std::fabs(at(bones[1]["limits"]["max"], a) - (hi + 0.1 * (hi - lo))) < 1e-5);
  }
  // Unmoved bones are not widened.
  CHECK(bones[3]["limits"] == json::parse(kMapping)["bones"][3]["limits"]);
}

TEST_CASE("mapping limits: errors name the culprit") {
  const RomModel& rom = rom_model();
  const std::string input = mapping_file(), output = kTmp + "/error." + std::to_string(getpid()) + ".mapping.json";
  SECTION("an unknown clip, with a suggestion") {
    const auto r = limits(input, rom.path, output, " --clip rmo");
    CHECK(r.exit_code == 1);
    CHECK(r.err.find("no animation clip \"rmo\" (did you mean \"rom\"?) (clips: \"rom\")") !=
          std::string::npos);
  }
  SECTION("the bundled model has no animations") {
    const auto r = limits(input, kSampleModel, output, " --clip rom");
    CHECK(r.exit_code == 1);
    CHECK(r.err.find("the model has no animations") != std::string::npos);
  }
  SECTION("a mapped bone not in the model") {
    const std::string bad = kTmp + "/unknown_bone.mapping.json";
    std::string text = kMapping;
    text.replace(text.find("\"oris01\""), 8, "\"oris1\"");
    std::ofstream(bad, std::ios::binary) << text;
    const auto r = limits(bad, rom.path, output, " --clip rom");
    CHECK(r.exit_code == 1);
    CHECK(r.err.find("bones[1].bone: bone \"oris1\" is not in the model's skin joints (did you "
                     "mean \"oris01\"?)") != std::string::npos);
  }
  SECTION("a mapping the runtime rejects") {
    const std::string bad = kTmp + "/bad.mapping.json";
    std::ofstream(bad, std::ios::binary) << R"({"format": "romface.mapping", "version": 1, "bonez": []})";
    const auto r = limits(bad, rom.path, output, " --clip rom");
    CHECK(r.exit_code == 1);
    CHECK(r.err.find("unknown key \"bonez\"") != std::string::npos);
  }
  SECTION("usage: negative margin, missing --clip, output over the input") {
    CHECK(limits(input, rom.path, output, " --clip rom --margin -1").exit_code == 2);
    CHECK(limits(input, rom.path, output, "").exit_code == 2);
    const auto r = limits(input, rom.path, input, " --clip rom");
    CHECK(r.exit_code == 2);
    CHECK(read_text_file(input) == kMapping);
  }
}
