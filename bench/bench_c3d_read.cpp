// C3D read throughput, in memory (no I/O): a generated 57,470-frame x 41-point take (16 minutes
// at 60 Hz, a long facial session), float and int16 storage, Intel and MIPS byte order, parsed
// into a reused Take. Bytes/s counts the whole file. Targets: float >= 2 GB/s, int16 >= 1 GB/s.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "c3d.h"
#include "c3d_builder.h"

namespace {

std::vector<unsigned char> make_file(bool float_storage, bool big_endian) {
  romface_test::C3dBuilder b;
  b.points = 41;
  b.frames = 57470;
  b.rate = 60.0f;
  b.float_storage = float_storage;
  b.big_endian = big_endian;
  b.scale = 0.01f;
  b.trial_fields = false;
  b.sample = [](std::size_t f, std::size_t p, float out[4]) {
    // Facial magnitudes in mm around a head 1.6 m up; ~0.3% of samples missing.
    out[0] = 30.0f * std::sin(0.01f * float(f) + float(p));
    out[1] = 1600.0f + 40.0f * std::cos(0.013f * float(f) + float(p));
    out[2] = 80.0f + float(p);
    out[3] = ((f * 41 + p) % 331 == 0) ? -1.0f : 0.5f;
  };
  return b.build();
}

void read(benchmark::State& state, bool float_storage, bool big_endian) {
  const std::vector<unsigned char> bytes = make_file(float_storage, big_endian);
  romface::tools::Take take;
  romface::tools::TakeError error;
  for (auto _ : state) {
    if (!romface::tools::parse_c3d(bytes.data(), bytes.size(), "bench.c3d", take, error)) {
      state.SkipWithError(error.to_string().c_str());
      return;
    }
    benchmark::DoNotOptimize(take.positions.data());
    benchmark::ClobberMemory();
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(bytes.size()));
  state.counters["MB"] = double(bytes.size()) / 1e6;
  state.counters["ns/point"] = benchmark::Counter(
      double(take.frame_count() * take.marker_count()) * double(state.iterations()),
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void c3d_float_intel(benchmark::State& state) { read(state, true, false); }
void c3d_int16_intel(benchmark::State& state) { read(state, false, false); }
void c3d_float_mips(benchmark::State& state) { read(state, true, true); }
void c3d_int16_mips(benchmark::State& state) { read(state, false, true); }

}  // namespace

BENCHMARK(c3d_float_intel)->Unit(benchmark::kMillisecond)->MinTime(1.0)->UseRealTime();
BENCHMARK(c3d_int16_intel)->Unit(benchmark::kMillisecond)->MinTime(1.0)->UseRealTime();
BENCHMARK(c3d_float_mips)->Unit(benchmark::kMillisecond)->MinTime(1.0)->UseRealTime();
BENCHMARK(c3d_int16_mips)->Unit(benchmark::kMillisecond)->MinTime(1.0)->UseRealTime();
BENCHMARK_MAIN();
