// Not-a-knot cubic spline gap fill. The spline is solved for its second derivatives M at the
// valid samples: the interior continuity equations form a tridiagonal system once the two
// not-a-knot conditions (third derivative continuous at the second and the second-to-last knot)
// are used to eliminate M at the two end knots. O(n) per axis (Thomas algorithm; the system is
// diagonally dominant for any knot spacing).
#include "gapfill.h"

#include <cassert>
#include <cmath>

namespace romface::tools {

namespace {

struct Spline {
  std::vector<double> t, y, m;  // knots, values, second derivatives

  // Build from the knots in t, y (n >= 2).
  void solve() {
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
    std::vector<double> h(n - 1), slope(n - 1);
    for (std::size_t i = 0; i + 1 < n; ++i) {
      h[i] = t[i + 1] - t[i];
      slope[i] = (y[i + 1] - y[i]) / h[i];
    }
    // Unknowns M_1 .. M_{n-2}: rows r = i - 1.
    const std::size_t rows = n - 2;
    std::vector<double> lower(rows, 0.0), diag(rows), upper(rows, 0.0), rhs(rows);
    for (std::size_t i = 1; i + 1 < n; ++i) {
      const std::size_t r = i - 1;
      lower[r] = h[i - 1];
      diag[r] = 2.0 * (h[i - 1] + h[i]);
      upper[r] = h[i];
      rhs[r] = 6.0 * (slope[i] - slope[i - 1]);
    }
    {  // M_0 = ((h0 + h1) M_1 - h0 M_2) / h1
      const double h0 = h[0], h1 = h[1];
      diag[0] = (h0 + h1) * (h0 + 2.0 * h1) / h1;
      upper[0] = (h1 * h1 - h0 * h0) / h1;
      lower[0] = 0.0;
    }
    {  // M_{n-1} = ((ha + hb) M_{n-2} - hb M_{n-3}) / ha, ha = h_{n-3}, hb = h_{n-2}
      const double ha = h[n - 3], hb = h[n - 2];
      const std::size_t r = rows - 1;
      diag[r] = (ha + hb) * (2.0 * ha + hb) / ha;
      lower[r] = (ha * ha - hb * hb) / ha;
      upper[r] = 0.0;
    }
    // Thomas algorithm.
    std::vector<double> c(rows), d(rows);
    c[0] = upper[0] / diag[0];
    d[0] = rhs[0] / diag[0];
    for (std::size_t r = 1; r < rows; ++r) {
      const double pivot = diag[r] - lower[r] * c[r - 1];
      c[r] = upper[r] / pivot;
      d[r] = (rhs[r] - lower[r] * d[r - 1]) / pivot;
    }
    m[rows] = d[rows - 1];
    for (std::size_t r = rows - 1; r-- > 0;) m[r + 1] = d[r] - c[r] * m[r + 2];
    m[0] = ((h[0] + h[1]) * m[1] - h[0] * m[2]) / h[1];
    m[n - 1] = ((h[n - 3] + h[n - 2]) * m[n - 2] - h[n - 2] * m[n - 3]) / h[n - 3];
  }

  // Value at x in [t[k], t[k+1]].
  double eval(std::size_t k, double x) const {
    const double hk = t[k + 1] - t[k];
    const double a = t[k + 1] - x;
    const double b = x - t[k];
    return (m[k] * a * a * a + m[k + 1] * b * b * b) / (6.0 * hk) +
           (y[k] / hk - m[k] * hk / 6.0) * a + (y[k + 1] / hk - m[k + 1] * hk / 6.0) * b;
  }
};

}  // namespace

GapFillStats fill_gaps_cubic(double* values, std::size_t count, std::size_t stride,
                             const double* times, std::size_t max_gap, std::vector<Gap>* gaps) {
  assert(values != nullptr || count == 0);
  assert(stride >= 1);
  GapFillStats stats;
  auto at = [&](std::size_t i) -> double& { return values[i * stride]; };
  auto time_of = [&](std::size_t i) { return times ? times[i] : static_cast<double>(i); };

  struct Run {
    std::size_t start, length, knot_before;  // knot_before: index into the spline's knots
    GapOutcome outcome;
  };
  std::vector<Run> runs;
  Spline spline;
  bool any_fillable = false;
  for (std::size_t i = 0; i < count;) {
    if (!std::isnan(at(i))) {
      spline.t.push_back(time_of(i));
      spline.y.push_back(at(i));
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j < count && std::isnan(at(j))) ++j;
    Run run{i, j - i, spline.t.empty() ? 0 : spline.t.size() - 1, GapOutcome::filled};
    if (i == 0 || j == count) run.outcome = GapOutcome::touches_edge;
    else if (run.length > max_gap) run.outcome = GapOutcome::too_long;
    any_fillable = any_fillable || run.outcome == GapOutcome::filled;
    runs.push_back(run);
    i = j;
  }
  if (any_fillable) spline.solve();  // an interior gap implies at least 2 valid samples

  for (const Run& run : runs) {
    if (run.outcome == GapOutcome::filled) {
      for (std::size_t i = run.start; i < run.start + run.length; ++i) {
        at(i) = spline.eval(run.knot_before, time_of(i));
      }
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
