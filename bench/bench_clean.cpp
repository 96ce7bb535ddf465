// The cleaning pipeline in process (what `romface clean` + `romface profile` do after parsing) on
// a thesis-sized take: 5747 frames x 37 FaceRobot markers at 120 Hz, mm, with rigid head motion,
// expressions, a rotating jaw, noise and a few gaps. Also the take generator bench_tools.sh uses:
//   bench_clean generate --frames 5747 --out take.trc
// Stages: gap fill (max 10), the low-pass at 10 Hz order 4 (adaptive, the default; and the plain
// Butterworth), stabilisation (8 stable markers, the
// runtime's fit), rigid jaw removal, profile (percentile 0.5).
#include <benchmark/benchmark.h>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "clean.h"
#include "parallel.h"
#include "trc.h"

namespace {

struct Layout {
  const char* name;
  double x, y, z;
};

// tests/data/fixtures/facerobot.profile.json's rests (head frame: mm, y up, face toward +z).
const Layout kLayout[] = {
    {"LEar", 74.83, 0.12, -10.39},        {"REar", -74.57, 0.14, -10.20},
    {"RBHD", -54.88, 59.93, -80.12},      {"LBHD", 54.99, 60.16, -80.18},
    {"LForehead", 30.09, 62.25, 86.42},   {"RForehead", -30.25, 61.65, 85.56},
    {"NoseBridge", 0.29, 30.27, 94.62},   {"REyebrowMid", -23.81, 43.06, 91.85},
    {"REyebrowEnd", -46.28, 38.45, 80.41}, {"ROrbitalUpper", -33.43, 31.42, 87.63},
    {"LEyebrowEnd", 45.93, 37.78, 80.22}, {"LOrbitalUpper", 32.63, 31.36, 88.36},
    {"LEyebrowMid", 24.05, 43.09, 92.09}, {"LOrbitalLower", 35.85, 5.14, 84.95},
    {"LEyelidLower", 32.02, 18.02, 89.86}, {"LEyelidUpper", 31.69, 25.70, 90.65},
    {"ROrbitalLower", -36.48, 5.16, 84.99}, {"REyelidLower", -32.45, 18.26, 90.39},
    {"REyelidUpper", -32.04, 25.98, 91.36}, {"LNostrilBulge", 14.14, -4.99, 99.58},
    {"RNostrilBulge", -13.70, -4.96, 99.75}, {"LNostrilBase", 7.84, -13.92, 100.94},
    {"NoseTip", 0.18, -4.93, 112.25},     {"RNostrilBase", -8.31, -14.30, 101.12},
    {"LLipUpperBend", 12.21, -28.37, 97.88}, {"LLipLowerBend", 11.53, -42.76, 95.69},
    {"LPuffer", 39.91, -29.72, 80.05},    {"LMouthCorner", 25.47, -36.33, 90.39},
    {"Chin", -0.21, -70.10, 90.10},       {"LJawEnd", 60.42, -41.63, 20.07},
    {"RLipLowerBend", -12.35, -43.02, 95.97}, {"LipLower", 0.12, -45.24, 97.50},
    {"RPuffer", -40.13, -29.53, 80.44},   {"RMouthCorner", -24.61, -36.21, 90.49},
    {"LipUpper", -0.23, -25.61, 100.11},  {"RLipUpperBend", -12.01, -27.58, 98.16},
    {"RJawEnd", -60.40, -42.37, 19.78}};
constexpr std::size_t kMarkers = sizeof kLayout / sizeof kLayout[0];

struct Rng {
  std::uint64_t state;
  double uniform() {  // [0, 1)
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return double(state >> 11) * (1.0 / 9007199254740992.0);
  }
  double normal() {
    const double u = uniform() + 1e-300, v = uniform();
    return std::sqrt(-2 * std::log(u)) * std::cos(6.283185307179586 * v);
  }
};

void rotate(const double r[3][3], const double in[3], double out[3]) {
  for (int i = 0; i < 3; ++i) out[i] = r[i][0] * in[0] + r[i][1] * in[1] + r[i][2] * in[2];
}

void axis_angle(const double a[3], double angle, double r[3][3]) {
  const double c = std::cos(angle), s = std::sin(angle), t = 1 - c;
  const double x = a[0], y = a[1], z = a[2];
  const double m[3][3] = {{t * x * x + c, t * x * y - s * z, t * x * z + s * y},
                          {t * x * y + s * z, t * y * y + c, t * y * z - s * x},
                          {t * x * z - s * y, t * y * z + s * x, t * z * z + c}};
  std::memcpy(r, m, sizeof m);
}

void multiply(const double a[3][3], const double b[3][3], double out[3][3]) {
  double m[3][3] = {};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) m[i][j] += a[i][k] * b[k][j];
  std::memcpy(out, m, sizeof m);
}

bool is_stable(std::size_t m) { return m <= 6 || m == 22; }
bool is_lower_lip(std::size_t m) { return m == 25 || m == 30 || m == 31; }

// A thesis-like take as TRC text: head motion (+-20 deg yaw, +-10 pitch, +-5 roll, +-50 mm),
// six smooth expression activations, a jaw opening up to 20 degrees about the hinge through the
// jaw ends (carrying chin and lower lip), 0.1 mm noise, 12 gaps of 1..10 frames (one on a stable
// marker) and one of 40 frames.
std::string make_take_text(std::size_t frames, std::uint64_t seed = 1234) {
  Rng rng{seed};
  const double pi = 3.14159265358979323846, rate = 120.0;
  auto smooth = [&](std::size_t terms, double f_lo, double f_hi, std::vector<double>& out) {
    std::vector<double> freq(terms), amp(terms), phase(terms);
    for (std::size_t i = 0; i < terms; ++i) {
      freq[i] = f_lo + (f_hi - f_lo) * rng.uniform();
      amp[i] = 0.3 + 0.7 * rng.uniform();
      phase[i] = 2 * pi * rng.uniform();
    }
    out.assign(frames, 0.0);
    for (std::size_t f = 0; f < frames; ++f)
      for (std::size_t i = 0; i < terms; ++i)
        out[f] += amp[i] * std::sin(2 * pi * freq[i] * double(f) / rate + phase[i]) / double(terms);
  };
  std::vector<double> yaw, pitch, roll, tx, ty, tz, jaw;
  smooth(3, 0.03, 0.4, yaw);
  smooth(3, 0.03, 0.4, pitch);
  smooth(3, 0.03, 0.4, roll);
  smooth(3, 0.02, 0.3, tx);
  smooth(3, 0.02, 0.3, ty);
  smooth(3, 0.02, 0.3, tz);
  smooth(4, 0.2, 1.5, jaw);
  const std::size_t activations = 6;
  std::vector<std::vector<double>> act(activations);
  std::vector<double> basis(activations * kMarkers * 3);
  for (std::size_t a = 0; a < activations; ++a) {
    smooth(4, 0.1, 2.5, act[a]);
    for (std::size_t m = 0; m < kMarkers; ++m) {
      const double size = 1.0 + 4.0 * rng.uniform();
      for (std::size_t k = 0; k < 3; ++k)
        basis[(a * kMarkers + m) * 3 + k] = is_stable(m) ? 0.0 : size * rng.normal();
    }
  }
  const double* right_jaw = &kLayout[36].x;
  double hinge[3] = {kLayout[29].x - right_jaw[0], kLayout[29].y - right_jaw[1], kLayout[29].z - right_jaw[2]};
  const double hinge_length = std::sqrt(hinge[0] * hinge[0] + hinge[1] * hinge[1] + hinge[2] * hinge[2]);
  for (double& h : hinge) h /= hinge_length;
  std::vector<double> positions(frames * kMarkers * 3);
  for (std::size_t f = 0; f < frames; ++f) {
    double ry[3][3], rx[3][3], rz[3][3], head[3][3], jaw_rotation[3][3];
    const double y_axis[3] = {0, 1, 0}, x_axis[3] = {1, 0, 0}, z_axis[3] = {0, 0, 1};
    axis_angle(y_axis, 20 * pi / 180 * yaw[f], ry);
    axis_angle(x_axis, 10 * pi / 180 * pitch[f], rx);
    axis_angle(z_axis, 5 * pi / 180 * roll[f], rz);
    multiply(ry, rx, head);
    multiply(head, rz, head);
    axis_angle(hinge, 20 * pi / 180 * std::max(0.0, jaw[f]), jaw_rotation);
    const double translation[3] = {50 * tx[f], 1600 + 20 * ty[f], 50 * tz[f]};
    for (std::size_t m = 0; m < kMarkers; ++m) {
      double local[3] = {kLayout[m].x, kLayout[m].y, kLayout[m].z};
      for (std::size_t a = 0; a < activations; ++a)
        for (std::size_t k = 0; k < 3; ++k)
          local[k] += 0.5 * (1 + act[a][f]) * basis[(a * kMarkers + m) * 3 + k];
      if (m == 28 || is_lower_lip(m)) {  // chin and lower lip ride on the jaw
        double offset[3] = {local[0] - right_jaw[0], local[1] - right_jaw[1], local[2] - right_jaw[2]};
        rotate(jaw_rotation, offset, local);
        for (std::size_t k = 0; k < 3; ++k) local[k] += right_jaw[k];
      }
      double world[3];
      rotate(head, local, world);
      for (std::size_t k = 0; k < 3; ++k)
        positions[(f * kMarkers + m) * 3 + k] = world[k] + translation[k] + 0.1 * rng.normal();
    }
  }
  auto blank = [&](std::size_t m, std::size_t start, std::size_t length) {
    for (std::size_t f = start; f < start + length && f < frames; ++f)
      for (std::size_t k = 0; k < 3; ++k) positions[(f * kMarkers + m) * 3 + k] = NAN;
  };
  for (int g = 0; g < 12; ++g) {
    const std::size_t m = g == 0 ? std::size_t(rng.uniform() * 7) : 7 + std::size_t(rng.uniform() * 30);
    const std::size_t length = 1 + std::size_t(rng.uniform() * 10);
    blank(m, 30 + std::size_t(rng.uniform() * double(frames - 80)), length);
  }
  blank(26, frames / 2, 40);

  std::string text;
  text.reserve(frames * (16 + kMarkers * 3 * 11) + 4096);
  text += "PathFileType\t4\t(X/Y/Z)\tbench_take.trc\n";
  text += "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames\n";
  text += "120.00\t120.00\t" + std::to_string(frames) + "\t" + std::to_string(kMarkers) + "\tmm\t120.00\t1\t" +
          std::to_string(frames) + "\n";
  text += "Frame#\tTime";
  for (const Layout& l : kLayout) text += std::string("\tFaceRobot_") + l.name + "\t\t";
  text += "\n\t";
  for (std::size_t m = 1; m <= kMarkers; ++m) {
    const std::string i = std::to_string(m);
    text += "\tX" + i + "\tY" + i + "\tZ" + i;
  }
  text += "\n\n";
  char buffer[64];
  for (std::size_t f = 0; f < frames; ++f) {
    text += std::to_string(f + 1);
    text += '\t';
    auto r = std::to_chars(buffer, buffer + sizeof buffer, double(f) / rate, std::chars_format::fixed, 5);
    text.append(buffer, r.ptr);
    for (std::size_t c = 0; c < kMarkers * 3; ++c) {
      text += '\t';
      const double v = positions[f * kMarkers * 3 + c];
      if (std::isnan(v)) continue;
      r = std::to_chars(buffer, buffer + sizeof buffer, v, std::chars_format::fixed, 5);
      text.append(buffer, r.ptr);
    }
    text += '\n';
  }
  return text;
}

romface::tools::CleanSettings bench_settings() {
  romface::tools::CleanSettings s;
  s.max_gap = 10;
  s.cutoff_hz = 10;
  s.order = 4;
  for (std::size_t m = 0; m < kMarkers; ++m)
    if (is_stable(m)) s.stable.push_back(std::string("FaceRobot_") + kLayout[m].name);
  s.jaw = {"FaceRobot_Chin", "FaceRobot_LJawEnd", "FaceRobot_RJawEnd"};
  s.lower_lip = {"FaceRobot_LipLower", "FaceRobot_LLipLowerBend", "FaceRobot_RLipLowerBend"};
  s.rest = {0, 9};
  return s;
}

// Stage by stage on a parsed take (parsing has its own benchmark: bench_trc_parse).
void clean_and_profile(benchmark::State& state) {
  const std::string text = make_take_text(static_cast<std::size_t>(state.range(0)));
  romface::tools::Take parsed;
  romface::tools::TakeError trc_error;
  if (!romface::tools::parse_trc(text, "bench.trc", parsed, trc_error)) {
    state.SkipWithError(trc_error.to_string().c_str());
    return;
  }
  romface::tools::CleanSettings settings = bench_settings();
  if (state.range(2) == 0) settings.filter = romface::tools::FilterType::butterworth;
  const romface::tools::RangeChoice range{true, 0.5};
  romface::tools::Parallel pool(static_cast<unsigned>(state.range(1)));
  romface::tools::Parallel* parallel = state.range(1) > 1 ? &pool : nullptr;
  romface::tools::Take take;
  for (auto _ : state) {
    take = parsed;  // into the same buffers: what a long-running tool pays, not first-touch
    romface::tools::CleanReport report;
    std::string error;
    nlohmann::json preparation;
    nlohmann::ordered_json profile;
    const bool ok = romface::tools::clean_signal(take, settings, report, error, parallel) &&
                    romface::tools::preparation_profile(take, settings, preparation, error) &&
                    romface::tools::prepare_take(take, preparation, report, error, {}, parallel) &&
                    romface::tools::build_profile({&take}, {"bench.trc"}, settings, preparation,
                                                  range, profile, error, nullptr, parallel);
    if (!ok) {
      state.SkipWithError(error.c_str());
      return;
    }
    benchmark::DoNotOptimize(profile);
  }
}

void stage(benchmark::State& state, int which) {
  const std::string text = make_take_text(5747);
  romface::tools::Take parsed;
  romface::tools::TakeError trc_error;
  romface::tools::parse_trc(text, "bench.trc", parsed, trc_error);
  romface::tools::CleanSettings settings = bench_settings();
  romface::tools::CleanReport report;
  std::string error;
  romface::tools::Take signal = parsed;
  romface::tools::clean_signal(signal, settings, report, error);
  // The filter stages start from the take gap filled (no low-pass), as the pipeline's filter
  // sees it: the axes whole after the fill go through the lanes, the few with a gap too long to
  // fill (3 of 111 here) run by run on their own.
  romface::tools::Take filled = parsed;
  romface::tools::CleanSettings fill_only = settings;
  fill_only.cutoff_hz = 0;
  romface::tools::clean_signal(filled, fill_only, report, error);
  nlohmann::json preparation;
  romface::tools::preparation_profile(signal, settings, preparation, error);
  for (auto _ : state) {
    state.PauseTiming();
    romface::tools::Take take = which == 0 ? parsed : which == 1 || which == 4 ? filled : signal;
    romface::tools::CleanSettings s = settings;
    if (which == 0) s.cutoff_hz = 0;
    if (which == 1 || which == 4) s.max_gap = 0;
    if (which == 4) s.filter = romface::tools::FilterType::butterworth;
    state.ResumeTiming();
    if (which <= 1 || which == 4) romface::tools::clean_signal(take, s, report, error);
    if (which == 2) romface::tools::prepare_take(take, preparation, report, error);
    if (which == 3) {
      nlohmann::ordered_json profile;
      romface::tools::build_profile({&take}, {"bench.trc"}, s, preparation, {true, 0.5}, profile, error);
      benchmark::DoNotOptimize(profile);
    }
    benchmark::DoNotOptimize(take.positions.data());
  }
}

void stage_gap_fill(benchmark::State& state) { stage(state, 0); }
void stage_filter(benchmark::State& state) { stage(state, 1); }
void stage_filter_butterworth(benchmark::State& state) { stage(state, 4); }
void stage_stabilise_and_jaw(benchmark::State& state) { stage(state, 2); }
void stage_profile_percentile(benchmark::State& state) { stage(state, 3); }

}  // namespace

BENCHMARK(clean_and_profile)
    ->ArgNames({"frames", "threads", "adaptive"})
    ->Args({5747, 1, 0})
    ->Args({5747, 1, 1})
    ->Args({5747, 2, 0})
    ->Args({5747, 2, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(stage_gap_fill)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(stage_filter)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(stage_filter_butterworth)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(stage_stabilise_and_jaw)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(stage_profile_percentile)->Unit(benchmark::kMillisecond)->UseRealTime();

// `loop SOURCE.trc --frames N --out OUT.trc`: SOURCE played forwards and backwards until N
// frames (a real take stretched to a benchmark length, with its markers and rate).
int loop_take(int argc, char** argv) {
  std::size_t frames = 5747;
  const char* source = argc >= 3 ? argv[2] : nullptr;
  const char* out = nullptr;
  for (int i = 3; i + 1 < argc; i += 2) {
    if (std::strcmp(argv[i], "--frames") == 0) frames = std::strtoul(argv[i + 1], nullptr, 10);
    else if (std::strcmp(argv[i], "--out") == 0) out = argv[i + 1];
  }
  if (!source || !out || frames < 1) {
    std::fprintf(stderr, "usage: %s loop SOURCE.trc --frames N --out OUT.trc\n", argv[0]);
    return 2;
  }
  romface::tools::Take raw, big;
  romface::tools::TakeError error;
  if (!romface::tools::load_trc(source, raw, error) || raw.frame_count() == 0) {
    std::fprintf(stderr, "%s\n", error.to_string().c_str());
    return 1;
  }
  big = raw;
  big.resize(frames, raw.marker_count());
  big.marker_names = raw.marker_names;
  const std::size_t n = raw.frame_count(), columns = raw.marker_count() * 3;
  for (std::size_t f = 0; f < frames; ++f) {
    const std::size_t cycle = n > 1 ? f % (2 * n) : 0;
    const std::size_t from = cycle < n ? cycle : 2 * n - 1 - cycle;
    big.frame_numbers[f] = long(f + 1);
    big.times[f] = double(f) / raw.data_rate_hz;
    std::copy(raw.positions.begin() + std::ptrdiff_t(from * columns),
              raw.positions.begin() + std::ptrdiff_t((from + 1) * columns),
              big.positions.begin() + std::ptrdiff_t(f * columns));
  }
  big.orig_num_frames = long(frames);
  if (!romface::tools::save_trc(out, big, error)) {
    std::fprintf(stderr, "%s\n", error.to_string().c_str());
    return 1;
  }
  return 0;
}

int main(int argc, char** argv) {
  if (argc >= 2 && std::strcmp(argv[1], "loop") == 0) return loop_take(argc, argv);
  if (argc >= 2 && std::strcmp(argv[1], "generate") == 0) {
    std::size_t frames = 5747;
    const char* out = nullptr;
    for (int i = 2; i + 1 < argc; i += 2) {
      if (std::strcmp(argv[i], "--frames") == 0) frames = std::strtoul(argv[i + 1], nullptr, 10);
      else if (std::strcmp(argv[i], "--out") == 0) out = argv[i + 1];
    }
    if (!out || frames < 100) {
      std::fprintf(stderr, "usage: %s generate --frames N (>= 100) --out TAKE.trc\n", argv[0]);
      return 2;
    }
    const std::string text = make_take_text(frames);
    std::FILE* f = std::fopen(out, "wb");
    if (!f || std::fwrite(text.data(), 1, text.size(), f) != text.size() || std::fclose(f) != 0) {
      std::fprintf(stderr, "%s: cannot write\n", out);
      return 1;
    }
    return 0;
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
