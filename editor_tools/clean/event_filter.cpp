// The event-preserving low-pass (event_filter.h): two Butterworth filtfilts and a symmetric blend.
// Fast events are rare, so the blend does its widening and smoothing only in the spans of frames
// around them; elsewhere the output is the smooth signal untouched.
#include "event_filter.h"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace romface::tools {

bool design_event_filter(int order, double cutoff_hz, double rate_hz, EventFilter& filter,
                         std::string* error) {
  if (!design_butterworth_lowpass(order, cutoff_hz, rate_hz, filter.smooth, error)) return false;
  const double nyquist = rate_hz / 2.0;
  filter.cutoff_hz = cutoff_hz;
  filter.fast_cutoff_hz =
      std::max(cutoff_hz, std::min(kEventBandRatio * cutoff_hz, kEventBandMaxOfNyquist * nyquist));
  // Order 2 at most: the wide band only has to pass the event, and half the taps halve its cost.
  if (!design_butterworth_lowpass(std::min(order, 2), filter.fast_cutoff_hz, rate_hz, filter.fast,
                                  error))
    return false;
  // Samples per half period of the cutoff, within [1, 10^9] before it becomes an integer (a
  // file's rate may be anything finite).
  const double reach = std::clamp(std::round(rate_hz / (2.0 * cutoff_hz)), 1.0, 1e9);
  filter.reach = std::size_t(reach);
  return true;
}

namespace {

// median3 of up to N lanes (values[j], lane j at values[i * stride + j]), a row at a time so
// that the lanes of a row go together (the vector units take them at once).
#if defined(__GNUC__) || defined(__clang__)
#define ROMFACE_MEDIAN_INLINE inline __attribute__((always_inline))
#else
#define ROMFACE_MEDIAN_INLINE inline
#endif

template <std::size_t N>
ROMFACE_MEDIAN_INLINE void median3_lanes(double* values, std::size_t count, std::size_t n,
                                         std::size_t stride) {
  double previous[N];
  for (std::size_t j = 0; j < n; ++j) previous[j] = values[j];
  for (std::size_t i = 1; i + 1 < count; ++i) {
    double* row = values + i * stride;
    const double* next = row + stride;
    for (std::size_t j = 0; j < n; ++j) {
      const double current = row[j];
      row[j] = std::max(std::min(previous[j], current),
                        std::min(std::max(previous[j], current), next[j]));
      previous[j] = current;
    }
  }
}

constexpr std::size_t L = kFilterLanes;

void median3_block(double* values, std::size_t count, std::size_t stride) {
  median3_lanes<L>(values, count, L, stride);
}

// The same for AVX2 where the CPU has it (min and max are exact: the same values).
#if (defined(__GNUC__) || defined(__clang__)) && defined(__x86_64__)
__attribute__((target("avx2"))) void median3_block_avx2(double* values, std::size_t count,
                                                        std::size_t stride) {
  median3_lanes<L>(values, count, L, stride);
}
#endif

}  // namespace

void median3(double* values, std::size_t count, std::size_t lanes, std::size_t stride) {
  if (count < 3) return;
#if (defined(__GNUC__) || defined(__clang__)) && defined(__x86_64__)
  static const bool avx2 = __builtin_cpu_supports("avx2");
#else
  constexpr bool avx2 = false;
#endif
  for (std::size_t j = 0; j < lanes; j += L) {
    if (lanes - j < L) median3_lanes<L>(values + j, count, lanes - j, stride);
#if (defined(__GNUC__) || defined(__clang__)) && defined(__x86_64__)
    else if (avx2) median3_block_avx2(values + j, count, stride);
#endif
    else median3_block(values + j, count, stride);
  }
}

namespace {

// The two filtered signals a blend reads and writes: row i, lane j at [i * stride + j].
struct Signals {
  double* smooth;
  const double* fast;
  std::size_t count;
  std::size_t lanes;
  std::size_t stride;
};

// The raw weight of row i, lane j: 0 up to the ramp's low end, 1 past its high end.
inline double raw_weight(const Signals& s, const EventScratch& scratch, std::size_t i,
                         std::size_t j) {
  const double d = std::fabs(s.fast[i * s.stride + j] - s.smooth[i * s.stride + j]);
  return std::clamp((d - scratch.ramp_low[j]) * scratch.ramp_inverse_width[j], 0.0, 1.0);
}

// Per lane: the noise scale of d = fast - smooth (1.4826 * median |d| over evenly spaced
// samples: fast events are a small share of a take) and the weight ramp 4..8 scales. The floor
// keeps a noise-free series finite (rounding only).
// The samples pair up from both ends (i and count - 1 - i): a time-reversed series samples the
// same values, so its scale is the same (the filter stays symmetric in time).
void measure_noise(const Signals& s, EventScratch& scratch) {
  const std::size_t count = s.count, stride = s.stride;
  const std::size_t step = std::max<std::size_t>(1, count / kNoiseSamples);
  scratch.ramp_low.resize(s.lanes);
  scratch.ramp_inverse_width.resize(s.lanes);
  for (std::size_t j = 0; j < s.lanes; ++j) {
    scratch.sample.clear();
    double largest = 0.0;
    auto take = [&](std::size_t i) {
      scratch.sample.push_back(std::fabs(s.fast[i * stride + j] - s.smooth[i * stride + j]));
      largest = std::max(largest, std::fabs(s.smooth[i * stride + j]));
    };
    for (std::size_t i = 0; 2 * i <= count - 1; i += step) {
      take(i);
      if (count - 1 - i != i) take(count - 1 - i);
    }
    const std::size_t mid = scratch.sample.size() / 2;
    std::nth_element(scratch.sample.begin(), scratch.sample.begin() + std::ptrdiff_t(mid),
                     scratch.sample.end());
    const double scale = std::max(1.4826 * scratch.sample[mid], 1e-12 * (1.0 + largest));
    scratch.ramp_low[j] = kEventThresholdLow * scale;
    scratch.ramp_inverse_width[j] = 1.0 / ((kEventThresholdHigh - kEventThresholdLow) * scale);
  }
}

// The spans of rows within 2 reach of a non-zero raw weight, as pairs [first, last] in
// scratch.spans: only there can the widened, smoothed weight be non-zero (the rest of the
// output is the smooth signal as it is).
void find_event_spans(const Signals& s, std::size_t reach, EventScratch& scratch) {
  std::vector<std::size_t>& spans = scratch.spans;
  spans.clear();
  for (std::size_t i = 0; i < s.count; ++i) {
    bool any = false;
    for (std::size_t j = 0; j < s.lanes; ++j) any = any || raw_weight(s, scratch, i, j) > 0.0;
    if (!any) continue;
    const std::size_t first = i >= 2 * reach ? i - 2 * reach : 0;
    const std::size_t last = std::min(s.count - 1, i + 2 * reach);
    if (!spans.empty() && spans.back() + 1 >= first) {
      spans.back() = last;
    } else {
      spans.push_back(first);
      spans.push_back(last);
    }
  }
}

// One span [a, b]: the raw weights, widened (centred max over +-reach), smoothed (centred box
// of 2 reach + 1, shrunk at the take's ends) and blended where non-zero. Both the raw and the
// widened weights are zero outside the span, so the windows are cut to it; scratch is one
// span's rows only. Returns the samples blended.
std::size_t blend_span(const Signals& s, std::size_t reach, std::size_t a, std::size_t b,
                       EventScratch& scratch) {
  const std::size_t lanes = s.lanes, stride = s.stride, rows = b - a + 1;
  std::vector<double>& weight = scratch.weight;
  std::vector<double>& widened = scratch.widened;
  weight.resize(rows * lanes);
  widened.resize(rows * lanes);
  for (std::size_t i = a; i <= b; ++i)
    for (std::size_t j = 0; j < lanes; ++j)
      weight[(i - a) * lanes + j] = raw_weight(s, scratch, i, j);
  for (std::size_t i = a; i <= b; ++i) {
    const std::size_t first = std::max(a, i >= reach ? i - reach : 0);
    const std::size_t last = std::min(b, i + reach);
    for (std::size_t j = 0; j < lanes; ++j) {
      double w = 0.0;
      for (std::size_t k = first; k <= last; ++k) w = std::max(w, weight[(k - a) * lanes + j]);
      widened[(i - a) * lanes + j] = w;
    }
  }
  std::size_t events = 0;
  for (std::size_t i = a; i <= b; ++i) {
    const double width =
        double(std::min(s.count - 1, i + reach) - (i >= reach ? i - reach : 0) + 1);
    const std::size_t first = std::max(a, i >= reach ? i - reach : 0);
    const std::size_t last = std::min(b, i + reach);
    for (std::size_t j = 0; j < lanes; ++j) {
      double sum = 0.0;
      for (std::size_t k = first; k <= last; ++k) sum += widened[(k - a) * lanes + j];
      if (!(sum > 0.0)) continue;
      const double w = sum / width;
      double& out = s.smooth[i * stride + j];
      out = out + w * (s.fast[i * stride + j] - out);
      ++events;
    }
  }
  return events;
}

}  // namespace

std::size_t blend_events(const EventFilter& filter, double* smooth, const double* fast,
                         std::size_t count, std::size_t lanes, std::size_t stride,
                         EventScratch& scratch) {
  if (count == 0 || lanes == 0) return 0;
  const Signals signals{smooth, fast, count, lanes, stride};
  measure_noise(signals, scratch);
  find_event_spans(signals, filter.reach, scratch);
  std::size_t events = 0;
  for (std::size_t s = 0; s < scratch.spans.size(); s += 2)
    events += blend_span(signals, filter.reach, scratch.spans[s], scratch.spans[s + 1], scratch);
  return events;
}

FilterStats event_filter_with_gaps(const EventFilter& filter, double* values, std::size_t count,
                                   std::size_t stride, EventScratch& scratch,
                                   std::size_t* event_samples) {
  assert(stride >= 1);
  const std::size_t padlen = default_padlen(filter.smooth);
  const std::size_t fast_padlen = default_padlen(filter.fast);
  std::vector<double> run;
  std::vector<double>& fast = scratch.fast;
  std::size_t events = 0;
  const FilterStats stats =
      for_each_valid_run(values, count, stride, padlen, run, [&](double* x, std::size_t length) {
        fast.assign(x, x + length);
        median3(fast.data(), length, 1, 1);
        if (length > 1) {
          filtfilt(filter.smooth, x, x, length, length > padlen ? padlen : length - 1);
          filtfilt(filter.fast, fast.data(), fast.data(), length,
                   length > fast_padlen ? fast_padlen : length - 1);
          events += blend_events(filter, x, fast.data(), length, 1, 1, scratch);
        }
      });
  if (event_samples) *event_samples += events;
  return stats;
}

}  // namespace romface::tools
