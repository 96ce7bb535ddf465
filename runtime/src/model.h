// The in-memory form of a loaded profile and mapping. Each object lives in ONE allocation (the
// struct first, then its arrays and strings); loaders parse into temporaries, validate, then pack.
#pragma once

#include <cstdint>

#include "common.h"

// ---- profile ------------------------------------------------------------------------------------

namespace romface {

struct ProfileMarker {
  const char* name;
  float rest[3];
  float min[3];
  float max[3];
};

enum HierarchyMethod : uint32_t { HIERARCHY_NONE = 0, HIERARCHY_RIGID = 1, HIERARCHY_THESIS = 2 };

}  // namespace romface

struct romface_profile {
  romface::Allocator allocator;
  size_t memory_size;
  const char* source_name;  // for messages

  char units[4];           // "mm", "cm", "m"
  double metres_per_unit;  // 0.001 for "mm"
  double rate_hz;          // 0 if unknown

  uint32_t marker_count;
  romface::ProfileMarker* markers;

  // Head stabilisation: stable markers (indices into markers) and their reference positions
  // (stable_count * 3 doubles, capture units). stable_count == 0: none.
  uint32_t stable_count;
  const uint32_t* stable_markers;
  const double* stable_reference;

  // Jaw / lower-lip hierarchy. jaw_markers[0] is the chin; jaw_reference holds jaw_count * 3
  // doubles (rest positions). children are the markers riding on the jaw.
  romface::HierarchyMethod hierarchy_method;
  uint32_t jaw_count;
  const uint32_t* jaw_markers;
  const double* jaw_reference;
  uint32_t child_count;
  const uint32_t* child_markers;
  // HIERARCHY_THESIS: the share of the jaw's motion (the chin's turn about the hinge through the
  // jaw ends, and the rest of the chin's motion) removed from each child (child_count floats,
  // 0..1; default 1). HIERARCHY_RIGID: all 1.
  const float* child_weights;
};

// ---- mapping ------------------------------------------------------------------------------------

namespace romface {

enum DriveBits : uint32_t { DRIVE_POSITION = 1u << 0, DRIVE_ROTATION = 1u << 1 };
enum LimitSpace : uint32_t { LIMITS_MODEL = 0, LIMITS_LOCAL = 1 };
enum Saturation : uint32_t { SATURATION_HARD = 0, SATURATION_SOFT = 1 };

// A signed axis permutation: output axis j = sign[j] * input axis source[j].
struct AxisMap {
  uint8_t source[3];
  float sign[3];
};

struct MarkerRef {
  const char* name;
  float weight;  // > 0; weights of a bone are normalised when the rig is created
};

// One rotation channel: the bone turns about `axis` (unit, parent space, through the bone's own
// pivot) by an angle driven by the marker's motion along model axis `driver_axis` (times
// driver_sign), mapped rest->0, driver min->min_degrees, driver max->max_degrees.
struct RotationChannel {
  float axis[3];
  uint8_t driver_axis;  // 0, 1, 2 = model x, y, z (after the capture-to-model remap)
  float driver_sign;    // +1 or -1
  float min_degrees;
  float max_degrees;
  // displacement method: degrees per capture unit of driver motion; 0 = derive from the ROM
  // (max_degrees / (driver_max - driver_rest)).
  float degrees_per_unit;
};

struct MappingBone {
  const char* bone;       // bone name in the skeleton
  uint32_t drive;         // DRIVE_* bits
  romface_method method;  // resolved: the bone's override or the mapping's default
  uint32_t marker_count;
  const MarkerRef* markers;
  bool marker_shorthand;  // written as "marker": "X" (path "bones[i].marker")
  uint32_t entry;         // index of the entry in the file's "bones" (paths "bones[entry]"): the
                          // same as its index here, except in a check's partial mapping

  // Position limits (present when drive has DRIVE_POSITION).
  LimitSpace limit_space;
  float limit_min[3];
  float limit_max[3];
  float gain[3];          // per-axis exaggeration around rest, default 1
  Saturation saturation;  // how the gained offset meets the limit
  float soft_knee;        // SATURATION_SOFT: fraction of the range that stays linear (0.8)
  AxisMap axes;           // capture-to-limit-space axes for this bone (mapping's by default)
  float solve_prior;      // the whole-face fit's pull toward rom for this bone; < 0: the mapping's

  uint32_t rotation_count;  // 0..3, when drive has DRIVE_ROTATION
  RotationChannel rotation[3];
};

// A contact constraint (docs/formats.md, "constraints"): in model space, along `axis` (times
// `sign`), the upper bone stays at least `gap` above the lower one. Both bones are position-driven
// entries of the mapping (checked by the loader).
struct MappingContact {
  const char* upper;
  const char* lower;
  uint32_t upper_entry;  // index into the mapping's bones
  uint32_t lower_entry;
  uint32_t entry;  // index in the file's "constraints" (paths "constraints[entry]")
  uint8_t axis;    // 0, 1, 2 = model x, y, z
  float sign;      // +1 or -1
  float gap;       // >= 0, model units
  float weight;    // [0, 1]: the upper bone's share of the correction
};

// Where a capture marker sits on the character's skin (the mapping's optional "attachments"
// block, written by `romface mapping attach`; docs/formats.md): the skin point's rest position in
// model space (the skeleton roots' space, model units) and its skin weights (the skinning's own,
// at most kMaxAttachmentWeights, each > 0, normalised to sum 1 by the loader). Names are checked
// against the profile and the skeleton when the rig is created. The whole-face solve
// ("method": "solve") fits the bones to these points.
constexpr uint32_t kMaxAttachmentWeights = 8;

struct MappingAttachment {
  const char* marker;                        // profile marker name
  float rest[3];                             // model space, model units
  uint32_t weight_count;                     // 1..kMaxAttachmentWeights
  const char* bones[kMaxAttachmentWeights];  // skeleton bone names (any bone, driven or not)
  float weights[kMaxAttachmentWeights];      // > 0, sum 1
  float distance;  // model units: the registered marker's distance to the skin (>= 0)
  uint32_t entry;  // index in the file's "attachments.markers"
};

}  // namespace romface

struct romface_mapping {
  romface::Allocator allocator;
  size_t memory_size;
  const char* source_name;

  romface_method default_method;
  romface::AxisMap axes;  // capture axes -> model axes
  float scale;            // model units per capture unit (0.001 for mm -> m)
  float offset[3];        // model-space offset added by the direct method (model units)

  uint32_t bone_count;
  const romface::MappingBone* bones;

  uint32_t contact_count;
  const romface::MappingContact* contacts;

  // "attachments" (absent: 0 markers). fit_rms: the registration's RMS (model units, >= 0).
  uint32_t attachment_count;
  const romface::MappingAttachment* attachments;
  float attachment_fit_rms;

  // "solve": the whole-face fit's settings (0: the default).
  float solve_prior;          // >= 0
  float solve_robust_scale;   // model units, > 0
  uint32_t solve_iterations;  // 1..64
};
