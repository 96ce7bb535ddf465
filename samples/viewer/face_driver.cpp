#include "face_driver.h"

#include <chrono>
#include <cstring>
#include <fstream>
#include <sstream>

namespace romface_viewer {

FaceDriver::~FaceDriver() {
  for (Face& face : faces_) romface_solver_destroy(face.solver);
  romface_rig_destroy(rig_);
  romface_profile_destroy(profile_);
}

namespace {

bool read_file(const std::string& path, std::string& text, std::string& error) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    error = path + ": cannot read";
    return false;
  }
  std::ostringstream all;
  all << in.rdbuf();
  text = all.str();
  return true;
}

// The profile at `path`, or null with the runtime's message in `error`.
romface_profile* load_profile(const std::string& path, std::string& error) {
  romface_error runtime_error;
  romface_profile* profile = nullptr;
  if (romface_profile_load_file(path.c_str(), nullptr, &profile, &runtime_error) == ROMFACE_OK)
    return profile;
  error = runtime_error.message;
  return nullptr;
}

}  // namespace

bool FaceDriver::create(const std::string& profile_path, const std::string& mapping_path,
                        const romface_skeleton_desc& skeleton, romface_method method,
                        romface_method compare_method, std::string& error, bool refine) {
  skeleton_ = &skeleton;
  refine_ = refine;
  faces_[0].method = method;
  faces_[1].method = compare_method;
  romface_profile* profile = load_profile(profile_path, error);
  if (!profile) return false;
  std::string text;
  if (!read_file(mapping_path, text, error) || !bind(profile, text, mapping_path, error)) {
    romface_profile_destroy(profile);
    return false;
  }
  // Until the first solve every face shows the rest pose.
  for (Face& face : faces_)
    for (size_t bone = 0; bone < bone_count(); ++bone) face.poses[bone] = skeleton.rest_pose[bone];
  return true;
}

bool FaceDriver::bind(romface_profile* profile, const std::string& text, const std::string& source,
                      std::string& error) {
  romface_error runtime_error;
  romface_load_desc load{};
  load.source_name = source.c_str();
  romface_mapping* mapping = nullptr;
  if (romface_mapping_load_memory(text.data(), text.size(), &load, &mapping, &runtime_error) !=
      ROMFACE_OK) {
    error = runtime_error.message;
    return false;
  }
  // The rig copies what it needs from the mapping.
  romface_rig* rig = nullptr;
  const romface_result rig_result =
      romface_rig_create(profile, mapping, skeleton_, nullptr, &rig, &runtime_error);
  romface_mapping_destroy(mapping);
  if (rig_result != ROMFACE_OK) {
    error = runtime_error.message;
    return false;
  }
  romface_solver_desc solver_desc = romface_default_solver_desc();
  solver_desc.stabilise = 1;
  solver_desc.refine.enabled = refine_ ? 1 : 0;
  solver_desc.smoothing = smoothing_;
  romface_solver* solvers[kFaceCount] = {nullptr, nullptr};
  for (size_t index = 0; index < kFaceCount; ++index) {
    solver_desc.method = faces_[index].method;
    if (romface_solver_create(rig, &solver_desc, &solvers[index], &runtime_error) != ROMFACE_OK) {
      error = runtime_error.message;
      for (romface_solver* solver : solvers) romface_solver_destroy(solver);
      romface_rig_destroy(rig);
      return false;
    }
  }
  // Everything bound: swap it in.
  for (size_t index = 0; index < kFaceCount; ++index) {
    Face& face = faces_[index];
    romface_solver_destroy(face.solver);
    face.solver = solvers[index];
    face.poses.resize(romface_rig_bone_count(rig));
    face.clamped.assign(romface_rig_bone_count(rig), 0.0f);
  }
  romface_rig_destroy(rig_);
  rig_ = rig;
  if (profile != profile_) {
    romface_profile_destroy(profile_);
    profile_ = profile;
  }
  mapping_text_ = text;
  mapping_source_ = source;
  return true;
}

bool FaceDriver::rebuild_mapping(const std::string& mapping_text, const std::string& source,
                                 std::string& error) {
  return bind(profile_, mapping_text, source, error);
}

bool FaceDriver::set_smoothing(const romface_smoothing_desc& smoothing, std::string& error) {
  const romface_smoothing_desc before = smoothing_;
  smoothing_ = smoothing;
  if (bind(profile_, mapping_text_, mapping_source_, error)) return true;
  smoothing_ = before;
  return false;
}

bool FaceDriver::rebuild_profile(const std::string& profile_path, std::string& error) {
  romface_profile* profile = load_profile(profile_path, error);
  if (!profile) return false;
  bool same = romface_profile_marker_count(profile) == romface_profile_marker_count(profile_);
  for (size_t m = 0; same && m < romface_profile_marker_count(profile); ++m)
    same = std::strcmp(romface_profile_marker_name(profile, m),
                       romface_profile_marker_name(profile_, m)) == 0;
  if (!same) {
    error = profile_path + ": its markers are not the ones the viewer plays (" +
            std::to_string(romface_profile_marker_count(profile)) + " markers, was " +
            std::to_string(romface_profile_marker_count(profile_)) +
            "): restart the viewer to use it";
    romface_profile_destroy(profile);
    return false;
  }
  if (!bind(profile, mapping_text_, mapping_source_, error)) {
    romface_profile_destroy(profile);
    return false;
  }
  return true;
}

bool FaceDriver::set_method(size_t face, romface_method method) {
  // solve needs the mapping's attachments: the runtime refuses it without, the face keeps its own.
  if (romface_solver_set_method(faces_[face].solver, method) != ROMFACE_OK) return false;
  faces_[face].method = method;
  return true;
}

bool FaceDriver::set_solve_prior(float prior) {
  bool ok = true;
  for (Face& face : faces_)
    ok = romface_solver_set_solve_prior(face.solver, prior) == ROMFACE_OK && ok;
  return ok;
}

float FaceDriver::solve_prior() const { return romface_solver_solve_prior(faces_[0].solver); }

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
