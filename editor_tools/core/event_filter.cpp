// The event-preserving low-pass (event_filter.h): two Butterworth filtfilts and a symmetric blend.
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
  if (!design_butterworth_lowpass(order, filter.fast_cutoff_hz, rate_hz, filter.fast, error))
    return false;
  filter.reach = std::max<std::size_t>(1, std::size_t(std::lround(rate_hz / (2.0 * cutoff_hz))));
  return true;
}

std::size_t blend_events(const EventFilter& filter, const double* smooth, const double* fast,
                         double* out, std::size_t count, std::size_t stride, EventScratch& scratch) {
  if (count == 0) return 0;
  std::vector<double>& magnitude = scratch.magnitude;
  std::vector<double>& weight = scratch.weight;
  std::vector<double>& widened = scratch.widened;
  magnitude.resize(count);
  double largest = 0.0;
  for (std::size_t i = 0; i < count; ++i) {
    magnitude[i] = std::fabs(fast[i * stride] - smooth[i * stride]);
    largest = std::max(largest, std::fabs(smooth[i * stride]));
  }
  // The axis' noise scale: |d| is mostly jitter (fast events are a small share of a take), so its
  // median is robust; 1.4826 * median |x| is a Gaussian's sigma. The floor keeps a noise-free
  // series finite (rounding only).
  weight.assign(magnitude.begin(), magnitude.end());
  const std::size_t mid = count / 2;
  std::nth_element(weight.begin(), weight.begin() + std::ptrdiff_t(mid), weight.end());
  const double scale = std::max(1.4826 * weight[mid], 1e-12 * (1.0 + largest));
  const double low = kEventThresholdLow * scale, high = kEventThresholdHigh * scale;
  for (std::size_t i = 0; i < count; ++i)
    weight[i] = std::clamp((magnitude[i] - low) / (high - low), 0.0, 1.0);
  // Widen (centred max over +-reach), then smooth (centred box of 2 reach + 1, shrunk at the ends
  // so both ends stay symmetric).
  const std::size_t reach = filter.reach;
  widened.resize(count);
  for (std::size_t i = 0; i < count; ++i) {
    const std::size_t first = i >= reach ? i - reach : 0;
    const std::size_t last = std::min(count - 1, i + reach);
    double w = 0.0;
    for (std::size_t k = first; k <= last; ++k) w = std::max(w, weight[k]);
    widened[i] = w;
  }
  std::size_t events = 0;
  for (std::size_t i = 0; i < count; ++i) {
    const std::size_t first = i >= reach ? i - reach : 0;
    const std::size_t last = std::min(count - 1, i + reach);
    double sum = 0.0;
    for (std::size_t k = first; k <= last; ++k) sum += widened[k];
    const double w = sum / double(last - first + 1);
    const double s = smooth[i * stride];
    out[i * stride] = s + w * (fast[i * stride] - s);
    events += w > 0.0 ? 1 : 0;
  }
  return events;
}

FilterStats event_filter_with_gaps(const EventFilter& filter, double* values, std::size_t count,
                                   std::size_t stride, EventScratch& scratch,
                                   std::size_t* event_samples) {
  assert(stride >= 1);
  FilterStats stats;
  const std::size_t padlen = default_padlen(filter.smooth);
  std::vector<double> run;
  std::vector<double>& fast = scratch.fast;
  std::size_t events = 0;
  for (std::size_t i = 0; i < count;) {
    if (std::isnan(values[i * stride])) {
      ++i;
      continue;
    }
    std::size_t j = i;
    run.clear();
    while (j < count && !std::isnan(values[j * stride])) run.push_back(values[j++ * stride]);
    const std::size_t length = run.size();
    fast.assign(run.begin(), run.end());
    const std::size_t pad = length > padlen ? padlen : length - 1;
    if (length > 1) {
      filtfilt(filter.smooth, run.data(), run.data(), length, pad);
      filtfilt(filter.fast, fast.data(), fast.data(), length, pad);
      events += blend_events(filter, run.data(), fast.data(), run.data(), length, 1, scratch);
    }
    if (length > padlen)
      ++stats.runs_filtered;
    else
      ++stats.runs_short_padding;
    stats.samples_filtered += length;
    for (std::size_t k = 0; k < length; ++k) values[(i + k) * stride] = run[k];
    i = j;
  }
  if (event_samples) *event_samples += events;
  return stats;
}

}  // namespace romface::tools
