// `romface mapping attach` (and `mapping suggest`, which writes the same block): where each of the
// profile's markers sits on the model's skin, as the mapping's "attachments" (docs/formats.md).
//  1. The profile's rest markers are registered onto the model as `mapping suggest` registers
//     them (mapping_suggest.h, register_profile: landmarks when given, else the skin fit; the
//     mapping's capture_to_model axes and scale).
//  2. Each registered marker goes to the nearest point of the skinned mesh's triangles (in the
//     glTF's bind-pose mesh, where the registration fits): its three vertices' skin weights
//     blended by the point's barycentric coordinates, the 8 largest kept and renormalised.
//  3. The point's rest position: the three vertices as the rest pose skins them (the skin's
//     joints at their rest locals, times their inverse bind matrices), blended alike, then in the
//     runtime's model space: the space of the skeleton's roots, the space of model-space limits.
//     A glTF may put nodes with transforms above the root joints (an armature object): their
//     world matrix is taken off (the inverse of the world matrix above the root of the point's
//     heaviest bone), so the position is in that root's parent space, as the runtime's rest
//     model transforms are.
// Warnings name the marker: farther than kAttachFarFromSkin from the skin, or on skin no driven
// bone moves (its weights on driven bones and their descendants sum below kAttachDrivenShare; the
// profile's stable markers, which ride the head by design, are not warned).
#pragma once

#include <limits>
#include <string>
#include <utility>
#include <vector>

#include <glm/glm.hpp>

#include "gltf_model.h"
#include "mapping_json.h"
#include "romface/romface.h"

namespace romface::pipeline {

// A registered marker farther than this from the skin (model units: 5 mm in a glTF model, which
// is in metres) is warned: the registration is off there, or the marker is not on the face's skin
// (a ghost, a marker on a helmet). The bundled head's markers sit within 3 mm of it.
constexpr double kAttachFarFromSkin = 0.005;

// A marker whose skin weights on the driven bones (and the bones under them) sum below this share
// is on skin no driven bone moves: a 0.2 % weight of a lip on the forehead moves nothing visible.
constexpr double kAttachDrivenShare = 0.01;

struct AttachedMarker {
  std::string marker;
  glm::dvec3 position{0.0};                             // rest, runtime model space
  std::vector<std::pair<std::string, double>> weights;  // bone, weight: largest first, sum 1
  double distance = 0.0;  // model units: the registered marker to the skin point
};

struct AttachResult {
  std::vector<AttachedMarker> markers;  // the profile's order
  double fit_rms = 0.0;                 // model units: RMS of the markers' distances
  size_t farthest = 0;                  // index into markers
  std::vector<std::string> warnings;    // each names its marker
  std::string how;                      // "by the skin fit (12 iterations)", "by 3 landmarks ..."
};

// The closest point of triangle abc to p (Ericson, Real-Time Collision Detection 5.1.5), as
// barycentric weights of a, b, c (a degenerate triangle: its first corner).
glm::dvec3 closest_on_triangle(const glm::dvec3& p, const glm::dvec3& a, const glm::dvec3& b,
                               const glm::dvec3& c);

// A point on the skinned mesh's triangles.
struct MeshPoint {
  size_t triangle = 0;  // first index into mesh.indices
  glm::dvec3 bary{1.0, 0.0, 0.0};
  double distance = std::numeric_limits<double>::infinity();
};
// The nearest point of the mesh's triangles to p, the vertices at `at` (the bind pose, or any
// other placing of the mesh's vertices).
MeshPoint nearest_skin_point(const romface_gltf::SkinnedMesh& mesh,
                             const std::vector<glm::dvec3>& at, const glm::dvec3& p);
// Its skin weights: the three corners' blended by `bary`, the 8 largest (none below 1e-6 of the
// sum), renormalised, largest first (equal ones by joint index); joints below `joint_count`.
std::vector<std::pair<int, double>> blended_joint_weights(const romface_gltf::SkinnedMesh& mesh,
                                                          size_t joint_count,
                                                          const MeshPoint& point);

// Steps 2 and 3 for markers already registered (`registered[m]`: profile marker m, model space of
// the mesh). Throws DataError naming the model when it has no triangles.
AttachResult attach_registered(const romface_gltf::GltfModel& model,
                               const std::vector<std::string>& names,
                               const std::vector<glm::dvec3>& registered);

// The warnings of `markers` against the model's skeleton: far from the skin, or on skin no bone of
// `driven` (a mapping's driven bones) moves, unless the marker is in `stable`.
std::vector<std::string> attach_warnings(const romface_gltf::GltfModel& model,
                                         const std::vector<AttachedMarker>& markers,
                                         const std::vector<std::string>& driven,
                                         const std::vector<std::string>& stable);

// The share of a weight list on `driven` bones or bones under them (0..1); below
// kAttachDrivenShare the skin is not moved by the mapping.
double driven_share(const romface_gltf::GltfModel& model,
                    const std::vector<std::pair<std::string, double>>& weights,
                    const std::vector<std::string>& driven);

// The "attachments" JSON block (positions and distances to 1e-6 model units, weights to 1e-6,
// largest first), with a `_comment` saying how.
OrderedJson attachments_json(const AttachResult& result);

// The distance (model units) of `point` (runtime model space) to the rest-pose skin, for `mapping
// check`'s advice on an attachment that no longer sits on the model. Throws as attach_registered.
std::vector<double> distances_to_rest_skin(const romface_gltf::GltfModel& model,
                                           const std::vector<glm::dvec3>& points);

// The driven bones ("bones[].bone") of a mapping document; entries without a string name skipped.
std::vector<std::string> driven_bones(const OrderedJson& mapping);

}  // namespace romface::pipeline
