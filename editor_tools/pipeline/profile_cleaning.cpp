#include "profile_cleaning.h"

#include "cli_io.h"
#include "errors.h"
#include "json_input.h"

namespace romface::pipeline {

LoadedProfile load_profile(const std::string& path) {
  LoadedProfile out;
  out.path = path;
  romface_profile* profile = nullptr;
  romface_error error;
  if (romface_profile_load_file(path.c_str(), nullptr, &profile, &error) != ROMFACE_OK)
    throw DataError{error.message};
  out.runtime.reset(profile);
  // The runtime accepted the file, so it is strict JSON with a valid structure.
  out.json = read_json_file(path);
  return out;
}

tools::CleanSettings cleaning_of(const LoadedProfile& profile) {
  tools::CleanSettings settings;
  const auto cleaning = profile.json.find("cleaning");
  std::string error;
  if (cleaning != profile.json.end() && !cleaning->is_null() &&
      !tools::cleaning_from_json(*cleaning, settings, error))
    throw DataError{profile.path + ": " + error};  // error starts with "cleaning."
  return settings;
}

tools::CleanReport clean_take_like_profile(tools::Take& take, const std::string& take_path,
                                           const LoadedProfile& profile) {
  const tools::CleanSettings settings = cleaning_of(profile);
  tools::CleanReport report;
  std::string error;
  Progress progress("clean", 1000);
  const auto advance = [&progress](size_t done, size_t total) {
    if (total) progress.update(done * 1000 / total);
  };
  const bool cleaned =
      tools::clean_take(take, settings, &profile.json, report, error, advance, &worker_pool());
  progress.finish();
  if (!cleaned)
    throw DataError{take_path + ": cleaning with the settings of " + profile.path + ": " + error};
  return report;
}

}  // namespace romface::pipeline
