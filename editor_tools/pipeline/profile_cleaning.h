// What `bake` and `report` share: a profile loaded both as a runtime object (validated, with the
// runtime's messages) and as JSON (its "cleaning" and "stabilisation" blocks), and a take cleaned
// exactly as the profile was built (clean_take with the profile as the reference, so
// stabilisation uses the profile's reference positions). Every failure throws DataError.
#pragma once

#include <nlohmann/json.hpp>

#include <memory>
#include <string>

#include "clean.h"
#include "romface/romface.h"
#include "take.h"

namespace romface::pipeline {

struct ProfileDeleter {
  void operator()(romface_profile* profile) const { romface_profile_destroy(profile); }
};

struct LoadedProfile {
  std::string path;
  std::unique_ptr<romface_profile, ProfileDeleter> runtime;
  nlohmann::json json;
};

LoadedProfile load_profile(const std::string& path);

// The profile's "cleaning" block as settings (none: no gap fill, no filter). Throws DataError
// "<profile path>: <the reader's message, with its JSON path>" when the block is invalid.
tools::CleanSettings cleaning_of(const LoadedProfile& profile);

// Cleans `take` in place with the profile's "cleaning" block (none: no gap fill, no filter) and
// the profile's stabilisation and hierarchy.
tools::CleanReport clean_take_like_profile(tools::Take& take, const std::string& take_path,
                                           const LoadedProfile& profile);

}  // namespace romface::pipeline
