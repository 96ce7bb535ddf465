// Placing capture markers on a model's skin: the markers (already in the model's axes, in
// capture units) go onto the front of the skin (the rest-pose vertices facing +z, where markers
// are worn): the most forward marker onto the most forward vertex (the nose tip, on both), then
// an iterative closest point fit onto those vertices (rotation and translation, and a uniform
// scale when asked, within 0.8x-1.25x of the starting one: the actor's face against the
// model's). `mapping suggest` and the viewer's markers-on-the-face both use it. And the skin each
// joint moves, where `mapping suggest` places a bone and `mapping check` measures a marker to it.
#pragma once

#include <cstddef>
#include <vector>

#include <glm/glm.hpp>

#include "gltf_model.h"

namespace romface_gltf {

struct SkinFit {
  double scale = 1.0;        // model units per capture unit
  glm::dmat3 rotation{1.0};  // applied after the scale
  glm::dvec3 translation{0.0};
  double rms = 0.0;       // model units: markers to their nearest front vertex
  size_t iterations = 0;  // accepted fit steps (0: the nose-tip placement only)
  double rotation_degrees() const;
  glm::dvec3 apply(const glm::dvec3& p) const { return scale * (rotation * p) + translation; }
};

// `markers` in the model's axes and capture units (non-finite ones are skipped), `scale` the
// starting model units per capture unit (the profile's metres per unit, or the mapping's
// capture_to_model.scale). `iterate`: false stops after the nose-tip placement; `fit_scale`:
// false keeps `scale`. With no finite marker or no front-facing vertex, the identity at `scale`.
SkinFit fit_markers_to_skin(const SkinnedMesh& mesh, const std::vector<glm::dvec3>& markers,
                            double scale, bool iterate = true, bool fit_scale = true);

// The RMS distance (model units) of the fitted markers (non-finite ones skipped) to their nearest
// front-facing skin vertex, as fit_markers_to_skin reports it; 0 with no marker or no such vertex.
double skin_rms(const SkinnedMesh& mesh, const std::vector<glm::dvec3>& markers,
                const SkinFit& fit);

// The similarity (rotation, translation, uniform scale, least squares) that puts each marker on
// its target: `markers[i]` (model axes, capture units) onto `targets[i]` (model space), for
// landmarks the user or the marker names give. `scale` is where the scale starts (it is fitted,
// not clamped); `rms` is the markers' distance to their targets. The caller gives 3 or more pairs
// not on one line; otherwise (romface_rigid_fit refuses them) the identity at scale 1, rms 0.
SkinFit fit_markers_to_points(const std::vector<glm::dvec3>& markers,
                              const std::vector<glm::dvec3>& targets, double scale);

// The skin one joint moves: the rest-pose vertices weighted to it (every influence, JOINTS_0/1).
struct JointSkin {
  double weight = 0.0;     // the sum of its vertex weights; 0: the joint moves no vertex
  glm::dvec3 centre{0.0};  // their weighted centre, model space (the origin when weight is 0)
  double radius = 0.0;     // their weighted RMS distance from the centre, model units
};

// Per skin joint (`joint_count`, the model's joints; out-of-range joint indices are skipped).
std::vector<JointSkin> joint_skin(const SkinnedMesh& mesh, size_t joint_count);

}  // namespace romface_gltf
