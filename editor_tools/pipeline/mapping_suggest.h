// `romface mapping suggest`: a first mapping from a performance profile and a skinned model, for
// the designer to tune instead of typing one from nothing.
//  1. Registration: the profile's neutral (rest) markers, in the model's axes (`axes`, a signed
//     permutation as capture_to_model.axes) and units (the profile's metres per unit), go onto
//     the model by landmarks when there are 3 or more (not on one line): the pairs in
//     `landmarks` (marker, bone or node), or else every marker whose name is a bone's name (case
//     folded), each marker onto the weighted centre of the skin its bone moves (a node that
//     moves no skin: its rest position); a similarity fit (rotation, translation, uniform
//     scale). When that fit turns the capture by more than 45 degrees, the axes were wrong: the
//     nearest signed permutation joins `axes` (a z-up capture given x,y,z becomes x,z,-y) and the
//     fit is made again. Without landmarks, the markers are placed on the front of the model's
//     skin (the vertices facing +z): the most forward marker on the most forward vertex (the nose
//     tip, on both), then an iterative closest point fit onto those vertices (rotation,
//     translation, and a uniform scale within 0.8x-1.25x of the units, the actor's face against
//     the model's). Then `nudge` (model units) is added.
//  2. Candidates: every skin joint that moves some vertex, except bones that are not the face's
//     skin (name tokens root, spine, neck, head, eye, tongue, teeth, tooth; and `exclude`). Each
//     bone's place is the weighted centre of the vertices it moves, on the skin where the markers
//     are (bone origins of lids and lips often coincide; their skin does not).
//  3. The jaw (a bone with the name token "jaw" or "mandible") is rotational: it turns about the
//     model's x axis, driven by the chin moving down (-y). The chin is the profile's first jaw
//     marker (hierarchy.jaw_markers) when it has one, else the marker nearest the jaw's skin.
//     Angle limits: the chin's range in y over its lever from the jaw's pivot.
//  4. Every other marker, except the profile's stable markers and its other jaw markers (they
//     move with the head or the jaw, not on their own), proposes the nearest bone not yet
//     driven: pairs taken nearest first, one bone per marker, none farther than max_distance.
//     Limits: the marker's range in the profile (min and max around rest), in model axes and
//     scaled to the model (the fit's scale), in the bone's parent space (limits_space "local").
// The mapping has a `_comment` per bone saying why, and one at the top with the fit; and the
// "attachments" of every profile marker (mapping_attach.h), as `romface mapping attach` writes
// them.
#pragma once

#include <array>
#include <string>
#include <utility>
#include <vector>

#include <glm/glm.hpp>

#include "gltf_model.h"
#include "mapping_attach.h"
#include "mapping_json.h"
#include "romface/romface.h"

namespace romface::pipeline {

struct SuggestOptions {
  std::array<std::string, 3> axes = {"x", "y", "z"};  // capture_to_model.axes
  double max_distance = 0.02;                         // model units (metres): farther pairs drop
  glm::dvec3 nudge{0.0};                              // model units, added after the fit
  bool fit = true;  // false: the nose-tip placement only (no ICP, no landmarks by name)
  std::vector<std::string> exclude;  // bone names never proposed
  // (marker, bone or node) pairs to register by; empty: the marker names that are bone names.
  std::vector<std::pair<std::string, std::string>> landmarks;
  bool name_landmarks = true;  // false: never register by marker names
  // capture_to_model.scale (model units per capture unit) when the mapping gives one: the skin
  // fit keeps it (landmarks still fit a scale from it); 0: the profile's metres per unit, fitted.
  double scale = 0.0;
};

struct SuggestedBone {
  std::string bone;
  std::string marker;
  double distance = 0.0;  // model units, registered marker to the bone's skin centre
  bool rotation = false;  // the jaw
};

struct SuggestResult {
  OrderedJson mapping;
  std::vector<SuggestedBone> bones;           // in the mapping's order
  std::vector<std::string> undriven_markers;  // markers that drive nothing, and why
  std::vector<glm::dvec3> registered;  // the profile's rest markers on the model, model space
  double scale = 0.0;                  // model units per capture unit (capture_to_model.scale)
  double fit_rms = 0.0;                // model units: markers to the nearest skin vertex
  double fit_rotation_deg = 0.0;       // the fit's turn away from the axes given
  size_t fit_iterations = 0;
  std::array<std::string, 3> axes;  // capture_to_model.axes written: `axes`, or as the fit turned
  size_t landmark_count = 0;        // 0: registered by the skin fit
  bool landmarks_by_name = false;   // the landmarks were marker names that are bone names
  double landmark_rms = 0.0;        // model units: landmark markers to their targets
  AttachResult attachments;         // the mapping's "attachments", and their warnings
};

// `profile` was loaded by the runtime from `profile_text` (its JSON, for the stable and jaw marker
// names). Throws DataError naming the file when the model has no candidate bone or no skin;
// UsageError when an axis name is not one, or a landmark names no marker, no bone or node, a
// marker twice, or fewer than 3 pairs or pairs on one line.
SuggestResult suggest_mapping(const romface_gltf::GltfModel& model, const romface_profile* profile,
                              const std::string& profile_text, const std::string& profile_path,
                              const SuggestOptions& options);

// The profile's rest markers registered onto the model as suggest_mapping registers them (its
// step 1 alone; SuggestResult::registered: model space, the profile's marker order), for
// `mapping check`'s advice on markers far from their bone's skin. Throws as suggest_mapping does.
std::vector<glm::dvec3> register_profile_markers(const romface_gltf::GltfModel& model,
                                                 const romface_profile* profile,
                                                 const SuggestOptions& options);
// The same, with the registration's account: the SuggestResult's registered, scale, fit_rms,
// fit_rotation_deg, fit_iterations, axes, landmark_count, landmarks_by_name and landmark_rms.
SuggestResult register_profile(const romface_gltf::GltfModel& model, const romface_profile* profile,
                               const SuggestOptions& options);
// How the registration went, for a summary or a _comment: "by the skin fit (9 iterations)",
// "by 3 landmarks (2.1 mm RMS at them)", "by the nose tip only".
std::string registration_text(const SuggestResult& result, const SuggestOptions& options);

// The profile JSON's stable markers (stabilisation.markers; `text` validated by the runtime).
std::vector<std::string> profile_stable_markers(const std::string& text, const std::string& path);

}  // namespace romface::pipeline
