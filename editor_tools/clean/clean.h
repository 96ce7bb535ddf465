// Cleaning a take and building a performance profile (docs/method.md sections 2 and 3; the order of
// calls: 2.5).
//
// Order: gap fill -> low-pass filter -> head stabilisation -> jaw/lower-lip hierarchy removal.
// Stabilisation and hierarchy removal are NOT implemented here: the settings are turned into a
// runtime profile (romface_profile_load_memory) and every frame goes through the runtime's
// romface_profile_prepare_frame(), so offline cleaning, `bake` and live solving transform frames
// with exactly the same code and the same reference positions.
//
// Usage (what `romface profile` does; `romface clean` stops after clean_take):
//   CleanSettings settings;                        // zero: no step runs
//   settings.max_gap = 10; settings.stable = {...};
//   settings.default_filter = true;                // the CLI's default low-pass (or cutoff_hz)
//   nlohmann::json preparation;                    // references from take 1's rest choice
//   clean_signal(take, settings, report, error);
//   preparation_profile(take, settings, preparation, error);
//   prepare_take(take, preparation, report, error);   // every take, same preparation
//   build_profile({&take}, {"take.trc"}, settings, preparation, range, profile, error);
//
// Memory: every step works in place on the Take's positions (per frame or per marker axis
// scratch only). Errors are plain messages naming the culprit (marker, frame, JSON path); the
// caller prefixes the file name. Threading: reentrant, nothing is global. The heavy steps take
// an optional Parallel pool (per axis block, per frame chunk, per marker); results and reports
// are identical for any thread count (each item writes its own slots, merged in order).
#pragma once

#include <nlohmann/json.hpp>

#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "gapfill.h"
#include "parallel.h"
#include "trc.h"

namespace romface::tools {

// Which frames are the neutral (rest) pose: one frame, or the mean over a range [first, last]
// (0-based frame indices into the first take).
struct RestChoice {
  std::size_t first = 0;
  std::size_t last = 0;  // == first for a single frame

  bool operator==(const RestChoice& o) const { return first == o.first && last == o.last; }
  bool operator!=(const RestChoice& o) const { return !(*this == o); }
};

// How min/max per axis are taken: absolute extremes, or robust percentiles (p, 100 - p), with
// linear interpolation between order statistics (numpy.percentile's default), widened to
// contain the rest.
//
// A percentile treats rare extremes as spikes, but an eyelid's rare extreme is the blink: cut
// out of the range, a lid that closes would be clamped short of closed. So with a percentile the
// eyelid markers (is_eyelid_marker) keep their absolute min/max unless eyelids_minmax is false,
// and so do the markers listed in minmax_markers.
struct RangeChoice {
  RangeChoice() = default;
  RangeChoice(bool use_percentile, double percent) : percentile(use_percentile), p(percent) {}

  bool percentile = false;
  double p = 0.0;  // e.g. 0.5 for 0.5 / 99.5; 0 <= p < 50
  bool eyelids_minmax = true;
  std::vector<std::string> minmax_markers;
};

// An eyelid marker by its name, case-insensitive: it contains "lid" (FaceRobot's LEyelidUpper,
// "UpperLid", ...) or "eye_up" / "eye_down" / "eyeup" / "eyedown" (AnimFace's Leye_Up).
bool is_eyelid_marker(const std::string& name);

// The markers of `names` whose range stays min/max under `range` (empty without a percentile).
std::vector<std::string> minmax_range_markers(const RangeChoice& range,
                                              const std::vector<std::string>& names);

enum class JawMethod { rigid, thesis };

// The low-pass: event-preserving (event_filter.h: the Butterworth at rest, a 3x wider band inside
// blinks and lip closures; the default) or the plain zero-phase Butterworth.
enum class FilterType { adaptive, butterworth };

// "adaptive" / "butterworth"
const char* filter_type_name(FilterType type);
// Every filter type's name in enum order, and a name back (nullopt: no filter type's name).
const std::vector<std::string>& filter_type_names();
std::optional<FilterType> filter_type_from_name(std::string_view name);

// "rigid" / "thesis"
const char* jaw_method_name(JawMethod method);
// Every jaw method's name in enum order, and a name back (nullopt: no jaw method's name).
const std::vector<std::string>& jaw_method_names();
std::optional<JawMethod> jaw_method_from_name(std::string_view name);

// The default low-pass, what `romface profile` and `clean` run unless --cutoff HZ or --no-filter
// says otherwise (docs/method.md 2.2): 10 Hz, order 4, adaptive, on takes at data rates of at
// least 40 Hz; none below. A face's motion (blinks and lip closures included, which the adaptive
// filter keeps) lies below 10 Hz; marker jitter is white up to Nyquist. From 40 Hz the cutoff is
// at most half of Nyquist; below, a 10 Hz low-pass cuts little jitter and flattens short blinks.
// On the actor of tests/tools/fast_events.cpp (0.15 mm jitter), rest jitter cut / worst full
// blink reached: 22 Hz 1.3x / 2 %, 30 Hz 1.7x / 30 %, 35 Hz 2.1x / 68 % (raw: 93-98 %), so none;
// 40 Hz 2.5x / 75 %, 50 Hz 3.5x / 79 %, 60 Hz 4.6x / 94 %, 120 Hz 12.6x / 99 %. At 20 Hz and
// below a 10 Hz low-pass cannot be designed at all.
constexpr double kDefaultCutoffHz = 10.0;
constexpr int kDefaultFilterOrder = 4;
constexpr double kDefaultFilterMinRateHz = 40.0;

struct CleanSettings {
  std::size_t max_gap = 0;  // frames; 0 = no gap filling
  double cutoff_hz = 0.0;   // 0 = no low-pass filter (with default_filter: set per take's rate)
  int order = kDefaultFilterOrder;           // Butterworth order (1..12)
  FilterType filter = FilterType::adaptive;  // with cutoff_hz > 0
  // The default low-pass: cutoff_hz is kDefaultCutoffHz on a take at kDefaultFilterMinRateHz or
  // more, 0 below (settings_for_rate; every function below applies it to its take). Recorded in a
  // profile's provenance ("filter": {"choice": "default", ...}); the cleaning block holds the
  // cutoff it came to, so re-cleaning with a profile (`bake`, `clean --profile`) does the same.
  bool default_filter = false;
  std::vector<std::string> stable;     // stable (head-rigid) markers; empty = no stabilisation
  std::vector<std::string> jaw;        // chin, jaw L, jaw R (>= 3); empty = no hierarchy removal
  std::vector<std::string> lower_lip;  // markers riding on the jaw
  JawMethod jaw_method = JawMethod::rigid;
  RestChoice rest;

  // Compares what takes effect (the filter's order and type only with a filter, the jaw method
  // only with a jaw); default_filter is not compared: compare settings_for_rate's results.
  bool operator==(const CleanSettings& o) const;
  bool operator!=(const CleanSettings& o) const { return !(*this == o); }
};

// `settings` as they clean a take at `rate_hz`: with default_filter, cutoff_hz becomes
// kDefaultCutoffHz at rate_hz >= kDefaultFilterMinRateHz and 0 below (default_filter stays set, as
// the record of the choice); without, `settings` unchanged.
CleanSettings settings_for_rate(const CleanSettings& settings, double rate_hz);

// How the low-pass of `settings` was chosen: "default", "given" (a cutoff) or "off" (none asked).
const char* filter_choice_name(const CleanSettings& settings);

// With default_filter, one line on what the default does at `rate_hz`: "the default low-pass
// (10 Hz at rates of 40 Hz and above, none below)" or "no low-pass: 20 Hz is below 40 Hz, the
// lowest rate the default 10 Hz low-pass runs at (--cutoff HZ, below half the rate, filters it
// anyway)"; "" without.
std::string default_filter_note(const CleanSettings& settings, double rate_hz);

// With default_filter, true if the default low-pass runs on all of `takes` or on none (a profile
// has one low-pass); else false, `error` naming a take it runs on and one it does not.
bool same_filter_for_takes(const CleanSettings& settings, const std::vector<const Take*>& takes,
                           const std::vector<std::string>& files, std::string& error);

// What cleaning did, for the tools' reports.
struct CleanReport {
  std::size_t gaps_filled = 0;
  std::size_t gaps_left = 0;
  std::size_t samples_filled = 0;
  std::size_t samples_left = 0;
  std::vector<Gap> gaps;                 // every gap found (filled or left), in marker order
  std::size_t filter_runs = 0;           // valid runs low-passed
  std::size_t filter_runs_short = 0;     // of which too short for scipy's default padding
  std::size_t filter_event_samples = 0;  // adaptive: samples kept (partly) in the wider band
  std::size_t frames_stabilised = 0;     // frames whose head fit succeeded
  std::size_t frames_unstabilised = 0;   // frames whose head fit failed (fewer than 3 stable)
  std::vector<std::size_t> unstabilised_frames;  // their indices (the first 1000)
  std::vector<float> stabilise_rms;              // per stabilised frame, capture units
  std::size_t frames_jaw_failed = 0;  // frames whose jaw fit failed (children set missing)
  std::vector<std::string> warnings;  // tolerated oddities ("marker X missing at rest ...")
};

// Median and maximum of report.stabilise_rms (0 when empty).
double median_of(std::vector<float> values);
double max_of(const std::vector<float>& values);

// Called with (done, total) as a long step advances (may be empty).
using ProgressFn = std::function<void(std::size_t done, std::size_t total)>;

// The "cleaning" block a profile records, and back (so `bake` and the viewer re-clean a take
// exactly as the profile was built). cleaning_from_json accepts exactly what cleaning_to_json
// writes (unknown keys are errors, "_" keys are comments); `error` names the JSON path
// ("cleaning.filter.order: ...").
nlohmann::json cleaning_to_json(const CleanSettings& settings);
bool cleaning_from_json(const nlohmann::json& cleaning, CleanSettings& out, std::string& error);

// The most points the runtime's rigid fit takes (runtime/src/rigid.h kMaxFitPoints): a stable or
// jaw list longer than this is refused, not fitted on its first 64 markers.
constexpr std::size_t kMaxFitMarkers = 64;

// Checks the settings against a take: every named marker is in it (with a "did you mean"),
// names are listed once, 3 to kMaxFitMarkers stable / jaw markers, children are not jaw markers,
// the rest choice lies within the take, the filter can be designed at the take's rate.
bool check_settings(const Take& take, const CleanSettings& settings, std::string& error);

// The closest of `names` to `name` by the runtime's rule (romface_suggest_name: edit distance,
// case-insensitive, swaps count one), or "" when none is close enough or it is `name` itself.
std::string closest_name(const std::vector<std::string>& names, const std::string& name);

// Gap fill + low-pass filter, in place (the offline-only steps). Both treat the frames as evenly
// spaced at data_rate_hz, so a take whose time stands still is refused when either runs
// (check_times_increase: "line 8, frame 3: time 1 s does not increase on ...").
bool clean_signal(Take& take, const CleanSettings& settings, CleanReport& report,
                  std::string& error, Parallel* parallel = nullptr);

// The runtime profile JSON that carries the preparation settings: stabilisation markers with
// their reference positions (the mean of the stable markers over the rest choice of `take`), and
// the hierarchy with its jaw reference (the jaw markers' mean over the rest frames once
// stabilised). `take` must already be signal-cleaned. Markers get rest = min = max = their rest
// choice mean (a provisional profile: ranges come later). The runtime checks it (collinear
// references, a chin on the hinge) when it is loaded: in prepare_take, before any frame.
bool preparation_profile(const Take& take, const CleanSettings& settings, nlohmann::json& out,
                         std::string& error);

// Applies the profile's stabilisation and hierarchy removal to every frame through
// romface_profile_prepare_frame (markers matched by name, double -> float -> double per frame).
// `profile_json` is a romface profile (provisional or final). Profile markers the take lacks
// are missing (NaN) for the runtime; take markers the profile lacks get the head transform only.
bool prepare_take(Take& take, const nlohmann::json& profile_json, CleanReport& report,
                  std::string& error, const ProgressFn& progress = {},
                  Parallel* parallel = nullptr);

// The whole clean: check_settings, clean_signal, then preparation with references from
// `reference_profile` if given (e.g. the profile a take is baked with: its stabilisation and
// hierarchy blocks are used as they are, the rest choice and marker names of `settings` are not
// checked against this take) or from this take's rest choice.
bool clean_take(Take& take, const CleanSettings& settings, const nlohmann::json* reference_profile,
                CleanReport& report, std::string& error, const ProgressFn& progress = {},
                Parallel* parallel = nullptr);

// Where a profile came from, recorded in its "provenance" block.
struct TakeInfo {
  std::string file;
  std::size_t frames = 0;
};

// A performance profile from cleaned takes (the first take's markers; every other take must
// have them all; with default_filter, the settings at the first take's rate, which must agree
// with every take's: same_filter_for_takes): rest from the rest choice of the first take (a marker
// missing there falls back to its nearest valid frame, with a warning), min/max per axis over all
// frames of all takes (absolute or percentile, widened to include the rest; minmax_range_markers
// keep min/max), the preparation blocks, the cleaning block and provenance (take files and frame
// counts, rest and range choice, tool version). `warnings` (may be NULL) receives tolerated
// oddities.
bool build_profile(const std::vector<const Take*>& cleaned_takes,
                   const std::vector<std::string>& take_files, const CleanSettings& settings,
                   const nlohmann::json& preparation, const RangeChoice& range,
                   nlohmann::ordered_json& out, std::string& error,
                   std::vector<std::string>* warnings = nullptr, Parallel* parallel = nullptr);

// "minmax" or "percentile:P" (P as given, shortest form); and back (false on bad syntax).
std::string range_choice_to_string(const RangeChoice& range);
bool range_choice_from_string(const std::string& text, RangeChoice& out, std::string& error);

// The FaceRobot marker set's presets (tests/data/thesis/facerobot_markers.txt: the lines marked
// stable; the jaw markers and the lower lip): `--stable-preset facerobot`, `--jaw-preset
// facerobot` and the Python module's stable_preset / jaw_preset.
const std::vector<std::string>& facerobot_stable_markers();
const std::vector<std::string>& facerobot_jaw_markers();
const std::vector<std::string>& facerobot_lower_lip_markers();

}  // namespace romface::tools
