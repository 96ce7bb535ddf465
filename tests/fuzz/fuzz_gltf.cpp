// libFuzzer target: the tools' glTF model readers (editor_tools/gltf), fed any bytes as a model
// file: a GLB (by its "glTF" magic) or .gltf JSON (anything else), read the two ways the tools
// read a model:
//  1. load_gltf_model: what `mapping check --model`, `mapping limits` and the viewer load. A model
//     it accepts is consistent (every index in range, keys and values sized alike, times
//     ascending), poses (SkeletonPoser), samples every animation and binds as a runtime skeleton;
//  2. read_gltf + read_gltf_skeleton: what `bake` loads. A skeleton it accepts gets a baked
//     animation on its joints (add_baked_animation) and is written as GLB (glb_bytes), which the
//     glTF reader reads back.
// Failures must be messages that name the file. Seeds: gltf_seeds (see CMakeLists.txt).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <tiny_gltf.h>

#include "animation_sampler.h"
#include "fuzz_support.h"
#include "gltf_bake.h"
#include "gltf_model.h"
#include "runtime_skeleton.h"
#include "skeleton_pose.h"

namespace gltf = romface_gltf;

namespace {

void check_mesh(const gltf::SkinnedMesh& mesh, std::size_t joint_count) {
  const std::size_t n = mesh.positions.size();
  FUZZ_CHECK(mesh.normals.size() == n);
  for (int set = 0; set < 2; ++set) {
    FUZZ_CHECK(mesh.joints[set].size() == n && mesh.weights[set].size() == n);
    for (const glm::uvec4& j : mesh.joints[set])
      for (int k = 0; k < 4; ++k) FUZZ_CHECK(j[k] < joint_count);
  }
  for (std::uint32_t index : mesh.indices) FUZZ_CHECK(index < n);
}

void check_model(const gltf::GltfModel& model) {
  const int nodes = static_cast<int>(model.nodes.size());
  for (const gltf::Node& node : model.nodes) {
    FUZZ_CHECK(node.parent >= -1 && node.parent < nodes);
    for (int child : node.children) FUZZ_CHECK(child >= 0 && child < nodes);
  }
  FUZZ_CHECK(!model.joints.empty());
  const int joints = static_cast<int>(model.joints.size());
  for (const gltf::Joint& joint : model.joints) {
    FUZZ_CHECK(joint.node >= 0 && joint.node < nodes);
    FUZZ_CHECK(joint.parent >= -1 && joint.parent < joints);
  }
  check_mesh(model.mesh, model.joints.size());
  for (const gltf::Animation& animation : model.animations) {
    for (const gltf::AnimationChannel& channel : animation.channels) {
      FUZZ_CHECK(channel.target_node >= 0 && channel.target_node < nodes);
      FUZZ_CHECK(!channel.times.empty() && channel.components_per_key >= 0);
      for (std::size_t k = 1; k < channel.times.size(); ++k)
        FUZZ_CHECK(channel.times[k] >= channel.times[k - 1]);
      const std::size_t per_key =
          std::size_t(channel.components_per_key) *
          (channel.interpolation == gltf::AnimationInterpolation::cubic_spline ? 3u : 1u);
      FUZZ_CHECK(channel.values.size() == channel.times.size() * per_key);
    }
  }
}

// The viewer's and `mapping check`'s uses of a loaded model: pose it at rest and along every
// animation, and bind its skin as a runtime skeleton.
void use_model(const gltf::GltfModel& model) {
  gltf::SkeletonPoser poser;
  std::string error;
  std::vector<gltf::LocalTransform> pose = model.rest_pose();
  if (poser.create(model, error)) {
    poser.pose(pose.data(), pose.size());
    FUZZ_CHECK(poser.skinning_matrices().size() == model.joints.size());
  } else {
    FUZZ_CHECK(!error.empty());
  }
  for (const gltf::Animation& animation : model.animations) {
    const float duration = std::isfinite(animation.duration) ? animation.duration : 0.0f;
    for (float t : {-1.0f, 0.0f, 0.37f * duration, duration, duration + 1.0f}) {
      gltf::sample_animation(model, animation, t, pose);
      FUZZ_CHECK(pose.size() == model.joints.size());
    }
  }
  const gltf::RuntimeSkeleton skeleton(model);
  FUZZ_CHECK(skeleton.desc().bone_count == model.joints.size());
}

// Bake's path: the skeleton, a two-key animation on every joint, the GLB it writes.
void bake_path(const std::string& path, romface::fuzz::ScratchDir& scratch) {
  tinygltf::Model model;
  std::string error;
  if (!gltf::read_gltf(path, model, error)) {
    FUZZ_CHECK_MSG(error.rfind(path + ": ", 0) == 0, error);
    return;
  }
  gltf::GltfModel skeleton;
  if (!gltf::read_gltf_skeleton(model, skeleton, error)) {
    FUZZ_CHECK(!error.empty());
    return;
  }
  gltf::BakedAnimation baked;
  baked.name = "fuzz";
  baked.times = {0.0f, 0.5f};
  for (const gltf::Joint& joint : skeleton.joints) {
    baked.channels.push_back({joint.node, gltf::BakedPath::translation, {0, 0, 0, 1, 2, 3}});
    baked.channels.push_back({joint.node, gltf::BakedPath::rotation, {0, 0, 0, 1, 0, 0, 0, 1}});
  }
  if (!gltf::add_baked_animation(model, baked, error)) {
    FUZZ_CHECK(!error.empty());
    return;
  }
  const std::string glb = gltf::glb_bytes(model);
  const std::string baked_path = scratch.write("baked.glb", glb.data(), glb.size());
  tinygltf::Model again;
  FUZZ_CHECK_MSG(gltf::read_gltf(baked_path, again, error), error);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static romface::fuzz::ScratchDir scratch;
  const std::string path = scratch.write("model.glb", data, size);
  try {
    gltf::GltfModel model;
    std::string error;
    if (gltf::load_gltf_model(path, model, error)) {
      check_model(model);
      use_model(model);
    } else {
      FUZZ_CHECK_MSG(error.rfind(path + ": ", 0) == 0 && error.size() > path.size() + 2, error);
    }
    bake_path(path, scratch);
  } catch (...) {
    romface::fuzz::unexpected_exception("glTF readers");
  }
  return 0;
}
