// TRC reading: every real variant file (OpenSim's test files, the AnimFace takes) with asserted
// counts, header fields and sample values (taken from the files with awk), plus synthetic
// variants for the oddities the real files do not cover.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "sample_data.h"
#include "trc.h"

using romface::tools::LengthUnit;
using romface::tools::Take;
using romface::tools::TakeError;
using romface_test::kSampleTakes;

namespace {

const std::string kVariants = std::string(ROMFACE_TEST_DATA_DIR) + "/trc-variants/";
const double kMissing = std::nan("");

Take load(const std::string& path) {
  Take take;
  TakeError error;
  const bool ok = romface::tools::load_trc(path, take, error);
  INFO(error.to_string());
  REQUIRE(ok);
  return take;
}

Take parse(const std::string& text) {
  Take take;
  TakeError error;
  const bool ok = romface::tools::parse_trc(text, "mem.trc", take, error);
  INFO(error.to_string());
  REQUIRE(ok);
  return take;
}

std::size_t missing_samples(const Take& take) {
  std::size_t n = 0;
  for (double v : take.positions) n += std::isnan(v) ? 1 : 0;
  return n;
}

struct Sample {
  std::size_t row;
  const char* marker;
  int axis;
  double value;  // NaN: missing
};

void check_samples(const Take& take, std::initializer_list<Sample> samples) {
  for (const Sample& s : samples) {
    const auto marker = take.find_marker(s.marker);
    INFO("row " << s.row << " marker " << s.marker << " axis " << s.axis);
    REQUIRE(marker.has_value());
    REQUIRE(s.row < take.frame_count());
    const double v = take.position(s.row, *marker)[s.axis];
    if (std::isnan(s.value)) {
      CHECK(std::isnan(v));
    } else {
      CHECK(v == s.value);  // correctly rounded parse: exactly the literal
    }
  }
}

const char* kSmallHeader =
    "PathFileType\t4\t(X/Y/Z)\tsmall.trc\n"
    "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames\n"
    "60\t60\t3\t2\tmm\t60\t1\t3\n"
    "Frame#\tTime\tChin\t\t\tNose\t\t\n"
    "\t\tX1\tY1\tZ1\tX2\tY2\tZ2\n"
    "\n";

}  // namespace

TEST_CASE("exampleFormat.trc: blanks and NaN/nan/NAN are missing, units m") {
  const Take take = load(kVariants + "exampleFormat.trc");
  CHECK(take.frame_count() == 5);
  CHECK(take.marker_count() == 3);
  CHECK(take.units == LengthUnit::metres);
  CHECK(take.units_text == "m");
  CHECK(take.data_rate_hz == 100.0);
  CHECK(take.source_name == "example.trc");
  CHECK(take.marker_names[0] == "marker1");
  CHECK(take.marker_names[2] == "marker3");
  CHECK(take.frame_numbers[4] == 5);
  CHECK(take.times[0] == 0.01);
  CHECK(take.times[4] == 0.05);
  check_samples(take, {{0, "marker1", 0, kMissing},  // blank fields
                       {0, "marker1", 2, kMissing},
                       {0, "marker2", 1, 0.245},
                       {2, "marker2", 0, kMissing},  // "Nan"
                       {2, "marker2", 1, kMissing},  // "nan"
                       {2, "marker2", 2, kMissing},  // "NAN"
                       {2, "marker3", 2, -1.7},
                       {4, "marker3", 0, -0.0517},   // last row, no final newline
                       {4, "marker1", 2, -1.57}});
  CHECK(missing_samples(take) == 6);
  CHECK(take.warnings.empty());
}

TEST_CASE("dataWithEformat.trc: E-notation, trailing tabs on every line") {
  const Take take = load(kVariants + "dataWithEformat.trc");
  CHECK(take.frame_count() == 5);
  CHECK(take.marker_count() == 14);
  CHECK(take.units == LengthUnit::metres);
  CHECK(take.data_rate_hz == 119.88012);
  CHECK(take.times[0] == 0.008342);
  check_samples(take, {{0, "RFAsuperior", 0, -2.73E-01},
                       {0, "RUA1", 1, 2.45E-01},
                       {2, "RFAulna", 2, -1.42E+00},
                       {4, "RFAulna", 0, -1.64E-01},
                       {4, "RFAsuperior", 2, -1.57E+00}});
  CHECK(missing_samples(take) == 0);
}

TEST_CASE("dataWithNaNsOfDifferentCases.trc: NaN NAN Nan naN nan") {
  const Take take = load(kVariants + "dataWithNaNsOfDifferentCases.trc");
  CHECK(take.frame_count() == 5);
  CHECK(take.marker_count() == 14);
  CHECK(take.units == LengthUnit::millimetres);
  CHECK(take.data_rate_hz == 250.0);
  check_samples(take, {{0, "toe", 0, 175.798014},
                       {0, "footS", 1, -346.4095},
                       {2, "lASIS", 2, 196.953386},
                       {4, "lASIS", 0, -33.771392},
                       {4, "toe", 2, 33.201382},
                       {0, "thigh", 0, kMissing},  // NaN
                       {1, "thigh", 0, kMissing},  // NAN
                       {1, "thigh", 2, kMissing},  // Nan
                       {2, "thigh", 0, kMissing},  // naN
                       {3, "thigh", 0, kMissing}});  // nan
  CHECK(missing_samples(take) == 15);
}

TEST_CASE("dataWithNaNsWithSpaces.trc: space-padded NaN, an all-tab line before the data") {
  const Take take = load(kVariants + "dataWithNaNsWithSpaces.trc");
  CHECK(take.frame_count() == 427);
  CHECK(take.marker_count() == 42);
  CHECK(take.data_rate_hz == 100.0);
  CHECK(take.orig_num_frames == 128);
  CHECK(take.source_name == "Run_500 02");
  CHECK(take.times[426] == 4.26);
  check_samples(take, {{0, "LASI", 0, kMissing},  // "       NaN"
                       {0, "RASI", 1, 1016.496277},
                       {213, "LFAulna", 2, -600.035278},
                       {426, "LFAulna", 0, 1080.263306},
                       {426, "LASI", 2, -482.820679}});
  CHECK(missing_samples(take) == 66);
  CHECK(take.warnings.empty());
}

TEST_CASE("dataWithBlanksForMissingMarkers.trc: long runs of blank fields, a space field") {
  const Take take = load(kVariants + "dataWithBlanksForMissingMarkers.trc");
  CHECK(take.frame_count() == 464);
  CHECK(take.marker_count() == 40);
  CHECK(take.data_rate_hz == 250.0);
  CHECK(take.orig_num_frames == 1103);
  CHECK(take.marker_names.back() == "RKJC");
  check_samples(take, {{0, "LTH3", 0, kMissing},
                       {0, "T10", 1, kMissing},
                       {232, "RKJC", 2, kMissing},
                       {57, "LTH3", 0, 4302.32861},  // first present sample (frame 58)
                       {463, "RKJC", 0, 1770.61169},
                       {463, "LTH3", 2, 636.57843}});
  CHECK(missing_samples(take) == 45015);
}

TEST_CASE("gait10dof18musc_walk_CRLF_line_ending.trc: CRLF, space-padded header numbers") {
  const Take take = load(kVariants + "gait10dof18musc_walk_CRLF_line_ending.trc");
  CHECK(take.frame_count() == 10);
  CHECK(take.header_num_frames == 10);
  CHECK(take.marker_count() == 41);
  CHECK(take.data_rate_hz == 60.0);
  CHECK(take.marker_names.front() == "R.ASIS");
  CHECK(take.marker_names.back() == "Top.Head");
  CHECK(take.times[9] == 0.15);
  check_samples(take, {{0, "R.ASIS", 0, 617.24762},
                       {0, "L.ASIS", 1, 1044.25842},
                       {5, "Top.Head", 2, 19.81245},
                       {9, "Top.Head", 0, 752.89178},  // last field before "\r\n"
                       {9, "R.ASIS", 2, 144.71632}});
  CHECK(missing_samples(take) == 0);
  CHECK(take.warnings.empty());
}

TEST_CASE("markers_walk.trc: header with spaces and doubled tabs") {
  const Take take = load(kVariants + "markers_walk.trc");
  CHECK(take.frame_count() == 238);
  CHECK(take.header_num_frames == 238);
  CHECK(take.marker_count() == 41);
  CHECK(take.header_num_markers == 41);
  CHECK(take.units == LengthUnit::millimetres);
  CHECK(take.data_rate_hz == 100.0);
  CHECK(take.orig_data_start_frame == 1);
  CHECK(take.marker_names.back() == "L.Toe");
  check_samples(take, {{0, "R.Shoulder", 0, -652.63},
                       {0, "L.Shoulder", 1, 1534.957},
                       {119, "L.Toe", 2, -287.042},
                       {237, "L.Toe", 0, 2461.683},
                       {237, "R.Shoulder", 2, -100.799}});
  CHECK(take.warnings.empty());
}

TEST_CASE("std_walking2_markers.trc: misaligned marker-name row, mostly NaN") {
  const Take take = load(kVariants + "std_walking2_markers.trc");
  CHECK(take.frame_count() == 126);
  CHECK(take.marker_count() == 44);
  CHECK(take.marker_names.front() == "RTH1");
  CHECK(take.marker_names[1] == "RFHD");
  CHECK(take.marker_names.back() == "RKJC");
  CHECK(take.times[125] == 4.992);
  check_samples(take, {{0, "RTH1", 0, kMissing},
                       {63, "RKJC", 2, 551.08},
                       {125, "RKJC", 0, kMissing}});
  CHECK(missing_samples(take) == 8427);
  // Its Time column steps by about 0.04 s (4.992 s over 125 steps) at DataRate 250, the last
  // step by 0.032 s.
  REQUIRE(take.warnings.size() == 2);
  CHECK(take.warnings[0] ==
        kVariants + "std_walking2_markers.trc:132: 1 row steps unevenly in time, the first here (0.032 s "
                    "after the previous row; the Time column's regular step is 0.039936 s); kept as "
                    "written, but the gap fill and the low-pass treat the rows as evenly spaced");
  CHECK(take.warnings[1] ==
        kVariants + "std_walking2_markers.trc:3: DataRate is 250 Hz but the Time column steps by "
                    "0.039936 s (25.0401 Hz, the mean of the steps within 50% of the median step: 125 "
                    "of 125); using DataRate, 250 Hz (--rate-from time would use 25.0401 Hz)");
  CHECK(take.data_rate_hz == 250.0);
}

TEST_CASE("AnimFace takes: 41 facial markers at 60 Hz") {
  struct Expect {
    const char* file;
    std::size_t frames;
    std::size_t mid_row;
    double mid_chin_l2_z;
    double last_chin_l2_x;
    double first_forehead_x;
  };
  const Expect expects[] = {
      {"AnimFace_CheeksMoCap.trc", 1499, 749, 9.4366, 191.0497, 137.0183},
      {"AnimFace_EyebrowsMoCap.trc", 902, 451, 4.4503, 194.6405, 136.2642},
      {"AnimFace_JawMoCap.trc", 1590, 795, -2.3256, 195.9302, 141.2384},
      {"AnimFace_NoseMoCap.trc", 962, 481, -1.0515, 192.758, 143.5201},
  };
  for (const Expect& e : expects) {
    INFO(e.file);
    const Take take = load(kSampleTakes + e.file);
    CHECK(take.frame_count() == e.frames);
    CHECK(take.marker_count() == 41);
    CHECK(take.data_rate_hz == 60.0);
    CHECK(take.units == LengthUnit::millimetres);
    CHECK(take.marker_names.front() == "ForeHead_M");
    CHECK(take.marker_names.back() == "Chin_L2");
    check_samples(take, {{0, "ForeHead_M", 0, e.first_forehead_x},
                         {e.mid_row, "Chin_L2", 2, e.mid_chin_l2_z},
                         {e.frames - 1, "Chin_L2", 0, e.last_chin_l2_x}});
    CHECK(missing_samples(take) == 0);
    CHECK(take.warnings.empty());
  }
}

TEST_CASE("synthetic: units cm and case-insensitive units") {
  std::string text = kSmallHeader;
  text.replace(text.find("\tmm\t"), 4, "\tCM\t");
  text += "1\t0\t1\t2\t3\t4\t5\t6\n";
  const Take take = parse(text);
  CHECK(take.units == LengthUnit::centimetres);
  CHECK(take.units_text == "CM");
  CHECK(romface::tools::millimetres_per_unit(take.units) == 10.0);
}

TEST_CASE("synthetic: NumFrames and NumMarkers that disagree: rows and names win, with warnings") {
  std::string text = kSmallHeader;
  text.replace(text.find("60\t60\t3\t2"), 9, "60\t60\t9\t5");
  text += "1\t0\t1\t2\t3\t4\t5\t6\n2\t0.016667\t1\t2\t3\t4\t5\t6\n";
  const Take take = parse(text);
  CHECK(take.frame_count() == 2);
  CHECK(take.header_num_frames == 9);
  CHECK(take.marker_count() == 2);
  REQUIRE(take.warnings.size() == 2);
  CHECK(take.warnings[0] == "mem.trc:3: NumFrames is 9 but 2 rows are present; using the rows");
  CHECK(take.warnings[1] == "mem.trc:4: NumMarkers is 5 but 2 markers are named; using the names");
}

TEST_CASE("synthetic: short rows leave trailing markers missing, blank lines between rows are skipped") {
  const Take take = parse(std::string(kSmallHeader) +
                          "1\t0\t1\t2\t3\n"        // Nose absent
                          "\n  \t \r\n"            // blank lines (spaces, tabs, CR)
                          "2\t0.1\t1\t2\n"         // Chin Z and Nose absent
                          "3\t0.2\n"               // only frame and time
                          "4\t0.3\t1\t2\t3\t4\t5\t6\t\t \t\n");  // trailing empty fields
  REQUIRE(take.frame_count() == 4);
  CHECK(take.present(0, 0));
  CHECK_FALSE(take.present(0, 1));
  CHECK(take.position(1, 0)[1] == 2.0);
  CHECK(std::isnan(take.position(1, 0)[2]));
  CHECK(std::isnan(take.position(2, 0)[0]));
  CHECK(take.position(3, 1)[2] == 6.0);
  CHECK(take.frame_numbers[3] == 4);
}

TEST_CASE("synthetic: space-separated header, padded fields, '+', E, BOM, CRLF, no final newline") {
  const std::string text =
      "\xEF\xBB\xBFPathFileType 4 (X/Y/Z) x.trc\r\n"
      "DataRate CameraRate NumFrames NumMarkers Units\r\n"
      "  120   120   2   1   mm\r\n"
      "Frame#\tTime\tA\r\n"
      "\t\tX1\tY1\tZ1\r\n"
      "\r\n"
      "  1 \t 0.0 \t +1.5\t  -2.5E+2 \t3e-3\r\n"
      "2\t0.008333\t.5\t1.\t-0";
  const Take take = parse(text);
  CHECK(take.data_rate_hz == 120.0);
  CHECK(take.source_name == "x.trc");
  REQUIRE(take.frame_count() == 2);
  CHECK(take.frame_numbers[0] == 1);
  CHECK(take.position(0, 0)[0] == 1.5);
  CHECK(take.position(0, 0)[1] == -250.0);
  CHECK(take.position(0, 0)[2] == 0.003);
  CHECK(take.position(1, 0)[0] == 0.5);
  CHECK(take.position(1, 0)[1] == 1.0);
  CHECK(take.position(1, 0)[2] == 0.0);
}

TEST_CASE("synthetic: long mantissas and many decimals parse exactly (fast path vs fallback)") {
  const Take take = parse(std::string(kSmallHeader) +
                          "1\t0\t0.1234567890123456789\t12345678901234567890\t9007199254740993\t"
                          "123.456789\t-0.000001\t1e-300\n");
  CHECK(take.position(0, 0)[0] == 0.1234567890123456789);
  CHECK(take.position(0, 0)[1] == 12345678901234567890.0);
  CHECK(take.position(0, 0)[2] == 9007199254740993.0);
  CHECK(take.position(0, 1)[0] == 123.456789);
  CHECK(take.position(0, 1)[1] == -0.000001);
  CHECK(take.position(0, 1)[2] == 1e-300);
}

TEST_CASE("every parsed value equals strtod of its text (random widths, signs, exponents)") {
  std::uint64_t state = 0x853C49E6748FEA9Bull;
  auto next = [&state] {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<std::uint32_t>(state >> 33);
  };
  const std::size_t markers = 5, rows = 400;
  std::string text =
      "PathFileType\t4\t(X/Y/Z)\tr.trc\nDataRate\tUnits\n100\tmm\nFrame#\tTime\tA\tB\tC\tD\tE\n\t\tX1\n";
  std::vector<std::string> fields;
  char buffer[64];
  for (std::size_t r = 0; r < rows; ++r) {
    text += std::to_string(r + 1) + "\t" + std::to_string(r) + ".5";
    for (std::size_t c = 0; c < markers * 3; ++c) {
      const double magnitude = std::pow(10.0, static_cast<double>(next() % 12) - 4.0);
      const double v = (next() % 2 ? -1.0 : 1.0) * magnitude * static_cast<double>(next()) / 4294967296.0;
      const unsigned style = next() % 10;
      if (style < 7) std::snprintf(buffer, sizeof buffer, "%.*f", static_cast<int>(next() % 10), v);
      else if (style < 9) std::snprintf(buffer, sizeof buffer, "%.*e", static_cast<int>(next() % 17), v);
      else std::snprintf(buffer, sizeof buffer, "%.17g", v);
      fields.emplace_back(buffer);
      text += '\t';
      text += buffer;
    }
    text += (r % 3 == 0) ? "\r\n" : "\n";
  }
  const Take take = parse(text);
  REQUIRE(take.frame_count() == rows);
  std::size_t mismatches = 0;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    if (take.positions[i] != std::strtod(fields[i].c_str(), nullptr)) {
      if (mismatches++ < 5) FAIL_CHECK("field " << i << " \"" << fields[i] << "\" parsed as " << take.positions[i]);
    }
  }
  CHECK(mismatches == 0);
}

TEST_CASE("synthetic: data past the named markers is checked, not kept, and warned about once") {
  const Take take = parse(std::string(kSmallHeader) +
                          "1\t0\t1\t2\t3\t4\t5\t6\n"                    // line 7: exact
                          "2\t0.016667\t1\t2\t3\t4\t5\t6\t7\t8\t9\n"    // line 8: one unnamed marker
                          "3\t0.033333\t1\t2\t3\t4\t5\t6\t\t\t\t\t \n"  // line 9: empty fields only
                          "4\t0.05\t1\t2\t3\t4\t5\t6\t\t\t\tNaN\t1e3\n");  // line 10: 5 more fields
  REQUIRE(take.frame_count() == 4);
  CHECK(take.marker_count() == 2);
  CHECK(take.positions.size() == 4 * 2 * 3);
  CHECK(take.position(1, 1)[2] == 6.0);
  CHECK(take.position(3, 1)[2] == 6.0);
  REQUIRE(take.warnings.size() == 2);
  CHECK(take.warnings[0] == "mem.trc:3: NumFrames is 3 but 4 rows are present; using the rows");
  CHECK(take.warnings[1] ==
        "mem.trc:8: 2 rows hold data past the 2 named markers, the first here (up to 5 more fields: "
        "2 unnamed markers); only the named markers are read");
}

TEST_CASE("synthetic: breaks in the Frame# sequence: one warning, the first break and a count") {
  const Take take = parse(std::string(kSmallHeader) +
                          "5\t0\n"
                          "6\t0.016667\n"
                          "8\t0.033333\n"    // line 9: a gap
                          "8\t0.05\n"        // line 10: a repeat
                          "\n"
                          "2\t0.066667\n"    // line 12: going back
                          "3\t0.083333\n");
  CHECK(take.frame_numbers == std::vector<long>{5, 6, 8, 8, 2, 3});
  REQUIRE(take.warnings.size() == 2);
  CHECK(take.warnings[0] == "mem.trc:3: NumFrames is 3 but 6 rows are present; using the rows");
  CHECK(take.warnings[1] ==
        "mem.trc:9: 3 rows break the Frame# sequence, the first here (Frame# 8 after 6); frame numbers "
        "are kept as written");
}

TEST_CASE("synthetic: frame numbers at the limits of long do not overflow the sequence check") {
  const std::string max = std::to_string(std::numeric_limits<long>::max());
  const std::string min = std::to_string(std::numeric_limits<long>::min());
  const Take take = parse(std::string(kSmallHeader) + min + "\t0\n" + max + "\t0.016667\n" + max +
                          "\t0.033333\n" + min + "\t0.05\n");
  CHECK(take.frame_numbers.front() == std::numeric_limits<long>::min());
  CHECK(take.frame_numbers[1] == std::numeric_limits<long>::max());
  REQUIRE(take.warnings.size() == 2);
  CHECK_THAT(take.warnings[1], Catch::StartsWith("mem.trc:8: 3 rows break the Frame# sequence"));
  Take rejected;
  TakeError error;
  CHECK_FALSE(romface::tools::parse_trc(std::string(kSmallHeader) + max + "0\t0\n", "mem.trc", rejected, error));
  CHECK(error.to_string() == "mem.trc:7:1: frame number \"" + max + "0\" is not an integer");
}

TEST_CASE("synthetic: repeated times: one warning with the first line and the count") {
  const Take take = parse(std::string(kSmallHeader) +
                          "1\t0.5\n"
                          "2\t0.5\n"       // line 8
                          "3\t0.516667\n"
                          "4\t0.516667\n"  // line 10
                          "5\t0.516667\n");  // line 11
  REQUIRE(take.warnings.size() == 2);
  CHECK(take.warnings[1] ==
        "mem.trc:8: 3 rows repeat the previous row's time, the first here (time 0.5); kept as written");
}

TEST_CASE("synthetic: a time less than the previous row's is refused, naming both lines") {
  Take take;
  TakeError error;
  REQUIRE_FALSE(romface::tools::parse_trc(std::string(kSmallHeader) +
                                              "1\t0.1\t1\n"
                                              "\n"
                                              "2\t 0.05\t1\n",  // line 9, time at column 4
                                          "mem.trc", take, error));
  CHECK(error.to_string() ==
        "mem.trc:9:4: time 0.05 is less than the previous row's time 0.1 (line 7): times must not decrease");
}

TEST_CASE("synthetic: comma-separated TRC, with CRLF, NaN, blank and short rows") {
  const Take take = parse(
      "PathFileType,4,(X/Y/Z),c.trc,,,,\r\n"
      "DataRate,CameraRate,NumFrames,NumMarkers,Units,,,\r\n"
      "50,50,3,2,m,,,\r\n"
      "Frame#,Time,Chin,,,Nose,,\r\n"
      ",,X1,Y1,Z1,X2,Y2,Z2\r\n"
      ",,,,,,,\r\n"
      "1,0,0.5,-1.25,2e-3,NaN,,7\r\n"
      " , ,\r\n"
      "2,0.02,1,2,3,4,5,6,,\r\n"
      "3,0.04,1,2\n");
  CHECK(take.data_rate_hz == 50.0);
  CHECK(take.units == LengthUnit::metres);
  CHECK(take.source_name == "c.trc");
  CHECK(take.marker_names == std::vector<std::string>{"Chin", "Nose"});
  REQUIRE(take.frame_count() == 3);
  CHECK(take.frame_numbers == std::vector<long>{1, 2, 3});
  CHECK(take.times == std::vector<double>{0.0, 0.02, 0.04});
  CHECK(take.position(0, 0)[0] == 0.5);
  CHECK(take.position(0, 0)[1] == -1.25);
  CHECK(take.position(0, 0)[2] == 0.002);
  CHECK(std::isnan(take.position(0, 1)[0]));
  CHECK(std::isnan(take.position(0, 1)[1]));
  CHECK(take.position(0, 1)[2] == 7.0);
  CHECK(take.position(1, 1)[2] == 6.0);
  CHECK(take.position(2, 0)[1] == 2.0);
  CHECK(std::isnan(take.position(2, 0)[2]));
  CHECK(take.warnings.empty());
}

TEST_CASE("synthetic: comma-separated TRC errors name line, column and culprit") {
  const std::string header =
      "PathFileType,4,(X/Y/Z),c.trc\nDataRate,NumFrames,Units\n50,1,mm\nFrame#,Time,A\n,,X1,Y1,Z1\n";
  Take take;
  TakeError error;
  CHECK_FALSE(romface::tools::parse_trc(header + "1,0,1,2\t3\n", "c.trc", take, error));
  CHECK(error.to_string() == "c.trc:6:7: field \"2\\x093\" is not a number (marker A, Y)");
  CHECK_FALSE(romface::tools::parse_trc(header + ",0,1,2,3\n", "c.trc", take, error));
  CHECK(error.to_string() == "c.trc:6:1: row has no frame number (first field is empty)");
  CHECK_FALSE(romface::tools::parse_trc(header + "1,0,1,2,3,4,x\n", "c.trc", take, error));
  CHECK(error.to_string() == "c.trc:6:13: field \"x\" is not a number (field 7, past the 1 named marker)");
}

TEST_CASE("synthetic: Time column against DataRate: rounding tolerated, a real disagreement warned") {
  auto take_at = [](const std::string& rate, const std::string& times) {
    std::istringstream in(times);
    std::string t, rows;
    int frames = 0;
    while (in >> t) rows += std::to_string(++frames) + "\t" + t + "\t1\t2\t3\n";
    return parse("PathFileType\t4\t(X/Y/Z)\tr.trc\nDataRate\tNumFrames\tNumMarkers\tUnits\n" + rate + "\t" +
                 std::to_string(frames) + "\t1\tmm\nFrame#\tTime\tA\n\t\tX1\tY1\tZ1\n" + rows);
  };
  // 60 Hz in 3 decimals: 2 steps of 0.017 / 0.016 are 60 Hz rounded.
  CHECK(take_at("60", "0 0.017 0.033").warnings.empty());
  CHECK(take_at("60", "0 0.017").warnings.empty());
  CHECK(take_at("30", "0.000 0.033 0.067 0.100").warnings.empty());
  // 2% off on a long, finely written column is a disagreement.
  std::string long_column;
  for (int i = 0; i < 200; ++i) long_column += std::to_string(i * 0.0170) + " ";
  const Take off = take_at("60", long_column);
  REQUIRE(off.warnings.size() == 1);
  CHECK(off.warnings[0] ==
        "mem.trc:3: DataRate is 60 Hz but the Time column steps by 0.017 s (58.8235 Hz, the mean of the "
        "steps within 50% of the median step: 199 of 199); using DataRate, 60 Hz (--rate-from time "
        "would use 58.8235 Hz)");
  // One frame, or every time equal: nothing to compare.
  CHECK(take_at("60", "5").warnings.empty());
  CHECK(take_at("60", "5 5 5").warnings.size() == 1);  // the repeated times only
  // A gap (a dropped row) and a stray last step do not move the estimate; they are uneven steps.
  CHECK(take_at("100", "0 0.01 0.02 0.05 0.06 0.07 0.08 0.0801").warnings ==
        std::vector<std::string>{
            "mem.trc:9: 2 rows step unevenly in time, the first here (0.03 s after the previous row; "
            "the Time column's regular step is 0.01 s, the uneven ones 0.0001 to 0.03 s); kept as "
            "written, but the gap fill and the low-pass treat the rows as evenly spaced"});
}

TEST_CASE("synthetic: --rate-from time where the Time column agrees keeps DataRate, CameraRate named when used") {
  romface::tools::TrcReadOptions from_time;
  from_time.rate_from = romface::tools::RateSource::time;
  Take take;
  TakeError error;
  std::string text = std::string(kSmallHeader) + "1\t0\n2\t0.017\n3\t0.033\n";
  REQUIRE(romface::tools::parse_trc(text, "mem.trc", take, error, nullptr, from_time));
  CHECK(take.data_rate_hz == 60.0);
  CHECK(take.warnings.empty());
  // No DataRate: CameraRate is the header's rate, and the warning says so.
  const std::string no_data_rate =
      "PathFileType\t4\t(X/Y/Z)\tr.trc\nCameraRate\tNumFrames\tNumMarkers\tUnits\n100\t3\t1\tmm\n"
      "Frame#\tTime\tA\n\t\tX1\tY1\tZ1\n"
      "1\t0\t1\t2\t3\n2\t0.1\t1\t2\t3\n3\t0.2\t1\t2\t3\n";
  REQUIRE(romface::tools::parse_trc(no_data_rate, "mem.trc", take, error, nullptr, from_time));
  CHECK(take.data_rate_hz == 10.0);
  CHECK(take.camera_rate_hz == 100.0);
  REQUIRE(take.warnings.size() == 2);
  CHECK(take.warnings[0] == "mem.trc:2: no DataRate; using CameraRate");
  CHECK(take.warnings[1] ==
        "mem.trc:3: CameraRate is 100 Hz but the Time column steps by 0.1 s (10 Hz, the mean of the steps "
        "within 50% of the median step: 2 of 2); using the Time column, 10 Hz");
}
