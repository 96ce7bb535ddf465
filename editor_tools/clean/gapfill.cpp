// Not-a-knot cubic spline gap fill. The spline is solved for its second derivatives M at the
// valid samples: the interior continuity equations form a tridiagonal system once the two
// not-a-knot conditions (third derivative continuous at the second and the second-to-last knot)
// are used to eliminate M at the two end knots. O(n) per axis (Thomas algorithm; the system is
// diagonally dominant for any knot spacing).
#include "gapfill.h"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace romface::tools {

namespace {

// The spline's second derivatives M at the knots (scratch.knot_t, knot_y: n >= 2) into
// scratch.second. One forward sweep builds each row of the tridiagonal system and eliminates it
// at once (Thomas algorithm), then the back substitution; the same arithmetic, in the same
// order, as building the whole system first.
void solve_spline(GapFillScratch& scratch) {
  const std::vector<double>& t = scratch.knot_t;
  const std::vector<double>& y = scratch.knot_y;
  std::vector<double>& m = scratch.second;
  const std::size_t n = t.size();
  m.assign(n, 0.0);
  if (n == 2) return;  // straight line
  if (n == 3) {        // not-a-knot with 3 points: the parabola through them
    const double d0 = (y[1] - y[0]) / (t[1] - t[0]);
    const double d1 = (y[2] - y[1]) / (t[2] - t[1]);
    const double second = 2.0 * (d1 - d0) / (t[2] - t[0]);
    m.assign(3, second);
    return;
  }
  // Unknowns M_1 .. M_{n-2}: row r = i - 1. The first row has M_0 = ((h0 + h1) M_1 - h0 M_2) /
  // h1 eliminated, the last M_{n-1} = ((ha + hb) M_{n-2} - hb M_{n-3}) / ha (ha = h_{n-3}, hb =
  // h_{n-2}).
  const std::size_t rows = n - 2;
  std::vector<double>& c = scratch.c;
  std::vector<double>& d = scratch.d;
  c.resize(rows);
  d.resize(rows);
  double h_before = t[1] - t[0];
  double slope_before = (y[1] - y[0]) / h_before;
  for (std::size_t i = 1; i + 1 < n; ++i) {
    const std::size_t r = i - 1;
    const double h = t[i + 1] - t[i];
    const double slope = (y[i + 1] - y[i]) / h;
    double lower = h_before, diag = 2.0 * (h_before + h), upper = h;
    const double rhs = 6.0 * (slope - slope_before);
    if (r == 0) {
      diag = (h_before + h) * (h_before + 2.0 * h) / h;
      upper = (h * h - h_before * h_before) / h;
      lower = 0.0;
    }
    if (r == rows - 1) {
      diag = (h_before + h) * (2.0 * h_before + h) / h_before;
      lower = (h_before * h_before - h * h) / h_before;
      upper = 0.0;
    }
    if (r == 0) {
      c[0] = upper / diag;
      d[0] = rhs / diag;
    } else {
      const double pivot = diag - lower * c[r - 1];
      c[r] = upper / pivot;
      d[r] = (rhs - lower * d[r - 1]) / pivot;
    }
    h_before = h;
    slope_before = slope;
  }
  m[rows] = d[rows - 1];
  for (std::size_t r = rows - 1; r-- > 0;) m[r + 1] = d[r] - c[r] * m[r + 2];
  const double h0 = t[1] - t[0], h1 = t[2] - t[1];
  const double ha = t[n - 2] - t[n - 3], hb = t[n - 1] - t[n - 2];
  m[0] = ((h0 + h1) * m[1] - h0 * m[2]) / h1;
  m[n - 1] = ((ha + hb) * m[n - 2] - hb * m[n - 3]) / ha;
}

// The spline's value at x in [t[k], t[k+1]].
double eval_spline(const GapFillScratch& scratch, std::size_t k, double x) {
  const std::vector<double>& t = scratch.knot_t;
  const std::vector<double>& y = scratch.knot_y;
  const std::vector<double>& m = scratch.second;
  const double hk = t[k + 1] - t[k];
  const double a = t[k + 1] - x;
  const double b = x - t[k];
  return (m[k] * a * a * a + m[k + 1] * b * b * b) / (6.0 * hk) +
         (y[k] / hk - m[k] * hk / 6.0) * a + (y[k + 1] / hk - m[k + 1] * hk / 6.0) * b;
}

}  // namespace

GapFillStats fill_gaps_cubic(double* values, std::size_t count, std::size_t stride,
                             const double* times, std::size_t max_gap, std::vector<Gap>* gaps) {
  GapFillScratch scratch;
  return fill_gaps_cubic(values, count, stride, times, max_gap, gaps, scratch);
}

namespace {

// The missing runs of a series, in order, with their outcome (scratch.runs; knot_before unused).
// True when one of them is to be filled.
template <typename At>
bool find_runs(const At& at, std::size_t count, std::size_t max_gap, GapFillScratch& scratch) {
  std::vector<GapFillScratch::Run>& runs = scratch.runs;
  runs.clear();
  bool any_fillable = false;
  for (std::size_t i = 0; i < count;) {
    if (!std::isnan(at(i))) {
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j < count && std::isnan(at(j))) ++j;
    GapFillScratch::Run run{i, j - i, 0, GapOutcome::filled};
    if (i == 0 || j == count) run.outcome = GapOutcome::touches_edge;
    else if (run.length > max_gap) run.outcome = GapOutcome::too_long;
    any_fillable = any_fillable || run.outcome == GapOutcome::filled;
    runs.push_back(run);
    i = j;
  }
  return any_fillable;
}

// The sample `window` valid samples before `from` (or the first sample), walking back from
// from - 1; and the end of the `window` valid samples from `to` on (or the series' end).
template <typename At>
std::size_t window_begin(const At& at, std::size_t from, std::size_t window) {
  std::size_t i = from, valid = 0;
  while (i > 0 && valid < window) valid += std::isnan(at(--i)) ? 0 : 1;
  return i;
}
template <typename At>
std::size_t window_end(const At& at, std::size_t to, std::size_t count, std::size_t window) {
  std::size_t i = to, valid = 0;
  while (i < count && valid < window) valid += std::isnan(at(i++)) ? 0 : 1;
  return i;
}

}  // namespace

// Each cluster of fillable gaps (gaps whose windows overlap) is filled from the spline through
// the valid samples of its window: scratch.window valid samples before its first gap and after
// its last (or up to the series' ends, where the spline's own end conditions apply).
GapFillStats fill_gaps_cubic(double* values, std::size_t count, std::size_t stride,
                             const double* times, std::size_t max_gap, std::vector<Gap>* gaps,
                             GapFillScratch& scratch) {
  assert(values != nullptr || count == 0);
  assert(stride >= 1);
  GapFillStats stats;
  auto at = [&](std::size_t i) -> double& { return values[i * stride]; };
  auto time_of = [&](std::size_t i) { return times ? times[i] : static_cast<double>(i); };
  find_runs(at, count, max_gap, scratch);
  std::vector<GapFillScratch::Run>& runs = scratch.runs;
  for (std::size_t r = 0; r < runs.size();) {
    if (runs[r].outcome != GapOutcome::filled) {
      ++r;
      continue;
    }
    // The cluster: runs r .. last - 1 (fillable ones filled, the others only walked over).
    const std::size_t w = std::max<std::size_t>(scratch.window, 2);
    const std::size_t begin = window_begin(at, runs[r].start, w);
    std::size_t last = r + 1, end = window_end(at, runs[r].start + runs[r].length, count, w);
    while (last < runs.size() && runs[last].start < end) {
      if (runs[last].outcome == GapOutcome::filled)
        end = std::max(end, window_end(at, runs[last].start + runs[last].length, count, w));
      ++last;
    }
    std::vector<double>& knot_t = scratch.knot_t;
    std::vector<double>& knot_y = scratch.knot_y;
    knot_t.clear();
    knot_y.clear();
    for (std::size_t i = begin, k = r; i < end; ++i) {
      if (k < last && i == runs[k].start) runs[k++].knot_before = knot_t.size() - 1;
      if (std::isnan(at(i))) continue;
      knot_t.push_back(time_of(i));
      knot_y.push_back(at(i));
    }
    solve_spline(scratch);  // an interior gap has a valid sample on each side: n >= 2
    for (; r < last; ++r) {
      const GapFillScratch::Run& run = runs[r];
      if (run.outcome != GapOutcome::filled) continue;
      for (std::size_t i = run.start; i < run.start + run.length; ++i)
        at(i) = eval_spline(scratch, run.knot_before, time_of(i));
    }
  }
  for (const GapFillScratch::Run& run : runs) {
    if (run.outcome == GapOutcome::filled) {
      ++stats.gaps_filled;
      stats.samples_filled += run.length;
    } else {
      ++stats.gaps_left;
      stats.samples_left += run.length;
    }
    if (gaps) gaps->push_back(Gap{0, 0, run.start, run.length, run.outcome});
  }
  return stats;
}

GapFillStats fill_gaps_cubic(Take& take, std::size_t max_gap, std::vector<Gap>* gaps) {
  const std::size_t frames = take.frame_count();
  const std::size_t markers = take.marker_count();
  std::vector<double> abscissa(frames);
  bool increasing = true;
  for (std::size_t f = 1; f < frames && increasing; ++f) {
    increasing = take.frame_numbers[f] > take.frame_numbers[f - 1];
  }
  for (std::size_t f = 0; f < frames; ++f) {
    abscissa[f] = increasing ? static_cast<double>(take.frame_numbers[f]) : static_cast<double>(f);
  }
  GapFillStats total;
  for (std::size_t m = 0; m < markers; ++m) {
    for (int axis = 0; axis < 3; ++axis) {
      const std::size_t first_new = gaps ? gaps->size() : 0;
      const GapFillStats s =
          fill_gaps_cubic(take.positions.data() + m * 3 + static_cast<std::size_t>(axis), frames,
                          markers * 3, abscissa.data(), max_gap, gaps);
      if (gaps) {
        for (std::size_t g = first_new; g < gaps->size(); ++g) {
          (*gaps)[g].marker = m;
          (*gaps)[g].axis = axis;
        }
      }
      total.gaps_filled += s.gaps_filled;
      total.gaps_left += s.gaps_left;
      total.samples_filled += s.samples_filled;
      total.samples_left += s.samples_left;
    }
  }
  return total;
}

}  // namespace romface::tools
