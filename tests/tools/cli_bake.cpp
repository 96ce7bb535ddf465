// `romface bake`: the real AnimFace jaw take baked onto the MakeHuman head with a small test
// mapping; the GLB passes the Khronos glTF Validator, holds the expected channels, keys and rate,
// the jaw opens as the chin drops, translations stay within their limits; --take-out loads;
// errors exit with the right code and name the culprit; a 5747-frame take bakes (its time is a benchmark figure).
#include <catch2/catch.hpp>

#include <unistd.h>

#include <sys/resource.h>
#include <sys/time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "clean.h"
#include "gltf_model.h"
#include "romface/romface.h"
#include "run_process.h"
#include "sample_data.h"
#include "trc.h"

using nlohmann::json;
using romface::tools::Take;
using romface_test::kSampleJawTrc;
using romface_test::kSampleModel;

namespace {

// One folder per process: CTest runs the test cases of this file in parallel processes.
const std::string kTmp = std::string(ROMFACE_TEST_TMP_DIR) + "/cli_bake." + std::to_string(getpid());
const std::vector<std::string> kStable = {"ForeHead_M", "ForeHead_L", "ForeHead_R", "NoseTop"};

using romface_test::shell_quote;

void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  REQUIRE(out.good());
}

Take load_take(const std::string& path) {
  Take take;
  romface::tools::TakeError error;
  const bool ok = romface::tools::load_trc(path, take, error);
  INFO(error.to_string());
  REQUIRE(ok);
  return take;
}

romface::tools::CleanSettings test_settings() {
  romface::tools::CleanSettings settings;
  settings.max_gap = 10;
  settings.cutoff_hz = 12.0;
  settings.order = 4;
  settings.stable = kStable;
  settings.rest = {0, 9};  // mean of the first 10 frames
  return settings;
}

// A profile as `romface profile` builds it: the take cleaned with the tools' own steps, rest from
// the rest choice, min/max over the cleaned frames, the cleaning block.
json make_profile(const Take& raw) {
  const romface::tools::CleanSettings settings = test_settings();
  std::string error;
  romface::tools::CleanReport report;
  Take cleaned = raw;
  REQUIRE(romface::tools::clean_signal(cleaned, settings, report, error));
  json profile;
  INFO(error);
  REQUIRE(romface::tools::preparation_profile(cleaned, settings, profile, error));
  REQUIRE(romface::tools::prepare_take(cleaned, profile, report, error));
  for (json& marker : profile["markers"]) {
    const size_t m = *cleaned.find_marker(marker["name"].get<std::string>());
    double rest[3] = {0, 0, 0}, lo[3], hi[3];
    for (size_t f = settings.rest.first; f <= settings.rest.last; ++f)
      for (int a = 0; a < 3; ++a)
        rest[a] += cleaned.position(f, m)[a] / double(settings.rest.last - settings.rest.first + 1);
    for (int a = 0; a < 3; ++a) lo[a] = hi[a] = rest[a];
    for (size_t f = 0; f < cleaned.frame_count(); ++f)
      for (int a = 0; a < 3; ++a) {
        const double v = cleaned.position(f, m)[a];
        if (std::isfinite(v)) lo[a] = std::min(lo[a], v), hi[a] = std::max(hi[a], v);
      }
    marker["rest"] = {float(rest[0]), float(rest[1]), float(rest[2])};
    // Widened by a float ulp or so: the runtime stores floats.
    marker["min"] = {float(lo[0]) - 1e-3f, float(lo[1]) - 1e-3f, float(lo[2]) - 1e-3f};
    marker["max"] = {float(hi[0]) + 1e-3f, float(hi[1]) + 1e-3f, float(hi[2]) + 1e-3f};
  }
  profile["rate_hz"] = raw.data_rate_hz;
  profile["cleaning"] = romface::tools::cleaning_to_json(settings);
  return profile;
}

struct PositionBone {
  const char* bone;
  const char* marker;
  double min[3];
  double max[3];
};
const PositionBone kPositionBones[] = {
    {"oris01", "Mouth_Down", {-0.003, -0.004, -0.003}, {0.003, 0.004, 0.004}},
    {"oris05", "Mouth_Up", {-0.003, -0.003, -0.003}, {0.003, 0.003, 0.004}},
    {"oculi01.L", "Leyebrow_M", {-0.002, -0.003, -0.002}, {0.002, 0.005, 0.002}},
    {"oculi01.R", "Reyebrow_M", {-0.002, -0.003, -0.002}, {0.002, 0.005, 0.002}},
    {"risorius03.L", "Mouth_Lend", {-0.004, -0.003, -0.003}, {0.006, 0.004, 0.003}},
};

json make_mapping(const std::string& jaw_bone = "jaw") {
  json bones = json::array();
  bones.push_back({{"bone", jaw_bone},
                   {"drive", "rotation"},
                   {"marker", "Chin"},
                   {"rotation", {{{"axis", "x"}, {"driver", "-y"}, {"min_deg", -3}, {"max_deg", 14}}}}});
  for (const PositionBone& b : kPositionBones)
    bones.push_back({{"bone", b.bone},
                     {"marker", b.marker},
                     {"limits",
                      {{"min", {b.min[0], b.min[1], b.min[2]}}, {"max", {b.max[0], b.max[1], b.max[2]}}}}});
  return {{"format", "romface.mapping"}, {"version", 1}, {"method", "rom"},
          {"limits_space", "local"}, {"bones", bones}};
}

struct Fixture {
  std::string profile = kTmp + "/jaw.profile.json";
  std::string mapping = kTmp + "/jaw.mapping.json";
  Take raw;
  json profile_json;
  Fixture() {
    std::system(("mkdir -p " + shell_quote(kTmp)).c_str());
    raw = load_take(kSampleJawTrc);
    profile_json = make_profile(raw);
    write_text(profile, profile_json.dump(1));
    write_text(mapping, make_mapping().dump(1));
  }
};

const Fixture& fixture() {
  static const Fixture f;
  return f;
}

std::string bake_command(const std::string& take, const std::string& out,
                         const std::string& extra = "") {
  const Fixture& f = fixture();
  return std::string(ROMFACE_CLI) + " bake " + shell_quote(take) + " --profile " + shell_quote(f.profile) +
         " --mapping " + shell_quote(f.mapping) + " --model " + shell_quote(kSampleModel) + " -o " + shell_quote(out) +
         " " + extra;
}

// The jaw take baked once, shared by the checks.
struct Baked {
  std::string glb = kTmp + "/jaw.glb";
  std::string take_out = kTmp + "/jaw.take";
  romface_test::ProcessResult result;
  romface_gltf::GltfModel model;
  Baked() {
    std::remove(glb.c_str());
    std::remove(take_out.c_str());
    result = romface_test::run_process(bake_command(kSampleJawTrc, glb, "--take-out " + shell_quote(take_out)));
    std::string error;
    if (result.exit_code == 0) romface_gltf::load_gltf_model(glb, model, error);
  }
};

const Baked& baked() {
  static const Baked b;
  return b;
}

const romface_gltf::AnimationChannel* find_channel(const romface_gltf::GltfModel& model,
                                                   const std::string& node,
                                                   romface_gltf::AnimationPath path) {
  if (model.animations.empty()) return nullptr;
  for (const romface_gltf::AnimationChannel& c : model.animations[0].channels)
    if (model.nodes[size_t(c.target_node)].name == node && c.path == path) return &c;
  return nullptr;
}

double correlation(const std::vector<double>& a, const std::vector<double>& b) {
  double ma = 0, mb = 0;
  for (size_t i = 0; i < a.size(); ++i) ma += a[i] / double(a.size()), mb += b[i] / double(b.size());
  double sab = 0, saa = 0, sbb = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  return sab / std::sqrt(saa * sbb);
}

}  // namespace

TEST_CASE("bake: the jaw take bakes and prints a summary", "[bake]") {
  const Baked& b = baked();
  INFO(b.result.err);
  REQUIRE(b.result.exit_code == 0);
  CHECK(b.result.out.find("1590 frames") != std::string::npos);
  CHECK(b.result.out.find("6 bones driven") != std::string::npos);
  CHECK(b.result.out.find("frames clamped") != std::string::npos);
  CHECK(b.result.out.find("solve:") != std::string::npos);
  for (const PositionBone& bone : kPositionBones)
    CHECK(b.result.out.find(bone.bone) != std::string::npos);
}

TEST_CASE("bake: the output passes the Khronos glTF Validator with 0 errors", "[bake]") {
  const Baked& b = baked();
  REQUIRE(b.result.exit_code == 0);
#if defined(ROMFACE_NODE) && defined(ROMFACE_GLTF_VALIDATOR_DIR)
  std::ifstream module(std::string(ROMFACE_GLTF_VALIDATOR_DIR) + "/package.json");
  INFO("gltf-validator is not installed at " ROMFACE_GLTF_VALIDATOR_DIR
       ": run `sh cmake/bootstrap.sh test`, or `npm install --prefix <build>/npm gltf-validator`");
  REQUIRE(module.good());
  const romface_test::ProcessResult validated = romface_test::run_process(
      std::string(ROMFACE_NODE) + " " + shell_quote(ROMFACE_VALIDATE_GLTF_JS) + " " +
      shell_quote(ROMFACE_GLTF_VALIDATOR_DIR) + " " + shell_quote(b.glb));
  INFO(validated.out << validated.err);
  CHECK(validated.exit_code == 0);
  CHECK(validated.out.find("0 errors") != std::string::npos);
#else
  FAIL("node was not found when CMake configured the tests: the glTF Validator cannot run");
#endif
}

TEST_CASE("bake: one animation named after the take, a LINEAR channel per driven property", "[bake]") {
  const Baked& b = baked();
  REQUIRE(b.result.exit_code == 0);
  const romface_gltf::GltfModel& model = b.model;
  REQUIRE(model.animations.size() == 1);
  CHECK(model.animations[0].name == "AnimFace_JawMoCap");
  CHECK(model.animations[0].channels.size() == 1 + std::size(kPositionBones));
  const auto* jaw = find_channel(model, "jaw", romface_gltf::AnimationPath::rotation);
  REQUIRE(jaw);
  CHECK_FALSE(find_channel(model, "jaw", romface_gltf::AnimationPath::translation));
  for (const PositionBone& bone : kPositionBones) {
    INFO(bone.bone);
    CHECK(find_channel(model, bone.bone, romface_gltf::AnimationPath::translation));
    CHECK_FALSE(find_channel(model, bone.bone, romface_gltf::AnimationPath::rotation));
  }
  for (const romface_gltf::AnimationChannel& c : model.animations[0].channels) {
    CHECK(c.interpolation == romface_gltf::AnimationInterpolation::linear);
    REQUIRE(c.times.size() == 1590);
    for (size_t i = 0; i < c.times.size(); i += 97) CHECK(c.times[i] == Approx(double(i) / 60.0).margin(1e-4));
  }
  CHECK(model.animations[0].duration == Approx(1589.0 / 60.0).margin(1e-3));
  CHECK(model.animations[0].frame_rate_hz == 60.0);  // the take's, in the animation's extras
  // Everything else is kept: the mesh and the skin.
  CHECK(model.mesh.positions.size() == 4038);
  CHECK(model.joints.size() == 63);
}

TEST_CASE("bake: the jaw opens as the chin drops", "[bake]") {
  const Baked& b = baked();
  REQUIRE(b.result.exit_code == 0);
  const auto* jaw = find_channel(b.model, "jaw", romface_gltf::AnimationPath::rotation);
  REQUIRE(jaw);
  const Take& raw = fixture().raw;
  const size_t chin = *raw.find_marker("Chin");
  std::vector<double> angle, drop;
  double largest = 0;
  for (size_t f = 0; f < raw.frame_count(); ++f) {
    const float* q = &jaw->values[f * 4];
    CHECK(std::fabs(q[1]) < 1e-5f);  // about x only
    CHECK(std::fabs(q[2]) < 1e-5f);
    const double degrees = 2.0 * std::atan2(double(q[0]), double(q[3])) * 180.0 / M_PI;
    CHECK(degrees >= -3.0 - 1e-3);
    CHECK(degrees <= 14.0 + 1e-3);
    largest = std::max(largest, degrees);
    angle.push_back(degrees);
    drop.push_back(raw.position(0, chin)[1] - raw.position(f, chin)[1]);
  }
  CHECK(largest > 7.0);  // the take opens the mouth wide
  CHECK(correlation(angle, drop) > 0.9);
}

// The bundled data as the README's demo plays it: the jaw take onto the head with the bundled
// mapping (its attachments), per bone and by the whole-face fit.
TEST_CASE("bake --method solve: the bundled jaw take opens the jaw as rom does, a valid GLB", "[bake]") {
  fixture();  // makes the folder
  std::vector<double> angle[2];
  const char* const methods[] = {"rom", "solve"};
  std::string solve_glb;
  for (int m = 0; m < 2; ++m) {
    const std::string glb = kTmp + "/bundled_" + methods[m] + ".glb";
    const romface_test::ProcessResult r = romface_test::run_process(
        std::string(ROMFACE_CLI) + " bake " + shell_quote(kSampleJawTrc) + " --profile " +
        shell_quote(romface_test::kSampleProfile) + " --mapping " +
        shell_quote(romface_test::kSampleMapping) + " --model " +
        shell_quote(kSampleModel) + " -o " + shell_quote(glb) + " --method " + methods[m]);
    INFO(r.out << r.err);
    REQUIRE(r.exit_code == 0);
    // The fit's residual is reported for solve only.
    CHECK((r.out.find("skin fit residual") != std::string::npos) == (m == 1));
    romface_gltf::GltfModel model;
    std::string error;
    REQUIRE(romface_gltf::load_gltf_model(glb, model, error));
    const auto* jaw = find_channel(model, "jaw", romface_gltf::AnimationPath::rotation);
    REQUIRE(jaw);
    for (size_t f = 0; f < jaw->times.size(); ++f)
      angle[m].push_back(2.0 * std::atan2(double(jaw->values[f * 4]), double(jaw->values[f * 4 + 3])) *
                         180.0 / M_PI);
    if (m == 1) solve_glb = glb;
  }
  REQUIRE(angle[0].size() == angle[1].size());
  const double rom_widest = *std::max_element(angle[0].begin(), angle[0].end());
  const double solve_widest = *std::max_element(angle[1].begin(), angle[1].end());
  INFO("widest jaw: rom " << rom_widest << " degrees, solve " << solve_widest);
  CHECK(rom_widest > 7.0);
  CHECK(solve_widest > 0.8 * rom_widest);
  CHECK(solve_widest < 1.25 * rom_widest);
  CHECK(correlation(angle[0], angle[1]) > 0.95);
#if defined(ROMFACE_NODE) && defined(ROMFACE_GLTF_VALIDATOR_DIR)
  const romface_test::ProcessResult validated = romface_test::run_process(
      std::string(ROMFACE_NODE) + " " + shell_quote(ROMFACE_VALIDATE_GLTF_JS) + " " +
      shell_quote(ROMFACE_GLTF_VALIDATOR_DIR) + " " + shell_quote(solve_glb));
  INFO(validated.out << validated.err);
  CHECK(validated.exit_code == 0);
  CHECK(validated.out.find("0 errors") != std::string::npos);
#endif
}

TEST_CASE("bake: every translation stays within its limits", "[bake]") {
  const Baked& b = baked();
  REQUIRE(b.result.exit_code == 0);
  for (const PositionBone& bone : kPositionBones) {
    const auto* channel = find_channel(b.model, bone.bone, romface_gltf::AnimationPath::translation);
    REQUIRE(channel);
    const int joint = b.model.find_joint(bone.bone);
    REQUIRE(joint >= 0);
    const glm::vec3 rest = b.model.joints[size_t(joint)].rest_local.translation;
    double moved = 0;
    for (size_t f = 0; f < channel->times.size(); ++f)
      for (int a = 0; a < 3; ++a) {
        const double offset = double(channel->values[f * 3 + size_t(a)]) - double(rest[a]);
        INFO(bone.bone << " frame " << f << " axis " << a << " offset " << offset);
        REQUIRE(offset >= bone.min[a] - 1e-6);
        REQUIRE(offset <= bone.max[a] + 1e-6);
        moved = std::max(moved, std::fabs(offset));
      }
    INFO(bone.bone);
    CHECK(moved > 1e-4);  // it does move
  }
}

TEST_CASE("bake: --take-out writes the cleaned take in the runtime's format", "[bake]") {
  const Baked& b = baked();
  REQUIRE(b.result.exit_code == 0);
  romface_take* take = nullptr;
  romface_error error;
  REQUIRE(romface_take_load_file(b.take_out.c_str(), nullptr, &take, &error) == ROMFACE_OK);
  CHECK(romface_take_frame_count(take) == 1590);
  CHECK(romface_take_marker_count(take) == 41);
  CHECK(romface_take_rate_hz(take) == Approx(60.0));
  CHECK((romface_take_flags(take) & ROMFACE_TAKE_CLEANED) != 0);
  CHECK(std::string(romface_take_units(take)) == "mm");
  CHECK(romface_take_marker_index(take, "Chin") >= 0);
  romface_take_destroy(take);
}

TEST_CASE("bake: usage and data errors", "[bake]") {
  const Fixture& f = fixture();
  const std::string out = kTmp + "/error.glb";
  SECTION("--help") {
    const auto r = romface_test::run_process(std::string(ROMFACE_CLI) + " bake --help");
    CHECK(r.exit_code == 0);
    CHECK(r.out.find("--take-out") != std::string::npos);
  }
  SECTION("an unknown --method is a usage error") {
    const auto r = romface_test::run_process(bake_command(kSampleJawTrc, out, "--method romm"));
    CHECK(r.exit_code == 2);
    CHECK(r.err.find("romm") != std::string::npos);
  }
  SECTION("a missing take names the file") {
    const std::string missing = kTmp + "/no_such_take.trc";
    const auto r = romface_test::run_process(bake_command(missing, out));
    CHECK(r.exit_code == 1);
    CHECK(r.err.find(missing) != std::string::npos);
  }
  SECTION("a model without a skin names the file") {
    const std::string model = kTmp + "/no_skin.gltf";
    write_text(model, R"({"asset": {"version": "2.0"}, "scenes": [{"nodes": [0]}],
                         "nodes": [{"name": "jaw"}]})");
    const auto r = romface_test::run_process(std::string(ROMFACE_CLI) + " bake " + shell_quote(kSampleJawTrc) +
                                             " --profile " + shell_quote(f.profile) + " --mapping " +
                                             shell_quote(f.mapping) + " --model " + shell_quote(model) +
                                             " -o " + shell_quote(out));
    CHECK(r.exit_code == 1);
    CHECK(r.err.find(model) != std::string::npos);
    CHECK(r.err.find("skin") != std::string::npos);
  }
  SECTION("a mapping bone that is not in the model: the runtime's did-you-mean") {
    const std::string mapping = kTmp + "/typo.mapping.json";
    write_text(mapping, make_mapping("jaww").dump());
    const auto r = romface_test::run_process(std::string(ROMFACE_CLI) + " bake " + shell_quote(kSampleJawTrc) +
                                             " --profile " + shell_quote(f.profile) + " --mapping " +
                                             shell_quote(mapping) + " --model " + shell_quote(kSampleModel) +
                                             " -o " + shell_quote(out));
    CHECK(r.exit_code == 1);
    CHECK(r.err.find("jaww") != std::string::npos);
    CHECK(r.err.find("did you mean \"jaw\"") != std::string::npos);
  }
  SECTION("the output may not overwrite an input") {
    const auto r = romface_test::run_process(bake_command(kSampleJawTrc, f.profile));
    CHECK(r.exit_code == 2);
  }
  SECTION("a bad cleaning block names the profile and the JSON path once") {
    json profile = f.profile_json;
    profile["cleaning"]["filter"] = {{"cutoff_hz", 10}, {"order", 13}};
    const std::string bad = kTmp + "/bad_cleaning.profile.json";
    write_text(bad, profile.dump());
    const auto r = romface_test::run_process(std::string(ROMFACE_CLI) + " bake " + shell_quote(kSampleJawTrc) +
                                             " --profile " + shell_quote(bad) + " --mapping " +
                                             shell_quote(f.mapping) + " --model " + shell_quote(kSampleModel) +
                                             " -o " + shell_quote(out));
    INFO(r.err);
    CHECK(r.exit_code == 1);
    CHECK(r.err == "romface bake: " + bad + ": cleaning.filter.order: must be between 1 and 12\n");
  }
}

TEST_CASE("bake: a 5747-frame x 37-marker take bakes (whole process, time printed)", "[bake][speed]") {
  // The thesis' take size, built from the AnimFace jaw take: 37 of its markers, played forwards
  // and backwards, at 120 Hz.
  const Fixture& f = fixture();
  Take big;
  big.marker_names.assign(f.raw.marker_names.begin(), f.raw.marker_names.begin() + 37);
  big.data_rate_hz = big.camera_rate_hz = 120.0;
  const size_t frames = 5747;
  big.resize(0, 37);
  for (size_t frame = 0; frame < frames; ++frame) {
    const size_t cycle = frame % (2 * f.raw.frame_count());
    const size_t source = cycle < f.raw.frame_count() ? cycle : 2 * f.raw.frame_count() - 1 - cycle;
    big.frame_numbers.push_back(long(frame + 1));
    big.times.push_back(double(frame) / 120.0);
    for (size_t m = 0; m < 37; ++m)
      for (int a = 0; a < 3; ++a) big.positions.push_back(f.raw.position(source, m)[a]);
  }
  const std::string take = kTmp + "/big.trc";
  romface::tools::TakeError error;
  REQUIRE(romface::tools::save_trc(take, big, error));
  const std::string out = kTmp + "/big.glb";
  // CPU time (user + system) of the whole process, which a shared, loaded machine does not
  // inflate the way it inflates wall time; wall time is reported beside it.
  double best_cpu = 1e9, best_wall = 1e9;
  for (int run = 0; run < 3; ++run) {
    rusage before{}, after{};
    getrusage(RUSAGE_CHILDREN, &before);
    const auto start = std::chrono::steady_clock::now();
    const auto r = romface_test::run_process(bake_command(take, out));
    const double wall =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    getrusage(RUSAGE_CHILDREN, &after);
    const auto ms = [](const timeval& t) { return double(t.tv_sec) * 1e3 + double(t.tv_usec) / 1e3; };
    const double cpu = ms(after.ru_utime) - ms(before.ru_utime) + ms(after.ru_stime) - ms(before.ru_stime);
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    CHECK(r.out.find("5747 frames") != std::string::npos);
    best_cpu = std::min(best_cpu, cpu);
    best_wall = std::min(best_wall, wall);
  }
  WARN("bake of 5747 frames x 37 markers, best of 3, whole process: " << best_cpu << " ms CPU, "
       << best_wall << " ms wall");
  // Speed is a benchmark figure (bench/bench_tools.sh), not a pass/fail test on a shared machine.
}
