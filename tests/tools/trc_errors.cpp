// Malformed TRC input: each case asserts the line, the column and the part of the message that
// names the culprit; truncating or corrupting valid files at many offsets never crashes.
#include <catch2/catch.hpp>

#include <cstdint>
#include <fstream>
#include <sstream>
#include <string>

#include "run_process.h"
#include "take_io.h"
#include "temp_dir.h"
#include "trc.h"

using romface::tools::Take;
using romface::tools::TakeError;

namespace {

// Lines 1-6 header, rows on lines 7, 8, 9.
const std::string kValid =
    "PathFileType\t4\t(X/Y/Z)\ttake.trc\n"
    "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames\n"
    "60\t60\t3\t2\tmm\t60\t1\t3\n"
    "Frame#\tTime\tChin\t\t\tNose\t\t\n"
    "\t\tX1\tY1\tZ1\tX2\tY2\tZ2\n"
    "\n"
    "1\t0.000\t1.5\t2.5\t3.5\t4.5\t5.5\t6.5\n"
    "2\t0.017\t1.6\t2.6\t3.6\t4.6\t5.6\t6.6\n"
    "3\t0.033\t1.7\t2.7\t3.7\t4.7\t5.7\t6.7\n";

TakeError parse_error(const std::string& text) {
  Take take;
  TakeError error;
  const bool ok = romface::tools::parse_trc(text, "take.trc", take, error);
  REQUIRE_FALSE(ok);
  INFO(error.to_string());
  CHECK(error.file == "take.trc");
  CHECK(!error.message.empty());
  return error;
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  REQUIRE(at != std::string::npos);
  text.replace(at, from.size(), to);
  return text;
}

// `ascii` as UTF-16, little- or big-endian, with or without a byte-order mark.
std::string utf16(const std::string& ascii, bool little, bool mark) {
  std::string out;
  if (mark) out = little ? "\xFF\xFE" : "\xFE\xFF";
  for (char c : ascii) out += little ? std::string{c, '\0'} : std::string{'\0', c};
  return out;
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

TEST_CASE("the valid base text parses") {
  Take take;
  TakeError error;
  REQUIRE(romface::tools::parse_trc(kValid, "take.trc", take, error));
  CHECK(take.frame_count() == 3);
}

TEST_CASE("empty file") {
  const TakeError e = parse_error("");
  CHECK(e.line == 1);
  CHECK(e.column == 1);
  CHECK(e.to_string() == "take.trc:1:1: empty file");
}

TEST_CASE("binary junk") {
  const std::string junk("\x7f" "ELF\x02\x01\x01\0\0\0\0\0\0\0\0\0\x03\0>\0\x01\0\0\0", 24);
  const TakeError e = parse_error(junk);
  CHECK(e.line == 1);
  CHECK(e.column == 1);
  CHECK_THAT(e.message, Catch::StartsWith("not a TRC file: expected \"PathFileType\""));
  CHECK_THAT(e.message, Catch::Contains("\\x7fELF"));
}

TEST_CASE("a field that is not a number names line, column, marker and axis") {
  const TakeError e = parse_error(replaced(kValid, "2\t0.017\t1.6\t2.6", "2\t0.017\t1.6\tabc"));
  CHECK(e.to_string() == "take.trc:8:13: field \"abc\" is not a number (marker Chin, Y)");
}

TEST_CASE("a number followed by junk in the same field") {
  const TakeError e = parse_error(replaced(kValid, "4.6\t5.6", "4.6\t5.6x"));
  CHECK(e.line == 8);
  CHECK(e.column == 25);
  CHECK(e.message == "field \"5.6x\" is not a number (marker Nose, Y)");
}

TEST_CASE("a malformed exponent") {
  const TakeError e = parse_error(replaced(kValid, "3.7\t4.7", "3.7e+\t4.7"));
  CHECK(e.line == 9);
  CHECK(e.message == "field \"3.7e+\" is not a number (marker Chin, Z)");
}

TEST_CASE("infinite values are rejected") {
  const TakeError e = parse_error(replaced(kValid, "1.5\t2.5", "inf\t2.5"));
  CHECK(e.line == 7);
  CHECK(e.column == 9);
  CHECK(e.message == "field \"inf\" is not finite (marker Chin, X)");
  CHECK(parse_error(replaced(kValid, "1.5\t2.5", "1.5\t1e999")).message ==
        "field \"1e999\" is not finite (marker Chin, Y)");
}

TEST_CASE("a bad time") {
  const TakeError e = parse_error(replaced(kValid, "0.017", "0.0x7"));
  CHECK(e.to_string() == "take.trc:8:3: field \"0.0x7\" is not a number (time)");
  const TakeError missing = parse_error(replaced(kValid, "2\t0.017\t", "2\t \t"));
  CHECK(missing.line == 8);
  CHECK(missing.message == "time is missing");
}

TEST_CASE("a bad frame number") {
  const TakeError e = parse_error(replaced(kValid, "3\t0.033", "3.5\t0.033"));
  CHECK(e.to_string() == "take.trc:9:1: frame number \"3.5\" is not an integer");
  const TakeError lead = parse_error(replaced(kValid, "3\t0.033", "x3\t0.033"));
  CHECK(lead.line == 9);
  CHECK(lead.message == "frame number \"x3\" is not an integer");
  const TakeError none = parse_error(replaced(kValid, "3\t0.033", "\t0.033"));
  CHECK(none.line == 9);
  CHECK(none.message == "row has no frame number (first field is empty)");
}

TEST_CASE("fields past the named markers must be numbers (they are unnamed markers' data)") {
  const TakeError e = parse_error(replaced(kValid, "5.6\t6.6\n", "5.6\t6.6\t\t7.x\n"));
  CHECK(e.line == 8);
  CHECK(e.column == 34);
  CHECK(e.message == "field \"7.x\" is not a number (field 10, past the 2 named markers)");
  CHECK(parse_error(replaced(kValid, "6.5\n", "6.5\tinf\n")).to_string() ==
        "take.trc:7:33: field \"inf\" is not finite (field 9, past the 2 named markers)");
}

TEST_CASE("a NUL byte inside the data") {
  const TakeError e = parse_error(replaced(kValid, "2.7\t3.7", std::string("2.\0" "7\t3.7", 6)));
  CHECK(e.line == 9);
  CHECK(e.column == 13);
  CHECK_THAT(e.message, Catch::Contains("\\x00") && Catch::Contains("(marker Chin, Y)"));
}

TEST_CASE("header errors") {
  SECTION("units") {
    const TakeError e = parse_error(replaced(kValid, "\tmm\t", "\tft\t"));
    CHECK(e.to_string() == "take.trc:3:11: units \"ft\" are not supported (expected mm, cm or m)");
  }
  SECTION("DataRate not a number") {
    const TakeError e = parse_error(replaced(kValid, "60\t60\t3", "6O\t60\t3"));
    CHECK(e.to_string() == "take.trc:3:1: header value \"6O\" for DataRate is not a number");
  }
  SECTION("DataRate not positive") {
    const TakeError e = parse_error(replaced(kValid, "60\t60\t3", "0\t60\t3"));
    CHECK(e.to_string() == "take.trc:3:1: DataRate must be positive");
  }
  SECTION("fewer values than keys") {
    const TakeError e = parse_error(replaced(kValid, "60\t1\t3\n", "60\t1\n"));
    CHECK(e.line == 3);
    CHECK_THAT(e.message, Catch::StartsWith("header has 8 keys but 7 values (no value for OrigNumFrames)"));
  }
  SECTION("no Frame# row") {
    const TakeError e = parse_error(replaced(kValid, "Frame#\tTime", "Frame\tTime"));
    CHECK(e.to_string() == "take.trc:4:1: expected \"Frame#\" to start the marker-name row, found \"Frame\"");
  }
  SECTION("no marker names") {
    const TakeError e = parse_error(replaced(kValid, "Frame#\tTime\tChin\t\t\tNose\t\t\n", "Frame#\tTime\t\t\n"));
    CHECK(e.line == 4);
    CHECK(e.message ==
          "the file names no markers (nothing after Frame# and Time in the marker-name row; "
          "NumMarkers 2), so nothing can be matched to a profile");
  }
  SECTION("duplicate marker") {
    const TakeError e = parse_error(replaced(kValid, "\tNose\t", "\tChin\t"));
    CHECK(e.to_string() == "take.trc:4:20: marker \"Chin\" is named twice (markers 1 and 2)");
  }
  SECTION("no PathFileType") {
    const TakeError e = parse_error(replaced(kValid, "PathFileType", "  PathType"));
    CHECK(e.to_string() == "take.trc:1:3: not a TRC file: expected \"PathFileType\" at the start, found \"PathType\"");
  }
}

TEST_CASE("truncated files") {
  SECTION("in the header") {
    const TakeError e = parse_error(kValid.substr(0, kValid.find("Frame#")));
    CHECK(e.line == 4);
    CHECK_THAT(e.message, Catch::StartsWith("file ends in the header"));
    CHECK(parse_error(kValid.substr(0, kValid.find("\t\tX1"))).message ==
          "file ends in the header (expected the X1 Y1 Z1 ... row); is it truncated?");
    CHECK(parse_error(kValid.substr(0, kValid.find("60\t60"))).to_string() ==
          "take.trc:3:1: file ends in the header (expected the row of header values); is it truncated?");
    CHECK(parse_error(kValid.substr(0, kValid.find("DataRate"))).to_string() ==
          "take.trc:2:1: file ends in the header (expected the DataRate CameraRate ... row); is it "
          "truncated?");
    CHECK(parse_error(kValid.substr(0, kValid.find("60\t60"))).line == 3);
  }
  SECTION("in the middle of a row") {
    const std::string cut = kValid.substr(0, kValid.find("3.7\t4.7"));  // line 9 ends after Y
    const TakeError e = parse_error(cut);
    CHECK(e.line == 9);
    CHECK(e.column == cut.size() - cut.rfind('\n'));
    CHECK(e.message == "file ends in the middle of a row (5 of 8 fields); is it truncated?");
  }
  SECTION("after the frame number") {
    const TakeError e = parse_error(kValid.substr(0, kValid.find("\t0.033")));
    CHECK(e.line == 9);
    CHECK(e.message == "row ends after the frame number (no time)");
  }
}

TEST_CASE("truncating every variant file at many offsets never crashes") {
  const char* files[] = {"exampleFormat.trc", "dataWithEformat.trc", "dataWithNaNsOfDifferentCases.trc",
                         "gait10dof18musc_walk_CRLF_line_ending.trc", "std_walking2_markers.trc",
                         "markers_walk.trc", "dataWithNaNsWithSpaces.trc",
                         "dataWithBlanksForMissingMarkers.trc"};
  std::size_t parsed = 0, rejected = 0;
  for (const char* name : files) {
    const std::string full = read_file(std::string(ROMFACE_TEST_DATA_DIR) + "/trc-variants/" + name);
    REQUIRE(!full.empty());
    // Every offset in the header and the first rows, then a stride through the rest.
    const std::size_t dense = std::min<std::size_t>(full.size(), 6000);
    const std::size_t stride = std::max<std::size_t>(1, full.size() / 400);
    for (std::size_t cut = 0; cut < full.size(); cut += (cut < dense ? 1 : stride)) {
      // A copy of exactly cut bytes, so reading past the end is caught by sanitizers.
      const std::string text = full.substr(0, cut);
      Take take;
      TakeError error;
      if (romface::tools::parse_trc(text, name, take, error)) {
        ++parsed;
      } else {
        ++rejected;
        INFO(name << " cut at " << cut << ": " << error.to_string());
        CHECK(error.line >= 1);
        CHECK(error.column >= 1);
        CHECK(!error.message.empty());
      }
    }
  }
  CHECK(parsed > 0);
  CHECK(rejected > 0);
}

TEST_CASE("corrupting bytes of a valid file never crashes") {
  const std::string full =
      read_file(std::string(ROMFACE_TEST_DATA_DIR) + "/trc-variants/dataWithNaNsOfDifferentCases.trc");
  REQUIRE(!full.empty());
  std::uint64_t state = 0x9E3779B97F4A7C15ull;
  auto next = [&state] {
    state ^= state << 13;
    state ^= state >> 7;
    state ^= state << 17;
    return state;
  };
  const char nasty[] = {'\0', '\t', '\n', '\r', ' ', '-', '+', '.', 'e', 'E', 'N', 'x', '\xff', '9'};
  for (int trial = 0; trial < 3000; ++trial) {
    std::string text = full;
    const int edits = 1 + static_cast<int>(next() % 4);
    for (int k = 0; k < edits; ++k) {
      const std::size_t at = next() % text.size();
      text[at] = nasty[next() % sizeof nasty];
    }
    Take take;
    TakeError error;
    if (!romface::tools::parse_trc(text, "fuzz.trc", take, error)) {
      CHECK(error.line >= 1);
      CHECK(!error.message.empty());
    } else {
      CHECK(take.positions.size() == take.frame_count() * take.marker_count() * 3);
    }
  }
}

TEST_CASE("load_trc on a missing file") {
  Take take;
  TakeError error;
  REQUIRE_FALSE(romface::tools::load_trc("/nonexistent/dir/x.trc", take, error));
  CHECK(error.line == 0);
  CHECK_THAT(error.to_string(), Catch::StartsWith("/nonexistent/dir/x.trc: cannot open: "));
}

// ---- hostile headers: counts, names, limits -----------------------------------------------

TEST_CASE("header counts are whole numbers within 32 bits, checked before they become integers") {
  // NumFrames is the 3rd value of line 3 (column 7), NumMarkers the 4th (9), OrigDataStartFrame
  // the 7th (17).
  CHECK(parse_error(replaced(kValid, "60\t60\t3\t2", "60\t60\t1e300\t2")).to_string() ==
        "take.trc:3:7: NumFrames 1e300 is not a count (a whole number from 0 to 2147483647)");
  CHECK(parse_error(replaced(kValid, "60\t60\t3\t2", "60\t60\t-1\t2")).to_string() ==
        "take.trc:3:7: NumFrames -1 is not a count (a whole number from 0 to 2147483647)");
  CHECK(parse_error(replaced(kValid, "60\t60\t3\t2", "60\t60\tNaN\t2")).to_string() ==
        "take.trc:3:7: header value \"NaN\" for NumFrames is not a number");
  CHECK(parse_error(replaced(kValid, "60\t60\t3\t2", "60\t60\t2.5\t2")).to_string() ==
        "take.trc:3:7: NumFrames 2.5 is not a count (a whole number from 0 to 2147483647)");
  CHECK(parse_error(replaced(kValid, "60\t60\t3\t2", "60\t60\t2147483648\t2")).to_string() ==
        "take.trc:3:7: NumFrames 2147483648 is not a count (a whole number from 0 to 2147483647)");
  CHECK(parse_error(replaced(kValid, "60\t60\t3\t2", "60\t60\t3\t-1e300")).to_string() ==
        "take.trc:3:9: NumMarkers -1e300 is not a count (a whole number from 0 to 2147483647)");
  CHECK(parse_error(replaced(kValid, "60\t1\t3\n", "60\t1e10\t3\n")).to_string() ==
        "take.trc:3:17: OrigDataStartFrame 1e10 is not a frame number (a whole number from "
        "-2147483648 to 2147483647)");
  CHECK(parse_error(replaced(kValid, "60\t1\t3\n", "60\t1\t-3\n")).to_string() ==
        "take.trc:3:19: OrigNumFrames -3 is not a count (a whole number from 0 to 2147483647)");
  // In range: read as written (a start frame may be negative; NumFrames 2147483647 is a count).
  Take take;
  TakeError error;
  REQUIRE(romface::tools::parse_trc(replaced(replaced(kValid, "60\t1\t3\n", "60\t-5\t3\n"),
                                             "60\t60\t3\t2", "60\t60\t2147483647\t2"),
                                    "take.trc", take, error));
  CHECK(take.orig_data_start_frame == -5);
  CHECK(take.header_num_frames == 2147483647);
  REQUIRE(!take.warnings.empty());
  CHECK(take.warnings[0] == "take.trc:3: NumFrames is 2147483647 but 3 rows are present; using the rows");
}

namespace {

// kValid's header with `names` marker names M0, M1, ... (the last one `last` when given) and one
// row that leaves them all missing.
std::string many_names(std::size_t names, const std::string& last = "") {
  std::string text =
      "PathFileType\t4\t(X/Y/Z)\ttake.trc\n"
      "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\n"
      "60\t60\t1\t" + std::to_string(names) + "\tmm\n"
      "Frame#\tTime";
  text.reserve(names * 12 + 200);
  for (std::size_t i = 0; i < names; ++i)
    text += "\t" + (i + 1 == names && !last.empty() ? last : "M" + std::to_string(i)) + "\t\t";
  text += "\n\t\tX1\tY1\tZ1\n\n1\t0\n";
  return text;
}

// 1-based column of `field` (a tab-delimited field) on the line that holds it.
std::size_t column_of(const std::string& text, const std::string& field) {
  const std::size_t at = text.find("\t" + field + "\t");
  REQUIRE(at != std::string::npos);
  return at + 2 - (text.rfind('\n', at) + 1);
}

}  // namespace

TEST_CASE("marker names: 10^5 and 10^6 are refused at the limit, in linear time") {
  // Names were checked pairwise: 100,000 took 13 s. Now a hash set, and at most 10,000 names.
  for (const std::size_t n : {std::size_t{100000}, std::size_t{1000000}}) {
    INFO(n << " names");
    const std::string text = many_names(n);
    const TakeError e = parse_error(text);
    CHECK(e.line == 4);
    CHECK(e.column == column_of(text, "M10000"));
    CHECK(e.message == "the marker-name row names " + std::to_string(n) +
                           " markers, more than 10000 (the reader's limit); marker 10001 is \"M10000\"");
  }
  // 10,000 names are read; one named twice is found among them (the last repeats the first).
  Take take;
  TakeError error;
  REQUIRE(romface::tools::parse_trc(many_names(10000), "take.trc", take, error));
  CHECK(take.marker_count() == 10000);
  CHECK(take.marker_names.back() == "M9999");
  const std::string twice = many_names(10000, "M0");
  const TakeError e = parse_error(twice);
  CHECK(e.line == 4);
  CHECK(e.column == twice.rfind("\tM0\t") + 2 - (twice.rfind('\n', twice.rfind("\tM0\t")) + 1));
  CHECK(e.message == "marker \"M0\" is named twice (markers 1 and 10000)");
  // A lower limit (TrcReadOptions) is reported the same way.
  romface::tools::TrcReadOptions options;
  options.max_markers = 1;
  REQUIRE_FALSE(romface::tools::parse_trc(kValid, "take.trc", take, error, nullptr, options));
  CHECK(error.to_string() ==
        "take.trc:4:20: the marker-name row names 2 markers, more than 1 (the reader's limit); "
        "marker 2 is \"Nose\"");
}

TEST_CASE("a NUL byte in a marker name is refused at its column, not cut") {
  const TakeError e = parse_error(replaced(kValid, "\tNose\t", std::string("\tNo\0se\t", 7)));
  CHECK(e.to_string() == "take.trc:4:22: marker 2's name \"No\\x00se\" holds a NUL byte");
  const TakeError first = parse_error(replaced(kValid, "\tChin\t", std::string("\t\0Chin\t", 7)));
  CHECK(first.to_string() == "take.trc:4:13: marker 1's name \"\\x00Chin\" holds a NUL byte");
}

TEST_CASE("numbers beyond a float's range and times beyond 2^32 s are refused") {
  CHECK(parse_error(replaced(kValid, "1.5\t2.5", "1.5\t1e39")).to_string() ==
        "take.trc:7:13: field \"1e39\" is beyond a 32-bit float's range (marker Chin, Y)");
  CHECK(parse_error(replaced(kValid, "6.5\n", "6.5\t-4e38\n")).to_string() ==
        "take.trc:7:33: field \"-4e38\" is beyond a 32-bit float's range (field 9, past the 2 named "
        "markers)");
  for (const char* time : {"1e300", "1e39", "4294967296", "-5e9"}) {
    INFO(time);
    CHECK(parse_error(replaced(kValid, "2\t0.017", std::string("2\t") + time)).to_string() ==
          std::string("take.trc:8:3: time \"") + time +
              "\" is beyond +-4294967296 s (2^32 s, the reader's limit)");
  }
  // Just within: a float's largest value, and Unix times.
  Take take;
  TakeError error;
  CHECK(romface::tools::parse_trc(replaced(kValid, "1.5\t2.5", "1.5\t3.4e38"), "take.trc", take, error));
  CHECK(romface::tools::parse_trc(
      replaced(replaced(replaced(kValid, "\t0.000\t", "\t1700000000.000\t"), "\t0.017\t",
                        "\t1700000000.017\t"),
               "\t0.033\t", "\t1700000000.033\t"),
      "take.trc", take, error));
  CHECK(take.times[2] == 1700000000.033);
}

TEST_CASE("the row limit: refused at the first row past it, after the rows before are checked") {
  romface::tools::TrcReadOptions options;
  options.max_rows = 2;
  Take take;
  TakeError error;
  REQUIRE_FALSE(romface::tools::parse_trc(kValid, "take.trc", take, error, nullptr, options));
  CHECK(error.to_string() ==
        "take.trc:9:1: more than 2 rows, the reader's limit for 2 named markers (at most 2 rows "
        "and 100000000 marker-frames); this is the first row past it");
  // Blank lines take no row; the marker-frames limit (2 markers x 2 rows) says so too.
  options = {};
  options.max_samples = 5;
  const std::string blanks = replaced(replaced(kValid, "6.6\n", "6.6\n\n \t\n"), "5.5\t6.5\n", "5.5\t6.5\n\n");
  REQUIRE_FALSE(romface::tools::parse_trc(blanks, "take.trc", take, error, nullptr, options));
  CHECK(error.to_string() ==
        "take.trc:12:1: more than 2 rows, the reader's limit for 2 named markers (at most "
        "10000000 rows and 5 marker-frames); this is the first row past it");
  // An error in a row before the limit wins.
  REQUIRE_FALSE(romface::tools::parse_trc(replaced(blanks, "1.6\t2.6", "1.6\tx"), "take.trc", take,
                                          error, nullptr, options));
  CHECK(error.to_string() == "take.trc:9:13: field \"x\" is not a number (marker Chin, Y)");
  // At the limit: read.
  options.max_samples = 6;
  CHECK(romface::tools::parse_trc(blanks, "take.trc", take, error, nullptr, options));
  CHECK(take.frame_count() == 3);
}

TEST_CASE("a UTF-16 TRC (LE or BE, with or without a byte-order mark) is refused as UTF-16 text") {
  const romface_test::TempDir dir("trc_errors_utf16");
  const struct {
    bool little, mark;
    const char* name;
    const char* encoding;
  } cases[] = {
      {true, true, "le_bom.trc", "UTF-16 little-endian text (byte-order mark FF FE)"},
      {false, true, "be_bom.trc", "UTF-16 big-endian text (byte-order mark FE FF)"},
      {true, false, "le.trc", "UTF-16 little-endian text (no byte-order mark)"},
      {false, false, "be.trc", "UTF-16 big-endian text (no byte-order mark)"},
  };
  for (const auto& c : cases) {
    INFO(c.name);
    const std::string text = utf16(kValid, c.little, c.mark);
    const std::string message = std::string("a TRC file in ") + c.encoding +
                                ": TRC files are read as UTF-8 (or ASCII) text; save it as UTF-8 "
                                "(in Notepad: Save as, Encoding UTF-8)";
    // The TRC reader, in memory and from a file.
    const TakeError parsed = parse_error(text);
    CHECK(parsed.to_string() == "take.trc:1:1: " + message);
    const std::string path = dir.file(c.name);
    std::ofstream(path, std::ios::binary) << text;
    Take take;
    TakeError error;
    CHECK_FALSE(romface::tools::load_trc(path, take, error));
    CHECK(error.to_string() == path + ":1:1: " + message);
    // load_take (every command), and `romface inspect`.
    CHECK_FALSE(romface::tools::load_take(path, take, error));
    CHECK(error.to_string() == path + ": " + message);
    const auto r = romface_test::run_process(romface_test::cli_command() + " inspect " +
                                             romface_test::shell_quote(path));
    CHECK(r.exit_code == 1);
    CHECK(r.err == "romface inspect: " + path + ": " + message + "\n");
    CHECK(r.out.empty());
  }
  // UTF-16 text that is no TRC, and UTF-16 with only a mark: named as UTF-16 too.
  const std::string hello = dir.file("hello.txt");
  std::ofstream(hello, std::ios::binary) << utf16("hello, world\r\n", true, true);
  Take take;
  TakeError error;
  CHECK_FALSE(romface::tools::load_take(hello, take, error));
  const std::string not_a_take =
      ": UTF-16 little-endian text (byte-order mark FF FE), not a take: takes are C3D, .take, or "
      "TRC in UTF-8 (or ASCII) text; save a UTF-16 TRC as UTF-8";
  CHECK(error.to_string() == hello + not_a_take);
  const std::string mark = dir.file("mark.trc");
  std::ofstream(mark, std::ios::binary) << "\xFF\xFE";
  CHECK_FALSE(romface::tools::load_take(mark, take, error));
  CHECK(error.to_string() == mark + not_a_take);
  // UTF-8 (with its mark) still reads; ASCII alternating with other bytes is not called UTF-16.
  REQUIRE(romface::tools::parse_trc("\xEF\xBB\xBF" + kValid, "take.trc", take, error));
  CHECK(take.frame_count() == 3);
  CHECK_FALSE(romface::tools::utf16_refusal("P\x01" "a\0t\0h\0", 8));
  CHECK_FALSE(romface::tools::utf16_refusal(kValid.data(), kValid.size()));
}
