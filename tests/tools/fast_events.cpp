// Issue 10, "blinks that close": fast events through the default cleaning. The synthetic actor
// (synthetic_face.h, make_fast_event_face) blinks, closes its lips in speech, moves its jaw alone
// and holds extremes, with 0.15 mm white jitter over known truth. With the default cleaning
// (gap fill 10, low-pass 10 Hz order 4: the adaptive filter) the cleaned take must
//   (a) reach >= 90 % of the true closed displacement of every upper lid in every blink whose
//       true closure is >= 95 %,
//   (b) keep the lip markers within 1 mm of each other at every B/P/M closure (the middle half of
//       its hold),
//   (c) cut the jitter at rest (RMS frame-to-frame change of the error from truth) >= 5x (at
//       120 Hz; at 60 Hz as much as the Butterworth does).
// The table of figures is printed for the plain Butterworth and the adaptive filter.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "clean.h"
#include "event_filter.h"
#include "fast_events_actor.h"
#include "synthetic_face.h"

using romface::tools::CleanReport;
using romface::tools::CleanSettings;
using romface::tools::FilterType;
using romface::tools::Take;
using romface_test::FastEvent;
using romface_test::FastEventFace;
using romface_test::FastEventKind;
using romface_test::Vec3;
using romface_test::default_cleaning;
using romface_test::frame_at;
using romface_test::recorded_with_gaps;

namespace {

struct Figures {
  std::vector<double> blink_peak;  // per full blink, the lower of the two lids (fraction)
  double partial_blink_peak = 0.0; // the 60 % blink, fraction of its own closure
  std::vector<double> lip_gap;     // per closure, the widest gap of the three pairs (mm) over
                                   // the middle half of the hold
  double jitter = 0.0;             // rest segment, RMS frame-to-frame change of (take - truth)
  double rms = 0.0;                // whole take, RMS distance from truth
  double rms_events = 0.0;         // inside the blinks and closures only

  double worst_blink() const { return *std::min_element(blink_peak.begin(), blink_peak.end()); }
  double worst_gap() const { return *std::max_element(lip_gap.begin(), lip_gap.end()); }
};

Vec3 at(const Take& take, std::size_t f, std::size_t m) {
  const double* p = take.position(f, m);
  return {p[0], p[1], p[2]};
}

bool finite(const Vec3& v) { return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]); }

double jitter_of(const FastEventFace& actor, const Take& take) {
  const std::size_t first = frame_at(take, actor.rest_first_s), last = frame_at(take, actor.rest_last_s);
  double sum = 0.0;
  std::size_t n = 0;
  for (std::size_t f = first; f < last; ++f)
    for (std::size_t m = 0; m < take.marker_count(); ++m)
      for (int k = 0; k < 3; ++k) {
        const double e0 = take.position(f, m)[k] - actor.truth.position(f, m)[k];
        const double e1 = take.position(f + 1, m)[k] - actor.truth.position(f + 1, m)[k];
        if (!std::isfinite(e0) || !std::isfinite(e1)) continue;
        sum += (e1 - e0) * (e1 - e0);
        ++n;
      }
  return std::sqrt(sum / double(n));
}

Figures measure(const FastEventFace& actor, const Take& take) {
  Figures out;
  const romface_test::SyntheticFace& face = actor.face;
  const Vec3 closed = romface_test::lid_closed_offset();
  const double closed_length = std::sqrt(romface_test::dot(closed, closed));
  const Vec3 closed_unit = romface_test::scale(closed, 1.0 / closed_length);
  const std::size_t lids[] = {face.index("LEyelidUpper"), face.index("REyelidUpper")};
  const std::size_t lips[3][2] = {{face.index("LipUpper"), face.index("LipLower")},
                                  {face.index("LLipUpperBend"), face.index("LLipLowerBend")},
                                  {face.index("RLipUpperBend"), face.index("RLipLowerBend")}};
  std::vector<bool> in_event(take.frame_count(), false);
  for (const FastEvent& e : actor.events) {
    const std::size_t first = frame_at(take, e.start_s - 0.05), last = frame_at(take, e.end_s + 0.05);
    for (std::size_t f = first; f <= last; ++f) in_event[f] = true;
    if (e.kind == FastEventKind::blink) {
      double worst = 1e9;
      for (std::size_t m : lids) {
        double peak = -1e9;
        for (std::size_t f = first; f <= last; ++f) {
          const Vec3 p = actor.local(take, f, m);
          if (!finite(p)) continue;
          peak = std::max(peak, romface_test::dot(romface_test::sub(p, actor.rest_local(m)), closed_unit));
        }
        worst = std::min(worst, peak / (e.closure * closed_length));
      }
      if (e.closure >= 0.95)
        out.blink_peak.push_back(worst);
      else
        out.partial_blink_peak = worst;
    } else {
      // Closed means closed through the hold: the widest gap over its middle half.
      const double centre = 0.5 * (e.hold_start_s + e.hold_end_s);
      const double quarter = 0.25 * (e.hold_end_s - e.hold_start_s);
      double widest = 0.0;
      for (const auto& pair : lips)
        for (std::size_t f = frame_at(take, centre - quarter); f <= frame_at(take, centre + quarter); ++f) {
          const Vec3 a = at(take, f, pair[0]), b = at(take, f, pair[1]);
          if (finite(a) && finite(b)) widest = std::max(widest, romface_test::distance(a, b));
        }
      out.lip_gap.push_back(widest);
    }
  }
  double sum = 0.0, sum_events = 0.0;
  std::size_t n = 0, n_events = 0;
  for (std::size_t f = 0; f < take.frame_count(); ++f)
    for (std::size_t m = 0; m < take.marker_count(); ++m) {
      const Vec3 p = at(take, f, m);
      if (!finite(p)) continue;
      const double d = romface_test::distance(p, at(actor.truth, f, m));
      sum += d * d;
      ++n;
      if (in_event[f]) {
        sum_events += d * d;
        ++n_events;
      }
    }
  out.rms = std::sqrt(sum / double(n));
  out.rms_events = std::sqrt(sum_events / double(n_events));
  out.jitter = jitter_of(actor, take);
  return out;
}

Take cleaned(const FastEventFace& actor, const CleanSettings& settings) {
  Take take = recorded_with_gaps(actor);
  CleanReport report;
  std::string error;
  const bool ok = romface::tools::clean_take(take, settings, nullptr, report, error);
  INFO(error);
  REQUIRE(ok);
  return take;
}

void print_row(const char* name, const Figures& f, double raw_jitter) {
  std::printf("  %-12s  blink peak min %5.1f %% (", name, 100.0 * f.worst_blink());
  for (double b : f.blink_peak) std::printf(" %.0f", 100.0 * b);
  std::printf(" ), 60%% blink %5.1f %%  lip gap max %5.2f mm (", 100.0 * f.partial_blink_peak,
              f.worst_gap());
  for (double g : f.lip_gap) std::printf(" %.2f", g);
  std::printf(" )  rest jitter %.4f mm (%.1fx cut)  RMS vs truth %.3f mm, in events %.3f mm\n",
              f.jitter, raw_jitter / f.jitter, f.rms, f.rms_events);
}

}  // namespace

TEST_CASE("fast events: the default cleaning keeps blinks and lip closures, and cuts jitter") {
  for (const double rate : {120.0, 60.0}) {
    romface_test::FastEventOptions options;
    options.rate_hz = rate;
    const FastEventFace actor = romface_test::make_fast_event_face(options);
    CleanSettings butterworth = default_cleaning();
    butterworth.filter = FilterType::butterworth;
    const CleanSettings adaptive = default_cleaning();
    REQUIRE(adaptive.filter == FilterType::adaptive);  // the default

    const Figures raw = measure(actor, actor.face.take);
    const Figures old_filter = measure(actor, cleaned(actor, butterworth));
    const Figures new_filter = measure(actor, cleaned(actor, adaptive));
    std::printf("fast events at %g Hz, 0.15 mm jitter, cleaning: gap fill 10, 10 Hz order 4\n", rate);
    print_row("raw", raw, raw.jitter);
    print_row("butterworth", old_filter, raw.jitter);
    print_row("adaptive", new_filter, raw.jitter);

    INFO("rate " << rate << " Hz");
    // The truth itself meets every bar (the script is what the tests think it is).
    const Figures truth = measure(actor, actor.truth);
    CHECK(truth.worst_blink() == Approx(1.0).margin(1e-9));
    CHECK(truth.worst_gap() < 1e-9);
    // (a) - (c) with the default filter.
    for (std::size_t i = 0; i < new_filter.blink_peak.size(); ++i) {
      INFO("blink " << i);
      CHECK(new_filter.blink_peak[i] >= 0.90);
    }
    for (std::size_t i = 0; i < new_filter.lip_gap.size(); ++i) {
      INFO("lip closure " << i);
      CHECK(new_filter.lip_gap[i] <= 1.0);
    }
    // (c) at 120 Hz. At 60 Hz a 10 Hz cutoff is a third of Nyquist and no 10 Hz low-pass cuts
    // frame-to-frame jitter 5x (the Butterworth: 4.6x); there the adaptive filter must cut it as
    // much as the Butterworth does (it adds none at rest).
    if (rate >= 120.0) CHECK(raw.jitter / new_filter.jitter >= 5.0);
    CHECK(new_filter.jitter <= 1.02 * old_filter.jitter);
    // The plain Butterworth flattens the shortest blinks (its lip gaps are in the table: a
    // closure held 60 ms with 40 ms ramps still mostly closes at 10 Hz).
    CHECK(old_filter.worst_blink() < 0.90);
    // Nothing is worse than the raw take overall.
    CHECK(new_filter.rms < raw.rms);
  }
}

TEST_CASE("fast events: the adaptive filter is zero-phase (time-reversed in, time-reversed out)") {
  // One axis: jitter, a slow drift and a 100 ms blink-like pulse, at 120 Hz.
  const std::size_t count = 1200;
  std::vector<double> series(count);
  romface_test::NormalSequence noise{7};
  for (std::size_t i = 0; i < count; ++i) {
    const double t = double(i) / 120.0;
    series[i] = 3.0 * std::sin(2 * 3.14159265358979 * 0.4 * t) + 0.15 * noise.next() -
                6.8 * romface_test::plateau(t, 4.0, 0.04, 4.055, 0.045);
  }
  romface::tools::EventFilter filter;
  REQUIRE(romface::tools::design_event_filter(4, 10.0, 120.0, filter, nullptr));
  romface::tools::EventScratch scratch;
  std::vector<double> forward = series, backward(series.rbegin(), series.rend());
  std::size_t events_forward = 0, events_backward = 0;
  romface::tools::event_filter_with_gaps(filter, forward.data(), count, 1, scratch, &events_forward);
  romface::tools::event_filter_with_gaps(filter, backward.data(), count, 1, scratch, &events_backward);
  CHECK(events_forward > 0);
  CHECK(events_forward == events_backward);
  // filtfilt's two passes commute away from the ends (its padding and initial conditions differ
  // there): compare the interior.
  double worst = 0.0;
  for (std::size_t i = 100; i + 100 < count; ++i)
    worst = std::max(worst, std::fabs(forward[i] - backward[count - 1 - i]));
  CHECK(worst < 1e-6);
  // No lag: the pulse's extreme stays on its frame.
  const auto lowest = [&](const std::vector<double>& v) {
    return std::size_t(std::min_element(v.begin() + 400, v.begin() + 560) - v.begin());
  };
  std::vector<double> truth(count);
  for (std::size_t i = 0; i < count; ++i)
    truth[i] = 3.0 * std::sin(2 * 3.14159265358979 * 0.4 * double(i) / 120.0) -
               6.8 * romface_test::plateau(double(i) / 120.0, 4.0, 0.04, 4.055, 0.045);
  CHECK(std::abs(long(lowest(forward)) - long(lowest(truth))) <= 1);
}

TEST_CASE("fast events: a one-frame spike is not an event") {
  // A 5 mm one-frame spike on a still, jittery axis at 120 Hz: the Butterworth spreads it; the
  // wide band alone would keep more of it (2.7 mm), but its running median of 3 drops it.
  const std::size_t count = 600, at = 300;
  romface_test::NormalSequence noise{11};
  std::vector<double> series(count);
  for (std::size_t i = 0; i < count; ++i) series[i] = 0.15 * noise.next() + (i == at ? 5.0 : 0.0);
  std::vector<double> butterworth = series, adaptive = series;
  romface::tools::IirFilter low;
  REQUIRE(romface::tools::design_butterworth_lowpass(4, 10.0, 120.0, low, nullptr));
  romface::tools::filtfilt_with_gaps(low, butterworth.data(), count, 1);
  romface::tools::EventFilter filter;
  REQUIRE(romface::tools::design_event_filter(4, 10.0, 120.0, filter, nullptr));
  romface::tools::EventScratch scratch;
  romface::tools::event_filter_with_gaps(filter, adaptive.data(), count, 1, scratch);
  std::printf("5 mm one-frame spike at 120 Hz, peak left: Butterworth 10 Hz %.2f mm, adaptive %.2f mm\n",
              butterworth[at], adaptive[at]);
  CHECK(std::fabs(adaptive[at]) <= std::fabs(butterworth[at]));
}

TEST_CASE("fast events: the default low-pass runs from 40 Hz, where a 10 Hz filter helps") {
  // The rule of clean.h (kDefaultFilterMinRateHz): below 40 Hz a 10 Hz low-pass cuts little
  // jitter (the cutoff is over half Nyquist) and flattens the short blinks, which the median of 3
  // and the wide band (0.8 Nyquist) can no longer tell from noise; from 40 Hz it cuts the jitter
  // at least 2.4x. Between 40 and 60 Hz the shortest (80 ms) blink keeps 75-92 %; from 60 Hz
  // every blink keeps >= 90 %. (Where the default runs none, the blink differs from raw only
  // by the gap fill of recorded_with_gaps' 3-frame hole on the left lid's 150 ms blink.)
  std::printf("the default cleaning by rate (gap fill 10; 10 Hz order 4 adaptive at >= 40 Hz) vs "
              "10 Hz forced, worst full blink and rest jitter\n");
  for (const double rate : {22.0, 30.0, 35.0, 40.0, 50.0, 59.94, 60.0, 120.0}) {
    romface_test::FastEventOptions options;
    options.rate_hz = rate;
    const FastEventFace actor = romface_test::make_fast_event_face(options);
    CleanSettings by_default;
    by_default.max_gap = 10;
    by_default.default_filter = true;
    const CleanSettings at_rate = romface::tools::settings_for_rate(by_default, rate);
    const Figures raw = measure(actor, actor.face.take);
    const Figures chosen = measure(actor, cleaned(actor, by_default));
    const Figures forced = measure(actor, cleaned(actor, default_cleaning()));
    std::printf("  %6.2f Hz: default %s: blink %5.1f %%, jitter cut %4.1fx | 10 Hz: blink %5.1f %%, "
                "jitter cut %4.1fx | raw blink %5.1f %%\n",
                rate, at_rate.cutoff_hz > 0 ? "10 Hz" : "none ", 100 * chosen.worst_blink(),
                raw.jitter / chosen.jitter, 100 * forced.worst_blink(), raw.jitter / forced.jitter,
                100 * raw.worst_blink());
    INFO("rate " << rate << " Hz");
    if (rate < romface::tools::kDefaultFilterMinRateHz) {
      CHECK(at_rate.cutoff_hz == 0.0);
      CHECK(raw.jitter / forced.jitter < 2.2);
      CHECK(forced.worst_blink() < 0.70);
      CHECK(chosen.jitter == raw.jitter);
    } else {
      CHECK(at_rate.cutoff_hz == 10.0);
      CHECK(chosen.jitter == forced.jitter);
      CHECK(raw.jitter / chosen.jitter >= 2.4);
      CHECK(chosen.worst_blink() >= (rate >= 60.0 ? 0.90 : 0.74));
    }
  }
}
