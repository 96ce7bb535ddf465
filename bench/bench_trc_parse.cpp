// TRC parse throughput, in memory (no I/O): a synthetic facial take formatted like a real one
// (37 markers, 6 decimals, some blank and NaN samples), at 5747 frames (~7 MB) and 10x that.
// Target >= 500 MB/s in Release (pandas read_csv: ~220 MB/s here; std::from_chars: ~620 MB/s).
#include <benchmark/benchmark.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "parallel.h"
#include "trc.h"

namespace {

std::string make_take(std::size_t frames, std::size_t markers) {
  std::string text;
  text.reserve(frames * (16 + markers * 3 * 12) + 4096);
  text += "PathFileType\t4\t(X/Y/Z)\tsynthetic.trc\n";
  text += "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames\n";
  text += "120.00\t120.00\t" + std::to_string(frames) + "\t" + std::to_string(markers) + "\tmm\t120.00\t1\t" +
          std::to_string(frames) + "\n";
  text += "Frame#\tTime";
  for (std::size_t m = 0; m < markers; ++m) text += "\tMarker" + std::to_string(m + 1) + "\t\t";
  text += "\n\t";
  for (std::size_t m = 0; m < markers; ++m) {
    const std::string i = std::to_string(m + 1);
    text += "\tX" + i + "\tY" + i + "\tZ" + i;
  }
  text += "\n\n";
  std::uint64_t state = 0x243F6A8885A308D3ull;
  char buffer[64];
  for (std::size_t f = 0; f < frames; ++f) {
    std::snprintf(buffer, sizeof buffer, "%zu\t%.6f", f + 1, static_cast<double>(f) / 120.0);
    text += buffer;
    for (std::size_t c = 0; c < markers * 3; ++c) {
      state = state * 6364136223846793005ull + 1442695040888963407ull;
      const unsigned r = static_cast<unsigned>(state >> 33);
      text += '\t';
      if (r % 500 == 0) continue;  // ~0.2% blank (missing)
      if (r % 997 == 1) {
        text += "NaN";
        continue;
      }
      // Facial-capture magnitudes in mm: -200 .. 900 with 6 decimals.
      const double v = -200.0 + static_cast<double>(r % 1100000000u) * 1e-6;
      std::snprintf(buffer, sizeof buffer, "%.6f", v);
      text += buffer;
    }
    text += '\n';
  }
  return text;
}

// reuse_take: parse into the same Take every time (its buffers are kept: steady state, the
// number to compare with other parsers). fresh_take: a new Take per parse, so the figure also
// pays for allocating and first-touching the position array (page faults).
void parse(benchmark::State& state, bool reuse_take) {
  const std::size_t frames = static_cast<std::size_t>(state.range(0));
  const std::string text = make_take(frames, 37);
  romface::tools::Take kept;
  romface::tools::TakeError error;
  romface::tools::Parallel pool(static_cast<unsigned>(state.range(1)));
  romface::tools::Parallel* parallel = state.range(1) > 1 ? &pool : nullptr;
  std::size_t frames_read = 0;
  for (auto _ : state) {
    romface::tools::Take fresh;
    romface::tools::Take& take = reuse_take ? kept : fresh;
    if (!romface::tools::parse_trc(text, "synthetic.trc", take, error, parallel)) {
      state.SkipWithError(error.to_string().c_str());
      break;
    }
    benchmark::DoNotOptimize(take.positions.data());
    benchmark::ClobberMemory();
    frames_read = take.frame_count();
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(text.size()));
  state.counters["MB"] = static_cast<double>(text.size()) / 1e6;
  state.counters["frames"] = static_cast<double>(frames_read);
}

// The file path (load_trc, what the tools call): the same text from a file (in the page cache
// after the first run) into a new Take per load, as a process does once.
void load_trc_file(benchmark::State& state) {
  const std::size_t frames = static_cast<std::size_t>(state.range(0));
  const std::string text = make_take(frames, 37);
  char path[] = "/tmp/bench_trc_parse.XXXXXX";
  const int fd = mkstemp(path);
  std::FILE* f = fd >= 0 ? fdopen(fd, "wb") : nullptr;
  if (!f || std::fwrite(text.data(), 1, text.size(), f) != text.size() || std::fclose(f) != 0) {
    state.SkipWithError("cannot write the temporary take");
    return;
  }
  romface::tools::TakeError error;
  romface::tools::Parallel pool(static_cast<unsigned>(state.range(1)));
  romface::tools::Parallel* parallel = state.range(1) > 1 ? &pool : nullptr;
  for (auto _ : state) {
    romface::tools::Take take;
    if (!romface::tools::load_trc(path, take, error, parallel)) {
      state.SkipWithError(error.to_string().c_str());
      break;
    }
    benchmark::DoNotOptimize(take.positions.data());
    benchmark::ClobberMemory();
  }
  std::remove(path);
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(text.size()));
  state.counters["MB"] = static_cast<double>(text.size()) / 1e6;
}

void parse_trc_reuse_take(benchmark::State& state) { parse(state, true); }
void parse_trc_fresh_take(benchmark::State& state) { parse(state, false); }

}  // namespace

// Arguments: frames, threads (1: no pool).
BENCHMARK(parse_trc_reuse_take)
    ->ArgNames({"frames", "threads"})
    ->ArgsProduct({{5747, 57470}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(load_trc_file)
    ->ArgNames({"frames", "threads"})
    ->ArgsProduct({{5747, 57470}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(parse_trc_fresh_take)
    ->ArgNames({"frames", "threads"})
    ->ArgsProduct({{5747, 57470}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

BENCHMARK_MAIN();
