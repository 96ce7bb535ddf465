// Parts of load_gltf_model(), one file each. Errors carry the glTF path of the culprit
// ("meshes[0].primitives[0].attributes.JOINTS_0[12]: ..."); the caller prefixes the file name.
#pragma once

#include <cstddef>
#include <string>

namespace tinygltf {
class Model;
}

namespace romface_gltf {

struct GltfModel;
struct SkinnedMesh;

// Reads a .glb (by its "glTF" magic) or .gltf file with tinygltf (gltf_file.cpp), the one reader
// of every glTF the tools and the viewer load. Before tinygltf sees the bytes: the path is a
// regular file under 4 GiB; a GLB's header (version 2, total length == the file's size) and
// chunks (JSON first, BIN second, each inside the file and 4-byte aligned); the JSON nested at
// most 1000 levels, its syntax errors located; images in buffer views inside their buffers.
// After: check_skin_attributes (JOINTS_n and WEIGHTS_n of the component types glTF allows), then
// check_buffer_bounds (every buffer view and accessor inside its data). False with the
// reason, without the path ("is a directory, not a file", "GLB chunk 1 (BIN) at byte 15984:
// length 390968 runs 8 bytes past the end of the file (406944 bytes)", tinygltf's message);
// tinygltf may throw.
bool load_tinygltf(const std::string& path, tinygltf::Model& gltf, std::string& error);

// Every node (name, parent, children, rest local, mesh, skin) into out.nodes; refuses a child
// that does not exist, a node with two parents and a cycle. Shared by load_gltf_model and
// bake's read_gltf_skeleton (gltf_bake.h).
bool read_gltf_nodes(const tinygltf::Model& gltf, GltfModel& out, std::string& error);

// skins[skin_index]'s joints into out.joints (out.nodes read first): names, nodes, parents,
// rest locals; their inverse bind matrices and roots' parent worlds with `inverse_binds` (the
// renderer needs them, the runtime skeleton does not). Refuses an empty skin, a joint node that
// does not exist or is listed twice.
bool read_gltf_skin(const tinygltf::Model& gltf, int skin_index, bool inverse_binds, GltfModel& out,
                    std::string& error);

// The first primitive of meshes[mesh_index]; joint indices must be below joint_count.
bool read_gltf_mesh(const tinygltf::Model& gltf, int mesh_index, size_t joint_count,
                    SkinnedMesh& mesh, std::string& error);

// Every animation; channel targets must be existing nodes (out.nodes is filled first).
bool read_gltf_animations(const tinygltf::Model& gltf, GltfModel& out, std::string& error);

}  // namespace romface_gltf
