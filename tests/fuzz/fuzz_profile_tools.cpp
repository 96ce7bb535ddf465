// libFuzzer target: the editor tools' readers of a profile's JSON (beyond the runtime's loader,
// which fuzz_json_loaders covers): any bytes, as a profile file,
//  1. parsed as JSON, its "cleaning" block (or the whole document) read by cleaning_from_json
//     (editor_tools/clean): settings it accepts are written back by cleaning_to_json to a block
//     that reads back the same; a refusal names the JSON path ("cleaning...");
//  2. loaded by the pipeline as `bake`, `report` and the viewer load a profile (load_profile:
//     runtime + JSON), its cleaning block (cleaning_of), its markers for the report
//     (report_markers), and a small take of its own markers cleaned like the profile
//     (clean_take_like_profile: gap fill, filter, then the preparation JSON through the runtime's
//     stabilisation and jaw removal) and turned into report offsets (report_take_of).
// A failure is a DataError with a message; any other exception is a crash. Seeds: the profiles
// of tests/data and samples/data (make_seeds.sh).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_io.h"
#include "clean.h"
#include "errors.h"
#include "fuzz_support.h"
#include "profile_cleaning.h"
#include "report_input.h"

namespace tools = romface::tools;
namespace pipeline = romface::pipeline;

namespace {

void cleaning_block(const std::uint8_t* data, std::size_t size) {
  const nlohmann::json doc = nlohmann::json::parse(data, data + size, nullptr, false);
  if (doc.is_discarded()) return;
  const auto cleaning = doc.is_object() ? doc.find("cleaning") : doc.end();
  const nlohmann::json& block = cleaning != doc.end() ? *cleaning : doc;
  tools::CleanSettings settings;
  std::string error;
  if (!tools::cleaning_from_json(block, settings, error)) {
    FUZZ_CHECK_MSG(error.rfind("cleaning", 0) == 0, error);
    return;
  }
  const nlohmann::json written = tools::cleaning_to_json(settings);
  tools::CleanSettings again;
  FUZZ_CHECK_MSG(tools::cleaning_from_json(written, again, error), error);
  FUZZ_CHECK(tools::cleaning_to_json(again) == written);
}

// 12 frames at 60 Hz of the profile's markers, moving between their min and max, marker 0 missing
// in frames 4-5 (a gap to fill).
tools::Take take_of(const pipeline::LoadedProfile& profile) {
  const romface_profile* runtime = profile.runtime.get();
  tools::Take take;
  const std::size_t markers = romface_profile_marker_count(runtime);
  for (std::size_t m = 0; m < markers; ++m)
    take.marker_names.push_back(romface_profile_marker_name(runtime, m));
  take.data_rate_hz = take.camera_rate_hz = 60.0;
  const auto units = tools::parse_unit(romface_profile_units(runtime));
  take.units = units ? *units : tools::LengthUnit::millimetres;
  take.units_text = tools::unit_name(take.units);
  const std::size_t frames = 12;
  for (std::size_t f = 0; f < frames; ++f) {
    take.frame_numbers.push_back(long(f) + 1);
    take.times.push_back(double(f) / 60.0);
  }
  take.resize(frames, markers);
  for (std::size_t m = 0; m < markers; ++m) {
    float rest[3], lo[3], hi[3];
    romface_profile_marker_range(runtime, m, rest, lo, hi);
    for (std::size_t f = 0; f < frames; ++f) {
      const double phase = 0.5 + 0.5 * std::sin(double(f + m));
      for (std::size_t a = 0; a < 3; ++a)
        take.position(f, m)[a] = double(lo[a]) + phase * (double(hi[a]) - double(lo[a]));
    }
  }
  if (markers > 0)
    for (std::size_t f = 4; f < 6; ++f)
      for (std::size_t a = 0; a < 3; ++a) take.position(f, 0)[a] = std::nan("");
  return take;
}

void pipeline_profile(const std::string& path) {
  try {
    const pipeline::LoadedProfile profile = pipeline::load_profile(path);
    (void)pipeline::cleaning_of(profile);
    const std::vector<pipeline::ReportMarker> markers = pipeline::report_markers(profile);
    FUZZ_CHECK(markers.size() == romface_profile_marker_count(profile.runtime.get()));
    tools::Take take = take_of(profile);
    (void)pipeline::clean_take_like_profile(take, "fuzz.trc", profile);
    for (double v : take.positions) FUZZ_CHECK(!std::isinf(v));
    std::size_t lacking = 0;
    const pipeline::ReportTake report =
        pipeline::report_take_of(take, "fuzz.trc", profile, markers, lacking);
    FUZZ_CHECK(lacking == 0 && report.times.size() == take.frame_count());
  } catch (const pipeline::DataError& e) {
    FUZZ_CHECK(!e.message.empty());
  } catch (...) {
    romface::fuzz::unexpected_exception("profile pipeline");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static romface::fuzz::ScratchDir scratch;
  static const bool one_thread = (pipeline::set_thread_count(1), true);
  (void)one_thread;
  try {
    cleaning_block(data, size);
  } catch (...) {
    romface::fuzz::unexpected_exception("cleaning block");
  }
  pipeline_profile(scratch.write("fuzz.profile.json", data, size));
  return 0;
}
