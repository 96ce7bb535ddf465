// The rig: profile + mapping bound to a skeleton, precomputed for the solver. One allocation;
// immutable after creation, so any number of solvers on any threads may read it.
#pragma once

#include "model.h"
#include "prepare.h"
#include "rom_map.h"

namespace romface {

// Per-bone lines: ROM, ROM_THESIS, DISPLACEMENT, DIRECT. SOLVE reads ROM's (its prior).
constexpr int kMethodSlots = 4;
inline int method_slot(romface_method m) { return m == ROMFACE_METHOD_SOLVE ? 0 : int(m) - 1; }

struct RigBone {
  const char* name;
  int32_t parent;              // -1 for roots
  int32_t driven;              // index into DrivenBone array, or -1
  uint32_t needs_model;        // an ancestor of a model-limit bone, or a contact bone or its
                               // ancestor: model transform kept per frame
  romface_transform rest;      // local rest pose
  float rest_model_linear[9];  // column-major 3x3 of the rest model transform (R * S chain)
  float rest_model_t[3];
};

// One marker's contribution to a driven bone. Lines give the OFFSET from the bone's rest value
// (limit space) or the angle (radians), per method slot, so a marker at rest yields exactly 0.
struct DriveTerm {
  uint32_t marker;
  float weight;  // normalised: the terms of a bone sum to 1
  AxisLine position[kMethodSlots][3];
  AxisLine rotation[kMethodSlots][3];
};

struct DrivenBone {
  uint32_t bone;   // skeleton index
  uint32_t drive;  // DRIVE_* bits
  uint32_t space;  // LIMITS_MODEL or LIMITS_LOCAL
  uint32_t saturation;
  romface_method method;  // the mapping's (resolved per bone)
  uint32_t term_begin;
  uint32_t term_count;
  uint8_t source[3];  // capture axis feeding limit axis j
  float sign[3];
  float offset_min[3];  // limit_min - rest value (<= 0)
  float offset_max[3];  // limit_max - rest value (>= 0)
  float gain[3];
  float soft_knee;
  float rest_model_t[3];         // the bone's rest position in model space (model limits)
  float parent_rest_inverse[9];  // inverse of the parent's rest model linear (identity: root)
  uint32_t rotation_count;
  float rotation_axis[3][3];
  uint8_t rotation_source[3];  // capture axis of each channel's driver
  float rotation_sign[3];      // driver sign (model sign times the mapping's driver sign)
  float rotation_min[3];       // radians
  float rotation_max[3];
  float solve_prior;  // the bone's own pull toward rom in the whole-face fit; < 0: the solver's
};

// The common case, packed for a tight loop: one marker, position only, local limits, hard clamp,
// and no model-limit bone below it (so nothing waits for its result).
struct SimpleDrive {
  uint32_t bone;
  uint32_t driven;  // index into DrivenBone (method and filter state are per driven bone)
  uint32_t marker;
  uint8_t source[3];
  float sign[3];
  float gain[3];
  float offset_min[3];
  float offset_max[3];
  AxisLine position[kMethodSlots][3];
};

// A contact constraint bound to the skeleton (MappingContact): resolved after every bone is
// mapped, in model space, within both bones' limits.
struct RigContact {
  uint32_t upper;  // skeleton indices
  uint32_t lower;
  uint32_t upper_driven;  // indices into DrivenBone
  uint32_t lower_driven;
  uint32_t axis;  // model axis 0, 1, 2
  float sign;     // +1 or -1
  float gap;      // model units, >= 0
  float weight;   // the upper bone's share of the correction
};

// An attachment of the mapping (MappingAttachment) bound to the profile and the skeleton, for the
// whole-face solve: the profile marker riding the skin point, the point's rest position and the
// skeleton bones that move it with their skin weights (linear blend skinning of the point).
struct RigAttachment {
  uint32_t marker;                        // index into the profile's (and the rig's) markers
  float rest[3];                          // model space (the skeleton roots'), model units
  uint32_t weight_count;                  // 1..kMaxAttachmentWeights
  uint32_t bones[kMaxAttachmentWeights];  // skeleton bone indices
  float weights[kMaxAttachmentWeights];   // > 0, sum 1
  float distance;                         // model units: the registered marker to the point
};

class Reporter;

// The binding rules of romface_rig_create, every problem reported (each refusing its mapping
// entry or constraint): with a skeleton, bone names, rest poses within the limits and contacts'
// ancestry; with a profile, marker names. Either may be NULL. Then, if `refused` is given (the
// entries the mapping checker refused, with whatever names they gave: "" for an unknown bone
// name), their bone and marker names alone. (runtime/src/rig.cpp)
void check_binding(const romface_profile* profile, const romface_mapping& mapping,
                   const romface_skeleton_desc* skeleton, const Reporter& reporter,
                   const romface_mapping* refused);

}  // namespace romface

struct romface_rig {
  romface::Allocator allocator;
  size_t memory_size;

  uint32_t marker_count;
  const char* const* marker_names;
  const float* marker_rest;  // marker_count * 3 (prepared space: where a lost marker eases to)
  const float* marker_min;   // marker_count * 3: the profile's range (live ROM refinement)
  const float* marker_max;

  uint32_t bone_count;
  const romface::RigBone* bones;
  const romface_transform* rest_poses;  // bone_count local rest poses, contiguous (one memcpy)
  const uint32_t* order;  // bones to visit each frame, parent before child: driven bones and
  uint32_t order_count;   // the ancestors whose model transform a model-limit bone needs

  uint32_t driven_count;
  const romface::DrivenBone* driven;
  const romface::DriveTerm* terms;
  uint32_t simple_count;  // driven bones solved by the tight loop (not in `order`)
  const romface::SimpleDrive* simple;
  uint32_t contact_count;  // contact constraints, resolved in this order after the mapping
  const romface::RigContact* contacts;
  uint32_t attachment_count;  // the mapping's attachments, in its order (0: none)
  const romface::RigAttachment* attachments;
  float attachment_fit_rms;      // model units: the registration's RMS (the mapping's fit_rms)
  uint32_t active_marker_count;  // markers that drive a bone (they keep hold/ease state)
  const uint32_t* active_markers;

  romface::PrepareSpec prepare;  // points into this rig's block

  // The whole-face fit (method solve): the capture-to-model axes and scale.
  uint8_t model_source[3];  // capture axis feeding model axis j
  float model_sign[3];
  float model_scale;              // model units per capture unit
  double metres_per_unit;         // the profile's
  romface_method default_method;  // the mapping's
  float solve_prior;              // the mapping's "solve" settings (0: default)
  float solve_robust_scale;
  uint32_t solve_iterations;
};
