// Test support: builds profiles, mappings and skeletons in memory, composes forward kinematics in
// double, and counts allocations through the allocator hooks.
#pragma once

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>
#include <nlohmann/json.hpp>

#include <cstdint>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "romface/romface.h"

namespace romface_test {

using json = nlohmann::json;

// ---- allocation counting ----------------------------------------------------------------------
// allocator() hands out hooks that count calls and bytes; with `refuse` set, allocation fails.
struct AllocationCounter {
  long allocations = 0;
  long frees = 0;
  size_t bytes = 0;
  bool refuse = false;
  long live() const { return allocations - frees; }
  romface_allocator allocator() {
    romface_allocator a;
    a.allocate = [](size_t size, size_t alignment, void* user) -> void* {
      AllocationCounter& c = *static_cast<AllocationCounter*>(user);
      if (c.refuse) return nullptr;
      c.allocations++;
      c.bytes += size;
      if (alignment < alignof(std::max_align_t)) alignment = alignof(std::max_align_t);
      return std::aligned_alloc(alignment, (size + alignment - 1) / alignment * alignment);
    };
    a.deallocate = [](void* ptr, void* user) {
      static_cast<AllocationCounter*>(user)->frees++;
      std::free(ptr);
    };
    a.user_data = this;
    return a;
  }
};

// ---- objects with RAII ------------------------------------------------------------------------
struct Profile {
  romface_profile* p = nullptr;
  ~Profile() { romface_profile_destroy(p); }
};
struct Mapping {
  romface_mapping* m = nullptr;
  ~Mapping() { romface_mapping_destroy(m); }
};
struct Rig {
  romface_rig* r = nullptr;
  ~Rig() { romface_rig_destroy(r); }
};
struct Solver {
  romface_solver* s = nullptr;
  ~Solver() { romface_solver_destroy(s); }
};

inline romface_result load_profile(const json& j, romface_profile** out, romface_error* err,
                                   const romface_load_desc* desc = nullptr) {
  const std::string text = j.dump();
  return romface_profile_load_memory(text.data(), text.size(), desc, out, err);
}
inline romface_result load_mapping(const json& j, romface_mapping** out, romface_error* err,
                                   const romface_load_desc* desc = nullptr) {
  const std::string text = j.dump();
  return romface_mapping_load_memory(text.data(), text.size(), desc, out, err);
}

// ---- skeletons ---------------------------------------------------------------------------------
struct Skeleton {
  std::vector<std::string> names;
  std::vector<const char*> name_ptrs;
  std::vector<int32_t> parents;
  std::vector<romface_transform> rest;

  void add(const std::string& name, int32_t parent, glm::vec3 t,
           glm::quat r = glm::quat(1, 0, 0, 0), glm::vec3 s = glm::vec3(1)) {
    names.push_back(name);
    parents.push_back(parent);
    romface_transform x{};
    x.translation[0] = t.x; x.translation[1] = t.y; x.translation[2] = t.z;
    x.rotation[0] = r.x; x.rotation[1] = r.y; x.rotation[2] = r.z; x.rotation[3] = r.w;
    x.scale[0] = s.x; x.scale[1] = s.y; x.scale[2] = s.z;
    rest.push_back(x);
  }
  romface_skeleton_desc desc() {
    name_ptrs.clear();
    for (const std::string& n : names) name_ptrs.push_back(n.c_str());
    romface_skeleton_desc d{};
    d.bone_count = names.size();
    d.bone_names = name_ptrs.data();
    d.parents = parents.data();
    d.rest_pose = rest.data();
    return d;
  }
};

inline glm::dmat4 local_matrix(const romface_transform& t) {
  const glm::dquat q(double(t.rotation[3]), double(t.rotation[0]), double(t.rotation[1]),
                     double(t.rotation[2]));
  glm::dmat4 m = glm::mat4_cast(glm::normalize(q));
  m[0] *= double(t.scale[0]);
  m[1] *= double(t.scale[1]);
  m[2] *= double(t.scale[2]);
  m[3] = glm::dvec4(double(t.translation[0]), double(t.translation[1]),
                    double(t.translation[2]), 1.0);
  return m;
}

// Model matrices by composing local poses (parents may come after children in the arrays).
inline std::vector<glm::dmat4> compose(const std::vector<int32_t>& parents,
                                       const std::vector<romface_transform>& locals) {
  const size_t n = parents.size();
  std::vector<glm::dmat4> model(n);
  std::vector<int> done(n, 0);
  for (size_t pass = 0; pass < n; ++pass)
    for (size_t i = 0; i < n; ++i) {
      if (done[i]) continue;
      const int32_t p = parents[i];
      if (p >= 0 && !done[size_t(p)]) continue;
      model[i] = (p < 0 ? glm::dmat4(1.0) : model[size_t(p)]) * local_matrix(locals[i]);
      done[i] = 1;
    }
  return model;
}

// ---- JSON builders -------------------------------------------------------------------------------
inline json marker_json(const std::string& name, glm::vec3 rest, glm::vec3 lo, glm::vec3 hi) {
  return json{{"name", name},
              {"rest", {rest.x, rest.y, rest.z}},
              {"min", {lo.x, lo.y, lo.z}},
              {"max", {hi.x, hi.y, hi.z}}};
}

inline json profile_json(const json& markers, const char* units = "mm") {
  return json{{"format", "romface.profile"}, {"version", 1}, {"units", units},
              {"rate_hz", 60.0}, {"markers", markers}};
}

inline json mapping_json(const json& bones, const char* method = "rom") {
  return json{{"format", "romface.mapping"}, {"version", 1}, {"method", method},
              {"bones", bones}};
}

inline bool finite_pose(const romface_transform& t) {
  for (float v : t.translation) if (!std::isfinite(v)) return false;
  for (float v : t.rotation) if (!std::isfinite(v)) return false;
  for (float v : t.scale) if (!std::isfinite(v)) return false;
  return true;
}

}  // namespace romface_test
