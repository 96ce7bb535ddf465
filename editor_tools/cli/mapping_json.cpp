#include "mapping_json.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include "command.h"

namespace romface::cli {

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

// Optimal string alignment distance, letters compared case-insensitively (as the runtime does).
size_t edit_distance(const std::string& a, const std::string& b) {
  const auto same = [](char x, char y) {
    return std::tolower(static_cast<unsigned char>(x)) ==
           std::tolower(static_cast<unsigned char>(y));
  };
  const size_t w = b.size() + 1;
  std::vector<size_t> d((a.size() + 1) * w);
  for (size_t i = 0; i <= a.size(); ++i) d[i * w] = i;
  for (size_t j = 0; j <= b.size(); ++j) d[j] = j;
  for (size_t i = 1; i <= a.size(); ++i)
    for (size_t j = 1; j <= b.size(); ++j) {
      size_t best = std::min({d[(i - 1) * w + j] + 1, d[i * w + j - 1] + 1,
                              d[(i - 1) * w + j - 1] + (same(a[i - 1], b[j - 1]) ? 0 : 1)});
      if (i > 1 && j > 1 && same(a[i - 1], b[j - 2]) && same(a[i - 2], b[j - 1]))
        best = std::min(best, d[(i - 2) * w + j - 2] + 1);
      d[i * w + j] = best;
    }
  return d[a.size() * w + b.size()];
}

}  // namespace

std::string dump_mapping_json(const OrderedJson& value) {
  std::string out;
  dump_into(value, 0, out);
  out += "\n";
  return out;
}

std::string float_text(double value) {
  if (!std::isfinite(value)) return value != value ? "nan" : (value > 0 ? "inf" : "-inf");
  const float f = static_cast<float>(value);
  char buffer[40];
  for (int precision = 6; precision <= 9; ++precision) {
    std::snprintf(buffer, sizeof buffer, "%.*g", precision, double(f));
    if (std::strtof(buffer, nullptr) == f) break;
  }
  return buffer;
}

double round_to_float(double value) { return std::strtod(float_text(value).c_str(), nullptr); }

std::string did_you_mean(const std::string& name, const std::vector<std::string>& candidates) {
  std::string best;
  size_t best_distance = SIZE_MAX;
  for (const std::string& candidate : candidates) {
    const size_t d = edit_distance(name, candidate);
    if (d < best_distance) {
      best_distance = d;
      best = candidate;
    }
  }
  const size_t allowed = std::max<size_t>(1, name.size() / 3);
  if (best.empty() || best_distance > allowed) return std::string();
  return " (did you mean \"" + best + "\"?)";
}

std::string in_quotes(const std::string& text) { return "\"" + text + "\""; }

}  // namespace romface::cli
