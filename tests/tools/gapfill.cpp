// Cubic-spline gap fill against tests/data/reference/cubic_spline_gapfill.json (scipy
// CubicSpline, not-a-knot, through all valid samples). Metric: max absolute difference over the
// filled samples; gap positions must match exactly (filled vs left missing).
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "gapfill.h"

using romface::tools::Gap;
using romface::tools::GapFillStats;
using romface::tools::GapOutcome;

namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();

nlohmann::json load_reference() {
  std::ifstream in(std::string(ROMFACE_TEST_DATA_DIR) + "/reference/cubic_spline_gapfill.json");
  REQUIRE(in.good());
  return nlohmann::json::parse(in);
}

std::vector<double> to_series(const nlohmann::json& values) {
  std::vector<double> out;
  for (const auto& v : values) out.push_back(v.is_null() ? kNaN : v.get<double>());
  return out;
}

}  // namespace

TEST_CASE("reference cases: scipy CubicSpline not-a-knot, interior gaps <= max_gap filled") {
  const nlohmann::json reference = load_reference();
  REQUIRE(reference["cases"].size() == 3);
  for (const auto& c : reference["cases"]) {
    const std::string name = c["name"];
    INFO("case " << name);
    const std::vector<double> time = to_series(c["time"]);
    const std::vector<double> input = to_series(c["input"]);
    const std::vector<double> expected = to_series(c["output"]);
    const std::size_t max_gap = c["max_gap_frames"];
    std::vector<double> values = input;
    std::vector<Gap> gaps;
    const GapFillStats stats =
        romface::tools::fill_gaps_cubic(values.data(), values.size(), 1, time.data(), max_gap, &gaps);
    REQUIRE(gaps.size() == c["gaps"].size());
    double max_error = 0.0;
    std::size_t filled = 0;
    for (std::size_t i = 0; i < values.size(); ++i) {
      INFO("sample " << i);
      REQUIRE(std::isnan(values[i]) == std::isnan(expected[i]));
      if (!std::isnan(input[i])) CHECK(values[i] == input[i]);  // valid samples unchanged
      if (!std::isnan(values[i])) max_error = std::max(max_error, std::abs(values[i] - expected[i]));
      if (std::isnan(input[i]) && !std::isnan(values[i])) ++filled;
    }
    std::printf("gapfill %-22s max |error| = %.3g over %zu filled samples\n", name.c_str(), max_error, filled);
    CHECK(max_error <= 1e-6);
    CHECK(stats.samples_filled == filled);
    for (std::size_t g = 0; g < gaps.size(); ++g) {
      CHECK(gaps[g].start == c["gaps"][g]["start"].get<std::size_t>());
      CHECK(gaps[g].length == c["gaps"][g]["length"].get<std::size_t>());
    }
    CHECK(stats.gaps_filled + stats.gaps_left == gaps.size());
  }
}

TEST_CASE("gap outcomes and counts on the reference cases") {
  const nlohmann::json reference = load_reference();
  auto run = [&](std::size_t index) {
    const auto& c = reference["cases"][index];
    std::vector<double> values = to_series(c["input"]);
    const std::vector<double> time = to_series(c["time"]);
    std::vector<Gap> gaps;
    const GapFillStats stats = romface::tools::fill_gaps_cubic(
        values.data(), values.size(), 1, time.data(), c["max_gap_frames"].get<std::size_t>(), &gaps);
    return std::make_pair(stats, gaps);
  };
  {
    const auto [stats, gaps] = run(0);  // interior_gaps: 3, 10 filled; 11 too long; 1 filled
    CHECK(stats.gaps_filled == 3);
    CHECK(stats.gaps_left == 1);
    CHECK(stats.samples_filled == 14);
    CHECK(stats.samples_left == 11);
    CHECK(gaps[1].outcome == GapOutcome::filled);  // exactly max_gap long
    CHECK(gaps[2].outcome == GapOutcome::too_long);
  }
  {
    const auto [stats, gaps] = run(1);  // edge_gaps
    CHECK(gaps[0].outcome == GapOutcome::touches_edge);
    CHECK(gaps[1].outcome == GapOutcome::filled);
    CHECK(gaps[2].outcome == GapOutcome::touches_edge);
    CHECK(stats.gaps_filled == 1);
    CHECK(stats.gaps_left == 2);
  }
  {
    const auto [stats, gaps] = run(2);  // adjacent_short_gaps, max_gap 4
    CHECK(stats.gaps_filled == 2);
    CHECK(stats.gaps_left == 1);
    CHECK(gaps[2].outcome == GapOutcome::too_long);
  }
}

TEST_CASE("take-level fill uses frame numbers as the abscissa and matches the reference") {
  const nlohmann::json reference = load_reference();
  const auto& c = reference["cases"][0];
  const std::vector<double> input = to_series(c["input"]);
  const std::vector<double> expected = to_series(c["output"]);
  romface::tools::Take take;
  const std::size_t frames = input.size();
  take.marker_names = {"A", "B"};
  take.data_rate_hz = c["rate_hz"];
  take.frame_numbers.resize(frames);
  take.times.resize(frames);
  take.positions.assign(frames * 2 * 3, 1.0);
  for (std::size_t f = 0; f < frames; ++f) {
    take.frame_numbers[f] = static_cast<long>(f) + 1;
    take.times[f] = static_cast<double>(f) / take.data_rate_hz;
    take.position(f, 1)[2] = input[f];  // marker B, Z
  }
  take.position(5, 0)[0] = kNaN;  // a 1-sample gap in A.X
  std::vector<Gap> gaps;
  const GapFillStats stats = romface::tools::fill_gaps_cubic(take, 10, &gaps);
  CHECK(stats.gaps_filled == 4);
  CHECK(stats.gaps_left == 1);
  REQUIRE(gaps.size() == 5);
  CHECK(gaps[0].marker == 0);
  CHECK(gaps[0].axis == 0);
  CHECK(gaps[4].marker == 1);
  CHECK(gaps[4].axis == 2);
  CHECK(gaps[3].outcome == GapOutcome::too_long);
  CHECK(take.position(5, 0)[0] == Approx(1.0).margin(1e-12));
  for (std::size_t f = 0; f < frames; ++f) {
    const double v = take.position(f, 1)[2];
    REQUIRE(std::isnan(v) == std::isnan(expected[f]));
    if (!std::isnan(v)) CHECK(std::abs(v - expected[f]) <= 1e-6);
  }
}

TEST_CASE("small valid counts: 2 samples give the line, 3 the parabola, 0 or 1 fill nothing") {
  SECTION("line") {
    std::vector<double> v = {kNaN, 1.0, kNaN, kNaN, 4.0, kNaN};
    const GapFillStats s = romface::tools::fill_gaps_cubic(v.data(), v.size(), 1, nullptr, 5, nullptr);
    CHECK(s.gaps_filled == 1);
    CHECK(s.gaps_left == 2);
    CHECK(v[2] == Approx(2.0).margin(1e-12));
    CHECK(v[3] == Approx(3.0).margin(1e-12));
    CHECK(std::isnan(v[0]));
    CHECK(std::isnan(v[5]));
  }
  SECTION("parabola") {
    // y = t^2 at t = 0, 1, 3 -> the gap at t = 2 gets 4.
    std::vector<double> v = {0.0, 1.0, kNaN, 9.0};
    romface::tools::fill_gaps_cubic(v.data(), v.size(), 1, nullptr, 1, nullptr);
    CHECK(v[2] == Approx(4.0).margin(1e-12));
  }
  SECTION("cubic through 4+ samples is reproduced exactly (not-a-knot)") {
    // A single cubic satisfies the not-a-knot spline, so it is recovered in any gap.
    auto f = [](double t) { return 0.5 * t * t * t - 2.0 * t * t + t - 3.0; };
    std::vector<double> t = {0.0, 0.7, 1.1, 2.0, 2.5, 3.0, 4.2, 5.0};
    std::vector<double> v;
    for (double x : t) v.push_back(f(x));
    v[2] = v[4] = v[5] = kNaN;
    const GapFillStats s = romface::tools::fill_gaps_cubic(v.data(), v.size(), 1, t.data(), 2, nullptr);
    CHECK(s.gaps_filled == 2);
    CHECK(v[2] == Approx(f(1.1)).margin(1e-12));
    CHECK(v[4] == Approx(f(2.5)).margin(1e-12));
    CHECK(v[5] == Approx(f(3.0)).margin(1e-12));
  }
  SECTION("all missing, single sample, max_gap 0") {
    std::vector<double> all(5, kNaN);
    GapFillStats s = romface::tools::fill_gaps_cubic(all.data(), all.size(), 1, nullptr, 10, nullptr);
    CHECK(s.gaps_left == 1);
    CHECK(s.samples_left == 5);
    std::vector<double> one = {kNaN, 2.0, kNaN};
    s = romface::tools::fill_gaps_cubic(one.data(), one.size(), 1, nullptr, 10, nullptr);
    CHECK(s.gaps_filled == 0);
    CHECK(s.gaps_left == 2);
    std::vector<double> zero = {1.0, kNaN, 3.0};
    s = romface::tools::fill_gaps_cubic(zero.data(), zero.size(), 1, nullptr, 0, nullptr);
    CHECK(s.gaps_left == 1);
    CHECK(std::isnan(zero[1]));
  }
  SECTION("strided series") {
    std::vector<double> v = {0.0, 9.0, 1.0, 9.0, kNaN, 9.0, 3.0, 9.0};  // stride 2
    romface::tools::fill_gaps_cubic(v.data(), 4, 2, nullptr, 1, nullptr);
    CHECK(v[4] == Approx(2.0).margin(1e-12));
    CHECK(v[5] == 9.0);
  }
}

TEST_CASE("the windowed spline equals the whole series' spline on a long noisy take axis") {
  // 6,000 samples of a noisy signal on an abscissa with dropped frames, 60 gaps: isolated ones,
  // clusters closer than the window, a gap too long to fill between two short ones, gaps at both
  // ends. The default window (kGapFillWindow valid samples each side) against the spline through
  // every valid sample (scipy's), computed by the same function with an unbounded window.
  const std::size_t n = 6000;
  std::vector<double> time(n), input(n);
  double t = 0.0;
  std::uint32_t state = 12345u;
  auto noise = [&state] {
    state = state * 1664525u + 1013904223u;
    return static_cast<double>(state >> 8) / 16777216.0 - 0.5;
  };
  for (std::size_t i = 0; i < n; ++i) {
    t += (i % 97 == 0) ? 3.0 : 1.0;  // a dropped frame now and then: uneven spacing
    time[i] = t;
    input[i] = 40.0 * std::sin(t * 0.013) + 5.0 * std::sin(t * 0.21) + 0.4 * noise();
  }
  auto gap = [&input](std::size_t start, std::size_t length) {
    for (std::size_t i = start; i < start + length; ++i) input[i] = kNaN;
  };
  gap(0, 3);
  gap(n - 4, 4);
  for (std::size_t k = 0; k < 40; ++k) gap(100 + k * 140, 1 + k % 10);  // isolated
  for (std::size_t k = 0; k < 12; ++k) gap(2050 + k * 9, 1 + k % 4);    // a cluster
  gap(4000, 5);
  gap(4010, 30);  // too long for max_gap 10: walked over, not filled
  gap(4045, 7);
  std::vector<double> windowed = input, whole = input;
  romface::tools::GapFillScratch scratch;
  std::vector<Gap> gaps_windowed, gaps_whole;
  const GapFillStats a = romface::tools::fill_gaps_cubic(windowed.data(), n, 1, time.data(), 10,
                                                         &gaps_windowed, scratch);
  scratch.window = SIZE_MAX;
  const GapFillStats b =
      romface::tools::fill_gaps_cubic(whole.data(), n, 1, time.data(), 10, &gaps_whole, scratch);
  CHECK(a.gaps_filled == b.gaps_filled);
  CHECK(a.gaps_left == 3);  // both ends and the long gap
  CHECK(a.samples_filled == b.samples_filled);
  REQUIRE(gaps_windowed.size() == gaps_whole.size());
  double max_diff = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    REQUIRE(std::isnan(windowed[i]) == std::isnan(whole[i]));
    if (!std::isnan(whole[i])) max_diff = std::max(max_diff, std::abs(windowed[i] - whole[i]));
  }
  std::printf("gapfill window %zu vs whole series: max |difference| %.3g over %zu samples\n",
              romface::tools::kGapFillWindow, max_diff, a.samples_filled);
  CHECK(max_diff <= 1e-10);
  // The window is what decides: with 2 samples each side the fill is a different curve.
  std::vector<double> narrow = input;
  scratch.window = 2;
  romface::tools::fill_gaps_cubic(narrow.data(), n, 1, time.data(), 10, nullptr, scratch);
  double narrow_diff = 0.0;
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isnan(whole[i])) narrow_diff = std::max(narrow_diff, std::abs(narrow[i] - whole[i]));
  CHECK(narrow_diff > 1e-3);
}
