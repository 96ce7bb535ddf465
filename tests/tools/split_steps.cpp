// Behaviour at the seams of the readers' steps (issue 11 split them into named functions): the
// TRC number parser's three paths agree, a row's line ending is checked after its fields, the
// C3D frame range weighs TRIAL against the header, and a glTF accessor's sparse substitutions
// and an animation channel's keys are checked after its dense data and its path.
#include <catch2/catch.hpp>

#include <tiny_gltf.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "c3d.h"
#include "c3d_builder.h"
#include "gltf_accessor.h"
#include "gltf_model.h"
#include "gltf_readers.h"
#include "trc.h"

using romface::tools::Take;
using romface::tools::TakeError;

namespace {

std::string trc_with_rows(const std::vector<std::string>& rows, std::size_t markers) {
  std::string text =
      "PathFileType\t4\t(X/Y/Z)\ttake.trc\n"
      "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames\n"
      "60\t60\t" + std::to_string(rows.size()) + "\t" + std::to_string(markers) + "\tmm\t60\t1\t" +
      std::to_string(rows.size()) + "\n"
      "Frame#\tTime";
  for (std::size_t m = 0; m < markers; ++m) text += "\tM" + std::to_string(m + 1) + "\t\t";
  text += "\n\t";
  for (std::size_t m = 0; m < markers; ++m) {
    const std::string n = std::to_string(m + 1);
    text += "\tX" + n + "\tY" + n + "\tZ" + n;
  }
  text += "\n\n";
  for (const std::string& row : rows) text += row;
  return text;
}

}  // namespace

TEST_CASE("TRC numbers parse the same mid-file (8-byte path) and at the very end (scalar and general paths)") {
  // The same fields on a row with plenty of bytes behind it and on the last, unterminated row:
  // short plain decimals, an 8-digit integer part (past the 8-byte path), an exponent, a '+'.
  const std::string fields = "1.5\t-0.25\t12345678.5\t1e2\t+3\t0.1";
  const std::string text =
      trc_with_rows({"1\t0.000\t" + fields + "\n", "2\t0.017\t" + fields + "\n", "3\t0.033\t" + fields}, 2);
  Take take;
  TakeError error;
  REQUIRE(romface::tools::parse_trc(text, "take.trc", take, error));
  REQUIRE(take.frame_count() == 3);
  const double expected[6] = {1.5, -0.25, 12345678.5, 100.0, 3.0, 0.1};
  for (std::size_t f = 0; f < 3; ++f)
    for (std::size_t c = 0; c < 6; ++c) {
      INFO("frame " << f << " column " << c);
      CHECK(take.positions[f * 6 + c] == expected[c]);
    }
  CHECK(take.times[2] == 0.033);
  CHECK(take.frame_numbers[2] == 3);
}

TEST_CASE("TRC: a carriage return not followed by a newline inside a row is an error at its place") {
  const std::string text = trc_with_rows({"1\t0.000\t1.5\t2.5\r3.5\n", "2\t0.017\t1.6\t2.6\t3.6\n"}, 1);
  Take take;
  TakeError error;
  REQUIRE_FALSE(romface::tools::parse_trc(text, "take.trc", take, error));
  CHECK(error.line == 7);
  CHECK(error.message == "unexpected carriage return inside a row");
}

TEST_CASE("C3D: TRIAL fields that disagree with a usable header give a warning and the header's count") {
  romface_test::C3dBuilder b;
  b.points = 2;
  b.frames = 10;
  b.trial_fields = true;
  b.header_frames_override = 8;  // the header says 8 frames, TRIAL and POINT:FRAMES say 10
  const std::vector<unsigned char> bytes = b.build();
  Take take;
  TakeError error;
  romface::tools::C3dInfo info;
  REQUIRE(romface::tools::parse_c3d(bytes.data(), bytes.size(), "t.c3d", take, error, {}, &info));
  CHECK(info.declared_frames == 8);
  CHECK(take.frame_count() == 8);
  bool warned = false;
  for (const std::string& w : take.warnings)
    warned = warned || w == "t.c3d: TRIAL:ACTUAL_START_FIELD..END_FIELD give 10 frames but the header says 8; "
                            "the header's count is used";
  CHECK(warned);
}

namespace {

void put_floats(std::vector<unsigned char>& data, std::initializer_list<float> values) {
  for (float v : values) {
    unsigned char bytes[4];
    std::memcpy(bytes, &v, 4);
    data.insert(data.end(), bytes, bytes + 4);
  }
}

void put_u16(std::vector<unsigned char>& data, std::initializer_list<std::uint16_t> values) {
  for (std::uint16_t v : values) {
    data.push_back(static_cast<unsigned char>(v & 0xff));
    data.push_back(static_cast<unsigned char>(v >> 8));
  }
}

int add_view(tinygltf::Model& model, std::size_t offset, std::size_t length) {
  tinygltf::BufferView view;
  view.buffer = 0;
  view.byteOffset = offset;
  view.byteLength = length;
  model.bufferViews.push_back(view);
  return static_cast<int>(model.bufferViews.size()) - 1;
}

// Buffer: 3 dense SCALAR floats (1, 2, 3) at 0, sparse indices (u16: 2, then `second`) at 12,
// sparse values (10, 20) at 16.
tinygltf::Model sparse_model(std::uint16_t second) {
  tinygltf::Model model;
  model.buffers.emplace_back();
  std::vector<unsigned char>& data = model.buffers[0].data;
  put_floats(data, {1.0f, 2.0f, 3.0f});
  put_u16(data, {2, second});
  put_floats(data, {10.0f, 20.0f});
  tinygltf::Accessor accessor;
  accessor.bufferView = add_view(model, 0, 12);
  accessor.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
  accessor.type = TINYGLTF_TYPE_SCALAR;
  accessor.count = 3;
  accessor.sparse.isSparse = true;
  accessor.sparse.count = 2;
  accessor.sparse.indices.bufferView = add_view(model, 12, 4);
  accessor.sparse.indices.byteOffset = 0;
  accessor.sparse.indices.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
  accessor.sparse.values.bufferView = add_view(model, 16, 8);
  accessor.sparse.values.byteOffset = 0;
  model.accessors.push_back(accessor);
  return model;
}

}  // namespace

TEST_CASE("glTF accessor: sparse values replace dense ones, an index past the elements is refused") {
  romface_gltf::AccessorData out;
  std::string error;
  REQUIRE(romface_gltf::read_accessor(sparse_model(0), 0, {TINYGLTF_TYPE_SCALAR}, {TINYGLTF_COMPONENT_TYPE_FLOAT},
                                      out, error));
  CHECK(out.values == std::vector<double>{20.0, 2.0, 10.0});

  CHECK_FALSE(romface_gltf::read_accessor(sparse_model(3), 0, {TINYGLTF_TYPE_SCALAR},
                                          {TINYGLTF_COMPONENT_TYPE_FLOAT}, out, error));
  CHECK(error == "accessors[0].sparse.indices[1]: element 3 is out of range");

  CHECK_FALSE(romface_gltf::read_accessor(sparse_model(0), 0, {TINYGLTF_TYPE_VEC3}, {TINYGLTF_COMPONENT_TYPE_FLOAT},
                                          out, error));
  CHECK(error == "accessors[0]: type SCALAR is not expected here (expected VEC3)");
}

namespace {

// One node, one animation with one translation channel: times (accessor 0) and VEC3 values
// (accessor 1) under `interpolation`.
tinygltf::Model animation_model(std::initializer_list<float> times, std::size_t value_keys,
                                const std::string& interpolation, const std::string& path = "translation") {
  tinygltf::Model model;
  model.nodes.emplace_back();
  model.buffers.emplace_back();
  std::vector<unsigned char>& data = model.buffers[0].data;
  put_floats(data, times);
  const std::size_t times_bytes = data.size();
  for (std::size_t k = 0; k < value_keys * 3; ++k) put_floats(data, {static_cast<float>(k)});
  tinygltf::Accessor input;
  input.bufferView = add_view(model, 0, times_bytes);
  input.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
  input.type = TINYGLTF_TYPE_SCALAR;
  input.count = times.size();
  model.accessors.push_back(input);
  tinygltf::Accessor output;
  output.bufferView = add_view(model, times_bytes, data.size() - times_bytes);
  output.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
  output.type = TINYGLTF_TYPE_VEC3;
  output.count = value_keys;
  model.accessors.push_back(output);
  tinygltf::Animation animation;
  tinygltf::AnimationSampler sampler;
  sampler.input = 0;
  sampler.output = 1;
  sampler.interpolation = interpolation;
  animation.samplers.push_back(sampler);
  tinygltf::AnimationChannel channel;
  channel.sampler = 0;
  channel.target_node = 0;
  channel.target_path = path;
  animation.channels.push_back(channel);
  model.animations.push_back(animation);
  return model;
}

}  // namespace

TEST_CASE("glTF animation: cubic-spline keys hold three values each, times must increase, paths are known") {
  romface_gltf::GltfModel out;
  out.nodes.resize(1);
  std::string error;
  REQUIRE(romface_gltf::read_gltf_animations(animation_model({0.0f, 0.5f}, 6, "CUBICSPLINE"), out, error));
  REQUIRE(out.animations.size() == 1);
  REQUIRE(out.animations[0].channels.size() == 1);
  CHECK(out.animations[0].channels[0].interpolation == romface_gltf::AnimationInterpolation::cubic_spline);
  CHECK(out.animations[0].channels[0].components_per_key == 3);
  CHECK(out.animations[0].channels[0].values.size() == 18);
  CHECK(out.animations[0].duration == 0.5f);

  out.animations.clear();
  CHECK_FALSE(romface_gltf::read_gltf_animations(animation_model({0.0f, 0.5f}, 4, "CUBICSPLINE"), out, error));
  CHECK(error == "animations[0].channels[0]: 4 output values do not match 2 keys");

  out.animations.clear();
  CHECK_FALSE(romface_gltf::read_gltf_animations(animation_model({0.0f, 0.5f, 0.5f}, 3, "LINEAR"), out, error));
  CHECK(error == "animations[0].channels[0] sampler input[2]: key times must be finite and strictly increasing");

  out.animations.clear();
  CHECK_FALSE(romface_gltf::read_gltf_animations(animation_model({0.0f}, 1, "LINEAR", "skew"), out, error));
  CHECK(error == "animations[0].channels[0].target.path: unknown path \"skew\"");

  out.animations.clear();
  CHECK_FALSE(romface_gltf::read_gltf_animations(animation_model({0.0f}, 1, "SMOOTH"), out, error));
  CHECK(error == "animations[0].channels[0]: unknown interpolation \"SMOOTH\"");
}
