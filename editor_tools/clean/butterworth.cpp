// Butterworth design and filtfilt, following scipy.signal step by step (buttap -> lp2lp_zpk ->
// bilinear_zpk -> zpk2tf; filtfilt with odd padding and lfilter_zi) so results agree to rounding.
#include "butterworth.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <complex>
#include <utility>

namespace romface::tools {

namespace {

constexpr double kPi = 3.14159265358979323846;

// Coefficients of prod (x - r), highest power first (numpy.poly).
std::vector<std::complex<double>> poly(const std::vector<std::complex<double>>& roots) {
  std::vector<std::complex<double>> c{1.0};
  for (const std::complex<double>& r : roots) {
    c.push_back(0.0);
    for (std::size_t i = c.size() - 1; i > 0; --i) c[i] -= r * c[i - 1];
  }
  return c;
}

// Direct form II transposed, a[0] == 1, len(a) == len(b) == state.size() + 1.
void lfilter(const IirFilter& f, const double* x, double* y, std::size_t count, double* state) {
  const std::size_t n = f.b.size();
  const double* b = f.b.data();
  const double* a = f.a.data();
  for (std::size_t i = 0; i < count; ++i) {
    const double xi = x[i];
    const double yi = b[0] * xi + state[0];
    for (std::size_t k = 0; k + 2 < n; ++k) state[k] = b[k + 1] * xi + state[k + 1] - a[k + 1] * yi;
    state[n - 2] = b[n - 1] * xi - a[n - 1] * yi;
    y[i] = yi;
  }
}

#if defined(__GNUC__) || defined(__clang__)
#define ROMFACE_LANES_INLINE inline __attribute__((always_inline))
#else
#define ROMFACE_LANES_INLINE inline
#endif

// lfilter over kFilterLanes interleaved series, in place, rows first..last (backward: from the
// last row down), state (n-1) x lanes. Per lane: exactly lfilter()'s arithmetic.
template <std::size_t N>
ROMFACE_LANES_INLINE void lfilter_lanes_body(const double* b, const double* a, double* rows,
                                             std::size_t total, bool backward,
                                             double (*state)[kFilterLanes]) {
  constexpr std::size_t L = kFilterLanes;
  double s[N - 1][L];
  for (std::size_t k = 0; k + 1 < N; ++k)
    for (std::size_t j = 0; j < L; ++j) s[k][j] = state[k][j];
  for (std::size_t step = 0; step < total; ++step) {
    double* x = rows + (backward ? total - 1 - step : step) * L;
    double y[L];
    for (std::size_t j = 0; j < L; ++j) y[j] = b[0] * x[j] + s[0][j];
    for (std::size_t k = 0; k + 2 < N; ++k)
      for (std::size_t j = 0; j < L; ++j) s[k][j] = b[k + 1] * x[j] + s[k + 1][j] - a[k + 1] * y[j];
    for (std::size_t j = 0; j < L; ++j) s[N - 2][j] = b[N - 1] * x[j] - a[N - 1] * y[j];
    for (std::size_t j = 0; j < L; ++j) x[j] = y[j];
  }
}

template <std::size_t N>
void lfilter_lanes_fixed(const double* b, const double* a, double* rows, std::size_t total,
                         bool backward, double (*state)[kFilterLanes]) {
  lfilter_lanes_body<N>(b, a, rows, total, backward, state);
}

// The same loop compiled for AVX2 (a row's 8 lanes in two 256-bit registers, not four 128-bit
// ones), chosen at run time where the CPU has it. No FMA: every lane still does lfilter()'s
// multiplies and adds, each rounded, so the results are the same bits on every machine.
#if (defined(__GNUC__) || defined(__clang__)) && defined(__x86_64__)
#define ROMFACE_LANES_AVX2 1
template <std::size_t N>
__attribute__((target("avx2"))) void lfilter_lanes_avx2(const double* b, const double* a,
                                                        double* rows, std::size_t total,
                                                        bool backward,
                                                        double (*state)[kFilterLanes]) {
  lfilter_lanes_body<N>(b, a, rows, total, backward, state);
}
#endif

using LanesFn = void (*)(const double*, const double*, double*, std::size_t, bool,
                         double (*)[kFilterLanes]);

bool cpu_has_avx2() {
#ifdef ROMFACE_LANES_AVX2
  static const bool has = __builtin_cpu_supports("avx2");
  return has;
#else
  return false;
#endif
}

template <std::size_t... N>
LanesFn lanes_for(std::size_t n, std::index_sequence<N...>) {
  LanesFn fn = nullptr;
#ifdef ROMFACE_LANES_AVX2
  if (cpu_has_avx2()) {
    ((n == N + 2 ? (fn = &lfilter_lanes_avx2<N + 2>, 0) : 0), ...);
    return fn;
  }
#endif
  ((n == N + 2 ? (fn = &lfilter_lanes_fixed<N + 2>, 0) : 0), ...);
  return fn;
}

}  // namespace

bool design_butterworth_lowpass(int order, double cutoff_hz, double rate_hz, IirFilter& filter,
                                std::string* error) {
  auto fail = [&](const std::string& message) {
    if (error) *error = message;
    return false;
  };
  if (order < 1 || order > 12)
    return fail("filter order must be 1..12, got " + std::to_string(order));
  if (!(rate_hz > 0.0) || !std::isfinite(rate_hz)) return fail("sample rate must be positive");
  const double nyquist = rate_hz / 2.0;
  if (!(cutoff_hz > 0.0) || !(cutoff_hz < nyquist)) {
    return fail("cutoff " + std::to_string(cutoff_hz) +
                " Hz must be between 0 and the Nyquist frequency " + std::to_string(nyquist) +
                " Hz");
  }
  const double wn = cutoff_hz / nyquist;
  const int n = order;
  // buttap: poles on the unit circle's left half, k = 1.
  std::vector<std::complex<double>> poles;
  for (int m = -n + 1; m < n; m += 2) {
    poles.push_back(-std::exp(std::complex<double>(0.0, kPi * m / (2.0 * n))));
  }
  // Pre-warp for the bilinear transform with fs = 2, then lp2lp.
  const double fs = 2.0;
  const double warped = 2.0 * fs * std::tan(kPi * wn / fs);
  double gain = std::pow(warped, n);
  for (std::complex<double>& p : poles) p *= warped;
  // bilinear_zpk: z -> -1 (n times), p -> (2fs + p) / (2fs - p), k *= real(1 / prod(2fs - p)).
  const double fs2 = 2.0 * fs;
  std::complex<double> denominator = 1.0;
  std::vector<std::complex<double>> digital_poles;
  for (const std::complex<double>& p : poles) {
    denominator *= (fs2 - p);
    digital_poles.push_back((fs2 + p) / (fs2 - p));
  }
  gain *= (1.0 / denominator).real();
  const std::vector<std::complex<double>> zeros(static_cast<std::size_t>(n), -1.0);
  const std::vector<std::complex<double>> bz = poly(zeros);
  const std::vector<std::complex<double>> az = poly(digital_poles);
  filter.b.resize(bz.size());
  filter.a.resize(az.size());
  for (std::size_t i = 0; i < bz.size(); ++i) filter.b[i] = gain * bz[i].real();
  for (std::size_t i = 0; i < az.size(); ++i) filter.a[i] = az[i].real();
  return true;
}

std::size_t default_padlen(const IirFilter& filter) {
  return 3 * std::max(filter.a.size(), filter.b.size());
}

namespace {

// scipy's lfilter_zi on normalised coefficients (a[0] == 1), both of length n >= 2: zi[0..n-2].
void lfilter_zi_into(const double* a, const double* b, std::size_t n, double* zi) {
  // Solve zi = A zi + B for the companion matrix A (scipy's explicit form of the same system).
  double b_sum = 0.0, a_sum = 0.0;
  for (std::size_t k = 1; k < n; ++k) b_sum += b[k] - a[k] * b[0];
  for (std::size_t k = 0; k < n; ++k) a_sum += a[k];
  zi[0] = b_sum / a_sum;
  double asum = 1.0, csum = 0.0;
  for (std::size_t k = 1; k + 1 < n; ++k) {
    asum += a[k];
    csum += b[k] - a[k] * b[0];
    zi[k] = asum * zi[0] - csum;
  }
}

}  // namespace

std::vector<double> lfilter_zi(const IirFilter& filter) {
  const std::size_t n = std::max(filter.a.size(), filter.b.size());
  std::vector<double> a(n, 0.0), b(n, 0.0);
  for (std::size_t i = 0; i < filter.a.size(); ++i) a[i] = filter.a[i] / filter.a[0];
  for (std::size_t i = 0; i < filter.b.size(); ++i) b[i] = filter.b[i] / filter.a[0];
  std::vector<double> zi(n - 1, 0.0);
  if (n >= 2) lfilter_zi_into(a.data(), b.data(), n, zi.data());
  return zi;
}

void filtfilt(const IirFilter& filter, const double* input, double* output, std::size_t count,
              std::size_t padlen) {
  assert(filter.a.size() == filter.b.size() && filter.a.size() >= 2 && filter.a[0] == 1.0);
  assert(count > padlen);
  if (count == 0) return;
  const std::size_t total = count + 2 * padlen;
  std::vector<double> ext(total), y(total);
  const double first = input[0], last = input[count - 1];
  for (std::size_t i = 0; i < padlen; ++i) {
    ext[i] = 2.0 * first - input[padlen - i];
    ext[padlen + count + i] = 2.0 * last - input[count - 2 - i];
  }
  for (std::size_t i = 0; i < count; ++i) ext[padlen + i] = input[i];

  const std::vector<double> zi = lfilter_zi(filter);
  std::vector<double> state(zi.size());
  for (std::size_t k = 0; k < zi.size(); ++k) state[k] = zi[k] * ext[0];
  lfilter(filter, ext.data(), y.data(), total, state.data());
  // Backward pass on the reversed output.
  for (std::size_t i = 0; i < total; ++i) ext[i] = y[total - 1 - i];
  for (std::size_t k = 0; k < zi.size(); ++k) state[k] = zi[k] * ext[0];
  lfilter(filter, ext.data(), y.data(), total, state.data());
  for (std::size_t i = 0; i < count; ++i) output[i] = y[total - 1 - padlen - i];
}

void filtfilt_lanes(const IirFilter& filter, double* rows, std::size_t count, std::size_t padlen) {
  constexpr std::size_t L = kFilterLanes;
  assert(filter.a.size() == filter.b.size() && filter.a.size() >= 2 && filter.a.size() <= 13 &&
         filter.a[0] == 1.0);
  assert(count > padlen);
  const std::size_t n = filter.b.size();
  const std::size_t total = count + 2 * padlen;
  // Odd extension at both ends (filtfilt's padding).
  const double* first = rows + padlen * L;
  const double* last = rows + (padlen + count - 1) * L;
  for (std::size_t i = 0; i < padlen; ++i) {
    double* head = rows + i * L;
    const double* head_src = rows + (2 * padlen - i) * L;
    double* tail = rows + (padlen + count + i) * L;
    const double* tail_src = rows + (padlen + count - 2 - i) * L;
    for (std::size_t j = 0; j < L; ++j) {
      head[j] = 2.0 * first[j] - head_src[j];
      tail[j] = 2.0 * last[j] - tail_src[j];
    }
  }
  double zi[12];
  lfilter_zi_into(filter.a.data(), filter.b.data(), n, zi);  // a[0] == 1: already normalised
  const LanesFn run = lanes_for(n, std::make_index_sequence<12>{});
  double state[12][L];
  for (std::size_t k = 0; k + 1 < n; ++k)
    for (std::size_t j = 0; j < L; ++j) state[k][j] = zi[k] * rows[j];
  run(filter.b.data(), filter.a.data(), rows, total, false, state);
  for (std::size_t k = 0; k + 1 < n; ++k)
    for (std::size_t j = 0; j < L; ++j) state[k][j] = zi[k] * rows[(total - 1) * L + j];
  run(filter.b.data(), filter.a.data(), rows, total, true, state);
}

FilterStats filtfilt_with_gaps(const IirFilter& filter, double* values, std::size_t count,
                               std::size_t stride) {
  assert(stride >= 1);
  const std::size_t padlen = default_padlen(filter);
  std::vector<double> run;
  return for_each_valid_run(values, count, stride, padlen, run, [&](double* x, std::size_t length) {
    if (length > 1) filtfilt(filter, x, x, length, length > padlen ? padlen : length - 1);
  });
}

bool lowpass_take(Take& take, int order, double cutoff_hz, FilterStats* stats, std::string* error) {
  IirFilter filter;
  if (!design_butterworth_lowpass(order, cutoff_hz, take.data_rate_hz, filter, error)) return false;
  FilterStats total;
  const std::size_t markers = take.marker_count();
  for (std::size_t c = 0; c < markers * 3; ++c) {
    const FilterStats s =
        filtfilt_with_gaps(filter, take.positions.data() + c, take.frame_count(), markers * 3);
    total.runs_filtered += s.runs_filtered;
    total.runs_short_padding += s.runs_short_padding;
    total.samples_filtered += s.samples_filtered;
  }
  if (stats) *stats = total;
  return true;
}

}  // namespace romface::tools
