// Butterworth design and filtfilt against tests/data/reference/butterworth_filtfilt.json
// (scipy.signal.butter + filtfilt with default odd padding). Metrics: max |b - b_ref|, max |a -
// a_ref| (<= 1e-12), max |y - y_ref| over the series (<= 1e-6).
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "butterworth.h"

using romface::tools::FilterStats;
using romface::tools::IirFilter;

namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();

nlohmann::json load_reference() {
  std::ifstream in(std::string(ROMFACE_TEST_DATA_DIR) + "/reference/butterworth_filtfilt.json");
  REQUIRE(in.good());
  return nlohmann::json::parse(in);
}

IirFilter design(int order, double cutoff, double rate) {
  IirFilter f;
  std::string error;
  const bool ok = romface::tools::design_butterworth_lowpass(order, cutoff, rate, f, &error);
  INFO(error);
  REQUIRE(ok);
  return f;
}

double max_abs_diff(const std::vector<double>& x, const std::vector<double>& y) {
  REQUIRE(x.size() == y.size());
  double m = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) m = std::max(m, std::abs(x[i] - y[i]));
  return m;
}

}  // namespace

TEST_CASE("design matches scipy.signal.butter to 1e-12") {
  const nlohmann::json reference = load_reference();
  REQUIRE(reference["cases"].size() == 4);
  for (const auto& c : reference["cases"]) {
    const std::string name = c["name"];
    INFO("case " << name);
    const IirFilter f = design(c["order"], c["cutoff_hz"], c["rate_hz"]);
    const std::vector<double> b = c["b"], a = c["a"];
    const double eb = max_abs_diff(f.b, b), ea = max_abs_diff(f.a, a);
    std::printf("butter  %-24s max |db| = %.3g  max |da| = %.3g\n", name.c_str(), eb, ea);
    CHECK(eb <= 1e-12);
    CHECK(ea <= 1e-12);
  }
}

TEST_CASE("filtfilt matches scipy.signal.filtfilt to 1e-6") {
  const nlohmann::json reference = load_reference();
  for (const auto& c : reference["cases"]) {
    const std::string name = c["name"];
    INFO("case " << name);
    const IirFilter f = design(c["order"], c["cutoff_hz"], c["rate_hz"]);
    const std::vector<double> input = c["input"], expected = c["output"];
    std::vector<double> output(input.size());
    REQUIRE(input.size() > romface::tools::default_padlen(f));
    romface::tools::filtfilt(f, input.data(), output.data(), input.size(), romface::tools::default_padlen(f));
    const double e = max_abs_diff(output, expected);
    // The same through the NaN-aware path (one run, default padding).
    std::vector<double> in_place = input;
    const FilterStats stats = romface::tools::filtfilt_with_gaps(f, in_place.data(), in_place.size(), 1);
    CHECK(stats.runs_filtered == 1);
    CHECK(stats.runs_short_padding == 0);
    CHECK(max_abs_diff(in_place, output) == 0.0);
    std::printf("filtfilt %-23s n = %3zu  max |error| = %.3g\n", name.c_str(), input.size(), e);
    CHECK(e <= 1e-6);
  }
}

TEST_CASE("lfilter_zi is the step steady state") {
  const IirFilter f = design(4, 6.0, 120.0);
  const std::vector<double> zi = romface::tools::lfilter_zi(f);
  REQUIRE(zi.size() == 4);
  // One DF2T step with input 1 from state zi must return output 1 and state zi.
  const double y = f.b[0] + zi[0];
  CHECK(y == Approx(1.0).margin(1e-12));
  for (std::size_t k = 0; k + 1 < zi.size(); ++k) {
    CHECK(f.b[k + 1] + zi[k + 1] - f.a[k + 1] * y == Approx(zi[k]).margin(1e-12));
  }
}

TEST_CASE("missing samples: each valid run is filtered on its own, NaNs stay") {
  const nlohmann::json reference = load_reference();
  const auto& c = reference["cases"][0];  // 600 samples, order 4, padlen 15
  const IirFilter f = design(c["order"], c["cutoff_hz"], c["rate_hz"]);
  const std::size_t padlen = romface::tools::default_padlen(f);
  REQUIRE(padlen == 15);
  const std::vector<double> input = c["input"];
  std::vector<double> values = input;
  // Runs: [0, 200) long, hole [200, 203), [203, 213) short (10 <= 15), hole [213, 214),
  // [214, 215) one sample, hole [215, 220), [220, 600) long.
  for (std::size_t i : {200u, 201u, 202u, 213u, 215u, 216u, 217u, 218u, 219u}) values[i] = kNaN;
  const FilterStats stats = romface::tools::filtfilt_with_gaps(f, values.data(), values.size(), 1);
  CHECK(stats.runs_filtered == 2);
  CHECK(stats.runs_short_padding == 2);
  CHECK(stats.samples_filtered == 600 - 9);

  auto run_alone = [&](std::size_t begin, std::size_t end, std::size_t pad) {
    std::vector<double> run(input.begin() + static_cast<std::ptrdiff_t>(begin),
                            input.begin() + static_cast<std::ptrdiff_t>(end));
    romface::tools::filtfilt(f, run.data(), run.data(), run.size(), pad);
    return run;
  };
  const std::vector<double> first = run_alone(0, 200, padlen);
  const std::vector<double> short_run = run_alone(203, 213, 9);  // padlen = L - 1
  const std::vector<double> last = run_alone(220, 600, padlen);
  for (std::size_t i = 0; i < 200; ++i) CHECK(values[i] == first[i]);
  for (std::size_t i = 203; i < 213; ++i) CHECK(values[i] == short_run[i - 203]);
  for (std::size_t i = 220; i < 600; ++i) CHECK(values[i] == last[i - 220]);
  CHECK(values[214] == input[214]);  // a lone sample is unchanged
  for (std::size_t i : {200u, 201u, 202u, 213u, 215u, 216u, 217u, 218u, 219u}) CHECK(std::isnan(values[i]));
  // The short run is really low-passed: its spread shrinks.
  double raw_var = 0, filtered_var = 0, raw_mean = 0, filtered_mean = 0;
  for (std::size_t i = 203; i < 213; ++i) raw_mean += input[i] / 10, filtered_mean += values[i] / 10;
  for (std::size_t i = 203; i < 213; ++i) {
    raw_var += (input[i] - raw_mean) * (input[i] - raw_mean);
    filtered_var += (values[i] - filtered_mean) * (values[i] - filtered_mean);
  }
  CHECK(filtered_var < raw_var);
}

TEST_CASE("lowpass_take filters each marker axis at the take's rate") {
  const nlohmann::json reference = load_reference();
  const auto& c = reference["cases"][1];  // 120 Hz, 12 Hz, order 2
  const std::vector<double> input = c["input"], expected = c["output"];
  romface::tools::Take take;
  take.marker_names = {"A", "B"};
  take.data_rate_hz = c["rate_hz"];
  take.frame_numbers.resize(input.size());
  take.times.resize(input.size());
  take.positions.assign(input.size() * 6, 5.0);
  for (std::size_t i = 0; i < input.size(); ++i) take.position(i, 1)[0] = input[i];
  take.position(3, 0)[2] = kNaN;
  FilterStats stats;
  std::string error;
  REQUIRE(romface::tools::lowpass_take(take, c["order"], c["cutoff_hz"], &stats, &error));
  CHECK(stats.runs_filtered == 6);  // 5 whole axes + the long part of A.Z
  CHECK(stats.runs_short_padding == 1);  // A.Z frames 0..2
  for (std::size_t i = 0; i < input.size(); ++i) CHECK(std::abs(take.position(i, 1)[0] - expected[i]) <= 1e-6);
  CHECK(std::isnan(take.position(3, 0)[2]));
  CHECK(take.position(100, 0)[1] == Approx(5.0).margin(1e-9));  // constant stays constant
}

TEST_CASE("invalid designs are rejected with a reason") {
  IirFilter f;
  std::string error;
  CHECK_FALSE(romface::tools::design_butterworth_lowpass(4, 60.0, 120.0, f, &error));
  CHECK_THAT(error, Catch::Contains("Nyquist"));
  CHECK_FALSE(romface::tools::design_butterworth_lowpass(4, 0.0, 120.0, f, &error));
  CHECK_FALSE(romface::tools::design_butterworth_lowpass(0, 6.0, 120.0, f, &error));
  CHECK_THAT(error, Catch::Contains("order"));
  CHECK_FALSE(romface::tools::design_butterworth_lowpass(4, 6.0, 0.0, f, nullptr));
  romface::tools::Take take;
  take.data_rate_hz = 10.0;
  CHECK_FALSE(romface::tools::lowpass_take(take, 4, 6.0, nullptr, &error));
}
