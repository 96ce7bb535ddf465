// libFuzzer entry for the solver: a fixed profile/mapping/rig (jaw rotation, lips under it with
// local limits, brows with model limits, weights, gain, soft saturation, stabilisation and a
// rigid jaw hierarchy) fed fuzzed frames: every pose must be finite and every model-limited bone
// inside its limits, whatever the bytes (NaN, Inf, huge values, times going back).
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "romface/romface.h"

namespace {

void check_at(bool ok, int line) {
  if (ok) return;
  std::fprintf(stderr, "fuzz_solve: check failed at line %d\n", line);
  std::abort();
}
#define check(ok) check_at((ok), __LINE__)

const char* kProfile = R"({"format":"romface.profile","version":1,"units":"mm","markers":[
 {"name":"s0","rest":[70,40,-80],"min":[70,40,-80],"max":[70,40,-80]},
 {"name":"s1","rest":[-70,40,-80],"min":[-70,40,-80],"max":[-70,40,-80]},
 {"name":"s2","rest":[0,90,40],"min":[0,90,40],"max":[0,90,40]},
 {"name":"s3","rest":[0,20,60],"min":[0,20,60],"max":[0,20,60]},
 {"name":"chin","rest":[0,-80,90],"min":[-5,-110,80],"max":[5,-75,95]},
 {"name":"jl","rest":[60,-40,20],"min":[55,-50,15],"max":[65,-35,25]},
 {"name":"jr","rest":[-60,-40,20],"min":[-65,-50,15],"max":[-55,-35,25]},
 {"name":"lip","rest":[0,-60,95],"min":[-5,-70,90],"max":[5,-50,100]},
 {"name":"brow","rest":[30,50,80],"min":[27,45,77],"max":[33,58,83]}],
 "stabilisation":{"markers":["s0","s1","s2","s3"]},
 "hierarchy":{"method":"rigid","jaw_markers":["chin","jl","jr"],"children":["lip"]}})";

const char* kMapping = R"({"format":"romface.mapping","version":1,"bones":[
 {"bone":"jaw","drive":"both","marker":"chin","limits":{"min":[-0.001,-0.002,-0.001],"max":[0.001,0.001,0.002]},
  "rotation":[{"axis":"x","driver":"-y","min_deg":-3,"max_deg":20},{"axis":[0,1,0.2],"driver":"x","min_deg":-5,"max_deg":5}]},
 {"bone":"lip","markers":["lip",{"name":"chin","weight":0.3}],"gain":1.5,"saturation":"soft",
  "limits":{"min":[-0.004,-0.004,-0.004],"max":[0.004,0.004,0.004]}},
 {"bone":"brow","marker":"brow","limits":{"space":"model","min":[0.02,1.64,0.07],"max":[0.04,1.66,0.09]}}]})";

struct Fixture {
  romface_profile* profile = nullptr;
  romface_mapping* mapping = nullptr;
  romface_rig* rig = nullptr;
  romface_solver* solver = nullptr;
  Fixture() {
    romface_error err;
    check(romface_profile_load_memory(kProfile, std::strlen(kProfile), nullptr, &profile, &err) == ROMFACE_OK);
    check(romface_mapping_load_memory(kMapping, std::strlen(kMapping), nullptr, &mapping, &err) == ROMFACE_OK);
    static const char* names[] = {"head", "jaw", "lip", "brow"};
    static const int32_t parents[] = {-1, 0, 1, 0};
    static const romface_transform rest[] = {
        {{0, 1.6f, 0}, {0, 0, 0, 1}, {1, 1, 1}},
        {{0, -0.05f, 0.02f}, {0.05f, 0, 0, 0.99875f}, {1, 1, 1}},
        {{0, -0.02f, 0.07f}, {0, 0, 0, 1}, {1.1f, 0.9f, 1}},
        {{0.03f, 0.05f, 0.08f}, {0, 0, 0, 1}, {1, 1, 1}}};
    const romface_skeleton_desc sk{4, names, parents, rest};
    check(romface_rig_create(profile, mapping, &sk, nullptr, &rig, &err) == ROMFACE_OK);
    romface_solver_desc desc = romface_default_solver_desc();
    desc.smoothing.enabled = 1;
    check(romface_solver_create(rig, &desc, &solver, &err) == ROMFACE_OK);
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static Fixture f;
  romface_solver_reset(f.solver);
  const size_t floats_per_frame = 9 * 3;
  const size_t bytes_per_frame = 4 + 8 + floats_per_frame * 4;
  romface_transform poses[4];
  for (size_t off = 0; off + bytes_per_frame <= size; off += bytes_per_frame) {
    uint32_t flags;
    double time;
    float markers[9 * 3];
    std::memcpy(&flags, data + off, 4);
    std::memcpy(&time, data + off + 4, 8);
    std::memcpy(markers, data + off + 12, sizeof markers);
    romface_frame frame{markers, 9, time, flags & 1u};
    check(romface_solve(f.solver, &frame, poses, 4) == ROMFACE_OK);
    if (std::getenv("FUZZ_SOLVE_TRACE"))
      std::fprintf(stderr, "brow %g %g %g jaw q %g %g %g %g\n", double(poses[3].translation[0]),
                   double(poses[3].translation[1]), double(poses[3].translation[2]),
                   double(poses[1].rotation[0]), double(poses[1].rotation[1]),
                   double(poses[1].rotation[2]), double(poses[1].rotation[3]));
    for (const romface_transform& p : poses) {
      for (float v : p.translation) check(std::isfinite(v));
      for (float v : p.rotation) check(std::isfinite(v));
    }
    // The brow is limited in model space; its parent (head) never moves: local = model - head.
    check(poses[3].translation[0] >= 0.02f - 1e-5f && poses[3].translation[0] <= 0.04f + 1e-5f);
    check(poses[3].translation[1] + 1.6f >= 1.64f - 1e-5f && poses[3].translation[1] + 1.6f <= 1.66f + 1e-5f);
    const float* q = poses[1].rotation;
    check(std::fabs(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3] - 1.0f) < 1e-4f);
  }
  return 0;
}
