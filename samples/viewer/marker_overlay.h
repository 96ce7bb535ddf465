// The marker overlay, GL-free: each marker's face region (from its name) and colour, and the
// placement that shows capture-space markers beside the head in model space.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace romface_viewer {

enum class MarkerRegion { brow, eye, nose, cheek, mouth, jaw, other };
constexpr int kMarkerRegionCount = 7;

// From the name, case-insensitive: "LEyebrowMid" is brow, "Leye_Up" eye, "NoseHead_L" nose,
// "Rcheek_Up" cheek, "Mouth_Lend"/"LipLower" mouth, "Chin_L1"/"JawEnd" jaw, "ForeHead_M" other.
MarkerRegion marker_region(const std::string& name);
const char* marker_region_name(MarkerRegion region);
glm::vec3 marker_region_colour(MarkerRegion region);  // linear RGB 0..1

// Capture positions -> model space: uniform scale about the markers' rest centre, then a move
// to a spot left of the head (the character's right, -x). Capture axes are taken to be the
// model's (AnimFace and the MakeHuman rig are both +y up, +z forward).
struct OverlayPlacement {
  glm::vec3 capture_centre{0.0f};
  float scale = 1.0f;
  glm::vec3 model_centre{0.0f};
  glm::vec3 model_min{0.0f};  // model-space box of the rest markers, with a margin for motion
  glm::vec3 model_max{0.0f};

  glm::vec3 to_model(const float capture[3]) const {
    return model_centre + scale * (glm::vec3(capture[0], capture[1], capture[2]) - capture_centre);
  }
};

// Fits the rest markers (count * 3 floats, capture units; non-finite ones are skipped) so their
// height is 70% of the head box's, beside the head box. Without a finite marker the placement
// is the identity at the head's left.
OverlayPlacement fit_overlay(const float* rest, size_t count, const glm::vec3& head_min,
                             const glm::vec3& head_max);

}  // namespace romface_viewer
