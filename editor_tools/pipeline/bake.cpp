#include "bake.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <utility>

#include "cli_io.h"
#include "errors.h"
#include "json_input.h"
#include "runtime_skeleton.h"

namespace romface::pipeline {
namespace {

// The mapping's bones with their drive (the runtime validated the file; it does not expose the
// drive, so it is read from the JSON).
std::vector<DrivenBone> driven_bones(const nlohmann::json& mapping, const romface_rig* rig,
                                     const romface_gltf::GltfModel& model) {
  std::vector<DrivenBone> bones;
  for (const nlohmann::json& entry : mapping.at("bones")) {
    DrivenBone bone;
    bone.name = entry.at("bone").get<std::string>();
    const int32_t index = romface_rig_bone_index(rig, bone.name.c_str());
    if (index < 0) continue;  // cannot happen: the rig bound every name
    bone.bone = static_cast<size_t>(index);
    bone.node = model.joints[bone.bone].node;
    const std::string drive = entry.value("drive", std::string("position"));
    bone.translation = drive == "position" || drive == "both";
    bone.rotation = drive == "rotation" || drive == "both";
    bones.push_back(bone);
  }
  return bones;
}

// The animation's channels for the driven bones, keys sized for `frames`; the channel of each
// bone's translation and rotation (size_t(-1): not driven).
void add_channels(const std::vector<DrivenBone>& bones, size_t frames, BakedAnimation& animation,
                  std::vector<size_t>& of_translation, std::vector<size_t>& of_rotation) {
  of_translation.assign(bones.size(), size_t(-1));
  of_rotation.assign(bones.size(), size_t(-1));
  for (size_t b = 0; b < bones.size(); ++b) {
    if (bones[b].translation) {
      of_translation[b] = animation.channels.size();
      animation.channels.push_back({bones[b].node, BakedPath::translation, {}});
      animation.channels.back().values.resize(frames * 3);
    }
    if (bones[b].rotation) {
      of_rotation[b] = animation.channels.size();
      animation.channels.push_back({bones[b].node, BakedPath::rotation, {}});
      animation.channels.back().values.resize(frames * 4);
    }
  }
}

// Frame `frame`'s markers in rig order (NaN for a marker the take lacks).
void gather_frame(const tools::Take& take, const RigMarkerRemap& remap, size_t frame,
                  std::vector<float>& markers) {
  for (size_t marker = 0; marker < remap.take_marker.size(); ++marker) {
    float* slot = &markers[marker * 3];
    if (remap.take_marker[marker] < 0) {
      slot[0] = slot[1] = slot[2] = std::nanf("");
      continue;
    }
    const double* source = take.position(frame, static_cast<size_t>(remap.take_marker[marker]));
    for (int axis = 0; axis < 3; ++axis) slot[axis] = static_cast<float>(source[axis]);
  }
}

}  // namespace

BakeRig load_bake_rig(const BakeSettings& settings) {
  return load_bake_rig(settings, load_profile(settings.profile_path));
}

BakeRig load_bake_rig(const BakeSettings& settings, LoadedProfile profile) {
  BakeRig out;
  const romface_method method = romface_method_from_name(settings.method.c_str());
  out.profile = std::move(profile);
  romface_error error;
  romface_mapping* mapping = nullptr;
  if (romface_mapping_load_file(settings.mapping_path.c_str(), nullptr, &mapping, &error) !=
      ROMFACE_OK)
    throw DataError{error.message};
  out.mapping.reset(mapping);
  const nlohmann::json mapping_json = read_json_file(settings.mapping_path);

  std::string message;
  if (!romface_gltf::read_gltf(settings.model_path, out.gltf, message)) throw DataError{message};
  if (!romface_gltf::read_gltf_skeleton(out.gltf, out.model, message))
    throw DataError{settings.model_path + ": " + message};
  const romface_gltf::RuntimeSkeleton skeleton(out.model);

  romface_rig* rig = nullptr;
  if (romface_rig_create(out.profile.runtime.get(), out.mapping.get(), &skeleton.desc(), nullptr,
                         &rig, &error) != ROMFACE_OK)
    throw DataError{error.message};
  out.rig.reset(rig);
  romface_solver_desc solver_desc = romface_default_solver_desc();
  solver_desc.method = method;
  romface_solver* solver = nullptr;
  if (romface_solver_create(out.rig.get(), &solver_desc, &solver, &error) != ROMFACE_OK)
    throw DataError{error.message};
  out.solver.reset(solver);
  out.bones = driven_bones(mapping_json, out.rig.get(), out.model);
  return out;
}

RigMarkerRemap remap_rig_markers(const BakeRig& rig, const tools::Take& take,
                                 const std::string& take_path) {
  const size_t marker_count = romface_rig_marker_count(rig.rig.get());
  RigMarkerRemap remap;
  remap.take_marker.assign(marker_count, -1);
  for (size_t marker = 0; marker < marker_count; ++marker) {
    const char* name = romface_rig_marker_name(rig.rig.get(), marker);
    const auto found = take.find_marker(name);
    if (found) {
      remap.take_marker[marker] = static_cast<int>(*found);
    } else {
      remap.lacking += std::string(remap.lacking_count++ ? ", " : "") + name;
    }
  }
  if (remap.lacking_count == marker_count)
    throw DataError{take_path + ": the take has none of the profile's markers (e.g. \"" +
                    romface_rig_marker_name(rig.rig.get(), 0) + "\")"};
  return remap;
}

void key_rotation(const float rotation[4], float key[4]) {
  const float length = std::sqrt(rotation[0] * rotation[0] + rotation[1] * rotation[1] +
                                 rotation[2] * rotation[2] + rotation[3] * rotation[3]);
  for (int c = 0; c < 4; ++c) key[c] = length > 0.0f ? rotation[c] / length : (c == 3);
}

std::vector<double> key_times(const tools::Take& take, std::string* replaced) {
  return tools::times_from_zero(take, take.data_rate_hz, true, replaced);
}

BakeResult solve_take(const BakeRig& rig, const tools::Take& take, const RigMarkerRemap& remap,
                      const std::string& take_path, const std::string& animation_name) {
  const std::vector<DrivenBone>& bones = rig.bones;
  const size_t frames = take.frame_count();
  const size_t marker_count = remap.take_marker.size();
  const size_t bone_count = romface_rig_bone_count(rig.rig.get());
  BakeResult result;
  result.times = key_times(take, &result.times_replaced);
  if (!result.times_replaced.empty())
    std::fprintf(stderr, "warning: %s: the glTF key times are %s\n", take_path.c_str(),
                 result.times_replaced.c_str());
  BakedAnimation& animation = result.animation;
  animation.name = animation_name;
  animation.frame_rate_hz = take.data_rate_hz > 0.0 ? take.data_rate_hz : 0.0;
  animation.times.resize(frames);
  for (size_t frame = 0; frame < frames; ++frame)
    animation.times[frame] = static_cast<float>(result.times[frame]);
  std::vector<size_t> channel_of_translation, channel_of_rotation;
  add_channels(bones, frames, animation, channel_of_translation, channel_of_rotation);

  std::vector<float> frame_markers(marker_count * 3);
  std::vector<romface_transform> poses(bone_count);
  result.clamped_frames.assign(bones.size(), 0);
  Progress progress("bake", frames);
  for (size_t frame = 0; frame < frames; ++frame) {
    gather_frame(take, remap, frame, frame_markers);
    const romface_frame input = {frame_markers.data(), marker_count, result.times[frame],
                                 ROMFACE_FRAME_CLEANED};
    const auto start = std::chrono::steady_clock::now();
    const romface_result solved = romface_solve(rig.solver.get(), &input, poses.data(), bone_count);
    result.solve_seconds +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (solved != ROMFACE_OK)
      throw DataError{take_path + ": frame " + std::to_string(frame + 1) + ": " +
                      romface_result_string(solved)};
    const uint32_t* status = romface_solver_bone_status(rig.solver.get());
    bool any_clamped = false;
    for (size_t b = 0; b < bones.size(); ++b) {
      const romface_transform& pose = poses[bones[b].bone];
      if (status[bones[b].bone] & ROMFACE_BONE_CLAMPED) {
        ++result.clamped_frames[b];
        any_clamped = true;
      }
      if (channel_of_translation[b] != size_t(-1)) {
        float* key = &animation.channels[channel_of_translation[b]].values[frame * 3];
        for (int axis = 0; axis < 3; ++axis) key[axis] = pose.translation[axis];
      }
      if (channel_of_rotation[b] != size_t(-1)) {
        float* key = &animation.channels[channel_of_rotation[b]].values[frame * 4];
        key_rotation(pose.rotation, key);
      }
    }
    result.frames_any_clamped += any_clamped ? 1 : 0;
    romface_frame_info info{};
    romface_solver_frame_info(rig.solver.get(), &info);
    if (info.fit_iterations > 0) result.fit_rms.push_back(info.fit_rms);
    result.fit_evaluations += info.fit_iterations;
    result.outlier_samples += info.outlier_markers;
    result.outlier_frames += info.outlier_markers > 0 ? 1 : 0;
    result.swapped_samples += info.swapped_markers;
    if ((frame & 255) == 0) progress.update(frame);
  }
  progress.finish();
  return result;
}

}  // namespace romface::pipeline
