// Text for JSON error messages, shared by the runtime's loaders and the editor tools' mapping
// checks, so both name paths, values and types the same way ("bones[3].limits.min[1]: expected a
// number, found a string"), and locate them alike ("file:12:7: ..."); the nesting limit every
// JSON reader applies (kMaxDepth). Header-only and internal: built into the runtime and the tools,
// never installed.
#pragma once

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace romface::json_text {

// "a" + "b" -> "a.b" ("" + "b" -> "b").
inline std::string field_path(const std::string& parent, const std::string& key) {
  return parent.empty() ? key : parent + "." + key;
}

// "a" + 3 -> "a[3]".
inline std::string index_path(const std::string& parent, std::size_t index) {
  return parent + "[" + std::to_string(index) + "]";
}

// The shortest decimal form that reads back as the same double ("0.1", not
// "0.10000000000000001"); "nan", "inf", "-inf".
inline std::string number_text(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char buffer[40];
  for (int precision = 6; precision <= 17; ++precision) {
    std::snprintf(buffer, sizeof buffer, "%.*g", precision, value);
    if (std::strtod(buffer, nullptr) == value) break;
  }
  return buffer;
}

// The same for a float: the shortest form that reads back as the same float ("0.03").
inline std::string number_text(float value) {
  if (!std::isfinite(value)) return number_text(double(value));
  char buffer[40];
  for (int precision = 6; precision <= 9; ++precision) {
    std::snprintf(buffer, sizeof buffer, "%.*g", precision, double(value));
    if (std::strtof(buffer, nullptr) == value) break;
  }
  return buffer;
}

// The most levels of arrays and objects one JSON document may nest, in every reader (the
// runtime's loaders, the tools' JSON and glTF readers). Deeper text is refused, saying where:
// nothing this project reads comes near (a mapping nests 5 levels), and the limit keeps
// recursive consumers (tinygltf's extras) off the stack's end and every reader linear.
constexpr std::size_t kMaxDepth = 1000;

// What a reader says about text nested deeper than kMaxDepth.
inline std::string too_deep_text() {
  return "arrays and objects nested deeper than " + std::to_string(kMaxDepth) + " levels";
}

// The offset of the first '[' or '{' outside a string that opens level max_depth + 1, or `size`
// when none does. One pass, no allocation: exact on text that is JSON up to that point (a
// parser that stopped there), a cheap pre-scan on any other (whatever it says, a parser would
// refuse text it gets wrong).
inline std::size_t too_deep_offset(const char* data, std::size_t size,
                                   std::size_t max_depth = kMaxDepth) {
  std::size_t depth = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < size; ++i) {
    const char c = data[i];
    if (in_string) {
      if (c == '\\') ++i;  // the escaped character cannot end the string
      else if (c == '"') in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > max_depth) return i;
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
  return size;
}

// The 1-based line and column (in bytes) of byte `offset` of `data`.
struct TextLocation {
  int line = 1;
  int column = 1;
};
inline TextLocation locate(const char* data, std::size_t offset) {
  TextLocation at;
  std::size_t line_start = 0;
  for (std::size_t i = 0; i < offset; ++i)
    if (data[i] == '\n') {
      ++at.line;
      line_start = i + 1;
    }
  at.column = static_cast<int>(offset - line_start) + 1;
  return at;
}

// A message as the runtime's romface_error carries it: "<source>:<line>:<column>: <path>: <what>"
// (line, column and path when known: line 0, column 0 and "" leave them out).
inline std::string located_message(const std::string& source, int line, int column,
                                   const std::string& path, const std::string& what) {
  std::string prefix = source;
  if (line > 0) {
    prefix += ":" + std::to_string(line);
    if (column > 0) prefix += ":" + std::to_string(column);
  }
  if (!path.empty()) prefix += (prefix.empty() ? "" : ": ") + path;
  return prefix.empty() ? what : prefix + ": " + what;
}

// "\"name\"".
inline std::string in_quotes(const std::string& text) { return "\"" + text + "\""; }

// What a JSON value is, for "expected X, found Y" messages: "a string", "an array of 2 elements".
inline std::string describe(const nlohmann::json& value) {
  using Type = nlohmann::json::value_t;
  switch (value.type()) {
    case Type::null:
      return "null";
    case Type::boolean:
      return value.get<bool>() ? "true" : "false";
    case Type::string:
      return "a string";
    case Type::number_integer:
    case Type::number_unsigned:
    case Type::number_float:
      return "a number";
    case Type::object:
      return "an object";
    case Type::array:
      return value.size() == 1 ? "an array of 1 element"
                               : "an array of " + std::to_string(value.size()) + " elements";
    default:
      return "a " + std::string(value.type_name());
  }
}

}  // namespace romface::json_text
