// Text for JSON error messages, shared by the runtime's loaders and the editor tools' mapping
// checks, so both name paths, values and types the same way ("bones[3].limits.min[1]: expected a
// number, found a string"). Header-only and internal: built into the runtime and the tools, never
// installed.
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
