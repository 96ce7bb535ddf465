// `romface clean`: exit codes 0/1/2 and their messages, atomic output (a failing run leaves no
// file, an input is never overwritten), per-step statistics, and a synthetic take with known gaps
// and known rigid head motion cleaned end to end: the stable markers land on their reference,
// face motion relative to the head is kept; --take-out writes a loadable cleaned take; --profile
// cleans exactly as a profile was built.
#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "folder_names.h"
#include "romface/romface.h"
#include "run_process.h"
#include "sample_data.h"
#include "temp_dir.h"
#include "synthetic_face.h"
#include "take_io.h"
#include "trc.h"

using nlohmann::json;
using romface::tools::Take;
using romface::tools::TakeError;
using romface_test::kSampleJawTrc;

namespace {

const romface_test::TempDir kTemp("cli_clean");  // per process: cases run in parallel
const std::string& kTmp = kTemp.path();

std::string cli() { return romface_test::cli_command(); }
std::string q(const std::string& s) { return romface_test::shell_quote(s); }

std::string tmp(const std::string& name) { return kTemp.file(name); }

bool exists(const std::string& path) { return std::filesystem::exists(path); }

// Nothing but `keep` in the temp folder that starts with `stem` (no leftover .tmp files).
bool no_leftovers(const std::string& stem) {
  return romface_test::names_in(kTmp, [&](const std::string& name) {
           return name.rfind(stem, 0) == 0 && name.find(".tmp") != std::string::npos;
         }).empty();
}

Take load(const std::string& path) {
  Take take;
  TakeError error;
  const bool ok = romface::tools::load_trc(path, take, error);
  INFO(error.to_string());
  REQUIRE(ok);
  return take;
}

// The synthetic face with known gaps, written once.
struct Fixture {
  romface_test::SyntheticFace face = romface_test::make_synthetic_face();
  std::string path = tmp("face.trc");
  Fixture() {
    romface_test::blank(face.take, face.index("LEyebrowMid"), 100, 5);  // filled by --max-gap 10
    romface_test::blank(face.take, face.index("LPuffer"), 200, 30);     // left
    TakeError error;
    REQUIRE(romface::tools::save_trc(path, face.take, error));
  }
};

const char* kStableList =
    "FaceRobot_LEar,FaceRobot_REar,FaceRobot_RBHD,FaceRobot_LBHD,FaceRobot_LForehead,"
    "FaceRobot_RForehead,FaceRobot_NoseBridge,FaceRobot_NoseTip";

}  // namespace

TEST_CASE("clean --help, and usage errors exit 2") {
  auto r = romface_test::run_process(cli() + " clean --help");
  CHECK(r.exit_code == 0);
  for (const char* flag : {"--max-gap", "--cutoff", "--no-filter", "--order", "--filter", "--stable", "--stable-preset", "--jaw",
                           "--lower-lip", "--jaw-method", "--rest-frame", "--rest-range", "--take-out",
                           "--profile"})
    CHECK(r.out.find(flag) != std::string::npos);
  const std::string out = tmp("usage.out.trc");
  struct Case {
    std::string args;
    std::string message;
  } cases[] = {
      {"", "take is required"},
      {q(kSampleJawTrc), "nothing to write: give -o OUT.trc|OUT.c3d|OUT.take and/or --take-out OUT.take"},
      {q(kSampleJawTrc) + " -o " + out + " --max-gap -3", "--max-gap"},
      {q(kSampleJawTrc) + " -o " + out + " --cutoff -1", "--cutoff"},
      {q(kSampleJawTrc) + " -o " + out + " --cutoff 0 --order 4",
       "--order shapes the low-pass, and --cutoff 0 turns it off"},
      {q(kSampleJawTrc) + " -o " + out + " --no-filter --cutoff 4", "--cutoff excludes --no-filter"},
      {q(kSampleJawTrc) + " -o " + out + " --cutoff 6 --order 20", "--order"},
      {q(kSampleJawTrc) + " -o " + out + " --stable A,B", "--stable needs at least 3 markers, 2 given"},
      {q(kSampleJawTrc) + " -o " + out + " --stable-preset vicon", "--stable-preset"},
      {q(kSampleJawTrc) + " -o " + out + " --stable-preset facerobot --stable A,B,C", "excludes"},
      {q(kSampleJawTrc) + " -o " + out + " --jaw A,B,C", "--jaw needs --lower-lip"},
      {q(kSampleJawTrc) + " -o " + out + " --lower-lip A", "--lower-lip needs --jaw"},
      {q(kSampleJawTrc) + " -o " + out + " --jaw A,B,C --lower-lip D --jaw-method spline", "--jaw-method"},
      {q(kSampleJawTrc) + " -o " + out + " --rest-range 10", "--rest-range \"10\": expected A:B"},
      {q(kSampleJawTrc) + " -o " + out + " --rest-range 9:3", "B is before A"},
      {q(kSampleJawTrc) + " -o " + out + " --rest-frame 3 --rest-range 1:2", "excludes"},
      {q(kSampleJawTrc) + " -o " + q(kSampleJawTrc), "is also an input: refusing to overwrite it"},
      {q(kSampleJawTrc) + " -o " + out + " --bogus", "--bogus"},
  };
  for (const Case& c : cases) {
    INFO("romface clean " << c.args);
    r = romface_test::run_process(cli() + " clean " + c.args);
    CHECK(r.exit_code == 2);
    CHECK(r.err.find(c.message) != std::string::npos);
    INFO(r.err);
    CHECK_FALSE(exists(out));
  }
}

TEST_CASE("clean: data errors exit 1, name the culprit and leave no output") {
  const Fixture fixture;
  const std::string out = tmp("error.out.trc");
  std::filesystem::remove(out);
  struct Case {
    std::string args;
    std::string message;
  } cases[] = {
      {tmp("nope.trc") + " -o " + out, tmp("nope.trc") + ": cannot open: No such file or directory"},
      {q(fixture.path) + " -o " + out +
           " --stable FaceRobot_LEar,FaceRobot_REar,FaceRobot_LForhead",
       fixture.path + ": stable marker \"FaceRobot_LForhead\" is not in the take (did you mean "
                      "\"FaceRobot_LForehead\"?)"},
      {q(fixture.path) + " -o " + out + " --stable-preset facerobot --rest-frame 600",
       fixture.path + ": rest frame 600 is outside the take (frames 0..599)"},
      {q(fixture.path) + " -o " + out + " --cutoff 70", fixture.path + ": low-pass filter: "},
      {q(fixture.path) + " -o " + out + " --jaw-preset facerobot --jaw-method thesis --stable FaceRobot_LEar,FaceRobot_REar,FaceRobot_NoseTip --rest-range 0:1000",
       "rest frames 0..1000 is outside the take"},
      {q(kSampleJawTrc) + " -o " + out + " --stable-preset facerobot",
       "stable marker \"FaceRobot_LEar\" is not in the take"},
  };
  for (const Case& c : cases) {
    INFO("romface clean " << c.args);
    const auto r = romface_test::run_process(cli() + " clean " + c.args);
    INFO(r.err);
    CHECK(r.exit_code == 1);
    CHECK(r.err.find("romface clean: ") == 0);
    CHECK(r.err.find(c.message) != std::string::npos);
    CHECK_FALSE(exists(out));
  }
  // A malformed take: file:line:column.
  const std::string bad = tmp("bad.trc");
  {
    std::ofstream f(bad, std::ios::binary);
    f << "PathFileType\t4\t(X/Y/Z)\tbad.trc\nDataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\n"
         "120\t120\t1\t1\tmm\nFrame#\tTime\tA\t\t\n\t\tX1\tY1\tZ1\n\n1\t0\t1\t2\tx\n";
  }
  const auto r = romface_test::run_process(cli() + " clean " + q(bad) + " -o " + out);
  CHECK(r.exit_code == 1);
  CHECK(r.err.find(bad + ":7:9: field \"x\" is not a number (marker A, Z)") != std::string::npos);
  CHECK_FALSE(exists(out));
  // An unwritable output: exit 1, nothing left behind.
  const auto w = romface_test::run_process(cli() + " clean " + q(fixture.path) + " -o " +
                                           tmp("no/such/dir/out.trc"));
  CHECK(w.exit_code == 1);
  CHECK(w.err.find("cannot write") != std::string::npos);
  CHECK(no_leftovers("error.out"));
}

TEST_CASE("clean: output == input is refused and the input is untouched") {
  const Fixture fixture;
  const std::string before = romface_test::read_text_file(fixture.path);
  // Same file under another spelling.
  const std::string other = kTmp + "/./face.trc";
  auto r = romface_test::run_process(cli() + " clean " + q(fixture.path) + " -o " + q(other) + " --max-gap 3");
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("refusing to overwrite") != std::string::npos);
  r = romface_test::run_process(cli() + " clean " + q(fixture.path) + " --take-out " + q(fixture.path));
  CHECK(r.exit_code == 2);
  CHECK(romface_test::read_text_file(fixture.path) == before);
}

TEST_CASE("clean: a synthetic take with known gaps and rigid head motion") {
  const Fixture fixture;
  const std::string out = tmp("face.clean.trc");
  const std::string baked = tmp("face.clean.take");
  const auto r = romface_test::run_process(cli() + " clean " + q(fixture.path) + " -o " + q(out) +
                                           " --take-out " + q(baked) + " --max-gap 10 --stable " +
                                           kStableList);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(r.err.empty());  // no progress bar: stderr is not a terminal
  // Per-step statistics: per marker axis, 3 gaps of 5 frames filled, 3 of 30 left.
  CHECK(r.out.find("gap fill (cubic spline, max 10 frames): 3 gaps filled (15 samples), 3 left (90 samples), per marker axis") !=
        std::string::npos);
  CHECK(r.out.find("left: FaceRobot_LPuffer frames 200..229 (30 frames, too long)") != std::string::npos);
  CHECK(r.out.find("stabilisation (8 markers): 600 frames stabilised, 0 failed; residual RMS per frame median ") !=
        std::string::npos);
  CHECK(r.out.find("wrote " + out) != std::string::npos);

  const Take cleaned = load(out);
  const romface_test::SyntheticFace& face = fixture.face;
  REQUIRE(cleaned.frame_count() == 600);
  REQUIRE(cleaned.marker_names == face.take.marker_names);
  CHECK(cleaned.frame_numbers == face.take.frame_numbers);
  double worst_stable = 0, worst_face = 0;
  for (std::size_t f = 0; f < cleaned.frame_count(); ++f)
    for (std::size_t m = 0; m < cleaned.marker_count(); ++m) {
      if (!cleaned.present(f, m)) continue;
      const double* p = cleaned.position(f, m);
      const double d = romface_test::distance({p[0], p[1], p[2]}, face.stabilised(f, m));
      double& worst = m < 7 || m == 22 ? worst_stable : worst_face;  // the stable ones
      worst = std::max(worst, d);
    }
  CHECK(worst_stable < 1e-3);
  CHECK(worst_face < 0.05);  // the filled gap's spline error included
  CHECK_FALSE(cleaned.present(210, face.index("LPuffer")));
  CHECK(cleaned.present(102, face.index("LEyebrowMid")));

  // The baked take: the runtime loads it, flagged cleaned, same frames.
  romface_take* take = nullptr;
  romface_error error{};
  REQUIRE(romface_take_load_file(baked.c_str(), nullptr, &take, &error) == ROMFACE_OK);
  CHECK(romface_take_frame_count(take) == 600);
  CHECK(romface_take_marker_count(take) == 37);
  CHECK((romface_take_flags(take) & ROMFACE_TAKE_CLEANED) != 0);
  CHECK(romface_take_rate_hz(take) == 120.0);
  const float* frame = romface_take_frame_markers(take, 300);
  const double* p = cleaned.position(300, 5);
  CHECK(double(frame[15]) == Approx(p[0]).margin(1e-3));
  romface_take_destroy(take);
}

TEST_CASE("clean --json, jaw removal through the CLI, and --profile re-cleans as the profile was built") {
  const Fixture fixture;
  const std::string out = tmp("face.jaw.trc");
  auto r = romface_test::run_process(cli() + " clean " + q(fixture.path) + " -o " + q(out) +
                                     " --max-gap 10 --cutoff 20 --stable-preset facerobot "
                                     "--jaw-preset facerobot --rest-range 0:4 --json");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const json stats = json::parse(r.out);
  CHECK(stats["gap_fill"]["gaps_filled"] == 3);
  CHECK(stats["stabilisation"]["frames_stabilised"] == 600);
  CHECK(stats["stabilisation"]["rms_max"].get<double>() < 0.05);
  CHECK(stats["hierarchy"]["method"] == "rigid");
  CHECK(stats["hierarchy"]["frames_failed"] == 0);
  CHECK(stats["filter"]["order"] == 4);
  CHECK(stats["filter"]["type"] == "adaptive");
  CHECK(stats["filter"]["event_samples"].is_number_unsigned());

  // Build a profile with the same settings, then clean with --profile: the same take comes out.
  const std::string profile = tmp("face.profile.json");
  r = romface_test::run_process(cli() + " profile " + q(fixture.path) + " -o " + q(profile) +
                                " --max-gap 10 --cutoff 20 --stable-preset facerobot "
                                "--jaw-preset facerobot --rest-range 0:4");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const std::string again = tmp("face.again.trc");
  r = romface_test::run_process(cli() + " clean " + q(fixture.path) + " -o " + q(again) +
                                " --profile " + q(profile));
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(r.out.find("settings and references of " + profile) != std::string::npos);
  CHECK(romface_test::read_text_file(again) == romface_test::read_text_file(out));
  // --profile and cleaning flags do not mix.
  r = romface_test::run_process(cli() + " clean " + q(fixture.path) + " -o " + q(again) +
                                " --profile " + q(profile) + " --max-gap 3");
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("either --profile or cleaning flags") != std::string::npos);

  // The thesis jaw method runs through the CLI too.
  r = romface_test::run_process(cli() + " clean " + q(fixture.path) + " -o " + q(tmp("face.thesis.trc")) +
                                " --stable-preset facerobot --jaw FaceRobot_Chin,FaceRobot_LJawEnd,FaceRobot_RJawEnd "
                                "--lower-lip FaceRobot_LipLower --jaw-method thesis");
  INFO(r.err);
  CHECK(r.exit_code == 0);
  CHECK(r.out.find("jaw removal (thesis, 3 jaw markers, 1 children): 0 frames failed") != std::string::npos);
}

TEST_CASE("clean: the real AnimFace jaw take with its own stable markers") {
  const std::string out = tmp("jaw.clean.trc");
  const auto r = romface_test::run_process(
      cli() + " clean " + q(kSampleJawTrc) + " -o " + q(out) +
      " --max-gap 10 --cutoff 12 --stable ForeHead_M,ForeHead_L,ForeHead_R,NoseTop --rest-range 0:9");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(r.out.find("1590 frames stabilised, 0 failed") != std::string::npos);
  const Take cleaned = load(out);
  CHECK(cleaned.frame_count() == 1590);
  CHECK(cleaned.marker_count() == 41);
}

TEST_CASE("clean: the same bytes and statistics on 1, 2 or 5 threads, with --sync, and --threads checked") {
  // The AnimFace jaw take: 1590 frames, so rows are written in several pieces per thread.
  const std::string flags =
      " --max-gap 10 --cutoff 12 --stable ForeHead_M,ForeHead_L,ForeHead_R,NoseTop --rest-range 0:9 "
      "--jaw Chin,Chin_L2,Chin_R2 --lower-lip Mouth_Down,Mouth_DownL,Mouth_DownR";
  std::string first_text, first_out;
  for (const char* threads : {"1", "2", "5"}) {
    INFO(threads << " threads");
    const std::string out = tmp(std::string("jaw.threads") + threads + ".trc");
    const auto r = romface_test::run_process(cli() + " clean " + q(kSampleJawTrc) + " -o " + q(out) + flags +
                                             " --threads " + threads + (threads[0] == '2' ? " --sync" : ""));
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    const std::string text = romface_test::read_text_file(out);
    const std::string report = r.out.substr(0, r.out.find("wrote "));
    if (first_text.empty()) {
      first_text = text;
      first_out = report;
    }
    CHECK(text == first_text);
    CHECK(report == first_out);
  }
  CHECK(first_text.size() > 500000);
  const auto bad = romface_test::run_process(cli() + " clean " + q(kSampleJawTrc) + " -o " +
                                             q(tmp("never.trc")) + " --threads 65");
  CHECK(bad.exit_code == 2);
  CHECK(bad.err.find("--threads") != std::string::npos);
  CHECK_FALSE(exists(tmp("never.trc")));
}

TEST_CASE("clean: the streamed writer writes exactly what format_trc writes") {
  const Fixture fixture;
  for (const char* decimals : {"6", "3"}) {
    const std::string out = tmp("face.same.trc");
    // --no-filter: the take as it was read, through the writer.
    const auto r = romface_test::run_process(cli() + " clean " + q(fixture.path) + " -o " + q(out) +
                                             " --no-filter --decimals " + decimals);
    REQUIRE(r.exit_code == 0);
    romface::tools::TrcWriteOptions options;
    options.decimals = std::stoi(decimals);
    CHECK(romface_test::read_text_file(out) == romface::tools::format_trc(load(fixture.path), options));
  }
}

TEST_CASE("clean: the fast number writer matches to_chars on awkward values") {
  Take take;
  take.marker_names = {"A", "B", "C"};
  const std::size_t frames = 4000;
  take.resize(frames, 3);
  take.data_rate_hz = take.camera_rate_hz = 100.0;
  std::uint64_t state = 12345;
  const double specials[] = {0.0, -0.0, 0.0000005, -0.0000005, 1.2345675, 2.5e-7, -2.5e-7, 0.5, 1.5,
                             -1e-12, 999999.9999995, 1e12, -3.7e14, 123456789.123456789, 1e-300};
  for (std::size_t f = 0; f < frames; ++f) {
    take.frame_numbers[f] = long(f) + 1;
    take.times[f] = double(f) / 100.0;
    for (std::size_t c = 0; c < 9; ++c) {
      state = state * 6364136223846793005ull + 1442695040888963407ull;
      const double u = double(state >> 11) / 9007199254740992.0;
      double v = (u - 0.5) * std::pow(10.0, double(state % 13) - 4.0);
      if (c == 0) v = specials[f % (sizeof specials / sizeof specials[0])];
      if (c == 1) v = std::round(v * 1e6) / 1e6 + 5e-7;  // near ties of the 6th decimal
      if (c == 2) v = double(long(f) - 2000) * 0.0000005;
      take.positions[f * 9 + c] = v;
    }
  }
  const std::string path = tmp("awkward.trc");
  TakeError error;
  romface::tools::TrcWriteOptions shortest;
  shortest.decimals = -1;  // the input keeps every bit
  REQUIRE(romface::tools::save_trc(path, take, error, shortest));
  for (const char* decimals : {"6", "0", "9", "2"}) {
    INFO("decimals " << decimals);
    const std::string out = tmp("awkward.out.trc");
    const auto r = romface_test::run_process(cli() + " clean " + q(path) + " -o " + q(out) +
                                             " --no-filter --decimals " + decimals);
    REQUIRE(r.exit_code == 0);
    romface::tools::TrcWriteOptions options;
    options.decimals = std::stoi(decimals);
    CHECK(romface_test::read_text_file(out) == romface::tools::format_trc(load(path), options));
  }
}

TEST_CASE("clean -o OUT.c3d / OUT.take: the format by the extension, the same cleaned floats") {
  const Fixture fixture;
  const std::string flags = " --max-gap 10 --cutoff 10 --stable " + std::string(kStableList);
  const std::string trc = tmp("fmt.clean.trc"), c3d = tmp("fmt.clean.c3d"), baked = tmp("fmt.clean.take");
  for (const std::string& out : {trc, c3d, baked}) {
    INFO(out);
    const auto r = romface_test::run_process(cli() + " clean " + q(fixture.path) + " -o " + q(out) +
                                             " --decimals 12" + flags);
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    CHECK(r.out.find("wrote " + out) != std::string::npos);
  }
  romface::tools::Take from_c3d, from_take, from_trc;
  TakeError error;
  REQUIRE(romface::tools::load_take(c3d, from_c3d, error));
  REQUIRE(romface::tools::load_take(baked, from_take, error));
  REQUIRE(romface::tools::load_take(trc, from_trc, error));
  CHECK(from_c3d.format == romface::tools::TakeFormat::c3d);
  CHECK(from_take.format == romface::tools::TakeFormat::baked);
  REQUIRE(from_c3d.positions.size() == from_trc.positions.size());
  std::size_t different = 0;
  for (std::size_t i = 0; i < from_trc.positions.size(); ++i) {
    const double t = from_trc.positions[i], c = from_c3d.positions[i], b = from_take.positions[i];
    if (std::isnan(t)) {
      different += std::isnan(c) && std::isnan(b) ? 0 : 1;
      continue;
    }
    // C3D and .take hold the float nearest the cleaned double (which 12 decimals all but keep).
    different += c == b && c == static_cast<double>(static_cast<float>(t)) ? 0 : 1;
  }
  CHECK(different == 0);
  // Cleaning a C3D writes the same TRC as cleaning the TRC it holds the floats of.
  const std::string trc_of_c3d = tmp("fmt.of_c3d.trc"), from_c3d_trc = tmp("fmt.from_c3d.trc");
  REQUIRE(romface::tools::save_trc(trc_of_c3d, from_c3d, error, {-1, false}));
  auto r = romface_test::run_process(cli() + " clean " + q(c3d) + " -o " + q(from_c3d_trc) + flags);
  REQUIRE(r.exit_code == 0);
  const std::string from_its_trc = tmp("fmt.from_its_trc.trc");
  r = romface_test::run_process(cli() + " clean " + q(trc_of_c3d) + " -o " + q(from_its_trc) + flags);
  REQUIRE(r.exit_code == 0);
  CHECK(romface_test::read_text_file(from_c3d_trc) == romface_test::read_text_file(from_its_trc));

  // An unknown extension is a usage error, and --help says TRC or C3D.
  r = romface_test::run_process(cli() + " clean " + q(fixture.path) + " -o " + q(tmp("fmt.csv")) + flags);
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("-o " + tmp("fmt.csv") + ": unknown take format: the name must end in .trc, .c3d or .take") !=
        std::string::npos);
  CHECK_FALSE(exists(tmp("fmt.csv")));
  r = romface_test::run_process(cli() + " clean --help");
  CHECK(r.out.find("TRC or C3D") != std::string::npos);
  CHECK(r.out.find("OUT.trc|OUT.c3d|OUT.take") != std::string::npos);
  CHECK(r.out.find("--subject") != std::string::npos);
  CHECK(r.out.find("--keep-origin") != std::string::npos);
}
