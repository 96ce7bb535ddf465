// The registration flags `mapping suggest` and `mapping attach` share: how the profile's rest
// markers go onto the model (mapping_suggest.h, step 1).
//
//   RegistrationFlags flags;
//   add_registration_flags(*sub, flags);   // --landmark, --no-landmark-names, --no-fit
//   ...parse...
//   apply_registration_flags(flags, options);  // into pipeline::SuggestOptions
#pragma once

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

#include "mapping_suggest.h"

namespace romface::cli {

struct RegistrationFlags {
  std::vector<std::string> landmarks;  // MARKER=BONE
  bool no_fit = false;
  bool no_landmark_names = false;
};

void add_registration_flags(CLI::App& sub, RegistrationFlags& flags);

// Sets options.fit, name_landmarks and landmarks. Throws UsageError for a pair that is not
// MARKER=BONE, and for --landmark with --no-fit.
void apply_registration_flags(const RegistrationFlags& flags, pipeline::SuggestOptions& options);

}  // namespace romface::cli
