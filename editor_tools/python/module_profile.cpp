// The romface Python module's take reading and profile building (docs/python.md): load_take with
// the reading flags of every `romface` command that reads a take (cli/take_flags.cpp), and
// profile_from_takes, the `romface profile` stage (cli/cmd_profile.cpp) with its cleaning flags
// (cli/cleaning_flags.cpp) as keyword arguments of the same names in snake_case. The work is the
// tools' own: tools::load_take and pipeline::ProfileBuilder; this file only turns keywords into
// their options, refusing a bad one with ValueError naming it.
#include <pybind11/stl.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <utility>

#include "clean.h"  // the FaceRobot presets
#include "cli_io.h"
#include "errors.h"
#include "module.h"
#include "profile_build.h"

namespace romface_python {
namespace {

namespace tools = romface::tools;
namespace pipeline = romface::pipeline;

// The largest frame count or 0-based frame index a keyword takes: the tools' (2^31 - 1,
// cli/number_flags.h kMaxFrameCount).
constexpr long long kMaxFrameCount = 2147483647;

// ---- reading flags

struct ReadingFlags {
  tools::TakeReadOptions options;
  bool subject = false, rate_from = false, keep_origin = false;  // given
};

ReadingFlags reading_flags(const std::optional<std::string>& subject,
                           const std::optional<std::string>& rate_from, bool keep_origin) {
  ReadingFlags flags;
  if (subject) {
    if (subject->empty())
      throw py::value_error("subject=\"\": empty (leave it out to keep every subject)");
    flags.options.subject = *subject;
    flags.subject = true;
  }
  if (rate_from) {
    if (*rate_from != "header" && *rate_from != "time")
      throw py::value_error("rate_from=\"" + *rate_from + "\": expected \"header\" or \"time\"");
    flags.options.rate_from =
        *rate_from == "time" ? tools::RateSource::time : tools::RateSource::header;
    flags.rate_from = true;
  }
  flags.options.origin_is_missing = !keep_origin;
  flags.keep_origin = keep_origin;
  return flags;
}

// Reads `path` as every command does (cli/take_flags.cpp read_take), the interpreter lock
// released; a flag for another format and the take's own warnings become Python warnings.
void read_take(const std::string& path, const ReadingFlags& flags, tools::Take& take) {
  tools::TakeError error;
  bool ok = false;
  {
    py::gil_scoped_release release;
    ok = tools::load_take(path, take, error, flags.options, &pipeline::worker_pool());
  }
  if (!ok) raise_error(0, error.file, error.to_string());
  const std::string format = tools::format_name(take.format);
  if (take.format != tools::TakeFormat::c3d) {
    if (flags.subject) warn("subject is for C3D files; " + path + " is " + format + ": ignored");
    if (flags.keep_origin)
      warn("keep_origin is for C3D files; " + path + " is " + format + ": ignored");
  }
  if (take.format != tools::TakeFormat::trc && flags.rate_from)
    warn("rate_from is for TRC files; " + path + " is " + format + ": ignored");
  for (const std::string& warning : take.warnings) warn(warning);
}

PyTake load_take(const std::string& path, const std::optional<std::string>& subject,
                 const std::optional<std::string>& rate_from, bool keep_origin) {
  const ReadingFlags flags = reading_flags(subject, rate_from, keep_origin);
  auto take = std::make_shared<tools::Take>();
  read_take(path, flags, *take);
  return take_view(std::move(take), path, false);
}

// ---- cleaning flags

// The keyword arguments of profile_from_takes, as given (nullopt: left out).
struct CleaningArgs {
  long long max_gap = 0;
  std::optional<double> cutoff;
  bool no_filter = false;
  std::optional<long long> order;
  std::optional<std::string> filter;
  std::optional<std::vector<std::string>> stable, jaw, lower_lip;
  std::optional<std::string> stable_preset, jaw_preset;
  std::string jaw_method = "rigid";
  std::optional<long long> rest_frame;
  py::object rest_range;  // None, "A:B" or (A, B)
  std::string range = "minmax";
  py::object minmax_markers;  // "auto", "none" or a list of names
};

long long whole(long long value, const char* name, long long min, long long max) {
  if (value < min || value > max)
    throw py::value_error(std::string(name) + "=" + std::to_string(value) +
                          ": expected a whole number from " + std::to_string(min) + " to " +
                          std::to_string(max));
  return value;
}

std::string one_of(const std::string& value, const char* name,
                   const std::vector<std::string>& names) {
  if (std::find(names.begin(), names.end(), value) != names.end()) return value;
  std::string list;
  for (const std::string& n : names) list += (list.empty() ? "" : ", ") + ("\"" + n + "\"");
  throw py::value_error(std::string(name) + "=\"" + value + "\": expected one of " + list);
}

void exclusive(bool a, const char* a_name, bool b, const char* b_name) {
  if (a && b) throw py::value_error(std::string(a_name) + " and " + b_name + " exclude each other");
}

// The low-pass keywords (cli/cleaning_flags.cpp low_pass_settings).
void low_pass(const CleaningArgs& a, tools::CleanSettings& s) {
  exclusive(a.no_filter, "no_filter", bool(a.cutoff), "cutoff");
  if (a.cutoff && (!std::isfinite(*a.cutoff) || *a.cutoff < 0.0 || *a.cutoff > 1e6))
    throw py::value_error("cutoff=" + std::string(py::str(py::float_(*a.cutoff))) +
                          ": expected a number of Hz from 0 to 1e6 (0: no low-pass)");
  const bool off = a.no_filter || (a.cutoff && *a.cutoff == 0.0);
  if (off && (a.order || a.filter))
    throw py::value_error(std::string(a.order ? "order" : "filter") + " shapes the low-pass, and " +
                          (a.no_filter ? "no_filter=True" : "cutoff=0") + " turns it off");
  s.default_filter = !off && !a.cutoff;
  s.cutoff_hz = off ? 0.0 : s.default_filter ? tools::kDefaultCutoffHz : *a.cutoff;
  s.order = a.order ? int(whole(*a.order, "order", 1, 12)) : tools::kDefaultFilterOrder;
  s.filter =
      a.filter
          ? *tools::filter_type_from_name(one_of(*a.filter, "filter", tools::filter_type_names()))
          : tools::FilterType::adaptive;
}

// The marker lists and their presets.
void marker_lists(const CleaningArgs& a, tools::CleanSettings& s) {
  exclusive(bool(a.stable), "stable", bool(a.stable_preset), "stable_preset");
  exclusive(bool(a.jaw), "jaw", bool(a.jaw_preset), "jaw_preset");
  exclusive(bool(a.lower_lip), "lower_lip", bool(a.jaw_preset), "jaw_preset");
  if (a.stable_preset) one_of(*a.stable_preset, "stable_preset", {"facerobot"});
  if (a.jaw_preset) one_of(*a.jaw_preset, "jaw_preset", {"facerobot"});
  s.stable = a.stable_preset ? romface::tools::facerobot_stable_markers()
                             : (a.stable ? *a.stable : std::vector<std::string>{});
  s.jaw = a.jaw_preset ? romface::tools::facerobot_jaw_markers()
                       : (a.jaw ? *a.jaw : std::vector<std::string>{});
  s.lower_lip = a.jaw_preset ? romface::tools::facerobot_lower_lip_markers()
                             : (a.lower_lip ? *a.lower_lip : std::vector<std::string>{});
  const std::pair<const char*, const std::vector<std::string>*> lists[] = {
      {"stable", &s.stable}, {"jaw", &s.jaw}, {"lower_lip", &s.lower_lip}};
  for (const auto& list : lists)
    for (const std::string& name : *list.second)
      if (name.empty()) throw py::value_error(std::string(list.first) + ": an empty marker name");
  if (!s.stable.empty() && s.stable.size() < 3)
    throw py::value_error("stable needs at least 3 markers, " + std::to_string(s.stable.size()) +
                          " given");
  if (!s.jaw.empty() && s.jaw.size() < 3)
    throw py::value_error("jaw needs at least 3 markers (chin, left and right jaw ends), " +
                          std::to_string(s.jaw.size()) + " given");
  if (!s.jaw.empty() && s.lower_lip.empty()) throw py::value_error("jaw needs lower_lip");
  if (s.jaw.empty() && !s.lower_lip.empty()) throw py::value_error("lower_lip needs jaw");
  s.jaw_method =
      *tools::jaw_method_from_name(one_of(a.jaw_method, "jaw_method", tools::jaw_method_names()));
}

// rest_frame=N or rest_range="A:B" / (A, B).
void rest_choice(const CleaningArgs& a, tools::CleanSettings& s) {
  const long long max = kMaxFrameCount;
  exclusive(bool(a.rest_frame), "rest_frame", !a.rest_range.is_none(), "rest_range");
  if (a.rest_range.is_none()) {
    s.rest.first = s.rest.last = std::size_t(whole(a.rest_frame.value_or(0), "rest_frame", 0, max));
    return;
  }
  long long first = 0, last = 0;
  const std::string text = py::str(a.rest_range);
  const auto bad = [&text]() {
    return py::value_error("rest_range=" + text +
                           ": expected \"A:B\" or (A, B), two 0-based frame numbers (e.g. 0:29)");
  };
  if (py::isinstance<py::str>(a.rest_range)) {
    const std::size_t colon = text.find(':');
    const auto digits = [](const std::string& part) {
      return !part.empty() && part.size() <= 18 &&
             part.find_first_not_of("0123456789") == std::string::npos;
    };
    if (colon == std::string::npos || !digits(text.substr(0, colon)) ||
        !digits(text.substr(colon + 1)))
      throw bad();
    first = std::stoll(text.substr(0, colon));
    last = std::stoll(text.substr(colon + 1));
  } else {
    try {
      const auto pair = a.rest_range.cast<std::pair<long long, long long>>();
      first = pair.first;
      last = pair.second;
    } catch (const py::cast_error&) {
      throw bad();
    }
  }
  s.rest.first = std::size_t(whole(first, "rest_range's A", 0, max));
  s.rest.last = std::size_t(whole(last, "rest_range's B", 0, max));
  if (s.rest.last < s.rest.first) throw py::value_error("rest_range=" + text + ": B is before A");
}

// range= and minmax_markers= (cli/cmd_profile.cpp range_choice).
tools::RangeChoice range_choice(const CleaningArgs& a) {
  tools::RangeChoice range;
  std::string error;
  if (!tools::range_choice_from_string(a.range, range, error))
    throw py::value_error("range=" + error);
  if (py::isinstance<py::str>(a.minmax_markers)) {
    const std::string choice = a.minmax_markers.cast<std::string>();
    one_of(choice, "minmax_markers", {"auto", "none"});
    range.eyelids_minmax = choice == "auto";
    return range;
  }
  try {
    range.minmax_markers = a.minmax_markers.cast<std::vector<std::string>>();
  } catch (const py::cast_error&) {
    throw py::type_error("minmax_markers must be \"auto\", \"none\" or a list of marker names");
  }
  range.eyelids_minmax = false;
  for (const std::string& name : range.minmax_markers)
    if (name.empty()) throw py::value_error("minmax_markers: an empty marker name");
  return range;
}

std::string joined(const std::vector<std::string>& paths) {
  std::string out;
  for (const std::string& p : paths) out += (out.empty() ? "" : ", ") + p;
  return out;
}

// The `romface profile` stage on `paths` (cli/cmd_profile.cpp run_profile, without its printing
// and --clean-out): every take read, cleaned and added to one ProfileBuilder.
PyProfile build_profile(const std::vector<std::string>& paths, const CleaningArgs& args,
                        const ReadingFlags& reading) {
  if (paths.empty()) throw py::value_error("paths: no take given");
  tools::CleanSettings settings;
  settings.max_gap = std::size_t(whole(args.max_gap, "max_gap", 0, kMaxFrameCount));
  low_pass(args, settings);
  marker_lists(args, settings);
  rest_choice(args, settings);
  const tools::RangeChoice range = range_choice(args);
  pipeline::ProfileBuilder builder(settings, range, &pipeline::worker_pool());
  std::vector<tools::Take> takes(paths.size());
  std::vector<std::string> warnings;
  nlohmann::ordered_json profile;
  std::string culprit;
  try {
    for (std::size_t t = 0; t < takes.size(); ++t) {
      culprit = paths[t];
      read_take(paths[t], reading, takes[t]);
      if (takes[t].frame_count() == 0)
        throw pipeline::DataError{paths[t] + ": the take has no frames"};
      py::gil_scoped_release release;
      builder.add_take(takes[t], paths[t]);
    }
    culprit = joined(paths);
    py::gil_scoped_release release;
    profile = builder.build(warnings);
  } catch (const pipeline::DataError& e) {
    raise_error(0, culprit, e.message);
  }
  for (const std::string& warning : warnings) warn(warning);
  return PyProfile(profile.dump(2) + "\n", "the profile of " + joined(paths));
}

}  // namespace

void register_reading(py::module_& m) {
  m.def("load_take", &load_take, py::arg("path"), py::kw_only(), py::arg("subject") = py::none(),
        py::arg("rate_from") = py::none(), py::arg("keep_origin") = false,
        "Reads a TRC, C3D or .take file (its format from its bytes, as every romface command "
        "does). Keywords, the reading flags of the romface commands: subject (C3D: keep only "
        "this subject's points, their labels without the \"NAME:\" prefix), rate_from (TRC: "
        "\"header\", the default, or \"time\": the rate from the Time column when it disagrees "
        "with DataRate), keep_origin (C3D: samples at exactly (0, 0, 0) are data, not missing). "
        "A flag for another format is ignored with a UserWarning, as are the reader's warnings. "
        "Raises romface.Error naming the file, line and culprit; ValueError naming a bad flag.");
}

void register_profile_building(py::module_& m) {
  m.def(
      "profile_from_takes",
      [](const std::vector<std::string>& paths, long long max_gap, std::optional<double> cutoff,
         bool no_filter, std::optional<long long> order, std::optional<std::string> filter,
         std::optional<std::vector<std::string>> stable, std::optional<std::string> stable_preset,
         std::optional<std::vector<std::string>> jaw,
         std::optional<std::vector<std::string>> lower_lip, std::optional<std::string> jaw_preset,
         const std::string& jaw_method, std::optional<long long> rest_frame, py::object rest_range,
         const std::string& range, py::object minmax_markers, std::optional<std::string> subject,
         std::optional<std::string> rate_from, bool keep_origin) {
        const CleaningArgs args{max_gap,    cutoff,     no_filter,  order,         filter,
                                stable,     jaw,        lower_lip,  stable_preset, jaw_preset,
                                jaw_method, rest_frame, rest_range, range,         minmax_markers};
        return build_profile(paths, args, reading_flags(subject, rate_from, keep_origin));
      },
      py::arg("paths"), py::kw_only(), py::arg("max_gap") = 0, py::arg("cutoff") = py::none(),
      py::arg("no_filter") = false, py::arg("order") = py::none(), py::arg("filter") = py::none(),
      py::arg("stable") = py::none(), py::arg("stable_preset") = py::none(),
      py::arg("jaw") = py::none(), py::arg("lower_lip") = py::none(),
      py::arg("jaw_preset") = py::none(), py::arg("jaw_method") = "rigid",
      py::arg("rest_frame") = py::none(), py::arg("rest_range") = py::none(),
      py::arg("range") = "minmax", py::arg("minmax_markers") = "auto",
      py::arg("subject") = py::none(), py::arg("rate_from") = py::none(),
      py::arg("keep_origin") = false,
      "The romface profile stage: the takes (TRC, C3D or .take; rest frames refer to the first) "
      "read, cleaned and measured into a profile held in memory (Profile.save writes the JSON "
      "romface profile writes for the same takes and flags). Keywords, romface profile's flags "
      "in snake_case: max_gap (frames), cutoff (Hz; default: the default low-pass), no_filter, "
      "order, filter (\"adaptive\"|\"butterworth\"), stable (marker names), stable_preset "
      "(\"facerobot\"), jaw, lower_lip, jaw_preset, jaw_method (\"rigid\"|\"thesis\"), "
      "rest_frame, rest_range (\"A:B\" or (A, B)), range (\"minmax\"|\"percentile:P\"), "
      "minmax_markers (\"auto\"|\"none\"|names), and the reading flags subject, rate_from, "
      "keep_origin. A bad flag raises ValueError naming it; a take the stage refuses raises "
      "romface.Error naming it.");
}

}  // namespace romface_python
