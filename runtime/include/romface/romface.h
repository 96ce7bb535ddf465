/*
 * romface.h - drive bone-based faces from optical facial motion capture.
 *
 * romface turns marker frames (live from a capture system, or baked) into clamped local bone
 * poses in parent space, by range-of-motion (ROM) matching: every marker's capture range (its
 * performance profile) is matched to the range of motion of the bone it drives (the mapping).
 *
 * ---------------------------------------------------------------------------------------------
 * LIFECYCLE AND OWNERSHIP
 *
 *   romface_profile  performance profile (JSON, written by the `romface profile` tool): per marker
 *                    rest position and min/max per axis, the stable (head-rigid) markers and
 *                    their reference positions, the jaw/lower-lip hierarchy settings.
 *   romface_mapping  designer's mapping (JSON): which markers drive which bone, how, within which
 *                    limits.
 *   romface_rig      profile + mapping bound to the engine's skeleton. Copies what it needs: the
 *                    profile and the mapping may be destroyed once the rig exists. Immutable;
 *                    one rig may be shared by any number of solvers on any threads.
 *   romface_solver   per-character state (dropout hold, smoothing, last stabilisation). Not
 *                    thread-safe: use one solver per thread (or lock it yourself). The rig must
 *                    outlive its solvers.
 *   romface_take     a baked take (binary .take file): marker frames to play back.
 *
 *   Every object is created by a *_create or *_load_* call and freed by its *_destroy call
 *   (NULL is accepted and ignored). Each object makes exactly one allocation through the
 *   allocator you pass (or malloc/free), sized when it is created. romface_solve() never
 *   allocates, never locks and never calls the OS. JSON parsing uses the C++ heap for its
 *   temporary document only.
 *
 * ERRORS
 *   Every fallible call returns a romface_result. ROMFACE_OK (0) is success. On failure the
 *   optional romface_error you pass (may be NULL) receives the code, the location (file, line,
 *   column, JSON path) and a message naming the culprit, e.g.
 *     mapping.json: bones[3].markers[0]: marker "FaceRobot_LEyebrowMidd" is not in the profile
 *     (did you mean "FaceRobot_LEyebrowMid"?)
 *   Bad data is never an abort and never an exception. Misuse (a NULL object where the docs say
 *   it must not be NULL) returns ROMFACE_ERROR_INVALID_ARGUMENT.
 *   JSON text (profiles, mappings, their checks) is strict JSON with arrays and objects nested at
 *   most 1000 levels (a mapping needs 5): deeper is ROMFACE_ERROR_JSON_SYNTAX at the line and
 *   column of the bracket that opens level 1001, with an empty path, e.g.
 *     mapping.json:1:1001: arrays and objects nested deeper than 1000 levels
 *   Parsing is linear in the text's size and never recurses, whatever the nesting.
 *
 * UNITS AND SPACES
 *   Marker positions are in the profile's capture units (usually millimetres), in the capture's
 *   axes. Bone poses are in the model's units (usually metres), local to the parent bone.
 *   Rotations are unit quaternions (x, y, z, w). Angles in files and descs are degrees.
 *   The mapping's `capture_to_model` block converts capture axes and units to model ones.
 *
 * WHAT IT DOES NOT DO
 *   No file formats of capture systems (TRC reading lives in the editor tools), no glTF, no
 *   rendering, no threads, no skinning. Skeleton and poses are plain arrays you own.
 *
 * A MINIMAL FRAME LOOP (error handling shortened)
 *
 *   romface_profile* profile; romface_mapping* mapping; romface_rig* rig; romface_solver* solver;
 *   romface_error err;
 *   if (romface_profile_load_file("actor.profile.json", NULL, &profile, &err) != ROMFACE_OK)
 *     { fprintf(stderr, "%s\n", err.message); return 1; }
 *   romface_mapping_load_file("face.mapping.json", NULL, &mapping, &err);
 *   romface_skeleton_desc skel = { bone_count, bone_names, parent_indices, rest_locals };
 *   romface_rig_create(profile, mapping, &skel, NULL, &rig, &err);
 *   romface_solver_create(rig, NULL, &solver, &err);
 *   for (;;) {
 *     romface_frame frame = { markers_xyz, romface_rig_marker_count(rig), time_seconds, 0 };
 *     romface_solve(solver, &frame, poses, bone_count);     // poses[i] = local TRS of bone i
 *   }
 *
 * THREADING
 *   Loading, rig creation and solver creation are re-entrant (no global state). Profiles,
 *   mappings and rigs are read-only once created: any number of threads may use one at once
 *   (romface_profile_prepare_frame on one profile from many threads, as the tools do). A solver
 *   must not be used by two threads at once.
 * ---------------------------------------------------------------------------------------------
 */
#ifndef ROMFACE_ROMFACE_H
#define ROMFACE_ROMFACE_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Every declaration below is part of the public ABI (the library hides everything else). */
#if defined(__GNUC__) || defined(__clang__)
#pragma GCC visibility push(default)
#endif

#define ROMFACE_VERSION_MAJOR 0
#define ROMFACE_VERSION_MINOR 1
#define ROMFACE_VERSION_PATCH 0

/* Version of the library you linked, as (major << 16) | (minor << 8) | patch. */
uint32_t romface_version(void);

/* ===========================================================================================
 * Results and errors
 * =========================================================================================== */

/* One list generates the enum and romface_result_string(). Codes are stable: new ones are only
 * appended. */
#define ROMFACE_RESULT_LIST(X)                                                            \
  X(ROMFACE_OK, 0, "ok")                                                                  \
  X(ROMFACE_ERROR_INVALID_ARGUMENT, 1, "invalid argument")                                \
  X(ROMFACE_ERROR_OUT_OF_MEMORY, 2, "out of memory")                                      \
  X(ROMFACE_ERROR_IO, 3, "file could not be read or written")                             \
  X(ROMFACE_ERROR_JSON_SYNTAX, 4, "JSON syntax error")                                    \
  X(ROMFACE_ERROR_WRONG_FORMAT, 5, "not a file of the expected format")                   \
  X(ROMFACE_ERROR_UNSUPPORTED_VERSION, 6, "unsupported format version")                   \
  X(ROMFACE_ERROR_MISSING_FIELD, 7, "required field missing")                             \
  X(ROMFACE_ERROR_WRONG_TYPE, 8, "field has the wrong type")                              \
  X(ROMFACE_ERROR_INVALID_VALUE, 9, "invalid value")                                      \
  X(ROMFACE_ERROR_NOT_FINITE, 10, "value is NaN or infinite")                             \
  X(ROMFACE_ERROR_MIN_GREATER_THAN_MAX, 11, "minimum greater than maximum")               \
  X(ROMFACE_ERROR_DUPLICATE_NAME, 12, "duplicate name")                                   \
  X(ROMFACE_ERROR_UNKNOWN_MARKER, 13, "unknown marker")                                   \
  X(ROMFACE_ERROR_UNKNOWN_BONE, 14, "unknown bone")                                       \
  X(ROMFACE_ERROR_BONE_DRIVEN_TWICE, 15, "bone driven twice")                             \
  X(ROMFACE_ERROR_REST_OUTSIDE_LIMITS, 16, "rest pose outside the limits")                \
  X(ROMFACE_ERROR_INVALID_SKELETON, 17, "invalid skeleton")                               \
  X(ROMFACE_ERROR_CORRUPT_DATA, 18, "corrupt data (bad checksum or inconsistent sizes)")  \
  X(ROMFACE_ERROR_TRUNCATED, 19, "data truncated")                                        \
  X(ROMFACE_ERROR_BUFFER_TOO_SMALL, 20, "output buffer too small")                        \
  X(ROMFACE_ERROR_MARKER_COUNT_MISMATCH, 21, "frame marker count does not match the rig") \
  X(ROMFACE_ERROR_DEGENERATE, 22, "degenerate geometry (too few or collinear points)")

typedef enum romface_result {
#define ROMFACE_X_ENUM_(name, value, text) name = value,
  ROMFACE_RESULT_LIST(ROMFACE_X_ENUM_)
#undef ROMFACE_X_ENUM_
      ROMFACE_RESULT_COUNT_
} romface_result;

/* A short static English description of the code ("unknown marker"). Never NULL. */
const char* romface_result_string(romface_result result);

/* Filled by every fallible call that takes one. Zero-initialise it or not: every field is
 * written on failure; on success only `code` is set (to ROMFACE_OK) and `message` emptied. */
typedef struct romface_error {
  romface_result code;
  int line;          /* 1-based line in the source text, 0 when not known or not text */
  int column;        /* 1-based column, 0 when not known */
  char path[192];    /* JSON path of the culprit ("bones[3].limits.min[1]"), or "" */
  char message[512]; /* full message: "<file>: <path>: <what is wrong, naming the culprit>" */
} romface_error;

/* ===========================================================================================
 * Allocation hooks (optional, per instance; all-zero means malloc/free)
 * =========================================================================================== */
typedef struct romface_allocator {
  /* Return `size` bytes aligned to `alignment` (a power of two <= 64), or NULL. */
  void* (*allocate)(size_t size, size_t alignment, void* user_data);
  /* Free a block returned by `allocate`. `ptr` is never NULL. */
  void (*deallocate)(void* ptr, void* user_data);
  void* user_data;
} romface_allocator;

/* Options for every *_load_* call. Zero-initialise; every field is optional. */
typedef struct romface_load_desc {
  romface_allocator allocator;
  /* Name used in messages for *_load_memory (e.g. "mapping.json"). Default "<memory>". For
   * *_load_file the path is used. */
  const char* source_name;
} romface_load_desc;

/* ===========================================================================================
 * Performance profile
 * =========================================================================================== */
typedef struct romface_profile romface_profile;

/* Load a profile (format "romface.profile", version 1; see docs/formats.md and the JSON Schema
 * installed in share/romface/schema). A top-level "$schema" (the schema an editor checks the file
 * by) is ignored, in profiles and mappings alike; it must be a string (else
 * ROMFACE_ERROR_WRONG_TYPE). `desc` and `error` may be NULL. On success *out_profile owns a new
 * profile; on failure it is set to NULL. */
romface_result romface_profile_load_file(const char* path, const romface_load_desc* desc,
                                         romface_profile** out_profile, romface_error* error);
romface_result romface_profile_load_memory(const void* json, size_t size,
                                           const romface_load_desc* desc,
                                           romface_profile** out_profile, romface_error* error);
void romface_profile_destroy(romface_profile* profile);

size_t romface_profile_marker_count(const romface_profile* profile);
/* Name of marker `index`, owned by the profile; NULL if out of range. */
const char* romface_profile_marker_name(const romface_profile* profile, size_t index);
/* Index of the marker called `name`, or -1. */
int32_t romface_profile_marker_index(const romface_profile* profile, const char* name);
/* Rest, min and max of marker `index` (capture units). Any out pointer may be NULL. Returns
 * ROMFACE_ERROR_INVALID_ARGUMENT if index is out of range. */
romface_result romface_profile_marker_range(const romface_profile* profile, size_t index,
                                            float out_rest[3], float out_min[3], float out_max[3]);
/* Capture units as written in the file ("mm", "cm" or "m") and metres per unit (0.001 for mm). */
const char* romface_profile_units(const romface_profile* profile);
double romface_profile_metres_per_unit(const romface_profile* profile);
/* Capture rate the profile was built at, in Hz (0 if the file did not say). */
double romface_profile_rate_hz(const romface_profile* profile);
/* Number of stable (head-rigid) markers used for head stabilisation; 0 if none. */
size_t romface_profile_stable_marker_count(const romface_profile* profile);

/* ===========================================================================================
 * Mapping
 * =========================================================================================== */
typedef struct romface_mapping romface_mapping;

/* How a bone follows its markers. docs/method.md section 4.3 (rotations: 4.6). */
typedef enum romface_method {
  ROMFACE_METHOD_DEFAULT = 0,      /* in solver descs: use the mapping's method per bone */
  ROMFACE_METHOD_ROM = 1,          /* rest-anchored ROM: min->min, rest->rest, max->max */
  ROMFACE_METHOD_ROM_THESIS = 2,   /* the thesis' percentage formula (rest not anchored) */
  ROMFACE_METHOD_DISPLACEMENT = 3, /* bone_rest + gain * scale * (marker - marker_rest) */
  ROMFACE_METHOD_DIRECT = 4,       /* marker position converted to the model is the target */
  ROMFACE_METHOD_SOLVE = 5,        /* every such bone fitted at once to the markers attached to
                                      the skin (the mapping's "attachments"), pulled toward its
                                      ROM pose: docs/method.md section 4.9 */
  ROMFACE_METHOD_COUNT_
} romface_method;

/* "rom", "rom_thesis", "displacement", "direct", "solve" ("default" for ROMFACE_METHOD_DEFAULT). */
const char* romface_method_name(romface_method method);
/* Parse a method name; returns ROMFACE_METHOD_COUNT_ if unknown. */
romface_method romface_method_from_name(const char* name);

/* Load a mapping (format "romface.mapping", version 1; docs/formats.md, and its JSON Schema
 * beside this header; "$schema" as for profiles). Names of bones and markers are checked
 * against the skeleton and the profile when the rig is created; everything else here.
 *
 * CONTACT CONSTRAINTS (the mapping's optional "constraints" array, docs/formats.md)
 *   {"type": "contact", "upper": BONE, "lower": BONE, "axis": "+y", "gap": 0.0, "weight": 0.5}
 *   keeps, in model space (the skeleton roots' space, where model-space limits live) and along the
 *   signed axis, the upper bone's position at least `gap` (model units, >= 0, default 0) above the
 *   lower bone's: lips that never cross. Each frame, after every bone is mapped, clamped and
 *   smoothed, a violated contact moves the upper bone up by `weight` (0..1, default 0.5) of the
 *   violation and the lower bone down by the rest, each within its own limits: when one bone
 *   reaches a limit the other takes what is left. A bone moves by the smallest change of its
 *   limit-space offset that gives its share: along the axis, or, where a limit stops one of the
 *   offset's components (a lip clamped pressed back under a tilted head or turned jaw), with the
 *   others, so a bone clamped in the crossing direction moves back from its limit. A contact is
 *   thus resolved whenever some pose inside both bones' limits resolves it; when none does, each
 *   bone ends at the point of its limits farthest along the axis and the contact stays short by the
 *   rest (limits win). Contacts are resolved once each, in array order. Both bones are flagged
 *   ROMFACE_BONE_CONSTRAINED. Both must be position-driven entries of the mapping (drive "position"
 *   or "both": a rotation-only bone such as a jaw is refused, ROMFACE_ERROR_INVALID_VALUE).
 *   romface_rig_create also refuses (ROMFACE_ERROR_INVALID_VALUE) a contact bone that is an
 *   ancestor of the other contact bone, of another contact's bone or of a bone with model-space
 *   limits, whose targets a later correction would displace.
 *
 * ATTACHMENTS (the mapping's optional "attachments" object, docs/formats.md; written by
 * `romface mapping attach` and `romface mapping suggest`)
 *   {"fit_rms": 0.0012, "markers": [{"marker": M, "position": [x, y, z],
 *                                    "weights": {BONE: w, ...}, "distance": 0.0008}, ...]}
 *   says where each capture marker sits on the character's skin at rest: `position`, the skin
 *   point's rest position in model space (the skeleton roots' space, as model-space limits and
 *   contacts), model units; `weights`, the skin weights of that point (the skinning's own): 1 to 8
 *   skeleton bones, driven or not, each weight > 0 and <= 1, normalised here to sum 1 (kept in
 *   bone-name order); `distance` (>= 0, default 0), how far the registered marker was from that
 *   point, and `fit_rms` (>= 0, default 0), the registration's RMS, both model units. "markers"
 *   has at least 1 entry and names each marker once (ROMFACE_ERROR_DUPLICATE_NAME, naming the
 *   other entry); an empty "weights" or one of more than 8 bones is ROMFACE_ERROR_INVALID_VALUE
 *   at "attachments.markers[i].weights", a bad weight at "attachments.markers[i].weights.BONE".
 *   romface_rig_create refuses a marker not in the profile (ROMFACE_ERROR_UNKNOWN_MARKER, path
 *   "attachments.markers[i].marker") and a weight's bone not in the skeleton
 *   (ROMFACE_ERROR_UNKNOWN_BONE, "attachments.markers[i].weights.BONE"), with a suggestion; the
 *   checkers list every such problem. The per-bone methods ignore the block: it is for the
 *   whole-face solve, which fits the bones to these skin points.
 *
 * METHOD "solve" (the mapping's "method", a bone's, or romface_solver_desc.method /
 * romface_solver_set_method: ROMFACE_METHOD_SOLVE; docs/method.md section 4.9)
 *   fits every bone whose method is solve at once to the attached markers' targets, each bone
 *   inside its limits, pulled toward its rom pose; bones with another method keep theirs. A
 *   missing marker is left out of the fit while the solver holds, eases or blends it back in
 *   (romface_solver_desc.hold_seconds): those substitutes reach it only through the rom pose of
 *   the bones that marker drives. It needs the attachments: romface_solver_create and
 *   romface_solver_set_method refuse it without (ROMFACE_ERROR_INVALID_VALUE). Its settings, the
 *   optional "solve" object:
 *   {"prior": 0.001, "robust_scale": 0.002, "iterations": 8}: prior (>= 0) the pull toward rom,
 *   robust_scale (> 0, model units; default 2 capture mm) the distance beyond which a marker
 *   counts as wrong, iterations (1..64) the most cost evaluations per frame (the fit stops
 *   sooner once a step gains less than 0.001 robust_scale^2 per present marker, below what the
 *   capture's noise lets one see); each out of range is ROMFACE_ERROR_INVALID_VALUE at
 *   "solve.<key>". A bone entry's "prior" (>= 0) is that bone's pull instead of "solve.prior" (a
 *   negative one: ROMFACE_ERROR_INVALID_VALUE at "bones[i].prior");
 *   romface_solver_set_solve_prior changes the others. */
romface_result romface_mapping_load_file(const char* path, const romface_load_desc* desc,
                                         romface_mapping** out_mapping, romface_error* error);
romface_result romface_mapping_load_memory(const void* json, size_t size,
                                           const romface_load_desc* desc,
                                           romface_mapping** out_mapping, romface_error* error);
void romface_mapping_destroy(romface_mapping* mapping);
/* Number of bone entries in the mapping, and the bone name of entry `index` (owned). */
size_t romface_mapping_bone_count(const romface_mapping* mapping);
const char* romface_mapping_bone_name(const romface_mapping* mapping, size_t index);

/* ===========================================================================================
 * Rig: profile + mapping bound to the engine's skeleton
 * =========================================================================================== */

/* A local transform: translation, then rotation (unit quaternion x, y, z, w), then scale, as in
 * glTF: local_matrix = T * R * S. */
typedef struct romface_transform {
  float translation[3];
  float rotation[4];
  float scale[3];
} romface_transform;

/* The engine's skeleton. Bones may come in any order (a child before its parent is fine);
 * parents[i] is the index of bone i's parent or -1 for a root. Cycles are an error. */
typedef struct romface_skeleton_desc {
  size_t bone_count;
  const char* const* bone_names;      /* bone_count unique, non-empty names */
  const int32_t* parents;             /* bone_count entries */
  const romface_transform* rest_pose; /* bone_count local rest transforms (parent space) */
} romface_skeleton_desc;

typedef struct romface_rig_desc {
  romface_allocator allocator; /* zero: malloc/free */
} romface_rig_desc;

typedef struct romface_rig romface_rig;

/* Bind `profile` and `mapping` to `skeleton`. Checks every bone and marker name (with a "did you
 * mean" suggestion), that no bone is driven twice, and that every driven bone's rest pose lies
 * within its limits. `desc` and `error` may be NULL. */
romface_result romface_rig_create(const romface_profile* profile, const romface_mapping* mapping,
                                  const romface_skeleton_desc* skeleton,
                                  const romface_rig_desc* desc, romface_rig** out_rig,
                                  romface_error* error);
void romface_rig_destroy(romface_rig* rig);

/* Markers the rig expects in every frame, in this order (the profile's order). */
size_t romface_rig_marker_count(const romface_rig* rig);
const char* romface_rig_marker_name(const romface_rig* rig, size_t index);
int32_t romface_rig_marker_index(const romface_rig* rig, const char* name); /* -1 if unknown */
/* Bones of the skeleton, in the skeleton desc's order (poses come out in this order). */
size_t romface_rig_bone_count(const romface_rig* rig);
const char* romface_rig_bone_name(const romface_rig* rig, size_t index);
int32_t romface_rig_bone_index(const romface_rig* rig, const char* name); /* -1 if unknown */
int32_t romface_rig_bone_parent(const romface_rig* rig, size_t index);    /* -1 for roots */
/* Non-zero if skeleton bone `index` is driven by the mapping. */
int romface_rig_bone_is_driven(const romface_rig* rig, size_t index);
/* Bytes of memory the rig holds (its single allocation). */
size_t romface_rig_memory_size(const romface_rig* rig);

/* ===========================================================================================
 * Checking: every problem of a file at once
 * ===========================================================================================
 * The loaders and romface_rig_create stop at the first problem. The check calls below run the
 * very same rules (one walk: the loaders are these walks with a stop-at-first sink) and hand
 * every problem to your callback, with the code, JSON path and message the loader would report
 * for it. After a problem the walk abandons the element it was in (one top-level field, one
 * unknown key, one field of a bone entry or of a rotation channel, one marker of a profile, one
 * constraint, ...) and goes on with the next, so an editor can list everything wrong with a
 * file in one pass. A bone entry with any failed field is refused; what depends on an abandoned
 * element is not reported again (a contact naming a bone whose entry was refused).
 * The first problem reported is always the one the loader stops at (same code and path).
 *
 *   static int print_problem(void* user, const romface_problem* p) {
 *     fprintf((FILE*)user, "%s\n", p->full_message);
 *     return 1;  // go on
 *   }
 *   romface_check_desc check = {0};
 *   check.source_name = "face.mapping.json";
 *   check.profile = profile;     // optional: marker names too
 *   check.skeleton = &skel;      // optional: bone names, rest poses within limits, contacts
 *   if (romface_mapping_check_memory(text, size, &check, print_problem, stderr) != ROMFACE_OK)
 *     ...;
 */

/* Severity of a problem. The library reports errors only (what a loader refuses); the other
 * values are there for tools that add their own advice through the same struct. */
typedef enum romface_severity {
  ROMFACE_SEVERITY_ERROR = 0,
  ROMFACE_SEVERITY_WARNING = 1,
  ROMFACE_SEVERITY_INFO = 2
} romface_severity;

/* One problem. Every string is owned by the library and valid only during the callback. */
typedef struct romface_problem {
  romface_result code;       /* what kind of problem; never ROMFACE_OK */
  romface_severity severity; /* ROMFACE_SEVERITY_ERROR */
  const char* source;        /* the source name ("face.mapping.json", "skeleton") */
  const char* path;          /* JSON path of the culprit ("bones[3].limits.min[1]"), or "" */
  const char* message;       /* what is wrong, naming the culprit, without source and path */
  const char* full_message;  /* the message as romface_error.message would carry it:
                                "<source>[:line[:column]]: <path>: <message>" */
  int line;                  /* 1-based line in the text (syntax errors), 0 when not known */
  int column;                /* 1-based column, 0 when not known */
} romface_problem;

/* Called once per problem, in the order the walk meets them. Return nonzero to go on, 0 to
 * stop the check there. */
typedef int (*romface_problem_fn)(void* user, const romface_problem* problem);

/* Options of the check calls. Zero-initialise; every field is optional. */
typedef struct romface_check_desc {
  /* Name used in messages. Default "<memory>". */
  const char* source_name;
  /* romface_mapping_check_memory only: with a profile, every marker name of the mapping is
   * checked against it (ROMFACE_ERROR_UNKNOWN_MARKER, with a suggestion); with a skeleton,
   * every bone name (ROMFACE_ERROR_UNKNOWN_BONE), every driven bone's rest pose against its
   * limits and the contacts' ancestry; with both, everything romface_rig_create checks. These
   * binding checks cover every bone entry and constraint that passed the mapping's own rules,
   * reported after the mapping's walk; then the bone and marker names of the refused entries
   * are checked too (the names they gave that were themselves valid). */
  const romface_profile* profile;
  const romface_skeleton_desc* skeleton;
} romface_check_desc;

/* Every problem of a mapping (JSON text), then, with desc->profile and/or desc->skeleton, of
 * binding it. `desc` and `fn` may be NULL (fn NULL: the problems are only counted, the walk
 * goes to the end). Returns ROMFACE_OK when there is no problem, else the code of the first
 * problem (without a profile or skeleton: the loader's result for this text), or
 * ROMFACE_ERROR_INVALID_ARGUMENT if json is NULL. An invalid skeleton is one problem (source
 * "skeleton", as romface_rig_create reports it) and ends the binding checks. Uses the C++ heap
 * for its temporaries only. */
romface_result romface_mapping_check_memory(const void* json, size_t size,
                                            const romface_check_desc* desc, romface_problem_fn fn,
                                            void* user);
/* The same for a performance profile (desc->profile and desc->skeleton are ignored). */
romface_result romface_profile_check_memory(const void* json, size_t size,
                                            const romface_check_desc* desc, romface_problem_fn fn,
                                            void* user);
/* Every problem of binding `mapping` to `skeleton` with `profile` (what romface_rig_create
 * refuses, all at once: every unknown bone and marker, every rest pose outside its limits,
 * every contact on an ancestor). Returns ROMFACE_OK when romface_rig_create would succeed
 * (memory permitting), else the code of the first problem, which is the one
 * romface_rig_create reports. */
romface_result romface_rig_check(const romface_profile* profile, const romface_mapping* mapping,
                                 const romface_skeleton_desc* skeleton, romface_problem_fn fn,
                                 void* user);

/* ===========================================================================================
 * Solver: per-character state, one per thread
 * =========================================================================================== */

/* One-Euro filter settings (Casiez et al. 2012), applied per bone channel after clamping, so
 * smoothed poses stay within the limits. */
typedef struct romface_smoothing_desc {
  int enabled;      /* 0: no smoothing */
  float min_cutoff; /* Hz; lower = smoother at rest. Default 1.5 */
  float beta;       /* speed coefficient; higher = less lag when moving fast. Default 0.5 */
  float d_cutoff;   /* Hz, cutoff of the derivative filter. Default 1.0 */
} romface_smoothing_desc;

/* Live ROM refinement (opt-in). An actor on stage may go past the range-of-motion take the
 * profile was built from; the ROM methods then clamp early. With refinement a marker's range
 * per axis widens online while the solver runs:
 *   - a new extreme counts once the marker has stayed beyond the current range for
 *     `confirm_seconds` (a rolling window): the range widens to the least extreme value of that
 *     run, so one bad frame (or a short burst) never widens it;
 *   - samples beyond the rest by more than (1 + gate) times the profile's range on that side are
 *     outliers (a swapped or ghost marker) and never count;
 *   - the range moves to the new extreme with time constant `blend_seconds`, so bones never jump;
 *   - it never narrows below the profile's range; romface_solver_reset (and time going back)
 *     forgets it.
 * Only the ROM methods (ROM, ROM_THESIS) use the widened range: a live value v beyond rest maps
 * as rest + (v - rest) * profile_range / live_range, so the live extreme reaches the bone's
 * limit. The state lives in the solver's one allocation (no allocation while solving). */
typedef struct romface_refine_desc {
  int enabled;           /* 0 (default): the profile's ranges as they are */
  float confirm_seconds; /* default 0.1 s */
  float gate;            /* default 1: a widening up to twice the profile's range counts */
  float blend_seconds;   /* default 0.5 s; 0 jumps to the new range at once */
} romface_refine_desc;

typedef struct romface_solver_desc {
  romface_allocator allocator;
  /* Method for every bone; ROMFACE_METHOD_DEFAULT uses the mapping's (per bone). */
  romface_method method;
  /* For frames flagged ROMFACE_FRAME_RAW: remove head motion by a least-squares rigid fit of the
   * profile's stable markers to their reference (the same code the tools use). */
  int stabilise;
  /* A missing marker holds its last valid position for `hold_seconds`, then eases to its rest
   * over `ease_seconds` (smoothstep). A marker that comes back blends in over `ease_seconds`.
   * (Method solve leaves a held, eased or blending marker out of its fit.) */
  float hold_seconds;
  float ease_seconds;
  /* Coordinates whose magnitude exceeds this (capture units) count as missing (some capture
   * systems write 1e30 or 9999999 for occluded markers). */
  float max_abs_coordinate;
  romface_smoothing_desc smoothing;
  romface_refine_desc refine;
  /* A marker farther outside the box of its profile's ranges (min to max per axis) than
   * outlier_gate times its largest range plus 5 mm is no face's motion (a ghost, a label swap,
   * a marker knocked off): it counts as missing this frame, held then eased like one, and in
   * romface_frame_info.outlier_markers; but two such markers each within the other's gate are a
   * label swap, read back (romface_frame_info.swapped_markers). Method solve may still read an
   * outlier as its swap partner's marker (docs/method.md 4.9). With live refinement the wider of
   * its gate and this one applies. 0 turns the check off. Default 0.5. */
  float outlier_gate;
} romface_solver_desc;

/* Defaults: method DEFAULT, stabilise 1, hold 0.25 s, ease 0.5 s, max_abs_coordinate 1e6,
 * smoothing disabled (min_cutoff 1.5 Hz, beta 0.5, d_cutoff 1.0 when enabled), refinement
 * disabled (confirm 0.1 s, gate 1, blend 0.5 s when enabled), outlier_gate 0.5. Zero is a real
 * value for several fields, so start from this rather than from a zeroed struct. */
romface_solver_desc romface_default_solver_desc(void);

typedef struct romface_solver romface_solver;

/* `desc` may be NULL (defaults). The solver keeps a pointer to `rig`: keep the rig alive. */
romface_result romface_solver_create(const romface_rig* rig, const romface_solver_desc* desc,
                                     romface_solver** out_solver, romface_error* error);
void romface_solver_destroy(romface_solver* solver);
/* Forget all history (held markers, filters, last stabilisation): the next frame is solved as
 * the first one. Call it when the playback time jumps (scrubbing, looping). */
void romface_solver_reset(romface_solver* solver);
/* Switch the method of every bone (ROMFACE_METHOD_DEFAULT: back to the mapping's). */
romface_result romface_solver_set_method(romface_solver* solver, romface_method method);
size_t romface_solver_memory_size(const romface_solver* solver);
/* Method solve (docs/method.md section 4.9): the weight of the pull toward each bone's ROM pose,
 * for this solver (the mapping's "solve.prior", default 0.001): larger holds the bones nearer
 * `rom`, smaller trusts the markers on the skin more. A bone with its own "prior" in the mapping
 * keeps it. Takes effect from the next frame.
 * ROMFACE_ERROR_INVALID_ARGUMENT for a NULL solver, ROMFACE_ERROR_INVALID_VALUE for a negative or
 * non-finite weight or a rig without attachments (nothing changes). */
romface_result romface_solver_set_solve_prior(romface_solver* solver, float prior);
/* The solve prior in use; 0 for a NULL solver or a rig without attachments. */
float romface_solver_solve_prior(const romface_solver* solver);
/* The range the solver maps marker `marker` (rig order) with, per axis, in prepared capture
 * space: the profile's, or wider with romface_solver_desc.refine. ROMFACE_ERROR_INVALID_ARGUMENT
 * for a NULL solver or output, or a marker out of range. */
romface_result romface_solver_marker_range(const romface_solver* solver, size_t marker,
                                           float out_min[3], float out_max[3]);

/* Frame flags. */
enum {
  /* Markers straight from the capture: the solver applies the profile's head stabilisation (if
   * romface_solver_desc.stabilise) and jaw/lower-lip hierarchy removal. This is 0: the
   * default. */
  ROMFACE_FRAME_RAW = 0,
  /* Markers already cleaned by the editor tools with this profile's settings (baked takes
   * written by `romface clean`/`bake` carry this flag): no stabilisation, no jaw removal. */
  ROMFACE_FRAME_CLEANED = 1u << 0
};

typedef struct romface_frame {
  /* marker_count * 3 floats: x, y, z of every rig marker in romface_rig_marker_name() order,
   * capture units. NaN (or non-finite, or beyond max_abs_coordinate) means missing. */
  const float* markers;
  size_t marker_count;
  double time;    /* seconds; used by hold/ease and smoothing. Must not decrease (else reset). */
  uint32_t flags; /* ROMFACE_FRAME_* */
} romface_frame;

/* Per-bone status bits, see romface_solver_bone_status(). */
enum {
  ROMFACE_BONE_DRIVEN = 1u << 0,       /* the mapping drives this bone */
  ROMFACE_BONE_CLAMPED = 1u << 1,      /* a limit (position or angle) was hit this frame */
  ROMFACE_BONE_HELD = 1u << 2,         /* a driving marker was missing: held at its last value */
  ROMFACE_BONE_EASING = 1u << 3,       /* a driving marker has been missing past the hold time:
                                          easing to (or resting at) its rest position */
  ROMFACE_BONE_UNSTABILISED = 1u << 4, /* head stabilisation failed this frame: the last good
                                          head transform was used */
  ROMFACE_BONE_CONSTRAINED = 1u << 5   /* a contact constraint of the mapping (upper or lower
                                          bone) was violated by the mapped positions this frame
                                          and moved this bone (as far as its limits allow) */
};

/* Solve one frame. Writes a local pose (parent space) for every skeleton bone, in skeleton
 * order: driven bones posed and clamped to their limits, the others at rest. `out_count` must
 * be >= romface_rig_bone_count(). Outputs are always finite, whatever the input (NaN, Inf,
 * huge values, all markers missing). Never allocates.
 * Returns ROMFACE_ERROR_INVALID_ARGUMENT (NULL pointers), ROMFACE_ERROR_BUFFER_TOO_SMALL or
 * ROMFACE_ERROR_MARKER_COUNT_MISMATCH; in those cases nothing is written. */
romface_result romface_solve(romface_solver* solver, const romface_frame* frame,
                             romface_transform* out_poses, size_t out_count);

/* Status bits (ROMFACE_BONE_*) of every skeleton bone for the last solved frame: an array of
 * romface_rig_bone_count() entries owned by the solver, valid until the next solve or reset. */
const uint32_t* romface_solver_bone_status(const romface_solver* solver);

typedef struct romface_frame_info {
  uint32_t missing_markers;   /* markers missing in the input frame, or outliers */
  uint32_t held_markers;      /* markers substituted by hold or ease */
  uint32_t clamped_bones;     /* bones with ROMFACE_BONE_CLAMPED */
  int stabilised;             /* 1 if a head fit was computed this frame */
  float stabilise_rms;        /* RMS residual of that fit, capture units (0 if none) */
  uint32_t constrained_bones; /* bones with ROMFACE_BONE_CONSTRAINED */
  float fit_rms;              /* method solve: RMS distance of the attached markers' skin points
                                 from their targets after the fit, model units (0 otherwise) */
  uint32_t fit_iterations;    /* method solve: cost evaluations the fit made (0 otherwise) */
  uint32_t outlier_markers;   /* of missing_markers: numbers beyond the outlier gate (a ghost,
                                 a swap), not occlusions */
  uint32_t swapped_markers;   /* markers read as their swap partner's label this frame: two
                                 outliers each within the other's gate trade samples */
} romface_frame_info;

/* Summary of the last solved frame. */
void romface_solver_frame_info(const romface_solver* solver, romface_frame_info* out_info);

/* ===========================================================================================
 * Baked takes (binary ".take" files, byte-exact format in docs/take-format.md)
 * =========================================================================================== */
typedef struct romface_take romface_take;

/* Take flags. */
enum {
  ROMFACE_TAKE_CLEANED = 1u << 0 /* frames are cleaned (solve them with ROMFACE_FRAME_CLEANED) */
};

/* Everything needed to create a take in memory (the tools do this, then save it). */
typedef struct romface_take_desc {
  romface_allocator allocator;
  size_t marker_count;
  const char* const* marker_names; /* marker_count unique, non-empty names */
  size_t frame_count;
  double rate_hz;       /* nominal frame rate, > 0 */
  const double* times;  /* frame_count seconds, non-decreasing; NULL: i / rate_hz (finite) */
  const float* markers; /* frame_count * marker_count * 3 floats, NaN = missing */
  const char* units;    /* "mm", "cm" or "m"; NULL: "mm" */
  uint32_t flags;       /* ROMFACE_TAKE_* */
} romface_take_desc;

romface_result romface_take_create(const romface_take_desc* desc, romface_take** out_take,
                                   romface_error* error);
/* Load a take. The file is checked whole (tags, version, sizes, checksum) before use. */
romface_result romface_take_load_file(const char* path, const romface_load_desc* desc,
                                      romface_take** out_take, romface_error* error);
romface_result romface_take_load_memory(const void* data, size_t size,
                                        const romface_load_desc* desc, romface_take** out_take,
                                        romface_error* error);
/* Write the take to `path` atomically (a temporary file in the same folder, then a rename): a
 * failed save never leaves a half-written file. */
romface_result romface_take_save_file(const romface_take* take, const char* path,
                                      romface_error* error);
/* Serialise into `buffer` (may be NULL to query); *out_size receives the byte count needed.
 * Returns ROMFACE_ERROR_BUFFER_TOO_SMALL if `buffer_size` is not enough. */
romface_result romface_take_save_memory(const romface_take* take, void* buffer, size_t buffer_size,
                                        size_t* out_size);
void romface_take_destroy(romface_take* take);

size_t romface_take_marker_count(const romface_take* take);
const char* romface_take_marker_name(const romface_take* take, size_t index);
int32_t romface_take_marker_index(const romface_take* take, const char* name); /* -1: unknown */
size_t romface_take_frame_count(const romface_take* take);
double romface_take_rate_hz(const romface_take* take);
double romface_take_frame_time(const romface_take* take, size_t frame); /* seconds */
double romface_take_duration(const romface_take* take); /* last frame time - first frame time */
const char* romface_take_units(const romface_take* take);
uint32_t romface_take_flags(const romface_take* take);
/* Pointer to frame `frame`'s marker_count * 3 floats (owned by the take), NULL if out of range */
const float* romface_take_frame_markers(const romface_take* take, size_t frame);

/* Markers at `time` (seconds; clamped to the take's range), linearly interpolated between the
 * two nearest frames; a marker missing in either frame is NaN. Writes marker_count * 3 floats.
 * `out_marker_count` must be >= romface_take_marker_count(). */
romface_result romface_take_sample(const romface_take* take, double time, float* out_markers,
                                   size_t out_marker_count);
/* As romface_take_sample, but writes marker `remap[i]` of the take to slot i (remap[i] < 0:
 * NaN), for i < out_marker_count. Build `remap` once with romface_take_bind_rig(). */
romface_result romface_take_sample_remapped(const romface_take* take, double time,
                                            const int32_t* remap, float* out_markers,
                                            size_t out_marker_count);
/* remap[i] = index in the take of rig marker i, or -1 if the take lacks it. `remap` holds
 * romface_rig_marker_count(rig) entries. Returns the number of rig markers found in the take. */
size_t romface_take_bind_rig(const romface_take* take, const romface_rig* rig, int32_t* remap);

/* ===========================================================================================
 * Shared math (the editor tools call these too, so offline and live frames match exactly)
 * =========================================================================================== */

/* A rigid transform: p' = R(rotation) * p + translation. */
typedef struct romface_rigid {
  double rotation[4]; /* unit quaternion x, y, z, w */
  double translation[3];
  double rms; /* RMS residual of the fit over the points used */
  uint32_t points_used;
} romface_rigid;

/* Least-squares rigid fit (Horn's quaternion method, no scale) with reference ~= R * current + t,
 * over the `count` points present in both (a point with any non-finite coordinate is skipped).
 * Arrays hold count * 3 doubles. Returns ROMFACE_ERROR_DEGENERATE if fewer than 3 points are
 * usable or they are collinear, ROMFACE_ERROR_INVALID_ARGUMENT if `count` exceeds 64 (the most
 * one fit takes: more are refused, never truncated); out_rigid is then the identity. */
romface_result romface_rigid_fit(const double* current, const double* reference, size_t count,
                                 romface_rigid* out_rigid);
/* out = R * in + t for `count` points (in and out may alias). Non-finite points stay NaN. */
void romface_rigid_apply(const romface_rigid* rigid, const double* in, double* out, size_t count);

/* One axis of ROM matching (docs/method.md sections 4.3 and 4.4), clamped to [bone_min, bone_max]:
 * ROMFACE_METHOD_ROM (rest-anchored piecewise linear) or ROMFACE_METHOD_ROM_THESIS. A degenerate
 * side (marker_max == marker_rest, bone_min == bone_max, ...) does not move. */
double romface_rom_map(romface_method method, double marker, double marker_min, double marker_rest,
                       double marker_max, double bone_min, double bone_rest, double bone_max);

/* The index of the candidate closest to `name` (case-insensitive edit distance, a swap of two
 * neighbouring letters counting one; the first of equals), or -1 when none is close enough to
 * suggest (more than a third of the name's length away, at least 1). The rule behind every "did
 * you mean" this library prints, for tools that want the same suggestions. NULL and empty
 * candidates, and those longer than 256 bytes, are skipped, and an empty or longer name gets -1:
 * the cost stays below 256 x 256 steps per candidate. */
int32_t romface_suggest_name(const char* name, const char* const* candidates, size_t count);

/* CRC-32 (IEEE 802.3, as zlib's crc32()) of `size` bytes, continuing from `crc` (0 to start):
 * romface_crc32(romface_crc32(0, a, n), b, m) is the CRC of a then b. The checksum of the .take
 * format and of the live stream's packets (docs/stream.md), for senders written elsewhere.
 * romface_crc32(0, "123456789", 9) == 0xCBF43926. NULL data returns `crc`. */
uint32_t romface_crc32(uint32_t crc, const void* data, size_t size);

/* Prepare a raw frame exactly as the profile's cleaning did: head stabilisation (if
 * `stabilise`) then jaw/lower-lip hierarchy removal. in/out hold marker_count * 3 floats in the
 * profile's marker order (may alias). `out_rigid` (may be NULL) receives the head fit.
 * Returns ROMFACE_ERROR_DEGENERATE when stabilisation was asked but the fit failed (the frame
 * is then left unstabilised; hierarchy removal still runs). Allocation-free. */
romface_result romface_profile_prepare_frame(const romface_profile* profile, const float* in,
                                             float* out, size_t marker_count, int stabilise,
                                             romface_rigid* out_rigid);

#if defined(__GNUC__) || defined(__clang__)
#pragma GCC visibility pop
#endif

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif /* ROMFACE_ROMFACE_H */
