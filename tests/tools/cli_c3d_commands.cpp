// Every command that reads a take gives the same result on a C3D as on the TRC it came from:
// inspect, clean, profile, bake, report, stream. The C3D is `romface convert` of the bundled
// AnimFace jaw TRC. A C3D stores floats, the TRC 4-decimal doubles, so two comparisons:
//   - against "the float TRC": the C3D's own values written as a TRC with shortest round-trip
//     decimals (its C3D bytes equal the C3D's: it holds exactly the same floats and frames). Here
//     every output is the same, byte for byte (after the input's name is swapped where an output
//     quotes it);
//   - against the bundled TRC itself: inspect is the same; cleaned positions, profile figures and
//     baked poses differ by the float rounding of the input (at most 3.1e-5 mm per coordinate,
//     values below 1024 mm), carried through linear filters and rigid fits: they are compared
//     within 1e-3 mm (30 times the input's rounding, far below marker noise); stream sends
//     floats, so its packets are the same.
#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "gltf_model.h"
#include "run_process.h"
#include "sample_data.h"
#include "stream_receiver.h"
#include "take_io.h"
#include "temp_dir.h"
#include "trc.h"

using nlohmann::json;
using romface::tools::Take;
using romface::tools::TakeError;
using romface_test::kSampleData;
using romface_test::kSampleJawTrc;
using romface_test::kSampleMapping;
using romface_test::kSampleModel;
using romface_test::kSampleProfile;

namespace {

const romface_test::TempDir kTemp("cli_c3d_commands");
// The AnimFace profile's own cleaning (samples/data/README.md), with a small gap-fill.
const std::string kCleaning =
    " --max-gap 10 --cutoff 6 --stable NoseTop,NoseHead,Leye_Inside,Reye_Inside --rest-range 0:29";
constexpr double kTolerance = 1e-3;  // mm: see the header comment

std::string cli() { return romface_test::cli_command(); }
std::string q(const std::string& s) { return romface_test::shell_quote(s); }

romface_test::ProcessResult run(const std::string& args) {
  const auto r = romface_test::run_process(cli() + " " + args);
  INFO("romface " << args << "\n" << r.err);
  REQUIRE(r.exit_code == 0);
  return r;
}

Take load(const std::string& path) {
  Take take;
  TakeError error;
  const bool ok = romface::tools::load_take(path, take, error);
  INFO(error.to_string());
  REQUIRE(ok);
  return take;
}

std::string replace_all(std::string text, const std::string& from, const std::string& to) {
  for (std::size_t at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size()))
    text.replace(at, from.size(), to);
  return text;
}

// The inputs, made once per process: c3d/jaw.c3d and float/jaw.trc (the same stem, so a baked
// animation is named "jaw" from both).
struct Inputs {
  std::string c3d = kTemp.file("c3d/jaw.c3d");
  std::string floats = kTemp.file("float/jaw.trc");
  Inputs() {
    std::filesystem::create_directories(kTemp.path() + "/c3d");
    std::filesystem::create_directories(kTemp.path() + "/float");
    run("convert " + q(kSampleJawTrc) + " -o " + q(c3d));
    const Take take = load(c3d);
    TakeError error;
    romface::tools::TrcWriteOptions shortest;
    shortest.decimals = -1;
    REQUIRE(romface::tools::save_trc(floats, take, error, shortest));
  }
};

const Inputs& inputs() {
  static const Inputs i;
  return i;
}

// Every number of `a` within `tolerance` of `b`'s, everything else equal.
void check_close(const json& a, const json& b, double tolerance, const std::string& path = "") {
  INFO(path);
  if (a.is_number() && b.is_number()) {
    CHECK(std::abs(a.get<double>() - b.get<double>()) <= tolerance);
    return;
  }
  REQUIRE(a.type() == b.type());
  if (a.is_object()) {
    REQUIRE(a.size() == b.size());
    for (auto it = a.begin(); it != a.end(); ++it) {
      REQUIRE(b.contains(it.key()));
      check_close(*it, b.at(it.key()), tolerance, path + "/" + it.key());
    }
  } else if (a.is_array()) {
    REQUIRE(a.size() == b.size());
    for (std::size_t i = 0; i < a.size(); ++i) check_close(a[i], b[i], tolerance, path + "/" + std::to_string(i));
  } else {
    CHECK(a == b);
  }
}

double worst_difference(const Take& a, const Take& b) {
  REQUIRE(a.positions.size() == b.positions.size());
  double worst = 0.0;
  for (std::size_t i = 0; i < a.positions.size(); ++i) {
    if (std::isnan(a.positions[i]) != std::isnan(b.positions[i])) return INFINITY;
    if (!std::isnan(a.positions[i])) worst = std::max(worst, std::abs(a.positions[i] - b.positions[i]));
  }
  return worst;
}

}  // namespace

TEST_CASE("C3D commands: the float TRC holds exactly the C3D's floats (its C3D is the same bytes)") {
  const Inputs& in = inputs();
  const std::string again = kTemp.file("float/jaw.c3d");
  run("convert " + q(in.floats) + " -o " + q(again));
  CHECK(romface_test::read_text_file(again) == romface_test::read_text_file(in.c3d));
  const Take c3d = load(in.c3d), floats = load(in.floats), trc = load(kSampleJawTrc);
  CHECK(worst_difference(c3d, floats) == 0.0);
  CHECK(c3d.times == floats.times);
  CHECK(worst_difference(c3d, trc) < 3.1e-5);
}

TEST_CASE("C3D commands: inspect gives the TRC's frames, rate, units and gaps") {
  const Inputs& in = inputs();
  json c3d = json::parse(run("inspect " + q(in.c3d) + " --json").out);
  json trc = json::parse(run("inspect " + q(kSampleJawTrc) + " --json").out);
  json floats = json::parse(run("inspect " + q(in.floats) + " --json").out);
  CHECK(c3d["format"] == "C3D");
  CHECK(trc["format"] == "TRC");
  for (json* j : {&c3d, &trc, &floats}) {
    j->erase("format");
    j->erase("system");
  }
  CHECK(c3d == trc);
  CHECK(c3d == floats);
}

TEST_CASE("C3D commands: clean writes the same TRC, C3D and statistics") {
  const Inputs& in = inputs();
  for (const char* ext : {"trc", "c3d"}) {
    INFO(ext);
    const std::string from_c3d = kTemp.file(std::string("clean.c3d.") + ext);
    const std::string from_floats = kTemp.file(std::string("clean.float.") + ext);
    const std::string from_trc = kTemp.file(std::string("clean.trc.") + ext);
    const auto a = run("clean " + q(in.c3d) + " -o " + q(from_c3d) + kCleaning);
    const auto b = run("clean " + q(in.floats) + " -o " + q(from_floats) + kCleaning);
    run("clean " + q(kSampleJawTrc) + " -o " + q(from_trc) + kCleaning);
    CHECK(romface_test::read_text_file(from_c3d) == romface_test::read_text_file(from_floats));
    CHECK(replace_all(replace_all(a.out, in.c3d, "IN"), from_c3d, "OUT") ==
          replace_all(replace_all(b.out, in.floats, "IN"), from_floats, "OUT"));
    CHECK(worst_difference(load(from_c3d), load(from_trc)) <= kTolerance);
  }
}

TEST_CASE("C3D commands: profile writes the same profile bytes, within 1e-3 mm of the TRC profile") {
  const Inputs& in = inputs();
  const std::string from_c3d = kTemp.file("c3d.profile.json"), from_floats = kTemp.file("float.profile.json"),
                    from_trc = kTemp.file("trc.profile.json");
  run("profile " + q(in.c3d) + " -o " + q(from_c3d) + kCleaning + " --range percentile:0.5");
  run("profile " + q(in.floats) + " -o " + q(from_floats) + kCleaning + " --range percentile:0.5");
  run("profile " + q(kSampleJawTrc) + " -o " + q(from_trc) + kCleaning + " --range percentile:0.5");
  // The profile quotes its take's path (provenance); the rest is the same bytes.
  const std::string c3d_text = romface_test::read_text_file(from_c3d);
  CHECK(c3d_text.find(in.c3d) != std::string::npos);
  CHECK(replace_all(c3d_text, in.c3d, in.floats) == romface_test::read_text_file(from_floats));
  check_close(json::parse(replace_all(c3d_text, in.c3d, kSampleJawTrc)),
              json::parse(romface_test::read_text_file(from_trc)), kTolerance);
}

TEST_CASE("C3D commands: bake writes the same model bytes, poses within 1e-3 of the TRC bake") {
  const Inputs& in = inputs();
  const std::string tail = " --profile " + q(kSampleProfile) + " --mapping " + q(kSampleMapping) + " --model " + q(kSampleModel);
  const std::string from_c3d = kTemp.file("c3d.glb"), from_floats = kTemp.file("float.glb"),
                    from_trc = kTemp.file("trc.glb");
  const auto a = run("bake " + q(in.c3d) + " -o " + q(from_c3d) + tail);
  run("bake " + q(in.floats) + " -o " + q(from_floats) + tail);
  run("bake " + q(kSampleJawTrc) + " -o " + q(from_trc) + tail);
  CHECK(a.out.find("baked jaw: 1590 frames at 60 Hz") != std::string::npos);
  CHECK(romface_test::read_text_file(from_c3d) == romface_test::read_text_file(from_floats));
  romface_gltf::GltfModel c3d, trc;
  std::string error;
  REQUIRE(romface_gltf::load_gltf_model(from_c3d, c3d, error));
  REQUIRE(romface_gltf::load_gltf_model(from_trc, trc, error));
  REQUIRE(c3d.animations.size() == 1);
  REQUIRE(trc.animations.size() == 1);
  const auto& ca = c3d.animations[0].channels;
  const auto& ta = trc.animations[0].channels;
  REQUIRE(ca.size() == ta.size());
  REQUIRE(!ca.empty());
  double worst_value = 0.0, worst_time = 0.0;
  for (std::size_t c = 0; c < ca.size(); ++c) {
    REQUIRE(ca[c].values.size() == ta[c].values.size());
    for (std::size_t i = 0; i < ca[c].values.size(); ++i)
      worst_value = std::max(worst_value, double(std::abs(ca[c].values[i] - ta[c].values[i])));
    for (std::size_t i = 0; i < ca[c].times.size(); ++i)
      worst_time = std::max(worst_time, double(std::abs(ca[c].times[i] - ta[c].times[i])));
  }
  CHECK(worst_value <= kTolerance);  // model units and quaternion components
  CHECK(worst_time <= 1e-5);          // the TRC's Time column has 5 decimals; C3D's is (frame - 1) / 60
}

TEST_CASE("C3D commands: report draws the same picture") {
  const Inputs& in = inputs();
  const std::string from_c3d = kTemp.file("c3d.svg"), from_floats = kTemp.file("float.svg");
  run("report " + q(kSampleProfile) + " " + q(in.c3d) + " -o " + q(from_c3d));
  run("report " + q(kSampleProfile) + " " + q(in.floats) + " -o " + q(from_floats));
  const std::string svg = romface_test::read_text_file(from_c3d);
  CHECK(svg.find("jaw.c3d") != std::string::npos);  // the take's name is drawn
  CHECK(replace_all(svg, "jaw.c3d", "jaw.trc") == romface_test::read_text_file(from_floats));
}

TEST_CASE("C3D commands: stream sends the TRC's names and floats") {
  const Inputs& in = inputs();
  const Take trc = load(kSampleJawTrc);
  for (const std::string& path : {in.c3d, kSampleJawTrc}) {
    INFO(path);
    romface::tools::StreamReceiver receiver;
    std::string error;
    REQUIRE(receiver.open("127.0.0.1:0", error));
    const auto r = run("stream " + q(path) + " --to 127.0.0.1:" + std::to_string(receiver.port()) +
                       " --frames 20 --start 400 --rate 1000");
    CHECK(r.out.find("41 markers, 1590 frames at 60 Hz (mm)") != std::string::npos);
    std::size_t frames = 0;
    for (;;) {
      const uint64_t before = receiver.counters().received;
      const std::size_t accepted = receiver.poll(1);
      if (receiver.counters().received == before) break;
      if (accepted != 1) continue;
      const auto& latest = receiver.latest();
      const std::size_t row = 400 + static_cast<std::size_t>(latest.frame_number - 400);
      REQUIRE(latest.markers.size() == 41 * 3);
      for (std::size_t m = 0; m < 41; ++m)
        for (std::size_t c = 0; c < 3; ++c)
          REQUIRE(latest.markers[3 * m + c] == static_cast<float>(trc.position(row, m)[c]));
      ++frames;
    }
    CHECK(frames == 20);
    CHECK(receiver.stream_marker_names() == trc.marker_names);
  }
}
