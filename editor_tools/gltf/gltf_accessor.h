// Reads a glTF accessor (strided, normalised or not, sparse or not) into doubles, with every
// offset and size checked against its buffer. Doubles hold every glTF component type exactly.
#pragma once

#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <string>
#include <vector>

namespace tinygltf {
class Model;
}

namespace romface_gltf {

struct AccessorData {
  size_t count = 0;            // elements
  int components = 0;          // per element: 1 scalar .. 16 mat4
  int component_type = 0;      // TINYGLTF_COMPONENT_TYPE_*
  bool normalized = false;     // if true, values are already mapped to [0, 1] or [-1, 1]
  std::vector<double> values;  // count * components; matrices column-major
};

// The most numbers an accessor without a bufferView (zeros, perhaps with sparse substitutions)
// may hold: its size comes from no data in the file, so it is bounded here (16,777,216 numbers,
// 128 MB as doubles).
constexpr size_t kMaxZeroFilledValues = size_t(1) << 24;

// "bufferViews[<view>]: bytes <offset> to <end> lie outside buffers[<buffer>] (<bytes> bytes)"
// when they do, "" when the view fits.
std::string view_outside_buffer(size_t view, std::uint64_t offset, std::uint64_t length,
                                size_t buffer, std::uint64_t buffer_bytes);

// Every buffer view inside its buffer; every accessor of a known type and component type, its
// elements (offset + stride * (count - 1) + element size) inside its buffer view, its sparse
// indices and values inside theirs, and without a bufferView at most kMaxZeroFilledValues
// numbers. load_tinygltf runs it once, so every reader, and bake's copy of the model, only ever
// sees accessors that fit. False with the culprit's glTF path ("accessors[5]: bufferViews[2]:
// 640000000 bytes needed ...").
bool check_buffer_bounds(const tinygltf::Model& model, std::string& error);

// Every mesh primitive's JOINTS_n accessor a VEC4 of UNSIGNED_BYTE or UNSIGNED_SHORT, every
// WEIGHTS_n a VEC4 of FLOAT or of normalized UNSIGNED_BYTE or UNSIGNED_SHORT (glTF 2.0).
// load_tinygltf runs it before check_buffer_bounds, so a file with float joints is refused for
// them ("meshes[0] ("Head").primitives[0].attributes.JOINTS_0: accessors[2] is VEC4 of FLOAT;
// glTF allows JOINTS_n only as VEC4 of UNSIGNED_BYTE or UNSIGNED_SHORT"), not for the bytes its
// buffer view then lacks.
bool check_skin_attributes(const tinygltf::Model& model, std::string& error);

// Returns false with `error` saying what is wrong ("accessors[3]: type VEC3, expected VEC4").
bool read_accessor(const tinygltf::Model& model, int accessor_index,
                   std::initializer_list<int> allowed_types,
                   std::initializer_list<int> allowed_component_types, AccessorData& out,
                   std::string& error);

}  // namespace romface_gltf
