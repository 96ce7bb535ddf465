// Solve throughput: ns per bone-frame for 21 and 60 bones, positional and rotational, with and
// without live head stabilisation, with 1 and 1,000 solvers (cache-cold state), plus a bare C++
// loop doing the same positional ROM math as the baseline. Memory held by a rig and a solver.
//   build/bench/bench_solve --benchmark_min_time=0.2
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "bench_scene.h"
#include "romface/romface.h"

namespace {

using romface_bench::Scene;

void BM_Solve(benchmark::State& state) {
  const int bone_count = int(state.range(0));
  const bool rotational = state.range(1) != 0;
  const bool live = state.range(2) != 0;
  const int solver_count = int(state.range(3));
  Scene scene(bone_count, rotational, live, solver_count);
  std::vector<romface_transform> poses(scene.bones);
  const uint32_t flags = live ? ROMFACE_FRAME_RAW : ROMFACE_FRAME_CLEANED;
  size_t f = 0, s = 0;
  double time = 0.0;
  for (auto _ : state) {
    const std::vector<float>& markers = scene.frames[f++ & 63];
    romface_frame frame{markers.data(), scene.markers, time, flags};
    romface_solve(scene.solvers[s], &frame, poses.data(), poses.size());
    benchmark::DoNotOptimize(poses.data());
    if (++s == scene.solvers.size()) {
      s = 0;
      time += 1.0 / 120.0;
    }
  }
  state.counters["ns_per_bone_frame"] = benchmark::Counter(
      double(state.iterations()) * double(bone_count),
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["rig_bytes"] = double(romface_rig_memory_size(scene.rig));
  state.counters["solver_bytes"] = double(romface_solver_memory_size(scene.solvers[0]));
  state.SetLabel(std::string(rotational ? "rotational" : "positional") +
                 (live ? " live+stabilise" : " baked") + " solvers=" + std::to_string(solver_count));
}
// ns per bone-frame: the counter is in seconds per bone-frame (kInvert), shown scaled by
// Google Benchmark (e.g. "9.1ns").
BENCHMARK(BM_Solve)
    ->ArgNames({"bones", "rot", "live", "solvers"})
    ->Args({21, 0, 0, 1})->Args({60, 0, 0, 1})
    ->Args({21, 1, 0, 1})->Args({60, 1, 0, 1})
    ->Args({21, 0, 1, 1})->Args({60, 0, 1, 1})
    ->Args({21, 1, 1, 1})
    ->Args({21, 0, 0, 1000})->Args({60, 0, 0, 1000})->Args({21, 0, 1, 1000});

// Method solve (docs/method.md 4.9): every bone fitted at once to the attached markers (a face
// marker on skin its bone and the next one share), next to rom on the same scene and frames.
// Counters: ns per frame and per bone-frame, the fit's cost evaluations per frame.
void BM_SolveFit(benchmark::State& state) {
  const int bone_count = int(state.range(0));
  const int face_markers = int(state.range(1));
  const bool fit = state.range(2) != 0;
  Scene scene(bone_count, false, false, 1, face_markers, true);
  if (!fit) romface_solver_set_method(scene.solvers[0], ROMFACE_METHOD_ROM);
  std::vector<romface_transform> poses(scene.bones);
  size_t f = 0;
  double time = 0.0, evaluations = 0.0;
  for (auto _ : state) {
    const std::vector<float>& markers = scene.frames[f++ & 63];
    romface_frame frame{markers.data(), scene.markers, time, ROMFACE_FRAME_CLEANED};
    romface_solve(scene.solvers[0], &frame, poses.data(), poses.size());
    benchmark::DoNotOptimize(poses.data());
    romface_frame_info info{};
    romface_solver_frame_info(scene.solvers[0], &info);
    evaluations += double(info.fit_iterations);
    time += 1.0 / 120.0;
  }
  state.counters["ns_per_frame"] = benchmark::Counter(
      double(state.iterations()), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["ns_per_bone_frame"] = benchmark::Counter(
      double(state.iterations()) * double(bone_count),
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["evaluations"] = evaluations / double(state.iterations());
  state.counters["solver_bytes"] = double(romface_solver_memory_size(scene.solvers[0]));
  state.SetLabel(std::string(fit ? "solve" : "rom") + ", " + std::to_string(scene.markers) +
                 " markers");
}
BENCHMARK(BM_SolveFit)
    ->ArgNames({"bones", "face_markers", "solve"})
    ->Args({21, 33, 0})->Args({21, 33, 1})
    ->Args({60, 60, 0})->Args({60, 60, 1});

// The bare loop: the same positional rest-anchored ROM math (3 axes: pick slope, multiply, add,
// clamp, add to rest) over plain arrays, no API, no status, no dropout handling.
void BM_BareLoop(benchmark::State& state) {
  const size_t bones = size_t(state.range(0));
  struct Bone {
    float pivot[3], below[3], above[3], lo[3], hi[3], rest[3];
    uint32_t marker;
  };
  std::vector<Bone> rig(bones);
  std::mt19937 rng(2);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  for (size_t b = 0; b < bones; ++b)
    for (int k = 0; k < 3; ++k) {
      rig[b].pivot[k] = 10.0f * u(rng);
      rig[b].below[k] = 0.001f;
      rig[b].above[k] = 0.0012f;
      rig[b].lo[k] = -0.01f;
      rig[b].hi[k] = 0.01f;
      rig[b].rest[k] = 0.05f * u(rng);
      rig[b].marker = uint32_t(b);
    }
  std::vector<std::vector<float>> frames(64, std::vector<float>(3 * bones));
  for (auto& fr : frames)
    for (float& v : fr) v = 12.0f * u(rng);
  std::vector<romface_transform> poses(bones);
  size_t f = 0;
  for (auto _ : state) {
    const float* m = frames[f++ & 63].data();
    for (size_t b = 0; b < bones; ++b) {
      const Bone& bone = rig[b];
      romface_transform& pose = poses[b];
      for (int k = 0; k < 3; ++k) {
        const float x = m[3 * bone.marker + k] - bone.pivot[k];
        float v = x * (x < 0.0f ? bone.below[k] : bone.above[k]);
        v = v < bone.lo[k] ? bone.lo[k] : (v > bone.hi[k] ? bone.hi[k] : v);
        pose.translation[k] = bone.rest[k] + v;
      }
      pose.rotation[0] = pose.rotation[1] = pose.rotation[2] = 0.0f;
      pose.rotation[3] = 1.0f;
      pose.scale[0] = pose.scale[1] = pose.scale[2] = 1.0f;
    }
    benchmark::DoNotOptimize(poses.data());
  }
  state.counters["ns_per_bone_frame"] = benchmark::Counter(
      double(state.iterations()) * double(bones),
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_BareLoop)->ArgNames({"bones"})->Arg(21)->Arg(60);

}  // namespace

BENCHMARK_MAIN();
