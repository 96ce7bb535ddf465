// Event-preserving zero-phase low-pass: the default cleaning filter (issue 10, "blinks that
// close").
//
// A 10 Hz Butterworth filtfilt removes marker jitter but also flattens what is fast on purpose:
// a 100 ms blink, a 60 ms B/P/M lip closure never reach their extreme once filtered. This filter
// keeps both: per marker axis it computes
//   smooth = filtfilt(Butterworth(order, cutoff))          the existing low-pass
//   fast   = filtfilt(Butterworth(min(order, 2), fast cutoff), median3(x))
//                                                          fast cutoff = min(3 cutoff, 0.8 Nyquist)
//   d      = fast - smooth                                 what the low-pass removes above cutoff
// Where |d| stands out of the axis' own noise (its robust scale, 1.4826 * median |d| over at most
// kNoiseSamples evenly spaced samples, paired from both ends), the motion is a real fast event,
// not jitter: a weight w rises from 0 at 4 noise scales to 1 at 8, is
// widened by `reach` = round(rate / (2 cutoff)) frames on each side (max filter: the low-pass
// smears an event over about half its period) and smoothed by a centred box of 2 reach + 1
// frames. The output is smooth + w * d: the plain Butterworth at rest and in slow motion (jitter
// cut as before), the 3x wider band inside fast events.
//
// Every step is symmetric in time (filtfilt, the centred median, max and box): no lag.
// The running median of 3 in the wide band drops one-frame spikes, which would otherwise read as
// events (a 5 mm spike: 0.85 mm left by the Butterworth, 2.7 mm by the wide band alone, ~0 with
// the median). The filter is zero-phase, and deterministic (no randomness, no thread
// dependence). Missing samples: like filtfilt_with_gaps, every run of valid samples is filtered
// on its own (gap fill comes first in clean_signal); runs too short for the padding use L - 1.
// Cost: one more (order-2) filtfilt per axis and a blend whose widening and smoothing run only
// around events.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "butterworth.h"

namespace romface::tools {

struct EventFilter {
  IirFilter smooth;  // the low-pass (order, cutoff)
  IirFilter fast;    // order min(order, 2), the wider band kept inside events
  double cutoff_hz = 0.0;
  double fast_cutoff_hz = 0.0;
  std::size_t reach = 1;  // frames each side the event weight is widened and smoothed over
};

// Ratio of the band kept inside events to the cutoff, and where it is capped (of Nyquist).
constexpr double kEventBandRatio = 3.0;
constexpr double kEventBandMaxOfNyquist = 0.8;
// The event weight goes from 0 to 1 between these multiples of the axis' noise scale.
constexpr double kEventThresholdLow = 4.0;
constexpr double kEventThresholdHigh = 8.0;
// The noise scale's median is taken over at most this many samples of |d| (every k-th).
constexpr std::size_t kNoiseSamples = 512;

// The running median of 3, in place, of `lanes` interleaved series (sample i of lane j at
// [i * stride + j]); the end samples stay. Symmetric in time.
void median3(double* values, std::size_t count, std::size_t lanes, std::size_t stride);

// Designs both low-passes (the checks of design_butterworth_lowpass). False and a message in
// error (may be NULL) when the design is invalid at this rate.
bool design_event_filter(int order, double cutoff_hz, double rate_hz, EventFilter& filter,
                         std::string* error);

// Scratch an axis needs (reused across calls: no allocation once sized).
struct EventScratch {
  std::vector<double> fast, sample, weight, widened;
  std::vector<double> ramp_low, ramp_inverse_width;  // per lane: where w leaves 0, 1 / its ramp
  std::vector<std::size_t> spans;
};

// The blend of `lanes` interleaved axes in place: smooth[i] += w[i] * (fast[i] - smooth[i]) where
// w > 0 (sample i of lane j at [i * stride + j] of both), w from |fast - smooth| as in the header
// comment, per lane. Each lane's result is the same as blending it alone (lanes = 1): the lanes
// only share the passes. Returns the number of samples with w > 0.
std::size_t blend_events(const EventFilter& filter, double* smooth, const double* fast,
                         std::size_t count, std::size_t lanes, std::size_t stride,
                         EventScratch& scratch);

// The event filter of a series with NaN holes, in place, run by run (values[i * stride]).
// FilterStats counts runs as filtfilt_with_gaps does.
FilterStats event_filter_with_gaps(const EventFilter& filter, double* values, std::size_t count,
                                   std::size_t stride, EventScratch& scratch,
                                   std::size_t* event_samples = nullptr);

}  // namespace romface::tools
