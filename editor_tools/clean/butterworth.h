// Zero-phase Butterworth low-pass (docs/method.md section 2.2).
//
// Design matches scipy.signal.butter(order, cutoff / (rate / 2)) (analog prototype poles,
// pre-warped bilinear transform, transfer-function form b/a). filtfilt matches
// scipy.signal.filtfilt(b, a, x) with its defaults: odd extension of padlen = 3 * max(len(a),
// len(b)) samples at each end, lfilter_zi initial conditions scaled by the first sample of each
// pass, forward then backward direct-form-II-transposed passes.
//
// Missing samples (NaN): filtfilt_with_gaps filters every contiguous run of valid samples on its
// own and leaves the NaNs where they are (a filter must not smear across a hole; fill the short
// gaps first). A run of length L <= the default padlen is filtered with padlen = L - 1, the
// longest padding scipy accepts (filtfilt(b, a, run, padlen=len(run)-1)); a run of 1 sample is
// returned unchanged. Such runs are counted in FilterStats::runs_short_padding.
#pragma once

#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

#include "trc.h"

namespace romface::tools {

// IIR filter in transfer-function form, a[0] == 1.
struct IirFilter {
  std::vector<double> b;
  std::vector<double> a;
};

// Design an order-n low-pass with the -3 dB point at cutoff_hz for samples at rate_hz.
// Requires 1 <= order <= 12 and 0 < cutoff_hz < rate_hz / 2. On failure returns false and says
// why in error (which may be NULL).
bool design_butterworth_lowpass(int order, double cutoff_hz, double rate_hz, IirFilter& filter,
                                std::string* error);

// scipy's default padding: 3 * max(len(a), len(b)).
std::size_t default_padlen(const IirFilter& filter);

// Steady-state initial conditions for a step of height 1 (scipy.signal.lfilter_zi); size
// max(len(a), len(b)) - 1.
std::vector<double> lfilter_zi(const IirFilter& filter);

// Zero-phase filtering of count finite samples. Requires count > padlen (as scipy does). input and
// output may be the same array.
void filtfilt(const IirFilter& filter, const double* input, double* output, std::size_t count,
              std::size_t padlen);

// filtfilt of kFilterLanes series at once, interleaved: `rows` holds count + 2 * padlen rows of
// kFilterLanes doubles (lane j of row r at rows[r * kFilterLanes + j]); on entry rows
// [padlen, padlen + count) hold the series, on return they hold the filtered series (the pad
// rows are scratch). Every lane's result equals filtfilt() of that series alone, bit for bit (the
// same operations in the same order); the lanes only break filtfilt's serial dependency, which
// is what limits the one-series loop. Needs count > padlen (else use filtfilt with a shorter
// padding). Lanes are independent: a NaN in one lane never reaches another. No allocation.
constexpr std::size_t kFilterLanes = 8;
void filtfilt_lanes(const IirFilter& filter, double* rows, std::size_t count, std::size_t padlen);

struct FilterStats {
  std::size_t runs_filtered = 0;       // valid runs filtered with the default padding
  std::size_t runs_short_padding = 0;  // valid runs <= default padlen (filtered with L - 1)
  std::size_t samples_filtered = 0;
};

// The walk both gap-aware filters share: every run of non-NaN samples of the strided series is
// copied into `run`, handed to filter_run(run.data(), length) to filter in place, counted in the
// returned stats (a run no longer than `padlen` counts as short padding) and written back.
template <typename FilterRun>
FilterStats for_each_valid_run(double* values, std::size_t count, std::size_t stride,
                               std::size_t padlen, std::vector<double>& run, FilterRun filter_run) {
  FilterStats stats;
  for (std::size_t i = 0; i < count;) {
    if (std::isnan(values[i * stride])) {
      ++i;
      continue;
    }
    std::size_t j = i;
    run.clear();
    while (j < count && !std::isnan(values[j * stride])) run.push_back(values[j++ * stride]);
    const std::size_t length = run.size();
    filter_run(run.data(), length);
    if (length > padlen) ++stats.runs_filtered;
    else ++stats.runs_short_padding;
    stats.samples_filtered += length;
    for (std::size_t k = 0; k < length; ++k) values[(i + k) * stride] = run[k];
    i = j;
  }
  return stats;
}

// Filter a series with NaN holes in place, run by run (see the header comment). values[i *
// stride] is sample i.
FilterStats filtfilt_with_gaps(const IirFilter& filter, double* values, std::size_t count,
                               std::size_t stride);

// Low-pass every marker axis of a take in place at the take's DataRate. Returns false (and sets
// error, which may be NULL) when the design is invalid for this rate.
bool lowpass_take(Take& take, int order, double cutoff_hz, FilterStats* stats, std::string* error);

}  // namespace romface::tools
