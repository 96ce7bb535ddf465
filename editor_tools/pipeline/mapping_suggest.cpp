#include "mapping_suggest.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <limits>
#include <set>
#include <utility>

#include <glm/gtc/quaternion.hpp>

#include "errors.h"
#include "json_input.h"
#include "local_transform.h"
#include "skin_fit.h"

namespace romface::pipeline {
namespace {

namespace gltf = romface_gltf;

// A bone name's words, lower case, trailing digits dropped: "neck01" -> {"neck"},
// "eye.L" -> {"eye", "l"}, "DEF-jaw" -> {"def", "jaw"}.
std::vector<std::string> name_tokens(const std::string& name) {
  std::vector<std::string> tokens;
  std::string token;
  const auto flush = [&] {
    while (!token.empty() && std::isdigit(static_cast<unsigned char>(token.back())))
      token.pop_back();
    if (!token.empty()) tokens.push_back(token);
    token.clear();
  };
  for (char c : name) {
    if (std::isalnum(static_cast<unsigned char>(c)))
      token.push_back(static_cast<char>(std::tolower(static_cast<unsigned char>(c))));
    else flush();
  }
  flush();
  return tokens;
}

bool has_token(const std::string& name, std::initializer_list<const char*> words) {
  for (const std::string& token : name_tokens(name))
    for (const char* word : words)
      if (token == word) return true;
  return false;
}

bool is_jaw(const std::string& name) { return has_token(name, {"jaw", "mandible"}); }

bool not_face_skin(const std::string& name) {
  return has_token(name, {"root", "spine", "neck", "head", "eye", "tongue", "teeth", "tooth"});
}

// A signed axis name ("x", "-z", "+y") as (source axis, sign).
std::pair<int, double> signed_axis(const std::string& name) {
  std::string axis = name;
  double sign = 1.0;
  if (!axis.empty() && (axis[0] == '-' || axis[0] == '+')) {
    sign = axis[0] == '-' ? -1.0 : 1.0;
    axis.erase(0, 1);
  }
  if (axis == "x") return {0, sign};
  if (axis == "y") return {1, sign};
  if (axis == "z") return {2, sign};
  throw UsageError{"--axes: \"" + name + "\" is not a signed axis name (x, -y, +z, ...)"};
}

struct Axes {
  int source[3];
  double sign[3];
  glm::dvec3 apply(const float* v) const {
    return {sign[0] * double(v[source[0]]), sign[1] * double(v[source[1]]),
            sign[2] * double(v[source[2]])};
  }
  // The model-axis range [lo, hi] of an offset range [min, max] per capture axis.
  void range(const double* min, const double* max, glm::dvec3& lo, glm::dvec3& hi) const {
    for (int j = 0; j < 3; ++j) {
      const double a = sign[j] * min[source[j]], b = sign[j] * max[source[j]];
      lo[j] = std::min(a, b);
      hi[j] = std::max(a, b);
    }
  }
};

std::array<std::string, 3> axis_names(const Axes& axes) {
  std::array<std::string, 3> names;
  for (size_t j = 0; j < 3; ++j)
    names[j] = std::string(axes.sign[j] < 0.0 ? "-" : "") + char('x' + axes.source[j]);
  return names;
}

// The signed permutation nearest `rotation` (entries taken largest first, one per row and
// column), joined to `axes` so that the new axes give what the rotation did: false when it is not
// a proper one (a mirror), which a rotation near it never gives.
bool turn_axes(const glm::dmat3& rotation, Axes& axes) {
  int column_of_row[3] = {-1, -1, -1};
  bool column_used[3] = {false, false, false};
  for (int taken = 0; taken < 3; ++taken) {
    double best = -1.0;
    int best_row = 0, best_column = 0;
    for (int row = 0; row < 3; ++row)
      for (int column = 0; column < 3; ++column)
        if (column_of_row[row] < 0 && !column_used[column] &&
            std::abs(rotation[column][row]) > best) {
          best = std::abs(rotation[column][row]);
          best_row = row;
          best_column = column;
        }
    column_of_row[best_row] = best_column;
    column_used[best_column] = true;
  }
  glm::dmat3 p(0.0);
  for (int row = 0; row < 3; ++row)
    p[column_of_row[row]][row] = rotation[column_of_row[row]][row] < 0.0 ? -1.0 : 1.0;
  if (glm::determinant(p) < 0.0) return false;
  Axes turned{};
  for (int row = 0; row < 3; ++row) {
    const int k = column_of_row[row];
    turned.source[row] = axes.source[k];
    turned.sign[row] = p[k][row] * axes.sign[k];
  }
  axes = turned;
  return true;
}

// True when the points span more than a line: some point lies off the line through the two
// farthest apart by more than 1/1000 of their distance.
bool spans_a_plane(const std::vector<glm::dvec3>& points) {
  size_t a = 0, b = 0;
  double widest = 0.0;
  for (size_t i = 0; i < points.size(); ++i)
    for (size_t k = i + 1; k < points.size(); ++k)
      if (glm::length(points[k] - points[i]) > widest) {
        widest = glm::length(points[k] - points[i]);
        a = i;
        b = k;
      }
  if (!(widest > 0.0)) return false;
  const glm::dvec3 along = (points[b] - points[a]) / widest;
  for (const glm::dvec3& q : points) {
    const glm::dvec3 d = q - points[a];
    if (glm::length(d - glm::dot(d, along) * along) > 1e-3 * widest) return true;
  }
  return false;
}

std::string lower(std::string text) {
  for (char& c : text) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return text;
}

Axes parse_axes(const std::array<std::string, 3>& names) {
  Axes axes{};
  bool used[3] = {false, false, false};
  for (int j = 0; j < 3; ++j) {
    const auto [source, sign] = signed_axis(names[size_t(j)]);
    if (used[source])
      throw UsageError{"--axes: capture axis " + std::string(1, char('x' + source)) +
                       " is named twice (a signed permutation names each axis once)"};
    used[source] = true;
    axes.source[j] = source;
    axes.sign[j] = sign;
  }
  return axes;
}

glm::dmat4 world_matrix(const gltf::GltfModel& model, int node) {
  glm::dmat4 world(1.0);
  for (int n = node; n >= 0; n = model.nodes[size_t(n)].parent)
    world = glm::dmat4(gltf::to_matrix(model.nodes[size_t(n)].rest_local)) * world;
  return world;
}

glm::dmat3 rotation_of(const glm::dmat4& m) {
  glm::dmat3 r(m);
  for (int c = 0; c < 3; ++c) {
    const double length = glm::length(r[c]);
    if (length > 0.0) r[c] /= length;
  }
  return r;
}

struct Candidate {
  size_t joint;
  glm::dvec3 skin_centre;  // weighted centre of the vertices the bone moves, model space
};

// The stable and jaw marker names of the profile JSON (validated by the runtime already).
struct ProfileRoles {
  std::set<std::string> stable;
  std::vector<std::string> jaw;  // chin first
};

ProfileRoles profile_roles(const std::string& text, const std::string& path) {
  ProfileRoles roles;
  const nlohmann::ordered_json json = parse_ordered_json_text(text, path);
  const auto names = [](const nlohmann::ordered_json& list, auto&& add) {
    if (!list.is_array()) return;
    for (const auto& name : list)
      if (name.is_string()) add(name.get<std::string>());
  };
  if (json.contains("stabilisation") && json["stabilisation"].is_object() &&
      json["stabilisation"].contains("markers"))
    names(json["stabilisation"]["markers"], [&](std::string n) { roles.stable.insert(n); });
  if (json.contains("hierarchy") && json["hierarchy"].is_object() &&
      json["hierarchy"].contains("jaw_markers"))
    names(json["hierarchy"]["jaw_markers"], [&](std::string n) { roles.jaw.push_back(n); });
  return roles;
}

// `value` rounded up or down to a multiple of 1 / per_unit (10: tenths), as the nearest double
// of a short decimal (15.6, not 15.600000000000001).
double round_to(double value, double per_unit, bool up) {
  const double scaled = value * per_unit;
  return (up ? std::ceil(scaled - 1e-6) : std::floor(scaled + 1e-6)) / per_unit;
}

std::string mm(double metres) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f mm", metres * 1000.0);
  return text;
}

std::string fixed(double value, int decimals) {
  char text[32];
  std::snprintf(text, sizeof text, "%.*f", decimals, value);
  return text;
}

// Per skin joint, the skin it moves (gltf::joint_skin: weight, weighted centre, radius).
using SkinWeights = std::vector<gltf::JointSkin>;

std::set<std::string> excluded_bones(const gltf::GltfModel& model,
                                     const std::vector<std::string>& exclude) {
  const std::set<std::string> excluded(exclude.begin(), exclude.end());
  for (const std::string& name : excluded)
    if (model.find_joint(name) < 0)
      throw UsageError{"--exclude: the model has no bone \"" + name + "\""};
  return excluded;
}

// Step 2 of the header: the joints that move some skin, less those that are not the face's.
std::vector<Candidate> candidate_bones(const gltf::GltfModel& model, const SkinWeights& skin,
                                       const std::set<std::string>& excluded) {
  std::vector<Candidate> candidates;
  for (size_t j = 0; j < model.joints.size(); ++j) {
    const std::string& name = model.joints[j].name;
    const bool face = !excluded.count(name) && (is_jaw(name) || !not_face_skin(name));
    if (face && skin[j].weight > 0.0) candidates.push_back({j, skin[j].centre});
  }
  if (candidates.empty())
    throw DataError{model.source_path +
                    ": no facial bone moves the skin (bones named root, "
                    "spine, neck, head, eye, tongue or teeth are not proposed)"};
  return candidates;
}

// The profile's markers: their rest positions in model axes (profile units) and their ranges as
// offsets from rest, in model axes.
struct ProfileMarkers {
  std::vector<std::string> names;
  std::vector<glm::dvec3> rest, low, high;
  size_t size() const { return names.size(); }
  int index(const std::string& name) const {
    for (size_t m = 0; m < names.size(); ++m)
      if (names[m] == name) return int(m);
    return -1;
  }
};

ProfileMarkers place_markers(const romface_profile* profile, const Axes& axes) {
  const size_t count = romface_profile_marker_count(profile);
  ProfileMarkers markers{std::vector<std::string>(count), std::vector<glm::dvec3>(count),
                         std::vector<glm::dvec3>(count), std::vector<glm::dvec3>(count)};
  for (size_t m = 0; m < count; ++m) {
    markers.names[m] = romface_profile_marker_name(profile, m);
    float r[3], lo[3], hi[3];
    romface_profile_marker_range(profile, m, r, lo, hi);
    markers.rest[m] = axes.apply(r);
    const double lo_offset[3] = {double(lo[0]) - double(r[0]), double(lo[1]) - double(r[1]),
                                 double(lo[2]) - double(r[2])};
    const double hi_offset[3] = {double(hi[0]) - double(r[0]), double(hi[1]) - double(r[1]),
                                 double(hi[2]) - double(r[2])};
    axes.range(lo_offset, hi_offset, markers.low[m], markers.high[m]);
  }
  return markers;
}

// Landmarks: markers and where each goes on the model.
struct Landmarks {
  std::vector<size_t> markers;
  std::vector<glm::dvec3> targets;
  std::string list;      // "Mouth_Up on oris05, ..."
  bool by_name = false;  // the marker names that are bone names
  void add(size_t marker, const glm::dvec3& at, const std::string& marker_name,
           const std::string& target) {
    markers.push_back(marker);
    targets.push_back(at);
    list += (list.empty() ? "" : ", ") + marker_name + " on " + target;
  }
  std::vector<glm::dvec3> rest(const ProfileMarkers& profile) const {
    std::vector<glm::dvec3> points;
    for (size_t m : markers) points.push_back(profile.rest[m]);
    return points;
  }
};

// Where a landmark named `name` goes: the centre of the skin its bone moves, else its node's rest
// position; false when the model has neither.
bool landmark_target(const gltf::GltfModel& model, const SkinWeights& skin, const std::string& name,
                     glm::dvec3& at) {
  const int j = model.find_joint(name);
  if (j >= 0 && skin[size_t(j)].weight > 0.0) {
    at = skin[size_t(j)].centre;
    return true;
  }
  for (size_t n = 0; n < model.nodes.size(); ++n)
    if (model.nodes[n].name == name) {
      at = glm::dvec3(world_matrix(model, int(n))[3]);
      return true;
    }
  return false;
}

// The --landmark pairs, each checked: a marker of the profile once, a bone or node of the model.
Landmarks given_landmarks(const gltf::GltfModel& model, const SkinWeights& skin,
                          const ProfileMarkers& markers,
                          const std::vector<std::pair<std::string, std::string>>& pairs) {
  std::vector<std::string> target_names;
  for (const gltf::Node& node : model.nodes) target_names.push_back(node.name);
  Landmarks landmarks;
  for (const auto& [marker, target] : pairs) {
    const std::string pair = "--landmark " + marker + "=" + target;
    const int m = markers.index(marker);
    if (m < 0)
      throw UsageError{pair + ": the profile has no marker \"" + marker + "\"" +
                       did_you_mean(marker, markers.names)};
    if (std::find(landmarks.markers.begin(), landmarks.markers.end(), size_t(m)) !=
        landmarks.markers.end())
      throw UsageError{pair + ": marker \"" + marker + "\" is a landmark twice"};
    glm::dvec3 at(0.0);
    if (!landmark_target(model, skin, target, at))
      throw UsageError{pair + ": the model has no bone or node \"" + target + "\"" +
                       did_you_mean(target, target_names)};
    landmarks.add(size_t(m), at, marker, target);
  }
  if (landmarks.markers.size() < 3)
    throw UsageError{"--landmark: " + std::to_string(landmarks.markers.size()) +
                     " given; registering by landmarks takes 3 or more (or none: the skin fit)"};
  return landmarks;
}

// Every marker whose name is a bone's or node's name (case folded), onto it.
Landmarks landmarks_by_name(const gltf::GltfModel& model, const SkinWeights& skin,
                            const ProfileMarkers& markers) {
  Landmarks landmarks;
  for (size_t m = 0; m < markers.size(); ++m) {
    const std::string name = lower(markers.names[m]);
    std::string target;
    for (const gltf::Node& node : model.nodes)
      if (lower(node.name) == name) target = node.name;
    glm::dvec3 at(0.0);
    if (target.empty() || !landmark_target(model, skin, target, at)) continue;
    landmarks.add(m, at, markers.names[m], target);
  }
  landmarks.by_name = true;
  return landmarks;
}

Landmarks find_landmarks(const gltf::GltfModel& model, const SkinWeights& skin,
                         const ProfileMarkers& markers, const SuggestOptions& options) {
  if (!options.landmarks.empty()) return given_landmarks(model, skin, markers, options.landmarks);
  if (options.name_landmarks && options.fit) return landmarks_by_name(model, skin, markers);
  return {};
}

// Step 1 of the header: the rest markers onto the model, by the landmarks when they span a plane
// on both, else onto the skin. A landmark fit that turns past 45 degrees says the axes were wrong:
// `axes` takes the turn, and the markers are placed and fitted again. Fills in the result's
// registration (fit, axes, registered markers); returns the fit.
gltf::SkinFit register_markers(const gltf::SkinnedMesh& mesh, const romface_profile* profile,
                               const Landmarks& landmarks, const SuggestOptions& options,
                               Axes& axes, ProfileMarkers& markers, SuggestResult& result) {
  const double unit_scale =
      options.scale > 0.0 ? options.scale : romface_profile_metres_per_unit(profile);
  const bool by_landmarks = landmarks.markers.size() >= 3 &&
                            spans_a_plane(landmarks.rest(markers)) &&
                            spans_a_plane(landmarks.targets);
  if (!by_landmarks && !options.landmarks.empty())
    throw UsageError{"--landmark: the landmarks (" + landmarks.list +
                     ") lie on one line, on the profile or on the model; give one off it"};
  gltf::SkinFit fit;
  if (by_landmarks) {
    fit = gltf::fit_markers_to_points(landmarks.rest(markers), landmarks.targets, unit_scale);
    // A turn past 45 degrees is the capture's axes, not the actor's pose: into the axes with it.
    if (fit.rotation_degrees() > 45.0 && turn_axes(fit.rotation, axes)) {
      markers = place_markers(profile, axes);
      fit = gltf::fit_markers_to_points(landmarks.rest(markers), landmarks.targets, unit_scale);
    }
    result.landmark_count = landmarks.markers.size();
    result.landmark_rms = fit.rms;
    fit.rms = gltf::skin_rms(mesh, markers.rest, fit);  // as the skin fit reports it
  } else {
    fit = gltf::fit_markers_to_skin(mesh, markers.rest, unit_scale, options.fit,
                                    !(options.scale > 0.0));
  }
  result.landmarks_by_name = by_landmarks && landmarks.by_name;
  // The axes as given when the fit kept them (their spelling too), else as it turned them.
  result.axes =
      axis_names(axes) == axis_names(parse_axes(options.axes)) ? options.axes : axis_names(axes);
  result.scale = fit.scale;
  result.fit_rms = fit.rms;
  result.fit_iterations = fit.iterations;
  result.fit_rotation_deg = fit.rotation_degrees();
  result.registered.resize(markers.size());
  for (size_t m = 0; m < markers.size(); ++m)
    result.registered[m] = fit.apply(markers.rest[m]) + options.nudge;
  return fit;
}

// The markers free to drive a bone: all but the stable ones and the jaw markers after the chin
// (they move with the head or the jaw); those are listed in `undriven`, with why.
std::vector<bool> free_markers(const ProfileRoles& roles, const ProfileMarkers& markers,
                               std::vector<std::string>& undriven) {
  std::vector<bool> marker_free(markers.size(), true);
  for (size_t m = 0; m < markers.size(); ++m)
    if (roles.stable.count(markers.names[m])) {
      marker_free[m] = false;
      undriven.push_back(markers.names[m] + ": a stable marker (moves with the head)");
    }
  for (size_t k = 1; k < roles.jaw.size(); ++k) {
    const int m = markers.index(roles.jaw[k]);
    if (m >= 0 && marker_free[size_t(m)]) {
      marker_free[size_t(m)] = false;
      undriven.push_back(markers.names[size_t(m)] +
                         ": a jaw marker (moves with the jaw the chin drives)");
    }
  }
  return marker_free;
}

struct Proposal {
  size_t candidate;
  size_t marker;
  double distance;
  bool rotation;
  std::string why;
};

// Steps 3 and 4 of the header: free markers paired with free candidate bones.
class Pairing {
 public:
  Pairing(const gltf::GltfModel& model, const std::vector<Candidate>& candidates,
          const std::vector<glm::dvec3>& registered, std::vector<bool> marker_free)
      : model_(model),
        candidates_(candidates),
        registered_(registered),
        marker_free_(std::move(marker_free)),
        bone_free_(candidates.size(), true) {}

  // The first jaw bone, onto the profile's chin when free, else the free marker nearest its skin.
  void propose_jaw(const ProfileRoles& roles, const ProfileMarkers& markers) {
    for (size_t c = 0; c < candidates_.size(); ++c) {
      if (!is_jaw(model_.joints[candidates_[c].joint].name)) continue;
      int chin = roles.jaw.empty() ? -1 : markers.index(roles.jaw[0]);
      std::string why = "the profile's chin, its first jaw marker";
      if (chin < 0 || !marker_free_[size_t(chin)]) {
        chin = nearest_free_marker(c);
        why = "the marker nearest the skin the jaw moves";
      }
      if (chin < 0) return;
      take(c, size_t(chin), true, why);
      return;  // one jaw
    }
  }

  // The nearest free (bone, marker) pairs first, none farther than `max_distance`.
  void propose_nearest(double max_distance) {
    std::vector<std::pair<double, std::pair<size_t, size_t>>> pairs;
    for (size_t c = 0; c < candidates_.size(); ++c)
      for (size_t m = 0; m < registered_.size(); ++m)
        if (bone_free_[c] && marker_free_[m]) pairs.push_back({distance(c, m), {c, m}});
    std::sort(pairs.begin(), pairs.end());
    for (const auto& [d, cm] : pairs) {
      const auto [c, m] = cm;
      if (d > max_distance) break;
      if (!bone_free_[c] || !marker_free_[m]) continue;
      take(c, m, false, "the nearest free marker");
    }
  }

  // Each marker left free, with its nearest bone and whether another marker drives it.
  void report_free_markers(const ProfileMarkers& markers, double max_distance,
                           std::vector<std::string>& undriven) const {
    for (size_t m = 0; m < markers.size(); ++m) {
      if (!marker_free_[m]) continue;
      double best = std::numeric_limits<double>::infinity();
      size_t best_c = 0;
      for (size_t c = 0; c < candidates_.size(); ++c)
        if (distance(c, m) < best) {
          best = distance(c, m);
          best_c = c;
        }
      undriven.push_back(markers.names[m] + ": no free bone within " + mm(max_distance) +
                         " (nearest " + model_.joints[candidates_[best_c].joint].name + ", " +
                         mm(best) + (bone_free_[best_c] ? ")" : ", driven by another marker)"));
    }
  }

  // In the model's joint order, the jaw first.
  std::vector<Proposal> proposals() const {
    std::vector<Proposal> sorted = proposals_;
    std::sort(sorted.begin(), sorted.end(), [&](const Proposal& a, const Proposal& b) {
      if (a.rotation != b.rotation) return a.rotation;
      return candidates_[a.candidate].joint < candidates_[b.candidate].joint;
    });
    return sorted;
  }

 private:
  double distance(size_t c, size_t m) const {
    return glm::length(registered_[m] - candidates_[c].skin_centre);
  }
  int nearest_free_marker(size_t c) const {
    double best = std::numeric_limits<double>::infinity();
    int nearest = -1;
    for (size_t m = 0; m < registered_.size(); ++m)
      if (marker_free_[m] && distance(c, m) < best) {
        best = distance(c, m);
        nearest = int(m);
      }
    return nearest;
  }
  void take(size_t c, size_t m, bool rotation, const std::string& why) {
    proposals_.push_back({c, m, distance(c, m), rotation, why});
    bone_free_[c] = false;
    marker_free_[m] = false;
  }

  const gltf::GltfModel& model_;
  const std::vector<Candidate>& candidates_;
  const std::vector<glm::dvec3>& registered_;
  std::vector<bool> marker_free_;
  std::vector<bool> bone_free_;
  std::vector<Proposal> proposals_;
};

// What the mapping's bones are written from: the model, the markers as registered, the fit.
struct BoneSource {
  const gltf::GltfModel& model;
  const std::vector<Candidate>& candidates;
  const ProfileMarkers& markers;
  const std::vector<glm::dvec3>& registered;
  double scale;       // model units per profile unit
  double unit_scale;  // the profile's metres per unit
};

// The jaw's rotation channel: about the model's x axis (in the parent's axes) as the marker moves
// down, its limits the marker's range in y over its lever from the jaw's pivot.
void add_jaw_rotation(OrderedJson& bone, const BoneSource& source, const gltf::Joint& joint,
                      const glm::dmat3& to_local, const Proposal& p) {
  const std::string& marker = source.markers.names[p.marker];
  const glm::dvec3 pivot(world_matrix(source.model, joint.node)[3]);
  const glm::dvec3 chin = source.registered[p.marker];
  const double lever = std::hypot(chin.y - pivot.y, chin.z - pivot.z);
  const double drop = std::max(0.0, -source.markers.low[p.marker].y * source.scale);
  const double rise = std::max(0.0, source.markers.high[p.marker].y * source.scale);
  const double max_deg =
      lever > 0.0 ? round_to(glm::degrees(std::atan2(drop, lever)), 10.0, true) : 0.0;
  const double min_deg =
      lever > 0.0 ? round_to(-glm::degrees(std::atan2(rise, lever)), 10.0, false) : 0.0;
  const glm::dvec3 axis = to_local * glm::dvec3(1.0, 0.0, 0.0);
  bone["drive"] = "rotation";
  bone["marker"] = marker;
  OrderedJson channel;
  if (glm::length(axis - glm::dvec3(1.0, 0.0, 0.0)) < 1e-6) channel["axis"] = "x";
  else
    channel["axis"] = {round_to(axis.x, 1e6, true), round_to(axis.y, 1e6, true),
                       round_to(axis.z, 1e6, true)};
  channel["driver"] = "-y";
  channel["min_deg"] = std::clamp(min_deg, -180.0, 0.0);
  channel["max_deg"] = std::clamp(max_deg, 0.0, 180.0);
  bone["rotation"] = OrderedJson::array({channel});
  bone["_comment"] = "Suggested: turns about the model's x axis as " + marker + " (" + p.why +
                     ") moves down; angle limits from its range in the profile (" + mm(drop) +
                     " down, " + mm(rise) + " up) over its " + mm(lever) +
                     " lever from the jaw's pivot. " + marker + " sits " + mm(p.distance) +
                     " from the skin the jaw moves.";
}

// A translating bone's limits: the marker's range in model axes and units, as a box in the
// parent's axes.
void add_translation_limits(OrderedJson& bone, const BoneSource& source, const glm::dmat3& to_local,
                            const Proposal& p) {
  const std::string& marker = source.markers.names[p.marker];
  const std::vector<glm::dvec3>&low = source.markers.low, &high = source.markers.high;
  glm::dvec3 lo(std::numeric_limits<double>::infinity()), hi(-lo);
  for (int corner = 0; corner < 8; ++corner) {
    const glm::dvec3 model_offset((corner & 1 ? high : low)[p.marker].x * source.scale,
                                  (corner & 2 ? high : low)[p.marker].y * source.scale,
                                  (corner & 4 ? high : low)[p.marker].z * source.scale);
    const glm::dvec3 local = to_local * model_offset;
    lo = glm::min(lo, local);
    hi = glm::max(hi, local);
  }
  OrderedJson min = OrderedJson::array(), max = OrderedJson::array();
  for (int a = 0; a < 3; ++a) {
    min.push_back(std::min(0.0, round_to(lo[a], 1e4, false)));
    max.push_back(std::max(0.0, round_to(hi[a], 1e4, true)));
  }
  bone["marker"] = marker;
  bone["limits"] = {{"min", min}, {"max", max}};
  bone["_comment"] = "Suggested: " + marker + " is " + p.why + ", " + mm(p.distance) +
                     " from the skin this bone moves; limits: its range in the profile, "
                     "scaled to the model (x" +
                     fixed(source.scale / source.unit_scale, 3) + ").";
}

OrderedJson bone_json(const BoneSource& source, const Proposal& p) {
  const gltf::Joint& joint = source.model.joints[source.candidates[p.candidate].joint];
  const int parent_node = source.model.nodes[size_t(joint.node)].parent;
  const glm::dmat3 parent_rotation =
      parent_node >= 0 ? rotation_of(world_matrix(source.model, parent_node)) : glm::dmat3(1.0);
  const glm::dmat3 to_local = glm::transpose(parent_rotation);
  OrderedJson bone;
  bone["bone"] = joint.name;
  if (p.rotation) add_jaw_rotation(bone, source, joint, to_local, p);
  else add_translation_limits(bone, source, to_local, p);
  return bone;
}

// The top `_comment`'s account of the registration.
std::string registration_comment(const SuggestResult& result, const SuggestOptions& options,
                                 const Landmarks& landmarks, const gltf::SkinFit& fit) {
  if (result.landmark_count == 0)
    return "registered onto the face's skin (" +
           std::string(options.fit ? std::to_string(fit.iterations) + " fit iterations), "
                                   : "the nose tip only), ");
  std::string registration =
      "registered by " + std::to_string(result.landmark_count) + " landmarks (" +
      (result.landmarks_by_name ? "marker names that are bone names: " : "") + landmarks.list +
      "; " + mm(result.landmark_rms) + " RMS at them), ";
  if (result.axes != options.axes)
    registration += "the capture's axes turned from " + options.axes[0] + "," + options.axes[1] +
                    "," + options.axes[2] + " to " + result.axes[0] + "," + result.axes[1] + "," +
                    result.axes[2] + ", ";
  return registration;
}

OrderedJson mapping_json(const SuggestResult& result, const std::string& name,
                         const std::string& registration, double unit_scale, OrderedJson bones) {
  OrderedJson mapping;
  mapping["format"] = "romface.mapping";
  mapping["version"] = 1;
  mapping["name"] = name;
  mapping["_comment"] = "Written by romface mapping suggest: the profile's rest markers " +
                        registration + "markers " + mm(result.fit_rms) +
                        " RMS from the skin, turned " + fixed(result.fit_rotation_deg, 1) +
                        " degrees, x" + fixed(result.scale / unit_scale, 3) +
                        " the capture's size, each marker paired with the nearest bone not yet "
                        "driven. Review each bone: its _comment says why.";
  mapping["method"] = "rom";
  mapping["capture_to_model"] = {{"axes", {result.axes[0], result.axes[1], result.axes[2]}},
                                 {"scale", result.scale}};
  mapping["limits_space"] = "local";
  mapping["bones"] = std::move(bones);
  return mapping;
}

}  // namespace

SuggestResult suggest_mapping(const gltf::GltfModel& model, const romface_profile* profile,
                              const std::string& profile_text, const std::string& profile_path,
                              const SuggestOptions& options) {
  // 2. Candidates (first: their errors name the model).
  const std::set<std::string> excluded = excluded_bones(model, options.exclude);
  const SkinWeights skin = gltf::joint_skin(model.mesh, model.joints.size());
  const std::vector<Candidate> candidates = candidate_bones(model, skin, excluded);

  // 1. Registration.
  SuggestResult result;
  Axes axes = parse_axes(options.axes);
  ProfileMarkers markers = place_markers(profile, axes);
  const Landmarks landmarks = find_landmarks(model, skin, markers, options);
  const gltf::SkinFit fit =
      register_markers(model.mesh, profile, landmarks, options, axes, markers, result);

  // 3 and 4. The jaw, then the nearest free pairs.
  const ProfileRoles roles = profile_roles(profile_text, profile_path);
  Pairing pairing(model, candidates, result.registered,
                  free_markers(roles, markers, result.undriven_markers));
  pairing.propose_jaw(roles, markers);
  pairing.propose_nearest(options.max_distance);
  pairing.report_free_markers(markers, options.max_distance, result.undriven_markers);

  // The mapping, a `_comment` per bone.
  const double unit_scale = romface_profile_metres_per_unit(profile);
  const BoneSource source{model, candidates, markers, result.registered, fit.scale, unit_scale};
  OrderedJson bones = OrderedJson::array();
  for (const Proposal& p : pairing.proposals()) {
    bones.push_back(bone_json(source, p));
    result.bones.push_back({model.joints[candidates[p.candidate].joint].name,
                            markers.names[p.marker], p.distance, p.rotation});
  }
  result.mapping = mapping_json(
      result, "Suggested from " + profile_path + " onto " + model.source_path,
      registration_comment(result, options, landmarks, fit), unit_scale, std::move(bones));

  // Where every marker sits on the skin, as `mapping attach` writes it.
  result.attachments = attach_registered(model, markers.names, result.registered);
  result.attachments.how = registration_text(result, options);
  std::vector<std::string> driven, stable(roles.stable.begin(), roles.stable.end());
  for (const SuggestedBone& bone : result.bones) driven.push_back(bone.bone);
  result.attachments.warnings = attach_warnings(model, result.attachments.markers, driven, stable);
  result.mapping["attachments"] = attachments_json(result.attachments);
  return result;
}

SuggestResult register_profile(const gltf::GltfModel& model, const romface_profile* profile,
                               const SuggestOptions& options) {
  const SkinWeights skin = gltf::joint_skin(model.mesh, model.joints.size());
  SuggestResult result;
  Axes axes = parse_axes(options.axes);
  ProfileMarkers markers = place_markers(profile, axes);
  const Landmarks landmarks = find_landmarks(model, skin, markers, options);
  register_markers(model.mesh, profile, landmarks, options, axes, markers, result);
  return result;
}

std::vector<glm::dvec3> register_profile_markers(const gltf::GltfModel& model,
                                                 const romface_profile* profile,
                                                 const SuggestOptions& options) {
  return register_profile(model, profile, options).registered;
}

std::string registration_text(const SuggestResult& result, const SuggestOptions& options) {
  char text[160];
  if (result.landmark_count > 0) {
    std::snprintf(text, sizeof text, "by %zu landmarks%s (%.1f mm RMS at them)",
                  result.landmark_count,
                  result.landmarks_by_name ? " (marker names that are bone names)" : "",
                  result.landmark_rms * 1000.0);
    return text;
  }
  if (!options.fit) return "by the nose tip only";
  std::snprintf(text, sizeof text, "by the skin fit (%zu iterations)", result.fit_iterations);
  return text;
}

std::vector<std::string> profile_stable_markers(const std::string& text, const std::string& path) {
  const ProfileRoles roles = profile_roles(text, path);
  return std::vector<std::string>(roles.stable.begin(), roles.stable.end());
}

}  // namespace romface::pipeline
