#include "mapping_json.h"

#include "json_text.h"

#include "romface/romface.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include "errors.h"

namespace romface::pipeline {

std::string read_input_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw DataError{path + ": cannot read: " + std::strerror(errno)};
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw DataError{path + ": cannot read: " + std::strerror(errno)};
  return text.str();
}

namespace {

bool is_scalar_array(const OrderedJson& value) {
  if (!value.is_array() || value.empty()) return false;
  return std::all_of(value.begin(), value.end(),
                     [](const OrderedJson& item) { return item.is_primitive(); });
}

void dump_into(const OrderedJson& value, int depth, std::string& out) {
  const std::string indent(size_t(depth) * 2, ' '), inner(size_t(depth + 1) * 2, ' ');
  if (value.is_object()) {
    if (value.empty()) {
      out += "{}";
      return;
    }
    out += "{\n";
    size_t index = 0;
    for (auto it = value.begin(); it != value.end(); ++it, ++index) {
      out += inner + OrderedJson(it.key()).dump() + ": ";
      dump_into(it.value(), depth + 1, out);
      out += index + 1 < value.size() ? ",\n" : "\n";
    }
    out += indent + "}";
  } else if (value.is_array()) {
    if (value.empty()) {
      out += "[]";
    } else if (is_scalar_array(value)) {
      out += "[";
      for (size_t i = 0; i < value.size(); ++i) out += (i ? ", " : "") + value[i].dump();
      out += "]";
    } else {
      out += "[\n";
      for (size_t i = 0; i < value.size(); ++i) {
        out += inner;
        dump_into(value[i], depth + 1, out);
        out += i + 1 < value.size() ? ",\n" : "\n";
      }
      out += indent + "]";
    }
  } else {
    out += value.dump();
  }
}

}  // namespace

std::string dump_mapping_json(const OrderedJson& value) {
  std::string out;
  dump_into(value, 0, out);
  out += "\n";
  return out;
}

std::string float_text(double value) { return json_text::number_text(static_cast<float>(value)); }

double round_to_float(double value) { return std::strtod(float_text(value).c_str(), nullptr); }

std::string did_you_mean(const std::string& name, const std::vector<std::string>& candidates) {
  // The runtime's own rule, so the check lists the same suggestions the runtime prints.
  std::vector<const char*> names;
  for (const std::string& c : candidates) names.push_back(c.c_str());
  const int32_t best = romface_suggest_name(name.c_str(), names.data(), names.size());
  return best < 0 ? std::string() : " (did you mean \"" + candidates[size_t(best)] + "\"?)";
}

std::string in_quotes(const std::string& text) { return "\"" + text + "\""; }

}  // namespace romface::pipeline
