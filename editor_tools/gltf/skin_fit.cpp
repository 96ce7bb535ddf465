#include "skin_fit.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <glm/gtc/quaternion.hpp>

#include "romface/romface.h"

namespace romface_gltf {
namespace {

constexpr double kMinFitScale = 0.8, kMaxFitScale = 1.25;  // of the starting scale
constexpr size_t kMaxFitIterations = 60;
constexpr size_t kMaxFitPoints = 64;  // romface_rigid_fit's most

size_t nearest(const std::vector<glm::dvec3>& points, const glm::dvec3& x, double& d2) {
  size_t best = 0;
  d2 = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < points.size(); ++i) {
    const glm::dvec3 d = points[i] - x;
    const double e = glm::dot(d, d);
    if (e < d2) {
      d2 = e;
      best = i;
    }
  }
  return best;
}

double rms_to(const std::vector<glm::dvec3>& skin, const std::vector<glm::dvec3>& markers,
              const SkinFit& fit) {
  double sum = 0.0;
  for (const glm::dvec3& p : markers) {
    double d2 = 0.0;
    nearest(skin, fit.apply(p), d2);
    sum += d2;
  }
  return std::sqrt(sum / double(markers.size()));
}

// The least-squares rotation of the points `p` (capture units, times fit.scale) onto `y` (Horn's
// quaternion method, romface_rigid_fit; a uniform scale does not change it), then for that
// rotation the scale (when `fit_scale`, within [lo, hi]) and the translation. False when the
// rotation cannot be fitted (fewer than 3 points, or all on a line).
bool similarity_step(const std::vector<glm::dvec3>& p, const std::vector<glm::dvec3>& y,
                     bool fit_scale, double lo, double hi, SkinFit& fit) {
  std::vector<double> current, reference;
  for (size_t i = 0; i < p.size(); ++i) {
    const glm::dvec3 scaled = fit.scale * p[i];
    current.insert(current.end(), {scaled.x, scaled.y, scaled.z});
    reference.insert(reference.end(), {y[i].x, y[i].y, y[i].z});
  }
  romface_rigid rigid{};
  if (romface_rigid_fit(current.data(), reference.data(), p.size(), &rigid) != ROMFACE_OK)
    return false;
  fit.rotation = glm::mat3_cast(
      glm::dquat(rigid.rotation[3], rigid.rotation[0], rigid.rotation[1], rigid.rotation[2]));
  glm::dvec3 pc(0.0), yc(0.0);
  for (size_t i = 0; i < p.size(); ++i) {
    pc += p[i] / double(p.size());
    yc += y[i] / double(y.size());
  }
  if (fit_scale) {
    double num = 0.0, den = 0.0;
    for (size_t i = 0; i < p.size(); ++i) {
      const glm::dvec3 q = fit.rotation * (p[i] - pc);
      num += glm::dot(y[i] - yc, q);
      den += glm::dot(q, q);
    }
    if (den > 0.0 && num > 0.0) fit.scale = std::clamp(num / den, lo, hi);
  }
  fit.translation = yc - fit.scale * (fit.rotation * pc);
  return true;
}

}  // namespace

double SkinFit::rotation_degrees() const {
  return glm::degrees(2.0 * std::acos(std::min(1.0, std::abs(glm::quat_cast(rotation).w))));
}

SkinFit fit_markers_to_skin(const SkinnedMesh& mesh, const std::vector<glm::dvec3>& all_markers,
                            double scale, bool iterate, bool fit_scale) {
  SkinFit fit;
  fit.scale = scale;
  std::vector<glm::dvec3> markers, skin;
  for (const glm::dvec3& p : all_markers)
    if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) markers.push_back(p);
  for (size_t v = 0; v < mesh.positions.size() && v < mesh.normals.size(); ++v)
    if (mesh.normals[v].z > 0.2f) skin.push_back(glm::dvec3(mesh.positions[v]));
  if (markers.empty() || skin.empty()) return fit;
  // The most forward marker on the most forward point of the skin: the nose tip on both.
  size_t front_marker = 0, front_vertex = 0;
  for (size_t i = 0; i < markers.size(); ++i)
    if (markers[i].z > markers[front_marker].z) front_marker = i;
  for (size_t i = 0; i < skin.size(); ++i)
    if (skin[i].z > skin[front_vertex].z) front_vertex = i;
  fit.translation = skin[front_vertex] - fit.scale * markers[front_marker];
  fit.rms = rms_to(skin, markers, fit);
  if (!iterate || markers.size() < 3) return fit;
  // Every k-th marker when there are more than a rigid fit takes.
  const size_t step = (markers.size() + kMaxFitPoints - 1) / kMaxFitPoints;
  std::vector<glm::dvec3> p_used, y_used;
  while (fit.iterations < kMaxFitIterations) {
    p_used.clear();
    y_used.clear();
    for (size_t i = 0; i < markers.size(); i += step) {
      double d2 = 0.0;
      p_used.push_back(markers[i]);
      y_used.push_back(skin[nearest(skin, fit.apply(markers[i]), d2)]);
    }
    SkinFit next = fit;
    if (!similarity_step(p_used, y_used, fit_scale, kMinFitScale * scale, kMaxFitScale * scale,
                         next))
      break;
    next.rms = rms_to(skin, markers, next);
    if (!(next.rms < fit.rms - 1e-9)) break;  // no better: stop at the best placement
    next.iterations = fit.iterations + 1;
    fit = next;
  }
  return fit;
}

double skin_rms(const SkinnedMesh& mesh, const std::vector<glm::dvec3>& all_markers,
                const SkinFit& fit) {
  std::vector<glm::dvec3> markers, skin;
  for (const glm::dvec3& p : all_markers)
    if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) markers.push_back(p);
  for (size_t v = 0; v < mesh.positions.size() && v < mesh.normals.size(); ++v)
    if (mesh.normals[v].z > 0.2f) skin.push_back(glm::dvec3(mesh.positions[v]));
  return markers.empty() || skin.empty() ? 0.0 : rms_to(skin, markers, fit);
}

SkinFit fit_markers_to_points(const std::vector<glm::dvec3>& markers,
                              const std::vector<glm::dvec3>& targets, double scale) {
  SkinFit fit;
  fit.scale = scale;
  const size_t count = std::min(markers.size(), targets.size());
  const size_t step = std::max<size_t>(1, (count + kMaxFitPoints - 1) / kMaxFitPoints);
  std::vector<glm::dvec3> p, y;
  for (size_t i = 0; i < count; i += step) {
    p.push_back(markers[i]);
    y.push_back(targets[i]);
  }
  if (!similarity_step(p, y, true, 0.0, std::numeric_limits<double>::max(), fit)) return SkinFit{};
  double sum = 0.0;
  for (size_t i = 0; i < count; ++i) {
    const glm::dvec3 d = fit.apply(markers[i]) - targets[i];
    sum += glm::dot(d, d);
  }
  fit.rms = count > 0 ? std::sqrt(sum / double(count)) : 0.0;
  return fit;
}

std::vector<JointSkin> joint_skin(const SkinnedMesh& mesh, size_t joint_count) {
  std::vector<JointSkin> skin(joint_count);
  std::vector<double> spread(joint_count, 0.0);  // weighted squared distances from the centre
  // Pass 0 sums the weights and centres, pass 1 the spread about them.
  for (int pass = 0; pass < 2; ++pass) {
    for (size_t v = 0; v < mesh.positions.size(); ++v)
      for (int set = 0; set < 2; ++set)
        for (int k = 0; k < 4; ++k) {
          const size_t j = mesh.joints[set][v][k];
          const double w = double(mesh.weights[set][v][k]);
          if (w <= 0.0 || j >= joint_count) continue;
          const glm::dvec3 p(mesh.positions[v]);
          if (pass == 0) {
            skin[j].weight += w;
            skin[j].centre += w * p;
          } else {
            spread[j] += w * glm::dot(p - skin[j].centre, p - skin[j].centre);
          }
        }
    for (size_t j = 0; j < joint_count; ++j) {
      if (!(skin[j].weight > 0.0)) continue;
      if (pass == 0) skin[j].centre /= skin[j].weight;
      else skin[j].radius = std::sqrt(spread[j] / skin[j].weight);
    }
  }
  return skin;
}

}  // namespace romface_gltf
