// Gap fill (docs/method.md section 2.1): per marker axis, an interpolating cubic spline with
// not-a-knot end conditions through all valid samples of the axis (scipy.interpolate.CubicSpline
// semantics), evaluated in interior gaps of at most max_gap frames. It is computed from a window
// of kGapFillWindow valid samples on each side of a gap (or of a cluster of nearby gaps): a
// sample's pull on the spline's second derivatives falls by 2 - sqrt(3) = 0.27 per knot on a
// regular abscissa (by at least 1/2 on any), so the samples past the window change the filled
// values by less than 2^-64 of the data's curvature, below double rounding. The cost is
// O(gap + window) per gap instead of O(series). Valid samples are never
// changed; longer gaps and gaps touching the first or last frame stay missing (NaN) and are
// reported. With exactly 2 valid samples the spline is the straight line, with 3 the parabola
// through them (as scipy does).
//
// The abscissa: the low-level function takes explicit sample times. For a Take it uses the
// frame numbers when they strictly increase (so dropped rows keep their true spacing), else the
// row index; both are uniform in time for a regular take, and a cubic spline is unchanged by an
// affine change of abscissa, so this equals the spline over i / rate without the rounding of
// the file's Time column.
#pragma once

#include <cstddef>
#include <vector>

#include "trc.h"

namespace romface::tools {

enum class GapOutcome {
  filled,       // interior gap of at most max_gap samples: filled from the spline
  too_long,     // interior gap longer than max_gap: left missing
  touches_edge  // gap containing the first or last sample (or the whole series): left missing
};

struct Gap {
  std::size_t marker = 0;  // marker index (0 for a bare series)
  int axis = 0;            // 0 = X, 1 = Y, 2 = Z
  std::size_t start = 0;   // first missing sample (row index)
  std::size_t length = 0;  // number of missing samples
  GapOutcome outcome = GapOutcome::filled;
};

struct GapFillStats {
  std::size_t gaps_filled = 0;
  std::size_t gaps_left = 0;  // too_long + touches_edge
  std::size_t samples_filled = 0;
  std::size_t samples_left = 0;
};

// Valid samples each side of a gap that the fill's spline goes through (the default).
constexpr std::size_t kGapFillWindow = 64;

// Fill one series in place. values[i * stride] is sample i (NaN = missing), times[i] its abscissa
// (strictly increasing; times may be NULL for 0, 1, 2, ...). gaps may be NULL; otherwise every gap
// found is appended (marker and axis left 0 for the caller to set).
GapFillStats fill_gaps_cubic(double* values, std::size_t count, std::size_t stride,
                             const double* times, std::size_t max_gap, std::vector<Gap>* gaps);

// Scratch of fill_gaps_cubic, reused across calls (no allocation once sized for the longest
// series).
struct GapFillScratch {
  struct Run {
    std::size_t start, length, knot_before;  // knot_before: index into the knots
    GapOutcome outcome;
  };
  std::vector<double> knot_t, knot_y, second, c, d;  // knots, second derivatives, Thomas sweep
  std::vector<Run> runs;
  // Valid samples each side of a gap the spline goes through (at least 2; SIZE_MAX: the whole
  // series, as scipy computes it).
  std::size_t window = kGapFillWindow;
};
GapFillStats fill_gaps_cubic(double* values, std::size_t count, std::size_t stride,
                             const double* times, std::size_t max_gap, std::vector<Gap>* gaps,
                             GapFillScratch& scratch);

// Fill every marker axis of a take in place. gaps may be NULL.
GapFillStats fill_gaps_cubic(Take& take, std::size_t max_gap, std::vector<Gap>* gaps);

}  // namespace romface::tools
