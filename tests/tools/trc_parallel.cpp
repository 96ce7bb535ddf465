// TRC parsing on a thread pool: a big stretch of rows is cut at newlines into one piece per
// thread. The take, its warnings and the first error in the file must be exactly what parsing
// on one thread gives, wherever the cuts fall (blank lines inside pieces, errors in several
// pieces, an unterminated last row, files streamed from disk).
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>

#include "parallel.h"
#include "temp_dir.h"
#include "trc.h"

using romface::tools::Parallel;
using romface::tools::Take;
using romface::tools::TakeError;

namespace {

// A take of `frames` rows x 20 markers; rows listed in `blank_after` are followed by a blank
// line, rows in `empty_fields` have missing samples.
std::string make_text(std::size_t frames, bool blank_lines, bool final_newline = true) {
  std::string text =
      "PathFileType\t4\t(X/Y/Z)\tbig.trc\n"
      "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames\n";
  text += "100\t100\t" + std::to_string(frames) + "\t20\tmm\t100\t1\t" + std::to_string(frames) + "\n";
  text += "Frame#\tTime";
  for (int m = 0; m < 20; ++m) text += "\tM" + std::to_string(m) + "\t\t";
  text += "\n\t";
  for (int m = 1; m <= 20; ++m) text += "\tX" + std::to_string(m) + "\tY" + std::to_string(m) + "\tZ" + std::to_string(m);
  text += "\n\n";
  char number[64];
  for (std::size_t f = 0; f < frames; ++f) {
    text += std::to_string(f + 1) + "\t" + std::to_string(double(f) / 100.0);
    for (int c = 0; c < 60; ++c) {
      text += '\t';
      if ((f * 7 + std::size_t(c)) % 101 == 3) continue;  // a missing sample
      std::snprintf(number, sizeof number, "%.5f", std::sin(double(f) * 0.01 + c) * 100.0 + c);
      text += number;
    }
    if (f + 1 < frames || final_newline) text += '\n';
    if (blank_lines && f % 997 == 500) text += "\t\t \r\n";
  }
  return text;
}

void require_same(const Take& a, const Take& b) {
  REQUIRE(a.frame_count() == b.frame_count());
  REQUIRE(a.marker_names == b.marker_names);
  CHECK(a.frame_numbers == b.frame_numbers);
  CHECK(a.times == b.times);
  CHECK(a.warnings == b.warnings);
  REQUIRE(a.positions.size() == b.positions.size());
  std::size_t different = 0;
  for (std::size_t i = 0; i < a.positions.size(); ++i) {
    const double x = a.positions[i], y = b.positions[i];
    different += (x == y || (std::isnan(x) && std::isnan(y))) ? 0 : 1;
  }
  CHECK(different == 0);
}

TakeError error_of(const std::string& text, Parallel* parallel) {
  Take take;
  TakeError error;
  CHECK_FALSE(romface::tools::parse_trc(text, "big.trc", take, error, parallel));
  return error;
}

}  // namespace

TEST_CASE("parallel TRC parse: the same take for any thread count, blank lines and all") {
  for (const bool blank : {false, true}) {
    for (const bool final_newline : {true, false}) {
      INFO("blank lines " << blank << ", final newline " << final_newline);
      const std::string text = make_text(12000, blank, final_newline);  // ~5 MB: many pieces
      Take serial;
      TakeError error;
      REQUIRE(romface::tools::parse_trc(text, "big.trc", serial, error));
      CHECK(serial.frame_count() == 12000);
      for (unsigned threads : {2u, 3u, 7u}) {
        INFO(threads << " threads");
        Parallel pool(threads);
        Take threaded;
        REQUIRE(romface::tools::parse_trc(text, "big.trc", threaded, error, &pool));
        require_same(serial, threaded);
      }
    }
  }
}

TEST_CASE("parallel TRC parse: streamed from a file, the same as whole in memory") {
  const std::string text = make_text(30000, true);  // ~12 MB: several 1 MiB chunks, cut again
  romface_test::TempDir dir("trc_parallel");
  const std::string path = dir.file("big.trc");
  std::ofstream(path, std::ios::binary) << text;
  Take whole, streamed;
  TakeError error;
  REQUIRE(romface::tools::parse_trc(text, path, whole, error));
  Parallel pool(3);
  REQUIRE(romface::tools::load_trc(path, streamed, error, &pool));
  require_same(whole, streamed);
}

TEST_CASE("parallel TRC parse: the first error in the file is reported, wherever it is") {
  const std::string good = make_text(12000, true);
  Parallel pool(4);
  // Break a row near the end (a later piece) and, separately, rows in two pieces.
  auto break_row = [](std::string text, std::size_t frame, const char* junk) {
    const std::string key = "\n" + std::to_string(frame) + "\t";
    const std::size_t at = text.find(key);
    REQUIRE(at != std::string::npos);
    const std::size_t field = text.find('\t', at + key.size()) + 1;  // first X
    text.replace(field, text.find('\t', field) - field, junk);
    return text;
  };
  const std::string late = break_row(good, 11000, "1.2.3");
  const std::string two = break_row(break_row(good, 11000, "abc"), 4000, "x9");
  for (const std::string* text : {&late, &two}) {
    const TakeError serial = error_of(*text, nullptr);
    const TakeError threaded = error_of(*text, &pool);
    CHECK(threaded.line == serial.line);
    CHECK(threaded.column == serial.column);
    CHECK(threaded.message == serial.message);
    CHECK(threaded.to_string() == serial.to_string());
  }
  CHECK(error_of(two, &pool).message.find("\"x9\"") != std::string::npos);  // the earlier one
  CHECK(error_of(late, &pool).message.find("\"1.2.3\" is not a number (marker M0, X)") != std::string::npos);
  // A truncated file: the last row is cut in the middle.
  const std::string truncated = good.substr(0, good.size() - 300);
  const TakeError cut = error_of(truncated, &pool);
  CHECK(cut.to_string() == error_of(truncated, nullptr).to_string());
  CHECK(cut.message.find("is it truncated?") != std::string::npos);
}

TEST_CASE("parallel TRC parse: randomly damaged files give the serial result, success or error") {
  // A differential check of the piece logic: byte edits, CRs, blank lines, NaNs, cut rows and
  // truncations anywhere in a ~1 MB take (several pieces on 3 threads).
  const std::string base = make_text(2500, false);
  REQUIRE(base.size() > 3 * 96 * 1024);
  Parallel pool(3);
  std::uint32_t state = 12345;
  auto next = [&state](std::uint32_t n) {
    state = state * 1664525u + 1013904223u;
    return (state >> 8) % n;
  };
  const char* inserts[] = {"\n", "\r\n", "\t", " ", "x", "NaN", "\n\t\t\n", "1e400", "-", "\r"};
  std::size_t failures = 0, successes = 0;
  for (int round = 0; round < 150; ++round) {
    std::string text = base;
    const std::uint32_t edits = 1 + next(4);
    for (std::uint32_t e = 0; e < edits; ++e) {
      const std::size_t at = 600 + next(static_cast<std::uint32_t>(text.size() - 600));
      switch (next(4)) {
        case 0: text.insert(at, inserts[next(10)]); break;
        case 1: text.erase(at, 1 + next(40)); break;
        case 2: text[at] = static_cast<char>(next(256)); break;
        default: if (next(4) == 0) text.resize(at); break;  // truncated
      }
    }
    Take serial, threaded;
    TakeError serial_error, threaded_error;
    const bool serial_ok = romface::tools::parse_trc(text, "damaged.trc", serial, serial_error);
    const bool threaded_ok = romface::tools::parse_trc(text, "damaged.trc", threaded, threaded_error, &pool);
    INFO("round " << round << ": " << serial_error.to_string());
    REQUIRE(serial_ok == threaded_ok);
    if (serial_ok) {
      ++successes;
      require_same(serial, threaded);
    } else {
      ++failures;
      CHECK(threaded_error.to_string() == serial_error.to_string());
    }
  }
  CHECK(failures > 20);   // the damage mostly breaks the file...
  CHECK(successes > 10);  // ...but not always (blank lines, spaces, NaNs are fine)
}
