#include "mapping_check.h"

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <map>
#include <optional>
#include <cstdio>
#include <cstdlib>

#include "json_document.h"
#include "json_text.h"
#include "mapping_json.h"
#include "mapping_vocabulary.h"

namespace romface::cli {

const char* severity_name(Severity severity) {
  switch (severity) {
    case Severity::error:
      return "error";
    case Severity::warning:
      return "warning";
    case Severity::info:
      return "info";
  }
  return "error";
}

SkeletonInfo skeleton_info(const romface_skeleton_desc& skeleton) {
  const size_t n = skeleton.bone_count;
  SkeletonInfo info;
  info.names.resize(n);
  info.rest_model.resize(n);
  std::vector<glm::dmat3> linear(n, glm::dmat3(1.0));
  std::vector<glm::dvec3> translation(n, glm::dvec3(0.0));
  std::vector<int> state(n, 0);  // 0 not done, 1 in progress, 2 done
  // Parents first, by recursion on demand; a cycle leaves the bone at its local rest.
  std::vector<size_t> stack;
  for (size_t start = 0; start < n; ++start) {
    stack.push_back(start);
    while (!stack.empty()) {
      const size_t b = stack.back();
      if (state[b] == 2) {
        stack.pop_back();
        continue;
      }
      const int32_t parent = skeleton.parents[b];
      const bool has_parent = parent >= 0 && size_t(parent) < n && size_t(parent) != b;
      if (has_parent && state[size_t(parent)] == 0) {
        state[b] = 1;
        stack.push_back(size_t(parent));
        continue;
      }
      const romface_transform& rest = skeleton.rest_pose[b];
      const glm::dquat q(double(rest.rotation[3]), double(rest.rotation[0]),
                         double(rest.rotation[1]), double(rest.rotation[2]));
      glm::dmat3 local = glm::mat3_cast(q);
      for (int a = 0; a < 3; ++a) local[a] *= double(rest.scale[a]);
      const glm::dvec3 t(double(rest.translation[0]), double(rest.translation[1]),
                         double(rest.translation[2]));
      if (has_parent && state[size_t(parent)] == 2) {
        linear[b] = linear[size_t(parent)] * local;
        translation[b] = linear[size_t(parent)] * t + translation[size_t(parent)];
      } else {
        linear[b] = local;
        translation[b] = t;
      }
      state[b] = 2;
      stack.pop_back();
    }
  }
  for (size_t b = 0; b < n; ++b) {
    info.names[b] = skeleton.bone_names[b] ? skeleton.bone_names[b] : "";
    info.rest_model[b] = {translation[b].x, translation[b].y, translation[b].z};
  }
  return info;
}

namespace {

using Json = OrderedJson;

// The format's words, the runtime's copy (runtime/shared/mapping_vocabulary.h).
using namespace mapping_vocabulary;

// Paths, values and types worded as the runtime's loaders word them.
using json_text::describe;
using json_text::number_text;
std::string field(const std::string& parent, const std::string& key) { return json_text::field_path(parent, key); }
std::string index(const std::string& parent, size_t i) { return json_text::index_path(parent, i); }

// Builds the document in key order, remembering keys written twice (the first value is kept
// out of the way: the second overwrites it, as the problem is reported anyway).
class Walker {
 public:
  Walker(const CheckOptions& options) : options_(options) {}

  std::vector<Problem> problems;

  void walk(const Json& doc) {
    if (!doc.is_object()) {
      error("", "expected a JSON object at the top level, found " + describe(doc));
      return;
    }
    const Json* format = find(doc, "format");
    if (!format) {
      error("format", "required field \"format\" is missing (expected \"romface.mapping\")");
      return;
    }
    if (!format->is_string()) {
      error("format", "expected a string, found " + describe(*format));
      return;
    }
    if (format->get<std::string>() != "romface.mapping") {
      error("format", "format is " + in_quotes(format->get<std::string>()) +
                          ", expected \"romface.mapping\"");
      return;
    }
    const Json* version = find(doc, "version");
    if (!version) {
      error("version", "required field \"version\" is missing");
      return;
    }
    if (!version->is_number()) {
      error("version", "expected a number, found " + describe(*version));
      return;
    }
    if (version->get<double>() != 1.0) {
      error("version", "version " + number_text(version->get<double>()) +
                           " is not supported (this library reads version 1)");
      return;
    }
    check_keys(doc, "", {"format", "version", "name", "description", "method",
                         "capture_to_model", "limits_space", "bones", "constraints"});
    for (const char* text : {"name", "description"})
      if (const Json* v = find(doc, text))
        if (!v->is_string()) error(text, "expected a string, found " + describe(*v));
    if (const Json* method = find(doc, "method")) choice(*method, "method", "method", kMethods);
    if (const Json* c2m = find(doc, "capture_to_model")) capture(*c2m);
    default_space_ = "local";
    if (const Json* space = find(doc, "limits_space"))
      if (auto i = choice(*space, "limits_space", "limits_space", kSpaces))
        default_space_ = kSpaces[*i];

    const Json* bones = find(doc, "bones");
    if (!bones) {
      error("bones", "required field \"bones\" is missing");
      return;
    }
    if (!bones->is_array()) {
      error("bones", "expected an array, found " + describe(*bones));
      return;
    }
    for (size_t j = 0; j < bones->size(); ++j) {
      entry_ = j;
      bone((*bones)[j], index("bones", j));
    }
    if (const Json* constraints = find(doc, "constraints")) this->constraints(*constraints);
    cross_checks();
  }

 private:
  void add(Severity severity, const std::string& path, const std::string& message) {
    problems.push_back(Problem{severity, path, message, false});
  }
  void error(const std::string& path, const std::string& message) {
    add(Severity::error, path, message);
  }
  void warning(const std::string& path, const std::string& message) {
    add(Severity::warning, path, message);
  }

  static const Json* find(const Json& object, const char* key) {
    auto it = object.find(key);
    return it == object.end() ? nullptr : &*it;
  }

  void check_keys(const Json& object, const std::string& path,
                  std::initializer_list<const char*> allowed) {
    for (auto it = object.begin(); it != object.end(); ++it) {
      const std::string& key = it.key();
      if (!key.empty() && key[0] == '_') continue;
      if (key == "extras") {
        if (!it.value().is_object())
          error(field(path, "extras"), "expected an object, found " + describe(it.value()));
        continue;
      }
      bool known = false;
      for (const char* name : allowed) known = known || key == name;
      if (known) continue;
      const std::vector<std::string> candidates(allowed.begin(), allowed.end());
      std::string list;
      for (const char* name : allowed) list += (list.empty() ? "" : ", ") + std::string(name);
      error(field(path, key), "unknown key " + in_quotes(key) + did_you_mean(key, candidates) +
                                  " (allowed here: " + list + ", extras, _comments)");
    }
  }

  bool is_object(const Json& value, const std::string& path) {
    if (value.is_object()) return true;
    error(path, "expected an object, found " + describe(value));
    return false;
  }

  std::optional<std::string> name(const Json& value, const std::string& path, const char* what) {
    if (!value.is_string()) {
      error(path, "expected a string, found " + describe(value));
      return std::nullopt;
    }
    std::string text = value.get<std::string>();
    if (text.empty()) {
      error(path, std::string(what) + " is empty");
      return std::nullopt;
    }
    if (text.find('\0') != std::string::npos) {
      error(path, std::string(what) + " " + in_quotes(text.c_str()) + " contains a NUL character");
      return std::nullopt;
    }
    return text;
  }

  std::optional<double> number(const Json& value, const std::string& path) {
    if (!value.is_number()) {
      error(path, "expected a number, found " + describe(value));
      return std::nullopt;
    }
    const double v = value.get<double>();
    if (!std::isfinite(v)) {
      error(path, "value " + number_text(v) + " is not finite");
      return std::nullopt;
    }
    if (std::fabs(v) > double(FLT_MAX)) {
      error(path, "value " + number_text(v) + " is not finite as a 32-bit float (it overflows)");
      return std::nullopt;
    }
    return double(float(v));
  }

  std::optional<std::array<double, 3>> vec3(const Json& value, const std::string& path) {
    if (!value.is_array() || value.size() != 3) {
      error(path, "expected an array of 3 numbers, found " + describe(value));
      return std::nullopt;
    }
    std::array<double, 3> out{};
    bool ok = true;
    for (size_t a = 0; a < 3; ++a) {
      const auto v = number(value[a], index(path, a));
      if (v) out[a] = *v;
      ok = ok && v.has_value();
    }
    if (!ok) return std::nullopt;
    return out;
  }

  std::optional<size_t> choice(const Json& value, const std::string& path, const char* what,
                               const std::vector<std::string>& options) {
    if (!value.is_string()) {
      error(path, "expected a string, found " + describe(value));
      return std::nullopt;
    }
    const std::string text = value.get<std::string>();
    for (size_t i = 0; i < options.size(); ++i)
      if (text == options[i]) return i;
    std::string list;
    for (const std::string& option : options) list += (list.empty() ? "" : ", ") + option;
    error(path, std::string(what) + " " + in_quotes(text) + " is not one of " + list +
                    did_you_mean(text, options));
    return std::nullopt;
  }

  // A signed permutation of x, y, z.
  void axis_map(const Json& value, const std::string& path) {
    if (!value.is_array() || value.size() != 3) {
      error(path, "expected an array of 3 axis names (\"x\", \"-y\", ...), found " +
                      describe(value));
      return;
    }
    int used_by[3] = {-1, -1, -1};
    for (size_t j = 0; j < 3; ++j) {
      const std::string item = index(path, j);
      const auto i = choice(value[j], item, "axis", kSignedAxes);
      if (!i) continue;
      const size_t axis = *i % 3;
      if (used_by[axis] >= 0)
        error(item, std::string("capture axis ") + kAxisNames[axis] + " is already used by " +
                        index(path, size_t(used_by[axis])) +
                        ": axes must be a signed permutation of x, y, z");
      else
        used_by[axis] = int(j);
    }
  }

  void capture(const Json& c2m) {
    const std::string path = "capture_to_model";
    if (!is_object(c2m, path)) return;
    check_keys(c2m, path, {"axes", "scale", "offset"});
    if (const Json* axes = find(c2m, "axes")) axis_map(*axes, path + ".axes");
    if (const Json* scale = find(c2m, "scale"))
      if (const auto s = number(*scale, path + ".scale"); s && !(*s > 0.0))
        error(path + ".scale", "scale " + number_text(scale->get<double>()) +
                                   " must be greater than 0 (leave it out to use the profile's "
                                   "units)");
    if (const Json* offset = find(c2m, "offset")) vec3(*offset, path + ".offset");
  }

  void bone(const Json& value, const std::string& path) {
    if (!is_object(value, path)) return;
    check_keys(value, path, {"bone", "drive", "marker", "markers", "method", "limits", "gain",
                             "saturation", "axes", "rotation"});
    std::string bone_name = "?";
    const Json* bone_field = find(value, "bone");
    if (!bone_field) {
      error(field(path, "bone"), "required field \"bone\" is missing");
    } else if (auto n = name(*bone_field, field(path, "bone"), "bone name")) {
      bone_name = *n;
      bone_name_checks(bone_name, path);
    }
    const std::string who = "bone " + in_quotes(bone_name);

    size_t drive = 0;
    if (const Json* d = find(value, "drive")) {
      const auto i = choice(*d, field(path, "drive"), "drive", kDrives);
      if (!i) drive = 3;  // unknown: skip the drive-dependent checks
      else drive = *i;
    }
    const bool position = drive == 0 || drive == 2, rotation = drive == 1 || drive == 2;
    if (bone_field && bone_field->is_string()) entry_drive_.emplace(bone_name, std::make_pair(entry_, drive));

    markers(value, path, who);

    if (const Json* method = find(value, "method"))
      choice(*method, field(path, "method"), "method", kMethods);

    const Json* limits = find(value, "limits");
    if (drive < 3 && position && !limits)
      error(field(path, "limits"), who + " is driven by " + kDrives[drive] +
                                       " and needs \"limits\"");
    if (drive < 3 && !position && limits)
      error(field(path, "limits"),
            who + " has position limits but drive is \"rotation\" (use drive \"both\")");
    if (limits) this->limits(*limits, field(path, "limits"), bone_name, who);

    if (const Json* gain = find(value, "gain")) this->gain(*gain, field(path, "gain"));
    if (const Json* saturation = find(value, "saturation"))
      this->saturation(*saturation, field(path, "saturation"));
    if (const Json* axes = find(value, "axes")) axis_map(*axes, field(path, "axes"));

    const Json* rotation_field = find(value, "rotation");
    if (drive < 3 && rotation && !rotation_field)
      error(field(path, "rotation"), who + " is driven by " + kDrives[drive] +
                                         " and needs \"rotation\" channels");
    if (drive < 3 && !rotation && rotation_field)
      error(field(path, "rotation"),
            who + " has rotation channels but drive is \"position\" (use drive \"both\")");
    if (rotation_field) this->rotation(*rotation_field, field(path, "rotation"), who);
  }

  void markers(const Json& b, const std::string& path, const std::string& who) {
    const Json* single = find(b, "marker");
    const Json* list = find(b, "markers");
    if (single && list) {
      error(field(path, "markers"), who + " has both \"marker\" and \"markers\": give one");
      return;
    }
    if (!single && !list) {
      error(field(path, "marker"), who + " needs \"marker\" or \"markers\"");
      return;
    }
    if (single) {
      if (auto n = name(*single, field(path, "marker"), "marker name"))
        marker_use(*n, field(path, "marker"), path);
      return;
    }
    const std::string list_path = field(path, "markers");
    if (!list->is_array()) {
      error(list_path, "expected an array, found " + describe(*list));
      return;
    }
    if (list->empty()) {
      error(list_path, "needs at least 1 entry, found 0");
      return;
    }
    std::vector<std::string> names;
    for (size_t k = 0; k < list->size(); ++k) {
      const Json& item = (*list)[k];
      const std::string item_path = index(list_path, k);
      std::optional<std::string> n;
      std::string name_path = item_path;
      if (item.is_object()) {
        check_keys(item, item_path, {"name", "weight"});
        name_path = field(item_path, "name");
        if (const Json* nf = find(item, "name"))
          n = name(*nf, name_path, "marker name");
        else
          error(name_path, "required field \"name\" is missing");
        if (const Json* w = find(item, "weight")) {
          const std::string weight_path = field(item_path, "weight");
          if (const auto weight = number(*w, weight_path); weight && !(*weight > 0.0))
            error(weight_path, "weight " + number_text(w->get<double>()) + " of marker " +
                                   in_quotes(n ? *n : "?") + " must be greater than 0");
        }
      } else if (item.is_string()) {
        n = name(item, item_path, "marker name");
      } else {
        error(item_path, "expected a marker name or {\"name\": ..., \"weight\": ...}, found " +
                             describe(item));
      }
      if (!n) continue;
      bool twice = false;
      for (size_t earlier = 0; earlier < names.size(); ++earlier)
        if (names[earlier] == *n) {
          error(name_path, "marker " + in_quotes(*n) + " is listed twice for " + who +
                               " (also " + index(list_path, earlier) + ")");
          twice = true;
        }
      names.push_back(*n);
      // The runtime names the list entry (markers[k]) when a marker is not in the profile.
      if (!twice) marker_use(*n, item_path, path);
    }
  }

  void marker_use(const std::string& marker, const std::string& path,
                  const std::string& bone_path) {
    if (options_.profile_markers) {
      const std::vector<std::string>& known = *options_.profile_markers;
      if (std::find(known.begin(), known.end(), marker) == known.end())
        error(path, "marker " + in_quotes(marker) + " is not in the profile" +
                        did_you_mean(marker, known));
    }
    marker_uses_[marker].push_back(bone_path);
    if (marker_first_path_.find(marker) == marker_first_path_.end())
      marker_first_path_[marker] = path;
  }

  void limits(const Json& value, const std::string& path, const std::string& bone_name,
              const std::string& who) {
    if (!is_object(value, path)) return;
    check_keys(value, path, {"space", "min", "max"});
    std::string space = default_space_;
    bool space_known = true;
    if (const Json* s = find(value, "space")) {
      const auto i = choice(*s, field(path, "space"), "space", kSpaces);
      if (i) space = kSpaces[*i];
      space_known = i.has_value();
    }
    const std::string min_path = field(path, "min"), max_path = field(path, "max");
    std::optional<std::array<double, 3>> lo, hi;
    if (const Json* m = find(value, "min")) lo = vec3(*m, min_path);
    else error(min_path, "required field \"min\" is missing");
    if (const Json* m = find(value, "max")) hi = vec3(*m, max_path);
    else error(max_path, "required field \"max\" is missing");
    if (!lo || !hi) return;
    bool ordered = true;
    for (size_t a = 0; a < 3; ++a) {
      if ((*lo)[a] > (*hi)[a]) {
        ordered = false;
        error(index(min_path, a), "bone " + in_quotes(bone_name) + ": min " + kAxisNames[a] +
                                      " " + float_text((*lo)[a]) + " is greater than max " +
                                      kAxisNames[a] + " " + float_text((*hi)[a]));
      } else if ((*lo)[a] == (*hi)[a]) {
        warning(index(min_path, a), who + ": axis " + kAxisNames[a] + " is locked (min == max == " +
                                        float_text((*lo)[a]) + "): the bone never moves along it");
      }
    }
    if (!ordered || !space_known) return;
    if (space == "local") {
      for (size_t a = 0; a < 3; ++a)
        if ((*lo)[a] > 0.0 || (*hi)[a] < 0.0)
          error(index((*lo)[a] > 0.0 ? min_path : max_path, a),
                "bone " + in_quotes(bone_name) + ": local limits " + kAxisNames[a] + " [" +
                    float_text((*lo)[a]) + ", " + float_text((*hi)[a]) +
                    "] exclude the rest offset 0");
      return;
    }
    // Model space: the bone's rest position in the model must lie within.
    if (!options_.skeleton) return;
    const SkeletonInfo& skeleton = *options_.skeleton;
    const auto found = std::find(skeleton.names.begin(), skeleton.names.end(), bone_name);
    if (found == skeleton.names.end()) return;  // reported as an unknown bone
    const std::array<double, 3>& rest =
        skeleton.rest_model[size_t(found - skeleton.names.begin())];
    for (size_t a = 0; a < 3; ++a) {
      const double tolerance = 1e-6 * (1.0 + std::fabs(rest[a]));
      if (rest[a] < (*lo)[a] - tolerance || rest[a] > (*hi)[a] + tolerance)
        error(index(rest[a] < (*lo)[a] ? min_path : max_path, a),
              "bone " + in_quotes(bone_name) + " rests at " + kAxisNames[a] + " = " +
                  float_text(rest[a]) + " in the model, outside its model-space limits [" +
                  float_text((*lo)[a]) + ", " + float_text((*hi)[a]) + "]");
    }
  }

  void gain(const Json& value, const std::string& path) {
    if (value.is_array()) {
      if (const auto g = vec3(value, path))
        for (size_t a = 0; a < 3; ++a)
          if ((*g)[a] < 0.0) error(index(path, a), "gain " + float_text((*g)[a]) + " is negative");
      return;
    }
    if (!value.is_number()) {
      error(path, "expected a number or an array of 3 numbers, found " + describe(value));
      return;
    }
    if (const auto g = number(value, path); g && *g < 0.0)
      error(path, "gain " + float_text(*g) + " is negative");
  }

  void saturation(const Json& value, const std::string& path) {
    if (value.is_string()) {
      choice(value, path, "saturation", kSaturations);
      return;
    }
    if (!value.is_object()) {
      error(path, "expected \"hard\", \"soft\" or {\"type\": \"soft\", \"knee\": 0.8}, found " +
                      describe(value));
      return;
    }
    check_keys(value, path, {"type", "knee"});
    if (const Json* type = find(value, "type"))
      choice(*type, field(path, "type"), "saturation type", kSaturations);
    else
      error(field(path, "type"), "required field \"type\" is missing");
    if (const Json* knee = find(value, "knee"))
      if (const auto k = number(*knee, field(path, "knee")); k && !(*k > 0.0 && *k < 1.0))
        error(field(path, "knee"),
              "knee " + number_text(knee->get<double>()) +
                  " must lie strictly between 0 and 1 (the fraction of the range kept linear)");
  }

  std::optional<double> degrees(const Json& channel, const std::string& path, const char* key) {
    const std::string item = field(path, key);
    const Json* value = find(channel, key);
    if (!value) {
      error(item, std::string("required field \"") + key + "\" is missing");
      return std::nullopt;
    }
    const auto deg = number(*value, item);
    if (deg && std::fabs(*deg) > 180.0) {
      error(item, std::string(key) + " " + float_text(*deg) + " is beyond +-180 degrees");
      return std::nullopt;
    }
    return deg;
  }

  void rotation(const Json& value, const std::string& path, const std::string& who) {
    if (!value.is_array()) {
      error(path, "expected an array, found " + describe(value));
      return;
    }
    if (value.empty()) {
      error(path, "needs at least 1 entry, found 0");
      return;
    }
    if (value.size() > 3)
      error(path, "has " + std::to_string(value.size()) + " channels; at most 3 are allowed");
    for (size_t c = 0; c < value.size(); ++c) {
      const std::string item = index(path, c);
      const Json& channel = value[c];
      if (!is_object(channel, item)) continue;
      check_keys(channel, item, {"axis", "driver", "min_deg", "max_deg", "degrees_per_unit"});
      const std::string axis_path = field(item, "axis");
      if (const Json* axis = find(channel, "axis")) {
        if (axis->is_string()) {
          choice(*axis, axis_path, "axis", kSignedAxes);
        } else if (axis->is_array()) {
          if (const auto v = vec3(*axis, axis_path)) {
            const double length =
                std::sqrt((*v)[0] * (*v)[0] + (*v)[1] * (*v)[1] + (*v)[2] * (*v)[2]);
            if (!(length > 1e-12) || !std::isfinite(length))
              error(axis_path, "rotation axis [" + float_text((*v)[0]) + ", " +
                                   float_text((*v)[1]) + ", " + float_text((*v)[2]) +
                                   "] has no direction (zero length)");
          }
        } else {
          error(axis_path, "expected an axis name (\"x\", \"-y\", ...) or an array of 3 "
                           "numbers, found " + describe(*axis));
        }
      } else {
        error(axis_path, "required field \"axis\" is missing");
      }
      if (const Json* driver = find(channel, "driver"))
        choice(*driver, field(item, "driver"), "driver", kSignedAxes);
      else
        error(field(item, "driver"), "required field \"driver\" is missing");
      const auto lo = degrees(channel, item, "min_deg");
      const auto hi = degrees(channel, item, "max_deg");
      if (lo && hi) {
        if (*lo > *hi)
          error(field(item, "min_deg"), who + ": min_deg " + float_text(*lo) +
                                            " is greater than max_deg " + float_text(*hi));
        else if (*lo > 0.0 || *hi < 0.0)
          error(field(item, *lo > 0.0 ? "min_deg" : "max_deg"),
                who + ": angle range [" + float_text(*lo) + ", " + float_text(*hi) +
                    "] excludes the rest angle 0");
        else if (*lo == 0.0 && *hi == 0.0)
          error(field(item, "max_deg"),
                who + ": rotation about " + describe_axis(channel) +
                    " has no angle limits (min_deg == max_deg == 0): the bone never turns; set "
                    "them (e.g. with `romface mapping limits`)");
      }
      if (const Json* dpu = find(channel, "degrees_per_unit"))
        if (const auto d = number(*dpu, field(item, "degrees_per_unit")); d && *d < 0.0)
          error(field(item, "degrees_per_unit"),
                "degrees_per_unit " + float_text(*d) + " is negative");
    }
  }

  // The runtime's contact rules (runtime/src/mapping.cpp, parse_constraints), every problem.
  void constraints(const Json& value) {
    if (!value.is_array()) {
      error("constraints", "expected an array, found " + describe(value));
      return;
    }
    std::vector<std::string> driven;
    for (const auto& [name, entry] : entry_drive_) driven.push_back(name);
    std::sort(driven.begin(), driven.end(), [this](const std::string& a, const std::string& b) {
      return entry_drive_.at(a).first < entry_drive_.at(b).first;
    });
    for (size_t c = 0; c < value.size(); ++c) {
      const std::string path = index("constraints", c);
      const Json& item = value[c];
      if (!is_object(item, path)) continue;
      const Json* type = find(item, "type");
      if (!type) {
        error(field(path, "type"), "required field \"type\" is missing");
        continue;
      }
      if (!choice(*type, field(path, "type"), "constraint type", kConstraintTypes)) continue;
      check_keys(item, path, {"type", "upper", "lower", "axis", "gap", "weight"});
      std::optional<std::string> names[2];
      const char* const keys[2] = {"upper", "lower"};
      for (int side = 0; side < 2; ++side) {
        const std::string bone_path = field(path, keys[side]);
        const Json* bone_field = find(item, keys[side]);
        if (!bone_field) {
          error(bone_path, std::string("required field \"") + keys[side] + "\" is missing");
          continue;
        }
        names[side] = name(*bone_field, bone_path, "bone name");
        if (!names[side]) continue;
        const auto entry = entry_drive_.find(*names[side]);
        if (entry == entry_drive_.end()) {
          error(bone_path, "bone " + in_quotes(*names[side]) +
                               " is not driven by the mapping (a contact needs two of its bones)" +
                               did_you_mean(*names[side], driven));
          names[side].reset();
        } else if (entry->second.second == 1) {
          error(bone_path, "bone " + in_quotes(*names[side]) + " (" +
                               index("bones", entry->second.first) +
                               ") is driven by rotation only: a contact needs a position-driven "
                               "bone (drive \"position\" or \"both\")");
        }
      }
      if (names[0] && names[1] && *names[0] == *names[1])
        error(field(path, "lower"), "upper and lower are the same bone " + in_quotes(*names[0]) +
                                        ": a contact needs two bones");
      if (const Json* axis = find(item, "axis"))
        choice(*axis, field(path, "axis"), "axis", kContactAxes);
      else
        error(field(path, "axis"), "required field \"axis\" is missing");
      if (const Json* gap = find(item, "gap"))
        if (const auto g = number(*gap, field(path, "gap")); g && *g < 0.0)
          error(field(path, "gap"),
                "gap " + number_text(gap->get<double>()) +
                    " is negative (it is the smallest distance, in model units, the upper bone "
                    "keeps above the lower one)");
      if (const Json* weight = find(item, "weight"))
        if (const auto w = number(*weight, field(path, "weight")); w && !(*w >= 0.0 && *w <= 1.0))
          error(field(path, "weight"),
                "weight " + number_text(weight->get<double>()) +
                    " must lie between 0 and 1 (the upper bone's share of the correction)");
    }
  }

  static std::string describe_axis(const Json& channel) {
    const Json* axis = find(channel, "axis");
    if (axis && axis->is_string()) return in_quotes(axis->get<std::string>());
    if (axis) return axis->dump();
    return "its axis";
  }

  // Bones driven twice, bones not in the model.
  void bone_name_checks(const std::string& name, const std::string& bone_path) {
    const std::string path = field(bone_path, "bone");
    const auto earlier = first_use_.find(name);
    if (earlier != first_use_.end()) {
      error(path, "bone " + in_quotes(name) + " is already driven by " + earlier->second);
      return;
    }
    first_use_.emplace(name, bone_path);
    if (options_.skeleton) {
      const std::vector<std::string>& names = options_.skeleton->names;
      if (std::find(names.begin(), names.end(), name) == names.end())
        error(path, "bone " + in_quotes(name) + " is not in the model's skin joints" +
                        did_you_mean(name, names));
    }
  }

  void cross_checks() {
    // A marker driving several bones: fine, but worth knowing.
    for (const auto& [marker, bone_paths] : marker_uses_) {
      if (bone_paths.size() < 2) continue;
      std::string list;
      for (const std::string& p : bone_paths) list += (list.empty() ? "" : ", ") + p;
      add(Severity::info, marker_first_path_[marker],
          "marker " + in_quotes(marker) + " drives " + std::to_string(bone_paths.size()) +
              " bones (" + list + ")");
    }
    if (options_.verbose && options_.skeleton) {
      for (const std::string& joint : options_.skeleton->names)
        if (first_use_.find(joint) == first_use_.end())
          add(Severity::info, "bones",
              "model bone " + in_quotes(joint) + " is not driven by the mapping");
    }
  }

  const CheckOptions& options_;
  std::string default_space_ = "local";
  std::map<std::string, std::string> first_use_;  // bone name -> bones[i] driving it
  size_t entry_ = 0;                              // index of the bone entry being walked
  // bone name -> (first entry driving it, drive: 0 position, 1 rotation, 2 both, 3 unknown)
  std::map<std::string, std::pair<size_t, size_t>> entry_drive_;
  std::map<std::string, std::vector<std::string>> marker_uses_;
  std::map<std::string, std::string> marker_first_path_;
};

}  // namespace

std::vector<Problem> check_mapping_text(const std::string& text, const std::string& source,
                                        const CheckOptions& options) {
  Json doc;
  using Builder = json_text::PathTrackingBuilder<Json>;
  Builder builder(doc, Builder::Duplicates::record);
  const bool parsed = Json::sax_parse(text.begin(), text.end(), &builder,
                                      nlohmann::json::input_format_t::json, /*strict=*/true);
  if (!parsed) {
    // The runtime reports syntax errors with their line and column: use its words.
    romface_load_desc desc{};
    desc.source_name = source.c_str();
    romface_mapping* mapping = nullptr;
    romface_error error{};
    if (romface_mapping_load_memory(text.data(), text.size(), &desc, &mapping, &error) ==
        ROMFACE_OK) {
      romface_mapping_destroy(mapping);
      return {Problem{Severity::error, "", "the JSON text could not be parsed", false}};
    }
    return {Problem{Severity::error, error.path, error.message, true}};
  }
  Walker walker(options);
  for (const Builder::Duplicate& d : builder.duplicates())
    walker.problems.push_back(Problem{Severity::error, json_text::field_path(d.object_path, d.key),
                                      "key " + in_quotes(d.key) + " appears twice in the same object",
                                      false});
  walker.walk(doc);
  return walker.problems;
}

}  // namespace romface::cli
