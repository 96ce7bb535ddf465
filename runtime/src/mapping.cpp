// The mapping loader ("romface.mapping", version 1; docs/formats.md), its queries and the method
// names. Bone and marker names are only checked against the skeleton and the profile when the rig
// is created; everything else is validated here, before the mapping exists.
#include <algorithm>
#include <cmath>
#include <memory>
#include <new>
#include <unordered_map>

#include "json_reader.h"
#include "mapping_vocabulary.h"
#include "model.h"
#include "rig.h"

namespace romface {
namespace {

const char* const kMethodNames[ROMFACE_METHOD_COUNT_] = {"default",      "rom",    "rom_thesis",
                                                         "displacement", "direct", "solve"};
using namespace mapping_vocabulary;  // kMethods, kSignedAxes, ... (runtime/shared)

romface_method method_at(size_t index) { return static_cast<romface_method>(index + 1); }
LimitSpace space_at(size_t index) { return index == 0 ? LIMITS_LOCAL : LIMITS_MODEL; }

struct SignedAxis {
  uint8_t axis;
  float sign;
};

struct ParsedBone {
  std::string bone;
  std::vector<std::string> marker_names;
  std::vector<float> marker_weights;
  MappingBone bone_data{};  // everything but the pointers
};

struct ParsedAttachment {
  std::string marker;
  std::vector<std::string> bones;
  MappingAttachment data{};  // everything but the names
};

struct ParsedMapping {
  romface_method default_method = ROMFACE_METHOD_ROM;
  AxisMap axes{{0, 1, 2}, {1.0f, 1.0f, 1.0f}};
  float scale = 0.0f;
  float offset[3] = {0.0f, 0.0f, 0.0f};
  std::vector<ParsedBone> bones;
  std::vector<ParsedBone> refused;         // (checking) entries refused, with the names they gave
  std::vector<std::string> contact_bones;  // upper, lower of each contact
  std::vector<MappingContact> contacts;    // everything but the names
  std::vector<ParsedAttachment> attachments;
  float attachment_fit_rms = 0.0f;
  float solve_prior = 0.0f, solve_robust_scale = 0.0f;
  uint32_t solve_iterations = 0;
};

class MappingParser {
 public:
  explicit MappingParser(const Reader& reader) : r_(reader) {}

  // The whole document, in file order. Elements (each abandoned alone by a problem while
  // checking): every top-level field, every bone entry, every constraint.
  ParsedMapping parse(const Json& doc) {
    r_.check_header(doc, "romface.mapping");
    r_.check_keys(
        doc, "",
        {kSchemaKey, "format", "version", "name", "description", "method", "capture_to_model",
         "limits_space", "bones", "constraints", "attachments", "solve"});
    ParsedMapping m;
    for (const char* text : {"name", "description"})
      r_.element([&] {
        if (const Json* v = Reader::optional(doc, text)) r_.string(*v, text);
      });
    r_.element([&] {
      if (const Json* method = Reader::optional(doc, "method"))
        m.default_method = method_at(r_.choice(*method, "method", "method", kMethods));
    });
    r_.element([&] {
      if (const Json* c2m = Reader::optional(doc, "capture_to_model")) parse_capture(*c2m, m);
    });
    LimitSpace default_space = LIMITS_LOCAL;
    r_.element([&] {
      if (const Json* space = Reader::optional(doc, "limits_space"))
        default_space = space_at(r_.choice(*space, "limits_space", "limits_space", kSpaces));
    });

    const Json* bones = nullptr;
    r_.element([&] { bones = &r_.array(r_.required(doc, "", "bones"), "bones"); });
    // (checking) without bones, constraints (which name them) have nothing to be checked against
    if (bones) parse_bones(doc, *bones, default_space, m);
    r_.element([&] {
      if (const Json* attachments = Reader::optional(doc, "attachments"))
        parse_attachments(*attachments, m);
    });
    r_.element([&] {
      if (const Json* solve = Reader::optional(doc, "solve")) parse_solve(*solve, m);
    });
    return m;
  }

 private:
  // Every bone entry (each its own element), then the constraints that name them.
  void parse_bones(const Json& doc, const Json& bones_value, LimitSpace default_space,
                   ParsedMapping& m) {
    const Json* bones = &bones_value;
    std::unordered_map<std::string, size_t> seen;         // bone name -> index in m.bones
    std::unordered_map<std::string, size_t> first_entry;  // bone name -> first entry naming it
    for (size_t j = 0; j < bones->size(); ++j) {
      current_bone_.clear();
      ParsedBone bone;
      bool read = false;  // the entry is an object: its fields were read
      const bool parsed = r_.element([&] {
        bone = parse_bone((*bones)[j], index_path("bones", j), m, default_space);
        bone.bone_data.entry = static_cast<uint32_t>(j);
        read = true;
        if (!current_bone_.empty()) {  // (checking) also when another field refused the entry
          const auto earlier = first_entry.emplace(current_bone_, j).first;
          if (earlier->second != j)
            part([&] {
              r_.fail(ROMFACE_ERROR_BONE_DRIVEN_TWICE, field_path(index_path("bones", j), "bone"),
                      "bone " + in_quotes(bone.bone) + " is already driven by " +
                          index_path("bones", earlier->second));
            });
        }
        if (!bone_ok_) r_.skip();  // reported field by field
        seen.emplace(bone.bone, m.bones.size());
        m.bones.push_back(std::move(bone));
      });
      if (!parsed && !current_bone_.empty()) refused_.insert(current_bone_);
      if (!parsed && read) {        // (checking) its names are still checked against the rig's
        bone.bone = current_bone_;  // "" if the name itself was refused
        m.refused.push_back(std::move(bone));
      }
    }
    r_.element([&] {
      if (const Json* constraints = Reader::optional(doc, "constraints"))
        parse_constraints(*constraints, seen, m);
    });
  }

  // "attachments": {"fit_rms": 0.0012, "markers": [{"marker", "position", "weights",
  // "distance"}]} (docs/formats.md). Each marker entry its own element, each of its fields a part.
  void parse_attachments(const Json& value, ParsedMapping& m) const {
    const std::string path = "attachments";
    const Json& block = r_.object(value, path);
    r_.check_keys(block, path, {"fit_rms", "markers"});
    r_.element([&] {
      if (const Json* rms = Reader::optional(block, "fit_rms"))
        m.attachment_fit_rms = non_negative(*rms, field_path(path, "fit_rms"), "fit_rms");
    });
    const std::string list_path = field_path(path, "markers");
    const Json& markers = r_.array(r_.required(block, path, "markers"), list_path, 1);
    std::unordered_map<std::string, size_t> first;  // marker name -> first entry naming it
    for (size_t i = 0; i < markers.size(); ++i)
      r_.element([&] { parse_attachment(markers[i], index_path(list_path, i), i, first, m); });
  }

  float non_negative(const Json& value, const std::string& path, const char* what) const {
    const float v = r_.number_float(value, path);
    if (v < 0.0f)
      r_.fail(ROMFACE_ERROR_INVALID_VALUE, path,
              std::string(what) + " " + number_text(value.get<double>()) +
                  " is negative (a distance in model units)");
    return v;
  }

  void parse_attachment(const Json& value, const std::string& path, size_t i,
                        std::unordered_map<std::string, size_t>& first, ParsedMapping& m) const {
    const Json& item = r_.object(value, path);
    r_.check_keys(item, path, {"marker", "position", "weights", "distance"});
    ParsedAttachment a;
    a.data.entry = static_cast<uint32_t>(i);
    bool ok = true;
    const auto part = [&](auto&& body) {
      if (!r_.element(body)) ok = false;
    };
    part([&] {
      const std::string marker_path = field_path(path, "marker");
      a.marker = r_.name(r_.required(item, path, "marker"), marker_path, "marker name");
      const auto earlier = first.emplace(a.marker, i).first;
      if (earlier->second != i)
        r_.fail(ROMFACE_ERROR_DUPLICATE_NAME, marker_path,
                "marker " + in_quotes(a.marker) + " is attached twice (also " +
                    field_path(index_path("attachments.markers", earlier->second), "marker") + ")");
    });
    part([&] {
      r_.vec3(r_.required(item, path, "position"), field_path(path, "position"), a.data.rest);
    });
    part([&] { parse_skin_weights(r_.required(item, path, "weights"), path, a); });
    part([&] {
      if (const Json* d = Reader::optional(item, "distance"))
        a.data.distance = non_negative(*d, field_path(path, "distance"), "distance");
    });
    if (!ok) r_.skip();  // reported field by field
    m.attachments.push_back(std::move(a));
  }

  // "weights": {"bone": w, ...}: 1 to kMaxAttachmentWeights bones, each weight in (0, 1] (each
  // its own element); normalised to sum 1.
  void parse_skin_weights(const Json& value, const std::string& path, ParsedAttachment& a) const {
    const std::string weights_path = field_path(path, "weights");
    const Json& weights = r_.object(value, weights_path);
    size_t count = 0;
    for (auto it = weights.begin(); it != weights.end(); ++it) count += it.key()[0] == '_' ? 0 : 1;
    if (count == 0)
      r_.fail(ROMFACE_ERROR_INVALID_VALUE, weights_path,
              "marker " + in_quotes(a.marker) + " has no bone weights (give 1 to " +
                  std::to_string(kMaxAttachmentWeights) + ")");
    if (count > kMaxAttachmentWeights)
      r_.fail(ROMFACE_ERROR_INVALID_VALUE, weights_path,
              "marker " + in_quotes(a.marker) + " has " + std::to_string(count) +
                  " bone weights; at most " + std::to_string(kMaxAttachmentWeights) +
                  " (keep the largest)");
    bool ok = true;
    double sum = 0.0;
    for (auto it = weights.begin(); it != weights.end(); ++it) {
      if (it.key()[0] == '_') continue;  // a comment
      ok = r_.element([&] {
        const std::string bone_path = field_path(weights_path, it.key());
        if (it.key().empty())
          r_.fail(ROMFACE_ERROR_INVALID_VALUE, bone_path, "a bone name is empty");
        const float w = r_.number_float(it.value(), bone_path);
        if (!(w > 0.0f && w <= 1.0f))
          r_.fail(ROMFACE_ERROR_INVALID_VALUE, bone_path,
                  "weight " + number_text(it.value().get<double>()) + " of bone " +
                      in_quotes(it.key()) + " must be greater than 0 and at most 1");
        a.data.weights[a.bones.size()] = w;
        a.bones.push_back(it.key());
        sum += double(w);
      }) && ok;
    }
    if (!ok) r_.skip();  // reported weight by weight
    a.data.weight_count = static_cast<uint32_t>(a.bones.size());
    for (uint32_t k = 0; k < a.data.weight_count; ++k)
      a.data.weights[k] = static_cast<float>(double(a.data.weights[k]) / sum);
  }

  SignedAxis signed_axis(const Json& value, const std::string& path, const char* what) const {
    const size_t i = r_.choice(value, path, what, kSignedAxes);
    return SignedAxis{static_cast<uint8_t>(i % 3), i >= 6 ? -1.0f : 1.0f};
  }

  // A signed permutation of the capture axes: ["x", "-z", "y"].
  AxisMap axis_map(const Json& value, const std::string& path) const {
    if (!value.is_array() || value.size() != 3)
      r_.fail(ROMFACE_ERROR_WRONG_TYPE, path,
              "expected an array of 3 axis names (\"x\", \"-y\", ...), found " + describe(value));
    AxisMap map{};
    int used_by[3] = {-1, -1, -1};
    for (size_t j = 0; j < 3; ++j) {
      const std::string item = index_path(path, j);
      const SignedAxis axis = signed_axis(value[j], item, "axis");
      if (used_by[axis.axis] >= 0)
        r_.fail(ROMFACE_ERROR_INVALID_VALUE, item,
                std::string("capture axis ") + kAxisNames[axis.axis] + " is already used by " +
                    index_path(path, size_t(used_by[axis.axis])) +
                    ": axes must be a signed permutation of x, y, z");
      used_by[axis.axis] = static_cast<int>(j);
      map.source[j] = axis.axis;
      map.sign[j] = axis.sign;
    }
    return map;
  }

  void parse_capture(const Json& c2m, ParsedMapping& m) const {
    const std::string path = "capture_to_model";
    r_.object(c2m, path);
    r_.check_keys(c2m, path, {"axes", "scale", "offset"});
    // Each field its own element (checking: all three are read).
    r_.element([&] {
      if (const Json* axes = Reader::optional(c2m, "axes"))
        m.axes = axis_map(*axes, path + ".axes");
    });
    r_.element([&] {
      if (const Json* scale = Reader::optional(c2m, "scale")) {
        m.scale = r_.number_float(*scale, path + ".scale");
        if (!(m.scale > 0.0f))
          r_.fail(ROMFACE_ERROR_INVALID_VALUE, path + ".scale",
                  "scale " + number_text(scale->get<double>()) +
                      " must be greater than 0 (leave it out to use the profile's units)");
      }
    });
    r_.element([&] {
      if (const Json* offset = Reader::optional(c2m, "offset"))
        r_.vec3(*offset, path + ".offset", m.offset);
    });
  }

  // Runs one field of the bone entry being read: a problem abandons that field only (checking:
  // the entry's other fields are still read); the entry is refused at its end (bone_ok_).
  template <typename Body>
  void part(Body&& body) {
    if (!r_.element(std::forward<Body>(body))) bone_ok_ = false;
  }

  // Every field of a bone entry is its own element (part): a designer sees all of an entry's
  // problems at once; a check that needs an earlier field which failed is left out quietly.
  ParsedBone parse_bone(const Json& value, const std::string& path, const ParsedMapping& m,
                        LimitSpace default_space) {
    const Json& b = r_.object(value, path);
    bone_ok_ = true;
    r_.check_keys(b, path,
                  {"bone", "drive", "marker", "markers", "method", "limits", "gain", "saturation",
                   "axes", "rotation", "prior"});
    ParsedBone bone;
    MappingBone& data = bone.bone_data;
    bone.bone = "?";  // in messages while its name is unknown
    part([&] {
      bone.bone = r_.name(r_.required(b, path, "bone"), field_path(path, "bone"), "bone name");
      current_bone_ = bone.bone;
    });

    size_t drive = 0;
    bool drive_known = true;
    part([&] {
      drive_known = false;
      if (const Json* d = Reader::optional(b, "drive"))
        drive = r_.choice(*d, field_path(path, "drive"), "drive", kDrives);
      drive_known = true;
    });
    data.drive = drive == 0   ? DRIVE_POSITION
                 : drive == 1 ? DRIVE_ROTATION
                              : uint32_t(DRIVE_POSITION | DRIVE_ROTATION);

    parse_markers(b, path, bone);

    data.method = m.default_method;
    part([&] {
      if (const Json* method = Reader::optional(b, "method"))
        data.method = method_at(r_.choice(*method, field_path(path, "method"), "method", kMethods));
    });
    data.limit_space = default_space;
    const Json* limits = Reader::optional(b, "limits");
    const std::string limits_path = field_path(path, "limits");
    drive_rule(drive_known, limits != nullptr, DRIVE_POSITION, limits_path, bone,
               "needs \"limits\"", "has position limits", "rotation");
    if (limits) part([&] { parse_limits(*limits, limits_path, bone); });

    for (size_t a = 0; a < 3; ++a) data.gain[a] = 1.0f;
    part([&] {
      if (const Json* gain = Reader::optional(b, "gain"))
        parse_gain(*gain, field_path(path, "gain"), data);
    });
    data.saturation = SATURATION_HARD;
    data.soft_knee = 0.8f;
    part([&] {
      if (const Json* saturation = Reader::optional(b, "saturation"))
        parse_saturation(*saturation, field_path(path, "saturation"), data);
    });
    data.axes = m.axes;
    part([&] {
      if (const Json* axes = Reader::optional(b, "axes"))
        data.axes = axis_map(*axes, field_path(path, "axes"));
    });
    data.solve_prior = -1.0f;
    part([&] {
      if (const Json* prior = Reader::optional(b, "prior"))
        data.solve_prior = solve_prior_value(*prior, field_path(path, "prior"));
    });
    const Json* rotation = Reader::optional(b, "rotation");
    const std::string rotation_path = field_path(path, "rotation");
    drive_rule(drive_known, rotation != nullptr, DRIVE_ROTATION, rotation_path, bone,
               "needs \"rotation\" channels", "has rotation channels", "position");
    if (rotation) part([&] { parse_rotation(*rotation, rotation_path, bone); });
    return bone;  // the caller refuses it if a field failed (bone_ok_)
  }

  // A field (`present` at `path`) that a drive with `bit` needs and a drive without it refuses;
  // one part, left out when the drive itself was refused (which rule applies is unknown).
  void drive_rule(bool drive_known, bool present, uint32_t bit, const std::string& path,
                  const ParsedBone& bone, const char* needs, const char* has,
                  const char* other_drive) {
    if (!drive_known) return;
    part([&] {
      const uint32_t drive = bone.bone_data.drive;
      if ((drive & bit) && !present)
        r_.fail(ROMFACE_ERROR_MISSING_FIELD, path,
                "bone " + in_quotes(bone.bone) + " is driven by " + drive_name(bone.bone_data) +
                    " and " + needs);
      if (!(drive & bit) && present)
        r_.fail(ROMFACE_ERROR_INVALID_VALUE, path,
                "bone " + in_quotes(bone.bone) + " " + has + " but drive is \"" + other_drive +
                    "\" (use drive \"both\")");
    });
  }

  static std::string drive_name(const MappingBone& data) {
    return data.drive == DRIVE_POSITION   ? kDrives[0]
           : data.drive == DRIVE_ROTATION ? kDrives[1]
                                          : kDrives[2];
  }

  // "marker" or "markers" (each listed marker its own part).
  void parse_markers(const Json& b, const std::string& path, ParsedBone& bone) {
    const Json* single = Reader::optional(b, "marker");
    const Json* list = Reader::optional(b, "markers");
    const std::string list_path = field_path(path, "markers");
    part([&] {
      if (single && list)
        r_.fail(ROMFACE_ERROR_INVALID_VALUE, list_path,
                "bone " + in_quotes(bone.bone) + " has both \"marker\" and \"markers\": give one");
      if (!single && !list)
        r_.fail(ROMFACE_ERROR_MISSING_FIELD, field_path(path, "marker"),
                "bone " + in_quotes(bone.bone) + " needs \"marker\" or \"markers\"");
      if (single) {
        bone.marker_names.push_back(r_.name(*single, field_path(path, "marker"), "marker name"));
        bone.marker_weights.push_back(1.0f);
        bone.bone_data.marker_shorthand = true;
        return;
      }
      r_.array(*list, list_path, 1);
      for (size_t k = 0; k < list->size(); ++k)
        part([&] { parse_marker_item((*list)[k], list_path, k, bone); });
    });
  }

  void parse_marker_item(const Json& item, const std::string& list_path, size_t k,
                         ParsedBone& bone) {
    std::string item_path = index_path(list_path, k);
    std::string name;
    float weight = 1.0f;
    if (item.is_object()) {
      r_.check_keys(item, item_path, {"name", "weight"});
      name = r_.name(r_.required(item, item_path, "name"), field_path(item_path, "name"),
                     "marker name");
      if (const Json* w = Reader::optional(item, "weight")) {
        const std::string weight_path = field_path(item_path, "weight");
        weight = r_.number_float(*w, weight_path);
        if (!(weight > 0.0f))
          r_.fail(ROMFACE_ERROR_INVALID_VALUE, weight_path,
                  "weight " + number_text(w->get<double>()) + " of marker " + in_quotes(name) +
                      " must be greater than 0");
      }
      item_path = field_path(item_path, "name");
    } else if (item.is_string()) {
      name = r_.name(item, item_path, "marker name");
    } else {
      r_.fail(
          ROMFACE_ERROR_WRONG_TYPE, item_path,
          "expected a marker name or {\"name\": ..., \"weight\": ...}, found " + describe(item));
    }
    for (size_t earlier = 0; earlier < bone.marker_names.size(); ++earlier)
      if (bone.marker_names[earlier] == name)
        r_.fail(ROMFACE_ERROR_DUPLICATE_NAME, item_path,
                "marker " + in_quotes(name) + " is listed twice for bone " + in_quotes(bone.bone) +
                    " (also " + index_path(list_path, earlier) + ")");
    bone.marker_names.push_back(std::move(name));
    bone.marker_weights.push_back(weight);
  }

  // "space", "min" and "max" each a part; then every axis whose min > max, or (local limits)
  // every axis whose range excludes the rest offset 0.
  void parse_limits(const Json& value, const std::string& path, ParsedBone& bone) {
    MappingBone& data = bone.bone_data;
    const Json& limits = r_.object(value, path);
    r_.check_keys(limits, path, {"space", "min", "max"});
    bool ok = true;
    const auto step = [&](auto&& body) {
      if (!r_.element(body)) ok = bone_ok_ = false;
    };
    step([&] {
      if (const Json* space = Reader::optional(limits, "space"))
        data.limit_space = space_at(r_.choice(*space, field_path(path, "space"), "space", kSpaces));
    });
    const std::string min_path = field_path(path, "min"), max_path = field_path(path, "max");
    step([&] { r_.vec3(r_.required(limits, path, "min"), min_path, data.limit_min); });
    step([&] { r_.vec3(r_.required(limits, path, "max"), max_path, data.limit_max); });
    if (!ok) return;
    for (size_t a = 0; a < 3; ++a)
      step([&] {
        if (data.limit_min[a] > data.limit_max[a])
          r_.fail(
              ROMFACE_ERROR_MIN_GREATER_THAN_MAX, index_path(min_path, a),
              string_printf("bone \"%s\": min %s %s is greater than max %s %s", bone.bone.c_str(),
                            kAxisNames[a], number_text(data.limit_min[a]).c_str(), kAxisNames[a],
                            number_text(data.limit_max[a]).c_str()));
      });
    // Local limits are offsets from the bone's rest translation, so the rest (0) is known here.
    if (!ok || data.limit_space != LIMITS_LOCAL) return;
    for (size_t a = 0; a < 3; ++a)
      step([&] {
        if (data.limit_min[a] > 0.0f || data.limit_max[a] < 0.0f)
          r_.fail(ROMFACE_ERROR_REST_OUTSIDE_LIMITS,
                  index_path(data.limit_min[a] > 0.0f ? min_path : max_path, a),
                  string_printf("bone \"%s\": local limits %s [%s, %s] exclude the rest offset 0",
                                bone.bone.c_str(), kAxisNames[a],
                                number_text(data.limit_min[a]).c_str(),
                                number_text(data.limit_max[a]).c_str()));
      });
  }

  void parse_gain(const Json& gain, const std::string& path, MappingBone& data) const {
    if (gain.is_array()) {
      r_.vec3(gain, path, data.gain);
      for (size_t a = 0; a < 3; ++a)
        if (data.gain[a] < 0.0f)
          r_.fail(ROMFACE_ERROR_INVALID_VALUE, index_path(path, a),
                  "gain " + number_text(data.gain[a]) + " is negative");
      return;
    }
    if (!gain.is_number())
      r_.fail(ROMFACE_ERROR_WRONG_TYPE, path,
              "expected a number or an array of 3 numbers, found " + describe(gain));
    const float g = r_.number_float(gain, path);
    if (g < 0.0f)
      r_.fail(ROMFACE_ERROR_INVALID_VALUE, path, "gain " + number_text(g) + " is negative");
    for (size_t a = 0; a < 3; ++a) data.gain[a] = g;
  }

  // A prior (solve.prior, a bone's "prior"): a number >= 0.
  float solve_prior_value(const Json& value, const std::string& path) const {
    const float prior = r_.number_float(value, path);
    if (!(prior >= 0.0f))
      r_.fail(ROMFACE_ERROR_INVALID_VALUE, path,
              "prior " + number_text(value.get<double>()) + " is negative");
    return prior;
  }

  void parse_saturation(const Json& value, const std::string& path, MappingBone& data) const {
    if (value.is_string()) {
      data.saturation = r_.choice(value, path, "saturation", kSaturations) == 0 ? SATURATION_HARD
                                                                                : SATURATION_SOFT;
      return;
    }
    if (!value.is_object())
      r_.fail(ROMFACE_ERROR_WRONG_TYPE, path,
              "expected \"hard\", \"soft\" or {\"type\": \"soft\", \"knee\": 0.8}, found " +
                  describe(value));
    r_.check_keys(value, path, {"type", "knee"});
    const std::string type_path = field_path(path, "type");
    data.saturation =
        r_.choice(r_.required(value, path, "type"), type_path, "saturation type", kSaturations) == 0
            ? SATURATION_HARD
            : SATURATION_SOFT;
    if (const Json* knee = Reader::optional(value, "knee")) {
      const std::string knee_path = field_path(path, "knee");
      data.soft_knee = r_.number_float(*knee, knee_path);
      if (!(data.soft_knee > 0.0f && data.soft_knee < 1.0f))
        r_.fail(ROMFACE_ERROR_INVALID_VALUE, knee_path,
                "knee " + number_text(knee->get<double>()) +
                    " must lie strictly between 0 and 1 (the fraction of the range kept linear)");
    }
  }

  float degrees(const Json& channel, const std::string& path, const char* key) const {
    const std::string item = field_path(path, key);
    const float deg = r_.number_float(r_.required(channel, path, key), item);
    if (std::fabs(deg) > 180.0f)
      r_.fail(ROMFACE_ERROR_INVALID_VALUE, item,
              std::string(key) + " " + number_text(deg) + " is beyond +-180 degrees");
    return deg;
  }

  // At most 3 channels; each channel, and each of its fields, is its own part.
  void parse_rotation(const Json& value, const std::string& path, ParsedBone& bone) {
    MappingBone& data = bone.bone_data;
    r_.array(value, path, 1);
    part([&] {
      if (value.size() > 3)
        r_.fail(ROMFACE_ERROR_INVALID_VALUE, path,
                "has " + std::to_string(value.size()) + " channels; at most 3 are allowed");
    });
    data.rotation_count = static_cast<uint32_t>(std::min<size_t>(value.size(), 3));
    for (size_t c = 0; c < value.size(); ++c) {
      RotationChannel spare{};  // (checking) channels beyond the third are read, then dropped
      RotationChannel& out = c < 3 ? data.rotation[c] : spare;
      part([&] { parse_channel(value[c], index_path(path, c), bone, out); });
    }
  }

  void parse_channel(const Json& value, const std::string& item, const ParsedBone& bone,
                     RotationChannel& out) {
    const Json& channel = r_.object(value, item);
    r_.check_keys(channel, item, {"axis", "driver", "min_deg", "max_deg", "degrees_per_unit"});
    part([&] { parse_channel_axis(r_.required(channel, item, "axis"), item, out); });
    part([&] {
      const SignedAxis driver =
          signed_axis(r_.required(channel, item, "driver"), field_path(item, "driver"), "driver");
      out.driver_axis = driver.axis;
      out.driver_sign = driver.sign;
    });
    bool limited = true;
    part([&] {
      limited = false;
      out.min_degrees = degrees(channel, item, "min_deg");
      limited = true;
    });
    part([&] {
      const bool min_ok = limited;
      limited = false;
      out.max_degrees = degrees(channel, item, "max_deg");
      limited = min_ok;
    });
    if (limited)
      part([&] {
        if (out.min_degrees > out.max_degrees)
          r_.fail(ROMFACE_ERROR_MIN_GREATER_THAN_MAX, field_path(item, "min_deg"),
                  string_printf("bone \"%s\": min_deg %s is greater than max_deg %s",
                                bone.bone.c_str(), number_text(out.min_degrees).c_str(),
                                number_text(out.max_degrees).c_str()));
        if (out.min_degrees > 0.0f || out.max_degrees < 0.0f)
          r_.fail(ROMFACE_ERROR_REST_OUTSIDE_LIMITS,
                  field_path(item, out.min_degrees > 0.0f ? "min_deg" : "max_deg"),
                  string_printf("bone \"%s\": angle range [%s, %s] excludes the rest angle 0",
                                bone.bone.c_str(), number_text(out.min_degrees).c_str(),
                                number_text(out.max_degrees).c_str()));
      });
    out.degrees_per_unit = 0.0f;
    part([&] {
      if (const Json* dpu = Reader::optional(channel, "degrees_per_unit")) {
        const std::string dpu_path = field_path(item, "degrees_per_unit");
        out.degrees_per_unit = r_.number_float(*dpu, dpu_path);
        if (out.degrees_per_unit < 0.0f)
          r_.fail(ROMFACE_ERROR_INVALID_VALUE, dpu_path,
                  "degrees_per_unit " + number_text(out.degrees_per_unit) + " is negative");
      }
    });
  }

  // A signed axis name ("-y") or an array of 3 numbers with a direction (normalised).
  void parse_channel_axis(const Json& axis, const std::string& item, RotationChannel& out) const {
    const std::string axis_path = field_path(item, "axis");
    if (axis.is_string()) {
      const SignedAxis a = signed_axis(axis, axis_path, "axis");
      out.axis[0] = out.axis[1] = out.axis[2] = 0.0f;
      out.axis[a.axis] = a.sign;
    } else if (axis.is_array()) {
      double v[3];
      r_.vec3(axis, axis_path, v);
      const double length = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
      if (!(length > 1e-12) || !std::isfinite(length))
        r_.fail(ROMFACE_ERROR_INVALID_VALUE, axis_path,
                "rotation axis [" + number_text(v[0]) + ", " + number_text(v[1]) + ", " +
                    number_text(v[2]) + "] has no direction (zero length)");
      for (size_t a = 0; a < 3; ++a) out.axis[a] = static_cast<float>(v[a] / length);
    } else {
      r_.fail(ROMFACE_ERROR_WRONG_TYPE, axis_path,
              "expected an axis name (\"x\", \"-y\", ...) or an array of 3 numbers, found " +
                  describe(axis));
    }
  }

  // "constraints": [{"type": "contact", "upper": ..., "lower": ..., "axis": "+y", "gap": 0,
  // "weight": 0.5}]. Both bones must be position-driven entries of this mapping.
  void parse_constraints(const Json& value, const std::unordered_map<std::string, size_t>& entries,
                         ParsedMapping& m) const {
    r_.array(value, "constraints");
    std::vector<std::string> driven;
    for (const ParsedBone& bone : m.bones) driven.push_back(bone.bone);
    for (size_t c = 0; c < value.size(); ++c)
      r_.element([&] { parse_contact(value[c], c, entries, driven, m); });
  }

  void parse_contact(const Json& value, size_t c,
                     const std::unordered_map<std::string, size_t>& entries,
                     const std::vector<std::string>& driven, ParsedMapping& m) const {
    {
      const std::string path = index_path("constraints", c);
      const Json& item = r_.object(value, path);
      r_.choice(r_.required(item, path, "type"), field_path(path, "type"), "constraint type",
                kConstraintTypes);
      r_.check_keys(item, path, {"type", "upper", "lower", "axis", "gap", "weight"});
      MappingContact contact{};
      contact.entry = static_cast<uint32_t>(c);
      std::string names[2];
      const char* const keys[2] = {"upper", "lower"};
      for (int side = 0; side < 2; ++side) {
        const std::string bone_path = field_path(path, keys[side]);
        names[side] = r_.name(r_.required(item, path, keys[side]), bone_path, "bone name");
        const auto entry = entries.find(names[side]);
        if (entry == entries.end() && refused_.count(names[side])) r_.skip();  // reported
        if (entry == entries.end())
          r_.fail(ROMFACE_ERROR_UNKNOWN_BONE, bone_path,
                  "bone " + in_quotes(names[side]) + " is not driven by the mapping (a contact " +
                      "needs two of its bones)" + did_you_mean(names[side], driven));
        if (!(m.bones[entry->second].bone_data.drive & DRIVE_POSITION))
          r_.fail(ROMFACE_ERROR_INVALID_VALUE, bone_path,
                  "bone " + in_quotes(names[side]) + " (" +
                      index_path("bones", m.bones[entry->second].bone_data.entry) +
                      ") is driven by rotation only: a contact needs a position-driven bone " +
                      "(drive \"position\" or \"both\")");
        (side == 0 ? contact.upper_entry : contact.lower_entry) = uint32_t(entry->second);
      }
      if (names[0] == names[1])
        r_.fail(ROMFACE_ERROR_INVALID_VALUE, field_path(path, "lower"),
                "upper and lower are the same bone " + in_quotes(names[0]) +
                    ": a contact needs two bones");
      const size_t axis = r_.choice(r_.required(item, path, "axis"), field_path(path, "axis"),
                                    "axis", kContactAxes);
      contact.axis = uint8_t(axis / 2);
      contact.sign = axis % 2 == 0 ? 1.0f : -1.0f;
      contact.gap = 0.0f;
      if (const Json* gap = Reader::optional(item, "gap")) {
        const std::string gap_path = field_path(path, "gap");
        contact.gap = r_.number_float(*gap, gap_path);
        if (contact.gap < 0.0f)
          r_.fail(ROMFACE_ERROR_INVALID_VALUE, gap_path,
                  "gap " + number_text(gap->get<double>()) +
                      " is negative (it is the smallest distance, in model units, the upper " +
                      "bone keeps above the lower one)");
      }
      contact.weight = 0.5f;
      if (const Json* weight = Reader::optional(item, "weight")) {
        const std::string weight_path = field_path(path, "weight");
        contact.weight = r_.number_float(*weight, weight_path);
        if (!(contact.weight >= 0.0f && contact.weight <= 1.0f))
          r_.fail(ROMFACE_ERROR_INVALID_VALUE, weight_path,
                  "weight " + number_text(weight->get<double>()) +
                      " must lie between 0 and 1 (the upper bone's share of the correction)");
      }
      m.contact_bones.push_back(names[0]);
      m.contact_bones.push_back(names[1]);
      m.contacts.push_back(contact);
    }
  }

  // "solve": {"prior": 0.05, "robust_scale": 0.002, "iterations": 8}
  void parse_solve(const Json& value, ParsedMapping& m) const {
    r_.object(value, "solve");
    r_.check_keys(value, "solve", {"prior", "robust_scale", "iterations"});
    if (const Json* v = Reader::optional(value, "prior")) {
      m.solve_prior = solve_prior_value(*v, "solve.prior");
    }
    if (const Json* v = Reader::optional(value, "robust_scale")) {
      m.solve_robust_scale = r_.number_float(*v, "solve.robust_scale");
      if (!(m.solve_robust_scale > 0.0f))
        r_.fail(
            ROMFACE_ERROR_INVALID_VALUE, "solve.robust_scale",
            "robust_scale " + number_text(v->get<double>()) + " must be positive (model units)");
    }
    if (const Json* v = Reader::optional(value, "iterations")) {
      const double n = r_.number(*v, "solve.iterations");
      if (!(n >= 1.0 && n <= 64.0 && n == std::floor(n)))
        r_.fail(ROMFACE_ERROR_INVALID_VALUE, "solve.iterations",
                "iterations " + number_text(n) + " must be a whole number from 1 to 64");
      m.solve_iterations = uint32_t(n);
    }
  }

  const Reader& r_;
  std::string current_bone_;                 // name of the bone entry being read, once known
  bool bone_ok_ = true;                      // (checking) no field of that entry failed
  std::unordered_set<std::string> refused_;  // (checking) names of refused bone entries
};

romface_result pack(const ParsedMapping& m, const std::string& source,
                    const romface_load_desc* desc, romface_mapping** out, romface_error* error) {
  size_t marker_total = 0, string_bytes = source.size() + 1;
  for (const ParsedBone& bone : m.bones) {
    marker_total += bone.marker_names.size();
    string_bytes += bone.bone.size() + 1;
    for (const std::string& name : bone.marker_names) string_bytes += name.size() + 1;
  }
  for (const std::string& name : m.contact_bones) string_bytes += name.size() + 1;
  for (const ParsedAttachment& a : m.attachments) {
    string_bytes += a.marker.size() + 1;
    for (const std::string& name : a.bones) string_bytes += name.size() + 1;
  }
  Layout layout;
  const size_t at_mapping = layout.add<romface_mapping>(1);
  const size_t at_bones = layout.add<MappingBone>(m.bones.size());
  const size_t at_refs = layout.add<MarkerRef>(marker_total);
  const size_t at_contacts = layout.add<MappingContact>(m.contacts.size());
  const size_t at_attachments = layout.add<MappingAttachment>(m.attachments.size());
  const size_t at_strings = layout.add<char>(string_bytes);

  const Allocator allocator = resolve_allocator(desc ? &desc->allocator : nullptr);
  char* base = static_cast<char*>(allocator.alloc(layout.size(), 16));
  if (!base)
    return fail(error, ROMFACE_ERROR_OUT_OF_MEMORY, source, "", 0, 0,
                "could not allocate %zu bytes for the mapping", layout.size());
  std::memset(base, 0, layout.size());

  romface_mapping* mapping = new (base + at_mapping) romface_mapping{};
  char* strings = base + at_strings;
  auto store = [&strings](const std::string& text) {
    char* at = copy_string(strings, text);
    strings += text.size() + 1;
    return at;
  };
  mapping->allocator = allocator;
  mapping->memory_size = layout.size();
  mapping->source_name = store(source);
  mapping->default_method = m.default_method;
  mapping->axes = m.axes;
  mapping->scale = m.scale;
  std::copy(m.offset, m.offset + 3, mapping->offset);
  mapping->bone_count = static_cast<uint32_t>(m.bones.size());

  MappingBone* bones = m.bones.empty() ? nullptr : reinterpret_cast<MappingBone*>(base + at_bones);
  MarkerRef* refs = marker_total == 0 ? nullptr : reinterpret_cast<MarkerRef*>(base + at_refs);
  for (size_t j = 0; j < m.bones.size(); ++j) {
    const ParsedBone& parsed = m.bones[j];
    MappingBone& bone = bones[j];
    bone = parsed.bone_data;
    bone.bone = store(parsed.bone);
    bone.marker_count = static_cast<uint32_t>(parsed.marker_names.size());
    bone.markers = refs;
    for (size_t k = 0; k < parsed.marker_names.size(); ++k) {
      refs->name = store(parsed.marker_names[k]);
      refs->weight = parsed.marker_weights[k];
      ++refs;
    }
  }
  mapping->bones = bones;

  MappingContact* contacts =
      m.contacts.empty() ? nullptr : reinterpret_cast<MappingContact*>(base + at_contacts);
  for (size_t c = 0; c < m.contacts.size(); ++c) {
    contacts[c] = m.contacts[c];
    contacts[c].upper = store(m.contact_bones[2 * c]);
    contacts[c].lower = store(m.contact_bones[2 * c + 1]);
  }
  mapping->contact_count = static_cast<uint32_t>(m.contacts.size());
  mapping->contacts = contacts;

  MappingAttachment* attachments =
      m.attachments.empty() ? nullptr : reinterpret_cast<MappingAttachment*>(base + at_attachments);
  for (size_t i = 0; i < m.attachments.size(); ++i) {
    attachments[i] = m.attachments[i].data;
    attachments[i].marker = store(m.attachments[i].marker);
    for (size_t k = 0; k < m.attachments[i].bones.size(); ++k)
      attachments[i].bones[k] = store(m.attachments[i].bones[k]);
  }
  mapping->attachment_count = static_cast<uint32_t>(m.attachments.size());
  mapping->attachments = attachments;
  mapping->attachment_fit_rms = m.attachment_fit_rms;
  mapping->solve_prior = m.solve_prior;
  mapping->solve_robust_scale = m.solve_robust_scale;
  mapping->solve_iterations = m.solve_iterations;

  *out = mapping;
  succeed(error);
  return ROMFACE_OK;
}

romface_result load(const char* data, size_t size, const std::string& source,
                    const romface_load_desc* desc, romface_mapping** out, romface_error* error) {
  const Reporter reporter = Reporter::stop_at_first(error, source);
  const Reader reader(reporter);
  const Json doc = reader.parse(data, size);
  MappingParser parser(reader);
  const ParsedMapping parsed = parser.parse(doc);
  return pack(parsed, source, desc, out, error);
}

// The loader's walk, every problem; then, with a profile and/or a skeleton, the rig's binding
// rules over the entries that passed (packed as a partial mapping: the binding reads one).
romface_result check(const char* data, size_t size, const std::string& source,
                     const romface_check_desc* desc, romface_problem_fn fn, void* user) {
  const Reporter reporter = Reporter::collect(fn, user, source);
  return reporter.check([&] {
    const Reader reader(reporter);
    ParsedMapping parsed;
    const bool walked = reporter.element([&] {
      const Json doc = reader.parse(data, size);
      MappingParser parser(reader);
      parsed = parser.parse(doc);
    });
    if (!walked || !desc || !(desc->profile || desc->skeleton)) return;
    romface_mapping* partial = nullptr;
    romface_error error{};
    if (pack(parsed, source, nullptr, &partial, &error) != ROMFACE_OK) throw std::bad_alloc();
    const std::unique_ptr<romface_mapping, void (*)(romface_mapping*)> owned(
        partial, romface_mapping_destroy);  // also when the callback stops the walk
    ParsedMapping refused_entries;
    refused_entries.bones = std::move(parsed.refused);
    romface_mapping* refused = nullptr;
    if (pack(refused_entries, source, nullptr, &refused, &error) != ROMFACE_OK)
      throw std::bad_alloc();
    const std::unique_ptr<romface_mapping, void (*)(romface_mapping*)> owned_refused(
        refused, romface_mapping_destroy);
    check_binding(desc->profile, *partial, desc->skeleton, reporter, refused);
  });
}

}  // namespace
}  // namespace romface

using namespace romface;

extern "C" const char* romface_method_name(romface_method method) {
  const int index = static_cast<int>(method);
  if (index < 0 || index >= ROMFACE_METHOD_COUNT_) return "unknown";
  return kMethodNames[index];
}

extern "C" romface_method romface_method_from_name(const char* name) {
  if (!name) return ROMFACE_METHOD_COUNT_;
  for (int i = 0; i < ROMFACE_METHOD_COUNT_; ++i)
    if (std::strcmp(kMethodNames[i], name) == 0) return static_cast<romface_method>(i);
  return ROMFACE_METHOD_COUNT_;
}

extern "C" romface_result romface_mapping_load_file(const char* path, const romface_load_desc* desc,
                                                    romface_mapping** out_mapping,
                                                    romface_error* error) {
  if (out_mapping) *out_mapping = nullptr;
  if (!path || !out_mapping)
    return fail_quietly(error, ROMFACE_ERROR_INVALID_ARGUMENT, "romface_mapping_load_file",
                        !path ? "path is NULL" : "out_mapping is NULL");
  return guarded(error, path, [&] {
    std::string text, why;
    if (!read_file(path, text, why))
      return fail(error, ROMFACE_ERROR_IO, path, "", 0, 0, "cannot read the mapping: %s",
                  why.c_str());
    return load(text.data(), text.size(), path, desc, out_mapping, error);
  });
}

extern "C" romface_result romface_mapping_load_memory(const void* json, size_t size,
                                                      const romface_load_desc* desc,
                                                      romface_mapping** out_mapping,
                                                      romface_error* error) {
  if (out_mapping) *out_mapping = nullptr;
  if (!json || !out_mapping)
    return fail_quietly(error, ROMFACE_ERROR_INVALID_ARGUMENT, "romface_mapping_load_memory",
                        !json ? "json is NULL" : "out_mapping is NULL");
  const char* source = desc && desc->source_name ? desc->source_name : "<memory>";
  return guarded(error, source, [&] {
    return load(static_cast<const char*>(json), size, source, desc, out_mapping, error);
  });
}

extern "C" romface_result romface_mapping_check_memory(const void* json, size_t size,
                                                       const romface_check_desc* desc,
                                                       romface_problem_fn fn, void* user) {
  if (!json) return ROMFACE_ERROR_INVALID_ARGUMENT;
  const char* source = desc && desc->source_name ? desc->source_name : "<memory>";
  return guarded(nullptr, source, [&] {
    return check(static_cast<const char*>(json), size, source, desc, fn, user);
  });
}

extern "C" void romface_mapping_destroy(romface_mapping* mapping) {
  if (!mapping) return;
  const Allocator allocator = mapping->allocator;
  allocator.free(mapping);
}

extern "C" size_t romface_mapping_bone_count(const romface_mapping* mapping) {
  return mapping ? mapping->bone_count : 0;
}

extern "C" const char* romface_mapping_bone_name(const romface_mapping* mapping, size_t index) {
  if (!mapping || index >= mapping->bone_count) return nullptr;
  return mapping->bones[index].bone;
}
