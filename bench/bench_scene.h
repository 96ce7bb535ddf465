// The benchmarks' synthetic face (bench_solve, bench_natnet): a profile, a mapping, a rig and
// solvers, with 64 frames of marker motion. Aborts on a set-up failure (a benchmark bug).
#pragma once

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "romface/romface.h"

namespace romface_bench {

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

  // face_markers: markers besides the 8 stable ones (at least bone_count; default 29: 37 in all).
  // solve: the mapping's method is "solve", every marker attached to the skin (a face marker to
  // its bone 0.6, the next bone 0.3 and the head 0.1; a stable marker to the head).
  Scene(int bone_count, bool rotational, bool stabilise, int solver_count, int face_markers = 29,
        bool solve = false) {
    const int face = bone_count > face_markers ? bone_count : face_markers;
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
    m += "]";
    if (solve) {
      m += R"(,"method":"solve","attachments":{"markers":[)";
      for (int i = 0; i < 8 + face; ++i) {
        char buf[320];
        const float* r = &rest[3 * size_t(i)];
        const int b = (i - 8) % bone_count, next = (i - 7) % bone_count;
        if (i < 8)
          std::snprintf(buf, sizeof buf,
                        R"(%s{"marker":"m%d","position":[%g,%g,%g],"weights":{"head":1}})",
                        i ? "," : "", i, 0.001 * double(r[0]), 0.001 * double(r[1]),
                        0.001 * double(r[2]));
        else
          std::snprintf(buf, sizeof buf,
                        R"(,{"marker":"m%d","position":[%g,%g,%g],"weights":{"b%d":0.6,"b%d":0.3,"head":0.1}})",
                        i, 0.001 * double(r[0]), 0.001 * double(r[1]), 0.001 * double(r[2]), b,
                        next == b ? (b + 1) % bone_count : next);
        m += buf;
      }
      m += "]}";
    }
    m += "}";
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
    // The frames are no face's (each marker up to 7 mm past its range, a 0.63 rad head turn in
    // cleaned frames): the outlier gate would hold most markers. Off, every sample is read, the
    // workload the figures in docs/performance.md have always measured (the gate's test still
    // runs).
    desc.outlier_gate = 0.0f;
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

}  // namespace romface_bench
