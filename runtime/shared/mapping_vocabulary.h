// The words of the mapping format (docs/formats.md): the values its fields take, in the order
// their index means something to the loader (a method's index + 1 is its romface_method; a
// signed axis' index % 3 is its axis, >= 6 negative; a contact axis' index / 2 is its axis, odd
// negative). One copy, for the runtime's loader (runtime/src/mapping.cpp) and any tool that must
// spell them (the tools' `mapping check` takes its rules from the runtime's checker instead).
// Header-only and internal: built into the runtime and the tools, never installed.
#pragma once

#include <string>
#include <vector>

namespace romface::mapping_vocabulary {

inline const char* const kAxisNames[3] = {"x", "y", "z"};
inline const std::vector<std::string> kMethods{"rom", "rom_thesis", "displacement", "direct",
                                               "solve"};
inline const std::vector<std::string> kSpaces{"local", "model"};
inline const std::vector<std::string> kDrives{"position", "rotation", "both"};
inline const std::vector<std::string> kSaturations{"hard", "soft"};
inline const std::vector<std::string> kSignedAxes{"x",  "y",  "z",  "+x", "+y",
                                                  "+z", "-x", "-y", "-z"};
inline const std::vector<std::string> kConstraintTypes{"contact"};
// A contact's axis always carries its sign: "+y" up, "-z" backwards.
inline const std::vector<std::string> kContactAxes{"+x", "-x", "+y", "-y", "+z", "-z"};

}  // namespace romface::mapping_vocabulary
