// Issue 10 on real data: the four AnimFace ROM takes (samples/data/animface, 60 Hz, 41 markers).
// Where the eyes close (the upper-lid marker Leye_Up / Reye_Up at its extreme toward the lower-lid
// marker Leye_Down / Reye_Down) and where the mouth closes (Mouth_Up toward Mouth_Down), how far
// does each cleaned take get, with the plain Butterworth and with the adaptive filter (at the
// default low-pass, 10 Hz at these takes' 60 Hz, and at 8 Hz)?
//
// The measure is the distance between the two markers (it does not depend on head motion). In
// each take and for each pair: open = the median distance over the take (eyes are open most of
// the time; for the mouth, the 90th percentile: a ROM take rests with the mouth closed), closed =
// the smallest raw distance. Closing events are the runs of frames whose raw distance is within
// 25 % of the way from closed to open (runs closer than 3 frames merged); their depth is
// open - the smallest distance in the run. Reached = depth in the cleaned take / raw depth.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "clean.h"
#include "sample_data.h"
#include "trc.h"

using romface::tools::CleanReport;
using romface::tools::CleanSettings;
using romface::tools::FilterType;
using romface::tools::Take;
using romface_test::kSampleTakes;

namespace {


Take load(const std::string& name) {
  Take take;
  romface::tools::TakeError error;
  const bool ok = romface::tools::load_trc(kSampleTakes + name + ".trc", take, error);
  INFO(error.message);
  REQUIRE(ok);
  return take;
}

// Gap fill 10 and the low-pass: `cutoff_hz` order 4, or with cutoff_hz 0 the default one (what
// `romface profile` and `clean` run without --cutoff: 10 Hz order 4 at these takes' 60 Hz).
Take cleaned(const Take& raw, FilterType filter, double cutoff_hz) {
  Take take = raw;
  CleanSettings s;
  s.max_gap = 10;
  s.cutoff_hz = cutoff_hz;
  s.default_filter = cutoff_hz == 0.0;
  s.order = 4;
  s.filter = filter;
  CleanReport report;
  std::string error;
  const bool ok = romface::tools::clean_signal(take, s, report, error);
  INFO(error);
  REQUIRE(ok);
  return take;
}

std::vector<double> distances(const Take& take, std::size_t a, std::size_t b) {
  std::vector<double> out(take.frame_count());
  for (std::size_t f = 0; f < take.frame_count(); ++f) {
    const double* p = take.position(f, a);
    const double* q = take.position(f, b);
    out[f] = std::sqrt((p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) +
                       (p[2] - q[2]) * (p[2] - q[2]));
  }
  return out;
}

double quantile(std::vector<double> values, double q) {
  values.erase(std::remove_if(values.begin(), values.end(), [](double v) { return std::isnan(v); }),
               values.end());
  std::sort(values.begin(), values.end());
  return values[std::size_t(q * double(values.size() - 1))];
}

struct Event {
  std::size_t first, last;  // frames
  double raw_depth, butterworth_depth, adaptive_depth;
};

struct PairResult {
  double open = 0, closed = 0;
  std::vector<Event> events;
};

double min_in(const std::vector<double>& d, std::size_t first, std::size_t last) {
  double low = 1e300;
  for (std::size_t f = first; f <= last; ++f)
    if (!std::isnan(d[f])) low = std::min(low, d[f]);
  return low;
}

PairResult closing_events(const Take& raw, const Take& butterworth, const Take& adaptive,
                          const std::string& upper, const std::string& lower, double open_quantile) {
  const std::size_t a = *raw.find_marker(upper), b = *raw.find_marker(lower);
  const std::vector<double> d_raw = distances(raw, a, b);
  const std::vector<double> d_butterworth = distances(butterworth, a, b);
  const std::vector<double> d_adaptive = distances(adaptive, a, b);
  PairResult out;
  out.open = quantile(d_raw, open_quantile);
  out.closed = quantile(d_raw, 0.0);
  const double threshold = out.closed + 0.25 * (out.open - out.closed);
  const std::size_t frames = raw.frame_count();
  for (std::size_t f = 0; f < frames;) {
    if (!(d_raw[f] <= threshold)) {
      ++f;
      continue;
    }
    std::size_t last = f;
    for (std::size_t g = f; g < frames && g <= last + 3; ++g)
      if (d_raw[g] <= threshold) last = g;
    // The window around the run: a filter may move the extreme by a frame or two.
    const std::size_t lo = f >= 3 ? f - 3 : 0, hi = std::min(frames - 1, last + 3);
    out.events.push_back({f, last, out.open - min_in(d_raw, f, last),
                          out.open - min_in(d_butterworth, lo, hi),
                          out.open - min_in(d_adaptive, lo, hi)});
    f = last + 1;
  }
  return out;
}

}  // namespace

TEST_CASE("AnimFace: lids reach their raw closure with the adaptive filter", "[real]") {
  const char* takes[] = {"AnimFace_JawMoCap", "AnimFace_EyebrowsMoCap", "AnimFace_CheeksMoCap",
                         "AnimFace_NoseMoCap"};
  struct Pair {
    const char* name;
    const char* upper;
    const char* lower;
    double open_quantile;
  };
  const Pair pairs[] = {{"left eye", "Leye_Up", "Leye_Down", 0.5},
                        {"right eye", "Reye_Up", "Reye_Down", 0.5},
                        {"mouth", "Mouth_Up", "Mouth_Down", 0.9}};
  for (const double cutoff : {0.0, 8.0}) {
    std::printf("AnimFace closing events, cleaning gap fill 10, %s order 4: depth reached "
                "(cleaned / raw), Butterworth vs adaptive\n",
                cutoff == 0.0 ? "the default low-pass (10 Hz)" : "8 Hz");
    double sum_butterworth = 0, sum_adaptive = 0;
    std::size_t lid_events = 0;
    for (const char* name : takes) {
      const Take raw = load(name);
      const Take butterworth = cleaned(raw, FilterType::butterworth, cutoff);
      const Take adaptive = cleaned(raw, FilterType::adaptive, cutoff);
      for (const Pair& pair : pairs) {
        const PairResult r = closing_events(raw, butterworth, adaptive, pair.upper, pair.lower,
                                            pair.open_quantile);
        std::printf("  %-24s %-9s open %.2f mm, closed %.2f mm, %zu events:", name, pair.name,
                    r.open, r.closed, r.events.size());
        for (const Event& e : r.events) {
          std::printf(" [%zu-%zu %.1f mm: %.0f%% / %.0f%%]", e.first, e.last, e.raw_depth,
                      100 * e.butterworth_depth / e.raw_depth, 100 * e.adaptive_depth / e.raw_depth);
          if (pair.open_quantile == 0.5) {
            // These takes close their lids slowly (ROM, not blinks): both filters reach the raw
            // depth; the adaptive one must never fall short of it.
            CHECK(e.adaptive_depth >= 0.97 * e.raw_depth);
            sum_butterworth += e.butterworth_depth / e.raw_depth;
            sum_adaptive += e.adaptive_depth / e.raw_depth;
            ++lid_events;
          }
        }
        std::printf("\n");
      }
    }
    REQUIRE(lid_events > 0);
    std::printf("  lids, mean depth reached: Butterworth %.1f %%, adaptive %.1f %% (%zu events)\n",
                100 * sum_butterworth / double(lid_events), 100 * sum_adaptive / double(lid_events),
                lid_events);
    // Slow closures: the two agree to within a percent on average.
    CHECK(sum_adaptive >= sum_butterworth - 0.01 * double(lid_events));
  }
}

TEST_CASE("AnimFace: the default low-pass at rest", "[real]") {
  // The jaw take's neutral half second (frames 0-29, the bundled profile's rest), over every marker
  // axis: the RMS frame-to-frame change (first difference) and the RMS second difference (what
  // white jitter dominates), raw against cleaned. These takes look smoothed upstream: nothing is
  // left above 10 Hz (both 1.00x), and the default low-pass must add nothing (within 1 %).
  const Take raw = load("AnimFace_JawMoCap");
  CleanSettings by_default;
  by_default.default_filter = true;
  REQUIRE(romface::tools::settings_for_rate(by_default, raw.data_rate_hz).cutoff_hz == 10.0);
  const auto rms_difference = [](const Take& take, int order) {
    double sum = 0.0;
    std::size_t n = 0;
    for (std::size_t f = 0; f + 2 < 30; ++f)
      for (std::size_t m = 0; m < take.marker_count(); ++m)
        for (int k = 0; k < 3; ++k) {
          const double a = take.position(f, m)[k], b = take.position(f + 1, m)[k],
                       c = take.position(f + 2, m)[k];
          const double d = order == 1 ? b - a : c - 2 * b + a;
          if (std::isfinite(d)) {
            sum += d * d;
            ++n;
          }
        }
    return std::sqrt(sum / double(n));
  };
  const Take after = cleaned(raw, FilterType::adaptive, 0.0);
  for (const int order : {1, 2}) {
    const double b = rms_difference(raw, order), a = rms_difference(after, order);
    std::printf("AnimFace jaw take, rest frames 0-29, RMS %s difference: raw %.4f mm, default "
                "low-pass %.4f mm (%.2fx cut)\n",
                order == 1 ? "first" : "second", b, a, b / a);
    CHECK(a <= 1.01 * b);
  }
}
