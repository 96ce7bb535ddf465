// Writes fuzz_gltf seeds: small skinned models (a 4-joint hierarchy: translation, rotation,
// matrix and scale nodes; a skinned quad with inverse bind matrices; an animation with LINEAR,
// STEP and CUBICSPLINE samplers), each as .gltf JSON (buffer as a data URI) and as GLB, and a
// variant with unsigned-byte joints, normalised weights, a second influence set, a sparse
// accessor, 32-bit indices, no normals and no animation. Usage: gltf_seeds <out-dir>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

#include <tiny_gltf.h>

#include "gltf_bake.h"

namespace {

void write(const std::string& path, const std::string& bytes) {
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f || std::fwrite(bytes.data(), 1, bytes.size(), f) != bytes.size()) {
    std::perror(path.c_str());
    std::exit(1);
  }
  std::fclose(f);
}

// Appends raw bytes (4-byte aligned) to buffer 0 as a new view; returns the view.
int add_view(tinygltf::Model& model, const void* bytes, std::size_t size) {
  std::vector<unsigned char>& data = model.buffers[0].data;
  while (data.size() % 4) data.push_back(0);
  tinygltf::BufferView view;
  view.buffer = 0;
  view.byteOffset = data.size();
  view.byteLength = size;
  const unsigned char* p = static_cast<const unsigned char*>(bytes);
  data.insert(data.end(), p, p + size);
  model.bufferViews.push_back(view);
  return int(model.bufferViews.size()) - 1;
}

template <typename T>
int add_accessor(tinygltf::Model& model, const std::vector<T>& values, int type, int component,
                 std::size_t count, bool normalized = false) {
  tinygltf::Accessor accessor;
  accessor.bufferView = add_view(model, values.data(), values.size() * sizeof(T));
  accessor.componentType = component;
  accessor.type = type;
  accessor.count = count;
  accessor.normalized = normalized;
  model.accessors.push_back(accessor);
  return int(model.accessors.size()) - 1;
}

void add_sampler(tinygltf::Model& model, tinygltf::Animation& animation, int node,
                 const std::string& path, const std::string& interpolation,
                 const std::vector<float>& times, const std::vector<float>& values, int type) {
  tinygltf::AnimationSampler sampler;
  sampler.input =
      add_accessor(model, times, TINYGLTF_TYPE_SCALAR, TINYGLTF_COMPONENT_TYPE_FLOAT, times.size());
  const std::size_t components = type == TINYGLTF_TYPE_VEC4 ? 4 : 3;
  sampler.output =
      add_accessor(model, values, type, TINYGLTF_COMPONENT_TYPE_FLOAT, values.size() / components);
  sampler.interpolation = interpolation;
  animation.samplers.push_back(sampler);
  tinygltf::AnimationChannel channel;
  channel.sampler = int(animation.samplers.size()) - 1;
  channel.target_node = node;
  channel.target_path = path;
  animation.channels.push_back(channel);
}

tinygltf::Node node(const char* name, std::vector<int> children) {
  tinygltf::Node n;
  n.name = name;
  n.children = std::move(children);
  return n;
}

// head -> jaw -> lip, head -> brow; node 4 draws mesh 0 with skin 0.
void add_skeleton(tinygltf::Model& model) {
  model.nodes.push_back(node("head", {1, 3}));
  model.nodes[0].translation = {0, 1.6, 0};
  model.nodes.push_back(node("jaw", {2}));
  model.nodes[1].rotation = {0.0998, 0, 0, 0.995};
  model.nodes.push_back(node("lip", {}));
  model.nodes[2].matrix = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, -0.05, 0.09, 1};
  model.nodes.push_back(node("brow", {}));
  model.nodes[3].scale = {1, 1.5, 1};
  model.nodes[3].translation = {0.03, 0.05, 0.08};
  model.nodes.push_back(node("face", {}));
  model.nodes[4].mesh = 0;
  model.nodes[4].skin = 0;
  tinygltf::Scene scene;
  scene.nodes = {0, 4};
  model.scenes.push_back(scene);
  model.defaultScene = 0;
}

tinygltf::Model skinned_model(bool variant) {
  tinygltf::Model model;
  model.asset.version = "2.0";
  model.buffers.emplace_back();
  add_skeleton(model);
  const std::vector<float> binds = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0,      -1.6f,  0,      1,
                                    1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0,      -1.6f,  0,      1,
                                    1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0,      -1.5f,  -0.1f,  1,
                                    1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, -0.03f, -1.65f, -0.08f, 1};
  tinygltf::Skin skin;
  skin.joints = {0, 1, 2, 3};
  skin.inverseBindMatrices =
      add_accessor(model, binds, TINYGLTF_TYPE_MAT4, TINYGLTF_COMPONENT_TYPE_FLOAT, 4);
  model.skins.push_back(skin);

  tinygltf::Primitive primitive;
  const std::vector<float> positions = {-0.1f, 1.5f, 0.1f, 0.1f,  1.5f, 0.1f,
                                        0.1f,  1.7f, 0.1f, -0.1f, 1.7f, 0.1f};
  primitive.attributes["POSITION"] =
      add_accessor(model, positions, TINYGLTF_TYPE_VEC3, TINYGLTF_COMPONENT_TYPE_FLOAT, 4);
  if (!variant) {
    const std::vector<float> normals = {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1};
    primitive.attributes["NORMAL"] =
        add_accessor(model, normals, TINYGLTF_TYPE_VEC3, TINYGLTF_COMPONENT_TYPE_FLOAT, 4);
    const std::vector<std::uint16_t> joints = {0, 1, 0, 0, 1, 2, 0, 0, 3, 0, 0, 0, 2, 1, 0, 0};
    primitive.attributes["JOINTS_0"] =
        add_accessor(model, joints, TINYGLTF_TYPE_VEC4, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, 4);
    const std::vector<float> weights = {0.5f, 0.5f, 0, 0, 0.7f, 0.3f, 0, 0,
                                        1,    0,    0, 0, 0.2f, 0.8f, 0, 0};
    primitive.attributes["WEIGHTS_0"] =
        add_accessor(model, weights, TINYGLTF_TYPE_VEC4, TINYGLTF_COMPONENT_TYPE_FLOAT, 4);
    const std::vector<std::uint16_t> indices = {0, 1, 2, 0, 2, 3};
    primitive.indices = add_accessor(model, indices, TINYGLTF_TYPE_SCALAR,
                                     TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, 6);
  } else {
    for (int set = 0; set < 2; ++set) {
      const std::vector<std::uint8_t> joints = {0, 1, 2, 3, 1, 2, 3, 0, 3, 0, 1, 2, 2, 1, 0, 3};
      primitive.attributes["JOINTS_" + std::to_string(set)] =
          add_accessor(model, joints, TINYGLTF_TYPE_VEC4, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, 4);
      const std::vector<std::uint8_t> weights = {64, 64, 0,  0,  128, 0, 0, 0,
                                                 32, 32, 32, 32, 255, 0, 0, 0};
      primitive.attributes["WEIGHTS_" + std::to_string(set)] = add_accessor(
          model, weights, TINYGLTF_TYPE_VEC4, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, 4, true);
    }
    // WEIGHTS_1 sparse: vertex 2's second set replaced.
    tinygltf::Accessor& sparse = model.accessors.back();
    const std::vector<std::uint8_t> index = {2, 0, 0, 0};
    const std::vector<std::uint8_t> value = {0, 255, 0, 0};
    sparse.sparse.isSparse = true;
    sparse.sparse.count = 1;
    sparse.sparse.indices.bufferView = add_view(model, index.data(), index.size());
    sparse.sparse.indices.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
    sparse.sparse.values.bufferView = add_view(model, value.data(), value.size());
    const std::vector<std::uint32_t> indices = {0, 1, 2, 2, 3, 0};
    primitive.indices =
        add_accessor(model, indices, TINYGLTF_TYPE_SCALAR, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, 6);
  }
  primitive.mode = TINYGLTF_MODE_TRIANGLES;
  tinygltf::Mesh mesh;
  mesh.primitives.push_back(primitive);
  model.meshes.push_back(mesh);

  if (!variant) {
    tinygltf::Animation animation;
    animation.name = "rom";
    add_sampler(model, animation, 1, "rotation", "LINEAR", {0, 0.5f, 1},
                {0, 0, 0, 1, 0.17f, 0, 0, 0.985f, 0, 0.05f, 0, 0.999f}, TINYGLTF_TYPE_VEC4);
    add_sampler(model, animation, 3, "translation", "STEP", {0, 0.25f},
                {0.03f, 0.05f, 0.08f, 0.03f, 0.06f, 0.08f}, TINYGLTF_TYPE_VEC3);
    add_sampler(model, animation, 2, "scale", "CUBICSPLINE", {0, 1},
                {0, 0, 0, 1, 1, 1, 0, 0, 0, 0, 0, 0, 1.2f, 1, 1, 0, 0, 0}, TINYGLTF_TYPE_VEC3);
    model.animations.push_back(animation);
  }
  return model;
}

std::string gltf_json(const tinygltf::Model& model) {
  std::ostringstream out;
  tinygltf::TinyGLTF writer;
  writer.WriteGltfSceneToStream(&model, out, false, false);
  return out.str();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: gltf_seeds <out-dir>\n");
    return 2;
  }
  const std::string out = argv[1];
  const tinygltf::Model plain = skinned_model(false);
  const tinygltf::Model variant = skinned_model(true);
  write(out + "/skinned.gltf", gltf_json(plain));
  write(out + "/skinned.glb", romface_gltf::glb_bytes(plain));
  write(out + "/variant.gltf", gltf_json(variant));
  write(out + "/variant.glb", romface_gltf::glb_bytes(variant));
  std::printf("gltf_seeds: 4 seeds in %s\n", out.c_str());
  return 0;
}
