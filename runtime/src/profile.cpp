// The performance profile loader ("romface.profile", version 1; docs/formats.md) and its queries.
// Parses into temporaries, validates everything, then packs the profile into one allocation.
#include <algorithm>
#include <cmath>
#include <new>
#include <unordered_map>

#include "json_reader.h"
#include "model.h"
#include "rigid.h"

namespace romface {
namespace {

struct ParsedMarker {
  std::string name;
  float rest[3];
  float min[3];
  float max[3];
};

struct ParsedProfile {
  std::string units;
  double rate_hz = 0.0;
  std::vector<ParsedMarker> markers;
  std::vector<uint32_t> stable_markers;
  std::vector<double> stable_reference;
  HierarchyMethod hierarchy_method = HIERARCHY_NONE;
  std::vector<uint32_t> jaw_markers;
  std::vector<double> jaw_reference;
  std::vector<uint32_t> child_markers;
  std::vector<float> child_weights;
};

const char* const kAxisNames[3] = {"x", "y", "z"};

double distance(const double a[3], const double b[3]) {
  const double d[3] = {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
  return std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
}

// Distance of `p` from the line through `a` and `b` (a != b).
double distance_to_line(const double p[3], const double a[3], const double b[3]) {
  const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
  const double v[3] = {p[0] - a[0], p[1] - a[1], p[2] - a[2]};
  const double c[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2],
                       u[0] * v[1] - u[1] * v[0]};
  return std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]) /
         std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
}

// True if the points (count * 3 doubles) span a plane: a rigid fit to them is well defined.
bool spans_a_plane(const std::vector<double>& points) {
  const size_t count = points.size() / 3;
  size_t a = 0, b = 0;
  double longest = 0.0;
  for (size_t i = 0; i < count; ++i)
    for (size_t j = i + 1; j < count; ++j) {
      const double d = distance(&points[3 * i], &points[3 * j]);
      if (d > longest) {
        longest = d;
        a = i;
        b = j;
      }
    }
  if (!(longest > 0.0)) return false;
  double widest = 0.0;
  for (size_t i = 0; i < count; ++i)
    widest = std::max(widest, distance_to_line(&points[3 * i], &points[3 * a], &points[3 * b]));
  return widest > 1e-6 * longest;
}

class ProfileParser {
 public:
  explicit ProfileParser(const Reader& reader) : r_(reader) {}

  // The whole document, in file order. Elements (each abandoned alone by a problem while
  // checking): every top-level field, every marker.
  ParsedProfile parse(const Json& doc) {
    r_.check_header(doc, "romface.profile");
    r_.check_keys(doc, "",
                  {kSchemaKey, "format", "version", "units", "rate_hz", "axes", "markers",
                   "stabilisation", "hierarchy", "cleaning", "provenance"});
    ParsedProfile p;
    r_.element([&] {
      p.units = kUnits[r_.choice(r_.required(doc, "", "units"), "units", "units", kUnits)];
    });
    r_.element([&] {
      if (const Json* rate = Reader::optional(doc, "rate_hz")) {
        p.rate_hz = r_.number(*rate, "rate_hz");
        if (p.rate_hz < 0.0)
          r_.fail(ROMFACE_ERROR_INVALID_VALUE, "rate_hz",
                  "rate_hz " + number_text(p.rate_hz) + " is negative (0 means unknown)");
      }
    });
    r_.element([&] {
      if (const Json* axes = Reader::optional(doc, "axes")) parse_axes(*axes);
    });
    // (checking) Without markers, the lists naming them cannot be checked.
    if (!r_.element([&] { parse_markers(r_.required(doc, "", "markers"), p); })) return p;
    r_.element([&] {
      if (const Json* s = Reader::optional(doc, "stabilisation", true)) parse_stabilisation(*s, p);
    });
    r_.element([&] {
      if (const Json* h = Reader::optional(doc, "hierarchy", true)) parse_hierarchy(*h, p);
    });
    for (const char* free_block : {"cleaning", "provenance"})
      r_.element([&] {
        if (const Json* block = Reader::optional(doc, free_block)) r_.object(*block, free_block);
      });
    return p;
  }

 private:
  const std::vector<std::string> kUnits{"mm", "cm", "m"};

  void parse_axes(const Json& axes) {
    r_.object(axes, "axes");
    r_.check_keys(axes, "axes", {"up", "forward", "left"});
    for (const char* key : {"up", "forward", "left"})
      if (const Json* v = Reader::optional(axes, key)) r_.string(*v, field_path("axes", key));
  }

  void parse_markers(const Json& list, ParsedProfile& p) {
    r_.array(list, "markers", 1);
    p.markers.reserve(list.size());
    for (size_t i = 0; i < list.size(); ++i) {
      std::string name;
      const bool parsed = r_.element([&] { parse_marker(list[i], i, name, p); });
      if (!parsed && !name.empty()) refused_.insert(name);
    }
  }

  // Marker `i`; `name` receives its name once it is known.
  void parse_marker(const Json& value, size_t i, std::string& name, ParsedProfile& p) {
    {
      const std::string path = index_path("markers", i);
      const Json& m = r_.object(value, path);
      r_.check_keys(m, path, {"name", "rest", "min", "max"});
      ParsedMarker marker;
      marker.name = r_.name(r_.required(m, path, "name"), field_path(path, "name"), "marker name");
      name = marker.name;
      auto earlier = index_.find(marker.name);
      if (earlier != index_.end())
        r_.fail(ROMFACE_ERROR_DUPLICATE_NAME, field_path(path, "name"),
                "marker " + in_quotes(marker.name) + " is already defined by " +
                    index_path("markers", entry_[earlier->second]));
      r_.vec3(r_.required(m, path, "rest"), field_path(path, "rest"), marker.rest);
      r_.vec3(r_.required(m, path, "min"), field_path(path, "min"), marker.min);
      r_.vec3(r_.required(m, path, "max"), field_path(path, "max"), marker.max);
      for (size_t a = 0; a < 3; ++a)
        if (marker.min[a] > marker.max[a])
          r_.fail(
              ROMFACE_ERROR_MIN_GREATER_THAN_MAX, index_path(field_path(path, "min"), a),
              string_printf("marker \"%s\": min %s %s is greater than max %s %s",
                            marker.name.c_str(), kAxisNames[a], number_text(marker.min[a]).c_str(),
                            kAxisNames[a], number_text(marker.max[a]).c_str()));
      for (size_t a = 0; a < 3; ++a)
        if (marker.rest[a] < marker.min[a] || marker.rest[a] > marker.max[a])
          r_.fail(ROMFACE_ERROR_REST_OUTSIDE_LIMITS, index_path(field_path(path, "rest"), a),
                  string_printf(
                      "marker \"%s\": rest %s %s is outside [%s, %s]", marker.name.c_str(),
                      kAxisNames[a], number_text(marker.rest[a]).c_str(),
                      number_text(marker.min[a]).c_str(), number_text(marker.max[a]).c_str()));
      index_.emplace(marker.name, static_cast<uint32_t>(p.markers.size()));
      entry_.push_back(i);
      names_.push_back(marker.name);
      p.markers.push_back(std::move(marker));
    }
  }

  // A list of names of profile markers: unique, known, at least `min_count`. `fit`: the markers
  // of a rigid fit, at most kMaxFitPoints of them.
  std::vector<uint32_t> marker_list(const Json& list, const std::string& path, size_t min_count,
                                    bool fit = false) {
    r_.array(list, path, min_count);
    if (fit && list.size() > kMaxFitPoints)
      r_.fail(ROMFACE_ERROR_INVALID_VALUE, path,
              "has " + std::to_string(list.size()) + " markers; at most " +
                  std::to_string(kMaxFitPoints) + " may take part in a rigid fit");
    std::vector<uint32_t> indices;
    for (size_t k = 0; k < list.size(); ++k) {
      const std::string item = index_path(path, k);
      const std::string name = r_.name(list[k], item, "marker name");
      auto found = index_.find(name);
      if (found == index_.end() && refused_.count(name)) r_.skip();  // (checking) reported
      if (found == index_.end())
        r_.fail(ROMFACE_ERROR_UNKNOWN_MARKER, item,
                "marker " + in_quotes(name) + " is not in the profile's markers" +
                    did_you_mean(name, names_));
      for (size_t earlier = 0; earlier < indices.size(); ++earlier)
        if (indices[earlier] == found->second)
          r_.fail(ROMFACE_ERROR_DUPLICATE_NAME, item,
                  "marker " + in_quotes(name) + " is listed twice (also " +
                      index_path(path, earlier) + ")");
      indices.push_back(found->second);
    }
    return indices;
  }

  // Reference positions: `list` (count entries of [x,y,z]) or, when absent, the markers' rests.
  std::vector<double> reference(const Json* list, const std::string& path,
                                const std::vector<uint32_t>& markers, const char* markers_key,
                                const ParsedProfile& p) {
    std::vector<double> points(markers.size() * 3);
    if (!list) {
      for (size_t k = 0; k < markers.size(); ++k)
        for (size_t a = 0; a < 3; ++a) points[3 * k + a] = double(p.markers[markers[k]].rest[a]);
      return points;
    }
    r_.array(*list, path);
    if (list->size() != markers.size())
      r_.fail(ROMFACE_ERROR_INVALID_VALUE, path,
              "has " + std::to_string(list->size()) + " positions but " + markers_key + " has " +
                  std::to_string(markers.size()) + " markers");
    for (size_t k = 0; k < markers.size(); ++k)
      r_.vec3((*list)[k], index_path(path, k), &points[3 * k]);
    return points;
  }

  void parse_stabilisation(const Json& s, ParsedProfile& p) {
    const std::string path = "stabilisation";
    r_.object(s, path);
    r_.check_keys(s, path, {"markers", "reference"});
    p.stable_markers = marker_list(r_.required(s, path, "markers"), path + ".markers", 3, true);
    p.stable_reference = reference(Reader::optional(s, "reference"), path + ".reference",
                                   p.stable_markers, "stabilisation.markers", p);
    if (!spans_a_plane(p.stable_reference))
      r_.fail(ROMFACE_ERROR_DEGENERATE, path + ".reference",
              "the stable markers' reference positions are collinear (or coincide): no rigid fit "
              "of the head is possible");
  }

  void parse_hierarchy(const Json& h, ParsedProfile& p) {
    const std::string path = "hierarchy";
    r_.object(h, path);
    r_.check_keys(h, path, {"method", "jaw_markers", "jaw_reference", "children", "child_weights"});
    const size_t method =
        r_.choice(r_.required(h, path, "method"), path + ".method", "method", {"rigid", "thesis"});
    p.hierarchy_method = method == 0 ? HIERARCHY_RIGID : HIERARCHY_THESIS;
    p.jaw_markers =
        marker_list(r_.required(h, path, "jaw_markers"), path + ".jaw_markers", 3, true);
    p.jaw_reference = reference(Reader::optional(h, "jaw_reference"), path + ".jaw_reference",
                                p.jaw_markers, "hierarchy.jaw_markers", p);
    const std::string children_path = path + ".children";
    p.child_markers = marker_list(r_.required(h, path, "children"), children_path, 1);
    for (size_t c = 0; c < p.child_markers.size(); ++c)
      for (size_t j = 0; j < p.jaw_markers.size(); ++j)
        if (p.child_markers[c] == p.jaw_markers[j])
          r_.fail(ROMFACE_ERROR_INVALID_VALUE, index_path(children_path, c),
                  "marker " + in_quotes(p.markers[p.child_markers[c]].name) + " is a jaw marker (" +
                      index_path(path + ".jaw_markers", j) + ") and cannot also ride on the jaw");

    const std::string weights_path = path + ".child_weights";
    const Json* weights = Reader::optional(h, "child_weights");
    if (p.hierarchy_method == HIERARCHY_RIGID) {
      if (weights)
        r_.fail(ROMFACE_ERROR_INVALID_VALUE, weights_path,
                "child_weights are only used by the \"thesis\" method (method is \"rigid\")");
      if (!spans_a_plane(p.jaw_reference))
        r_.fail(ROMFACE_ERROR_DEGENERATE, path + ".jaw_reference",
                "the jaw markers' reference positions are collinear (or coincide): no rigid fit "
                "of the jaw is possible");
      // The rigid method moves children with the whole jaw transform.
      p.child_weights.assign(p.child_markers.size(), 1.0f);
      return;
    }
    // The thesis method turns the children back about the hinge through the jaw ends by the
    // chin's angle about it: that needs distinct jaw ends and a chin off their line.
    const double* chin = &p.jaw_reference[0];
    const double* hinge_a = &p.jaw_reference[3];
    const double* hinge_b = &p.jaw_reference[6];
    const double hinge_length = distance(hinge_a, hinge_b);
    const double chin_distance =
        hinge_length > 0.0 ? distance_to_line(chin, hinge_a, hinge_b) : 0.0;
    if (!(hinge_length > 0.0) || !(chin_distance > 1e-9 * hinge_length))
      r_.fail(ROMFACE_ERROR_DEGENERATE, path + ".jaw_reference",
              "the jaw ends coincide or the chin lies on the hinge axis through them: the "
              "\"thesis\" method cannot measure the jaw's turn (use \"rigid\")");
    if (weights) {
      r_.array(*weights, weights_path);
      if (weights->size() != p.child_markers.size())
        r_.fail(ROMFACE_ERROR_INVALID_VALUE, weights_path,
                "has " + std::to_string(weights->size()) + " weights but hierarchy.children has " +
                    std::to_string(p.child_markers.size()) + " markers");
      for (size_t c = 0; c < weights->size(); ++c) {
        const std::string item = index_path(weights_path, c);
        const float w = r_.number_float((*weights)[c], item);
        if (w < 0.0f || w > 1.0f)
          r_.fail(ROMFACE_ERROR_INVALID_VALUE, item,
                  "weight " + number_text(w) + " of marker " +
                      in_quotes(p.markers[p.child_markers[c]].name) + " is outside [0, 1]");
        p.child_weights.push_back(w);
      }
      return;
    }
    // Default: every child rides the jaw fully (the turn itself moves a child near the hinge
    // less than the chin; the thesis' distance ratio stood in for that).
    p.child_weights.assign(p.child_markers.size(), 1.0f);
  }

  const Reader& r_;
  std::unordered_map<std::string, uint32_t> index_;  // name -> index in the parsed markers
  std::vector<size_t> entry_;  // parsed marker -> index in the file's "markers" (checking: a
                               // refused marker leaves a gap)
  std::vector<std::string> names_;
  std::unordered_set<std::string> refused_;  // (checking) names of refused markers
};

template <typename T>
T* place(char* base, size_t offset, size_t count) {
  return count == 0 ? nullptr : reinterpret_cast<T*>(base + offset);
}

template <typename T>
const T* place_copy(char* base, size_t offset, const std::vector<T>& values) {
  T* out = place<T>(base, offset, values.size());
  if (out) std::copy(values.begin(), values.end(), out);
  return out;
}

romface_result pack(const ParsedProfile& p, const std::string& source,
                    const romface_load_desc* desc, romface_profile** out, romface_error* error) {
  Layout layout;
  const size_t at_profile = layout.add<romface_profile>(1);
  const size_t at_markers = layout.add<ProfileMarker>(p.markers.size());
  const size_t at_stable = layout.add<uint32_t>(p.stable_markers.size());
  const size_t at_stable_ref = layout.add<double>(p.stable_reference.size());
  const size_t at_jaw = layout.add<uint32_t>(p.jaw_markers.size());
  const size_t at_jaw_ref = layout.add<double>(p.jaw_reference.size());
  const size_t at_children = layout.add<uint32_t>(p.child_markers.size());
  const size_t at_weights = layout.add<float>(p.child_weights.size());
  const size_t at_source = layout.add<char>(source.size() + 1);
  size_t name_bytes = 0;
  for (const ParsedMarker& m : p.markers) name_bytes += m.name.size() + 1;
  const size_t at_names = layout.add<char>(name_bytes);

  const Allocator allocator = resolve_allocator(desc ? &desc->allocator : nullptr);
  char* base = static_cast<char*>(allocator.alloc(layout.size(), 16));
  if (!base)
    return fail(error, ROMFACE_ERROR_OUT_OF_MEMORY, source, "", 0, 0,
                "could not allocate %zu bytes for the profile", layout.size());
  std::memset(base, 0, layout.size());

  romface_profile* profile = new (base + at_profile) romface_profile{};
  profile->allocator = allocator;
  profile->memory_size = layout.size();
  profile->source_name = copy_string(base + at_source, source);
  std::memcpy(profile->units, p.units.c_str(), p.units.size() + 1);
  profile->metres_per_unit = metres_per_unit(p.units.c_str());
  profile->rate_hz = p.rate_hz;

  profile->marker_count = static_cast<uint32_t>(p.markers.size());
  profile->markers = place<ProfileMarker>(base, at_markers, p.markers.size());
  char* names = base + at_names;
  for (size_t i = 0; i < p.markers.size(); ++i) {
    const ParsedMarker& m = p.markers[i];
    ProfileMarker& dst = profile->markers[i];
    dst.name = copy_string(names, m.name);
    names += m.name.size() + 1;
    std::copy(m.rest, m.rest + 3, dst.rest);
    std::copy(m.min, m.min + 3, dst.min);
    std::copy(m.max, m.max + 3, dst.max);
  }
  profile->stable_count = static_cast<uint32_t>(p.stable_markers.size());
  profile->stable_markers = place_copy(base, at_stable, p.stable_markers);
  profile->stable_reference = place_copy(base, at_stable_ref, p.stable_reference);
  profile->hierarchy_method = p.hierarchy_method;
  profile->jaw_count = static_cast<uint32_t>(p.jaw_markers.size());
  profile->jaw_markers = place_copy(base, at_jaw, p.jaw_markers);
  profile->jaw_reference = place_copy(base, at_jaw_ref, p.jaw_reference);
  profile->child_count = static_cast<uint32_t>(p.child_markers.size());
  profile->child_markers = place_copy(base, at_children, p.child_markers);
  profile->child_weights = place_copy(base, at_weights, p.child_weights);

  *out = profile;
  succeed(error);
  return ROMFACE_OK;
}

romface_result load(const char* data, size_t size, const std::string& source,
                    const romface_load_desc* desc, romface_profile** out, romface_error* error) {
  const Reporter reporter = Reporter::stop_at_first(error, source);
  const Reader reader(reporter);
  const Json doc = reader.parse(data, size);
  ProfileParser parser(reader);
  const ParsedProfile parsed = parser.parse(doc);
  return pack(parsed, source, desc, out, error);
}

// The loader's walk, every problem.
romface_result check(const char* data, size_t size, const std::string& source,
                     romface_problem_fn fn, void* user) {
  const Reporter reporter = Reporter::collect(fn, user, source);
  return reporter.check([&] {
    const Reader reader(reporter);
    reporter.element([&] {
      const Json doc = reader.parse(data, size);
      ProfileParser parser(reader);
      parser.parse(doc);
    });
  });
}

}  // namespace
}  // namespace romface

using namespace romface;

extern "C" romface_result romface_profile_load_file(const char* path, const romface_load_desc* desc,
                                                    romface_profile** out_profile,
                                                    romface_error* error) {
  if (out_profile) *out_profile = nullptr;
  if (!path || !out_profile)
    return fail_quietly(error, ROMFACE_ERROR_INVALID_ARGUMENT, "romface_profile_load_file",
                        !path ? "path is NULL" : "out_profile is NULL");
  return guarded(error, path, [&] {
    std::string text, why;
    if (!read_file(path, text, why))
      return fail(error, ROMFACE_ERROR_IO, path, "", 0, 0, "cannot read the profile: %s",
                  why.c_str());
    return load(text.data(), text.size(), path, desc, out_profile, error);
  });
}

extern "C" romface_result romface_profile_load_memory(const void* json, size_t size,
                                                      const romface_load_desc* desc,
                                                      romface_profile** out_profile,
                                                      romface_error* error) {
  if (out_profile) *out_profile = nullptr;
  if (!json || !out_profile)
    return fail_quietly(error, ROMFACE_ERROR_INVALID_ARGUMENT, "romface_profile_load_memory",
                        !json ? "json is NULL" : "out_profile is NULL");
  const char* source = desc && desc->source_name ? desc->source_name : "<memory>";
  return guarded(error, source, [&] {
    return load(static_cast<const char*>(json), size, source, desc, out_profile, error);
  });
}

extern "C" romface_result romface_profile_check_memory(const void* json, size_t size,
                                                       const romface_check_desc* desc,
                                                       romface_problem_fn fn, void* user) {
  if (!json) return ROMFACE_ERROR_INVALID_ARGUMENT;
  const char* source = desc && desc->source_name ? desc->source_name : "<memory>";
  return guarded(nullptr, source,
                 [&] { return check(static_cast<const char*>(json), size, source, fn, user); });
}

extern "C" void romface_profile_destroy(romface_profile* profile) {
  if (!profile) return;
  const Allocator allocator = profile->allocator;
  allocator.free(profile);
}

extern "C" size_t romface_profile_marker_count(const romface_profile* profile) {
  return profile ? profile->marker_count : 0;
}

extern "C" const char* romface_profile_marker_name(const romface_profile* profile, size_t index) {
  if (!profile || index >= profile->marker_count) return nullptr;
  return profile->markers[index].name;
}

extern "C" int32_t romface_profile_marker_index(const romface_profile* profile, const char* name) {
  if (!profile || !name) return -1;
  for (uint32_t i = 0; i < profile->marker_count; ++i)
    if (std::strcmp(profile->markers[i].name, name) == 0) return static_cast<int32_t>(i);
  return -1;
}

extern "C" romface_result romface_profile_marker_range(const romface_profile* profile, size_t index,
                                                       float out_rest[3], float out_min[3],
                                                       float out_max[3]) {
  if (!profile || index >= profile->marker_count) return ROMFACE_ERROR_INVALID_ARGUMENT;
  const ProfileMarker& m = profile->markers[index];
  if (out_rest) std::copy(m.rest, m.rest + 3, out_rest);
  if (out_min) std::copy(m.min, m.min + 3, out_min);
  if (out_max) std::copy(m.max, m.max + 3, out_max);
  return ROMFACE_OK;
}

extern "C" const char* romface_profile_units(const romface_profile* profile) {
  return profile ? profile->units : nullptr;
}

extern "C" double romface_profile_metres_per_unit(const romface_profile* profile) {
  return profile ? profile->metres_per_unit : 0.0;
}

extern "C" double romface_profile_rate_hz(const romface_profile* profile) {
  return profile ? profile->rate_hz : 0.0;
}

extern "C" size_t romface_profile_stable_marker_count(const romface_profile* profile) {
  return profile ? profile->stable_count : 0;
}
