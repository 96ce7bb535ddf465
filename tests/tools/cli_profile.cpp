// `romface profile`: exit codes 0/1/2 and their messages, atomic output, the written profile
// loading in the runtime with its stabilisation, hierarchy, cleaning block and provenance, rest
// frame/range and minmax/percentile ranges on a synthetic take, several takes.
#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "clean.h"
#include "romface/romface.h"
#include "run_process.h"
#include "sample_data.h"
#include "temp_dir.h"
#include "synthetic_face.h"
#include "trc.h"

using nlohmann::json;
using romface::tools::Take;
using romface::tools::TakeError;
using romface_test::kSampleJawTrc;

namespace {

const romface_test::TempDir kTemp("cli_profile");  // per process: cases run in parallel
const std::string& kTmp = kTemp.path();

std::string cli() { return romface_test::cli_command(); }
std::string q(const std::string& s) { return romface_test::shell_quote(s); }

std::string tmp(const std::string& name) { return kTemp.file(name); }

std::string write_face(const std::string& name, const romface_test::SyntheticFaceOptions& options = {}) {
  romface_test::SyntheticFace face = romface_test::make_synthetic_face(options);
  romface_test::blank(face.take, face.index("LPuffer"), 100, 6);
  const std::string path = tmp(name);
  TakeError error;
  REQUIRE(romface::tools::save_trc(path, face.take, error));
  return path;
}

json read_json(const std::string& path) { return json::parse(romface_test::read_text_file(path)); }

// A take whose values are known exactly: marker A x = f, y = 100 - f, z = 5 over 101 frames.
std::string write_ramp(const std::string& name) {
  Take take;
  take.marker_names = {"A", "B"};
  take.resize(101, 2);
  take.data_rate_hz = take.camera_rate_hz = 100.0;
  for (std::size_t f = 0; f < 101; ++f) {
    take.frame_numbers[f] = long(f) + 1;
    take.times[f] = double(f) / 100.0;
    double* a = take.position(f, 0);
    a[0] = double(f);
    a[1] = 100.0 - double(f);
    a[2] = 5.0;
    double* b = take.position(f, 1);
    b[0] = f == 60 ? 1000.0 : 0.5;
    b[1] = 1.0;
    b[2] = 2.0;
  }
  const std::string path = tmp(name);
  TakeError error;
  REQUIRE(romface::tools::save_trc(path, take, error));
  return path;
}

}  // namespace

TEST_CASE("profile --help, and usage errors exit 2 and write nothing") {
  auto r = romface_test::run_process(cli() + " profile --help");
  CHECK(r.exit_code == 0);
  for (const char* flag : {"--range", "--rest-frame", "--rest-range", "--stable-preset", "--max-gap",
                           "--filter", "--minmax-markers"})
    CHECK(r.out.find(flag) != std::string::npos);
  const std::string ramp = write_ramp("ramp.trc");
  const std::string out = tmp("usage.profile.json");
  std::filesystem::remove(out);
  struct Case {
    std::string args;
    std::string message;
  } cases[] = {
      {"", "takes is required"},
      {q(ramp), "--output is required"},
      {q(ramp) + " -o " + q(out) + " --range median", "--range \"median\": expected minmax or percentile:P with 0 <= P < 50"},
      {q(ramp) + " -o " + q(out) + " --range percentile:", "--range \"percentile:\": expected"},
      {q(ramp) + " -o " + q(out) + " --range percentile:60", "expected minmax or percentile:P"},
      {q(ramp) + " -o " + q(out) + " --rest-range 3-9", "--rest-range \"3-9\": expected A:B"},
      {q(ramp) + " -o " + q(out) + " --rest-frame x", "--rest-frame"},
      {q(ramp) + " -o " + q(out) + " --no-filter --filter adaptive",
       "--filter shapes the low-pass, and --no-filter turns it off"},
      {q(ramp) + " -o " + q(out) + " --cutoff 5 --filter bessel", "--filter"},
      {q(ramp) + " -o " + q(out) + " --minmax-markers A,,B", "--minmax-markers: empty marker name"},
      {q(ramp) + " -o " + q(ramp), "is also an input: refusing to overwrite it"},
      {q(ramp) + " " + q(out) + " -o " + q(out), "is also an input"},
  };
  for (const Case& c : cases) {
    INFO("romface profile " << c.args);
    r = romface_test::run_process(cli() + " profile " + c.args);
    INFO(r.err);
    CHECK(r.exit_code == 2);
    CHECK(r.err.find(c.message) != std::string::npos);
    CHECK_FALSE(std::filesystem::exists(out));
  }
}

TEST_CASE("profile: data errors exit 1, name the culprit and leave no output") {
  const std::string face = write_face("face.trc");
  const std::string ramp = write_ramp("ramp.trc");
  const std::string out = tmp("error.profile.json");
  std::filesystem::remove(out);
  struct Case {
    std::string args;
    std::string message;
  } cases[] = {
      {q(tmp("missing.trc")) + " -o " + q(out), tmp("missing.trc") + ": cannot open"},
      {q(face) + " -o " + q(out) + " --rest-frame 600",
       face + ": rest frame 600 is outside the take (frames 0..599)"},
      {q(face) + " -o " + q(out) + " --rest-range 590:700",
       face + ": rest frames 590..700 is outside the take (frames 0..599)"},
      {q(face) + " -o " + q(out) + " --stable FaceRobot_LEar,FaceRobot_REar,FaceRobot_Nosebridge",
       face + ": stable marker \"FaceRobot_Nosebridge\" is not in the take (did you mean "
              "\"FaceRobot_NoseBridge\"?)"},
      {q(face) + " " + q(ramp) + " -o " + q(out),
       ramp + ": marker \"FaceRobot_LEar\" of " + face + " is not in this take"},
      {q(face) + " -o " + q(out) + " --cutoff 100", face + ": low-pass filter: "},
      {q(face) + " -o " + q(out) + " --range percentile:1 --minmax-markers FaceRobot_LEyelidUper",
       face + ": --minmax-markers: marker \"FaceRobot_LEyelidUper\" is not in the take (did you "
              "mean \"FaceRobot_LEyelidUpper\"?)"},
  };
  for (const Case& c : cases) {
    INFO("romface profile " << c.args);
    const auto r = romface_test::run_process(cli() + " profile " + c.args);
    INFO(r.err);
    CHECK(r.exit_code == 1);
    CHECK(r.err.find("romface profile: " + c.message) == 0);
    CHECK_FALSE(std::filesystem::exists(out));
  }
}

TEST_CASE("profile: min/rest/max on a known take (rest frame or range, minmax or percentile)") {
  const std::string ramp = write_ramp("ramp.trc");
  const std::string out = tmp("ramp.profile.json");
  // The known values unfiltered: --no-filter (the default low-pass would round the ramp's ends
  // and the spike).
  auto run = [&](const std::string& flags) {
    const auto r = romface_test::run_process(cli() + " profile " + q(ramp) + " -o " + q(out) +
                                             " --no-filter " + flags);
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    return read_json(out);
  };
  json p = run("");
  CHECK(p["markers"][0]["rest"] == json::array({0.0, 100.0, 5.0}));
  CHECK(p["markers"][0]["min"] == json::array({0.0, 0.0, 5.0}));
  CHECK(p["markers"][0]["max"] == json::array({100.0, 100.0, 5.0}));
  CHECK(p["markers"][1]["max"][0] == 1000.0);
  p = run("--rest-frame 40");
  CHECK(p["markers"][0]["rest"] == json::array({40.0, 60.0, 5.0}));
  p = run("--rest-range 10:20");
  CHECK(p["markers"][0]["rest"] == json::array({15.0, 85.0, 5.0}));
  p = run("--rest-frame 50 --range percentile:0.5");
  CHECK(p["markers"][0]["min"][0].get<double>() == Approx(0.5));
  CHECK(p["markers"][0]["max"][0].get<double>() == Approx(99.5));
  CHECK(p["markers"][1]["max"][0].get<double>() == Approx(500.25));  // halfway to the spike
  CHECK(p["provenance"]["range"] == json{{"method", "percentile"}, {"low", 0.5}, {"high", 99.5}});
  p = run("--rest-frame 50 --range percentile:1");
  CHECK(p["markers"][1]["max"][0].get<double>() == 0.5);  // the spike is out
  // Percentile ranges still contain the rest (widened).
  p = run("--rest-frame 60 --range percentile:5");
  CHECK(p["markers"][1]["rest"][0] == 1000.0);
  CHECK(p["markers"][1]["max"][0] == 1000.0);
  CHECK(p["markers"][0]["min"][0].get<double>() == Approx(5.0));
}

TEST_CASE("profile: a cleaned, stabilised FaceRobot profile loads in the runtime and records how it was built") {
  const std::string face = write_face("face.trc");
  const std::string out = tmp("face.profile.json");
  const auto r = romface_test::run_process(
      cli() + " profile " + q(face) + " -o " + q(out) +
      " --max-gap 10 --cutoff 20 --order 2 --stable-preset facerobot --jaw-preset facerobot"
      " --rest-range 0:9 --range percentile:0.5");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(r.out.find("600 frames stabilised, 0 failed") != std::string::npos);
  CHECK(r.out.find("profile: 37 markers, rest frames 0..9 of " + face + ", range percentile:0.5") !=
        std::string::npos);
  CHECK(r.out.find("wrote " + out) != std::string::npos);

  romface_profile* profile = nullptr;
  romface_error error{};
  REQUIRE(romface_profile_load_file(out.c_str(), nullptr, &profile, &error) == ROMFACE_OK);
  CHECK(romface_profile_marker_count(profile) == 37);
  CHECK(romface_profile_stable_marker_count(profile) == 8);
  CHECK(romface_profile_rate_hz(profile) == 120.0);
  romface_profile_destroy(profile);

  const json p = read_json(out);
  std::vector<std::string> keys;
  for (auto it = p.begin(); it != p.end(); ++it) keys.push_back(it.key());
  CHECK(keys == std::vector<std::string>{"cleaning", "format", "hierarchy", "markers", "provenance",
                                         "rate_hz", "stabilisation", "units", "version"});
  CHECK(romface_test::read_text_file(out).rfind("{\n  \"format\": \"romface.profile\",\n  \"version\": 1,", 0) == 0);
  CHECK(p["cleaning"]["gap_fill"]["max_gap"] == 10);
  CHECK(p["cleaning"]["filter"]["type"] == "adaptive");  // the default
  CHECK(p["cleaning"]["filter"]["order"] == 2);
  CHECK(p["cleaning"]["filter"]["cutoff_hz"] == 20.0);
  CHECK(r.out.find("low-pass (adaptive: Butterworth order 2, 20 Hz, 48 Hz in fast events, zero-phase)") !=
        std::string::npos);
  // With a percentile the eyelids keep min/max, and the profile says so.
  CHECK(r.out.find("min/max kept (blinks are extremes, not spikes): FaceRobot_LEyelidLower, "
                   "FaceRobot_LEyelidUpper, FaceRobot_REyelidLower, FaceRobot_REyelidUpper") !=
        std::string::npos);
  CHECK(p["provenance"]["range"]["minmax_markers"].size() == 4);
  CHECK(p["cleaning"]["rest"] == json{{"first_frame", 0}, {"last_frame", 9}});
  CHECK(p["hierarchy"]["children"].size() == 3);
  CHECK(p["provenance"]["tool"] == "romface profile");
  CHECK(p["provenance"]["takes"][0]["file"] == face);
  CHECK(p["provenance"]["takes"][0]["frames"] == 600);
  CHECK(p["provenance"]["rest"]["take"] == face);
  romface::tools::CleanSettings settings;
  std::string message;
  REQUIRE(romface::tools::cleaning_from_json(p["cleaning"], settings, message));
  CHECK(settings.stable.size() == 8);
  CHECK(settings.jaw_method == romface::tools::JawMethod::rigid);
  // Every marker's rest lies within its range.
  for (const json& m : p["markers"])
    for (int k = 0; k < 3; ++k) {
      CHECK(m["min"][k].get<double>() <= m["rest"][k].get<double>());
      CHECK(m["rest"][k].get<double>() <= m["max"][k].get<double>());
    }
}

TEST_CASE("profile --filter butterworth: recorded, and differs from the adaptive default") {
  const std::string face = write_face("filter_face.trc");
  auto run = [&](const std::string& extra, const std::string& name) {
    const std::string out = tmp(name);
    const auto r = romface_test::run_process(cli() + " profile " + q(face) + " -o " + q(out) +
                                             " --max-gap 10 --cutoff 10" + extra + " -q");
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    return read_json(out);
  };
  const json butterworth = run(" --filter butterworth", "butterworth.profile.json");
  const json adaptive = run("", "adaptive.profile.json");
  CHECK(butterworth["cleaning"]["filter"]["type"] == "butterworth");
  CHECK(adaptive["cleaning"]["filter"]["type"] == "adaptive");
  romface::tools::CleanSettings settings;
  std::string message;
  REQUIRE(romface::tools::cleaning_from_json(butterworth["cleaning"], settings, message));
  CHECK(settings.filter == romface::tools::FilterType::butterworth);
  // Without a percentile no marker is singled out.
  CHECK_FALSE(adaptive["provenance"]["range"].contains("minmax_markers"));
}

TEST_CASE("profile: several takes share the first take's stabilisation reference") {
  const std::string first = write_face("first.trc");
  romface_test::SyntheticFaceOptions shorter;
  shorter.frames = 240;
  shorter.expression_mm = 6.0;  // a wider range in the second take
  const std::string second = write_face("second.trc", shorter);
  const std::string both = tmp("both.profile.json");
  const std::string alone = tmp("alone.profile.json");
  auto r = romface_test::run_process(cli() + " profile " + q(first) + " " + q(second) + " -o " + q(both) +
                                     " --stable-preset facerobot --rest-frame 3");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  r = romface_test::run_process(cli() + " profile " + q(first) + " -o " + q(alone) +
                                " --stable-preset facerobot --rest-frame 3 -q");
  REQUIRE(r.exit_code == 0);
  CHECK(r.out.empty());
  const json p = read_json(both), a = read_json(alone);
  CHECK(p["stabilisation"] == a["stabilisation"]);
  CHECK(p["markers"][10]["rest"] == a["markers"][10]["rest"]);
  CHECK(p["provenance"]["takes"].size() == 2);
  CHECK(p["provenance"]["takes"][1]["frames"] == 240);
  // The second take's stronger expressions widen the ranges of face markers.
  const double width_both = p["markers"][10]["max"][1].get<double>() - p["markers"][10]["min"][1].get<double>();
  const double width_alone = a["markers"][10]["max"][1].get<double>() - a["markers"][10]["min"][1].get<double>();
  CHECK(width_both > width_alone + 2.0);
  // Stable markers stay put in both takes.
  for (std::size_t m : {0u, 1u, 2u, 3u}) {
    const json& marker = p["markers"][m];
    for (int k = 0; k < 3; ++k)
      CHECK(marker["max"][k].get<double>() - marker["min"][k].get<double>() < 2e-3);
  }
}

TEST_CASE("profile: the real AnimFace jaw take") {
  const std::string out = tmp("animface.profile.json");
  const auto r = romface_test::run_process(
      cli() + " profile " + q(kSampleJawTrc) + " -o " + q(out) +
      " --max-gap 10 --cutoff 12 --stable ForeHead_M,ForeHead_L,ForeHead_R,NoseTop --rest-range 0:9");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  romface_profile* profile = nullptr;
  romface_error error{};
  REQUIRE(romface_profile_load_file(out.c_str(), nullptr, &profile, &error) == ROMFACE_OK);
  CHECK(romface_profile_marker_count(profile) == 41);
  CHECK(romface_profile_rate_hz(profile) == 60.0);
  romface_profile_destroy(profile);
}

TEST_CASE("profile --clean-out: the cleaned takes of the same pass, written only on success") {
  const std::string face = write_face("cleanout_face.trc");
  const std::string flags = " --max-gap 10 --cutoff 12 --stable-preset facerobot --jaw-preset facerobot --rest-range 0:9";
  const std::string folder = tmp("cleaned");
  std::filesystem::create_directories(folder);
  const std::string cleaned = folder + "/cleanout_face.clean.trc";
  std::filesystem::remove(cleaned);
  auto r = romface_test::run_process(cli() + " profile " + q(face) + " -o " + q(tmp("cleanout.profile.json")) +
                                     flags + " --clean-out " + q(folder));
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(r.out.find("wrote " + cleaned) != std::string::npos);
  // The first take's cleaned TRC is byte for byte what `romface clean` writes with the same flags.
  const std::string alone = tmp("cleanout_face.alone.trc");
  r = romface_test::run_process(cli() + " clean " + q(face) + " -o " + q(alone) + flags);
  REQUIRE(r.exit_code == 0);
  CHECK(romface_test::read_text_file(cleaned) == romface_test::read_text_file(alone));

  SECTION("usage errors exit 2: not a folder, two takes onto one file") {
    r = romface_test::run_process(cli() + " profile " + q(face) + " -o " + q(tmp("x.json")) +
                                  " --clean-out " + q(tmp("no-such-folder")));
    CHECK(r.exit_code == 2);
    CHECK(r.err.find("--clean-out " + tmp("no-such-folder") + ": not a folder") != std::string::npos);
    std::filesystem::create_directories(tmp("other"));
    std::filesystem::copy_file(face, tmp("other/cleanout_face.trc"),
                               std::filesystem::copy_options::overwrite_existing);
    r = romface_test::run_process(cli() + " profile " + q(face) + " " + q(tmp("other/cleanout_face.trc")) +
                                  " -o " + q(tmp("x.json")) + " --clean-out " + q(folder));
    CHECK(r.exit_code == 2);
    CHECK(r.err.find("two takes would both be written to") != std::string::npos);
  }
  SECTION("a data error writes no cleaned take") {
    std::filesystem::remove(cleaned);
    r = romface_test::run_process(cli() + " profile " + q(face) + " -o " + q(tmp("x.json")) +
                                  " --max-gap 10 --stable FaceRobot_Nope,FaceRobot_LEar,FaceRobot_REar"
                                  " --clean-out " + q(folder));
    CHECK(r.exit_code == 1);
    CHECK(r.err.find("stable marker \"FaceRobot_Nope\" is not in the take") != std::string::npos);
    CHECK_FALSE(std::filesystem::exists(cleaned));
  }
}

TEST_CASE("profile --clean-format c3d|take: the same pass's cleaned takes as clean writes them") {
  const std::string face = write_face("format_face.trc");
  const std::string flags = " --max-gap 10 --cutoff 12 --stable-preset facerobot --rest-range 0:9";
  const std::string folder = tmp("cleaned_formats");
  std::filesystem::create_directories(folder);
  for (const char* format : {"c3d", "take"}) {
    INFO(format);
    const std::string cleaned = folder + "/format_face.clean." + format;
    std::filesystem::remove(cleaned);
    auto r = romface_test::run_process(cli() + " profile " + q(face) + " -o " + q(tmp("format.profile.json")) +
                                       flags + " --clean-out " + q(folder) + " --clean-format " + format);
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    CHECK(r.out.find("wrote " + cleaned) != std::string::npos);
    const std::string alone = tmp(std::string("format_face.alone.") + format);
    r = romface_test::run_process(cli() + " clean " + q(face) + " -o " + q(alone) + flags);
    REQUIRE(r.exit_code == 0);
    CHECK(romface_test::read_text_file(cleaned) == romface_test::read_text_file(alone));
  }
  // The .take is flagged cleaned; the C3D reads back as C3D.
  romface_take* baked = nullptr;
  romface_error error;
  REQUIRE(romface_take_load_file((folder + "/format_face.clean.take").c_str(), nullptr, &baked, &error) == ROMFACE_OK);
  CHECK((romface_take_flags(baked) & ROMFACE_TAKE_CLEANED) != 0);
  romface_take_destroy(baked);
  const auto r = romface_test::run_process(cli() + " inspect " + q(folder + "/format_face.clean.c3d") + " --json");
  REQUIRE(r.exit_code == 0);
  CHECK(json::parse(r.out)["format"] == "C3D");

  SECTION("usage errors exit 2: a format without --clean-out, an unknown format") {
    auto bad = romface_test::run_process(cli() + " profile " + q(face) + " -o " + q(tmp("y.json")) +
                                         " --clean-format c3d");
    CHECK(bad.exit_code == 2);
    CHECK(bad.err.find("--clean-format needs --clean-out FOLDER") != std::string::npos);
    bad = romface_test::run_process(cli() + " profile " + q(face) + " -o " + q(tmp("y.json")) +
                                    " --clean-out " + q(folder) + " --clean-format fbx");
    CHECK(bad.exit_code == 2);
    CHECK(bad.err.find("--clean-format") != std::string::npos);
    CHECK_FALSE(std::filesystem::exists(tmp("y.json")));
  }
}
