// `romface inspect TAKE [--json] [reading flags]`: what a take (TRC, C3D or .take) holds before
// cleaning it: format, the system that wrote it, rate, frames, units, markers, and per marker
// the missing frames and the longest gap (what --max-gap must bridge).
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "cli_io.h"
#include "command.h"
#include "c3d.h"
#include "take_flags.h"

namespace romface::cli {
namespace {

struct MarkerGaps {
  std::size_t missing_frames = 0;
  std::size_t longest_gap = 0;
};

// A frame misses a marker when any of its coordinates is missing. Fed a stretch of frames at a
// time (frames x markers x 3 doubles), so a C3D is inspected without holding its positions.
class GapCounter {
 public:
  explicit GapCounter(std::size_t markers) : gaps_(markers), run_(markers, 0) {}
  void add(const double* positions, std::size_t frames) {
    const std::size_t markers = gaps_.size();
    for (std::size_t f = 0; f < frames; ++f)
      for (std::size_t m = 0; m < markers; ++m) {
        const double* p = positions + (f * markers + m) * 3;
        if (!std::isnan(p[0]) && !std::isnan(p[1]) && !std::isnan(p[2])) {
          run_[m] = 0;
          continue;
        }
        ++gaps_[m].missing_frames;
        gaps_[m].longest_gap = std::max(gaps_[m].longest_gap, ++run_[m]);
      }
  }
  std::vector<MarkerGaps> release() { return std::move(gaps_); }

 private:
  std::vector<MarkerGaps> gaps_;
  std::vector<std::size_t> run_;
};

int run_inspect(const std::string& path, bool json, const TakeReadFlags& reading) {
  tools::Take take;
  std::vector<MarkerGaps> gaps;
  if (sniff_take_format(path) == tools::TakeFormat::c3d) {
    // One pass, a chunk of frames at a time (tools::scan_c3d): a long C3D in ~2 MB.
    tools::TakeError error;
    std::unique_ptr<GapCounter> counter;
    const tools::TakeReadOptions options = take_read_options(reading);
    tools::C3dReadOptions c3d;
    c3d.subject = options.subject;
    c3d.origin_is_missing = options.origin_is_missing;
    const bool ok = tools::scan_c3d(
        path, take, error,
        [&](std::size_t, std::size_t count, const double* positions) {
          if (!counter) counter = std::make_unique<GapCounter>(take.marker_count());
          counter->add(positions, count);
          return true;
        },
        c3d);
    if (!ok) throw DataError{error.to_string()};
    take.format = tools::TakeFormat::c3d;
    print_take_warnings(path, take, reading);
    if (!counter) counter = std::make_unique<GapCounter>(take.marker_count());
    gaps = counter->release();
  } else {
    take = read_take(path, reading, false);
    GapCounter counter(take.marker_count());
    counter.add(take.positions.data(), take.frame_count());
    gaps = counter.release();
  }
  if (json) {
    nlohmann::ordered_json doc;
    doc["frames"] = take.frame_count();
    doc["rate_hz"] = take.data_rate_hz;
    doc["units"] = tools::unit_name(take.units);
    doc["format"] = tools::format_name(take.format);
    doc["system"] =
        take.system.empty() ? nlohmann::ordered_json() : nlohmann::ordered_json(take.system);
    nlohmann::ordered_json markers = nlohmann::ordered_json::array();
    for (std::size_t m = 0; m < take.marker_count(); ++m)
      markers.push_back({{"name", take.marker_names[m]},
                         {"missing_frames", gaps[m].missing_frames},
                         {"longest_gap", gaps[m].longest_gap}});
    doc["markers"] = std::move(markers);
    std::printf("%s\n", doc.dump(2).c_str());
    return kExitOk;
  }
  const double seconds = take.data_rate_hz > 0 ? double(take.frame_count()) / take.data_rate_hz : 0;
  std::printf("%s\n", path.c_str());
  std::printf("  format   %s\n", tools::format_name(take.format));
  if (!take.system.empty()) std::printf("  system   %s\n", take.system.c_str());
  std::printf("  rate     %g Hz\n", take.data_rate_hz);
  std::printf("  frames   %zu (%.3f s)\n", take.frame_count(), seconds);
  std::printf("  units    %s\n", tools::unit_name(take.units));
  std::printf("  markers  %zu\n\n", take.marker_count());
  std::size_t width = 6;
  for (const std::string& name : take.marker_names) width = std::max(width, name.size());
  std::printf("  %-*s  %14s  %11s\n", int(width), "marker", "missing frames", "longest gap");
  std::size_t complete = 0;
  for (std::size_t m = 0; m < take.marker_count(); ++m) {
    std::printf("  %-*s  %14zu  %11zu\n", int(width), take.marker_names[m].c_str(),
                gaps[m].missing_frames, gaps[m].longest_gap);
    complete += gaps[m].missing_frames == 0 ? 1 : 0;
  }
  std::printf("\n  %zu of %zu markers complete\n", complete, take.marker_count());
  return kExitOk;
}

const Registration registration(10, "inspect", [](CLI::App& app) {
  CLI::App* sub = app.add_subcommand(
      "inspect",
      "Show a take's format, rate, frames, units and markers, with each marker's "
      "missing frames and longest gap");
  auto path = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  auto reading = std::make_shared<TakeReadFlags>();
  sub->add_option("take", *path, "The take (TRC, C3D or .take)")->required()->type_name("TAKE");
  sub->add_flag("--json", *json,
                "Print one JSON object: {\"frames\", \"rate_hz\", \"units\", \"format\" "
                "(\"TRC\", \"C3D\" or \".take\"), \"system\" (the software that wrote it, or "
                "null), \"markers\": [{\"name\", \"missing_frames\", \"longest_gap\"}]}");
  add_take_read_flags(*sub, *reading);
  return Command{sub, [path, json, reading] { return run_inspect(*path, *json, *reading); }};
});

}  // namespace
}  // namespace romface::cli
