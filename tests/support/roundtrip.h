// Issue 25's round trip through the bundled MakeHuman head: the measurement a retarget method is
// judged by. Virtual markers ride the head's own skin (linear blend skinning with its own weights)
// under a known animation; a profile is built from a ROM take of them with the tools' profile
// building; the performance is cleaned as `bake` cleans a take and solved through the runtime
// with the bundled mapping; the solved poses are compared with the true ones on the skin and per
// bone. Everything is deterministic (fixed seeds, no threads).
//
//   romface_roundtrip::RoundTripOptions options;          // rom, 0.05 mm noise, seed 25
//   options.method = ROMFACE_METHOD_ROM;
//   const romface_roundtrip::RoundTripResult result = romface_roundtrip::run_round_trip(options);
//   result.skin_rms_mm, result.bones_rms_pct, result.limit_violations, ...
//
// Steps (run_round_trip):
//  a. load the GLB (skin, joints, inverse binds, rest pose), the mapping and the bundled profile;
//  b. register the bundled profile's rest markers onto the skin as `mapping suggest` does
//     (register_profile_markers), attach each to the nearest point of the nearest skin triangle
//     (weights: the three vertices' blended by the barycentric coordinates, the 8 largest kept and
//     renormalised);
//  c. two takes at rate_hz: the performance (every driven channel a smooth sum of sines at once,
//     each side reaching a random 0.2-0.9 of its range, the mapping's contacts kept as the runtime
//     resolves them, so the truth is a pose the mapping allows; rest at both ends) and the ROM
//     take (rest, then each driven bone alone to each limit and back: each axis, each side, a
//     raised cosine; contacts not kept: the skin points do not collide, the take is for ranges);
//  d. virtual capture: the skin points under each pose, model -> capture by inverting the
//     mapping's capture_to_model (axes; scale, or the profile's metres per unit), head transform
//     identity, Gaussian noise (noise_mm per coordinate, seed), names as the profile's;
//  e. a profile from the ROM take with tools' ProfileBuilder and the bundled profile's cleaning
//     block (gap fill, 10 Hz order 4 adaptive low-pass, stabilisation by its stable markers, jaw
//     removal from its lower-lip markers, rest frames 0..29), range `range` (minmax by default);
//  f. the performance cleaned with that profile (clean_take_like_profile, as `bake` does), solved
//     frame by frame as ROMFACE_FRAME_CLEANED by a solver of romface_default_solver_desc() with
//     `method` (as `bake --method` does), on the rig of the GLB's skeleton (RuntimeSkeleton), the
//     mapping (after edit_mapping) and the ROM-take profile;
//  g. the metrics below. The face's skin: every vertex with a weight on a driven bone.
// On the bundled data, the stable marker NoseHead is weighted 0.47 to the driven levator06 bones:
// it moves 0.85 mm, and the stabilisation takes part of the nose's motion for the head's
// (stabilise = false, or stable_markers without it, measures without that).
// Throws std::runtime_error naming the file or step when something cannot be done.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <nlohmann/json.hpp>

#include "romface/romface.h"
#include "clean.h"
#include "take.h"

namespace romface_roundtrip {

// Where a marker sits on the head's skin (step b).
struct SkinAttachment {
  std::string marker;              // profile marker name
  glm::dvec3 registered{0.0};      // the registered rest marker, model space (metres)
  glm::dvec3 rest{0.0};            // the skin point at rest, model space (metres)
  double distance = 0.0;           // metres, registered marker to its skin point
  std::vector<int> joints;         // skin joint indices, strongest first (at most 8)
  std::vector<double> weights;     // their weights, sum 1
  std::vector<std::string> bones;  // the joints' names
};

// What the mapping hook sees: the head's joints and the markers' skin points.
struct RoundTripScene {
  std::vector<std::string> joint_names;     // skin order (the runtime skeleton's bone order)
  std::vector<SkinAttachment> attachments;  // the bundled profile's marker order
  double fit_rms_m = 0.0;                   // the registration's RMS (markers to the skin)
};

// A driven channel: a position axis of a position-driven bone (limit space "local": the offset of
// the local translation from rest, parent axes, metres) or a rotation channel (degrees about its
// parent-space axis through the bone's pivot).
struct ChannelSpec {
  std::string bone;
  int joint = -1;
  bool rotation = false;
  int axis = 0;  // position: 0..2; rotation: the channel's index in the bone's list
  glm::dvec3 rotation_axis{1.0, 0.0, 0.0};  // rotation: unit, parent space
  double min = 0.0, max = 0.0;              // metres or degrees, around rest (0)
  std::string label() const;                // "oris07.L tx", "jaw r0" (rotation channel 0)
};

struct ChannelError {
  ChannelSpec spec;
  double rms_pct = 0.0;       // solved - true, % of max - min, RMS over frames
  double p99_pct = 0.0;       // 99th percentile of |solved - true|, % of range
  double correlation = 0.0;   // Pearson of solved against true over frames (0 if either is flat)
  double true_rms_pct = 0.0;  // the true motion's RMS from rest, % of range (for scale)
};

struct BoneError {
  std::string bone;
  double rms_pct = 0.0;  // over its channels and frames
  double p99_pct = 0.0;
  double correlation = 0.0;      // mean over its channels
  std::vector<size_t> channels;  // indices into RoundTripResult::channels
  size_t limit_violations = 0;   // frames x channels outside [min, max] by more than 1e-5 range
};

// An edit_mapping hook: the mapping's "attachments" block (docs/formats.md, issue 25
// item 1) with the scene's skin points, exactly where the virtual markers ride: per marker its rest
// position (model space, metres), its weights by bone name and its distance from the registered
// marker; fit_rms the scene's. Replaces any "attachments" block. For the whole-face solve:
//   options.method = ROMFACE_METHOD_SOLVE;
//   options.edit_mapping = romface_roundtrip::add_skin_attachments;
void add_skin_attachments(nlohmann::json& mapping, const RoundTripScene& scene);

// Corrupting the performance's raw virtual capture before it is cleaned (robustness).
void swap_markers(romface::tools::Take& take, const std::string& a, const std::string& b,
                  size_t first_frame, size_t frame_count);
void offset_marker(romface::tools::Take& take, const std::string& marker, const glm::dvec3& offset,
                   size_t first_frame, size_t frame_count);  // offset in capture units (mm)

struct RoundTripOptions {
  romface_method method = ROMFACE_METHOD_ROM;
  double noise_mm = 0.05;  // Gaussian, per coordinate, both takes
  uint32_t seed = 25;
  double rate_hz = 60.0;
  double performance_seconds = 20.0;
  double rest_seconds = 0.5;  // rest at the start (ROM take: frames 0..29 at 60 Hz) and end
  double rom_excursion_seconds = 0.8;  // one limit and back
  romface::tools::RangeChoice range;   // the profile's range choice (minmax, `romface profile`'s)
  bool stabilise = true;               // the bundled profile's stabilisation (false: none)
  std::vector<std::string> stable_markers;  // with stabilise: these instead of the bundled ones
  bool attach_to_vertex = false;            // the nearest vertex instead of the nearest skin point
  std::string sample_data_dir;              // samples/data
  // Applied to the mapping's JSON before the rig is made (e.g. to add "attachments").
  std::function<void(nlohmann::json& mapping, const RoundTripScene& scene)> edit_mapping;
  // Applied to the performance's raw virtual capture (capture units) before it is cleaned.
  std::function<void(romface::tools::Take& performance)> corrupt_performance;
  // Applied to the cleaned performance (prepared capture units) the solver reads: a wrong marker
  // as the solver meets it, not smeared by the low-pass.
  std::function<void(romface::tools::Take& performance)> corrupt_cleaned;
};

struct RoundTripResult {
  RoundTripScene scene;
  std::vector<ChannelSpec> specs;  // every driven channel, the mapping's order

  // (i) the face's skin: every vertex with weight on a driven bone, every performance frame.
  size_t face_vertex_count = 0;
  double skin_rms_mm = 0.0, skin_p99_mm = 0.0;  // solved pose against the true pose
  double skin_true_motion_rms_mm = 0.0;         // the true pose against rest
  // (ii) per driven channel and bone, and over all channels.
  std::vector<ChannelError> channels;
  std::vector<BoneError> bones;
  double bones_rms_pct = 0.0, bones_p99_pct = 0.0;
  // (iii) channels outside their limits, summed over frames (tolerance 1e-5 of the range).
  size_t limit_violations = 0;
  // (iv) the performance's solve: time inside romface_solve and the fit's cost evaluations.
  double solve_us_per_frame = 0.0, fit_evaluations_per_frame = 0.0;

  // Per frame x channel (specs order), the performance's true and solved values.
  size_t frames = 0;
  std::vector<double> truth, solved;

  // The harness's own checks.
  double rest_lbs_error_m = 0.0;       // max |LBS(rest) - skin point rest|
  double lbs_vs_poser_error_m = 0.0;   // max |harness LBS - SkeletonPoser skinning| of vertices
  double rom_reach_min = 0.0;          // the least share of a channel's limit the ROM take reaches
  double profile_rest_error_mm = 0.0;  // max |built profile's rest - noiseless virtual rest|
  // The bundled profile's stable markers, each one's largest motion from rest over both takes.
  std::vector<std::pair<std::string, double>> stable_motion_mm;
  size_t performance_contact_shortfall = 0;  // true frames where a contact stays violated
  std::vector<std::string> profile_warnings;
  nlohmann::ordered_json profile;  // the profile built from the ROM take
};

RoundTripResult run_round_trip(const RoundTripOptions& options);

// The result as a table (per channel, per bone, all-bone figures, skin), for the bench.
std::string format_result(const RoundTripResult& result, const std::string& method_name);

}  // namespace romface_roundtrip
