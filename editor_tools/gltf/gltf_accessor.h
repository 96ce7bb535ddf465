// Reads a glTF accessor (strided, normalised or not, sparse or not) into doubles, with every
// offset and size checked against its buffer. Doubles hold every glTF component type exactly.
#pragma once

#include <cstddef>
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

// Returns false with `error` saying what is wrong ("accessors[3]: type VEC3, expected VEC4").
bool read_accessor(const tinygltf::Model& model, int accessor_index,
                   std::initializer_list<int> allowed_types,
                   std::initializer_list<int> allowed_component_types, AccessorData& out,
                   std::string& error);

}  // namespace romface_gltf
