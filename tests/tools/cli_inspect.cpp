// `romface inspect`: real files (AnimFace takes, OpenSim's file with blanks) with asserted counts,
// the --json schema's exact keys, exit codes and messages. Also the streamed load_trc behind it:
// a file far larger than one read chunk loads exactly as parse_trc parses its whole text
// (values, CRLF, errors with their line and column past the first chunk).
#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#if defined(__unix__)
#include <sys/stat.h>
#endif

#include "parallel.h"
#include "run_process.h"
#include "sample_data.h"
#include "temp_dir.h"
#include "synthetic_face.h"
#include "take_io.h"
#include "trc.h"

using nlohmann::json;
using romface::tools::Take;
using romface::tools::TakeError;

namespace {
// Read options that stream even a small file in 1 MiB chunks (by default a file under 8 MiB is
// read whole and parsed as one window).
romface::tools::TrcReadOptions streaming() {
  romface::tools::TrcReadOptions options;
  options.whole_file_bytes = 0;
  return options;
}
}  // namespace
using romface_test::kSampleTakes;

namespace {

const romface_test::TempDir kTemp("cli_inspect");  // per process: cases run in parallel
const std::string& kTmp = kTemp.path();
const std::string kBlanks =
    std::string(ROMFACE_TEST_DATA_DIR) + "/trc-variants/dataWithBlanksForMissingMarkers.trc";

std::string cli() { return romface_test::cli_command(); }

std::string tmp(const std::string& name) { return kTemp.file(name); }

void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  REQUIRE(out.good());
}

json inspect_json(const std::string& path, const std::string& flags = "") {
  const auto r = romface_test::run_process(cli() + " inspect '" + path + "' --json" + flags);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  return json::parse(r.out);  // throws (fails the test) unless stdout is exactly one JSON value
}

std::string big_take_text(std::size_t frames) {
  romface_test::SyntheticFaceOptions options;
  options.frames = frames;
  romface_test::SyntheticFace face = romface_test::make_synthetic_face(options);
  romface_test::blank(face.take, 3, 1200, 40);
  return romface::tools::format_trc(face.take);
}

}  // namespace

TEST_CASE("inspect --help and usage errors") {
  auto r = romface_test::run_process(cli() + " inspect --help");
  CHECK(r.exit_code == 0);
  CHECK(r.out.find("--json") != std::string::npos);
  r = romface_test::run_process(cli() + " inspect");
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("take is required") != std::string::npos);
  r = romface_test::run_process(cli() + " inspect '" + kBlanks + "' --jsn");
  CHECK(r.exit_code == 2);
  r = romface_test::run_process(cli() + " inspect '" + kBlanks + "' '" + kBlanks + "'");
  CHECK(r.exit_code == 2);
}

TEST_CASE("inspect: data errors exit 1 and name the file, line and column") {
  auto r = romface_test::run_process(cli() + " inspect " + tmp("missing.trc"));
  CHECK(r.exit_code == 1);
  CHECK(r.err.find("romface inspect: " + tmp("missing.trc") + ": cannot open") != std::string::npos);
  const std::string bad = tmp("bad.trc");
  write_text(bad,
             "PathFileType\t4\t(X/Y/Z)\tbad.trc\n"
             "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\n"
             "120\t120\t2\t1\tmm\n"
             "Frame#\tTime\tChin\t\t\n"
             "\t\tX1\tY1\tZ1\n"
             "\n"
             "1\t0.0\t1\t2\t3\n"
             "2\t0.008\t1\t2.5q\t3\n");
  r = romface_test::run_process(cli() + " inspect '" + bad + "'");
  CHECK(r.exit_code == 1);
  CHECK(r.err.find(bad + ":8:11: field \"2.5q\" is not a number (marker Chin, Y)") != std::string::npos);
  CHECK(r.out.empty());
}

TEST_CASE("inspect: the AnimFace takes (41 markers, 60 Hz, no gaps)") {
  const struct {
    const char* file;
    std::size_t frames;
  } takes[] = {{"AnimFace_CheeksMoCap.trc", 1499},
               {"AnimFace_EyebrowsMoCap.trc", 902},
               {"AnimFace_JawMoCap.trc", 1590},
               {"AnimFace_NoseMoCap.trc", 962}};
  for (const auto& t : takes) {
    INFO(t.file);
    const json j = inspect_json(kSampleTakes + t.file);
    CHECK(j["frames"] == t.frames);
    CHECK(j["rate_hz"] == 60.0);
    CHECK(j["units"] == "mm");
    REQUIRE(j["markers"].size() == 41);
    CHECK(j["markers"][0]["name"] == "ForeHead_M");
    for (const json& m : j["markers"]) {
      CHECK(m["missing_frames"] == 0);
      CHECK(m["longest_gap"] == 0);
    }
  }
  const auto r = romface_test::run_process(cli() + " inspect '" + kSampleTakes + "AnimFace_JawMoCap.trc'");
  CHECK(r.exit_code == 0);
  CHECK(r.out.find("frames   1590 (26.500 s)") != std::string::npos);
  CHECK(r.out.find("rate     60 Hz") != std::string::npos);
  CHECK(r.out.find("markers  41") != std::string::npos);
  CHECK(r.out.find("41 of 41 markers complete") != std::string::npos);
}

TEST_CASE("inspect: a file with blank fields counts missing frames and the longest gap") {
  const json j = inspect_json(kBlanks);
  CHECK(j["frames"] == 464);
  CHECK(j["rate_hz"] == 250.0);
  REQUIRE(j["markers"].size() == 40);
  auto marker = [&](const std::string& name) {
    for (const json& m : j["markers"])
      if (m["name"] == name) return m;
    FAIL("no marker " << name);
    return json();
  };
  CHECK(marker("LTH3")["missing_frames"] == 57);
  CHECK(marker("LTH3")["longest_gap"] == 57);
  CHECK(marker("T10")["missing_frames"] == 99);
  CHECK(marker("LASI")["missing_frames"] == 451);
  CHECK(marker("STRN")["missing_frames"] == 463);
  CHECK(marker("RKJC")["longest_gap"] == 463);
  const auto r = romface_test::run_process(cli() + " inspect '" + kBlanks + "'");
  CHECK(r.out.find("0 of 40 markers complete") != std::string::npos);
}

TEST_CASE("inspect --json: exactly one object with exactly the documented keys") {
  const std::string path = tmp("gappy.trc");
  romface_test::SyntheticFace face = romface_test::make_synthetic_face();
  romface_test::blank(face.take, 2, 10, 4);
  romface_test::blank(face.take, 2, 100, 9);
  romface_test::blank(face.take, 5, 0, 1);
  TakeError error;
  REQUIRE(romface::tools::save_trc(path, face.take, error));
  const auto r = romface_test::run_process(cli() + " inspect '" + path + "' --json");
  REQUIRE(r.exit_code == 0);
  const json j = json::parse(r.out);
  REQUIRE(j.is_object());
  std::vector<std::string> keys;
  for (auto it = j.begin(); it != j.end(); ++it) keys.push_back(it.key());
  std::sort(keys.begin(), keys.end());
  CHECK(keys == std::vector<std::string>{"format", "frames", "markers", "rate_hz", "system", "units"});
  CHECK(j["format"] == "TRC");
  CHECK(j["system"].is_null());
  CHECK(j["frames"] == 600);
  CHECK(j["rate_hz"] == 120.0);
  CHECK(j["units"] == "mm");
  REQUIRE(j["markers"].size() == 37);
  for (const json& m : j["markers"]) {
    std::vector<std::string> marker_keys;
    for (auto it = m.begin(); it != m.end(); ++it) marker_keys.push_back(it.key());
    std::sort(marker_keys.begin(), marker_keys.end());
    CHECK(marker_keys == std::vector<std::string>{"longest_gap", "missing_frames", "name"});
  }
  CHECK(j["markers"][2]["name"] == "FaceRobot_RBHD");
  CHECK(j["markers"][2]["missing_frames"] == 13);
  CHECK(j["markers"][2]["longest_gap"] == 9);
  CHECK(j["markers"][5]["missing_frames"] == 1);
  CHECK(j["markers"][0]["missing_frames"] == 0);
}

TEST_CASE("load_trc streams: a file of many chunks loads exactly as parse_trc parses it") {
  std::string text = big_take_text(6000);  // ~8 MB: several 1 MiB read chunks
  REQUIRE(text.size() > 4u << 20);
  SECTION("LF") {}
  SECTION("CRLF") {
    std::string crlf;
    for (char c : text) {
      if (c == '\n') crlf += '\r';
      crlf += c;
    }
    text.swap(crlf);
  }
  const std::string path = tmp("big.trc");
  write_text(path, text);
  Take streamed, whole, read_whole;
  TakeError error;
  REQUIRE(romface::tools::load_trc(path, streamed, error, nullptr, streaming()));
  REQUIRE(romface::tools::parse_trc(text, path, whole, error));
  CHECK(streamed.frame_count() == 6000);
  // Read whole (the file is under whole_file_bytes): the same as parsed in memory.
  romface::tools::TrcReadOptions whole_file;
  whole_file.whole_file_bytes = text.size() + 1;
  romface::tools::Parallel pool(2);
  REQUIRE(romface::tools::load_trc(path, read_whole, error, &pool, whole_file));
  CHECK(read_whole.frame_numbers == whole.frame_numbers);
  CHECK(read_whole.times == whole.times);
  CHECK(read_whole.warnings == whole.warnings);
  CHECK(std::memcmp(read_whole.positions.data(), whole.positions.data(),
                    whole.positions.size() * sizeof(double)) == 0);
  CHECK(streamed.frame_numbers == whole.frame_numbers);
  CHECK(streamed.times == whole.times);
  REQUIRE(streamed.positions.size() == whole.positions.size());
  std::size_t different = 0;
  for (std::size_t i = 0; i < whole.positions.size(); ++i) {
    const double a = streamed.positions[i], b = whole.positions[i];
    different += (a == b || (std::isnan(a) && std::isnan(b))) ? 0 : 1;
  }
  CHECK(different == 0);
  CHECK(streamed.warnings == whole.warnings);
  // No copy-per-chunk growth: the estimate reserved about the final size.
  CHECK(streamed.positions.capacity() < whole.positions.size() * 11 / 10);
}

// A regular file under whole_file_bytes is mapped and parsed in place (trc.cpp MappedFile); a
// pipe, an empty file and a file at the limit are read. All give what parse_trc gives.
TEST_CASE("load_trc: a mapped file, a pipe and an empty file load as their text parses") {
  const std::string text = big_take_text(1500);  // ~2 MB
  Take parsed;
  TakeError error;
  REQUIRE(romface::tools::parse_trc(text, "take.trc", parsed, error));
  const auto same = [&](const Take& take) {
    CHECK(take.frame_numbers == parsed.frame_numbers);
    CHECK(take.marker_names == parsed.marker_names);
    REQUIRE(take.positions.size() == parsed.positions.size());
    CHECK(std::memcmp(take.positions.data(), parsed.positions.data(),
                      parsed.positions.size() * sizeof(double)) == 0);
  };
  const std::string path = tmp("mapped.trc");
  write_text(path, text);
  romface::tools::Parallel pool(2);
  for (const std::size_t limit : {text.size() + 1, text.size()}) {  // mapped, then read
    romface::tools::TrcReadOptions options;
    options.whole_file_bytes = limit;
    Take loaded;
    REQUIRE(romface::tools::load_trc(path, loaded, error, &pool, options));
    same(loaded);
  }
#if defined(__unix__)
  const std::string fifo = tmp("take.fifo");
  std::filesystem::remove(fifo);
  REQUIRE(mkfifo(fifo.c_str(), 0600) == 0);
  // A writer on its own thread: each end's open blocks until the other end is opened.
  std::thread writer([&] {
    std::ofstream out(fifo, std::ios::binary);
    out << text;
  });
  Take piped;
  const bool piped_ok = romface::tools::load_trc(fifo, piped, error, &pool);
  writer.join();
  REQUIRE(piped_ok);
  same(piped);
#endif
  const std::string empty = tmp("empty.trc");
  write_text(empty, "");
  Take none, none_parsed;
  TakeError from_file, from_text;
  CHECK_FALSE(romface::tools::load_trc(empty, none, from_file));
  CHECK_FALSE(romface::tools::parse_trc("", empty, none_parsed, from_text));
  CHECK(from_file.message == from_text.message);
  CHECK(from_file.line == from_text.line);
  CHECK_FALSE(from_file.message.empty());
}

#if defined(__unix__)
// `source | romface ARGS` in a shell of its own (run_process gives its command /dev/null as input).
romface_test::ProcessResult piped_into(const std::string& source, const std::string& args) {
  return romface_test::run_process("sh -c " +
                                   romface_test::shell_quote(source + " | " + cli() + args));
}

TEST_CASE("load_take and inspect read a pipe: TRC, C3D and .take as from the file") {
  // A pipe's first bytes, once read to tell the format, are gone: the stream is read whole, then
  // parsed in memory by the same readers.
  const std::string c3d = std::string(ROMFACE_TEST_DATA_DIR) + "/real-c3d/pyc3d_my-looped-motion.c3d";
  romface::tools::Parallel pool(2);
  for (const std::string& file : {romface_test::kSampleJawTrc, c3d, romface_test::kSampleJawTake}) {
    INFO(file);
    Take from_file, piped;
    TakeError error, piped_error;
    REQUIRE(romface::tools::load_take(file, from_file, error, {}, &pool));
    const std::string fifo = tmp("take_io.fifo");
    std::filesystem::remove(fifo);
    REQUIRE(mkfifo(fifo.c_str(), 0600) == 0);
    std::thread writer([&] {
      std::ifstream in(file, std::ios::binary);
      std::ofstream out(fifo, std::ios::binary);
      out << in.rdbuf();
    });
    const bool ok = romface::tools::load_take(fifo, piped, piped_error, {}, &pool);
    writer.join();
    INFO(piped_error.to_string());
    REQUIRE(ok);
    CHECK(piped.format == from_file.format);
    CHECK(piped.marker_names == from_file.marker_names);
    CHECK(piped.times == from_file.times);
    REQUIRE(piped.positions.size() == from_file.positions.size());
    CHECK(std::memcmp(piped.positions.data(), from_file.positions.data(),
                      from_file.positions.size() * sizeof(double)) == 0);
    // `cat FILE | romface inspect /dev/stdin` prints what `romface inspect FILE` does.
    const auto direct = romface_test::run_process(cli() + " inspect '" + file + "' --json");
    const auto through = piped_into("cat '" + file + "'", " inspect /dev/stdin --json");
    INFO(through.err);
    REQUIRE(through.exit_code == 0);
    CHECK(nlohmann::json::parse(direct.out) == nlohmann::json::parse(through.out));
  }
  // A stream that is no take, or empty, is refused naming it and the cause.
  const auto garbage = piped_into("printf garbage", " inspect /dev/stdin");
  CHECK(garbage.exit_code == 1);
  CHECK(garbage.err.find("/dev/stdin: not a take") != std::string::npos);
  const auto empty = piped_into("printf ''", " inspect /dev/stdin");
  CHECK(empty.exit_code == 1);
  CHECK(empty.err.find("/dev/stdin: empty file (0 bytes)") != std::string::npos);
}
#endif

TEST_CASE("load_trc streams: errors past the first chunk keep their line and column") {
  std::string text = big_take_text(3000);
  // Corrupt a field of frame 2500 (line 6 + 2500), and cut the file inside its last row.
  std::size_t line_start = 0;
  for (int line = 1; line < 6 + 2500; ++line) line_start = text.find('\n', line_start) + 1;
  const std::size_t field = text.find('\t', text.find('\t', text.find('\t', line_start) + 1) + 1) + 1;
  text.insert(field, "#");
  const std::string path = tmp("corrupt.trc");
  write_text(path, text);
  Take streamed, whole;
  TakeError streamed_error, whole_error;
  CHECK_FALSE(romface::tools::load_trc(path, streamed, streamed_error, nullptr, streaming()));
  CHECK_FALSE(romface::tools::parse_trc(text, path, whole, whole_error));
  CHECK(streamed_error.to_string() == whole_error.to_string());
  CHECK(streamed_error.line == 2506);
  CHECK(streamed_error.column == field - line_start + 1);

  std::string truncated = big_take_text(3000);
  truncated.resize(truncated.size() - 200);
  write_text(path, truncated);
  CHECK_FALSE(romface::tools::load_trc(path, streamed, streamed_error, nullptr, streaming()));
  CHECK_FALSE(romface::tools::parse_trc(truncated, path, whole, whole_error));
  CHECK(streamed_error.to_string() == whole_error.to_string());
  CHECK(streamed_error.message.find("file ends in the middle of a row") == 0);
}

TEST_CASE("load_trc streams: a line longer than a chunk, and a header-only file") {
  // 10,000 markers (the reader's limit) with 110-character names: the name row alone is > 1 MiB.
  std::string text = "PathFileType\t4\t(X/Y/Z)\twide.trc\nDataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\n"
                     "100\t100\t2\t10000\tmm\nFrame#\tTime";
  for (int m = 0; m < 10000; ++m) text += "\tMarker" + std::string(104, 'x') + std::to_string(m) + "\t\t";
  text += "\n\t\tX1\tY1\tZ1\n\n";
  REQUIRE(text.size() > (std::size_t{1} << 20));
  for (int f = 1; f <= 2; ++f) {
    text += std::to_string(f) + "\t0.0" + std::to_string(f);
    for (int c = 0; c < 30000; ++c) text += "\t1.5";
    text += "\n";
  }
  const std::string path = tmp("wide.trc");
  write_text(path, text);
  Take take;
  TakeError error;
  REQUIRE(romface::tools::load_trc(path, take, error, nullptr, streaming()));
  CHECK(take.marker_count() == 10000);
  CHECK(take.frame_count() == 2);
  CHECK(take.position(1, 9999)[2] == 1.5);

  write_text(path, "PathFileType\t4\t(X/Y/Z)\th.trc\nDataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\n"
                   "100\t100\t0\t1\tmm\nFrame#\tTime\tA\n\t\tX1\tY1\tZ1\n");
  REQUIRE(romface::tools::load_trc(path, take, error));
  CHECK(take.frame_count() == 0);
  write_text(path, "");
  CHECK_FALSE(romface::tools::load_trc(path, take, error));
  CHECK(error.to_string() == path + ":1:1: empty file");
}

TEST_CASE("inspect: a C3D shows its format and the system that wrote it, the same gaps as its TRC") {
  const std::string trc = tmp("gaps.trc"), c3d = tmp("gaps.c3d");
  romface_test::SyntheticFace face = romface_test::make_synthetic_face();
  romface_test::blank(face.take, 2, 10, 4);
  romface_test::blank(face.take, 7, 590, 10);  // to the end
  TakeError error;
  REQUIRE(romface::tools::save_trc(trc, face.take, error));
  auto r = romface_test::run_process(cli() + " convert '" + trc + "' -o '" + c3d + "'");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  json from_trc = inspect_json(trc), from_c3d = inspect_json(c3d);
  CHECK(from_c3d["format"] == "C3D");
  CHECK(from_c3d["system"].get<std::string>().rfind("romface, romface ", 0) == 0);
  CHECK(from_trc["format"] == "TRC");
  from_trc.erase("format");
  from_trc.erase("system");
  from_c3d.erase("format");
  from_c3d.erase("system");
  CHECK(from_c3d == from_trc);
  r = romface_test::run_process(cli() + " inspect '" + c3d + "'");
  CHECK(r.exit_code == 0);
  CHECK(r.out.find("  format   C3D\n  system   romface, romface ") != std::string::npos);
  CHECK(r.out.find("frames   600 (5.000 s)") != std::string::npos);
  r = romface_test::run_process(cli() + " inspect '" + trc + "'");
  CHECK(r.out.find("  format   TRC\n  rate") != std::string::npos);  // a TRC names no system

  // A real C3D written by py-c3d: (0, 0, 0) samples are missing unless --keep-origin.
  const std::string looped = std::string(ROMFACE_TEST_DATA_DIR) + "/real-c3d/pyc3d_my-looped-motion.c3d";
  const json missing = inspect_json(looped), kept = inspect_json(looped, " --keep-origin");
  std::size_t missing_frames = 0, kept_frames = 0;
  for (const json& m : missing["markers"]) missing_frames += m["missing_frames"].get<std::size_t>();
  for (const json& m : kept["markers"]) kept_frames += m["missing_frames"].get<std::size_t>();
  CHECK(missing_frames == 452);
  CHECK(kept_frames == 0);
  CHECK(missing["frames"] == 900);
  CHECK(missing["rate_hz"] == 50.0);
  r = romface_test::run_process(cli() + " inspect '" + looped + "' --json");
  CHECK(r.err.find("warning: " + looped + ": 452 point-frame(s) at exactly (0, 0, 0)") != std::string::npos);
}
