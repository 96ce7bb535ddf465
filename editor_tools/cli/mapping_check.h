// `romface mapping check`'s engine: walks a mapping document and lists every problem it finds,
// each with its JSON path, in the runtime's words, field by field (the runtime's own checker,
// romface_mapping_check_memory, abandons a whole bone entry at its first problem), with the
// model's wording for bones and rest positions, and the advice the runtime does not give
// (locked axes, markers driving several bones, undriven bones). tests/tools/cli_mapping_check.cpp
// requires every problem of the runtime's checker to be among these.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <romface/romface.h>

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

// The skeleton the mapping is checked against: names and model-space rest translations,
// composed exactly as romface_rig_create composes them (joint locals from the skin's roots).
struct SkeletonInfo {
  std::vector<std::string> names;
  std::vector<std::array<double, 3>> rest_model;
};
SkeletonInfo skeleton_info(const romface_skeleton_desc& skeleton);

struct CheckOptions {
  const SkeletonInfo* skeleton = nullptr;                // null: bone names are not checked
  const std::vector<std::string>* profile_markers = nullptr;  // null: marker names not checked
  bool verbose = false;                                  // list the model's undriven bones
};

// Every problem of the mapping JSON `text` (`source` names it in runtime messages). A syntax
// error (or a number overflowing a double) is reported alone, with the runtime's message and its
// line:column.
std::vector<Problem> check_mapping_text(const std::string& text, const std::string& source,
                                        const CheckOptions& options);

}  // namespace romface::cli
