// `romface bake`: run the runtime over every frame of a take and write the model with one glTF
// animation (a LINEAR channel per driven bone property, at the take's rate). The take is cleaned
// exactly as the profile was built, then solved with ROMFACE_FRAME_CLEANED.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <tiny_gltf.h>

#include "cli_io.h"
#include "command.h"
#include "gltf_bake.h"
#include "gltf_model.h"
#include "profile_cleaning.h"
#include "romface/romface.h"
#include "runtime_skeleton.h"
#include "take_flags.h"
#include "take_io.h"

namespace romface::cli {
namespace {

struct MappingDeleter {
  void operator()(romface_mapping* mapping) const { romface_mapping_destroy(mapping); }
};
struct RigDeleter {
  void operator()(romface_rig* rig) const { romface_rig_destroy(rig); }
};
struct SolverDeleter {
  void operator()(romface_solver* solver) const { romface_solver_destroy(solver); }
};

struct BakeOptions {
  std::string take_path;
  std::string profile_path;
  std::string mapping_path;
  std::string model_path;
  std::string out_path;
  std::string method = "default";
  std::string take_out_path;
  TakeReadFlags reading;
};

// A driven bone as the mapping drives it: which skeleton bone and which properties.
struct DrivenBone {
  std::string name;
  size_t bone = 0;  // skeleton (skin joint) index
  int node = -1;    // glTF node index
  bool translation = false;
  bool rotation = false;
};

std::string file_stem(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  std::string name = slash == std::string::npos ? path : path.substr(slash + 1);
  const size_t dot = name.find_last_of('.');
  if (dot != std::string::npos && dot > 0) name.resize(dot);
  return name;
}

nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  try {
    return nlohmann::json::parse(text.str());
  } catch (const std::exception& exception) {
    throw DataError{path + ": " + exception.what()};
  }
}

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

// Key times from the take's Time column, starting at 0; i / rate if they do not increase.
std::vector<double> key_times(const tools::Take& take) {
  const size_t frames = take.frame_count();
  std::vector<double> times(frames);
  bool increasing = true;
  for (size_t frame = 0; frame < frames; ++frame) {
    times[frame] = take.times[frame] - take.times[0];
    if (!std::isfinite(times[frame]) ||
        (frame > 0 && !(static_cast<float>(times[frame]) > static_cast<float>(times[frame - 1]))))
      increasing = false;
  }
  if (!increasing)
    for (size_t frame = 0; frame < frames; ++frame)
      times[frame] = static_cast<double>(frame) / take.data_rate_hz;
  return times;
}

void save_cleaned_take(const tools::Take& take, const std::string& path) {
  std::string why;
  const tools::BakedTake baked = tools::make_baked_take(take, true, why);
  if (!baked) throw DataError{path + ": " + why};
  romface_error error;
  if (romface_take_save_file(baked.get(), path.c_str(), &error) != ROMFACE_OK)
    throw DataError{error.message};
}

int run_bake(const BakeOptions& options) {
  const std::vector<std::string> inputs = {options.take_path, options.profile_path,
                                           options.mapping_path, options.model_path};
  refuse_to_overwrite_inputs(options.out_path, inputs);
  if (!options.take_out_path.empty()) {
    refuse_to_overwrite_inputs(options.take_out_path, inputs);
    if (options.take_out_path == options.out_path)
      throw UsageError{"-o and --take-out name the same file " + options.out_path};
  }
  const romface_method method = romface_method_from_name(options.method.c_str());

  const LoadedProfile profile = load_profile(options.profile_path);
  romface_error error;
  romface_mapping* mapping_raw = nullptr;
  if (romface_mapping_load_file(options.mapping_path.c_str(), nullptr, &mapping_raw, &error) !=
      ROMFACE_OK)
    throw DataError{error.message};
  const std::unique_ptr<romface_mapping, MappingDeleter> mapping(mapping_raw);
  const nlohmann::json mapping_json = read_json(options.mapping_path);

  // One glTF parse: the model to write back, and its skin as the runtime skeleton.
  tinygltf::Model gltf;
  std::string message;
  if (!read_gltf(options.model_path, gltf, message)) throw DataError{message};
  romface_gltf::GltfModel model;
  if (!read_gltf_skeleton(gltf, model, message))
    throw DataError{options.model_path + ": " + message};
  const romface_gltf::RuntimeSkeleton skeleton(model);

  romface_rig* rig_raw = nullptr;
  if (romface_rig_create(profile.runtime.get(), mapping.get(), &skeleton.desc(), nullptr,
                         &rig_raw, &error) != ROMFACE_OK)
    throw DataError{error.message};
  const std::unique_ptr<romface_rig, RigDeleter> rig(rig_raw);
  romface_solver_desc solver_desc = romface_default_solver_desc();
  solver_desc.method = method;
  romface_solver* solver_raw = nullptr;
  if (romface_solver_create(rig.get(), &solver_desc, &solver_raw, &error) != ROMFACE_OK)
    throw DataError{error.message};
  const std::unique_ptr<romface_solver, SolverDeleter> solver(solver_raw);

  tools::Take take = read_take(options.take_path, options.reading);
  if (!(take.data_rate_hz > 0.0) || !std::isfinite(take.data_rate_hz))
    throw DataError{options.take_path + ": DataRate " + std::to_string(take.data_rate_hz) +
                    " is not a positive rate"};
  const tools::CleanReport clean_report = clean_take_like_profile(take, options.take_path, profile);

  // Rig marker i comes from take marker remap[i] (-1: the take lacks it; solved as missing).
  const size_t marker_count = romface_rig_marker_count(rig.get());
  std::vector<int> remap(marker_count, -1);
  std::string lacking;
  size_t lacking_count = 0;
  for (size_t marker = 0; marker < marker_count; ++marker) {
    const char* name = romface_rig_marker_name(rig.get(), marker);
    const auto found = take.find_marker(name);
    if (found) {
      remap[marker] = static_cast<int>(*found);
    } else {
      lacking += std::string(lacking_count++ ? ", " : "") + name;
    }
  }
  if (lacking_count == marker_count)
    throw DataError{options.take_path + ": the take has none of the profile's markers (e.g. \"" +
                    romface_rig_marker_name(rig.get(), 0) + "\")"};
  if (lacking_count)
    std::fprintf(stderr, "romface bake: warning: %s lacks %zu profile marker(s), solved as missing: %s\n",
                 options.take_path.c_str(), lacking_count, lacking.c_str());

  const std::vector<DrivenBone> bones = driven_bones(mapping_json, rig.get(), model);
  const size_t frames = take.frame_count();
  const size_t bone_count = romface_rig_bone_count(rig.get());
  const std::vector<double> times = key_times(take);

  BakedAnimation animation;
  animation.name = file_stem(options.take_path);
  animation.times.resize(frames);
  for (size_t frame = 0; frame < frames; ++frame)
    animation.times[frame] = static_cast<float>(times[frame]);
  std::vector<size_t> channel_of_translation(bones.size(), size_t(-1));
  std::vector<size_t> channel_of_rotation(bones.size(), size_t(-1));
  for (size_t b = 0; b < bones.size(); ++b) {
    if (bones[b].translation) {
      channel_of_translation[b] = animation.channels.size();
      animation.channels.push_back({bones[b].node, BakedPath::translation, {}});
      animation.channels.back().values.resize(frames * 3);
    }
    if (bones[b].rotation) {
      channel_of_rotation[b] = animation.channels.size();
      animation.channels.push_back({bones[b].node, BakedPath::rotation, {}});
      animation.channels.back().values.resize(frames * 4);
    }
  }

  std::vector<float> frame_markers(marker_count * 3);
  std::vector<romface_transform> poses(bone_count);
  std::vector<size_t> clamped_frames(bones.size(), 0);
  size_t frames_any_clamped = 0;
  Progress progress("bake", frames);
  double solve_seconds = 0.0;
  for (size_t frame = 0; frame < frames; ++frame) {
    for (size_t marker = 0; marker < marker_count; ++marker) {
      float* slot = &frame_markers[marker * 3];
      if (remap[marker] < 0) {
        slot[0] = slot[1] = slot[2] = std::nanf("");
        continue;
      }
      const double* source = take.position(frame, static_cast<size_t>(remap[marker]));
      for (int axis = 0; axis < 3; ++axis) slot[axis] = static_cast<float>(source[axis]);
    }
    const romface_frame input = {frame_markers.data(), marker_count, times[frame],
                                 ROMFACE_FRAME_CLEANED};
    const auto start = std::chrono::steady_clock::now();
    const romface_result solved = romface_solve(solver.get(), &input, poses.data(), bone_count);
    solve_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (solved != ROMFACE_OK)
      throw DataError{options.take_path + ": frame " + std::to_string(frame + 1) + ": " +
                      romface_result_string(solved)};
    const uint32_t* status = romface_solver_bone_status(solver.get());
    bool any_clamped = false;
    for (size_t b = 0; b < bones.size(); ++b) {
      const romface_transform& pose = poses[bones[b].bone];
      if (status[bones[b].bone] & ROMFACE_BONE_CLAMPED) {
        ++clamped_frames[b];
        any_clamped = true;
      }
      if (channel_of_translation[b] != size_t(-1)) {
        float* key = &animation.channels[channel_of_translation[b]].values[frame * 3];
        for (int axis = 0; axis < 3; ++axis) key[axis] = pose.translation[axis];
      }
      if (channel_of_rotation[b] != size_t(-1)) {
        float* key = &animation.channels[channel_of_rotation[b]].values[frame * 4];
        const float length = std::sqrt(pose.rotation[0] * pose.rotation[0] +
                                       pose.rotation[1] * pose.rotation[1] +
                                       pose.rotation[2] * pose.rotation[2] +
                                       pose.rotation[3] * pose.rotation[3]);
        for (int c = 0; c < 4; ++c) key[c] = length > 0.0f ? pose.rotation[c] / length : (c == 3);
      }
    }
    frames_any_clamped += any_clamped ? 1 : 0;
    if ((frame & 255) == 0) progress.update(frame);
  }
  progress.finish();

  if (animation.channels.empty()) {
    std::fprintf(stderr, "romface bake: warning: %s drives no bone: %s is written without an animation\n",
                 options.mapping_path.c_str(), options.out_path.c_str());
  } else if (!add_baked_animation(gltf, animation, message)) {
    throw DataError{options.out_path + ": " + message};
  }
  write_file_atomic(options.out_path, glb_bytes(gltf), inputs);
  if (!options.take_out_path.empty()) save_cleaned_take(take, options.take_out_path);

  const double duration = times.empty() ? 0.0 : times.back();
  std::printf("baked %s: %zu frames at %g Hz (%.2f s), %zu bones driven, method %s\n",
              animation.name.c_str(), frames, take.data_rate_hz, duration, bones.size(),
              options.method.c_str());
  if (clean_report.gaps_left || clean_report.frames_unstabilised)
    std::printf("  cleaning: %zu gaps left unfilled, %zu frames unstabilised\n",
                clean_report.gaps_left, clean_report.frames_unstabilised);
  size_t name_width = 4;
  for (const DrivenBone& bone : bones) name_width = std::max(name_width, bone.name.size());
  std::printf("  %-*s  %-20s  %s\n", static_cast<int>(name_width), "bone", "channels",
              "frames clamped");
  for (size_t b = 0; b < bones.size(); ++b) {
    const char* channels = bones[b].translation && bones[b].rotation ? "translation+rotation"
                           : bones[b].rotation                       ? "rotation"
                                                                     : "translation";
    std::printf("  %-*s  %-20s  %zu (%.1f%%)\n", static_cast<int>(name_width),
                bones[b].name.c_str(), channels, clamped_frames[b],
                100.0 * static_cast<double>(clamped_frames[b]) / static_cast<double>(frames));
  }
  std::printf("  frames with any bone clamped: %zu of %zu\n", frames_any_clamped, frames);
  std::printf("solve: %zu frames in %.2f ms (%.2f us per frame)\n", frames, solve_seconds * 1e3,
              solve_seconds * 1e6 / static_cast<double>(frames));
  std::printf("wrote %s (animation \"%s\", %zu channels)\n", options.out_path.c_str(),
              animation.name.c_str(), animation.channels.size());
  if (!options.take_out_path.empty())
    std::printf("wrote %s (cleaned take, %zu frames x %zu markers)\n",
                options.take_out_path.c_str(), frames, take.marker_count());
  return kExitOk;
}

const Registration registration(60, [](CLI::App& app) {
  auto options = std::make_shared<BakeOptions>();
  CLI::App* sub = app.add_subcommand(
      "bake",
      "Solve every frame of a take with the runtime and write the model with one glTF animation "
      "(a LINEAR channel per driven bone property at the take's rate). The take is cleaned exactly "
      "as the profile was built (its \"cleaning\" block, its stabilisation references) and solved "
      "as ROMFACE_FRAME_CLEANED.");
  sub->add_option("take", options->take_path, "Take to bake (TRC, C3D or .take)")->required();
  sub->add_option("--profile", options->profile_path, "Performance profile (.json)")->required();
  sub->add_option("--mapping", options->mapping_path, "Mapping (.json)")->required();
  sub->add_option("--model", options->model_path,
                  "Skinned glTF model (.glb/.gltf); its skin is the skeleton")
      ->required();
  sub->add_option("-o,--output", options->out_path, "Output model with the animation (.glb)")
      ->required();
  sub->add_option("--method", options->method,
                  "Solve method for every bone (default: each bone's method in the mapping)")
      ->check(CLI::IsMember({"default", "rom", "rom_thesis", "displacement", "direct"}));
  sub->add_option("--take-out", options->take_out_path,
                  "Also write the cleaned take in the runtime's baked-take format (.take)");
  add_take_read_flags(*sub, options->reading);
  return Command{sub, [options] { return run_bake(*options); }};
});

}  // namespace
}  // namespace romface::cli
