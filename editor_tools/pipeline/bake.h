// The bake stage: a take solved with the runtime frame by frame into one glTF animation.
//
//   BakeRig rig = load_bake_rig(settings);            // profile, mapping, model, rig, solver
//   tools::Take take = ...;                           // read, then cleaned like the profile
//   const RigMarkerRemap remap = remap_rig_markers(rig, take, take_path);
//   const BakeResult result = solve_take(rig, take, remap, "name");
//   write_baked_model(rig, result, out_path, inputs);
//
// Every failure throws DataError naming the file and the culprit (errors.h).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <tiny_gltf.h>

#include "gltf_bake.h"
#include "gltf_model.h"
#include "profile_cleaning.h"
#include "romface/romface.h"
#include "take.h"

namespace romface::pipeline {

using romface_gltf::BakedAnimation;
using romface_gltf::BakedChannel;
using romface_gltf::BakedPath;

struct BakeSettings {
  std::string profile_path;
  std::string mapping_path;
  std::string model_path;
  std::string method = "default";  // a romface_method_name, or "default": the mapping's per bone
};

struct MappingDeleter {
  void operator()(romface_mapping* mapping) const { romface_mapping_destroy(mapping); }
};
struct RigDeleter {
  void operator()(romface_rig* rig) const { romface_rig_destroy(rig); }
};
struct SolverDeleter {
  void operator()(romface_solver* solver) const { romface_solver_destroy(solver); }
};

// A driven bone as the mapping drives it: which skeleton bone and which properties.
struct DrivenBone {
  std::string name;
  size_t bone = 0;  // skeleton (skin joint) index
  int node = -1;    // glTF node index
  bool translation = false;
  bool rotation = false;
};

// What a bake solves with: the profile (runtime and JSON), the mapping, the model to write back
// (one glTF parse: its skin is the runtime skeleton), the rig and the solver.
struct BakeRig {
  LoadedProfile profile;
  std::unique_ptr<romface_mapping, MappingDeleter> mapping;
  tinygltf::Model gltf;
  romface_gltf::GltfModel model;
  std::unique_ptr<romface_rig, RigDeleter> rig;
  std::unique_ptr<romface_solver, SolverDeleter> solver;
  std::vector<DrivenBone> bones;  // the mapping's bones, in its order
};

// Loads the profile, the mapping and the model, binds the rig, creates the solver.
BakeRig load_bake_rig(const BakeSettings& settings);
// The same with a profile already loaded (settings.profile_path unused): the Python module's
// in-memory profiles.
BakeRig load_bake_rig(const BakeSettings& settings, LoadedProfile profile);

// Rig marker i comes from take marker `take_marker[i]` (-1: the take lacks it; solved as
// missing); `lacking` names those, comma separated. Throws DataError "<take_path>: the take has
// none of the profile's markers (e.g. "<first>")" when it lacks them all.
struct RigMarkerRemap {
  std::vector<int> take_marker;
  std::string lacking;
  size_t lacking_count = 0;
};
RigMarkerRemap remap_rig_markers(const BakeRig& rig, const tools::Take& take,
                                 const std::string& take_path);

// Key times from the take's Time column, starting at 0; frame / rate if they do not increase
// (as floats: glTF key times must increase strictly), and then `replaced` (may be NULL) says
// why (tools::times_from_zero), else it is cleared.
std::vector<double> key_times(const tools::Take& take, std::string* replaced = nullptr);

// A rotation key as the bake writes it: the solved quaternion divided by its float length (the
// identity for a zero one). The Python module's Solver.solve(normalize=True) uses it too, so its
// poses are the bake's keys to the bit.
void key_rotation(const float rotation[4], float key[4]);

// The solved take: the animation (a channel per driven bone property) and per-bone clamp counts.
struct BakeResult {
  BakedAnimation animation;
  std::vector<double> times;           // key_times(take)
  std::string times_replaced;          // why key_times replaced the take's times ("" if not)
  std::vector<size_t> clamped_frames;  // per driven bone: frames it was clamped
  size_t frames_any_clamped = 0;
  double solve_seconds = 0.0;  // inside romface_solve
  // Method solve: the fit's RMS residual per frame (model units; empty for the other methods).
  std::vector<float> fit_rms;
  size_t fit_evaluations = 0;  // method solve: the fit's cost evaluations over all frames
  // Marker-frames the solver's outlier gate refused (romface_frame_info.outlier_markers), and
  // the frames with any; marker-frames read back as a label swap (swapped_markers).
  size_t outlier_samples = 0, outlier_frames = 0, swapped_samples = 0;
};
// Solves every frame of `take` (cleaned: ROMFACE_FRAME_CLEANED). Throws DataError "<take_path>:
// frame N: <result>" when the solver fails. Key times that are not the take's are warned about
// on stderr ("warning: <take_path>: the glTF key times are frame / 60 Hz, not the take's times:
// ...").
BakeResult solve_take(const BakeRig& rig, const tools::Take& take, const RigMarkerRemap& remap,
                      const std::string& take_path, const std::string& animation_name);

}  // namespace romface::pipeline
