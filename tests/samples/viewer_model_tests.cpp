// The viewer's GL-free half: glTF loading (bundled MakeHuman head and small synthetic files
// covering other component types) and skeleton posing.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>

#include "animation_sampler.h"
#include "contact_sheet.h"
#include "gltf_model.h"
#include "runtime_skeleton.h"
#include "sample_data.h"
#include "skeleton_pose.h"

using namespace romface_gltf;
using romface_test::kSampleModel;

namespace {


float max_abs_difference(const glm::mat4& a, const glm::mat4& b) {
  float largest = 0.0f;
  for (int column = 0; column < 4; ++column)
    for (int row = 0; row < 4; ++row) largest = std::fmax(largest, std::fabs(a[column][row] - b[column][row]));
  return largest;
}

glm::vec3 skin_vertex(const SkinnedMesh& mesh, const std::vector<glm::mat4>& skinning,
                      size_t vertex) {
  glm::vec4 result(0.0f);
  for (int set = 0; set < 2; ++set)
    for (int slot = 0; slot < 4; ++slot)
      result += mesh.weights[set][vertex][slot] *
                (skinning[mesh.joints[set][vertex][slot]] * glm::vec4(mesh.positions[vertex], 1.0f));
  return glm::vec3(result);
}

std::string base64(const std::vector<unsigned char>& bytes) {
  static const char* const kAlphabet =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (size_t i = 0; i < bytes.size(); i += 3) {
    const unsigned value = (unsigned(bytes[i]) << 16) |
                           (i + 1 < bytes.size() ? unsigned(bytes[i + 1]) << 8 : 0u) |
                           (i + 2 < bytes.size() ? unsigned(bytes[i + 2]) : 0u);
    out += kAlphabet[(value >> 18) & 63];
    out += kAlphabet[(value >> 12) & 63];
    out += i + 1 < bytes.size() ? kAlphabet[(value >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? kAlphabet[value & 63] : '=';
  }
  return out;
}

template <typename T>
void append(std::vector<unsigned char>& bytes, const T& value) {
  const auto* raw = reinterpret_cast<const unsigned char*>(&value);
  bytes.insert(bytes.end(), raw, raw + sizeof(T));
}

// A one-triangle glTF with three joints listed child-first, a non-joint node above the skeleton
// root, a matrix node, unsigned byte joints, normalised unsigned byte weights, unsigned byte
// indices, no normals and one rotation animation. `joint_of_vertex_2` lets a test break it.
std::string write_synthetic_gltf(const std::string& name, int joint_of_vertex_2 = 2) {
  std::vector<unsigned char> bytes;
  const float positions[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  for (float value : positions) append(bytes, value);                       // 0..36
  const unsigned char joints[12] = {0, 0, 0, 0, 1, 2, 0, 0,
                                    static_cast<unsigned char>(joint_of_vertex_2), 0, 0, 0};
  bytes.insert(bytes.end(), joints, joints + 12);                           // 36..48
  const unsigned char weights[12] = {255, 0, 0, 0, 128, 127, 0, 0, 255, 0, 0, 0};
  bytes.insert(bytes.end(), weights, weights + 12);                         // 48..60
  const unsigned char indices[4] = {0, 1, 2, 0};                            // 60..64 (padded)
  bytes.insert(bytes.end(), indices, indices + 4);
  const float times[2] = {0.0f, 2.0f};
  for (float value : times) append(bytes, value);                           // 64..72
  const float rotations[8] = {0, 0, 0, 1, 0, 0, 0.7071068f, 0.7071068f};
  for (float value : rotations) append(bytes, value);                       // 72..104

  const std::string json = R"({
  "asset": {"version": "2.0"},
  "scene": 0,
  "scenes": [{"nodes": [4, 3]}],
  "nodes": [
    {"name": "root", "matrix": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,1,0,1], "children": [1]},
    {"name": "child", "translation": [0, 0.5, 0], "children": [2]},
    {"name": "grandchild", "translation": [0, 0.25, 0]},
    {"name": "mesh", "mesh": 0, "skin": 0},
    {"name": "scene_root", "translation": [1, 0, 0], "children": [0]}
  ],
  "skins": [{"joints": [2, 0, 1]}],
  "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "JOINTS_0": 1, "WEIGHTS_0": 2},
                              "indices": 3}]}],
  "animations": [{"name": "nod", "samplers": [{"input": 4, "output": 5}],
                  "channels": [{"sampler": 0, "target": {"node": 1, "path": "rotation"}}]}],
  "accessors": [
    {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
     "min": [0,0,0], "max": [1,1,0]},
    {"bufferView": 1, "componentType": 5121, "count": 3, "type": "VEC4"},
    {"bufferView": 2, "componentType": 5121, "normalized": true, "count": 3, "type": "VEC4"},
    {"bufferView": 3, "componentType": 5121, "count": 3, "type": "SCALAR"},
    {"bufferView": 4, "componentType": 5126, "count": 2, "type": "SCALAR", "min": [0], "max": [2]},
    {"bufferView": 5, "componentType": 5126, "count": 2, "type": "VEC4"}
  ],
  "bufferViews": [
    {"buffer": 0, "byteOffset": 0, "byteLength": 36},
    {"buffer": 0, "byteOffset": 36, "byteLength": 12},
    {"buffer": 0, "byteOffset": 48, "byteLength": 12},
    {"buffer": 0, "byteOffset": 60, "byteLength": 3},
    {"buffer": 0, "byteOffset": 64, "byteLength": 8},
    {"buffer": 0, "byteOffset": 72, "byteLength": 32}
  ],
  "buffers": [{"byteLength": 104, "uri": "data:application/octet-stream;base64,)" +
                           base64(bytes) + R"("}]
})";
  const std::string path = std::string(ROMFACE_TEST_TMP_DIR) + "/" + name;
  std::ofstream(path) << json;
  return path;
}

}  // namespace

TEST_CASE("the bundled MakeHuman head loads with its skin") {
  GltfModel model;
  std::string error;
  REQUIRE(load_gltf_model(kSampleModel, model, error));
  CHECK(error.empty());
  CHECK(model.mesh.positions.size() == 4038);
  CHECK(model.mesh.normals.size() == 4038);
  CHECK_FALSE(model.mesh.normals_computed);
  CHECK(model.mesh.indices.size() == 24048);
  REQUIRE(model.joints.size() == 63);
  CHECK(model.joints[0].name == "neck01");
  CHECK(model.joints[0].parent == -1);
  const int jaw = model.find_joint("jaw");
  const int head = model.find_joint("head");
  REQUIRE(jaw >= 0);
  REQUIRE(head >= 0);
  CHECK(model.joints[static_cast<size_t>(jaw)].parent == head);
  CHECK(model.find_joint("no such joint") == -1);
  CHECK(model.nodes.size() == 64);
  CHECK(model.animations.empty());
  // +Y up, metres: a head is roughly 0.15-0.3 m in every direction.
  const glm::vec3 size = model.mesh.bounds_max - model.mesh.bounds_min;
  CHECK(size.x > 0.1f);
  CHECK(size.x < 0.35f);
  CHECK(size.y > size.x);
  for (size_t vertex = 0; vertex < model.mesh.positions.size(); ++vertex) {
    const float sum = glm::dot(model.mesh.weights[0][vertex], glm::vec4(1.0f)) +
                      glm::dot(model.mesh.weights[1][vertex], glm::vec4(1.0f));
    REQUIRE(sum == Approx(1.0f).margin(1e-5));
    for (int set = 0; set < 2; ++set)
      for (int slot = 0; slot < 4; ++slot) REQUIRE(model.mesh.joints[set][vertex][slot] < 63u);
  }
}

TEST_CASE("the head's rest pose gives identity skinning matrices") {
  GltfModel model;
  std::string error;
  REQUIRE(load_gltf_model(kSampleModel, model, error));
  SkeletonPoser poser;
  REQUIRE(poser.create(model, error));
  const std::vector<LocalTransform> rest = model.rest_pose();
  poser.pose(rest.data(), rest.size());
  for (size_t joint = 0; joint < model.joints.size(); ++joint) {
    INFO("joint " << model.joints[joint].name);
    CHECK(max_abs_difference(poser.skinning_matrices()[joint], glm::mat4(1.0f)) < 1e-5f);
  }
}

TEST_CASE("opening the jaw moves the chin and not the forehead") {
  GltfModel model;
  std::string error;
  REQUIRE(load_gltf_model(kSampleModel, model, error));
  SkeletonPoser poser;
  REQUIRE(poser.create(model, error));
  std::vector<LocalTransform> pose = model.rest_pose();
  const size_t jaw = static_cast<size_t>(model.find_joint("jaw"));
  pose[jaw].rotation = glm::angleAxis(glm::radians(15.0f), glm::vec3(1, 0, 0));
  poser.pose(pose.data(), pose.size());
  // Chin: the lowest vertex near the midline, front half; forehead: the highest front vertex.
  size_t chin = 0, forehead = 0;
  const SkinnedMesh& mesh = model.mesh;
  const float mid_z = 0.5f * (mesh.bounds_min.z + mesh.bounds_max.z);
  for (size_t vertex = 0; vertex < mesh.positions.size(); ++vertex) {
    const glm::vec3& p = mesh.positions[vertex];
    if (std::fabs(p.x) > 0.01f || p.z < mid_z) continue;
    if (p.y < mesh.positions[chin].y || std::fabs(mesh.positions[chin].x) > 0.01f) chin = vertex;
    if (p.y > mesh.positions[forehead].y || std::fabs(mesh.positions[forehead].x) > 0.01f)
      forehead = vertex;
  }
  const glm::vec3 chin_moved = skin_vertex(mesh, poser.skinning_matrices(), chin);
  const glm::vec3 forehead_moved = skin_vertex(mesh, poser.skinning_matrices(), forehead);
  CHECK(chin_moved.y < mesh.positions[chin].y - 0.005f);  // down by more than 5 mm
  CHECK(glm::length(forehead_moved - mesh.positions[forehead]) < 1e-5f);
}

TEST_CASE("a synthetic glTF with byte joints, normalised byte weights and no normals loads") {
  GltfModel model;
  std::string error;
  REQUIRE(load_gltf_model(write_synthetic_gltf("synthetic.gltf"), model, error));
  REQUIRE(model.joints.size() == 3);
  CHECK(model.joints[0].name == "grandchild");
  CHECK(model.joints[1].name == "root");
  CHECK(model.joints[2].name == "child");
  CHECK(model.joints[0].parent == 2);
  CHECK(model.joints[1].parent == -1);
  CHECK(model.joints[2].parent == 1);
  CHECK(model.joints[1].rest_local.translation == glm::vec3(0, 1, 0));  // from the matrix
  CHECK(max_abs_difference(model.joints[1].root_parent_world,
                           glm::translate(glm::mat4(1.0f), glm::vec3(1, 0, 0))) < 1e-6f);
  CHECK(model.nodes[0].parent == 4);
  CHECK(model.mesh.normals_computed);
  CHECK(model.mesh.normals[0].z == Approx(1.0f));
  CHECK(model.mesh.indices == std::vector<std::uint32_t>{0, 1, 2});
  CHECK(model.mesh.weights[0][1].x == Approx(128.0f / 255.0f));
  CHECK(model.mesh.weights[0][1].y == Approx(127.0f / 255.0f));
  CHECK(model.mesh.joints[0][1] == glm::uvec4(1, 2, 0, 0));

  REQUIRE(model.animations.size() == 1);
  const Animation& animation = model.animations[0];
  CHECK(animation.name == "nod");
  CHECK(animation.duration == 2.0f);
  REQUIRE(animation.channels.size() == 1);
  CHECK(animation.channels[0].target_node == 1);
  CHECK(animation.channels[0].path == AnimationPath::rotation);
  CHECK(animation.channels[0].interpolation == AnimationInterpolation::linear);
  CHECK(animation.channels[0].components_per_key == 4);
  CHECK(animation.channels[0].values.size() == 8);

  SkeletonPoser poser;
  REQUIRE(poser.create(model, error));
  const std::vector<LocalTransform> rest = model.rest_pose();
  poser.pose(rest.data(), rest.size());
  // scene_root (1,0,0) + root (0,1,0) + child (0,0.5,0) + grandchild (0,0.25,0).
  CHECK(glm::vec3(poser.model_matrices()[0][3]) == glm::vec3(1.0f, 1.75f, 0.0f));
}

TEST_CASE("load errors name the file and the culprit") {
  GltfModel model;
  std::string error;
  SECTION("missing file") {
    const std::string path = std::string(ROMFACE_TEST_TMP_DIR) + "/no_such_file.glb";
    CHECK_FALSE(load_gltf_model(path, model, error));
    CHECK(error.rfind(path + ": ", 0) == 0);
  }
  SECTION("not glTF") {
    const std::string path = std::string(ROMFACE_TEST_TMP_DIR) + "/not_gltf.gltf";
    std::ofstream(path) << "this is not json";
    CHECK_FALSE(load_gltf_model(path, model, error));
    CHECK(error.rfind(path + ": ", 0) == 0);
  }
  SECTION("a joint index outside the skin") {
    const std::string path = write_synthetic_gltf("bad_joint.gltf", 7);
    CHECK_FALSE(load_gltf_model(path, model, error));
    CHECK_THAT(error, Catch::Contains(path + ": "));
    CHECK_THAT(error, Catch::Contains("JOINTS_0[2]: joint 7 is not in the skin (3 joints)"));
  }
}

TEST_CASE("skeleton poses: any joint order, parents before children") {
  std::string error;
  SkeletonPoser poser;
  // Joint 1 is the root, 2 its child, 0 the grandchild.
  REQUIRE(poser.create({2, -1, 1}, std::vector<glm::mat4>(3, glm::mat4(1.0f)), {}, error));
  std::vector<LocalTransform> locals(3);
  for (LocalTransform& local : locals) local.translation = glm::vec3(0, 1, 0);
  locals[1].rotation = glm::angleAxis(glm::radians(90.0f), glm::vec3(0, 0, 1));
  poser.pose(locals.data(), locals.size());
  // The root's +Y turns into -X: the chain goes (0,1,0) -> (-1,1,0) -> (-2,1,0).
  const glm::vec3 grandchild(poser.model_matrices()[0][3]);
  CHECK(grandchild.x == Approx(-2.0f));
  CHECK(grandchild.y == Approx(1.0f));

  SECTION("skinning = model * inverse bind") {
    const glm::mat4 inverse_bind = glm::translate(glm::mat4(1.0f), glm::vec3(0, -3, 0));
    REQUIRE(poser.create({2, -1, 1}, {inverse_bind, glm::mat4(1.0f), glm::mat4(1.0f)}, {}, error));
    poser.pose(locals.data(), locals.size());
    CHECK(max_abs_difference(poser.skinning_matrices()[0],
                             poser.model_matrices()[0] * inverse_bind) < 1e-6f);
  }
}

TEST_CASE("skeleton errors name the joint") {
  std::vector<int> order;
  std::string error;
  CHECK_FALSE(build_evaluation_order({1, 0}, order, error));
  CHECK(error == "joint 0 is on a parent cycle");
  CHECK_FALSE(build_evaluation_order({-1, 5}, order, error));
  CHECK_THAT(error, Catch::StartsWith("joint 1: parent 5"));
  CHECK_FALSE(build_evaluation_order({0}, order, error));
  CHECK_THAT(error, Catch::StartsWith("joint 0: parent 0"));
  REQUIRE(build_evaluation_order({-1, 0, 0, 2}, order, error));
  CHECK(order == std::vector<int>{0, 1, 2, 3});  // already parents first: unchanged
  REQUIRE(build_evaluation_order({2, -1, 1}, order, error));
  CHECK(order == std::vector<int>{1, 2, 0});
}

TEST_CASE("animations sample into joint local transforms") {
  GltfModel model;
  std::string error;
  REQUIRE(load_gltf_model(write_synthetic_gltf("animated.gltf"), model, error));
  CHECK(find_animation(model, "nod") == 0);
  CHECK(find_animation(model, "0") == 0);
  CHECK(find_animation(model, "1") == -1);
  CHECK(find_animation(model, "shake") == -1);
  const size_t child = static_cast<size_t>(model.find_joint("child"));
  std::vector<LocalTransform> pose = model.rest_pose();
  // Keys: identity at 0 s, 90 degrees about Z at 2 s.
  sample_animation(model, model.animations[0], 1.0f, pose);
  CHECK(glm::degrees(glm::angle(pose[child].rotation)) == Approx(45.0f).margin(1e-3));
  CHECK(glm::axis(pose[child].rotation).z == Approx(1.0f));
  CHECK(pose[child].translation == glm::vec3(0.0f, 0.5f, 0.0f));  // not animated: rest
  sample_animation(model, model.animations[0], 5.0f, pose);        // clamped to the last key
  CHECK(glm::degrees(glm::angle(pose[child].rotation)) == Approx(90.0f).margin(1e-3));
  sample_animation(model, model.animations[0], -1.0f, pose);
  CHECK(glm::degrees(glm::angle(pose[child].rotation)) == Approx(0.0f).margin(1e-3));
}

TEST_CASE("the head's joints become a runtime skeleton description") {
  GltfModel model;
  std::string error;
  REQUIRE(load_gltf_model(kSampleModel, model, error));
  const RuntimeSkeleton skeleton(model);
  const romface_skeleton_desc& desc = skeleton.desc();
  REQUIRE(desc.bone_count == 63);
  for (size_t bone = 0; bone < desc.bone_count; ++bone) {
    CHECK(desc.bone_names[bone] == model.joints[bone].name);
    CHECK(desc.parents[bone] == model.joints[bone].parent);
    const LocalTransform back = from_romface_transform(desc.rest_pose[bone]);
    CHECK(back.translation == model.joints[bone].rest_local.translation);
    CHECK(back.rotation == model.joints[bone].rest_local.rotation);
    CHECK(back.scale == model.joints[bone].rest_local.scale);
  }
  const size_t jaw = static_cast<size_t>(model.find_joint("jaw"));
  CHECK(desc.rest_pose[jaw].rotation[3] == 1.0f);  // (x, y, z, w): identity rest rotation
}

TEST_CASE("a contact sheet puts frames in a grid, shrunk by a box filter, in order") {
  using romface_viewer::ContactSheet;
  // 5 frames of 40x20 in a 3-column grid of tiles at most 60 / 3 = 20 px wide: 20x10 tiles.
  ContactSheet sheet(40, 20, 5, 60);
  CHECK(sheet.columns() == 3);
  CHECK(sheet.tile_width() == 20);
  CHECK(sheet.tile_height() == 10);
  CHECK(sheet.width() == 60);
  CHECK(sheet.height() == 20);
  for (int frame = 0; frame < 5; ++frame) {
    // Frame k: left half grey level 10k, right half 200; every other pixel row of the left half
    // at 10k + 20 (the filter averages them to 10k + 10).
    std::vector<unsigned char> rgba(40 * 20 * 4);
    for (int y = 0; y < 20; ++y)
      for (int x = 0; x < 40; ++x) {
        const auto level = static_cast<unsigned char>(x < 20 ? 10 * frame + (y % 2) * 20 : 200);
        unsigned char* p = &rgba[(size_t(y) * 40 + size_t(x)) * 4];
        p[0] = p[1] = p[2] = level;
        p[3] = 255;
      }
    sheet.add(rgba);
  }
  sheet.add(std::vector<unsigned char>(40 * 20 * 4, 7));  // a sixth frame: ignored
  const auto at = [&](int x, int y) { return sheet.pixels()[(size_t(y) * 60 + size_t(x)) * 4]; };
  for (int frame = 0; frame < 5; ++frame) {
    INFO(frame);
    const int x0 = (frame % 3) * 20, y0 = (frame / 3) * 10;
    CHECK(int(at(x0 + 2, y0 + 4)) == 10 * frame + 10);
    CHECK(int(at(x0 + 15, y0 + 4)) == 200);
  }
  // The empty sixth tile shows the first frame's background (its top-left pixel).
  CHECK(int(at(45, 15)) == 0);
}
