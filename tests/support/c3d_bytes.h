// Test support: a C3D file's bytes read without the project's reader, to check what the writer
// wrote: header words, the parameter section's header, its records found by walking the offsets
// (each record checked to lie inside the section), and the float frame data.
#pragma once

#include <cstdint>
#include <cstring>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace romface_test {

struct C3dParameter {
  std::string group;
  std::string name;
  int type = 0;  // -1 char, 1 byte, 2 int16, 4 float
  std::vector<int> dims;
  std::string data;
  std::string description;

  std::size_t count() const {
    std::size_t n = 1;
    for (int d : dims) n *= static_cast<std::size_t>(d);
    return n;
  }
  std::int16_t int16(std::size_t i = 0) const {
    std::int16_t v;
    std::memcpy(&v, data.data() + 2 * i, 2);
    return v;
  }
  std::uint16_t uint16(std::size_t i = 0) const { return static_cast<std::uint16_t>(int16(i)); }
  float real(std::size_t i = 0) const {
    float v;
    std::memcpy(&v, data.data() + 4 * i, 4);
    return v;
  }
  // A char parameter as text (1 dimension), or its i-th string (2 dimensions), padding kept.
  std::string text(std::size_t i = 0) const {
    if (dims.size() <= 1) return data;
    const std::size_t width = static_cast<std::size_t>(dims[0]);
    return data.substr(i * width, width);
  }
};

struct C3dGroup {
  std::string name;
  int id = 0;  // as stored (negative)
  std::string description;
};

struct C3dBytes {
  std::string bytes;
  unsigned parameter_section_header[4] = {0, 0, 0, 0};
  std::vector<C3dGroup> groups;
  std::vector<C3dParameter> parameters;  // in file order
  std::vector<int> offsets;              // every record's offset word, in file order

  std::uint16_t word(std::size_t n) const {  // 1-based 16-bit header word
    std::uint16_t v;
    std::memcpy(&v, bytes.data() + 2 * (n - 1), 2);
    return v;
  }
  float header_float(std::size_t n) const {  // the float at words n, n+1
    float v;
    std::memcpy(&v, bytes.data() + 2 * (n - 1), 4);
    return v;
  }
  const C3dParameter* find(const std::string& group, const std::string& name) const {
    for (const C3dParameter& p : parameters)
      if (p.group == group && p.name == name) return &p;
    return nullptr;
  }
  const C3dParameter& at(const std::string& group, const std::string& name) const {
    const C3dParameter* p = find(group, name);
    if (!p) throw std::runtime_error("no parameter " + group + ":" + name);
    return *p;
  }
  // The float at word `index` (0-based, 4 per point) of frame `frame` (0-based).
  float data(std::size_t data_block, std::size_t points, std::size_t frame, std::size_t index) const {
    float v;
    std::memcpy(&v, bytes.data() + (data_block - 1) * 512 + (frame * points * 4 + index) * 4, 4);
    return v;
  }
};

// Parses the header and walks the parameter records by their offsets. Throws on anything that
// does not add up (a record outside the section, a parameter of an unknown group).
inline C3dBytes parse_c3d_bytes(const std::string& bytes) {
  C3dBytes out;
  out.bytes = bytes;
  if (bytes.size() < 1024) throw std::runtime_error("shorter than two blocks");
  const std::size_t start = (static_cast<unsigned char>(bytes[0]) - 1) * 512;
  for (int i = 0; i < 4; ++i) out.parameter_section_header[i] = static_cast<unsigned char>(bytes[start + i]);
  const std::size_t end = start + out.parameter_section_header[2] * 512;
  if (end > bytes.size()) throw std::runtime_error("parameter blocks past the end of the file");
  std::map<int, std::string> group_names;
  std::vector<C3dParameter> pending;  // parameters seen before their group
  std::size_t at = start + 4;
  for (;;) {
    if (at + 4 > end) throw std::runtime_error("record past the parameter section");
    const int name_length = std::abs(static_cast<signed char>(bytes[at]));
    const int id = static_cast<signed char>(bytes[at + 1]);
    if (name_length == 0) throw std::runtime_error("record with an empty name");
    const std::string name = bytes.substr(at + 2, static_cast<std::size_t>(name_length));
    const std::size_t offset_at = at + 2 + static_cast<std::size_t>(name_length);
    std::int16_t offset;
    std::memcpy(&offset, bytes.data() + offset_at, 2);
    out.offsets.push_back(offset);
    std::size_t p = offset_at + 2;
    if (id < 0) {
      C3dGroup group;
      group.name = name;
      group.id = id;
      const std::size_t length = static_cast<unsigned char>(bytes[p]);
      group.description = bytes.substr(p + 1, length);
      p += 1 + length;
      group_names[-id] = name;
      out.groups.push_back(group);
    } else {
      C3dParameter parameter;
      parameter.name = name;
      parameter.group = std::to_string(id);
      parameter.type = static_cast<signed char>(bytes[p]);
      const int dims = static_cast<unsigned char>(bytes[p + 1]);
      p += 2;
      for (int d = 0; d < dims; ++d) parameter.dims.push_back(static_cast<unsigned char>(bytes[p++]));
      const std::size_t size = parameter.count() * static_cast<std::size_t>(std::abs(parameter.type));
      parameter.data = bytes.substr(p, size);
      p += size;
      const std::size_t length = static_cast<unsigned char>(bytes[p]);
      parameter.description = bytes.substr(p + 1, length);
      p += 1 + length;
      out.parameters.push_back(parameter);
    }
    if (p > end) throw std::runtime_error("record " + name + " runs past the parameter section");
    if (offset == 0) break;
    if (offset_at + static_cast<std::size_t>(offset) != p)
      throw std::runtime_error("record " + name + ": its offset does not point just past it");
    at = offset_at + static_cast<std::size_t>(offset);
  }
  for (C3dParameter& parameter : out.parameters) {
    const auto group = group_names.find(std::stoi(parameter.group));
    if (group == group_names.end()) throw std::runtime_error("parameter " + parameter.name + " of no group");
    parameter.group = group->second;
  }
  return out;
}

}  // namespace romface_test
