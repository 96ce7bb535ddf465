// The runtime's solve method names, for option lists: one spelling, the runtime's
// (romface_method_name / romface_method_from_name in romface.h).
#pragma once

#include <string>
#include <vector>

namespace romface::pipeline {

// "rom", "rom_thesis", "displacement", "direct", "solve" in enum order; "default" first with
// `with_default` (the solver's "each bone's method in the mapping").
std::vector<std::string> method_names(bool with_default);

}  // namespace romface::pipeline
