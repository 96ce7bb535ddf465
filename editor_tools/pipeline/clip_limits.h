// Limits from an artist-posed range-of-motion clip: the clip is sampled densely (every key time
// plus a uniform grid) and, per mapped bone, the extremes it reaches become the bone's limits:
// local translation offsets from rest or model-space positions per axis, and for rotation
// channels the twist angle about the channel's axis (swing-twist decomposition of the local
// rotation relative to rest, channels peeled off in the order the runtime applies them).
// The rest pose always lies within the derived limits, as the runtime requires.
#pragma once

#include <string>
#include <vector>

#include "gltf_model.h"
#include "mapping_json.h"

namespace romface::pipeline {

struct ClipLimitsOptions {
  double rate_hz = 240.0;       // uniform sampling grid, on top of every key time
  double margin_percent = 0.0;  // widen each range by this much of itself on both sides
};

struct ClipLimitsResult {
  OrderedJson mapping;              // the input mapping with new limits, all else kept
  std::vector<std::string> report;  // one line per bone: what changed, or why nothing did
  size_t changed_bones = 0;
  size_t unmoved_bones = 0;
  size_t sample_count = 0;
};

// `mapping` must be a valid mapping (it was loaded by the runtime). Throws DataError naming the
// bone (with a suggestion) when a mapped bone is not a skin joint of the model.
ClipLimitsResult derive_limits_from_clip(const OrderedJson& mapping,
                                         const romface_gltf::GltfModel& model,
                                         const romface_gltf::Animation& clip,
                                         const ClipLimitsOptions& options,
                                         const std::string& mapping_source);

}  // namespace romface::pipeline
