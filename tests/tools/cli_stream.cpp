// `romface stream`: the real executable replays a take to a receiver in the test, on loopback.
#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include "run_process.h"
#include "sample_data.h"
#include "stream_receiver.h"
#include "trc.h"

using romface::tools::StreamReceiver;
using romface::tools::Take;
using romface::tools::TakeError;
using romface_test::run_process;
using romface_test::kSampleJawTrc;

namespace {

const std::string kCli = ROMFACE_CLI;

struct Received {
  uint64_t frame_number;
  double timestamp;
  std::vector<float> markers;
};

// Reads datagrams one by one and records every accepted frame.
std::vector<Received> read_frames(StreamReceiver& receiver) {
  std::vector<Received> frames;
  for (;;) {
    const uint64_t before = receiver.counters().received;
    const std::size_t accepted = receiver.poll(1);
    if (receiver.counters().received == before) break;  // the queue is empty
    if (accepted == 1)
      frames.push_back({receiver.latest().frame_number, receiver.latest().timestamp, receiver.latest().markers});
  }
  return frames;
}

Take load(const std::string& path) {
  Take take;
  TakeError error;
  INFO(error.to_string());
  REQUIRE(romface::tools::load_trc(path, take, error));
  return take;
}

void check_row(const Take& take, std::size_t row, const std::vector<float>& markers) {
  REQUIRE(markers.size() == take.marker_count() * 3);
  for (std::size_t m = 0; m < take.marker_count(); ++m)
    for (std::size_t c = 0; c < 3; ++c) {
      const double want = take.position(row, m)[c];
      const float got = markers[3 * m + c];
      INFO("row " << row << " marker " << take.marker_names[m] << " axis " << c);
      if (std::isnan(want))
        CHECK(std::isnan(got));
      else
        CHECK(got == float(want));
    }
}

std::string write_temp(const std::string& name, const std::string& text) {
  const std::string path = std::string(ROMFACE_TEST_TMP_DIR) + "/" + name;
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

const std::string kTinyTake =
    "PathFileType\t4\t(X/Y/Z)\ttiny.trc\n"
    "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames\n"
    "60\t60\t2\t2\tmm\t60\t1\t2\n"
    "Frame#\tTime\tChin\t\t\tNose\t\t\n"
    "\t\tX1\tY1\tZ1\tX2\tY2\tZ2\n"
    "\n"
    "1\t0.000\t1.5\t2.5\t3.5\t\t\t\n"
    "2\t0.017\t1.6\t2.6\t3.6\t4.6\t5.6\t6.6\n";

}  // namespace

TEST_CASE("romface stream sends the real take: 30 frames, its 41 names, its values") {
  const Take take = load(kSampleJawTrc);
  REQUIRE(take.marker_count() == 41);
  StreamReceiver receiver;
  std::string error;
  REQUIRE(receiver.open("127.0.0.1:0", error));
  const std::string to = "127.0.0.1:" + std::to_string(receiver.port());
  const auto r = run_process(kCli + " stream '" + kSampleJawTrc + "' --to " + to + " --frames 30 --rate 600");
  INFO(r.out << r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(r.out.find("41 markers, 1590 frames at 60 Hz (mm)") != std::string::npos);
  CHECK(r.out.find("sending 30 frames from 0 to " + to + " at 600 Hz") != std::string::npos);
  CHECK(r.out.find("536-byte FRAME") != std::string::npos);
  CHECK(r.out.find("sent 1 NAMES + 30 FRAME packets") != std::string::npos);

  const std::vector<Received> frames = read_frames(receiver);
  const auto& c = receiver.counters();
  CHECK(c.received == 31);
  CHECK(c.names == 1);
  CHECK(c.accepted == 30);
  CHECK(c.dropped == 0);
  CHECK(c.duplicates + c.reordered + c.malformed + c.truncated + c.bad_crc + c.wrong_session == 0);
  CHECK(receiver.stream_marker_names() == take.marker_names);
  CHECK(receiver.stream_rate_hz() == 600.0);  // the rate the stream runs at
  CHECK(receiver.stream_units() == "mm");
  REQUIRE(frames.size() == 30);
  for (std::size_t k = 0; k < frames.size(); ++k) {
    CHECK(frames[k].frame_number == k);
    CHECK(frames[k].timestamp == Approx(double(k) / 600.0));
    check_row(take, k, frames[k].markers);
  }
}

TEST_CASE("romface stream --start and --loop: frame numbers count on, rows wrap") {
  StreamReceiver receiver;
  std::string error;
  REQUIRE(receiver.open("127.0.0.1:0", error));
  const std::string to = "127.0.0.1:" + std::to_string(receiver.port());
  SECTION("--start 100 --frames 5 sends rows 100..104 numbered 100..104") {
    const Take take = load(kSampleJawTrc);
    const auto r = run_process(kCli + " stream '" + kSampleJawTrc + "' --to " + to + " --start 100 --frames 5 --rate 1000");
    INFO(r.out << r.err);
    REQUIRE(r.exit_code == 0);
    const std::vector<Received> frames = read_frames(receiver);
    REQUIRE(frames.size() == 5);
    for (std::size_t k = 0; k < 5; ++k) {
      CHECK(frames[k].frame_number == 100 + k);
      check_row(take, 100 + k, frames[k].markers);
    }
  }
  SECTION("a 2-frame take looped 5 times round sends rows 0 1 0 1 0; missing samples stay NaN") {
    const std::string path = write_temp("tiny_stream.trc", kTinyTake);
    const Take take = load(path);
    const auto r = run_process(kCli + " stream '" + path + "' --to " + to + " --loop --frames 5 --rate 1000");
    INFO(r.out << r.err);
    REQUIRE(r.exit_code == 0);
    CHECK(r.out.find("sending 5 frames from 0 in a loop") != std::string::npos);
    const std::vector<Received> frames = read_frames(receiver);
    REQUIRE(frames.size() == 5);
    for (std::size_t k = 0; k < 5; ++k) {
      CHECK(frames[k].frame_number == k);
      check_row(take, k % 2, frames[k].markers);
    }
    CHECK(std::isnan(frames[0].markers[3]));
  }
}

TEST_CASE("romface stream: a bad --to is a usage error (exit 2) naming the flag") {
  for (const char* to : {"nowhere", "127.0.0.1", "127.0.0.1:0", "127.0.0.1:70000", "capture.example.com:9763",
                         "127.0.0.1:port"}) {
    const auto r = run_process(kCli + " stream '" + kSampleJawTrc + "' --to " + to);
    INFO(to << ": " << r.err);
    CHECK(r.exit_code == 2);
    CHECK(r.err.find("romface stream: --to: ") != std::string::npos);
  }
  const auto missing = run_process(kCli + " stream '" + kSampleJawTrc + "'");
  CHECK(missing.exit_code == 2);
  CHECK(missing.err.find("--to") != std::string::npos);
}

TEST_CASE("romface stream: bad flag values are usage errors (exit 2)") {
  const std::string to = " --to 127.0.0.1:9";
  for (const std::string& flags : {std::string(" --rate -5"), std::string(" --rate 0.0 --frames 0"),
                                   std::string(" --start 1590"), std::string(" --start -1"),
                                   std::string(" --names-every 0")}) {
    const auto r = run_process(kCli + " stream '" + kSampleJawTrc + "'" + to + flags);
    INFO(flags << ": " << r.err);
    CHECK(r.exit_code == 2);
  }
}

TEST_CASE("romface stream: a missing or bad take is a data error (exit 1) naming file:line:col") {
  SECTION("missing file") {
    const std::string path = std::string(ROMFACE_TEST_TMP_DIR) + "/no_such_take.trc";
    const auto r = run_process(kCli + " stream '" + path + "' --to 127.0.0.1:9");
    CHECK(r.exit_code == 1);
    CHECK(r.err == "romface stream: " + path + ": cannot open: No such file or directory\n");
  }
  SECTION("a non-numeric field") {
    std::string text = kTinyTake;
    text.replace(text.find("2.6"), 3, "2.x");
    const std::string path = write_temp("bad_stream.trc", text);
    const auto r = run_process(kCli + " stream '" + path + "' --to 127.0.0.1:9");
    INFO(r.err);
    CHECK(r.exit_code == 1);
    CHECK(r.err.find("romface stream: " + path + ":8:") != std::string::npos);
    CHECK(r.out.empty());  // nothing was sent
  }
}
