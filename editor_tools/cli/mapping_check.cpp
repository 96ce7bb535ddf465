// The rules come from the runtime's checker; the lint below reads the document only where the
// runtime found nothing to refuse about the values it looks at (a value of the wrong type is
// passed over quietly: the runtime reports it).
#include "mapping_check.h"

#include <algorithm>
#include <cfloat>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <set>
#include <utility>

#include "errors.h"
#include "json_document.h"
#include "mapping_attach.h"
#include "mapping_json.h"
#include "mapping_suggest.h"
#include "skin_fit.h"

namespace romface::cli {

using namespace romface::pipeline;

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

namespace {

using Json = OrderedJson;
const char* const kAxisNames[3] = {"x", "y", "z"};

// A problem and where it is listed: with the problems of bone entry `entry`, or before (-1) or
// after (INT_MAX) every entry.
struct Ranked {
  Problem problem;
  long entry;
};

// The entry index of a path "bones[7]..." (-1: not a bone entry's path).
long bone_entry(const std::string& path) {
  if (path.rfind("bones[", 0) != 0) return -1;
  char* end = nullptr;
  const long entry = std::strtol(path.c_str() + 6, &end, 10);
  return end && *end == ']' ? entry : -1;
}

struct RuntimeProblems {
  std::string source;
  std::vector<Ranked> found;
  bool seen_entry = false;     // a bone entry's problem came: the next top-level ones come after
  bool not_a_mapping = false;  // the header (format, version, top level) was refused
};

int collect_runtime(void* user, const romface_problem* p) {
  RuntimeProblems& r = *static_cast<RuntimeProblems*>(user);
  const std::string path = p->path ? p->path : "";
  Problem problem{Severity::error, path, p->message ? p->message : "", false};
  // A syntax error's line:column, or another source (the skeleton): the runtime's whole words.
  if (p->line > 0 || r.source != (p->source ? p->source : "")) {
    problem.message = p->full_message;
    problem.verbatim = true;
  }
  long entry = bone_entry(path);
  if (entry >= 0) r.seen_entry = true;
  else entry = r.seen_entry ? LONG_MAX : -1;
  if (p->code != ROMFACE_ERROR_DUPLICATE_NAME &&
      (path.empty() || path == "format" || path == "version"))
    r.not_a_mapping = true;
  r.found.push_back(Ranked{std::move(problem), entry});
  return 1;  // every problem
}

const Json* find(const Json& object, const char* key) {
  if (!object.is_object()) return nullptr;
  auto it = object.find(key);
  return it == object.end() ? nullptr : &*it;
}

// A number as the runtime reads it (a float), or nothing if it is not a finite float.
bool float_value(const Json* value, double& out) {
  if (!value || !value->is_number()) return false;
  const double v = value->get<double>();
  if (!(std::fabs(v) <= double(FLT_MAX))) return false;
  out = double(float(v));
  return true;
}

bool float3(const Json* value, double out[3]) {
  if (!value || !value->is_array() || value->size() != 3) return false;
  for (size_t a = 0; a < 3; ++a)
    if (!float_value(&(*value)[a], out[a])) return false;
  return true;
}

std::string name_of(const Json* value) {
  return value && value->is_string() ? value->get<std::string>() : std::string();
}

std::string mm_text(double model_units) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f mm", model_units * 1000.0);
  return text;
}

// A bone entry as the skin advice reads it.
struct DrivenEntry {
  size_t index = 0;
  std::string bone;
  std::string marker_path;                              // bones[j].marker or bones[j].markers
  std::vector<std::pair<std::string, double>> markers;  // name, weight (each name once)
};

// What the runtime accepts but a designer wants to know.
class Lint {
 public:
  Lint(const CheckOptions& options, std::vector<Ranked>& out) : options_(options), out_(out) {}

  void walk(const Json& doc) {
    const Json* bones = find(doc, "bones");
    if (!bones || !bones->is_array()) return;
    for (size_t j = 0; j < bones->size(); ++j) bone((*bones)[j], j);
    cross_checks();
    if (options_.model) skin_checks(doc);
    if (options_.model) attachment_checks(doc);
  }

 private:
  void add(Severity severity, long entry, const std::string& path, const std::string& message) {
    out_.push_back(Ranked{Problem{severity, path, message, false}, entry});
  }

  void bone(const Json& b, size_t j) {
    if (!b.is_object()) return;
    const std::string path = "bones[" + std::to_string(j) + "]";
    const std::string name = name_of(find(b, "bone"));
    const std::string who = "bone " + in_quotes(name.empty() ? "?" : name);
    if (!name.empty()) driven_.insert(name);
    entries_.push_back(DrivenEntry{j, name, "", {}});
    markers(b, path);
    double lo[3], hi[3];
    const Json* limits = find(b, "limits");
    if (float3(find(*limits_or(limits), "min"), lo) && float3(find(*limits_or(limits), "max"), hi))
      for (size_t a = 0; a < 3; ++a)
        if (lo[a] == hi[a])
          add(Severity::warning, long(j), path + ".limits.min[" + std::to_string(a) + "]",
              who + ": axis " + kAxisNames[a] + " is locked (min == max == " + float_text(lo[a]) +
                  "): the bone never moves along it");
    const Json* rotation = find(b, "rotation");
    if (!rotation || !rotation->is_array()) return;
    for (size_t c = 0; c < rotation->size(); ++c) {
      const Json& channel = (*rotation)[c];
      double min_deg = 0.0, max_deg = 0.0;
      if (float_value(find(channel, "min_deg"), min_deg) &&
          float_value(find(channel, "max_deg"), max_deg) && min_deg == 0.0 && max_deg == 0.0)
        add(Severity::error, long(j), path + ".rotation[" + std::to_string(c) + "].max_deg",
            who + ": rotation about " + axis_text(channel) +
                " has no angle limits (min_deg == max_deg == 0): the bone never turns; set "
                "them (e.g. with `romface mapping limits`)");
    }
  }

  static const Json* limits_or(const Json* limits) {
    static const Json empty = Json::object();
    return limits ? limits : &empty;
  }

  static std::string axis_text(const Json& channel) {
    const Json* axis = find(channel, "axis");
    if (axis && axis->is_string()) return in_quotes(axis->get<std::string>());
    if (axis) return axis->dump();
    return "its axis";
  }

  // The markers an entry names (each once), for the markers driving several bones.
  void markers(const Json& b, const std::string& path) {
    const Json* single = find(b, "marker");
    const Json* list = find(b, "markers");
    if (single && list) return;
    if (single) {
      use(name_of(single), path + ".marker", path);
      if (!name_of(single).empty()) entries_.back().markers.push_back({name_of(single), 1.0});
      entries_.back().marker_path = path + ".marker";
      return;
    }
    if (!list || !list->is_array()) return;
    std::vector<std::string> names;
    for (size_t k = 0; k < list->size(); ++k) {
      const Json& item = (*list)[k];
      const std::string name = name_of(item.is_object() ? find(item, "name") : &item);
      if (name.empty() || std::find(names.begin(), names.end(), name) != names.end()) continue;
      names.push_back(name);
      use(name, path + ".markers[" + std::to_string(k) + "]", path);
      double weight = 1.0;
      if (item.is_object()) float_value(find(item, "weight"), weight);
      entries_.back().markers.push_back({name, weight});
    }
    entries_.back().marker_path = path + ".markers";
  }

  void use(const std::string& marker, const std::string& item_path, const std::string& bone_path) {
    if (marker.empty()) return;
    std::vector<std::string>& uses = marker_uses_[marker];
    if (uses.empty()) marker_first_path_[marker] = item_path;
    uses.push_back(bone_path);
  }

  void cross_checks() {
    for (const auto& [marker, bone_paths] : marker_uses_) {
      if (bone_paths.size() < 2) continue;
      std::string list;
      for (const std::string& p : bone_paths) list += (list.empty() ? "" : ", ") + p;
      add(Severity::info, LONG_MAX, marker_first_path_[marker],
          "marker " + in_quotes(marker) + " drives " + std::to_string(bone_paths.size()) +
              " bones (" + list + ")");
    }
    if (!options_.verbose || !options_.skeleton) return;
    for (size_t b = 0; b < options_.skeleton->bone_count; ++b) {
      const char* joint = options_.skeleton->bone_names[b];
      if (joint && driven_.count(joint) == 0)
        add(Severity::info, LONG_MAX, "bones",
            "model bone " + in_quotes(joint) + " is not driven by the mapping");
    }
  }

  // The driven bones that move no skin, and the markers far from their bone's skin.
  void skin_checks(const Json& doc) {
    const romface_gltf::GltfModel& model = *options_.model;
    skin_ = romface_gltf::joint_skin(model.mesh, model.joints.size());
    for (const DrivenEntry& e : entries_) {
      const int joint = model.find_joint(e.bone);
      if (joint >= 0 && !(skin_[size_t(joint)].weight > 0.0))
        add(Severity::warning, long(e.index), "bones[" + std::to_string(e.index) + "].bone",
            "bone " + in_quotes(e.bone) +
                " moves no skin (no vertex of the model is weighted to it): " +
                carried_text(size_t(joint)));
    }
    const std::vector<glm::dvec3> registered = registered_markers(doc);
    if (registered.empty()) return;
    for (const DrivenEntry& e : entries_) far_marker(e, registered);
  }

  // What driving a bone without skin shows: the skin of its nearest descendants that have some.
  std::string carried_text(size_t joint) const {
    std::vector<std::string> carried;
    std::vector<size_t> open = {joint};
    while (!open.empty()) {
      const size_t parent = open.back();
      open.pop_back();
      for (size_t k = 0; k < skin_.size(); ++k)
        if (options_.model->joints[k].parent == int(parent)) {
          if (skin_[k].weight > 0.0) carried.push_back(options_.model->joints[k].name);
          else open.push_back(k);
        }
    }
    if (carried.empty()) return "driving it shows nothing";
    std::sort(carried.begin(), carried.end());
    std::string list;
    for (const std::string& name : carried) list += (list.empty() ? "" : ", ") + name;
    return "driving it only carries the skin of the bones under it (" + list + ")";
  }

  // The profile's rest markers on the model, in the mapping's axes; none without the profile
  // or when they cannot be registered (the runtime's checker reports bad axes).
  std::vector<glm::dvec3> registered_markers(const Json& doc) const {
    if (!options_.profile || !options_.profile_text) return {};
    SuggestOptions registration;
    const Json* capture = find(doc, "capture_to_model");
    const Json* axes = capture ? find(*capture, "axes") : nullptr;
    if (axes && axes->is_array() && axes->size() == 3)
      for (size_t a = 0; a < 3; ++a) registration.axes[a] = name_of(&(*axes)[a]);
    double scale = 0.0;
    if (capture && float_value(find(*capture, "scale"), scale) && scale > 0.0)
      registration.scale = scale;
    try {
      return register_profile_markers(*options_.model, options_.profile, registration);
    } catch (const DataError&) {
      return {};
    } catch (const UsageError&) {
      return {};
    }
  }

  // An entry's marker (of a markers list, the heaviest, the first of equals) on the model; false
  // when it is not the profile's.
  bool main_marker(const DrivenEntry& e, const std::vector<glm::dvec3>& registered,
                   std::string& name, glm::dvec3& at) const {
    double heaviest = -1.0;
    for (const auto& [marker, weight] : e.markers)
      if (weight > heaviest) {
        heaviest = weight;
        name = marker;
      }
    const int32_t m =
        heaviest < 0.0 ? -1 : romface_profile_marker_index(options_.profile, name.c_str());
    if (m < 0 || size_t(m) >= registered.size()) return false;
    at = registered[size_t(m)];
    return true;
  }

  void far_marker(const DrivenEntry& e, const std::vector<glm::dvec3>& registered) {
    const romface_gltf::GltfModel& model = *options_.model;
    const int joint = model.find_joint(e.bone);
    std::string marker;
    glm::dvec3 at(0.0);
    if (joint < 0 || !(skin_[size_t(joint)].weight > 0.0) ||
        !main_marker(e, registered, marker, at))
      return;
    const romface_gltf::JointSkin& own = skin_[size_t(joint)];
    const double far = std::max(kFarFromSkin, own.radius);
    const double distance = glm::length(at - own.centre);
    if (!(distance > far)) return;
    double nearest = kNearerFraction * distance;
    std::string nearer;
    for (const DrivenEntry& other : entries_) {
      const int k = model.find_joint(other.bone);
      if (k < 0 || k == joint || !(skin_[size_t(k)].weight > 0.0)) continue;
      const double d = glm::length(at - skin_[size_t(k)].centre);
      if (d <= nearest) {
        nearest = d;
        nearer = other.bone;
      }
    }
    if (nearer.empty()) return;
    add(Severity::warning, long(e.index), e.marker_path,
        "bone " + in_quotes(e.bone) + ": marker " + in_quotes(marker) +
            (e.markers.size() > 1 ? " (its heaviest)" : "") + " sits " + mm_text(distance) +
            " from the centre of the skin the bone moves (far: more than " + mm_text(far) +
            (far > kFarFromSkin ? ", that skin's RMS radius" : "") + ") and " + mm_text(nearest) +
            " from the skin of " + in_quotes(nearer) +
            ", another driven bone: check which of the two bones the marker belongs to");
  }

  // `mapping attach`'s rules over the "attachments" the mapping holds (each entry the runtime
  // accepted): a marker registered far from the skin, a position far from this model's rest skin
  // (the attachments are of another model, or it changed), skin no driven bone moves.
  void attachment_checks(const Json& doc) {
    const Json* block = find(doc, "attachments");
    const Json* markers = block ? find(*block, "markers") : nullptr;
    if (!markers || !markers->is_array()) return;
    const std::vector<std::string> driven = driven_bones(doc);
    const std::vector<std::string> stable =
        options_.profile_text && !options_.profile_text->empty()
            ? profile_stable_markers(*options_.profile_text, options_.profile_path)
            : std::vector<std::string>{};
    std::vector<glm::dvec3> points;
    std::vector<size_t> at;
    for (size_t i = 0; i < markers->size(); ++i) {
      double p[3];
      if (float3(find((*markers)[i], "position"), p)) {
        points.push_back(glm::dvec3(p[0], p[1], p[2]));
        at.push_back(i);
      }
    }
    std::vector<double> off_skin;
    try {
      off_skin = distances_to_rest_skin(*options_.model, points);
    } catch (const DataError&) {  // no triangles: the model is warned about elsewhere
    }
    for (size_t k = 0; k < off_skin.size(); ++k)
      if (off_skin[k] > kAttachFarFromSkin)
        add(Severity::warning, LONG_MAX, attachment_path(at[k], "position"),
            "marker " + in_quotes(name_of(find((*markers)[at[k]], "marker"))) + " sits " +
                mm_text(off_skin[k]) + " from the model's rest skin (more than " +
                mm_text(kAttachFarFromSkin) +
                "): the attachments are not of this model, or it changed; run `romface mapping "
                "attach` again");
    for (size_t i = 0; i < markers->size(); ++i)
      attachment_advice((*markers)[i], i, driven, stable);
  }

  static std::string attachment_path(size_t i, const char* key) {
    return "attachments.markers[" + std::to_string(i) + "]." + key;
  }

  void attachment_advice(const Json& entry, size_t i, const std::vector<std::string>& driven,
                         const std::vector<std::string>& stable) {
    const std::string marker = name_of(find(entry, "marker"));
    double distance = 0.0;
    if (float_value(find(entry, "distance"), distance) && distance > kAttachFarFromSkin)
      add(Severity::warning, LONG_MAX, attachment_path(i, "distance"),
          "marker " + in_quotes(marker) + " was registered " + mm_text(distance) +
              " from the skin (more than " + mm_text(kAttachFarFromSkin) +
              "): the registration is off there, or the marker is not on the face");
    const Json* weights = find(entry, "weights");
    if (!weights || !weights->is_object() ||
        std::find(stable.begin(), stable.end(), marker) != stable.end())
      return;
    std::vector<std::pair<std::string, double>> list;
    double total = 0.0;
    for (auto it = weights->begin(); it != weights->end(); ++it) {
      double w = 0.0;
      if (it.key().empty() || it.key()[0] == '_' || !float_value(&it.value(), w) || !(w > 0.0))
        continue;
      list.push_back({it.key(), w});
      total += w;
    }
    if (list.empty() || !(total > 0.0)) return;
    for (auto& item : list) item.second /= total;
    if (driven_share(*options_.model, list, driven) < kAttachDrivenShare)
      add(Severity::warning, LONG_MAX, attachment_path(i, "weights"),
          "marker " + in_quotes(marker) +
              " sits on skin no driven bone moves (none of its weights is on a driven bone or a "
              "bone under one): no bone of the mapping can follow it");
  }

  const CheckOptions& options_;
  std::vector<Ranked>& out_;
  std::vector<DrivenEntry> entries_;                             // in entry order
  std::vector<romface_gltf::JointSkin> skin_;                    // per model joint
  std::set<std::string> driven_;                                 // bone names the entries give
  std::map<std::string, std::vector<std::string>> marker_uses_;  // marker -> bones[j] using it
  std::map<std::string, std::string> marker_first_path_;
};

}  // namespace

std::vector<Problem> check_mapping_text(const std::string& text, const std::string& source,
                                        const CheckOptions& options) {
  RuntimeProblems runtime;
  runtime.source = source;
  romface_check_desc desc{};
  desc.source_name = source.c_str();
  desc.profile = options.profile;
  desc.skeleton = options.skeleton;
  romface_mapping_check_memory(text.data(), text.size(), &desc, collect_runtime, &runtime);

  std::vector<Ranked> ranked = std::move(runtime.found);
  Json doc;
  std::string not_json;  // the runtime's checker reported why
  // The lint advises on a mapping: not on a file that is not one (or not JSON).
  if (json_text::parse_json(text, source, doc, not_json) && !runtime.not_a_mapping) {
    std::vector<Ranked> lint;
    Lint(options, lint).walk(doc);
    ranked.insert(ranked.end(), lint.begin(), lint.end());
  }
  // A bone entry's problems together (the runtime's checker reports its binding rules after
  // its walk), in entry order; the order within each group is kept.
  std::stable_sort(ranked.begin(), ranked.end(),
                   [](const Ranked& a, const Ranked& b) { return a.entry < b.entry; });
  std::vector<Problem> problems;
  for (Ranked& r : ranked) problems.push_back(std::move(r.problem));
  return problems;
}

}  // namespace romface::cli
