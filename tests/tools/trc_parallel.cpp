// TRC parsing on a thread pool: a big stretch of rows is cut at newlines into one piece per
// thread. The take, its warnings and the first error in the file must be exactly what parsing
// on one thread gives, wherever the cuts fall (blank lines inside pieces, errors in several
// pieces, an unterminated last row, files streamed from disk), and the row checks (repeated and
// decreasing times, Frame# breaks) must see across the cuts.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <functional>
#include <iterator>
#include <string>
#include <vector>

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
  CHECK(a.frame_lines == b.frame_lines);  // the same marks wherever the pieces were cut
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

namespace {

// Offset of the start of line `line` (1-based) in text.
std::size_t line_offset(const std::string& text, std::size_t line) {
  std::size_t at = 0;
  for (std::size_t l = 1; l < line; ++l) at = text.find('\n', at) + 1;
  return at;
}

// make_text's row r (line 7 + r) with its Frame# and Time fields replaced.
std::string with_row(std::string text, std::size_t r, const std::string& frame, const std::string& time) {
  const std::size_t at = line_offset(text, 7 + r);
  const std::size_t second_tab = text.find('\t', text.find('\t', at) + 1);
  text.replace(at, second_tab - at, frame + "\t" + time);
  return text;
}

// The rows that start a piece when make_text(frames) is parsed on `threads` threads: parse_window
// cuts the rows (from line 6, the blank line after the header) at bytes * k / threads, then at
// the next newline. The tests put their odd rows at and around these.
std::vector<std::size_t> piece_start_rows(const std::string& text, unsigned threads) {
  const std::size_t begin = line_offset(text, 6);
  const std::size_t bytes = text.size() - begin;
  std::vector<std::size_t> rows;
  for (unsigned k = 1; k < threads; ++k) {
    const std::size_t cut = text.find('\n', begin + bytes * k / threads) + 1;
    const std::size_t line = 1 + static_cast<std::size_t>(std::count(text.begin(), text.begin() + cut, '\n'));
    rows.push_back(line - 7);
  }
  return rows;
}

std::string time_text(std::size_t row) { return std::to_string(double(row) / 100.0); }

// make_text's rows (lines from 7, no blank lines) in one pass: edit(r, frame, time) may change
// the Frame# and Time fields of row r.
std::string rewrite_rows(const std::string& text,
                         const std::function<void(std::size_t, std::string&, std::string&)>& edit) {
  std::size_t at = line_offset(text, 7);
  std::string out = text.substr(0, at);
  for (std::size_t r = 0; at < text.size(); ++r) {
    const std::size_t tab = text.find('\t', at);
    const std::size_t tab2 = text.find('\t', tab + 1);
    std::size_t end = text.find('\n', at);
    end = (end == std::string::npos) ? text.size() : end + 1;
    std::string frame = text.substr(at, tab - at), time = text.substr(tab + 1, tab2 - tab - 1);
    edit(r, frame, time);
    out += frame + "\t" + time;
    out.append(text, tab2, end - tab2);
    at = end;
  }
  return out;
}

}  // namespace

TEST_CASE("parallel TRC parse: Frame# breaks, repeated and decreasing times at piece boundaries") {
  const std::string base = make_text(1500, false);  // ~900 KB: 2 and 3 pieces of >= 96 KiB
  Parallel two(2), three(3);
  std::size_t checked = 0;
  for (Parallel* pool : {&two, &three}) {
    for (const std::size_t boundary : piece_start_rows(base, pool->threads())) {
      for (std::size_t r = boundary - 2; r <= boundary + 2; ++r) {
        INFO(pool->threads() << " threads, odd row " << r << " (a piece starts at row " << boundary << ")");
        const std::string variants[] = {
            with_row(base, r, std::to_string(r + 1), time_text(r - 1)),       // repeats the time
            with_row(base, r, std::to_string(r + 50), time_text(r)),          // Frame# jumps
            with_row(with_row(base, r, std::to_string(r + 1), time_text(r - 1)), r + 1, std::to_string(r + 2),
                     time_text(r - 1)),                                         // two repeats
            with_row(base, r, std::to_string(r + 1), time_text(r - 2)),       // goes back: refused
        };
        for (const std::string& text : variants) {
          Take serial, threaded;
          TakeError serial_error, threaded_error;
          const bool ok = romface::tools::parse_trc(text, "big.trc", serial, serial_error);
          REQUIRE(romface::tools::parse_trc(text, "big.trc", threaded, threaded_error, pool) == ok);
          if (ok) {
            require_same(serial, threaded);
            CHECK(serial.warnings.size() == 1);
          } else {
            CHECK(threaded_error.to_string() == serial_error.to_string());
            CHECK(serial_error.line == 7 + r);
            CHECK_THAT(serial_error.message, Catch::Contains("times must not decrease"));
          }
          ++checked;
        }
      }
    }
  }
  CHECK(checked == (1 + 2) * 5 * 4);
  // The counts: every row repeating its time and breaking the sequence (so every piece's first
  // row does too), on 1, 2, 3 threads.
  const std::string flat = rewrite_rows(base, [](std::size_t, std::string& frame, std::string& time) {
    frame = "7";
    time = "0.5";
  });
  Take serial;
  TakeError error;
  REQUIRE(romface::tools::parse_trc(flat, "big.trc", serial, error));
  REQUIRE(serial.warnings.size() == 2);
  CHECK(serial.warnings[0] ==
        "big.trc:8: 1499 rows break the Frame# sequence, the first here (Frame# 7 after 7); frame numbers "
        "are kept as written");
  CHECK(serial.warnings[1] ==
        "big.trc:8: 1499 rows repeat the previous row's time, the first here (time 0.5); kept as written");
  for (Parallel* pool : {&two, &three}) {
    Take threaded;
    REQUIRE(romface::tools::parse_trc(flat, "big.trc", threaded, error, pool));
    require_same(serial, threaded);
  }
}

TEST_CASE("parallel TRC parse: row checks across streamed windows equal the whole-text ones") {
  // ~12 MB: the 1 MiB windows of load_trc fall at rows the text does not know; a repeated time
  // every 1000 rows and a Frame# break every 1500 land in many of them, and a file where every
  // row repeats its time and frame number checks each window's first row.
  const std::string base = make_text(20000, false);
  romface_test::TempDir dir("trc_parallel_checks");
  Parallel pool(3);
  for (const bool everywhere : {false, true}) {
    INFO((everywhere ? "every row odd" : "some rows odd"));
    const std::string odd = rewrite_rows(base, [everywhere](std::size_t r, std::string& frame, std::string& time) {
      if (r == 0) return;
      if (everywhere) {
        frame = "1";
        time = time_text(0);
      } else if (r % 1000 == 0) {
        time = time_text(r - 1);  // 19 rows: 1000, 2000, ... 19000
      } else if (r % 1500 == 0) {
        frame = std::to_string(r + 3);  // 7 rows (1500, 4500, ... 19500), each 2 breaks
      }
    });
    const std::string path = dir.file(everywhere ? "flat.trc" : "odd.trc");
    std::ofstream(path, std::ios::binary) << odd;
    Take whole, streamed, streamed_threads;
    TakeError error;
    REQUIRE(romface::tools::parse_trc(odd, path, whole, error));
    REQUIRE(romface::tools::load_trc(path, streamed, error));
    REQUIRE(romface::tools::load_trc(path, streamed_threads, error, &pool));
    require_same(whole, streamed);
    require_same(whole, streamed_threads);
    REQUIRE(whole.warnings.size() == 2);
    CHECK_THAT(whole.warnings[0], Catch::Contains(everywhere ? "19999 rows break the Frame# sequence"
                                                             : "14 rows break the Frame# sequence"));
    CHECK_THAT(whole.warnings[1], Catch::Contains(everywhere ? "19999 rows repeat the previous row's time"
                                                             : "19 rows repeat the previous row's time"));
  }
}

TEST_CASE("parallel TRC parse: small files cut into tiny pieces (min_piece_bytes) give the serial result") {
  const std::string data = ROMFACE_TEST_DATA_DIR;
  const std::string files[] = {data + "/real-trc/opynsim_duplicate_time_row.trc",
                               data + "/real-trc/osimcore_std_walking5_markers.trc",
                               data + "/real-trc/pyomeca_markers.trc",
                               data + "/trc-variants/exampleFormat.trc",
                               data + "/trc-variants/dataWithNaNsOfDifferentCases.trc",
                               data + "/trc-variants/gait10dof18musc_walk_CRLF_line_ending.trc"};
  Parallel two(2), seven(7);
  std::uint32_t state = 99;
  auto next = [&state](std::uint32_t n) {
    state = state * 1664525u + 1013904223u;
    return (state >> 8) % n;
  };
  std::size_t ok_count = 0, error_count = 0;
  for (const std::string& file : files) {
    std::ifstream in(file, std::ios::binary);
    const std::string full((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    REQUIRE(!full.empty());
    for (int round = 0; round < 40; ++round) {
      // Whole, then damaged: cut anywhere, a line repeated (a repeated time and a Frame# break,
      // or a header line twice), a blank line, a row split in two, a time that goes back.
      std::string text = full;
      if (round > 0) {
        const std::size_t at = next(static_cast<std::uint32_t>(full.size()));
        const std::size_t line = full.rfind('\n', at) == std::string::npos ? 0 : full.rfind('\n', at) + 1;
        const std::size_t line_end = std::min(full.find('\n', at), full.size() - 1) + 1;
        switch (round % 5) {
          case 0: text.resize(at); break;
          case 1: text.insert(line, full.substr(line, line_end - line)); break;
          case 2: text.insert(line, "\n"); break;
          case 3: text[at] = '\n'; break;
          default: text.insert(line, "1\t0\n"); break;
        }
      }
      for (const std::size_t piece : {std::size_t{1}, std::size_t{7}, std::size_t{1000}}) {
        romface::tools::TrcReadOptions options;
        options.min_piece_bytes = piece;
        Take serial;
        TakeError serial_error;
        const bool ok = romface::tools::parse_trc(text, "small.trc", serial, serial_error, nullptr, options);
        (ok ? ok_count : error_count) += 1;
        for (Parallel* pool : {&two, &seven}) {
          INFO(file << " round " << round << ", pieces of " << piece << " bytes, " << pool->threads() << " threads");
          Take threaded;
          TakeError threaded_error;
          REQUIRE(romface::tools::parse_trc(text, "small.trc", threaded, threaded_error, pool, options) == ok);
          if (ok) require_same(serial, threaded);
          else CHECK(threaded_error.to_string() == serial_error.to_string());
        }
      }
    }
  }
  CHECK(ok_count > 50);
  CHECK(error_count > 50);
}

TEST_CASE("parallel TRC parse: the row limit gives the serial error, streamed and on threads") {
  // ~12 MB, blank lines every 997 rows: the limit falls in a later window and piece.
  const std::string text = make_text(30000, true);
  romface_test::TempDir dir("trc_parallel_limit");
  const std::string path = dir.file("limit.trc");
  std::ofstream(path, std::ios::binary) << text;
  romface::tools::TrcReadOptions options;
  options.max_rows = 25000;
  options.min_piece_bytes = 1;
  Parallel pool(3);
  Take take;
  TakeError serial, threaded, streamed;
  REQUIRE_FALSE(romface::tools::parse_trc(text, path, take, serial, nullptr, options));
  REQUIRE_FALSE(romface::tools::parse_trc(text, path, take, threaded, &pool, options));
  REQUIRE_FALSE(romface::tools::load_trc(path, take, streamed, &pool, options));
  // Row 25001 (index 25000): 6 header lines, the rows, one blank line after each row f with
  // f % 997 == 500 before it.
  const std::size_t blanks = (25000 - 1 - 500) / 997 + 1;
  CHECK(serial.to_string() == path + ":" + std::to_string(7 + 25000 + blanks) +
                                  ":1: more than 25000 rows, the reader's limit for 20 named markers (at "
                                  "most 25000 rows and 100000000 marker-frames); this is the first row past it");
  CHECK(threaded.to_string() == serial.to_string());
  CHECK(streamed.to_string() == serial.to_string());
  // At the limit: the same take every way, frame lines included.
  options.max_rows = 30000;
  Take whole, cut, read;
  TakeError error;
  REQUIRE(romface::tools::parse_trc(text, path, whole, error, nullptr, options));
  REQUIRE(romface::tools::parse_trc(text, path, cut, error, &pool, options));
  REQUIRE(romface::tools::load_trc(path, read, error, &pool, options));
  require_same(whole, cut);
  require_same(whole, read);
  CHECK(whole.line_of_frame(25000) == 7 + 25000 + blanks);
}
