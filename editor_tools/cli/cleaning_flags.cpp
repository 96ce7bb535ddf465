#include "cleaning_flags.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#if defined(__GLIBC__)
#include <malloc.h>
#endif
#include <cstdlib>

#include "command.h"
#include "event_filter.h"
#include "number_flags.h"

namespace romface::cli {

namespace {

// A --rest-range value "A:B" (0-based, inclusive, at most kMaxFrameCount).
bool parse_range(const std::string& text, std::size_t& first, std::size_t& last) {
  const std::size_t colon = text.find(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == text.size()) return false;
  auto parse_index = [](const std::string& part, std::size_t& out) {
    if (part.empty() || part.size() > 18) return false;
    for (char c : part)
      if (c < '0' || c > '9') return false;
    out = static_cast<std::size_t>(std::stoull(part));
    return out <= std::size_t(kMaxFrameCount);
  };
  return parse_index(text.substr(0, colon), first) && parse_index(text.substr(colon + 1), last);
}

const char* gap_outcome_name(tools::GapOutcome outcome) {
  switch (outcome) {
    case tools::GapOutcome::filled:
      return "filled";
    case tools::GapOutcome::too_long:
      return "too long";
    case tools::GapOutcome::touches_edge:
      return "at the take's start or end";
  }
  return "";
}

// Gaps of whole markers (all three axes share a gap in real data): the X-axis entries.
std::vector<tools::Gap> marker_gaps(const tools::CleanReport& report, bool filled) {
  std::vector<tools::Gap> out;
  for (const tools::Gap& gap : report.gaps)
    if (gap.axis == 0 && (gap.outcome == tools::GapOutcome::filled) == filled) out.push_back(gap);
  return out;
}

// --cutoff, --no-filter, --order, --filter: the low-pass, or the default one when neither
// --cutoff nor --no-filter is given.
void low_pass_settings(const CleaningFlags& flags, tools::CleanSettings& s) {
  const auto given = [](const CLI::Option* option) { return option && option->count() > 0; };
  const bool off =
      given(flags.no_filter_option) || (given(flags.cutoff_option) && flags.cutoff_hz == 0.0);
  if (off)
    for (const CLI::Option* option : {flags.order_option, flags.filter_option})
      if (given(option))
        throw UsageError{option->get_name() + " shapes the low-pass, and " +
                         (given(flags.no_filter_option) ? "--no-filter" : "--cutoff 0") +
                         " turns it off"};
  s.default_filter = !off && !given(flags.cutoff_option);
  s.cutoff_hz = off ? 0.0 : s.default_filter ? tools::kDefaultCutoffHz : flags.cutoff_hz;
  s.order = flags.order;
}

}  // namespace

void add_cleaning_flags(CLI::App& app, CleaningFlags& flags) {
  const std::string group =
      "Cleaning (in this order; the low-pass runs by default, the other steps when asked for)";
  auto add = [&](CLI::Option* option) {
    option->group(group);
    flags.options.push_back(option);
    return option;
  };
  // A comma-separated marker list, given once.
  auto add_names = [&](const char* name, std::vector<std::string>& names, const char* help,
                       const char* type) {
    return add(app.add_option(name, names, help)
                   ->type_name(type)
                   ->delimiter(',')
                   ->expected(1)
                   ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll));
  };
  add(whole_number(app.add_option("--max-gap", flags.max_gap,
                                  "Fill gaps of at most N frames per marker axis with a cubic "
                                  "spline (not-a-knot, through all valid samples); longer gaps "
                                  "stay missing")
                       ->type_name("N"),
                   0, kMaxFrameCount));
  flags.cutoff_option =
      add(real_number(app.add_option("--cutoff", flags.cutoff_hz,
                                     "Zero-phase low-pass at HZ (below half the take's rate; "
                                     "--filter says which); 0: none. Default: 10 Hz on takes at "
                                     "40 Hz and above, none below")
                          ->type_name("HZ"),
                      0.0, 1e6));
  flags.no_filter_option =
      add(app.add_flag("--no-filter", flags.no_filter, "No low-pass (the same as --cutoff 0)")
              ->excludes(flags.cutoff_option));
  flags.order_option = add(whole_number(
      app.add_option("--order", flags.order, "Butterworth order (default 4)")->type_name("N"), 1,
      12));
  flags.filter_option = add(
      app.add_option("--filter", flags.filter,
                     "adaptive (default): the Butterworth at rest and in slow motion, a 3x wider "
                     "band (at most 0.8 Nyquist) inside fast events, so blinks close and lips "
                     "meet; butterworth: the plain Butterworth everywhere. Both zero-phase")
          ->type_name("adaptive|butterworth")
          ->check(CLI::IsMember(tools::filter_type_names())));
  CLI::Option* stable =
      add_names("--stable", flags.stable,
                "Head stabilisation: least-squares rigid fit of these head-rigid markers "
                "(>= 3, comma separated) to their positions at rest",
                "A,B,C,...");
  add(app.add_option("--stable-preset", flags.stable_preset,
                     "Stable markers of a marker set: facerobot (LEar, REar, RBHD, LBHD, "
                     "LForehead, RForehead, NoseBridge, NoseTip)")
          ->type_name("SET")
          ->check(CLI::IsMember({"facerobot"}))
          ->excludes(stable));
  CLI::Option* jaw = add_names("--jaw", flags.jaw,
                               "Jaw removal: the jaw markers, chin first, then the left and right "
                               "jaw ends (>= 3, comma separated)",
                               "CHIN,LJAW,RJAW");
  CLI::Option* lip =
      add_names("--lower-lip", flags.lower_lip,
                "Markers riding on the jaw (comma separated): expressed in the jaw's "
                "rest frame",
                "M1,M2,...");
  add(app.add_option("--jaw-preset", flags.jaw_preset,
                     "Jaw and lower-lip markers of a marker set: facerobot (Chin, LJawEnd, "
                     "RJawEnd; LipLower, LLipLowerBend, RLipLowerBend)")
          ->type_name("SET")
          ->check(CLI::IsMember({"facerobot"}))
          ->excludes(jaw)
          ->excludes(lip));
  add(app.add_option("--jaw-method", flags.jaw_method,
                     "rigid (default): undo the jaw's rigid motion since rest; thesis: turn the "
                     "children back by the chin's turn about the line through the jaw ends "
                     "(Foley 2012, corrected; needs jaw-end markers at the hinge)")
          ->type_name("rigid|thesis")
          ->check(CLI::IsMember(tools::jaw_method_names())));
}

void add_rest_flags(CLI::App& app, CleaningFlags& flags) {
  const std::string group = "Rest (neutral) pose";
  flags.rest_frame_option = whole_number(
      app.add_option("--rest-frame", flags.rest_frame,
                     "The neutral frame: 0-based row of the (first) take (default 0, the first "
                     "frame). Stabilisation references and profile rests come from it")
          ->type_name("N")
          ->group(group),
      0, kMaxFrameCount);
  flags.rest_range_option =
      app.add_option("--rest-range", flags.rest_range,
                     "The neutral pose is the mean over frames A..B (0-based, inclusive): one "
                     "noisy frame then biases nothing")
          ->type_name("A:B")
          ->group(group)
          ->excludes(flags.rest_frame_option);
  flags.options.push_back(flags.rest_frame_option);
  flags.options.push_back(flags.rest_range_option);
}

bool any_cleaning_flag_given(const CleaningFlags& flags) {
  return std::any_of(flags.options.begin(), flags.options.end(),
                     [](const CLI::Option* option) { return option->count() > 0; });
}

tools::CleanSettings cleaning_settings(const CleaningFlags& flags) {
  tools::CleanSettings s;
  s.max_gap = flags.max_gap;
  low_pass_settings(flags, s);
  s.filter = tools::filter_type_from_name(flags.filter).value_or(tools::FilterType::adaptive);
  s.stable = flags.stable_preset == "facerobot" ? tools::facerobot_stable_markers() : flags.stable;
  if (flags.jaw_preset == "facerobot") {
    s.jaw = tools::facerobot_jaw_markers();
    s.lower_lip = tools::facerobot_lower_lip_markers();
  } else {
    s.jaw = flags.jaw;
    s.lower_lip = flags.lower_lip;
  }
  for (const std::vector<std::string>* list : {&s.stable, &s.jaw, &s.lower_lip})
    for (const std::string& name : *list)
      if (name.empty()) throw UsageError{"empty marker name in a marker list (a stray comma?)"};
  if (!s.stable.empty() && s.stable.size() < 3)
    throw UsageError{"--stable needs at least 3 markers, " + std::to_string(s.stable.size()) +
                     " given"};
  if (!s.jaw.empty() && s.jaw.size() < 3)
    throw UsageError{"--jaw needs at least 3 markers (chin, left and right jaw ends), " +
                     std::to_string(s.jaw.size()) + " given"};
  if (!s.jaw.empty() && s.lower_lip.empty()) throw UsageError{"--jaw needs --lower-lip"};
  if (s.jaw.empty() && !s.lower_lip.empty()) throw UsageError{"--lower-lip needs --jaw"};
  s.jaw_method = tools::jaw_method_from_name(flags.jaw_method).value_or(tools::JawMethod::rigid);
  if (flags.rest_range_option && flags.rest_range_option->count() > 0) {
    if (!parse_range(flags.rest_range, s.rest.first, s.rest.last))
      throw UsageError{"--rest-range \"" + flags.rest_range +
                       "\": expected A:B, two 0-based frame numbers up to " +
                       std::to_string(kMaxFrameCount) + " (e.g. 0:59)"};
    if (s.rest.last < s.rest.first)
      throw UsageError{"--rest-range \"" + flags.rest_range + "\": B is before A"};
  } else {
    s.rest.first = s.rest.last = flags.rest_frame;
  }
  return s;
}

void keep_heap_for_batch_work() {
#if defined(__GLIBC__)
  mallopt(M_TRIM_THRESHOLD, 512 << 20);
  mallopt(M_TOP_PAD, 4 << 20);
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
#endif
}

namespace {

// The low-pass line of print_clean_report (`s` at the take's rate).
void print_low_pass(std::FILE* out, const tools::Take& take, const tools::CleanSettings& s,
                    const tools::CleanReport& r) {
  const char* chosen = s.default_filter ? "default; " : "";
  if (s.cutoff_hz > 0.0 && s.filter == tools::FilterType::adaptive) {
    tools::EventFilter events;
    tools::design_event_filter(s.order, s.cutoff_hz, take.data_rate_hz, events, nullptr);
    std::fprintf(out,
                 "  low-pass (%sadaptive: Butterworth order %d, %g Hz, %g Hz in fast events, "
                 "zero-phase): %zu runs filtered (%zu shorter than the padding), %zu samples "
                 "in fast events\n",
                 chosen, s.order, s.cutoff_hz, events.fast_cutoff_hz, r.filter_runs,
                 r.filter_runs_short, r.filter_event_samples);
  } else if (s.cutoff_hz > 0.0) {
    std::fprintf(out,
                 "  low-pass (%sButterworth order %d, %g Hz, zero-phase): %zu runs filtered "
                 "(%zu shorter than the padding)\n",
                 chosen, s.order, s.cutoff_hz, r.filter_runs, r.filter_runs_short);
  } else if (s.default_filter) {
    std::fprintf(out, "  low-pass: off (%s)\n",
                 tools::default_filter_note(s, take.data_rate_hz).c_str());
  } else {
    std::fprintf(out, "  low-pass: off\n");
  }
}

}  // namespace

void print_clean_report(std::FILE* out, const tools::Take& take,
                        const tools::CleanSettings& settings, const tools::CleanReport& r) {
  const tools::CleanSettings s = tools::settings_for_rate(settings, take.data_rate_hz);
  const std::string unit = tools::unit_name(take.units);
  if (s.max_gap > 0)
    std::fprintf(out,
                 "  gap fill (cubic spline, max %zu frames): %zu gaps filled (%zu samples), "
                 "%zu left (%zu samples), per marker axis\n",
                 s.max_gap, r.gaps_filled, r.samples_filled, r.gaps_left, r.samples_left);
  else
    std::fprintf(out, "  gap fill: off (%zu gaps, %zu samples missing, per marker axis)\n",
                 r.gaps_left, r.samples_left);
  const std::vector<tools::Gap> left = marker_gaps(r, false);
  const std::size_t shown = std::min<std::size_t>(left.size(), 8);
  for (std::size_t i = 0; i < shown; ++i) {
    const tools::Gap& g = left[i];
    std::fprintf(out, "    left: %s frames %zu..%zu (%zu frames, %s)\n",
                 take.marker_names[g.marker].c_str(), g.start, g.start + g.length - 1, g.length,
                 gap_outcome_name(g.outcome));
  }
  if (left.size() > shown) std::fprintf(out, "    ... and %zu more\n", left.size() - shown);
  print_low_pass(out, take, s, r);
  if (!s.stable.empty()) {
    std::fprintf(out,
                 "  stabilisation (%zu markers): %zu frames stabilised, %zu failed; residual "
                 "RMS per frame median %.4f %s, max %.4f %s\n",
                 s.stable.size(), r.frames_stabilised, r.frames_unstabilised,
                 tools::median_of(r.stabilise_rms), unit.c_str(), tools::max_of(r.stabilise_rms),
                 unit.c_str());
    if (r.frames_unstabilised > 0) {
      std::fprintf(out, "    unstabilised frames (fewer than 3 stable markers):");
      for (std::size_t i = 0; i < r.unstabilised_frames.size() && i < 10; ++i)
        std::fprintf(out, " %zu", r.unstabilised_frames[i]);
      std::fprintf(out, "%s\n", r.frames_unstabilised > 10 ? " ..." : "");
    }
  } else {
    std::fprintf(out, "  stabilisation: off\n");
  }
  if (!s.jaw.empty())
    std::fprintf(out, "  jaw removal (%s, %zu jaw markers, %zu children): %zu frames failed\n",
                 tools::jaw_method_name(s.jaw_method), s.jaw.size(), s.lower_lip.size(),
                 r.frames_jaw_failed);
  else std::fprintf(out, "  jaw removal: off\n");
}

std::string clean_report_json(const tools::Take& take, const tools::CleanSettings& settings,
                              const tools::CleanReport& r) {
  const tools::CleanSettings s = tools::settings_for_rate(settings, take.data_rate_hz);
  nlohmann::ordered_json j;
  j["frames"] = take.frame_count();
  j["markers"] = take.marker_count();
  j["gap_fill"] = {{"max_gap", s.max_gap},
                   {"gaps_filled", r.gaps_filled},
                   {"samples_filled", r.samples_filled},
                   {"gaps_left", r.gaps_left},
                   {"samples_left", r.samples_left}};
  j["filter"] = s.cutoff_hz > 0.0
                    ? nlohmann::ordered_json{{"type", tools::filter_type_name(s.filter)},
                                             {"order", s.order},
                                             {"cutoff_hz", s.cutoff_hz},
                                             {"runs", r.filter_runs},
                                             {"runs_short_padding", r.filter_runs_short},
                                             {"event_samples", r.filter_event_samples}}
                    : nlohmann::ordered_json();
  j["filter_choice"] = tools::filter_choice_name(s);
  if (s.default_filter) j["filter_note"] = tools::default_filter_note(s, take.data_rate_hz);
  j["stabilisation"] =
      s.stable.empty() ? nlohmann::ordered_json()
                       : nlohmann::ordered_json{{"frames_stabilised", r.frames_stabilised},
                                                {"frames_failed", r.frames_unstabilised},
                                                {"rms_median", tools::median_of(r.stabilise_rms)},
                                                {"rms_max", tools::max_of(r.stabilise_rms)}};
  j["hierarchy"] = s.jaw.empty()
                       ? nlohmann::ordered_json()
                       : nlohmann::ordered_json{{"method", tools::jaw_method_name(s.jaw_method)},
                                                {"frames_failed", r.frames_jaw_failed}};
  return j.dump(2) + "\n";
}

}  // namespace romface::cli
