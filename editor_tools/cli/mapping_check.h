// `romface mapping check`'s engine: the runtime's checker (romface_mapping_check_memory with the
// model's skeleton and the profile) gives every problem the runtime refuses, verbatim and with
// its JSON path; this adds only the advice the runtime does not give (its lint): locked axes,
// rotation channels without angle limits, markers driving several bones, undriven bones and,
// with the model's skin, driven bones that move no skin and markers far from their bone's skin
// while another driven bone's skin is nearer (the markers registered onto the model as `mapping
// suggest` registers them), and `mapping attach`'s rules over the mapping's "attachments" (a
// marker registered far from the skin, a position far from the model's rest skin, skin no driven
// bone moves).
// tests/tools/cli_mapping_check.cpp requires every problem of the runtime's checker among these.
#pragma once

#include <string>
#include <vector>

#include <romface/romface.h>

#include "gltf_model.h"

namespace romface::cli {

enum class Severity { error, warning, info };
const char* severity_name(Severity severity);

struct Problem {
  Severity severity = Severity::error;
  std::string path;     // JSON path ("bones[3].limits.min[1]"), "" for the whole file
  std::string message;  // what is wrong, naming the culprit
  // The message is a runtime error, verbatim ("<file>: <path>: ..."): printed as it is.
  bool verbatim = false;
};

// A marker is far from the skin its bone moves beyond the larger of this (model units: 12 mm in
// a glTF model, which is in metres) and that skin's RMS radius about its weighted centre: within
// it the marker sits on that skin whatever other skin is near. (On the MakeHuman head a lip's skin
// is 12-16 mm in RMS radius, the jaw's 40 mm: the chin sits at its edge, 25 mm from its centre.)
constexpr double kFarFromSkin = 0.012;
// ... and warned when another driven bone's skin centre is nearer it by a third or more (at most
// this fraction of the distance), past what a rough registration moves a marker.
constexpr double kNearerFraction = 2.0 / 3.0;

struct CheckOptions {
  const romface_skeleton_desc* skeleton = nullptr;  // null: bone names are not checked
  const romface_profile* profile = nullptr;         // null: marker names are not checked
  bool verbose = false;                             // list the model's undriven bones
  // The model the skeleton is of (null: its skin is not checked): a driven bone no vertex is
  // weighted to is warned. With `profile` and `profile_text` too (the profile's JSON, for its
  // stable and jaw markers; `profile_path` names it), the profile's rest markers are registered
  // onto the model as `mapping suggest` registers them (in the mapping's capture_to_model.axes)
  // and a marker far from the weighted centre of its bone's skin (kFarFromSkin) and clearly
  // nearer another driven bone's (kNearerFraction) is warned; of a markers list, the heaviest.
  const romface_gltf::GltfModel* model = nullptr;
  const std::string* profile_text = nullptr;
  std::string profile_path;
};

// Every problem of the mapping JSON `text` (`source` names it in runtime messages), the bone
// entries' problems together in entry order. A syntax error (or a number overflowing a double)
// is reported alone, with the runtime's message and its line:column.
std::vector<Problem> check_mapping_text(const std::string& text, const std::string& source,
                                        const CheckOptions& options);

}  // namespace romface::cli
