#include "registration_flags.h"

#include "errors.h"

namespace romface::cli {

void add_registration_flags(CLI::App& sub, RegistrationFlags& flags) {
  sub.add_option("--landmark", flags.landmarks,
                 "Register by these markers on these bones or nodes (3 or more)")
      ->delimiter(',')
      ->type_name("MARKER=BONE");
  sub.add_flag("--no-landmark-names", flags.no_landmark_names,
               "Do not register by markers named as bones (the skin fit unless --landmark)");
  sub.add_flag("--no-fit", flags.no_fit,
               "Place the markers by the nose tip only (no fit, no landmarks)");
}

void apply_registration_flags(const RegistrationFlags& flags, pipeline::SuggestOptions& options) {
  options.fit = !flags.no_fit;
  options.name_landmarks = !flags.no_landmark_names;
  for (const std::string& pair : flags.landmarks) {
    const size_t equals = pair.find('=');
    if (equals == std::string::npos || equals == 0 || equals + 1 == pair.size() ||
        pair.find('=', equals + 1) != std::string::npos)
      throw pipeline::UsageError{"--landmark \"" + pair + "\": expected MARKER=BONE"};
    options.landmarks.emplace_back(pair.substr(0, equals), pair.substr(equals + 1));
  }
  if (!options.landmarks.empty() && flags.no_fit)
    throw pipeline::UsageError{"--landmark and --no-fit: landmarks are a fit; give one of them"};
}

}  // namespace romface::cli
