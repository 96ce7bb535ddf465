// Parts of load_gltf_model(), one file each. Errors carry the glTF path of the culprit
// ("meshes[0].primitives[0].attributes.JOINTS_0[12]: ..."); the caller prefixes the file name.
#ifndef ROMFACE_VIEWER_GLTF_READERS_H
#define ROMFACE_VIEWER_GLTF_READERS_H

#include <cstddef>
#include <string>

namespace tinygltf {
class Model;
}

namespace romface_gltf {

struct GltfModel;
struct SkinnedMesh;

// The first primitive of meshes[mesh_index]; joint indices must be below joint_count.
bool read_gltf_mesh(const tinygltf::Model& gltf, int mesh_index, size_t joint_count,
                    SkinnedMesh& mesh, std::string& error);

// Every animation; channel targets must be existing nodes (out.nodes is filled first).
bool read_gltf_animations(const tinygltf::Model& gltf, GltfModel& out, std::string& error);

}  // namespace romface_gltf

#endif
