#include "face_driver.h"

#include <chrono>

namespace romface_viewer {

FaceDriver::~FaceDriver() {
  for (Face& face : faces_) romface_solver_destroy(face.solver);
  romface_rig_destroy(rig_);
  romface_profile_destroy(profile_);
}

bool FaceDriver::create(const std::string& profile_path, const std::string& mapping_path,
                        const romface_skeleton_desc& skeleton, romface_method method,
                        romface_method compare_method, std::string& error, bool refine) {
  romface_error runtime_error;
  if (romface_profile_load_file(profile_path.c_str(), nullptr, &profile_, &runtime_error) !=
      ROMFACE_OK) {
    error = runtime_error.message;
    return false;
  }
  romface_mapping* mapping = nullptr;
  if (romface_mapping_load_file(mapping_path.c_str(), nullptr, &mapping, &runtime_error) !=
      ROMFACE_OK) {
    error = runtime_error.message;
    return false;
  }
  // The rig copies what it needs from the mapping.
  const romface_result rig_result =
      romface_rig_create(profile_, mapping, &skeleton, nullptr, &rig_, &runtime_error);
  romface_mapping_destroy(mapping);
  if (rig_result != ROMFACE_OK) {
    error = runtime_error.message;
    return false;
  }
  romface_solver_desc solver_desc = romface_default_solver_desc();
  solver_desc.stabilise = 1;
  solver_desc.refine.enabled = refine ? 1 : 0;
  const romface_method methods[kFaceCount] = {method, compare_method};
  for (size_t index = 0; index < kFaceCount; ++index) {
    Face& face = faces_[index];
    solver_desc.method = methods[index];
    face.method = methods[index];
    if (romface_solver_create(rig_, &solver_desc, &face.solver, &runtime_error) != ROMFACE_OK) {
      error = runtime_error.message;
      return false;
    }
    face.poses.resize(bone_count());
    face.clamped.assign(bone_count(), 0.0f);
  }
  // Until the first solve every face shows the rest pose.
  for (Face& face : faces_)
    for (size_t bone = 0; bone < bone_count(); ++bone) face.poses[bone] = skeleton.rest_pose[bone];
  return true;
}

void FaceDriver::set_method(size_t face, romface_method method) {
  faces_[face].method = method;
  romface_solver_set_method(faces_[face].solver, method);
}

void FaceDriver::reset() {
  for (Face& face : faces_) romface_solver_reset(face.solver);
}

void FaceDriver::solve(const float* markers, double time, uint32_t flags) {
  const romface_frame frame = {markers, marker_count(), time, flags};
  for (Face& face : faces_) {
    const auto start = std::chrono::steady_clock::now();
    romface_solve(face.solver, &frame, face.poses.data(), face.poses.size());
    const auto end = std::chrono::steady_clock::now();
    face.solve_nanoseconds = static_cast<double>(
        std::chrono::duration_cast<std::chrono::nanoseconds>(end - start).count());
    face.total_solve_nanoseconds += face.solve_nanoseconds;
    ++face.solves;
    const uint32_t* status = romface_solver_bone_status(face.solver);
    for (size_t bone = 0; bone < face.clamped.size(); ++bone)
      face.clamped[bone] = (status[bone] & ROMFACE_BONE_CLAMPED) ? 1.0f : 0.0f;
    romface_solver_frame_info(face.solver, &face.info);
  }
}

void FaceDriver::prepare(const float* markers, uint32_t flags, float* out) const {
  const size_t count = marker_count();
  if (flags & ROMFACE_FRAME_CLEANED) {
    for (size_t value = 0; value < count * 3; ++value) out[value] = markers[value];
    return;
  }
  // A failed head fit leaves the frame unstabilised, as the solver does.
  romface_profile_prepare_frame(profile_, markers, out, count, 1, nullptr);
}

romface_method method_from_option(const std::string& name) {
  if (name == "default") return ROMFACE_METHOD_DEFAULT;
  return romface_method_from_name(name.c_str());
}

const char* method_label(romface_method method) {
  return method == ROMFACE_METHOD_DEFAULT ? "default (mapping)" : romface_method_name(method);
}

}  // namespace romface_viewer
