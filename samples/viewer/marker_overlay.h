// The marker overlay, GL-free: each marker's face region (from its name) and colour, and the
// placements that show capture-space markers in model space: on the face (registered onto the
// skin, as the mapping turns capture positions into model ones) or beside the head.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace romface_gltf {
struct SkinnedMesh;
}

namespace romface_viewer {

enum class MarkerRegion { brow, eye, nose, cheek, mouth, jaw, other };
constexpr int kMarkerRegionCount = 7;

// From the name, case-insensitive: "LEyebrowMid" is brow, "Leye_Up" eye, "NoseHead_L" nose,
// "Rcheek_Up" cheek, "Mouth_Lend"/"LipLower" mouth, "Chin_L1"/"JawEnd" jaw, "ForeHead_M" other.
MarkerRegion marker_region(const std::string& name);
const char* marker_region_name(MarkerRegion region);
glm::vec3 marker_region_colour(MarkerRegion region);  // linear RGB 0..1

// Capture positions -> model space: model_centre + scale * turn * (p - capture_centre). Beside
// the head: a uniform scale about the markers' rest centre and a move to a spot left of the head
// (the character's right, -x), capture axes taken as the model's. On the face: the mapping's
// axes and scale, and the fit onto the skin (or the mapping's offset).
struct OverlayPlacement {
  glm::vec3 capture_centre{0.0f};
  float scale = 1.0f;
  glm::mat3 turn{1.0f};
  glm::vec3 model_centre{0.0f};
  glm::vec3 model_min{0.0f};  // model-space box of the rest markers, with a margin for motion
  glm::vec3 model_max{0.0f};
  bool on_face = false;  // drawn over the face (no depth test), with lines to the bones
  float fit_rms = 0.0f;  // on the face, fitted: model units from the markers to the skin

  glm::vec3 to_model(const float capture[3]) const {
    return model_centre +
           scale * (turn * (glm::vec3(capture[0], capture[1], capture[2]) - capture_centre));
  }
};

// What the overlay needs of the mapping: its capture_to_model block and which marker drives
// which bone (the first of a bone's markers).
struct MappingOverlay {
  int source[3] = {0, 1, 2};  // model axis j = sign[j] * capture axis source[j]
  float sign[3] = {1.0f, 1.0f, 1.0f};
  double scale = 0.0;  // model units per capture unit; 0: not given (the profile's metres per unit)
  bool has_offset = false;
  glm::vec3 offset{0.0f};
  struct Drive {
    std::string bone;
    std::string marker;
  };
  std::vector<Drive> drives;
};

// Reads `mapping_text` (a mapping the runtime loaded). False with `error` when it is not JSON
// or an axis name is not one.
bool read_mapping_overlay(const std::string& mapping_text, MappingOverlay& out, std::string& error);

// The rest markers (count * 3 floats, capture units) on the face: through the mapping's axes and
// scale (else `metres_per_unit`), then its offset when it gives one, else a rigid fit onto the
// front of the skin (romface_gltf::fit_markers_to_skin, scale kept).
OverlayPlacement place_on_face(const romface_gltf::SkinnedMesh& mesh, const float* rest,
                               size_t count, const MappingOverlay& mapping, double metres_per_unit);

// Fits the rest markers (count * 3 floats, capture units; non-finite ones are skipped) so their
// height is 70% of the head box's, beside the head box. Without a finite marker the placement
// is the identity at the head's left.
OverlayPlacement fit_overlay(const float* rest, size_t count, const glm::vec3& head_min,
                             const glm::vec3& head_max);

}  // namespace romface_viewer
