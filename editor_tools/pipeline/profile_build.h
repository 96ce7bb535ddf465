// The profile stage: takes cleaned one after another with one preparation, then the profile.
//
//   ProfileBuilder builder(settings, range, &worker_pool());
//   for (each take) {
//     tools::Take take = read_take(path, reading);
//     tools::CleanReport report = builder.add_take(take, path, on_progress);  // cleaned in place
//   }
//   nlohmann::ordered_json profile = builder.build(warnings);
//
// Every take is cleaned with the same preparation: the stabilisation and jaw references come
// from the first take's rest choice, so all takes share the first take's neutral axes (the rest
// choice applies to the first take only). Every failure throws DataError naming the take.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "clean.h"
#include "parallel.h"
#include "take.h"

namespace romface::pipeline {

class ProfileBuilder {
 public:
  ProfileBuilder(const tools::CleanSettings& settings, const tools::RangeChoice& range,
                 tools::Parallel* pool);

  // Checks the settings against the take (the first take also against --minmax-markers),
  // cleans it in place (gap fill, filter, then stabilisation and jaw removal) and keeps a
  // pointer to it for build(): the take must outlive the builder's use. `on_progress` follows
  // the preparation, the slow part. Throws DataError "<path>: <why>".
  tools::CleanReport add_take(tools::Take& take, const std::string& path,
                              const tools::ProgressFn& on_progress = {});

  // True if the takes are stabilised or have the jaw removed (the slow, per-frame step).
  bool prepares() const;

  // The profile of every take added. Warnings (e.g. a marker that never moved) go to `warnings`.
  // Throws DataError.
  nlohmann::ordered_json build(std::vector<std::string>& warnings) const;

 private:
  tools::CleanSettings settings_;
  tools::RangeChoice range_;
  tools::Parallel* pool_;
  nlohmann::json preparation_;
  std::vector<const tools::Take*> takes_;
  std::vector<std::string> paths_;
};

}  // namespace romface::pipeline
