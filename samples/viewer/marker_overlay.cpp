#include "marker_overlay.h"

#include <algorithm>
#include <cctype>
#include <cmath>

namespace romface_viewer {

MarkerRegion marker_region(const std::string& name) {
  std::string lower = name;
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  const auto has = [&](const char* part) { return lower.find(part) != std::string::npos; };
  // Order matters: "eyebrow" holds "eye", "forehead" nothing of the others.
  if (has("brow")) return MarkerRegion::brow;
  if (has("eye") || has("lid")) return MarkerRegion::eye;
  if (has("nose") || has("nostril")) return MarkerRegion::nose;
  if (has("cheek")) return MarkerRegion::cheek;
  if (has("mouth") || has("lip") || has("oris")) return MarkerRegion::mouth;
  if (has("chin") || has("jaw")) return MarkerRegion::jaw;
  return MarkerRegion::other;
}

const char* marker_region_name(MarkerRegion region) {
  switch (region) {
    case MarkerRegion::brow:
      return "brow";
    case MarkerRegion::eye:
      return "eye";
    case MarkerRegion::nose:
      return "nose";
    case MarkerRegion::cheek:
      return "cheek";
    case MarkerRegion::mouth:
      return "mouth";
    case MarkerRegion::jaw:
      return "chin/jaw";
    case MarkerRegion::other:
      return "other";
  }
  return "other";
}

glm::vec3 marker_region_colour(MarkerRegion region) {
  switch (region) {
    case MarkerRegion::brow:
      return {1.00f, 0.80f, 0.10f};  // yellow
    case MarkerRegion::eye:
      return {0.20f, 0.85f, 1.00f};  // cyan
    case MarkerRegion::nose:
      return {0.30f, 1.00f, 0.35f};  // green
    case MarkerRegion::cheek:
      return {1.00f, 0.50f, 0.10f};  // orange
    case MarkerRegion::mouth:
      return {1.00f, 0.20f, 0.30f};  // red
    case MarkerRegion::jaw:
      return {0.70f, 0.40f, 1.00f};  // violet
    case MarkerRegion::other:
      return {0.85f, 0.85f, 0.85f};  // light grey
  }
  return {1.0f, 1.0f, 1.0f};
}

OverlayPlacement fit_overlay(const float* rest, size_t count, const glm::vec3& head_min,
                             const glm::vec3& head_max) {
  glm::vec3 low(INFINITY), high(-INFINITY);
  for (size_t marker = 0; marker < count; ++marker) {
    const float* p = rest + marker * 3;
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) continue;
    low = glm::min(low, glm::vec3(p[0], p[1], p[2]));
    high = glm::max(high, glm::vec3(p[0], p[1], p[2]));
  }
  OverlayPlacement placement;
  const glm::vec3 head_size = head_max - head_min;
  if (!(low.x <= high.x)) {
    low = high = glm::vec3(0.0f);
  } else {
    const float height = std::max(high.y - low.y, 1e-6f);
    placement.scale = 0.7f * head_size.y / height;
  }
  placement.capture_centre = 0.5f * (low + high);
  const glm::vec3 half = 0.5f * placement.scale * (high - low);
  // Left of the head with a gap of a tenth of its width; centred on the upper face.
  placement.model_centre =
      glm::vec3(head_min.x - 0.1f * head_size.x - half.x, head_min.y + 0.55f * head_size.y,
                head_min.z + 0.5f * head_size.z);
  const glm::vec3 margin = 0.15f * glm::max(half, glm::vec3(1e-6f));
  placement.model_min = placement.model_centre - half - margin;
  placement.model_max = placement.model_centre + half + margin;
  return placement;
}

}  // namespace romface_viewer
