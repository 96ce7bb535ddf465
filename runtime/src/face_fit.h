// The whole-face fit ("method": "solve", docs/method.md section 4.9): every driven bone fitted at
// once to the markers attached to the character's skin (the mapping's "attachments").
//
// Per attached marker, its prepared displacement from rest is carried into model axes and scaled
// per axis and side so that the actor's range (the profile) maps onto the range its skin point
// sweeps on the character (each driven bone alone through its limits, computed here once): the
// marker's target. Markers the profile lists as the jaw's children carry jaw-removed displacements:
// their targets ride the jaw as the profile measured it. Each frame a bounded Levenberg-Marquardt
// with an active set minimises
//     sum_k  c^2/2 |r_k|^2 / (c^2 + |r_k|^2)     r_k = p_k(x) - H t_k(x)    (Geman-McClure: robust)
//   + sum_p  prior w_p a_p L^2 ((x_p - rom_p) / range_p)^2                  (pull toward rom)
// over the bones' limit-space offsets and rotation-channel angles x (and, when the profile
// stabilises, a small rigid head correction H), each inside its limits by construction; p_k is the
// skin point under the pose (linear blend skinning of its weights), rom_p what `rom` gives, L the
// parameters' typical skin sweep, a_p larger for a parameter the markers barely see, w_p smaller
// for a bone whose own marker is rejected (its prior becomes the last fit). A label swap is read
// back. Warm-started, at most FaceFitSettings::iterations evaluations, fewer once a step gains
// less than a capture's noise could show. docs/method.md 4.9.
// All memory lives in the solver's block: nothing is allocated while solving.
#pragma once

#include <cstddef>
#include <cstdint>

#include "romface/romface.h"

struct romface_rig;

namespace romface {

struct FaceFit;

struct FaceFitSettings {
  float prior = 0.001f;       // weight of the pull toward rom (per parameter, of L^2)
  float robust_scale = 0.0f;  // c, model units; 0: 2 capture mm in model units
  uint32_t iterations = 8;    // cost evaluations per frame, at most
};

struct FaceFitResult {
  float rms;            // model units: the attached markers' RMS distance from their targets
  uint32_t iterations;  // cost evaluations made
  uint32_t clamped;     // bones with a parameter held at a limit by the fit
};

// Bytes the fit needs in the solver's block (0: the rig has no attachments).
size_t face_fit_bytes(const romface_rig* rig);
// Lays the fit out in `block` (face_fit_bytes(rig) bytes, 64-byte aligned, zeroed) and
// precomputes what it needs from the rig (rest transforms, sweeps). Never fails.
FaceFit* face_fit_init(void* block, const romface_rig* rig, const FaceFitSettings& settings);
// Forget the previous frame (the next fit starts from rom).
void face_fit_reset(FaceFit* fit);
void face_fit_set_prior(FaceFit* fit, float prior);
float face_fit_prior(const FaceFit* fit);

// What a marker's value is this frame, for the fit (FaceFitFrame::measured).
enum FitSample : uint8_t {
  FIT_STAND_IN = 0,  // the solver's hold or ease of a missing marker: left out (rom's hold and
                     // ease of it reach the fit through rom's pose, the prior)
  FIT_SAMPLE = 1,    // a sample
  FIT_OUTLIER = 2,   // a stand-in too, for a sample beyond the outlier gate (in `sample`): left
                     // out, unless it is a label swap the fit reads back
  FIT_BLENDING = 3,  // a stand-in blending back to a marker come back: its sample (in `sample`)
                     // is fitted; `sample_weight` (0 to 1), its share in rom's input, says how
                     // far rom's value is to be trusted
};

// One frame's input. `frame`: the prepared markers (capture units, rig order; NaN = missing:
// left out). `measured` (per rig marker, NULL: all samples): FitSample. `sample` (3 per rig
// marker) and `sample_weight` (1 per rig marker): see FitSample. `rom_offset` (3 per driven bone,
// limit space) and `rom_angle` (3 per driven bone, radians): what rom gave this frame (the prior
// and, on a first frame, the start).
struct FaceFitFrame {
  const float* frame;
  const uint8_t* measured;
  const float* sample;
  const float* sample_weight;
  const float* rom_offset;
  const float* rom_angle;
};

// One frame. `active[d]`: driven bone d is fitted (its method is solve); the others keep their
// poses. `poses`: every bone's local pose from the per-bone pass, overwritten for the fitted
// bones. `status` gets ROMFACE_BONE_CLAMPED for a fitted bone held at a limit (cleared
// otherwise). `offsets_out` (3 per driven bone) gets the fitted bones' limit-space offsets.
FaceFitResult face_fit_solve(FaceFit* fit, const FaceFitFrame& in, const uint8_t* active,
                             romface_transform* poses, uint32_t* status, float* offsets_out);

// The model transforms of the last fit (3x3 column-major linear and translation, float) of every
// bone, for the contacts that follow.
void face_fit_model_transforms(const FaceFit* fit, float* model_linear, float* model_t);

}  // namespace romface
