// Samples a glTF animation at a time into joint local transforms (the viewer can play the
// animations the editor tools bake into the GLB). Channels on non-joint nodes and morph weights
// are ignored.
#pragma once

#include <string>
#include <vector>

#include "gltf_model.h"

namespace romface_gltf {

// Index of the animation named `name_or_index` (or given by its decimal index), -1 if none.
int find_animation(const GltfModel& model, const std::string& name_or_index);

// Overwrites the animated components of `pose` (joint order, joint_count entries) with the
// animation's values at `time_seconds` (clamped to the keys). Linear rotations use slerp;
// cubic splines use the glTF Hermite form.
void sample_animation(const GltfModel& model, const Animation& animation, float time_seconds,
                      std::vector<LocalTransform>& pose);

}  // namespace romface_gltf
