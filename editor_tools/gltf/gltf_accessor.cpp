#include "gltf_accessor.h"

#include <algorithm>
#include <cstdint>
#include <cstring>

#include <tiny_gltf.h>

namespace romface_gltf {
namespace {

const char* type_name(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR:
      return "SCALAR";
    case TINYGLTF_TYPE_VEC2:
      return "VEC2";
    case TINYGLTF_TYPE_VEC3:
      return "VEC3";
    case TINYGLTF_TYPE_VEC4:
      return "VEC4";
    case TINYGLTF_TYPE_MAT2:
      return "MAT2";
    case TINYGLTF_TYPE_MAT3:
      return "MAT3";
    case TINYGLTF_TYPE_MAT4:
      return "MAT4";
    default:
      return "unknown";
  }
}

const char* component_type_name(int component_type) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
      return "BYTE";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return "UNSIGNED_BYTE";
    case TINYGLTF_COMPONENT_TYPE_SHORT:
      return "SHORT";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
      return "UNSIGNED_SHORT";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
      return "UNSIGNED_INT";
    case TINYGLTF_COMPONENT_TYPE_FLOAT:
      return "FLOAT";
    default:
      return "unknown";
  }
}

size_t component_size(int component_type) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
      return 2;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT:
      return 4;
    default:
      return 0;
  }
}

// Numbers per element of `accessor` (1 scalar .. 16 mat4), -1 for an unknown type.
int element_components(const tinygltf::Accessor& accessor) {
  return accessor.type < 0
             ? -1
             : tinygltf::GetNumComponentsInType(static_cast<std::uint32_t>(accessor.type));
}

// The stride between elements of `accessor` in its view (its element size when the view has
// none).
size_t element_stride(const tinygltf::Model& model, const tinygltf::Accessor& accessor,
                      size_t element_size) {
  const tinygltf::BufferView* view =
      accessor.bufferView >= 0 && accessor.bufferView < static_cast<int>(model.bufferViews.size())
          ? &model.bufferViews[static_cast<size_t>(accessor.bufferView)]
          : nullptr;
  return view && view->byteStride != 0 ? view->byteStride : element_size;
}

double read_component(const unsigned char* bytes, int component_type, bool normalized) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      std::int8_t v;
      std::memcpy(&v, bytes, 1);
      return normalized ? std::max(v / 127.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return normalized ? bytes[0] / 255.0 : bytes[0];
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      std::int16_t v;
      std::memcpy(&v, bytes, 2);
      return normalized ? std::max(v / 32767.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      std::uint16_t v;
      std::memcpy(&v, bytes, 2);
      return normalized ? v / 65535.0 : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
      std::uint32_t v;
      std::memcpy(&v, bytes, 4);
      return v;
    }
    default: {
      float v;
      std::memcpy(&v, bytes, 4);
      return static_cast<double>(v);
    }
  }
}

// offset + stride * (count - 1) + element_size: the end of `count` elements (0 for none); false
// when it overflows.
bool span_end(size_t offset, size_t stride, size_t element_size, size_t count, size_t& end) {
  end = 0;
  if (count == 0) return true;
  size_t last = 0;
  return !__builtin_mul_overflow(stride, count - 1, &last) &&
         !__builtin_add_overflow(last, offset, &last) &&
         !__builtin_add_overflow(last, element_size, &end);
}

// Checks that `count` elements of `element_size` bytes, `stride` apart, starting `offset` bytes
// into the view, lie inside the view and the view inside its buffer; returns the first byte or
// nullptr.
const unsigned char* view_data(const tinygltf::Model& model, int view_index, size_t offset,
                               size_t stride, size_t element_size, size_t count,
                               std::string& error) {
  if (view_index < 0 || view_index >= static_cast<int>(model.bufferViews.size())) {
    error = "bufferView " + std::to_string(view_index) + " does not exist";
    return nullptr;
  }
  const tinygltf::BufferView& view = model.bufferViews[static_cast<size_t>(view_index)];
  if (view.buffer < 0 || view.buffer >= static_cast<int>(model.buffers.size())) {
    error = "bufferViews[" + std::to_string(view_index) + "]: buffer " +
            std::to_string(view.buffer) + " does not exist";
    return nullptr;
  }
  const std::vector<unsigned char>& data = model.buffers[static_cast<size_t>(view.buffer)].data;
  error = view_outside_buffer(static_cast<size_t>(view_index), view.byteOffset, view.byteLength,
                              static_cast<size_t>(view.buffer), data.size());
  if (!error.empty()) return nullptr;
  size_t needed = 0;
  const bool representable = span_end(offset, stride, element_size, count, needed);
  if (!representable || needed > view.byteLength) {
    error =
        "bufferViews[" + std::to_string(view_index) +
        "]: " + (representable ? std::to_string(needed) : "more than " + std::to_string(SIZE_MAX)) +
        " bytes needed (" + std::to_string(count) + " elements of " + std::to_string(element_size) +
        " bytes, " + std::to_string(stride) + " apart, from byte " + std::to_string(offset) +
        "), the view has " + std::to_string(view.byteLength);
    return nullptr;
  }
  return data.data() + view.byteOffset + offset;
}

// The accessor's type and component type against those the caller allows.
bool check_accessor_types(const tinygltf::Accessor& accessor, const std::string& where,
                          std::initializer_list<int> allowed_types,
                          std::initializer_list<int> allowed_component_types, std::string& error) {
  if (std::find(allowed_types.begin(), allowed_types.end(), accessor.type) == allowed_types.end()) {
    error = where + ": type " + type_name(accessor.type) + " is not expected here (expected " +
            type_name(*allowed_types.begin()) + ")";
    return false;
  }
  if (std::find(allowed_component_types.begin(), allowed_component_types.end(),
                accessor.componentType) == allowed_component_types.end()) {
    error = where + ": component type " + component_type_name(accessor.componentType) +
            " is not allowed here";
    return false;
  }
  return true;
}

// The dense elements from the accessor's buffer view (none: they stay zero).
bool read_dense(const tinygltf::Model& model, const tinygltf::Accessor& accessor,
                const std::string& where, AccessorData& out, std::string& error) {
  if (accessor.bufferView < 0) return true;
  const size_t components = static_cast<size_t>(out.components);
  const size_t size = component_size(accessor.componentType);
  const size_t element_size = size * components;
  const size_t stride = element_stride(model, accessor, element_size);
  const unsigned char* bytes = view_data(model, accessor.bufferView, accessor.byteOffset, stride,
                                         element_size, out.count, error);
  if (!bytes) {
    error = where + ": " + error;
    return false;
  }
  for (size_t element = 0; element < out.count; ++element)
    for (size_t component = 0; component < components; ++component)
      out.values[element * components + component] = read_component(
          bytes + element * stride + component * size, accessor.componentType, accessor.normalized);
  return true;
}

// The sparse indices' and values' bytes of `accessor` (isSparse), checked: unsigned index type,
// at most as many substitutions as elements, both inside their views.
bool sparse_data(const tinygltf::Model& model, const tinygltf::Accessor& accessor,
                 const std::string& where, const unsigned char*& indices,
                 const unsigned char*& values, std::string& error) {
  const size_t element_size = component_size(accessor.componentType) *
                              static_cast<size_t>(std::max(element_components(accessor), 0));
  const int index_type = accessor.sparse.indices.componentType;
  const size_t index_size = component_size(index_type);
  if (index_size == 0 || index_type == TINYGLTF_COMPONENT_TYPE_FLOAT ||
      index_type == TINYGLTF_COMPONENT_TYPE_BYTE || index_type == TINYGLTF_COMPONENT_TYPE_SHORT) {
    error = where + ".sparse.indices: component type " + component_type_name(index_type) +
            " is not an unsigned integer type";
    return false;
  }
  if (accessor.sparse.count < 0 || static_cast<size_t>(accessor.sparse.count) > accessor.count) {
    error = where + ".sparse.count: " + std::to_string(accessor.sparse.count) +
            " substitutions, the accessor has " + std::to_string(accessor.count) + " elements";
    return false;
  }
  const size_t sparse_count = static_cast<size_t>(accessor.sparse.count);
  indices = view_data(model, accessor.sparse.indices.bufferView,
                      static_cast<size_t>(std::max(accessor.sparse.indices.byteOffset, 0)),
                      index_size, index_size, sparse_count, error);
  values = indices ? view_data(model, accessor.sparse.values.bufferView,
                               static_cast<size_t>(std::max(accessor.sparse.values.byteOffset, 0)),
                               element_size, element_size, sparse_count, error)
                   : nullptr;
  if (!values) {
    error = where + ".sparse: " + error;
    return false;
  }
  return true;
}

// The sparse substitutions over the dense elements: unsigned indices, each of an element.
bool apply_sparse(const tinygltf::Model& model, const tinygltf::Accessor& accessor,
                  const std::string& where, AccessorData& out, std::string& error) {
  if (!accessor.sparse.isSparse) return true;
  const unsigned char* indices = nullptr;
  const unsigned char* values = nullptr;
  if (!sparse_data(model, accessor, where, indices, values, error)) return false;
  const size_t components = static_cast<size_t>(out.components);
  const size_t size = component_size(accessor.componentType);
  const size_t element_size = size * components;
  const int index_type = accessor.sparse.indices.componentType;
  const size_t index_size = component_size(index_type);
  for (size_t entry = 0; entry < static_cast<size_t>(accessor.sparse.count); ++entry) {
    const double target = read_component(indices + entry * index_size, index_type, false);
    if (target >= static_cast<double>(out.count)) {
      error = where + ".sparse.indices[" + std::to_string(entry) + "]: element " +
              std::to_string(static_cast<std::uint64_t>(target)) + " is out of range";
      return false;
    }
    const size_t element = static_cast<size_t>(target);
    for (size_t component = 0; component < components; ++component)
      out.values[element * components + component] =
          read_component(values + entry * element_size + component * size, accessor.componentType,
                         accessor.normalized);
  }
  return true;
}

// accessors[index]: a known type and component type, its elements inside its view (or, without
// a view, at most kMaxZeroFilledValues numbers), its sparse data inside theirs.
bool check_accessor(const tinygltf::Model& model, size_t index, std::string& error) {
  const tinygltf::Accessor& accessor = model.accessors[index];
  const std::string where = "accessors[" + std::to_string(index) + "]";
  const size_t size = component_size(accessor.componentType);
  const int components = element_components(accessor);
  if (size == 0 || components <= 0) {
    error = where + ": " +
            (size == 0 ? "component type " + std::to_string(accessor.componentType)
                       : "type " + std::to_string(accessor.type)) +
            " is not a glTF accessor " + (size == 0 ? "component type" : "type");
    return false;
  }
  const size_t element_size = size * static_cast<size_t>(components);
  if (accessor.bufferView >= 0) {
    if (!view_data(model, accessor.bufferView, accessor.byteOffset,
                   element_stride(model, accessor, element_size), element_size, accessor.count,
                   error)) {
      error = where + ": " + error;
      return false;
    }
  } else if (accessor.count > kMaxZeroFilledValues / static_cast<size_t>(components)) {
    error = where + ": " + std::to_string(accessor.count) + " " + type_name(accessor.type) +
            " elements without a bufferView (zeros) hold more than the " +
            std::to_string(kMaxZeroFilledValues) + " numbers allowed";
    return false;
  }
  const unsigned char* indices = nullptr;
  const unsigned char* values = nullptr;
  return !accessor.sparse.isSparse || sparse_data(model, accessor, where, indices, values, error);
}

// accessor's "VEC4 of UNSIGNED_BYTE" (", not normalized" for integer weights), when it breaks
// the glTF 2.0 rule for JOINTS_n (VEC4 of UNSIGNED_BYTE or UNSIGNED_SHORT) or WEIGHTS_n (VEC4 of
// FLOAT, or of UNSIGNED_BYTE or UNSIGNED_SHORT normalized); "" when it keeps it.
std::string skin_attribute_fault(const tinygltf::Accessor& accessor, bool joints) {
  const int c = accessor.componentType;
  const bool small_unsigned =
      c == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE || c == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
  const bool ok =
      accessor.type == TINYGLTF_TYPE_VEC4 &&
      (joints ? small_unsigned
              : c == TINYGLTF_COMPONENT_TYPE_FLOAT || (small_unsigned && accessor.normalized));
  if (ok) return std::string();
  const std::string what =
      std::string(type_name(accessor.type)) + " of " +
      (component_type_name(c) == std::string("unknown") ? "component type " + std::to_string(c)
                                                        : std::string(component_type_name(c)));
  return what + (!joints && small_unsigned && !accessor.normalized ? ", not normalized" : "");
}

}  // namespace

bool check_skin_attributes(const tinygltf::Model& model, std::string& error) {
  for (size_t m = 0; m < model.meshes.size(); ++m) {
    const tinygltf::Mesh& mesh = model.meshes[m];
    for (size_t p = 0; p < mesh.primitives.size(); ++p) {
      for (const auto& [name, index] : mesh.primitives[p].attributes) {
        const bool joints = name.rfind("JOINTS_", 0) == 0;
        if (!joints && name.rfind("WEIGHTS_", 0) != 0) continue;
        const std::string where = "meshes[" + std::to_string(m) + "]" +
                                  (mesh.name.empty() ? "" : " (\"" + mesh.name + "\")") +
                                  ".primitives[" + std::to_string(p) + "].attributes." + name +
                                  ": accessors[" + std::to_string(index) + "]";
        if (index < 0 || index >= static_cast<int>(model.accessors.size())) {
          error = where + " does not exist";
          return false;
        }
        const std::string fault =
            skin_attribute_fault(model.accessors[static_cast<size_t>(index)], joints);
        if (fault.empty()) continue;
        error = where + " is " + fault + "; glTF allows " + (joints ? "JOINTS_n" : "WEIGHTS_n") +
                " only as " +
                (joints ? "VEC4 of UNSIGNED_BYTE or UNSIGNED_SHORT"
                        : "VEC4 of FLOAT, or of UNSIGNED_BYTE or UNSIGNED_SHORT normalized");
        return false;
      }
    }
  }
  return true;
}

std::string view_outside_buffer(size_t view, std::uint64_t offset, std::uint64_t length,
                                size_t buffer, std::uint64_t buffer_bytes) {
  if (offset <= buffer_bytes && length <= buffer_bytes - offset) return std::string();
  const std::string end =
      offset > UINT64_MAX - length ? "past 2^64" : std::to_string(offset + length);
  return "bufferViews[" + std::to_string(view) + "]: bytes " + std::to_string(offset) + " to " +
         end + " lie outside buffers[" + std::to_string(buffer) + "] (" +
         std::to_string(buffer_bytes) + " bytes)";
}

bool check_buffer_bounds(const tinygltf::Model& model, std::string& error) {
  for (size_t view = 0; view < model.bufferViews.size(); ++view)
    if (!view_data(model, static_cast<int>(view), 0, 1, 0, 0, error)) return false;
  for (size_t accessor = 0; accessor < model.accessors.size(); ++accessor)
    if (!check_accessor(model, accessor, error)) return false;
  return true;
}

bool read_accessor(const tinygltf::Model& model, int accessor_index,
                   std::initializer_list<int> allowed_types,
                   std::initializer_list<int> allowed_component_types, AccessorData& out,
                   std::string& error) {
  const std::string where = "accessors[" + std::to_string(accessor_index) + "]";
  if (accessor_index < 0 || accessor_index >= static_cast<int>(model.accessors.size())) {
    error = where + " does not exist";
    return false;
  }
  const tinygltf::Accessor& accessor = model.accessors[static_cast<size_t>(accessor_index)];
  if (!check_accessor_types(accessor, where, allowed_types, allowed_component_types, error) ||
      !check_accessor(model, static_cast<size_t>(accessor_index), error))  // before allocating
    return false;
  out = AccessorData();
  out.count = accessor.count;
  out.components = element_components(accessor);
  out.component_type = accessor.componentType;
  out.normalized = accessor.normalized;
  out.values.assign(out.count * static_cast<size_t>(out.components), 0.0);
  return read_dense(model, accessor, where, out, error) &&
         apply_sparse(model, accessor, where, out, error);
}

}  // namespace romface_gltf
