// `romface convert`: TRC, C3D and .take in every direction through the real executable: the
// bundled AnimFace take to C3D and back within its 4 decimals, C3D -> C3D byte for byte, missing
// samples surviving every format, the warnings on what C3D cannot keep, the reading flags; usage
// errors exit 2 (an unknown output extension, --decimals for a C3D, overwriting the input), data
// errors exit 1 (a missing input, a take C3D cannot hold, an unwritable folder), and a failed
// run leaves no file and no temporary file behind.
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include "c3d.h"
#include "folder_names.h"
#include "run_process.h"
#include "sample_data.h"
#include "synthetic_face.h"
#include "take_io.h"
#include "temp_dir.h"
#include "trc.h"

using romface::tools::Take;
using romface::tools::TakeError;
using romface_test::kSampleJawTrc;

namespace {

const romface_test::TempDir kTemp("cli_convert");
const std::string kLooped = std::string(ROMFACE_TEST_DATA_DIR) + "/real-c3d/pyc3d_my-looped-motion.c3d";

std::string cli() { return romface_test::cli_command(); }
std::string q(const std::string& s) { return romface_test::shell_quote(s); }
std::string tmp(const std::string& name) { return kTemp.file(name); }
bool exists(const std::string& path) { return std::filesystem::exists(path); }

romface_test::ProcessResult convert(const std::string& args) {
  return romface_test::run_process(cli() + " convert " + args);
}

// No temporary file of any output in the folder.
std::size_t temp_files() {
  return romface_test::names_in(kTemp.path(), [](const std::string& name) {
           return name.find(".tmp") != std::string::npos;
         }).size();
}

Take load(const std::string& path) {
  Take take;
  TakeError error;
  const bool ok = romface::tools::load_take(path, take, error);
  INFO(error.to_string());
  REQUIRE(ok);
  return take;
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  REQUIRE(out.good());
}

// The largest |a - b| over present samples; -1 when the missing samples differ.
double worst_difference(const Take& a, const Take& b) {
  REQUIRE(a.frame_count() == b.frame_count());
  REQUIRE(a.marker_count() == b.marker_count());
  double worst = 0.0;
  for (std::size_t f = 0; f < a.frame_count(); ++f)
    for (std::size_t m = 0; m < a.marker_count(); ++m) {
      if (a.present(f, m) != b.present(f, m)) return -1.0;
      if (!a.present(f, m)) continue;
      for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(a.position(f, m)[c] - b.position(f, m)[c]));
    }
  return worst;
}

}  // namespace

TEST_CASE("convert --help names the formats and the reading flags") {
  const auto r = convert("--help");
  CHECK(r.exit_code == 0);
  for (const char* text : {"TRC", "C3D", ".take", "--decimals", "--subject", "--rate-from", "--keep-origin", "-o"})
    CHECK(r.out.find(text) != std::string::npos);
  const auto top = romface_test::run_process(cli() + " --help");
  CHECK(top.out.find("convert") != std::string::npos);
}

TEST_CASE("convert: usage errors exit 2, data errors exit 1, and leave no file behind") {
  const std::string out = tmp("never.c3d");
  std::filesystem::remove(out);
  struct Case {
    std::string args;
    int exit_code;
    std::string message;
  } cases[] = {
      {q(kSampleJawTrc), 2, "--output is required"},
      {"-o " + q(out), 2, "take is required"},
      {q(kSampleJawTrc) + " -o " + q(tmp("jaw.xyz")), 2,
       "romface convert: -o " + tmp("jaw.xyz") + ": unknown take format: the name must end in .trc, .c3d or .take"},
      {q(kSampleJawTrc) + " -o " + q(kSampleJawTrc), 2,
       "romface convert: output " + kSampleJawTrc + " is also an input: refusing to overwrite it"},
      {q(kSampleJawTrc) + " -o " + q(out) + " --decimals 3", 2,
       "romface convert: --decimals is for TRC output; " + out + " is C3D"},
      {q(kSampleJawTrc) + " -o " + q(out) + " --rate-from frames", 2, "--rate-from"},
      {q(kSampleJawTrc) + " -o " + q(out) + " --decimals 13", 2, "--decimals"},
      {q(tmp("nope.trc")) + " -o " + q(out), 1,
       "romface convert: " + tmp("nope.trc") + ": cannot open: No such file or directory"},
      // The folder is checked before the input is read: the same message for every format.
      {q(kSampleJawTrc) + " -o " + q(tmp("no/such/folder/x.c3d")), 1,
       "romface convert: " + tmp("no/such/folder/x.c3d") + ": cannot write: No such file or directory (folder " +
           tmp("no/such/folder") + ")\n"},
      {q(kSampleJawTrc) + " -o " + q(tmp("no/such/folder/x.take")), 1,
       "romface convert: " + tmp("no/such/folder/x.take") + ": cannot write: No such file or directory (folder " +
           tmp("no/such/folder") + ")\n"},
  };
  for (const Case& c : cases) {
    INFO("romface convert " << c.args);
    const auto r = convert(c.args);
    INFO(r.err);
    CHECK(r.exit_code == c.exit_code);
    CHECK(r.err.find(c.message) != std::string::npos);
    CHECK(r.out.empty());
    CHECK_FALSE(exists(out));
  }
  // Not a take.
  const std::string text = tmp("notes.trc");
  write_text(text, "hello\n");
  auto r = convert(q(text) + " -o " + q(out));
  CHECK(r.exit_code == 1);
  CHECK(r.err.find(text + ": not a take: neither C3D") != std::string::npos);
  // A coordinate no float can hold: the TRC reader refuses it (the C3D writer would too), and
  // nothing is written.
  romface_test::SyntheticFace face = romface_test::make_synthetic_face();
  face.take.position(3, 2)[1] = 1e300;
  const std::string huge = tmp("huge.trc");
  TakeError error;
  REQUIRE(romface::tools::save_trc(huge, face.take, error, {-1, false}));
  r = convert(q(huge) + " -o " + q(out));
  CHECK(r.exit_code == 1);
  CHECK(r.err.find("romface convert: " + huge + ":10:") != std::string::npos);  // frame 4's row
  CHECK(r.err.find(": field \"1e+300\" is beyond a 32-bit float's range (marker FaceRobot_RBHD, Y)") !=
        std::string::npos);
  CHECK_FALSE(exists(out));
  CHECK(temp_files() == 0);
  // The input is never touched when refused.
  const std::string copy = tmp("jaw.trc");
  std::filesystem::copy_file(kSampleJawTrc, copy, std::filesystem::copy_options::overwrite_existing);
  r = convert(q(copy) + " -o " + q(kTemp.path() + "/./jaw.trc"));
  CHECK(r.exit_code == 2);
  CHECK(romface_test::read_text_file(copy) == romface_test::read_text_file(kSampleJawTrc));
}

TEST_CASE("convert: the AnimFace TRC to C3D and back keeps its 4 decimals, C3D -> C3D is byte for byte") {
  const std::string c3d = tmp("jaw.c3d"), again = tmp("jaw.again.c3d"), back = tmp("jaw.back.trc");
  auto r = convert(q(kSampleJawTrc) + " -o " + q(c3d));
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(r.out == "wrote " + c3d + ": C3D, 1590 frames, 41 markers, 60 Hz, mm (from " + kSampleJawTrc + ", TRC)\n");
  CHECK(r.err.empty());  // the Time column's 5 decimals are (frame - 1) / 60 to 1% of a frame
  r = convert(q(c3d) + " -o " + q(again));
  REQUIRE(r.exit_code == 0);
  CHECK(romface_test::read_text_file(again) == romface_test::read_text_file(c3d));
  r = convert(q(c3d) + " -o " + q(back) + " --decimals 4");
  REQUIRE(r.exit_code == 0);
  CHECK(r.out == "wrote " + back + ": TRC, 1590 frames, 41 markers, 60 Hz, mm (from " + c3d + ", C3D)\n");
  const Take original = load(kSampleJawTrc), returned = load(back), read = load(c3d);
  CHECK(read.format == romface::tools::TakeFormat::c3d);
  CHECK(returned.marker_names == original.marker_names);
  CHECK(returned.frame_numbers == original.frame_numbers);
  // 4 decimals: the float nearest each value is within 3.1e-5 of it (values below 1024), so
  // rounded back to 4 decimals it is the TRC's value again.
  CHECK(worst_difference(original, returned) == 0.0);
  CHECK(worst_difference(original, read) < 0.5e-4);
  CHECK(worst_difference(original, read) > 0.0);  // float rounding is there, and small
  CHECK(temp_files() == 0);
}

TEST_CASE("convert: missing samples survive TRC -> C3D -> .take -> TRC, the floats kept") {
  romface_test::SyntheticFace face = romface_test::make_synthetic_face();
  romface_test::blank(face.take, 4, 30, 10);
  romface_test::blank(face.take, 0, 0, 3);  // at the start
  face.take.position(599, 36)[2] = std::numeric_limits<double>::quiet_NaN();
  const std::string trc = tmp("gappy.trc"), c3d = tmp("gappy.c3d"), baked = tmp("gappy.take"),
                    back = tmp("gappy.back.trc");
  TakeError error;
  REQUIRE(romface::tools::save_trc(trc, face.take, error));
  REQUIRE(convert(q(trc) + " -o " + q(c3d)).exit_code == 0);
  REQUIRE(convert(q(c3d) + " -o " + q(baked)).exit_code == 0);
  auto r = convert(q(baked) + " -o " + q(back) + " --decimals 9");
  REQUIRE(r.exit_code == 0);
  CHECK(r.out.find("(from " + baked + ", .take)") != std::string::npos);
  const Take original = load(trc), via_c3d = load(c3d), via_take = load(baked), returned = load(back);
  for (const Take* take : {&via_c3d, &via_take, &returned}) {
    CHECK_FALSE(take->present(35, 4));
    CHECK_FALSE(take->present(0, 0));
    CHECK_FALSE(take->present(599, 36));
    CHECK(take->present(40, 4));
    CHECK(worst_difference(original, *take) >= 0.0);  // the same samples missing
  }
  // C3D and .take hold the same floats; 9 decimals hold them to within half a unit of the 9th
  // decimal, plus half a double's ulp from parsing the decimal back (values below 1000: < 1e-13).
  CHECK(worst_difference(via_c3d, via_take) == 0.0);
  CHECK(worst_difference(via_take, returned) <= 0.5e-9 + 1e-13);
  CHECK(via_take.times == via_c3d.times);
}

TEST_CASE("convert: warnings on what C3D cannot keep, and the reading flags") {
  // Frames counted from 0, a Time column that is not (frame - 1) / rate, (0, 0, 0) samples, a
  // marker name with ':'.
  const std::string odd = tmp("odd.trc");
  write_text(odd,
             "PathFileType\t4\t(X/Y/Z)\todd.trc\n"
             "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\n"
             "100\t100\t3\t2\tmm\n"
             "Frame#\tTime\tHead:Chin\t\t\tNose\t\t\n"
             "\t\tX1\tY1\tZ1\tX2\tY2\tZ2\n"
             "\n"
             "0\t0.5\t1\t2\t3\t0\t0\t0\n"
             "1\t0.51\t1\t2\t3\t4\t5\t6\n"
             "2\t0.52\t1\t2\t3\t4\t5\t6\n");
  const std::string c3d = tmp("odd.c3d");
  auto r = convert(q(odd) + " -o " + q(c3d));
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  // The C3D writer's warnings name the output (every C3D output prints them).
  CHECK(r.err.find("warning: " + c3d + ": frame numbers start at 0; C3D frames start at 1 (written as 1..3)") !=
        std::string::npos);
  CHECK(r.err.find("warning: " + c3d + ": the take's times are not (frame number - 1) / rate (line 7, frame 1: "
                   "0.5 s, not 0 s); C3D keeps no times: they are lost") != std::string::npos);
  CHECK(r.err.find("warning: " + c3d + ": 1 samples are exactly (0, 0, 0); C3D readers take them for missing") !=
        std::string::npos);
  CHECK(r.err.find("warning: " + c3d + ": marker \"Head:Chin\" has a ':'") != std::string::npos);
  // Read back: one subject "Head" (prefix stripped), the origin sample missing unless kept.
  const std::string inspect = cli() + " inspect " + q(c3d) + " --json";
  r = romface_test::run_process(inspect);
  REQUIRE(r.exit_code == 0);
  CHECK(r.out.find("\"name\": \"Chin\"") != std::string::npos);
  CHECK(r.out.find("\"missing_frames\": 1") != std::string::npos);
  r = romface_test::run_process(inspect + " --keep-origin");
  REQUIRE(r.exit_code == 0);
  CHECK(r.out.find("\"missing_frames\": 1") == std::string::npos);
  // A flag for another format is ignored with a warning.
  r = convert(q(odd) + " -o " + q(tmp("odd.take")) + " --subject Matt --keep-origin");
  CHECK(r.exit_code == 0);
  CHECK(r.err.find("warning: --subject is for C3D files; " + odd + " is TRC: ignored") != std::string::npos);
  CHECK(r.err.find("warning: --keep-origin is for C3D files; " + odd + " is TRC: ignored") != std::string::npos);
  r = convert(q(c3d) + " -o " + q(tmp("odd.back.trc")) + " --rate-from time");
  CHECK(r.exit_code == 0);
  CHECK(r.err.find("warning: --rate-from is for TRC files; " + c3d + " is C3D: ignored") != std::string::npos);
  // --rate-from is a TRC flag: accepted for a TRC without the "ignored" warning (what the rate
  // then is, is the TRC reader's business: trc_read.cpp tests it).
  const std::string slow = tmp("slow.trc");
  write_text(slow,
             "PathFileType\t4\t(X/Y/Z)\tslow.trc\n"
             "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\n"
             "250\t250\t3\t1\tmm\n"
             "Frame#\tTime\tA\t\t\n"
             "\t\tX1\tY1\tZ1\n"
             "\n"
             "1\t0\t1\t2\t3\n"
             "2\t0.004\t1\t2\t3\n"
             "3\t0.008\t1\t2\t3\n");
  r = convert(q(slow) + " -o " + q(tmp("slow.c3d")) + " --rate-from time");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(r.err.empty());
  CHECK(r.out.find("3 frames, 1 markers, 250 Hz") != std::string::npos);
  // --subject on a C3D; a subject that is not there is a data error naming it.
  r = convert(q(kLooped) + " -o " + q(tmp("looped.trc")) + " --subject Nobody");
  CHECK(r.exit_code == 1);
  CHECK(r.err.find("subject \"Nobody\" is not in the file") != std::string::npos);
  CHECK_FALSE(exists(tmp("looped.trc")));
  CHECK(temp_files() == 0);
}
