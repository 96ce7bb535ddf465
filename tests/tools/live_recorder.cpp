// LiveRecorder: live frames into an evenly sampled take (gaps, order, occlusion, rate).
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "live_recorder.h"

using romface::tools::LengthUnit;
using romface::tools::LiveRecorder;
using romface::tools::Take;

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// Two markers; frame n holds (n, 10n, 100n) and (-n, -10n, -100n).
std::vector<float> frame_of(uint64_t n) {
  const float v = float(n);
  return {v, 10 * v, 100 * v, -v, -10 * v, -100 * v};
}

LiveRecorder started(double rate = 60.0) {
  LiveRecorder recorder;
  std::string error;
  REQUIRE(recorder.begin({"Chin", "Nose"}, "mm", rate, error));
  return recorder;
}

Take finished(LiveRecorder& recorder) {
  Take take;
  std::string error;
  INFO(error);
  REQUIRE(recorder.finish(take, error));
  return take;
}

}  // namespace

TEST_CASE("LiveRecorder: frames in order make a take numbered from 1, timed from the first") {
  LiveRecorder recorder = started(60.0);
  recorder.reserve(10);
  for (uint64_t n = 1000; n < 1005; ++n)
    CHECK(recorder.add(n, 50.0 + double(n - 1000) / 60.0, frame_of(n).data()) == LiveRecorder::kRecorded);
  CHECK(recorder.frame_count() == 5);
  CHECK(recorder.seconds() == Approx(4.0 / 60.0));
  const Take take = finished(recorder);
  CHECK_FALSE(recorder.recording());
  CHECK(take.marker_names == std::vector<std::string>{"Chin", "Nose"});
  CHECK(take.units == LengthUnit::millimetres);
  CHECK(take.units_text == "mm");
  CHECK(take.data_rate_hz == 60.0);
  CHECK(take.camera_rate_hz == 60.0);
  REQUIRE(take.frame_count() == 5);
  for (std::size_t f = 0; f < 5; ++f) {
    CHECK(take.frame_numbers[f] == long(f + 1));
    CHECK(take.times[f] == Approx(double(f) / 60.0).margin(1e-9));
    CHECK(take.position(f, 0)[1] == 10.0 * double(1000 + f));
    CHECK(take.position(f, 1)[2] == -100.0 * double(1000 + f));
  }
}

TEST_CASE("LiveRecorder: skipped frame numbers become NaN frames, counted as gaps and holes") {
  LiveRecorder recorder = started(100.0);
  for (uint64_t n : {1, 2, 5, 9}) recorder.add(n, double(n) / 100.0, frame_of(n).data());
  const auto c = recorder.counters();
  CHECK(c.recorded == 4);
  CHECK(c.gaps == 5);  // 3, 4 and 6, 7, 8
  CHECK(c.gap_events == 2);
  CHECK(c.occluded == 0);
  const Take take = finished(recorder);
  REQUIRE(take.frame_count() == 9);
  for (std::size_t f = 0; f < 9; ++f) {
    const uint64_t n = f + 1;
    INFO("frame " << n);
    CHECK(take.frame_numbers[f] == long(n));
    CHECK(take.times[f] == Approx(double(f) / 100.0).margin(1e-12));  // inserted ones interpolated
    const bool inserted = n == 3 || n == 4 || n == 6 || n == 7 || n == 8;
    CHECK(take.present(f, 0) == !inserted);
    CHECK(take.present(f, 1) == !inserted);
    if (!inserted) CHECK(take.position(f, 0)[0] == double(n));
  }
}

TEST_CASE("LiveRecorder: a frame number <= the last is dropped as out of order") {
  LiveRecorder recorder = started();
  CHECK(recorder.add(10, 0.0, frame_of(10).data()) == LiveRecorder::kRecorded);
  CHECK(recorder.add(11, 1 / 60.0, frame_of(11).data()) == LiveRecorder::kRecorded);
  CHECK(recorder.add(11, 1 / 60.0, frame_of(11).data()) == LiveRecorder::kOutOfOrder);  // duplicate
  CHECK(recorder.add(9, -1 / 60.0, frame_of(9).data()) == LiveRecorder::kOutOfOrder);
  CHECK(recorder.add(12, 2 / 60.0, frame_of(12).data()) == LiveRecorder::kRecorded);
  CHECK(recorder.counters().out_of_order == 2);
  CHECK(recorder.counters().gaps == 0);
  const Take take = finished(recorder);
  REQUIRE(take.frame_count() == 3);
  CHECK(take.position(2, 0)[0] == 12.0);
}

TEST_CASE("LiveRecorder: missing markers are counted as occluded, all three coordinates NaN") {
  LiveRecorder recorder = started();
  std::vector<float> xyz = frame_of(1);
  xyz[1] = kNaN;  // Chin's Y only
  recorder.add(1, 0.0, xyz.data());
  xyz = frame_of(2);
  xyz[3] = xyz[4] = xyz[5] = std::numeric_limits<float>::infinity();
  xyz[0] = kNaN;
  recorder.add(2, 1 / 60.0, xyz.data());
  recorder.add(4, 3 / 60.0, frame_of(4).data());  // the gap frame is not "occluded"
  CHECK(recorder.counters().occluded == 3);
  const Take take = finished(recorder);
  CHECK_FALSE(take.present(0, 0));
  CHECK(std::isnan(take.position(0, 0)[0]));  // the whole marker goes
  CHECK(take.present(0, 1));
  CHECK_FALSE(take.present(1, 0));
  CHECK_FALSE(take.present(1, 1));
  CHECK(std::isnan(take.position(1, 1)[0]));
  CHECK(take.present(3, 0));
}

TEST_CASE("LiveRecorder: without a nominal rate the rate is the median interval per frame") {
  LiveRecorder recorder = started(0.0);
  // 120 Hz with jitter, one late timestamp and a gap of 2 frames (their interval counts per frame).
  const double times[] = {0.0, 1 / 120.0, 2 / 120.0 + 0.003, 3 / 120.0, 6 / 120.0, 7 / 120.0, 8 / 120.0};
  const uint64_t numbers[] = {0, 1, 2, 3, 6, 7, 8};
  for (std::size_t k = 0; k < 7; ++k) recorder.add(numbers[k], 1000.0 + times[k], frame_of(numbers[k]).data());
  CHECK(recorder.estimated_rate_hz() == Approx(120.0));
  const Take take = finished(recorder);
  CHECK(take.data_rate_hz == Approx(120.0));
  CHECK(take.frame_count() == 9);
  CHECK(take.times[4] == Approx(4 / 120.0));  // inserted: between 3/120 and 6/120
}

TEST_CASE("LiveRecorder: the nominal rate wins over the timestamps") {
  LiveRecorder recorder = started(60.0);
  for (uint64_t n = 0; n < 4; ++n) recorder.add(n, double(n) / 50.0, frame_of(n).data());
  CHECK(recorder.estimated_rate_hz() == Approx(50.0));
  CHECK(finished(recorder).data_rate_hz == 60.0);
}

TEST_CASE("LiveRecorder: finish() refuses what cannot be a take") {
  std::string error;
  Take take;
  SECTION("nothing recorded") {
    LiveRecorder recorder = started();
    CHECK_FALSE(recorder.finish(take, error));
    CHECK(error == "no frames recorded");
  }
  SECTION("one frame and no rate") {
    LiveRecorder recorder = started(0.0);
    recorder.add(5, 1.0, frame_of(5).data());
    CHECK_FALSE(recorder.finish(take, error));
    CHECK(error == "1 frame recorded and the source gives no frame rate: the rate cannot be "
                   "estimated from fewer than 2 frames");
  }
  SECTION("one frame with a rate is a take") {
    LiveRecorder recorder = started(30.0);
    recorder.add(5, 1.0, frame_of(5).data());
    REQUIRE(recorder.finish(take, error));
    CHECK(take.frame_count() == 1);
    CHECK(take.data_rate_hz == 30.0);
  }
  SECTION("timestamps that do not advance") {
    LiveRecorder recorder = started(0.0);
    for (uint64_t n = 0; n < 3; ++n) recorder.add(n, 7.0, frame_of(n).data());
    CHECK_FALSE(recorder.finish(take, error));
    CHECK(error == "the frame rate cannot be estimated: the timestamps of the 3 frames recorded do "
                   "not advance");
  }
  SECTION("finish() twice") {
    LiveRecorder recorder = started();
    recorder.add(1, 0.0, frame_of(1).data());
    REQUIRE(recorder.finish(take, error));
    CHECK_FALSE(recorder.finish(take, error));
    CHECK(error == "no frames recorded");
  }
}

TEST_CASE("LiveRecorder: bad timestamps and absurd gaps drop the frame, nothing else changes") {
  LiveRecorder recorder = started();
  recorder.set_max_gap_frames(1000);
  recorder.add(1, 0.0, frame_of(1).data());
  CHECK(recorder.add(2, std::nan(""), frame_of(2).data()) == LiveRecorder::kBadTimestamp);
  CHECK(recorder.add(1u << 30, 1.0, frame_of(3).data()) == LiveRecorder::kGapTooLong);
  CHECK(recorder.add(1002, 1001 / 60.0, frame_of(1002).data()) == LiveRecorder::kRecorded);  // 1000 skipped: ok
  const auto c = recorder.counters();
  CHECK(c.bad_timestamps == 1);
  CHECK(c.gaps_too_long == 1);
  CHECK(c.gaps == 1000);
  CHECK(recorder.frame_count() == 1002);
}

TEST_CASE("LiveRecorder: a timestamp that goes back or is beyond 2^32 s drops the frame") {
  // Such a take would be refused by every reader (times must not decrease, TRC's within 2^32 s).
  LiveRecorder recorder = started();
  recorder.add(1, 10.0, frame_of(1).data());
  recorder.add(2, 10.0 + 1 / 60.0, frame_of(2).data());
  CHECK(recorder.add(3, 9.0, frame_of(3).data()) == LiveRecorder::kBadTimestamp);
  CHECK(recorder.add(4, 5e9, frame_of(4).data()) == LiveRecorder::kBadTimestamp);
  CHECK(recorder.add(5, -5e9, frame_of(5).data()) == LiveRecorder::kBadTimestamp);
  CHECK(recorder.add(2, 11.0, frame_of(2).data()) == LiveRecorder::kOutOfOrder);  // number first
  CHECK(recorder.add(6, 10.0 + 5 / 60.0, frame_of(6).data()) == LiveRecorder::kRecorded);
  CHECK(recorder.counters().bad_timestamps == 3);
  Take take;
  std::string error;
  REQUIRE(recorder.finish(take, error));
  REQUIRE(take.frame_count() == 6);  // 1, 2, three gap frames, 6
  for (std::size_t f = 1; f < take.frame_count(); ++f) CHECK(take.times[f] > take.times[f - 1]);
}

TEST_CASE("LiveRecorder: begin() refuses bad markers, units and rates") {
  LiveRecorder recorder;
  std::string error;
  CHECK_FALSE(recorder.begin({}, "mm", 60.0, error));
  CHECK(error == "no markers");
  CHECK_FALSE(recorder.begin({"Chin", ""}, "mm", 60.0, error));
  CHECK(error == "marker 1 has no name");
  CHECK_FALSE(recorder.begin({"Chin", "Chin"}, "mm", 60.0, error));
  CHECK(error == "marker \"Chin\" appears twice");
  CHECK_FALSE(recorder.begin({"Chin"}, "inches", 60.0, error));
  CHECK(error == "unknown units \"inches\" (mm, cm or m)");
  CHECK_FALSE(recorder.begin({"Chin"}, LengthUnit::metres, -1.0, error));
  CHECK_FALSE(recorder.recording());
  REQUIRE(recorder.begin({"Chin"}, "m", 0.0, error));
  CHECK(recorder.units() == LengthUnit::metres);
}

TEST_CASE("convert_units rescales positions and keeps NaN") {
  LiveRecorder recorder = started();
  std::vector<float> xyz = frame_of(2);
  xyz[3] = kNaN;
  recorder.add(1, 0.0, xyz.data());
  Take take = finished(recorder);
  romface::tools::convert_units(take, LengthUnit::centimetres);
  CHECK(take.units == LengthUnit::centimetres);
  CHECK(take.units_text == "cm");
  CHECK(take.position(0, 0)[2] == Approx(20.0));
  CHECK_FALSE(take.present(0, 1));
}
