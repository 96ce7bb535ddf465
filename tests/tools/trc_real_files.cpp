// TRC reading against 36 real files written by other people's software (Motion Analysis, FiLMBOX,
// OpenSim, Pose2Sim, OpenCap, caliscope, pyomeca, ...): ../shared/data/real-marker-files/trc/,
// described file by file in its SOURCES.md. One table row per file: read, with the rows and
// names actually present (counted with awk/python on the files, not taken from their headers),
// the rate, the units, the first and last Frame#/Time, coordinates checked by hand (row and
// marker named) and the warnings an odd file must give; or refused, with the message.
//
// The oddities also have tests on the copies in tests/data/real-trc/ (Apache-2.0 files, so they
// run without the shared data): the Time column at 25 Hz under DataRate 250 (--rate-from), a
// repeated time, a comma-separated file. Without the shared data (a fresh clone) the cases on it
// report Skipped, naming the folder (shared_data.h); those on the copies still run.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "parallel.h"
#include "shared_data.h"
#include "trc.h"

using romface::tools::LengthUnit;
using romface::tools::Parallel;
using romface::tools::RateSource;
using romface::tools::Take;
using romface::tools::TakeError;
using romface::tools::TrcReadOptions;

namespace {

const std::string kSharedDir = romface_test::shared_data_dir() + "/real-marker-files/trc/";
const std::string kCopies = std::string(ROMFACE_TEST_DATA_DIR) + "/real-trc/";
const double kNaN = std::nan("");

// A position checked by hand: data row (0-based; the comment gives the file line), marker name,
// X Y Z as written in the file (NaN: blank or NaN in the file).
struct Sample {
  std::size_t row;
  const char* marker;
  double x, y, z;
};

struct Expected {
  std::string file;
  bool refused = false;
  std::string refusal;  // refused: error.to_string() == <path of file> + ":" + refusal
  std::size_t frames = 0, markers = 0;
  double rate = 0.0;
  LengthUnit units = LengthUnit::millimetres;
  std::string units_text;
  long first_frame = 0, last_frame = 0;
  double first_time = 0.0, last_time = 0.0;
  std::string first_name, last_name;
  std::vector<Sample> samples;
  // The warnings, in order, one substring each (after "<path of file>:"): a file gives exactly
  // these.
  std::vector<std::string> warnings;
};

Expected refused(const std::string& file, const std::string& message) {
  Expected e;
  e.file = file;
  e.refused = true;
  e.refusal = message;
  return e;
}

struct Shape {
  std::size_t frames, markers;
  double rate;
  LengthUnit units;
  const char* units_text;
};
struct Ends {
  long first_frame, last_frame;
  double first_time, last_time;
  const char* first_name;
  const char* last_name;
};

Expected read(const std::string& file, Shape shape, Ends ends, std::vector<Sample> samples,
              std::vector<std::string> warnings) {
  Expected e;
  e.file = file;
  e.frames = shape.frames;
  e.markers = shape.markers;
  e.rate = shape.rate;
  e.units = shape.units;
  e.units_text = shape.units_text;
  e.first_frame = ends.first_frame;
  e.last_frame = ends.last_frame;
  e.first_time = ends.first_time;
  e.last_time = ends.last_time;
  e.first_name = ends.first_name;
  e.last_name = ends.last_name;
  e.samples = std::move(samples);
  e.warnings = std::move(warnings);
  return e;
}

constexpr LengthUnit mm = LengthUnit::millimetres;
constexpr LengthUnit metres = LengthUnit::metres;

const std::string kNoNames =
    "the file names no markers (nothing after Frame# and Time in the marker-name row; NumMarkers 0), "
    "so nothing can be matched to a profile";

std::string frames_warning(long header, std::size_t rows) {
  return "3: NumFrames is " + std::to_string(header) + " but " + std::to_string(rows) +
         " rows are present; using the rows";
}

// Every file of the shared directory, in its order. Counts are the rows and names actually in
// the file; rates the header's DataRate (no file is read with --rate-from time here).
std::vector<Expected> table() {
  return {
      refused("btk_10002-20130626160334-Unnamed.trc", "4:13: " + kNoNames),
      refused("btk_10002-20130731010438-Unnamed.trc", "4:13: " + kNoNames),
      read("btk_Anto.trc", {128, 34, 100, mm, "mm"}, {1, 128, 0.0, 1.27, "R.Poignee", "L.D2M1"},
           {{0, "R.Poignee", -200.79666, -116.65780, 721.55182},     // line 7
            {127, "L.D2M1", 325.03568, 132.55153, 711.16071}},       // line 134
           {}),
      refused("btk_Empty.trc", "1:1: empty file"),
      // 33 names (NumMarkers 66); rows up to 72 unnamed markers longer.
      read("btk_Gait.trc", {487, 33, 100, mm, "mm"}, {1, 487, 0.0, 4.86, "R.Shoulder", "PX"},
           {{0, "R.Shoulder", kNaN, kNaN, kNaN},                      // line 7: blank fields
            {0, "PX", kNaN, kNaN, kNaN},                              // line 7: the last named marker
            {293, "L.Elbow", -113.73633, -262.29181, 1034.57373}},    // line 300
           {"4: NumMarkers is 66 but 33 markers are named; using the names",
            "7: 218 rows hold data past the 33 named markers, the first here (up to 216 more fields: "
            "72 unnamed markers); only the named markers are read"}),
      // Names with an inner space and with spaces around (trimmed).
      read("btk_Knee.trc", {200, 71, 200, mm, "mm"}, {1, 200, 0.0, 0.995, "genou1_ NewMarker", "*Unnamed_71"},
           {{0, "genou1_ NewMarker", 256.84422, 113.24970, 121.77992},  // line 7
            {93, "genou1_NewMarker3", 253.41925, 111.06224, 104.92177},  // line 100; " genou1_NewMarker3 "
            {199, "*Unnamed_71", kNaN, kNaN, kNaN}},                     // line 206: "", "", " "
           {}),
      read("btk_MOTEK_T.trc", {89, 41, 30, mm, "mm"}, {1, 89, 0.0, 2.933, "RFHD", "LFHD"},
           {{43, "LFHD", -270.97099, 1614.36661, 83.06775}},  // line 50: "83.06775 " (space padded)
           {}),
      read("btk_MOTEK_ballet_reduced.trc", {100, 41, 30, mm, "mm"}, {1, 100, 0.0, 3.3, "RFHD", "LFHD"},
           {{0, "RFHD", 93.08053, 1542.35255, -121.98482}},  // line 7
           {}),
      read("btk_Res16bits.trc", {100, 44, 100, mm, "mm"}, {1, 100, 0.0, 0.99, "R.TETE", "L.HAL"},
           {{0, "R.TETE", 221.49382, -284.70554, 1509.52161}},  // line 7
           {}),
      // 65 names, every row 70 markers long.
      read("btk_SprintCalib.trc", {337, 65, 250, mm, "mm"}, {1, 337, 0.0, 1.344, "C7", "StartArr"},
           {{0, "StartArr", -1119.92188, 77.32641, 55.42524},  // line 7: last named, 5 unnamed after it
            {336, "C7", -89.13178, 95.22144, 1480.16870}},     // line 343
           {"7: 337 rows hold data past the 65 named markers, the first here (up to 15 more fields: "
            "5 unnamed markers); only the named markers are read"}),
      read("btk_SprintMotion.trc", {788, 59, 250, mm, "mm"}, {1, 788, 0.0, 3.148, "C7", "StartArr"},
           {{393, "R.Ulna", 28.85021, -200.50143, 257.81979}},  // line 400
           {}),
      refused("btk_Truncated.trc",
              "3:1: file ends in the header (expected the row of header values); is it truncated?"),
      read("btk_UpperLimbStatic.trc", {146, 34, 100, mm, "mm"}, {1, 146, 0.0, 1.45, "R.Poignee", "L.D2M1"},
           {{7, "L.D2M1", 158.05531, 598.88959, 1063.93286}},  // line 14: the first row with extra data
           {"14: 10 rows hold data past the 34 named markers, the first here (up to 6 more fields: "
            "2 unnamed markers); only the named markers are read"}),
      // Frame# 8, 10, 11, ...: 9 is missing.
      read("caliscope_xyz_HOLISTIC.trc", {133, 75, 12, metres, "m"},
           {8, 141, 0.0, 10.999, "left_ankle", "right_wrist_pose"},
           {{1, "left_ankle", 0.0, 0.0, 0.0},                                              // line 8
            {63, "left_pinky_DIP", 0.1266821333154199, 0.0830758839184294, 1.178559032156432}},  // line 70
           {frames_warning(132, 133),
            "8: 1 row breaks the Frame# sequence, the first here (Frame# 10 after 8); frame numbers "
            "are kept as written",
            // Markerless (video) timestamps jitter by up to 20%.
            "58: 10 rows step unevenly in time, the first here (0.095 s after the previous row; the "
            "Time column's regular step is 0.0833258 s, the uneven ones 0.067 to 0.1 s); kept as "
            "written, but the gap fill and the low-pass treat the rows as evenly spaced"}),
      read("caliscope_xyz_HOLISTIC_OPENSIM.trc", {267, 81, 30, metres, "m"},
           {0, 266, 0.0, 8.867, "chin_tip", "right_wrist_pose"},
           {{266, "chin_tip", 0.1939655829906531, 0.0825880791514467, 1.0197175921478168}},  // line 273
           {frames_warning(266, 267),
            "24: 6 rows step unevenly in time, the first here (0.038 s after the previous row; the "
            "Time column's regular step is 0.0333346 s, the uneven ones 0.026 to 0.04 s); kept as "
            "written, but the gap fill and the low-pass treat the rows as evenly spaced"}),
      read("opencap_walk.trc", {222, 63, 60, metres, "m"}, {1, 222, 0.0, 3.6833333, "Neck", "L_mwrist_study"},
           {{0, "Neck", -4.1298500, 1.6742138, 0.3357800},                // line 7
            {221, "L_mwrist_study", 1.1400631, 0.9403890, -0.3694483}},   // line 228
           {}),
      // Times 0, 1, 1, 2 (steps of 1 s) at DataRate 60.
      read("opynsim_duplicate_time_row.trc", {4, 1, 60, mm, "mm"}, {1, 4, 0.0, 2.0, "Marker1", "Marker1"},
           {{0, "Marker1", 1.0, 2.0, 3.0},     // line 6
            {2, "Marker1", 3.0, 6.0, 9.0},     // line 8
            {3, "Marker1", 4.0, 8.0, 12.0}},   // line 9
           {"8: 1 row repeats the previous row's time, the first here (time 1); kept as written",
            "3: DataRate is 60 Hz but the Time column steps by 1 s (1 Hz, the mean of the steps within "
            "50% of the median step: 2 of 3); using DataRate, 60 Hz (--rate-from time would use 1 Hz)"}),
      read("opynsim_leg39_swing_short.trc", {14, 41, 60, mm, "mm"},
           {1, 14, -0.033333333, 0.183333333, "R.ASIS", "Top.Head"},
           {{0, "R.ASIS", -26.4161319, -31.4134824, 132.175779}},  // line 7
           {}),
      read("opynsim_minimal.trc", {1, 1, 60, mm, "mm"}, {1, 1, 1.0, 1.0, "Marker1", "Marker1"},
           {{0, "Marker1", 1.0, 2.0, 3.0}},  // line 6
           {}),
      read("osc_opensim-creator_1068_repro.trc", {3, 63, 100, mm, "mm"}, {1, 3, 0.0, 0.02, "LFHD", "*62"},
           {{2, "LFHD", 327.1777954101562, 1793.132202148438, -69.13978576660145},  // line 9
            {0, "*62", kNaN, kNaN, kNaN}},                                          // line 7: "nan"
           {frames_warning(12214, 3)}),
      // Frame# from 0, no final newline.
      read("osimcore_abdbonepin.trc", {1991, 11, 100, mm, "mm"}, {0, 1990, 0.0, 19.9, "gu", "ijc"},
           {{0, "gu", 246.329, -29.647, -6.82},              // line 6
            {1990, "ijc", 277.634, -4.121, -181.511}},       // line 1996, unterminated
           {frames_warning(3514, 1991)}),
      read("osimcore_constraintTest.trc", {2105, 44, 200, mm, "mm"}, {1, 2105, 0.0, 10.52, "R.Shoulder", "L_HJC"},
           {{2104, "L_HJC", 115.832, 1314.222, -2063.714}},  // line 2111
           {}),
      // Angles in radians stored as a TRC; Time steps 0.01 s at DataRate 60.
      read("osimcore_futureOrientationInverseKinematics.trc", {1202, 2, 60, mm, "mm"},
           {1, 1202, 0.0, 12.0102, "humerus", "ulna"},
           {{0, "ulna", 0.00085068, 6.27794, 6.28316}},  // line 7
           {frames_warning(1203, 1202),
            "3: DataRate is 60 Hz but the Time column steps by 0.0100002 s (99.9983 Hz, the mean of "
            "the steps within 50% of the median step: 1201 of 1201); using DataRate, 60 Hz "
            "(--rate-from time would use 99.9983 Hz)"}),
      // Times rounded to 3 decimals (0.008, 0.017, 0.025 ...): agrees with 120 Hz, no warning.
      read("osimcore_init100.trc", {120, 22, 120, mm, "mm"}, {101, 220, 0.0, 0.992, "R.Shoulder", "L.Toe"},
           {{0, "R.Shoulder", 273.71817, 56.52052, 1296.20374}},  // line 7
           {}),
      read("osimcore_marker_trajectories.trc", {151, 41, 60, mm, "mm"}, {1, 151, 0.0, 2.5, "R.ASIS", "Top.Head"},
           {{150, "Top.Head", 614.139710, 1776.270510, 23.298670}},  // line 157
           {}),
      read("osimcore_std_walking5_markers.trc", {112, 40, 250, mm, "mm"}, {1, 112, 0.0, 4.408, "LTH3", "RKJC"},
           {{0, "LTH3", kNaN, kNaN, kNaN},              // line 7
            {53, "RKJC", 1048.3, 599.48, 497.35},       // line 60
            {111, "LCAL", kNaN, kNaN, kNaN}},           // line 118
           {// The last row is 0.008 s after the one before.
            "118: 1 row steps unevenly in time, the first here (0.008 s after the previous row; the "
            "Time column's regular step is 0.04 s); kept as written, but the gap fill and the "
            "low-pass treat the rows as evenly spaced",
            "3: DataRate is 250 Hz but the Time column steps by 0.04 s (25 Hz, the mean of the steps "
            "within 50% of the median step: 110 of 111); using DataRate, 250 Hz (--rate-from time "
            "would use 25 Hz)"}),
      read("osimcore_subject01_static.trc", {300, 49, 60, mm, "mm"}, {1, 300, 0.0, 4.983, "R.ASIS", "Top.Head"},
           {{299, "Top.Head", 573.066280, 1818.215820, 38.064450}},  // line 306
           {}),
      read("osimcore_subject01_synthetic_marker_data.trc", {73, 31, 60, metres, "m"},
           {1, 73, 0.4, 1.6, "Sternum", "L.Toe.Tip"},
           {{0, "Sternum", 0.67076, 1.3961, -0.025106}},  // line 7
           {}),
      read("osimcore_temp_trc_file_rotated.trc", {806, 40, 250, mm, "mm"}, {1, 806, 0.0, 3.22, "C7", "RKJC"},
           {{0, "C7", 3538.87939453125, -665.2630615233459, -1547.538452148438}},  // line 7
           {}),
      read("osimcore_walk_free_01.trc", {73, 41, 60, mm, "mm"}, {185, 257, 3.067, 4.267, "R.ASIS", "Top.Head"},
           {{0, "R.ASIS", 596.881230, 1044.682860, 118.560020}},  // line 7
           {frames_warning(900, 73)}),
      read("pose2sim_BalancingTrial_0-100.trc", {100, 21, 60, metres, "m"},
           {1, 100, 0.016666666666666666, 1.6666666666666667, "RHip", "LWrist"}, {}, {}),
      read("pose2sim_Balancing_for_IK.trc", {100, 21, 60, metres, "m"},
           {1, 100, 0.0166666666666666, 1.6666666666666667, "RHip", "LWrist"},
           {{99, "RHip", -0.05950169699073196, 0.9084819630317224, -0.6593333703570372}},  // line 105
           {}),
      read("pose2sim_Participants1-2_P2_0-100_filt_butterworth.trc", {100, 21, 60, metres, "m"},
           {1, 100, 0.0166666666666666, 1.6666666666666667, "RHip", "LWrist"}, {}, {}),
      // No blank line between the X1 row and the data.
      read("pose2sim_StaticTrial_0-12.trc", {12, 21, 60, metres, "m"},
           {1, 12, 0.016666666666666666, 0.2, "RHip", "LWrist"},
           {{0, "RHip", -0.0805892909022766, 0.8696950332650176, 0.07616397712720892},      // line 6
            {11, "LWrist", -0.06823467675436763, 0.9830199237181229, -0.5087828293513995}},  // line 17
           {}),
      read("pose2sim_StaticTrial_0-12_filt_butterworth_LSTM.trc", {12, 64, 60, metres, "m"},
           {1, 12, 0.0166667, 0.2, "RHip", "L_mwrist_study"},
           {{0, "L_mwrist_study", -0.0936837, 0.9294315, -0.4774273}},  // line 7
           {}),
      // Comma-separated; line 6 is commas only; 93 rows (lines 7-99).
      read("pyomeca_markers.trc", {93, 51, 100, mm, "mm"}, {1, 93, 0.0, 0.92, "ASISl", "boite_arriere_gauche"},
           {{0, "ASISl", 733.7041, 80.9832, 191.8668},                  // line 7
            {92, "boite_arriere_gauche", 346.7847, -76.0879, 229.8264}},  // line 99, unterminated
           {frames_warning(652, 93)}),
  };
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

bool same_double(double a, double b) { return a == b || (std::isnan(a) && std::isnan(b)); }

void require_same(const Take& a, const Take& b) {
  REQUIRE(a.frame_count() == b.frame_count());
  REQUIRE(a.marker_names == b.marker_names);
  CHECK(a.frame_numbers == b.frame_numbers);
  CHECK(a.times == b.times);
  CHECK(a.warnings == b.warnings);
  CHECK(a.data_rate_hz == b.data_rate_hz);
  REQUIRE(a.positions.size() == b.positions.size());
  std::size_t different = 0;
  for (std::size_t i = 0; i < a.positions.size(); ++i) different += same_double(a.positions[i], b.positions[i]) ? 0 : 1;
  CHECK(different == 0);
}

}  // namespace

TEST_CASE("real TRC files: the table covers every file of the shared directory") {
  ROMFACE_NEEDS_SHARED_DATA(kSharedDir);
  std::set<std::string> present, listed;
  for (const auto& entry : std::filesystem::directory_iterator(kSharedDir))
    if (entry.path().extension() == ".trc") present.insert(entry.path().filename().string());
  for (const Expected& e : table()) {
    INFO(e.file);
    CHECK(listed.insert(e.file).second);  // once each
  }
  CHECK(present.size() == 36);
  CHECK(listed == present);
}

TEST_CASE("real TRC files: each is read as it really is, or refused saying why") {
  ROMFACE_NEEDS_SHARED_DATA(kSharedDir);
  std::size_t read_count = 0, refused_count = 0;
  for (const Expected& e : table()) {
    const std::string path = kSharedDir + e.file;
    INFO(e.file);
    Take take;
    TakeError error;
    const bool ok = romface::tools::load_trc(path, take, error);
    if (e.refused) {
      ++refused_count;
      CHECK_FALSE(ok);
      CHECK(error.file == path);
      CHECK(error.to_string() == path + ":" + e.refusal);
      continue;
    }
    ++read_count;
    INFO(error.to_string());
    REQUIRE(ok);
    CHECK(take.frame_count() == e.frames);
    CHECK(take.marker_count() == e.markers);
    CHECK(take.positions.size() == e.frames * e.markers * 3);
    CHECK(take.data_rate_hz == e.rate);
    CHECK(take.units == e.units);
    CHECK(take.units_text == e.units_text);
    REQUIRE(take.frame_count() > 0);
    CHECK(take.frame_numbers.front() == e.first_frame);
    CHECK(take.frame_numbers.back() == e.last_frame);
    CHECK(take.times.front() == e.first_time);
    CHECK(take.times.back() == e.last_time);
    REQUIRE(take.marker_count() > 0);
    CHECK(take.marker_names.front() == e.first_name);
    CHECK(take.marker_names.back() == e.last_name);
    for (const Sample& s : e.samples) {
      INFO("row " << s.row << ", marker " << s.marker);
      const auto marker = take.find_marker(s.marker);
      REQUIRE(marker.has_value());
      REQUIRE(s.row < take.frame_count());
      const double* p = take.position(s.row, *marker);
      CHECK(same_double(p[0], s.x));
      CHECK(same_double(p[1], s.y));
      CHECK(same_double(p[2], s.z));
    }
    REQUIRE(take.warnings.size() == e.warnings.size());
    for (std::size_t i = 0; i < e.warnings.size(); ++i) {
      CHECK_THAT(take.warnings[i], Catch::StartsWith(path + ":" + e.warnings[i]));
    }
  }
  CHECK(read_count == 32);
  CHECK(refused_count == 4);  // empty, truncated, two without marker names
}

TEST_CASE("real TRC files: in memory, streamed and on 2 or 3 threads, the same take or error") {
  ROMFACE_NEEDS_SHARED_DATA(kSharedDir);
  Parallel two(2), three(3);
  for (const Expected& e : table()) {
    const std::string path = kSharedDir + e.file;
    INFO(e.file);
    const std::string text = read_file(path);
    for (const RateSource rate_from : {RateSource::header, RateSource::time}) {
      TrcReadOptions options;
      options.rate_from = rate_from;
      Take serial;
      TakeError serial_error;
      const bool ok = romface::tools::parse_trc(text, path, serial, serial_error, nullptr, options);
      CHECK(ok == !e.refused);
      for (Parallel* pool : {&two, &three}) {
        INFO(pool->threads() << " threads, rate from " << (rate_from == RateSource::time ? "time" : "header"));
        Take threaded, streamed;
        TakeError threaded_error, streamed_error;
        CHECK(romface::tools::parse_trc(text, path, threaded, threaded_error, pool, options) == ok);
        CHECK(romface::tools::load_trc(path, streamed, streamed_error, pool, options) == ok);
        if (ok) {
          require_same(serial, threaded);
          require_same(serial, streamed);
        } else {
          CHECK(threaded_error.to_string() == serial_error.to_string());
          CHECK(streamed_error.to_string() == serial_error.to_string());
        }
      }
    }
  }
}

TEST_CASE("real TRC files: --rate-from time changes only the rate, and only where the Time column disagrees") {
  ROMFACE_NEEDS_SHARED_DATA(kSharedDir);
  TrcReadOptions from_time;
  from_time.rate_from = RateSource::time;
  for (const Expected& e : table()) {
    if (e.refused) continue;
    const std::string path = kSharedDir + e.file;
    INFO(e.file);
    Take header, time;
    TakeError error;
    REQUIRE(romface::tools::load_trc(path, header, error));
    REQUIRE(romface::tools::load_trc(path, time, error, nullptr, from_time));
    const bool disagrees = std::any_of(header.warnings.begin(), header.warnings.end(), [](const std::string& w) {
      return w.find("but the Time column steps by") != std::string::npos;
    });
    CHECK(header.data_rate_hz == e.rate);
    if (!disagrees) CHECK(time.data_rate_hz == e.rate);
    else CHECK(time.data_rate_hz != e.rate);
    CHECK(time.times == header.times);
    CHECK(time.frame_count() == header.frame_count());
  }
}

// The oddities, on the copies in tests/data/real-trc/ (no shared data needed).

TEST_CASE("std_walking5 (copy): Time steps 0.04 s under DataRate 250: warned, --rate-from time gives 25 Hz") {
  const std::string path = kCopies + "osimcore_std_walking5_markers.trc";
  Take header, time;
  TakeError error;
  REQUIRE(romface::tools::load_trc(path, header, error));
  CHECK(header.data_rate_hz == 250.0);
  REQUIRE(header.warnings.size() == 2);  // the last row's step of 0.008 s is uneven
  CHECK(header.warnings[0].rfind(path + ":118: 1 row steps unevenly in time", 0) == 0);
  CHECK(header.warnings[1] ==
        path + ":3: DataRate is 250 Hz but the Time column steps by 0.04 s (25 Hz, the mean of the "
               "steps within 50% of the median step: 110 of 111); using DataRate, 250 Hz (--rate-from "
               "time would use 25 Hz)");

  TrcReadOptions options;
  options.rate_from = RateSource::time;
  REQUIRE(romface::tools::load_trc(path, time, error, nullptr, options));
  CHECK(time.data_rate_hz == 25.0);
  CHECK(time.camera_rate_hz == 250.0);  // only the rate used changes
  REQUIRE(time.warnings.size() == 2);
  CHECK(time.warnings[0] == header.warnings[0]);  // the uneven last step
  CHECK(time.warnings[1] ==
        path + ":3: DataRate is 250 Hz but the Time column steps by 0.04 s (25 Hz, the mean of the "
               "steps within 50% of the median step: 110 of 111); using the Time column, 25 Hz");
  // The Time column itself is kept as written, its last step (4.4 -> 4.408) included.
  REQUIRE(time.frame_count() == 112);
  CHECK(time.times == header.times);
  CHECK(time.times[1] == 0.04);
  CHECK(time.times[110] == 4.4);
  CHECK(time.times[111] == 4.408);
  CHECK(time.position(53, *time.find_marker("RKJC"))[0] == 1048.3);  // line 60
}

TEST_CASE("duplicate_time_row (copy): the repeated time is a warning with its line, the data is kept") {
  const std::string path = kCopies + "opynsim_duplicate_time_row.trc";
  Take take;
  TakeError error;
  REQUIRE(romface::tools::load_trc(path, take, error));
  REQUIRE(take.frame_count() == 4);
  CHECK(take.times == std::vector<double>{0.0, 1.0, 1.0, 2.0});
  CHECK(take.frame_numbers == std::vector<long>{1, 2, 3, 4});
  CHECK(take.position(2, 0)[2] == 9.0);  // line 8: 3 1.00 3.0 6.0 9.0
  REQUIRE(take.warnings.size() == 2);
  CHECK(take.warnings[0] ==
        path + ":8: 1 row repeats the previous row's time, the first here (time 1); kept as written");
  CHECK(take.warnings[1] ==
        path + ":3: DataRate is 60 Hz but the Time column steps by 1 s (1 Hz, the mean of the steps "
               "within 50% of the median step: 2 of 3); using DataRate, 60 Hz (--rate-from time would "
               "use 1 Hz)");
  TrcReadOptions options;
  options.rate_from = RateSource::time;
  REQUIRE(romface::tools::load_trc(path, take, error, nullptr, options));
  CHECK(take.data_rate_hz == 1.0);
}

TEST_CASE("duplicate_time_row (copy): a time that goes back is refused with its line and column") {
  std::string text = read_file(kCopies + "opynsim_duplicate_time_row.trc");
  const std::size_t at = text.find("4\t2.00\t");
  REQUIRE(at != std::string::npos);
  text.replace(at, 6, "4\t0.50");  // line 9
  Take take;
  TakeError error;
  REQUIRE_FALSE(romface::tools::parse_trc(text, "dup.trc", take, error));
  CHECK(error.to_string() ==
        "dup.trc:9:3: time 0.5 is less than the previous row's time 1 (line 8): times must not decrease");
}

TEST_CASE("pyomeca markers.trc (copy): comma-separated, read with its values") {
  const std::string path = kCopies + "pyomeca_markers.trc";
  Take take;
  TakeError error;
  INFO(error.to_string());
  REQUIRE(romface::tools::load_trc(path, take, error));
  CHECK(take.frame_count() == 93);
  CHECK(take.marker_count() == 51);
  CHECK(take.header_num_frames == 652);
  CHECK(take.header_num_markers == 51);
  CHECK(take.data_rate_hz == 100.0);
  CHECK(take.camera_rate_hz == 100.0);
  CHECK(take.orig_data_start_frame == 0);
  CHECK(take.units == LengthUnit::millimetres);
  CHECK(take.source_name == "/home/romain/Downloads/irsst/dapo/0_markers/DapOF6H1_1.trc");
  CHECK(take.marker_names[0] == "ASISl");
  CHECK(take.marker_names[1] == "ASISr");
  CHECK(take.marker_names[50] == "boite_arriere_gauche");
  CHECK(take.frame_numbers.front() == 1);
  CHECK(take.frame_numbers.back() == 93);
  CHECK(take.times[1] == 0.01);
  CHECK(take.times[92] == 0.92);
  // Line 7: 1,0,733.7041,80.9832,191.8668,651.6759,313.4902,178.9877,...
  const double* asisl = take.position(0, 0);
  CHECK(asisl[0] == 733.7041);
  CHECK(asisl[1] == 80.9832);
  CHECK(asisl[2] == 191.8668);
  const double* asisr = take.position(0, 1);
  CHECK(asisr[0] == 651.6759);
  CHECK(asisr[1] == 313.4902);
  CHECK(asisr[2] == 178.9877);
  // Line 8 (2,0.01,733.4084,81.0119,191.8306,...) and line 99, the last (no final newline):
  // ...,346.7847,-76.0879,229.8264
  CHECK(take.position(1, 0)[0] == 733.4084);
  CHECK(take.position(1, 0)[1] == 81.0119);
  const double* last = take.position(92, 50);
  CHECK(last[0] == 346.7847);
  CHECK(last[1] == -76.0879);
  CHECK(last[2] == 229.8264);
  std::size_t missing = 0;
  for (double v : take.positions) missing += std::isnan(v) ? 1 : 0;
  CHECK(missing == 0);
  REQUIRE(take.warnings.size() == 1);
  CHECK(take.warnings[0] == path + ":3: NumFrames is 652 but 93 rows are present; using the rows");
}
