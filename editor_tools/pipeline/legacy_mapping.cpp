#include "legacy_mapping.h"

#include <cctype>
#include <cerrno>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>

#include "errors.h"

namespace romface::pipeline {
namespace {

constexpr int kFieldCount = 10;
const char* const kFieldNames[kFieldCount] = {
    "BoneNames", "MarkerNames", "Positional", "Rotational", "minX",
    "maxX",      "minY",        "maxY",       "minZ",       "maxZ"};
const char* const kAxisNames[3] = {"x", "y", "z"};

struct Field {
  std::string text;
  int column = 0;  // 1-based
};

bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r'; }

// Tab-separated fields (or, on a line without tabs, fields separated by runs of spaces), trimmed;
// trailing empty fields (trailing tabs) are dropped.
std::vector<Field> split_fields(const std::string& line) {
  std::vector<Field> fields;
  const bool tabs = line.find('\t') != std::string::npos;
  size_t at = 0;
  while (at <= line.size()) {
    if (!tabs)
      while (at < line.size() && is_blank(line[at])) ++at;
    if (!tabs && at >= line.size()) break;
    size_t end = tabs ? line.find('\t', at) : at;
    if (!tabs)
      while (end < line.size() && !is_blank(line[end])) ++end;
    if (end == std::string::npos) end = line.size();
    size_t begin = at, stop = end;
    while (begin < stop && is_blank(line[begin])) ++begin;
    while (stop > begin && is_blank(line[stop - 1])) --stop;
    fields.push_back(Field{line.substr(begin, stop - begin), int(begin) + 1});
    at = end + 1;
  }
  while (!fields.empty() && fields.back().text.empty()) fields.pop_back();
  return fields;
}

std::string lower(std::string text) {
  for (char& c : text) c = char(std::tolower(static_cast<unsigned char>(c)));
  return text;
}

bool all_zero(const LegacyBone& b) {
  for (int a = 0; a < 3; ++a)
    if (b.min[a] != 0.0 || b.max[a] != 0.0) return false;
  return true;
}

OrderedJson vec3(const double v[3]) { return OrderedJson::array({v[0], v[1], v[2]}); }

OrderedJson jaw_channel() {
  return OrderedJson::array(
      {OrderedJson{{"axis", "x"}, {"driver", "-y"}, {"min_deg", 0}, {"max_deg", 0}}});
}

[[noreturn]] void fail_at(const std::string& where, const Field& field, const std::string& what) {
  throw DataError{where + ":" + std::to_string(field.column) + ": " + what};
}

// Positional and Rotational: true or false each, exactly one true.
void parse_drive_flags(const std::vector<Field>& fields, const std::string& where,
                       LegacyBone& bone) {
  bool flags[2];
  for (int f = 0; f < 2; ++f) {
    const Field& field = fields[size_t(2 + f)];
    const std::string value = lower(field.text);
    if (value != "true" && value != "false")
      fail_at(where, field,
              std::string(kFieldNames[2 + f]) + " of bone " + in_quotes(bone.bone) + " is " +
                  in_quotes(field.text) + ": expected true or false");
    flags[f] = value == "true";
  }
  if (flags[0] == flags[1])
    fail_at(where, fields[2],
            "bone " + in_quotes(bone.bone) + " has Positional " + (flags[0] ? "true" : "false") +
                " and Rotational " + (flags[1] ? "true" : "false") + ": exactly one must be true");
  bone.positional = flags[0];
}

// minX maxX minY maxY minZ maxZ: finite numbers that fit a float, min <= max per axis.
void parse_limits(const std::vector<Field>& fields, const std::string& where, LegacyBone& bone) {
  for (int k = 0; k < 6; ++k) {
    const Field& field = fields[size_t(4 + k)];
    const char* name = kFieldNames[4 + k];
    errno = 0;
    char* stop = nullptr;
    const double value = field.text.empty() ? 0.0 : std::strtod(field.text.c_str(), &stop);
    if (field.text.empty() || stop != field.text.c_str() + field.text.size())
      fail_at(where, field,
              std::string(name) + " of bone " + in_quotes(bone.bone) + " is " +
                  in_quotes(field.text) + ": not a number");
    if (!std::isfinite(value) || std::fabs(value) > double(FLT_MAX))
      fail_at(where, field,
              std::string(name) + " of bone " + in_quotes(bone.bone) + " is " +
                  in_quotes(field.text) + ": not a finite number that fits a float");
    (k % 2 == 0 ? bone.min : bone.max)[k / 2] = value;
  }
  for (int a = 0; a < 3; ++a)
    if (bone.min[a] > bone.max[a])
      fail_at(where, fields[size_t(4 + 2 * a)],
              "bone " + in_quotes(bone.bone) + ": min" + char(std::toupper(kAxisNames[a][0])) +
                  " " + fields[size_t(4 + 2 * a)].text + " is greater than max" +
                  char(std::toupper(kAxisNames[a][0])) + " " + fields[size_t(5 + 2 * a)].text);
}

// One bone line of ten fields.
LegacyBone parse_bone_line(const std::vector<Field>& fields, const std::string& line,
                           int line_number, const std::string& where) {
  if (fields.size() != size_t(kFieldCount)) {
    const Field& culprit =
        fields.size() > size_t(kFieldCount) ? fields[kFieldCount] : Field{"", int(line.size()) + 1};
    fail_at(where, culprit,
            "expected " + std::to_string(kFieldCount) +
                " tab-separated fields (BoneNames MarkerNames Positional Rotational minX "
                "maxX minY maxY minZ maxZ), found " +
                std::to_string(fields.size()) +
                (fields.empty() ? "" : " (bone " + in_quotes(fields[0].text) + ")"));
  }
  for (int f = 0; f < 2; ++f) {  // names are written to JSON and quoted in messages
    const Field& name = fields[size_t(f)];
    if (name.text.empty())
      fail_at(
          where, name,
          std::string(kFieldNames[f]) + " is empty: every bone line names a bone and its marker");
    const std::size_t bad = first_non_text_byte(name.text);
    if (bad == std::string::npos) continue;
    char byte[8];
    std::snprintf(byte, sizeof byte, "0x%02X", static_cast<unsigned char>(name.text[bad]));
    fail_at(where, Field{name.text, name.column + int(bad)},
            std::string(kFieldNames[f]) + " " + in_quotes(name.text) + " holds the byte " + byte +
                ": a name is UTF-8 text without control characters");
  }
  LegacyBone bone;
  bone.line = line_number;
  bone.bone = fields[0].text;
  bone.marker = fields[1].text;
  parse_drive_flags(fields, where, bone);
  parse_limits(fields, where, bone);
  return bone;
}

}  // namespace

std::vector<LegacyBone> parse_legacy_mapping(const std::string& text, const std::string& source) {
  std::vector<LegacyBone> bones;
  std::map<std::string, int> line_of_bone;
  size_t at = 0;
  int line_number = 0;
  bool first_content = true;
  while (at < text.size()) {
    size_t end = text.find('\n', at);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(at, end - at);
    at = end + 1;
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::vector<Field> fields = split_fields(line);
    if (fields.empty()) continue;
    const std::string where = source + ":" + std::to_string(line_number);
    if (first_content) {
      first_content = false;
      if (lower(fields[0].text) == "bonenames") continue;  // the header line
    }
    LegacyBone bone = parse_bone_line(fields, line, line_number, where);
    const auto earlier = line_of_bone.find(bone.bone);
    if (earlier != line_of_bone.end())
      fail_at(where, fields[0],
              "bone " + in_quotes(bone.bone) + " is listed twice (also on line " +
                  std::to_string(earlier->second) + "): a bone is driven once");
    line_of_bone.emplace(bone.bone, line_number);
    bones.push_back(bone);
  }
  if (bones.empty())
    throw DataError{source +
                    ": no bone lines (expected BoneNames MarkerNames Positional "
                    "Rotational minX maxX minY maxY minZ maxZ, tab-separated)"};
  return bones;
}

std::vector<std::string> mirror_names(const std::string& name) {
  std::vector<std::string> names;
  const auto add = [&](const std::string& candidate) {
    if (candidate != name) names.push_back(candidate);
  };
  const size_t n = name.size();
  // Prefix: "RInnerEyebrow", "L_brow", "r.cheek".
  if (n >= 2 && (name[0] == 'L' || name[0] == 'R' || name[0] == 'l' || name[0] == 'r') &&
      (std::isupper(static_cast<unsigned char>(name[1])) || name[1] == '_' || name[1] == '.')) {
    std::string m = name;
    m[0] = name[0] == 'L' ? 'R' : name[0] == 'R' ? 'L' : name[0] == 'l' ? 'r' : 'l';
    add(m);
  }
  // Suffix: "oris03.L", "brow_r".
  if (n >= 2 && (name[n - 2] == '.' || name[n - 2] == '_')) {
    const char c = name[n - 1];
    const char swapped = c == 'L' ? 'R' : c == 'R' ? 'L' : c == 'l' ? 'r' : c == 'r' ? 'l' : 0;
    if (swapped) add(name.substr(0, n - 1) + swapped);
  }
  // Words: "LeftCheek" <-> "RightCheek".
  for (const auto& pair : {std::pair<const char*, const char*>{"Left", "Right"},
                           {"Right", "Left"},
                           {"left", "right"},
                           {"right", "left"}}) {
    const size_t at = name.find(pair.first);
    if (at != std::string::npos)
      add(name.substr(0, at) + pair.second + name.substr(at + std::string(pair.first).size()));
  }
  return names;
}

namespace {

// The mapping's fields before its bones.
void mapping_header(OrderedJson& m, const std::string& source, const std::string& method) {
  m["format"] = "romface.mapping";
  m["version"] = 1;
  m["name"] = "imported from " + printable_text(source, std::string::npos);
  m["description"] =
      "Converted by `romface mapping import` from the thesis' legacy mapping text format "
      "(Foley 2012, Appendix B). Limits are model-space positions in metres, as the file gives "
      "them.";
  m["_comment"] =
      "Capture and model share their axes; scale is left out, so it comes from the profile's "
      "units. Review the bones with a \"_comment\": the import changed or could not carry "
      "something over.";
  m["method"] = method;
  m["capture_to_model"] = OrderedJson{{"axes", OrderedJson::array({"x", "y", "z"})}};
  m["limits_space"] = "model";
  m["bones"] = OrderedJson::array();
}

// A legacy bone being imported: its warnings go to `warnings` prefixed with where it is.
struct BoneImport {
  const LegacyBone& bone;
  std::string where;
  std::vector<std::string>& warnings;
  std::string comment;  // the entry's "_comment", when the import changed something

  void warn(const std::string& what) { warnings.push_back(where + ": " + what); }
};

const LegacyBone* find_mirror(const LegacyBone& b,
                              const std::map<std::string, const LegacyBone*>& by_name) {
  for (const std::string& name : mirror_names(b.bone)) {
    const auto found = by_name.find(name);
    if (found != by_name.end()) return found->second;
  }
  return nullptr;
}

// Whether a bone is imported as positional: a rotational bone with position limits whose mirror
// is positional is taken for a mistake in the file.
bool imported_positional(BoneImport& in, const std::map<std::string, const LegacyBone*>& by_name) {
  const LegacyBone& b = in.bone;
  if (b.positional) return true;
  if (all_zero(b)) {
    in.comment =
        "Rotational in the legacy file, which left all its limits at zero: a rotation "
        "about x driven by -y with min_deg = max_deg = 0, so it does not move until its "
        "angle limits are set.";
    in.warn(
        "rotational with all limits zero: imported as a rotation about \"x\" driven by "
        "\"-y\" with min_deg = max_deg = 0: set its angle limits (min_deg, max_deg)");
    return false;
  }
  const LegacyBone* mirror = find_mirror(b, by_name);
  if (mirror && mirror->positional) {
    in.comment = "Marked rotational in the legacy file while its mirror " + mirror->bone +
                 " is positional and its limits are positions: imported as positional with "
                 "its limits.";
    in.warn("marked rotational but its mirror " + in_quotes(mirror->bone) + " (line " +
            std::to_string(mirror->line) +
            ") is positional: imported as positional with its limits");
    return true;
  }
  in.comment =
      "Marked rotational in the legacy file, whose limits are positions: imported as "
      "a rotation about x driven by -y with no angle range; its position limits "
      "were dropped. Set min_deg and max_deg.";
  in.warn(
      "rotational with position limits: its limits were dropped; imported as a rotation "
      "about \"x\" driven by \"-y\" with min_deg = max_deg = 0: set its angle limits");
  return false;
}

// Warnings for a positional bone's locked axes (all of them: locked at the model origin).
void check_locked_axes(BoneImport& in) {
  const LegacyBone& b = in.bone;
  if (all_zero(b)) {
    in.comment =
        "All limits are zero in the legacy file: the bone is locked at the model "
        "origin. Set its limits.";
    in.warn("all limits are zero: the bone is locked at the model origin; set its limits");
    return;
  }
  for (int a = 0; a < 3; ++a)
    if (b.min[a] == b.max[a])
      in.warn(std::string("axis ") + kAxisNames[a] +
              " is locked (min == max == " + float_text(b.min[a]) + ")");
}

OrderedJson bone_entry(const LegacyBone& b, const std::map<std::string, const LegacyBone*>& by_name,
                       const std::string& source, std::vector<std::string>& warnings) {
  BoneImport in{
      b, source + ":" + std::to_string(b.line) + ": bone " + in_quotes(b.bone), warnings, {}};
  const bool positional = imported_positional(in, by_name);
  if (positional) check_locked_axes(in);
  OrderedJson entry;
  if (!in.comment.empty()) entry["_comment"] = in.comment;
  entry["bone"] = b.bone;
  entry["drive"] = positional ? "position" : "rotation";
  entry["marker"] = b.marker;
  if (positional) entry["limits"] = OrderedJson{{"min", vec3(b.min)}, {"max", vec3(b.max)}};
  else entry["rotation"] = jaw_channel();
  return entry;
}

}  // namespace

LegacyImport import_legacy_mapping(const std::vector<LegacyBone>& bones, const std::string& source,
                                   const std::string& method) {
  std::map<std::string, const LegacyBone*> by_name;
  for (const LegacyBone& b : bones) by_name.emplace(b.bone, &b);
  LegacyImport result;
  mapping_header(result.mapping, source, method);
  for (const LegacyBone& b : bones)
    result.mapping["bones"].push_back(bone_entry(b, by_name, source, result.warnings));
  return result;
}

}  // namespace romface::pipeline
