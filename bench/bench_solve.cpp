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

#include "romface/romface.h"

namespace {

// A synthetic FaceRobot-sized face: 8 stable markers + one marker per bone (at least 37
// markers), bones under a head bone, local limits (positional) or one channel (rotational).
struct Scene {
  romface_profile* profile = nullptr;
  romface_mapping* mapping = nullptr;
  romface_rig* rig = nullptr;
  std::vector<romface_solver*> solvers;
  std::vector<std::vector<float>> frames;
  size_t bones = 0;
  size_t markers = 0;

  Scene(int bone_count, bool rotational, bool stabilise, int solver_count) {
    const int face = bone_count > 29 ? bone_count : 29;  // 8 stable + 29 face = 37 markers
    std::string p = R"({"format":"romface.profile","version":1,"units":"mm","rate_hz":120,"markers":[)";
    std::string stable = "[";
    std::vector<float> rest;
    for (int i = 0; i < 8 + face; ++i) {
      const float x = 70.0f * std::cos(float(i) * 0.9f), y = 60.0f * std::sin(float(i) * 1.3f),
                  z = 50.0f + float(i);
      rest.insert(rest.end(), {x, y, z});
      const float r = i < 8 ? 0.0f : 6.0f;
      char buf[256];
      std::snprintf(buf, sizeof buf,
                    R"(%s{"name":"m%d","rest":[%g,%g,%g],"min":[%g,%g,%g],"max":[%g,%g,%g]})",
                    i ? "," : "", i, double(x), double(y), double(z), double(x - r),
                    double(y - r), double(z - r), double(x + r), double(y + r), double(z + r));
      p += buf;
      if (i < 8) stable += std::string(i ? "," : "") + "\"m" + std::to_string(i) + "\"";
    }
    p += "],\"stabilisation\":{\"markers\":" + stable + "]}}";
    std::string m = R"({"format":"romface.mapping","version":1,"bones":[)";
    for (int b = 0; b < bone_count; ++b) {
      char buf[384];
      if (rotational)
        std::snprintf(buf, sizeof buf,
                      R"(%s{"bone":"b%d","drive":"rotation","marker":"m%d","rotation":[{"axis":"x","driver":"-y","min_deg":-5,"max_deg":25}]})",
                      b ? "," : "", b, 8 + b);
      else
        std::snprintf(buf, sizeof buf,
                      R"(%s{"bone":"b%d","marker":"m%d","limits":{"min":[-0.01,-0.01,-0.01],"max":[0.01,0.01,0.01]}})",
                      b ? "," : "", b, 8 + b);
      m += buf;
    }
    m += "]}";
    romface_error err{};
    if (romface_profile_load_memory(p.data(), p.size(), nullptr, &profile, &err) ||
        romface_mapping_load_memory(m.data(), m.size(), nullptr, &mapping, &err)) {
      std::fprintf(stderr, "bench set-up: %s\n", err.message);
      std::abort();
    }
    std::vector<std::string> names;
    std::vector<const char*> name_ptrs;
    std::vector<int32_t> parents;
    std::vector<romface_transform> rest_pose;
    names.push_back("head");
    parents.push_back(-1);
    for (int b = 0; b < bone_count; ++b) {
      names.push_back("b" + std::to_string(b));
      parents.push_back(0);
    }
    for (size_t i = 0; i < names.size(); ++i) {
      romface_transform t{{0.001f * float(i), 0.02f, 0.08f}, {0, 0, 0, 1}, {1, 1, 1}};
      rest_pose.push_back(t);
      name_ptrs.push_back(names[i].c_str());
    }
    const romface_skeleton_desc skeleton{names.size(), name_ptrs.data(), parents.data(),
                                         rest_pose.data()};
    if (romface_rig_create(profile, mapping, &skeleton, nullptr, &rig, &err)) {
      std::fprintf(stderr, "bench set-up: %s\n", err.message);
      std::abort();
    }
    romface_solver_desc desc = romface_default_solver_desc();
    desc.stabilise = stabilise ? 1 : 0;
    for (int s = 0; s < solver_count; ++s) {
      romface_solver* solver = nullptr;
      romface_solver_create(rig, &desc, &solver, &err);
      solvers.push_back(solver);
    }
    bones = romface_rig_bone_count(rig);
    markers = romface_rig_marker_count(rig);
    std::mt19937 rng(1);
    std::uniform_real_distribution<float> u(-7.0f, 7.0f);
    for (int f = 0; f < 64; ++f) {
      std::vector<float> frame = rest;
      for (size_t k = 24; k < frame.size(); ++k) frame[k] += u(rng);
      const float a = 0.01f * float(f);
      for (size_t k = 0; k + 2 < frame.size(); k += 3) {  // a small head turn
        const float x = frame[k], z = frame[k + 2];
        frame[k] = std::cos(a) * x + std::sin(a) * z + 2.0f;
        frame[k + 2] = -std::sin(a) * x + std::cos(a) * z;
      }
      frames.push_back(frame);
    }
  }
  ~Scene() {
    for (romface_solver* s : solvers) romface_solver_destroy(s);
    romface_rig_destroy(rig);
    romface_mapping_destroy(mapping);
    romface_profile_destroy(profile);
  }
};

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
