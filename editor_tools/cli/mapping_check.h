// `romface mapping check`'s engine: the runtime's checker (romface_mapping_check_memory with the
// model's skeleton and the profile) gives every problem the runtime refuses, verbatim and with
// its JSON path; this adds only the advice the runtime does not give (its lint): locked axes,
// rotation channels without angle limits, markers driving several bones, undriven bones.
// tests/tools/cli_mapping_check.cpp requires every problem of the runtime's checker among these.
#pragma once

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

struct CheckOptions {
  const romface_skeleton_desc* skeleton = nullptr;  // null: bone names are not checked
  const romface_profile* profile = nullptr;         // null: marker names are not checked
  bool verbose = false;                             // list the model's undriven bones
};

// Every problem of the mapping JSON `text` (`source` names it in runtime messages), the bone
// entries' problems together in entry order. A syntax error (or a number overflowing a double)
// is reported alone, with the runtime's message and its line:column.
std::vector<Problem> check_mapping_text(const std::string& text, const std::string& source,
                                        const CheckOptions& options);

}  // namespace romface::cli
