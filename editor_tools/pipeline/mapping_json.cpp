#include "mapping_json.h"

#include "json_text.h"

#include "romface/romface.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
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

namespace {

// The length of the UTF-8 sequence at text[at] (1 to 4 bytes), or 0 where the bytes are not UTF-8
// (a stray continuation byte, an overlong form, a surrogate, past U+10FFFF, cut short).
std::size_t utf8_length(const std::string& text, std::size_t at) {
  const auto byte = [&text](std::size_t i) { return static_cast<unsigned char>(text[i]); };
  const unsigned char lead = byte(at);
  if (lead < 0x80) return 1;
  const std::size_t length = lead >= 0xC2 && lead <= 0xDF   ? 2
                             : lead >= 0xE0 && lead <= 0xEF ? 3
                             : lead >= 0xF0 && lead <= 0xF4 ? 4
                                                            : 0;
  if (length == 0 || at + length > text.size()) return 0;
  for (std::size_t i = 1; i < length; ++i)
    if ((byte(at + i) & 0xC0) != 0x80) return 0;
  const unsigned char second = byte(at + 1);
  if ((lead == 0xE0 && second < 0xA0) || (lead == 0xED && second > 0x9F) ||
      (lead == 0xF0 && second < 0x90) || (lead == 0xF4 && second > 0x8F))
    return 0;
  return length;
}

bool is_control(unsigned char c) { return c < 0x20 || c == 0x7F; }

// The code point of the UTF-8 sequence of `length` bytes at text[at].
uint32_t code_point(const std::string& text, std::size_t at, std::size_t length) {
  const auto byte = [&text](std::size_t i) {
    return uint32_t(static_cast<unsigned char>(text[i]));
  };
  uint32_t point = length == 1 ? byte(at) : byte(at) & (0x7Fu >> length);
  for (std::size_t i = 1; i < length; ++i) point = (point << 6) | (byte(at + i) & 0x3Fu);
  return point;
}

// Characters a message shows escaped although they are UTF-8: C1 controls, and the
// bidirectional marks and overrides that would reorder the rest of the line on a terminal.
bool hides_text(uint32_t point) {
  return (point >= 0x80 && point <= 0x9F) || point == 0x200E || point == 0x200F ||
         (point >= 0x202A && point <= 0x202E) || (point >= 0x2066 && point <= 0x2069);
}

}  // namespace

std::size_t first_non_text_byte(const std::string& text) {
  for (std::size_t at = 0; at < text.size();) {
    const std::size_t length = utf8_length(text, at);
    if (length == 0 || is_control(static_cast<unsigned char>(text[at])) ||
        hides_text(code_point(text, at, length)))
      return at;
    at += length;
  }
  return std::string::npos;
}

std::string printable_text(const std::string& text, std::size_t limit) {
  std::string out;
  std::size_t shown = 0, at = 0;
  for (; at < text.size() && shown < limit; ++shown) {
    const unsigned char c = static_cast<unsigned char>(text[at]);
    const std::size_t length = utf8_length(text, at);
    if (length == 0 || is_control(c) || c == '"' || c == '\\' ||
        hides_text(code_point(text, at, length))) {
      char escaped[8];
      std::snprintf(escaped, sizeof escaped, "\\x%02x", c);
      out += escaped;
      ++at;
    } else {
      out.append(text, at, length);
      at += length;
    }
  }
  if (at < text.size()) out += "...";
  return out;
}

std::string in_quotes(const std::string& text) { return "\"" + printable_text(text) + "\""; }

}  // namespace romface::pipeline
