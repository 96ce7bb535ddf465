#include "marker_overlay.h"

#include <algorithm>
#include <cctype>
#include <cmath>

#include <nlohmann/json.hpp>

#include "gltf_model.h"
#include "skin_fit.h"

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

bool read_mapping_overlay(const std::string& mapping_text, MappingOverlay& out,
                          std::string& error) {
  const nlohmann::json mapping = nlohmann::json::parse(mapping_text, nullptr, false);
  if (mapping.is_discarded() || !mapping.is_object()) {
    error = "the mapping is not a JSON object";
    return false;
  }
  out = MappingOverlay{};
  const auto c2m = mapping.find("capture_to_model");
  if (c2m != mapping.end() && c2m->is_object()) {
    const auto axes = c2m->find("axes");
    if (axes != c2m->end() && axes->is_array() && axes->size() == 3) {
      for (size_t j = 0; j < 3; ++j) {
        std::string name = (*axes)[j].is_string() ? (*axes)[j].get<std::string>() : "";
        float sign = 1.0f;
        if (!name.empty() && (name[0] == '-' || name[0] == '+')) {
          sign = name[0] == '-' ? -1.0f : 1.0f;
          name.erase(0, 1);
        }
        if (name != "x" && name != "y" && name != "z") {
          error = "capture_to_model.axes[" + std::to_string(j) + "] is not a signed axis name";
          return false;
        }
        out.source[j] = name[0] - 'x';
        out.sign[j] = sign;
      }
    }
    const auto scale = c2m->find("scale");
    if (scale != c2m->end() && scale->is_number()) out.scale = scale->get<double>();
    const auto offset = c2m->find("offset");
    if (offset != c2m->end() && offset->is_array() && offset->size() == 3) {
      out.has_offset = true;
      for (int a = 0; a < 3; ++a)
        out.offset[a] = (*offset)[size_t(a)].is_number() ? (*offset)[size_t(a)].get<float>() : 0.0f;
    }
  }
  const auto bones = mapping.find("bones");
  if (bones != mapping.end() && bones->is_array())
    for (const nlohmann::json& bone : *bones) {
      if (!bone.is_object() || !bone.contains("bone") || !bone["bone"].is_string()) continue;
      std::string marker;
      if (bone.contains("marker") && bone["marker"].is_string()) {
        marker = bone["marker"].get<std::string>();
      } else if (bone.contains("markers") && bone["markers"].is_array() &&
                 !bone["markers"].empty()) {
        const nlohmann::json& first = bone["markers"][0];
        if (first.is_string()) marker = first.get<std::string>();
        else if (first.is_object() && first.contains("name") && first["name"].is_string())
          marker = first["name"].get<std::string>();
      }
      if (!marker.empty()) out.drives.push_back({bone["bone"].get<std::string>(), marker});
    }
  return true;
}

OverlayPlacement place_on_face(const romface_gltf::SkinnedMesh& mesh, const float* rest,
                               size_t count, const MappingOverlay& mapping,
                               double metres_per_unit) {
  OverlayPlacement placement;
  placement.on_face = true;
  glm::mat3 axes(0.0f);  // column-major: axes[col][row]; row j takes capture axis source[j]
  for (int j = 0; j < 3; ++j) axes[mapping.source[j]][j] = mapping.sign[j];
  const double scale = mapping.scale > 0.0 ? mapping.scale : metres_per_unit;
  placement.scale = static_cast<float>(scale);
  if (mapping.has_offset) {
    placement.turn = axes;
    placement.model_centre = mapping.offset;
  } else {
    std::vector<glm::dvec3> markers;
    for (size_t m = 0; m < count; ++m) {
      const float* p = rest + m * 3;
      markers.push_back(glm::dvec3(axes * glm::vec3(p[0], p[1], p[2])));
    }
    const romface_gltf::SkinFit fit =
        romface_gltf::fit_markers_to_skin(mesh, markers, scale, true, false);
    placement.turn = glm::mat3(fit.rotation) * axes;
    placement.model_centre = glm::vec3(fit.translation);
    placement.fit_rms = static_cast<float>(fit.rms);
  }
  placement.model_min = mesh.bounds_min;
  placement.model_max = mesh.bounds_max;
  return placement;
}

}  // namespace romface_viewer
