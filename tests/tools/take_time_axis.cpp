// The time axis of a take (docs/formats.md "The time axis of a take"): what the TRC reader warns
// about (repeated times, Frame# breaks, uneven steps) and refuses (times that go back), that the
// gap fill and the low-pass refuse a time that stands still, and that no output replaces the
// file's times without saying so (.take, glTF key times, the viewer's playback, C3D).
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "c3d.h"
#include "clean.h"
#include "run_process.h"
#include "take_io.h"
#include "temp_dir.h"
#include "trc.h"

using romface::tools::Take;
using romface::tools::TakeError;

namespace {

const romface_test::TempDir kTemp("take_time_axis");

// Header lines 1-5, a blank line 6; rows from line 7. One marker.
const char* const kHeader =
    "PathFileType\t4\t(X/Y/Z)\tt.trc\n"
    "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\n"
    "100\t100\t6\t1\tmm\n"
    "Frame#\tTime\tChin\t\t\n"
    "\t\tX1\tY1\tZ1\n"
    "\n";

// Rows "frame\ttime\tx\t2\t3" for the given frame numbers and times.
std::string rows(const std::vector<long>& frames, const std::vector<const char*>& times) {
  std::string text = kHeader;
  for (std::size_t i = 0; i < frames.size(); ++i)
    text += std::to_string(frames[i]) + "\t" + times[i] + "\t" + std::to_string(i) + "\t2\t3\n";
  return text;
}

Take parse(const std::string& text) {
  Take take;
  TakeError error;
  const bool ok = romface::tools::parse_trc(text, "t.trc", take, error);
  INFO(error.to_string());
  REQUIRE(ok);
  return take;
}

std::string cli() { return romface_test::cli_command(); }
std::string q(const std::string& s) { return romface_test::shell_quote(s); }

std::string write_file(const std::string& name, const std::string& text) {
  const std::string path = kTemp.file(name);
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

}  // namespace

TEST_CASE("time axis: evenly spaced rows read without a word") {
  const Take take = parse(rows({1, 2, 3, 4, 5, 6}, {"0", "0.01", "0.02", "0.03", "0.04", "0.05"}));
  CHECK(take.warnings.empty());
  CHECK(take.line_of_frame(0) == 7);
  CHECK(take.line_of_frame(5) == 12);
  CHECK(take.line_of_frame(6) == 0);  // no such frame
  std::string error;
  CHECK(romface::tools::check_times_increase(take, error));
}

TEST_CASE("time axis: a time that goes back is refused with both lines") {
  Take take;
  TakeError error;
  REQUIRE_FALSE(romface::tools::parse_trc(rows({1, 2, 3}, {"0", "0.02", "0.01"}), "t.trc", take, error));
  CHECK(error.to_string() ==
        "t.trc:9:3: time 0.01 is less than the previous row's time 0.02 (line 8): times must not "
        "decrease");
}

TEST_CASE("time axis: frame numbers out of order, repeated and missing are warned, kept as written") {
  const Take take = parse(rows({1, 3, 2, 2, 5, 6}, {"0", "0.01", "0.02", "0.03", "0.04", "0.05"}));
  REQUIRE(take.warnings.size() == 1);
  CHECK(take.warnings[0] ==
        "t.trc:8: 4 rows break the Frame# sequence, the first here (Frame# 3 after 1); frame "
        "numbers are kept as written");
  CHECK(take.frame_numbers == std::vector<long>{1, 3, 2, 2, 5, 6});
}

TEST_CASE("time axis: uneven steps (missing rows, jitter) are warned at the first, with the count") {
  // A row missing after line 8 (a step of 0.02 s) and one late by 0.004 s (line 11, then 0.006).
  const Take take = parse(rows({1, 2, 4, 5, 6, 7}, {"0", "0.01", "0.03", "0.04", "0.054", "0.06"}));
  REQUIRE(take.warnings.size() == 2);
  CHECK(take.warnings[0] ==
        "t.trc:9: 1 row breaks the Frame# sequence, the first here (Frame# 4 after 2); frame numbers "
        "are kept as written");
  CHECK(take.warnings[1] ==
        "t.trc:9: 3 rows step unevenly in time, the first here (0.02 s after the previous row; the "
        "Time column's regular step is 0.01 s, the uneven ones 0.006 to 0.02 s); kept as written, "
        "but the gap fill and the low-pass treat the rows as evenly spaced");
  CHECK(take.times[2] == 0.03);
  // Rounding is not jitter: 120 Hz written with 3 decimals steps by 0.008 and 0.009 s.
  std::string text = kHeader;
  text.replace(text.find("100\t100"), 7, "120\t120");
  for (int f = 0; f < 12; ++f) {
    char time[16];
    std::snprintf(time, sizeof time, "%.3f", f / 120.0);
    text += std::to_string(f + 1) + "\t" + time + "\t1\t2\t3\n";
  }
  CHECK(parse(text).warnings == std::vector<std::string>{
                                    "t.trc:3: NumFrames is 6 but 12 rows are present; using the rows"});
}

TEST_CASE("time axis: blank lines move the lines the warnings and errors name") {
  std::string text = rows({1, 2, 3, 4}, {"0", "0.01", "0.01", "0.02"});
  text.insert(text.find("2\t0.01"), "\n \t\n");  // rows now on lines 7, 10, 11, 12
  const Take take = parse(text);
  CHECK(take.line_of_frame(1) == 10);
  CHECK(take.line_of_frame(3) == 12);
  REQUIRE(take.warnings.size() >= 2);
  CHECK(take.warnings[1] ==
        "t.trc:11: 1 row repeats the previous row's time, the first here (time 0.01); kept as written");
  std::string error;
  CHECK_FALSE(romface::tools::check_times_increase(take, error));
  CHECK(error ==
        "line 11, frame 3: time 0.01 s does not increase on the previous frame's (0.01 s): the gap "
        "fill and the low-pass need times that increase (they treat the frames as evenly spaced, "
        "0.01 s apart)");
}

TEST_CASE("time axis: the gap fill and the low-pass refuse a time that stands still") {
  Take take = parse(rows({1, 2, 3, 4, 5, 6}, {"0", "0.01", "0.02", "0.02", "0.03", "0.04"}));
  romface::tools::CleanSettings settings;
  romface::tools::CleanReport report;
  std::string error;
  settings.cutoff_hz = 10;
  CHECK_FALSE(romface::tools::clean_signal(take, settings, report, error));
  CHECK(error ==
        "line 10, frame 4: time 0.02 s does not increase on the previous frame's (0.02 s): the gap "
        "fill and the low-pass need times that increase (they treat the frames as evenly spaced, "
        "0.01 s apart)");
  settings = {};
  settings.max_gap = 5;
  CHECK_FALSE(romface::tools::clean_signal(take, settings, report, error));
  CHECK(error.rfind("line 10, frame 4: ", 0) == 0);
  // Neither step: nothing assumes even spacing (stabilisation and jaw removal are per frame).
  settings = {};
  CHECK(romface::tools::clean_signal(take, settings, report, error));
}

TEST_CASE("time axis: romface clean refuses a repeated time when it filters, with file and line") {
  const std::string path = write_file(
      "still.trc", rows({1, 2, 3, 4, 5, 6}, {"0", "0.01", "0.02", "0.02", "0.03", "0.04"}));
  const std::string out = kTemp.file("still.clean.trc");
  auto r = romface_test::run_process(cli() + " clean " + q(path) + " -o " + q(out) + " --cutoff 10");
  CHECK(r.exit_code == 1);
  CHECK(r.err.find("romface clean: " + path +
                   ": line 10, frame 4: time 0.02 s does not increase on the previous frame's (0.02 "
                   "s): the gap fill and the low-pass need times that increase") != std::string::npos);
  CHECK(r.err.find("warning: " + path + ":10: 1 row repeats the previous row's time") !=
        std::string::npos);
  CHECK_FALSE(std::filesystem::exists(out));
  // Without --cutoff the default low-pass refuses it too, and says how to turn it off.
  r = romface_test::run_process(cli() + " clean " + q(path) + " -o " + q(out));
  CHECK(r.exit_code == 1);
  CHECK(r.err.find("(they treat the frames as evenly spaced, 0.01 s apart); the low-pass is the "
                   "default one: --no-filter turns it off") != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(out));
  // With --no-filter and without --max-gap the take is cleaned, its times kept as written.
  r = romface_test::run_process(cli() + " clean " + q(path) + " -o " + q(out) + " --no-filter");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  Take cleaned;
  TakeError error;
  REQUIRE(romface::tools::load_trc(out, cleaned, error));
  CHECK(cleaned.times == std::vector<double>{0, 0.01, 0.02, 0.02, 0.03, 0.04});
}

TEST_CASE("time axis: glTF key times and playback say when they are not the take's") {
  // Repeated times: fine for playback, not for glTF keys (they must increase).
  const Take still = parse(rows({1, 2, 3}, {"0", "0.01", "0.01"}));
  std::string why;
  std::vector<double> times = romface::tools::times_from_zero(still, 100, false, &why);
  CHECK(why.empty());
  CHECK(times == std::vector<double>{0, 0.01, 0.01});
  times = romface::tools::times_from_zero(still, 100, true, &why);
  CHECK(times == std::vector<double>{0, 0.01, 0.02});
  CHECK(why ==
        "frame / 100 Hz, not the take's times: line 9, frame 3: time 0.01 s does not increase on the "
        "previous frame's as a float (glTF key times must increase)");
  // Times a float cannot tell apart (10 us after 1000 s: a float's step there is 61 us) are
  // replaced for glTF keys too.
  const Take fine = parse(rows({1, 2, 3}, {"0", "1000", "1000.00001"}));
  times = romface::tools::times_from_zero(fine, 100, true, &why);
  CHECK(times[2] == 0.02);
  CHECK(why.rfind("frame / 100 Hz, not the take's times: line 9, frame 3: time 1000 s does not", 0) == 0);
  // Usable times: kept, and `why` cleared.
  const Take even = parse(rows({1, 2, 3}, {"0.5", "0.51", "0.52"}));
  times = romface::tools::times_from_zero(even, 100, true, &why);
  CHECK(why.empty());
  CHECK(times[1] == Approx(0.01));
}

TEST_CASE("time axis: a .take keeps the times, or says why it cannot") {
  Take take = parse(rows({1, 2, 3}, {"0.5", "0.51", "0.51"}));
  std::string error, why = "stale";
  romface::tools::BakedTake baked = romface::tools::make_baked_take(take, false, error, nullptr, &why);
  REQUIRE(baked);
  CHECK(why.empty());  // equal times are a .take's
  CHECK(romface_take_frame_time(baked.get(), 2) == 0.51);
  // Times that go back (a take made in memory, e.g. a recorder's): frame / rate, said so.
  take.times = {0.5, 0.51, 0.4};
  baked = romface::tools::make_baked_take(take, false, error, nullptr, &why);
  REQUIRE(baked);
  CHECK(romface_take_frame_time(baked.get(), 2) == 0.02);
  CHECK(why ==
        "frame / 100 Hz, not the take's times: line 9, frame 3: time 0.4 s is before the previous "
        "frame's");
  take.times[1] = std::numeric_limits<double>::infinity();
  baked = romface::tools::make_baked_take(take, false, error, nullptr, &why);
  REQUIRE(baked);
  CHECK(why == "frame / 100 Hz, not the take's times: line 8, frame 2: time inf s is not finite");
}

TEST_CASE("time axis: what a C3D loses is said for every C3D output") {
  const Take take = parse(rows({0, 1, 3}, {"0.5", "0.51", "0.53"}));
  const std::vector<std::string> losses = romface::tools::c3d_write_losses(take);
  REQUIRE(losses.size() == 3);
  CHECK(losses[0] == "frame numbers start at 0; C3D frames start at 1 (written as 1..3)");
  CHECK(losses[1] ==
        "frame numbers are not consecutive (line 9, frame 3 is Frame# 3 after 1); C3D numbers the "
        "frames on from the first");
  CHECK(losses[2] ==
        "the take's times are not (frame number - 1) / rate (line 7, frame 1: 0.5 s, not 0 s); C3D "
        "keeps no times: they are lost, a reader gives (frame number - 1) / rate");
  // romface clean -o OUT.c3d prints them (so does convert, record and profile --clean-format c3d).
  const std::string path = write_file("late.trc", rows({1, 2, 3}, {"0.5", "0.51", "0.52"}));
  const std::string out = kTemp.file("late.c3d");
  const auto r = romface_test::run_process(cli() + " clean " + q(path) + " -o " + q(out));
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(r.err.find("warning: " + out +
                   ": the take's times are not (frame number - 1) / rate (line 7, frame 1: 0.5 s, "
                   "not 0 s); C3D keeps no times") != std::string::npos);
}

TEST_CASE("time axis: a .take time beyond 2^32 s is refused by the tools' reader") {
  const char* names[] = {"Chin"};
  const double times[] = {0.0, 1e300};
  const float markers[] = {1, 2, 3, 4, 5, 6};
  romface_take_desc desc{};
  desc.marker_count = 1;
  desc.marker_names = names;
  desc.frame_count = 2;
  desc.rate_hz = 60;
  desc.times = times;
  desc.markers = markers;
  romface_take* take = nullptr;
  romface_error error{};
  REQUIRE(romface_take_create(&desc, &take, &error) == ROMFACE_OK);
  const std::string path = kTemp.file("far.take");
  REQUIRE(romface_take_save_file(take, path.c_str(), &error) == ROMFACE_OK);
  romface_take_destroy(take);
  Take read;
  TakeError read_error;
  REQUIRE_FALSE(romface::tools::load_take(path, read, read_error));
  CHECK(read_error.to_string() ==
        path + ": TIME[1] is 1e+300 s, beyond +-2^32 s (the take readers' limit for times)");
}
