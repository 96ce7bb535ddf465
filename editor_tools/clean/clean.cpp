// The cleaning pipeline and the profile builder. Signal steps (gap fill, low-pass) are the tools'
// own; head stabilisation and jaw removal go through the runtime (romface_profile_prepare_frame)
// with a provisional profile, so the tools never re-implement the runtime's math.
#include "clean.h"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <memory>
#include <set>

#include "big_alloc.h"
#include "butterworth.h"
#include "event_filter.h"
#include "json_text.h"
#include "parallel.h"
#include "romface/romface.h"

namespace romface::tools {

namespace {

using Json = nlohmann::json;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct ProfileDeleter {
  void operator()(romface_profile* profile) const { romface_profile_destroy(profile); }
};
using ProfilePtr = std::unique_ptr<romface_profile, ProfileDeleter>;

std::string quote(const std::string& text) { return "\"" + text + "\""; }

std::string frames_text(const RestChoice& rest) {
  return rest.first == rest.last
             ? "frame " + std::to_string(rest.first)
             : "frames " + std::to_string(rest.first) + ".." + std::to_string(rest.last);
}

std::string not_in_take(const Take& take, const std::string& what, const std::string& name) {
  std::string message = what + " marker " + quote(name) + " is not in the take";
  const std::string near = closest_name(take.marker_names, name);
  if (!near.empty()) message += " (did you mean " + quote(near) + "?)";
  return message;
}

bool finite3(const double* p) {
  return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]);
}

Json vec3(const double* p) { return Json::array({p[0], p[1], p[2]}); }

// Mean of marker m over frames [first, last] where it is present. False if it never is.
bool mean_position(const Take& take, std::size_t m, const RestChoice& rest, double out[3]) {
  double sum[3] = {0, 0, 0};
  std::size_t n = 0;
  for (std::size_t f = rest.first; f <= rest.last && f < take.frame_count(); ++f) {
    const double* p = take.position(f, m);
    if (!finite3(p)) continue;
    for (int k = 0; k < 3; ++k) sum[k] += p[k];
    ++n;
  }
  if (n == 0) return false;
  for (int k = 0; k < 3; ++k) out[k] = sum[k] / double(n);
  return true;
}

// The frame nearest to the rest choice where marker m is present, or false.
bool nearest_present(const Take& take, std::size_t m, const RestChoice& rest, std::size_t& frame) {
  const std::size_t frames = take.frame_count();
  for (std::size_t d = 1; d < frames; ++d) {
    if (rest.first >= d && take.present(rest.first - d, m)) {
      frame = rest.first - d;
      return true;
    }
    if (rest.last + d < frames && take.present(rest.last + d, m)) {
      frame = rest.last + d;
      return true;
    }
    if (rest.first < d && rest.last + d >= frames) break;
  }
  return false;
}

// Indices in `take` of `names` (all known: check_settings ran).
std::vector<std::size_t> indices_of(const Take& take, const std::vector<std::string>& names) {
  std::vector<std::size_t> out;
  for (const std::string& name : names) out.push_back(*take.find_marker(name));
  return out;
}

bool check_marker_list(const Take& take, const std::vector<std::string>& names,
                       const std::string& what, std::size_t minimum, std::size_t maximum,
                       std::string& error) {
  if (names.size() < minimum) {
    error = what + " markers: " + std::to_string(names.size()) + " given, at least " +
            std::to_string(minimum) + " needed";
    return false;
  }
  if (names.size() > maximum) {
    error = what + " markers: " + std::to_string(names.size()) + " given, at most " +
            std::to_string(maximum) + " (the rigid fit's limit)";
    return false;
  }
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (!take.find_marker(names[i])) {
      error = not_in_take(take, what, names[i]);
      return false;
    }
    for (std::size_t j = 0; j < i; ++j)
      if (names[j] == names[i]) {
        error = what + " marker " + quote(names[i]) + " is listed twice";
        return false;
      }
  }
  return true;
}

// Loads a runtime profile from JSON; the runtime's message on failure.
bool load_runtime_profile(const Json& json, ProfilePtr& out, std::string& error) {
  const std::string text = json.dump();
  romface_load_desc desc{};
  desc.source_name = "preparation profile";
  romface_profile* profile = nullptr;
  romface_error runtime_error{};
  if (romface_profile_load_memory(text.data(), text.size(), &desc, &profile, &runtime_error) !=
      ROMFACE_OK) {
    error = runtime_error.message;
    return false;
  }
  out.reset(profile);
  return true;
}

// --- cleaning block (JSON) helpers -------------------------------------------------------------

struct BlockReader {
  std::string& error;

  bool fail(const std::string& path, const std::string& what) {
    error = path + ": " + what;
    return false;
  }

  bool keys(const Json& object, const std::string& path, std::initializer_list<const char*> known) {
    if (!object.is_object()) return fail(path, "expected an object");
    for (auto it = object.begin(); it != object.end(); ++it) {
      const std::string& key = it.key();
      if (!key.empty() && key[0] == '_') continue;
      bool found = false;
      for (const char* k : known) found = found || key == k;
      if (!found) {
        std::vector<std::string> names(known.begin(), known.end());
        std::string message = "unknown key " + quote(key);
        const std::string near = closest_name(names, key);
        if (!near.empty()) message += " (did you mean " + quote(near) + "?)";
        return fail(path, message);
      }
    }
    return true;
  }

  bool count(const Json& value, const std::string& path, std::size_t& out) {
    if (!value.is_number_integer() && !value.is_number_unsigned())
      return fail(path, "expected a non-negative integer");
    if (value.is_number_integer() && value.get<long long>() < 0)
      return fail(path, "expected a non-negative integer, found " + value.dump());
    out = value.get<std::size_t>();
    return true;
  }

  bool number(const Json& value, const std::string& path, double& out) {
    if (!value.is_number())
      return fail(path, "expected a number, found " + json_text::describe(value));
    out = value.get<double>();
    if (!std::isfinite(out)) return fail(path, "expected a finite number");
    return true;
  }

  bool names(const Json& value, const std::string& path, std::vector<std::string>& out) {
    if (!value.is_array())
      return fail(path, "expected an array of marker names, found " + json_text::describe(value));
    out.clear();
    for (std::size_t i = 0; i < value.size(); ++i) {
      if (!value[i].is_string() || value[i].get<std::string>().empty())
        return fail(json_text::index_path(path, i), "expected a non-empty marker name");
      out.push_back(value[i].get<std::string>());
    }
    return true;
  }

  bool string_is(const Json& value, const std::string& path,
                 const std::vector<std::string>& allowed, std::string& out) {
    if (!value.is_string())
      return fail(path, "expected a string, found " + json_text::describe(value));
    out = value.get<std::string>();
    std::string list;
    for (const std::string& a : allowed) {
      if (out == a) return true;
      list += (list.empty() ? "" : ", ") + quote(a);
    }
    return fail(path, quote(out) + " is not one of " + list);
  }
};

const Json* member(const Json& object, const char* key) {
  const auto it = object.find(key);
  return it == object.end() || it->is_null() ? nullptr : &*it;
}

// The order statistics sorted[k] and sorted[k + 1] (the latter only if k + 1 < size) of
// `values`, exactly as sorting would give them. A tail rank (k or size - k small, as for the
// 0.5 / 99.5 percentiles) keeps the candidates in a bounded heap: one pass, nearly every value
// rejected by a single comparison. Other ranks use nth_element. `values` may be reordered;
// `heap` is scratch.
void order_statistics(std::vector<double>& values, std::size_t k, std::vector<double>& heap,
                      double& at_k, double& after_k) {
  const std::size_t n = values.size();
  const std::size_t from_top = n - 1 - k;  // sorted[k] is the from_top-th largest (0-based)
  const std::size_t tail = std::min(k, from_top) + 2;
  if (tail <= n / 16) {
    heap.clear();
    if (k <= from_top) {
      // Keep the k + 2 smallest in a max-heap (the top is the largest kept).
      const std::size_t keep = std::min(k + 2, n);
      heap.assign(values.begin(), values.begin() + std::ptrdiff_t(keep));
      std::make_heap(heap.begin(), heap.end());
      for (std::size_t i = keep; i < n; ++i) {
        if (values[i] < heap.front()) {
          std::pop_heap(heap.begin(), heap.end());
          heap.back() = values[i];
          std::push_heap(heap.begin(), heap.end());
        }
      }
      std::sort_heap(heap.begin(), heap.end());  // ascending: sorted[0 .. keep)
      at_k = heap[k];
      after_k = k + 1 < keep ? heap[k + 1] : at_k;
    } else {
      // Keep the from_top + 1 largest in a min-heap: sorted[k .. n).
      const std::size_t keep = from_top + 1;
      const auto greater = std::greater<double>();
      heap.assign(values.begin(), values.begin() + std::ptrdiff_t(keep));
      std::make_heap(heap.begin(), heap.end(), greater);
      for (std::size_t i = keep; i < n; ++i) {
        if (values[i] > heap.front()) {
          std::pop_heap(heap.begin(), heap.end(), greater);
          heap.back() = values[i];
          std::push_heap(heap.begin(), heap.end(), greater);
        }
      }
      std::sort_heap(heap.begin(), heap.end(), greater);  // descending: sorted[n-1] .. sorted[k]
      at_k = heap[keep - 1];
      after_k = keep >= 2 ? heap[keep - 2] : at_k;
    }
    return;
  }
  std::nth_element(values.begin(), values.begin() + std::ptrdiff_t(k), values.end());
  at_k = values[k];
  after_k =
      k + 1 < n ? *std::min_element(values.begin() + std::ptrdiff_t(k) + 1, values.end()) : at_k;
}

// numpy.percentile (linear) of `values` (valid samples only; reordered). `heap` is scratch.
double percentile(std::vector<double>& values, double p, std::vector<double>& heap) {
  const double rank = p / 100.0 * double(values.size() - 1);
  const std::size_t below = static_cast<std::size_t>(std::floor(rank));
  const double fraction = rank - double(below);
  double low = 0.0, high = 0.0;
  order_statistics(values, below, heap, low, high);
  if (fraction == 0.0 || below + 1 >= values.size()) return low;
  // numpy's _lerp: from the nearer end, so the result is exact at both ends and monotonic.
  const double step = high - low;
  return fraction >= 0.5 ? high - step * (1.0 - fraction) : low + step * fraction;
}

}  // namespace

const char* jaw_method_name(JawMethod method) {
  return method == JawMethod::thesis ? "thesis" : "rigid";
}

const char* filter_type_name(FilterType type) {
  return type == FilterType::butterworth ? "butterworth" : "adaptive";
}

const std::vector<std::string>& jaw_method_names() {
  static const std::vector<std::string> names = {jaw_method_name(JawMethod::rigid),
                                                 jaw_method_name(JawMethod::thesis)};
  return names;
}

std::optional<JawMethod> jaw_method_from_name(std::string_view name) {
  for (const JawMethod method : {JawMethod::rigid, JawMethod::thesis})
    if (name == jaw_method_name(method)) return method;
  return std::nullopt;
}

const std::vector<std::string>& filter_type_names() {
  static const std::vector<std::string> names = {filter_type_name(FilterType::adaptive),
                                                 filter_type_name(FilterType::butterworth)};
  return names;
}

std::optional<FilterType> filter_type_from_name(std::string_view name) {
  for (const FilterType type : {FilterType::adaptive, FilterType::butterworth})
    if (name == filter_type_name(type)) return type;
  return std::nullopt;
}

// Compares what takes effect: the filter order only with a filter, the jaw method only with a
// jaw (the cleaning block does not record settings of a step that is off).
bool CleanSettings::operator==(const CleanSettings& o) const {
  return max_gap == o.max_gap && cutoff_hz == o.cutoff_hz &&
         (cutoff_hz <= 0.0 || (order == o.order && filter == o.filter)) && stable == o.stable &&
         jaw == o.jaw && lower_lip == o.lower_lip && (jaw.empty() || jaw_method == o.jaw_method) &&
         rest == o.rest;
}

CleanSettings settings_for_rate(const CleanSettings& settings, double rate_hz) {
  CleanSettings out = settings;
  if (settings.default_filter)
    out.cutoff_hz = rate_hz >= kDefaultFilterMinRateHz ? kDefaultCutoffHz : 0.0;
  return out;
}

const char* filter_choice_name(const CleanSettings& settings) {
  return settings.default_filter ? "default" : settings.cutoff_hz > 0.0 ? "given" : "off";
}

std::string default_filter_note(const CleanSettings& settings, double rate_hz) {
  if (!settings.default_filter) return std::string();
  char text[256];
  if (rate_hz >= kDefaultFilterMinRateHz)
    std::snprintf(text, sizeof text,
                  "the default low-pass (%g Hz at rates of %g Hz and above, none below)",
                  kDefaultCutoffHz, kDefaultFilterMinRateHz);
  else
    std::snprintf(text, sizeof text,
                  "no low-pass: %g Hz is below %g Hz, the lowest rate the default %g Hz low-pass "
                  "runs at (--cutoff HZ, below half the rate, filters it anyway)",
                  rate_hz, kDefaultFilterMinRateHz, kDefaultCutoffHz);
  return text;
}

bool same_filter_for_takes(const CleanSettings& settings, const std::vector<const Take*>& takes,
                           const std::vector<std::string>& files, std::string& error) {
  if (!settings.default_filter || takes.empty() || takes.size() != files.size()) return true;
  const auto filters = [&](std::size_t t) {
    return settings_for_rate(settings, takes[t]->data_rate_hz).cutoff_hz > 0.0;
  };
  for (std::size_t t = 1; t < takes.size(); ++t) {
    if (filters(t) == filters(0)) continue;
    const std::size_t low = filters(t) ? 0 : t, high = filters(t) ? t : 0;
    char text[512];
    std::snprintf(text, sizeof text,
                  "%s: %g Hz is below %g Hz, where the default %g Hz low-pass does not run, but "
                  "%s (%g Hz) gets it: one profile has one low-pass for all its takes; give "
                  "--cutoff HZ (below half the lowest rate) or --no-filter",
                  files[low].c_str(), takes[low]->data_rate_hz, kDefaultFilterMinRateHz,
                  kDefaultCutoffHz, files[high].c_str(), takes[high]->data_rate_hz);
    error = text;
    return false;
  }
  return true;
}

double median_of(std::vector<float> values) {
  if (values.empty()) return 0.0;
  const std::size_t mid = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + std::ptrdiff_t(mid), values.end());
  const double upper = values[mid];
  if (values.size() % 2 == 1) return upper;
  const double lower = *std::max_element(values.begin(), values.begin() + std::ptrdiff_t(mid));
  return 0.5 * (lower + upper);
}

double max_of(const std::vector<float>& values) {
  return values.empty() ? 0.0 : double(*std::max_element(values.begin(), values.end()));
}

std::string closest_name(const std::vector<std::string>& names, const std::string& name) {
  // The runtime's rule, so the tools and the library suggest the same names.
  std::vector<const char*> candidates;
  candidates.reserve(names.size());
  for (const std::string& n : names) candidates.push_back(n.c_str());
  const int32_t best = romface_suggest_name(name.c_str(), candidates.data(), candidates.size());
  return best < 0 || names[std::size_t(best)] == name ? std::string() : names[std::size_t(best)];
}

nlohmann::json cleaning_to_json(const CleanSettings& s) {
  Json out = Json::object();
  out["gap_fill"] =
      s.max_gap > 0 ? Json{{"method", "cubic_spline"}, {"max_gap", s.max_gap}} : Json();
  out["filter"] = s.cutoff_hz > 0.0 ? Json{{"type", filter_type_name(s.filter)},
                                           {"order", s.order},
                                           {"cutoff_hz", s.cutoff_hz},
                                           {"zero_phase", true}}
                                    : Json();
  out["stabilisation"] = s.stable.empty() ? Json() : Json{{"markers", s.stable}};
  out["hierarchy"] = s.jaw.empty() ? Json()
                                   : Json{{"method", jaw_method_name(s.jaw_method)},
                                          {"jaw_markers", s.jaw},
                                          {"children", s.lower_lip}};
  out["rest"] = Json{{"first_frame", s.rest.first}, {"last_frame", s.rest.last}};
  return out;
}

bool cleaning_from_json(const nlohmann::json& cleaning, CleanSettings& out, std::string& error) {
  BlockReader r{error};
  const std::string root = "cleaning";
  CleanSettings s;
  if (!r.keys(cleaning, root, {"gap_fill", "filter", "stabilisation", "hierarchy", "rest"}))
    return false;
  if (const Json* g = member(cleaning, "gap_fill")) {
    const std::string path = root + ".gap_fill";
    std::string method;
    if (!r.keys(*g, path, {"method", "max_gap"})) return false;
    if (const Json* m = member(*g, "method"))
      if (!r.string_is(*m, path + ".method", {"cubic_spline"}, method)) return false;
    const Json* max_gap = member(*g, "max_gap");
    if (!max_gap) return r.fail(path, "missing \"max_gap\"");
    if (!r.count(*max_gap, path + ".max_gap", s.max_gap)) return false;
  }
  if (const Json* f = member(cleaning, "filter")) {
    const std::string path = root + ".filter";
    // No "type": a profile written before the adaptive filter existed, a Butterworth.
    std::string type = "butterworth";
    if (!r.keys(*f, path, {"type", "order", "cutoff_hz", "zero_phase"})) return false;
    if (const Json* t = member(*f, "type"))
      if (!r.string_is(*t, path + ".type", filter_type_names(), type)) return false;
    s.filter = *filter_type_from_name(type);
    const Json* order = member(*f, "order");
    const Json* cutoff = member(*f, "cutoff_hz");
    if (!cutoff) return r.fail(path, "missing \"cutoff_hz\"");
    if (!r.number(*cutoff, path + ".cutoff_hz", s.cutoff_hz)) return false;
    if (!(s.cutoff_hz > 0.0)) return r.fail(path + ".cutoff_hz", "must be positive");
    if (order) {
      std::size_t n = 0;
      if (!r.count(*order, path + ".order", n)) return false;
      if (n < 1 || n > 12) return r.fail(path + ".order", "must be between 1 and 12");
      s.order = static_cast<int>(n);
    }
    if (const Json* z = member(*f, "zero_phase")) {
      if (!z->is_boolean())
        return r.fail(path + ".zero_phase",
                      "expected true or false, found " + json_text::describe(*z));
      if (!z->get<bool>())
        return r.fail(path + ".zero_phase", "only zero-phase filtering is supported");
    }
  }
  if (const Json* st = member(cleaning, "stabilisation")) {
    const std::string path = root + ".stabilisation";
    if (!r.keys(*st, path, {"markers"})) return false;
    const Json* markers = member(*st, "markers");
    if (!markers) return r.fail(path, "missing \"markers\"");
    if (!r.names(*markers, path + ".markers", s.stable)) return false;
  }
  if (const Json* h = member(cleaning, "hierarchy")) {
    const std::string path = root + ".hierarchy";
    if (!r.keys(*h, path, {"method", "jaw_markers", "children"})) return false;
    std::string method = "rigid";
    if (const Json* m = member(*h, "method"))
      if (!r.string_is(*m, path + ".method", jaw_method_names(), method)) return false;
    s.jaw_method = *jaw_method_from_name(method);
    const Json* jaw = member(*h, "jaw_markers");
    const Json* children = member(*h, "children");
    if (!jaw) return r.fail(path, "missing \"jaw_markers\"");
    if (!children) return r.fail(path, "missing \"children\"");
    if (!r.names(*jaw, path + ".jaw_markers", s.jaw)) return false;
    if (!r.names(*children, path + ".children", s.lower_lip)) return false;
  }
  if (const Json* rest = member(cleaning, "rest")) {
    const std::string path = root + ".rest";
    if (!r.keys(*rest, path, {"first_frame", "last_frame"})) return false;
    const Json* first = member(*rest, "first_frame");
    const Json* last = member(*rest, "last_frame");
    if (!first) return r.fail(path, "missing \"first_frame\"");
    if (!r.count(*first, path + ".first_frame", s.rest.first)) return false;
    s.rest.last = s.rest.first;
    if (last && !r.count(*last, path + ".last_frame", s.rest.last)) return false;
    if (s.rest.last < s.rest.first) return r.fail(path + ".last_frame", "is before first_frame");
  }
  out = s;
  return true;
}

bool check_settings(const Take& take, const CleanSettings& settings, std::string& error) {
  const CleanSettings s = settings_for_rate(settings, take.data_rate_hz);
  const std::size_t frames = take.frame_count();
  if (frames == 0) {
    error = "the take has no frames";
    return false;
  }
  if (s.rest.last < s.rest.first) {
    error = "rest range " + std::to_string(s.rest.first) + ":" + std::to_string(s.rest.last) +
            " ends before it starts";
    return false;
  }
  if (s.rest.last >= frames) {
    error = "rest " + frames_text(s.rest) + " is outside the take (frames 0.." +
            std::to_string(frames - 1) + ")";
    return false;
  }
  if (s.cutoff_hz > 0.0) {
    IirFilter filter;
    std::string why;
    if (!design_butterworth_lowpass(s.order, s.cutoff_hz, take.data_rate_hz, filter, &why)) {
      error = "low-pass filter: " + why;
      return false;
    }
  }
  if (!s.stable.empty() && !check_marker_list(take, s.stable, "stable", 3, kMaxFitMarkers, error))
    return false;
  if (!s.jaw.empty() || !s.lower_lip.empty()) {
    if (s.jaw.empty()) {
      error = "lower-lip markers are given but no jaw markers";
      return false;
    }
    if (s.lower_lip.empty()) {
      error = "jaw markers are given but no lower-lip markers";
      return false;
    }
    if (!check_marker_list(take, s.jaw, "jaw", 3, kMaxFitMarkers, error)) return false;
    if (!check_marker_list(take, s.lower_lip, "lower-lip", 1,
                           std::numeric_limits<std::size_t>::max(), error))
      return false;
    for (const std::string& child : s.lower_lip)
      if (std::find(s.jaw.begin(), s.jaw.end(), child) != s.jaw.end()) {
        error = "lower-lip marker " + quote(child) + " is also a jaw marker";
        return false;
      }
  }
  return true;
}

// Gap fill and low-pass work per marker axis, but positions are frame-major: an axis is a
// stride-3M walk through the whole take. Axes are gathered kFilterLanes at a time into an
// interleaved block (a frame's slice of the block is one cache line, framed by filtfilt's pad
// rows) and written back once. Axes with missing samples are gap filled as a contiguous series;
// an axis that is whole then (the usual case) is low-passed with the others in the block's lanes
// (filtfilt_lanes: the same result as one series at a time, several times faster), an axis that
// still has gaps is low-passed run by run on its own (filtfilt_with_gaps). Results equal
// fill_gaps_cubic(Take&) and lowpass_take (the same per-series arithmetic, same order). The
// adaptive filter runs the lanes through both of its low-passes and blends each axis
// (blend_events); an axis alone goes through event_filter_with_gaps (the same arithmetic).
namespace {

constexpr std::size_t L = kFilterLanes;

// What each block did, merged in block order afterwards (the report does not depend on how
// blocks were spread over threads).
struct BlockReport {
  std::vector<Gap> gaps;
  GapFillStats fill;
  std::size_t runs = 0, runs_short = 0, event_samples = 0;
};

struct SignalScratch {
  BigVector<double> block;     // interleaved lanes with pad rows
  BigVector<double> fast;      // adaptive: the same lanes through the wider band
  std::vector<double> series;  // one axis alone
  EventScratch event;
  GapFillScratch gap_fill;
};

// A worker's lane block, sized once: its capacity at least kBigBlockBytes, so that it is mapped
// with huge pages (big_alloc.h) and faults in as one or two pages, not ~90 small ones per block
// of a 5,747-frame take (a page fault costs 5-20 us on a virtual machine).
void resize_scratch(BigVector<double>& lanes, std::size_t count) {
  lanes.reserve(std::max(count, kBigBlockBytes / sizeof(double)));
  lanes.resize(count);
}

// What every block of clean_signal shares: the take, the settings, the designed filters.
struct SignalPass {
  SignalPass(Take& take_in, const CleanSettings& settings) : take(take_in), s(settings) {}
  Take& take;
  const CleanSettings& s;
  std::size_t frames = 0, columns = 0;
  bool filtering = false, adaptive = false;
  IirFilter filter;
  EventFilter events;  // adaptive: its smooth filter is `filter` (same order: same padding)
  std::size_t padlen = 0;
  bool lanes_fit = false;        // else every axis goes alone
  std::vector<double> abscissa;  // the spline's abscissa
};

// One block of clean_signal's: axes first .. first + n - 1 in `mine.block`'s lanes.
struct Block {
  std::size_t first = 0, n = 0;
  double* body = nullptr;  // row f of the take's block
  bool missing[L] = {};
  bool single[L] = {};  // handled as its own series, after the lanes
};

// Designs the low-pass (and the adaptive filter's wide band), the padding and the abscissa.
bool prepare_signal_pass(SignalPass& pass, std::string& error) {
  const CleanSettings& s = pass.s;
  pass.frames = pass.take.frame_count();
  pass.columns = pass.take.marker_count() * 3;
  pass.filtering = s.cutoff_hz > 0.0;
  pass.adaptive = pass.filtering && s.filter == FilterType::adaptive;
  if (pass.filtering) {
    std::string why;
    const double rate = pass.take.data_rate_hz;
    const bool designed =
        pass.adaptive ? design_event_filter(s.order, s.cutoff_hz, rate, pass.events, &why)
                      : design_butterworth_lowpass(s.order, s.cutoff_hz, rate, pass.filter, &why);
    if (!designed) {
      error = "low-pass filter: " + why;
      return false;
    }
    if (pass.adaptive) pass.filter = pass.events.smooth;
  }
  pass.padlen = pass.filtering ? default_padlen(pass.filter) : 0;
  pass.lanes_fit = pass.filtering && pass.frames > pass.padlen;
  // The spline's abscissa: frame numbers when they strictly increase, else the row index.
  const Take& take = pass.take;
  pass.abscissa.resize(pass.frames);
  bool increasing = true;
  for (std::size_t f = 1; f < pass.frames && increasing; ++f)
    increasing = take.frame_numbers[f] > take.frame_numbers[f - 1];
  for (std::size_t f = 0; f < pass.frames; ++f)
    pass.abscissa[f] =
        increasing ? static_cast<double>(take.frame_numbers[f]) : static_cast<double>(f);
  return true;
}

// The axis as read, from the take itself, into mine.series; and back into its lane.
void load_series(const SignalPass& pass, const Block& block, std::size_t j, SignalScratch& mine) {
  mine.series.resize(pass.frames);
  for (std::size_t f = 0; f < pass.frames; ++f)
    mine.series[f] = pass.take.positions[f * pass.columns + block.first + j];
}
void store_series(const SignalPass& pass, Block& block, std::size_t j, const SignalScratch& mine) {
  for (std::size_t f = 0; f < pass.frames; ++f) block.body[f * L + j] = mine.series[f];
}

// Gathers the block's axes into the lanes (and which have missing samples).
void gather_block(const SignalPass& pass, Block& block) {
  for (std::size_t f = 0; f < pass.frames; ++f) {
    const double* row = pass.take.positions.data() + f * pass.columns + block.first;
    double* lanes = block.body + f * L;
    for (std::size_t j = 0; j < block.n; ++j) {
      lanes[j] = row[j];
      block.missing[j] = block.missing[j] || std::isnan(row[j]);
    }
    for (std::size_t j = block.n; j < L; ++j) lanes[j] = 0.0;
  }
}

// Gap fills the axes with missing samples (as a contiguous series); an axis whole then goes back
// into its lane, one that still has gaps (or is too short for the lanes) is marked single.
void fill_block_gaps(const SignalPass& pass, Block& block, SignalScratch& mine, BlockReport& out) {
  for (std::size_t j = 0; j < block.n; ++j) {
    if (!block.missing[j]) {
      block.single[j] = !pass.lanes_fit && pass.filtering;  // too short for the lanes' padding
      continue;
    }
    // In its lane (the fill's window walks a few hundred samples, not the column); max_gap 0
    // fills nothing but counts the gaps.
    const std::size_t first_gap = out.gaps.size();
    const GapFillStats g = fill_gaps_cubic(block.body + j, pass.frames, L, pass.abscissa.data(),
                                           pass.s.max_gap, &out.gaps, mine.gap_fill);
    for (std::size_t k = first_gap; k < out.gaps.size(); ++k) {
      out.gaps[k].marker = (block.first + j) / 3;
      out.gaps[k].axis = static_cast<int>((block.first + j) % 3);
    }
    out.fill.gaps_filled += g.gaps_filled;
    out.fill.gaps_left += g.gaps_left;
    out.fill.samples_filled += g.samples_filled;
    out.fill.samples_left += g.samples_left;
    // Whole now: low-passed in its lane (or no filter at all); else redone alone.
    block.single[j] = !((g.gaps_left == 0 && pass.lanes_fit) || !pass.filtering);
  }
}

// Low-passes the lanes together (the adaptive filter: both bands, blended).
void lowpass_lanes(const SignalPass& pass, Block& block, SignalScratch& mine, BlockReport& out) {
  const std::size_t frames = pass.frames, padlen = pass.padlen;
  if (pass.adaptive) {
    // The wide band has fewer taps, so a shorter padding: its pad rows end where the body starts.
    if (mine.fast.empty()) resize_scratch(mine.fast, mine.block.size());
    std::copy(block.body, block.body + frames * L, mine.fast.data() + padlen * L);
    median3(mine.fast.data() + padlen * L, frames, L, L);
    const std::size_t fast_padlen = default_padlen(pass.events.fast);
    filtfilt_lanes(pass.events.fast, mine.fast.data() + (padlen - fast_padlen) * L, frames,
                   fast_padlen);
  }
  filtfilt_lanes(pass.filter, mine.block.data(), frames, padlen);
  for (std::size_t j = 0; j < block.n; ++j) out.runs += block.single[j] ? 0 : 1;
  if (pass.adaptive) {
    // The lanes blended together; an axis redone alone below (it still has gaps: NaN here) is
    // zeroed first and overwritten there.
    double* fast_body = mine.fast.data() + padlen * L;
    for (std::size_t j = 0; j < block.n; ++j)
      if (block.single[j])
        for (std::size_t f = 0; f < frames; ++f) block.body[f * L + j] = fast_body[f * L + j] = 0.0;
    out.event_samples +=
        blend_events(pass.events, block.body, fast_body, frames, block.n, L, mine.event);
  }
}

// An axis that still has gaps (or is too short for the lanes) redone alone: gap fill again, then
// the low-pass run by run; put into its lane.
void clean_single_axes(const SignalPass& pass, Block& block, SignalScratch& mine,
                       BlockReport& out) {
  for (std::size_t j = 0; j < block.n; ++j) {
    if (!block.single[j]) continue;
    load_series(pass, block, j, mine);
    if (block.missing[j])
      fill_gaps_cubic(mine.series.data(), pass.frames, 1, pass.abscissa.data(), pass.s.max_gap,
                      nullptr, mine.gap_fill);
    const FilterStats fs =
        pass.adaptive ? event_filter_with_gaps(pass.events, mine.series.data(), pass.frames, 1,
                                               mine.event, &out.event_samples)
                      : filtfilt_with_gaps(pass.filter, mine.series.data(), pass.frames, 1);
    out.runs += fs.runs_filtered + fs.runs_short_padding;
    out.runs_short += fs.runs_short_padding;
    store_series(pass, block, j, mine);
  }
}

// One block: gather its axes into the lanes; gap fill the axes with missing samples; the axes
// that are whole then are low-passed together in the lanes; an axis that still has gaps is
// redone alone afterwards; scatter the lanes back.
void clean_block(const SignalPass& pass, std::size_t b, SignalScratch& mine, BlockReport& out) {
  Block block;
  block.first = b * L;
  block.n = std::min(L, pass.columns - block.first);
  if (mine.block.empty()) resize_scratch(mine.block, (pass.frames + 2 * pass.padlen) * L);
  block.body = mine.block.data() + pass.padlen * L;
  gather_block(pass, block);
  fill_block_gaps(pass, block, mine, out);
  if (pass.lanes_fit) lowpass_lanes(pass, block, mine, out);
  clean_single_axes(pass, block, mine, out);
  for (std::size_t f = 0; f < pass.frames; ++f) {
    double* row = pass.take.positions.data() + f * pass.columns + block.first;
    const double* lanes = block.body + f * L;
    for (std::size_t j = 0; j < block.n; ++j) row[j] = lanes[j];
  }
}

}  // namespace

bool clean_signal(Take& take, const CleanSettings& settings, CleanReport& report,
                  std::string& error, Parallel* parallel) {
  const CleanSettings s = settings_for_rate(settings, take.data_rate_hz);
  report.gaps.clear();
  report.gaps_filled = report.gaps_left = report.samples_filled = report.samples_left = 0;
  report.filter_runs = report.filter_runs_short = 0;
  report.filter_event_samples = 0;
  // Both steps treat the frames as evenly spaced: a time that stands still cannot be cleaned so.
  if ((s.max_gap > 0 || s.cutoff_hz > 0.0) && !check_times_increase(take, error)) {
    if (s.default_filter && s.cutoff_hz > 0.0)
      error += "; the low-pass is the default one: --no-filter turns it off";
    return false;
  }
  SignalPass pass(take, s);
  if (!prepare_signal_pass(pass, error)) return false;

  const std::size_t blocks = (pass.columns + L - 1) / L;
  std::vector<BlockReport> block_reports(blocks);
  std::vector<SignalScratch> scratch(parallel ? parallel->threads() : 1);
  for_each_chunk(parallel, blocks, 1, [&](std::size_t begin, std::size_t end, unsigned worker) {
    for (std::size_t b = begin; b < end; ++b)
      clean_block(pass, b, scratch[worker], block_reports[b]);
  });

  for (BlockReport& b : block_reports) {
    report.gaps.insert(report.gaps.end(), b.gaps.begin(), b.gaps.end());
    report.gaps_filled += b.fill.gaps_filled;
    report.gaps_left += b.fill.gaps_left;
    report.samples_filled += b.fill.samples_filled;
    report.samples_left += b.fill.samples_left;
    report.filter_runs += b.runs;
    report.filter_runs_short += b.runs_short;
    report.filter_event_samples += b.event_samples;
  }
  return true;
}

// Over 80 lines: the two reference blocks (stabilisation, hierarchy) built one after the other
// into one document the runtime then loads.
bool preparation_profile(const Take& take, const CleanSettings& s, nlohmann::json& out,
                         std::string& error) {
  if (!check_settings(take, s, error)) return false;
  const std::size_t markers = take.marker_count();
  std::vector<double> rest(markers * 3, 0.0);
  std::vector<bool> has_rest(markers, false);
  for (std::size_t m = 0; m < markers; ++m)
    has_rest[m] = mean_position(take, m, s.rest, &rest[3 * m]);

  Json doc{{"format", "romface.profile"},
           {"version", 1},
           {"units", unit_name(take.units)},
           {"rate_hz", take.data_rate_hz}};
  auto markers_block = [&]() {
    Json list = Json::array();
    for (std::size_t m = 0; m < markers; ++m) {
      const Json p = vec3(&rest[3 * m]);
      list.push_back(Json{{"name", take.marker_names[m]}, {"rest", p}, {"min", p}, {"max", p}});
    }
    return list;
  };
  auto reference = [&](const std::vector<std::string>& names, const char* what, Json& list) {
    list = Json::array();
    for (const std::string& name : names) {
      const std::size_t m = *take.find_marker(name);
      if (!has_rest[m]) {
        error = what + std::string(" marker ") + quote(name) + " is missing at rest (" +
                frames_text(s.rest) + "): choose another --rest-frame or --rest-range";
        return false;
      }
      list.push_back(vec3(&rest[3 * m]));
    }
    return true;
  };

  if (!s.stable.empty()) {
    Json stable_reference;
    if (!reference(s.stable, "stable", stable_reference)) return false;
    doc["stabilisation"] = Json{{"markers", s.stable}, {"reference", stable_reference}};
  }
  if (!s.jaw.empty()) {
    // The jaw reference lives in stabilised space: average the jaw markers over the rest frames
    // once they went through the runtime's stabilisation.
    if (!s.stable.empty()) {
      doc["markers"] = markers_block();
      ProfilePtr stabiliser;
      if (!load_runtime_profile(doc, stabiliser, error)) return false;
      const std::vector<std::size_t> jaw = indices_of(take, s.jaw);
      std::vector<float> frame(markers * 3);
      std::vector<double> sum(jaw.size() * 3, 0.0);
      std::vector<std::size_t> count(jaw.size(), 0);
      for (std::size_t f = s.rest.first; f <= s.rest.last; ++f) {
        const double* row = take.position(f, 0);
        for (std::size_t c = 0; c < markers * 3; ++c) frame[c] = static_cast<float>(row[c]);
        if (romface_profile_prepare_frame(stabiliser.get(), frame.data(), frame.data(), markers, 1,
                                          nullptr) != ROMFACE_OK)
          continue;  // an unstabilised rest frame would bias the reference
        for (std::size_t j = 0; j < jaw.size(); ++j) {
          const float* p = &frame[3 * jaw[j]];
          if (!(std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]))) continue;
          for (std::size_t k = 0; k < 3; ++k) sum[3 * j + k] += double(p[k]);
          ++count[j];
        }
      }
      for (std::size_t j = 0; j < jaw.size(); ++j) {
        if (count[j] == 0) continue;  // reported below as missing at rest
        for (int k = 0; k < 3; ++k) rest[3 * jaw[j] + k] = sum[3 * j + k] / double(count[j]);
      }
      for (std::size_t j = 0; j < jaw.size(); ++j) has_rest[jaw[j]] = count[j] > 0;
    }
    Json jaw_reference;
    if (!reference(s.jaw, "jaw", jaw_reference)) return false;
    doc["hierarchy"] = Json{{"method", jaw_method_name(s.jaw_method)},
                            {"jaw_markers", s.jaw},
                            {"jaw_reference", jaw_reference},
                            {"children", s.lower_lip}};
  }
  doc["markers"] = markers_block();
  // Not loaded here: prepare_take loads it before it touches a frame, so a bad setting
  // (collinear references, a chin on the hinge) is still reported by the runtime's own checks
  // first, and a profile built from it is loaded again at the end (build_profile). One load
  // (a JSON text written and parsed, ~0.3 ms) less per profile.
  out = std::move(doc);
  return true;
}

// Over 80 lines: the per-frame fit loop (the runtime's stabilise and jaw removal on the pool)
// with its report; the steps share the loaded profile and the per-thread scratch.
bool prepare_take(Take& take, const nlohmann::json& profile_json, CleanReport& report,
                  std::string& error, const ProgressFn& progress, Parallel* parallel) {
  ProfilePtr profile;
  if (!load_runtime_profile(profile_json, profile, error)) return false;
  const romface_profile* p = profile.get();
  const std::size_t profile_markers = romface_profile_marker_count(p);
  const std::size_t take_markers = take.marker_count();
  // Slot i of the runtime frame is take marker slot_to_take[i] (-1: the take lacks it).
  std::vector<long> slot_to_take(profile_markers, -1);
  std::vector<bool> in_profile(take_markers, false);
  for (std::size_t i = 0; i < profile_markers; ++i) {
    if (const auto m = take.find_marker(romface_profile_marker_name(p, i))) {
      slot_to_take[i] = static_cast<long>(*m);
      in_profile[*m] = true;
    }
  }
  std::vector<std::size_t> extras;  // take markers the profile lacks: head transform only
  for (std::size_t m = 0; m < take_markers; ++m)
    if (!in_profile[m]) extras.push_back(m);
  std::vector<std::size_t> children;  // to notice a failed jaw fit (children become missing)
  if (const auto h = profile_json.find("hierarchy"); h != profile_json.end() && h->is_object())
    for (const Json& name : h->value("children", Json::array()))
      if (name.is_string())
        if (const auto m = take.find_marker(name.get<std::string>())) children.push_back(*m);
  const bool stabilising = romface_profile_stable_marker_count(p) > 0;

  // Frames are independent: chunks of frames run on the pool, each frame's outcome lands in its
  // own slot, and the report is assembled in frame order.
  enum : unsigned char { kStabilised = 1, kJawFailed = 2, kFailed = 4 };
  const std::size_t frames = take.frame_count();
  std::vector<unsigned char> outcome(frames, 0);
  std::vector<float> rms(frames, 0.0f);
  std::vector<romface_result> results(frames, ROMFACE_OK);
  const unsigned threads = parallel ? parallel->threads() : 1;
  std::vector<std::vector<float>> frame_scratch(threads, std::vector<float>(profile_markers * 3));
  std::vector<std::vector<char>> present_scratch(threads, std::vector<char>(children.size()));
  std::atomic<std::size_t> done{0};
  constexpr std::size_t kChunk = 256;
  for_each_chunk(
      parallel, frames, kChunk, [&](std::size_t begin, std::size_t end, unsigned worker) {
        std::vector<float>& frame = frame_scratch[worker];
        std::vector<char>& child_present = present_scratch[worker];
        for (std::size_t f = begin; f < end; ++f) {
          double* row = take.position(f, 0);
          for (std::size_t i = 0; i < profile_markers; ++i) {
            const long m = slot_to_take[i];
            for (int k = 0; k < 3; ++k)
              frame[3 * i + std::size_t(k)] =
                  m < 0 ? NAN : static_cast<float>(row[3 * std::size_t(m) + std::size_t(k)]);
          }
          for (std::size_t c = 0; c < children.size(); ++c)
            child_present[c] = finite3(row + 3 * children[c]);
          romface_rigid head;
          const romface_result result = romface_profile_prepare_frame(p, frame.data(), frame.data(),
                                                                      profile_markers, 1, &head);
          results[f] = result;
          if (result == ROMFACE_OK && stabilising) {
            outcome[f] |= kStabilised;
            rms[f] = static_cast<float>(head.rms);
          } else if (result != ROMFACE_OK && !stabilising) {
            outcome[f] |= kFailed;
            continue;
          }
          for (std::size_t i = 0; i < profile_markers; ++i) {
            const long m = slot_to_take[i];
            if (m < 0) continue;
            const float* q = &frame[3 * i];
            double* out = row + 3 * std::size_t(m);
            const bool present = std::isfinite(q[0]) && std::isfinite(q[1]) && std::isfinite(q[2]);
            for (int k = 0; k < 3; ++k) out[k] = present ? double(q[k]) : kNaN;
          }
          if (stabilising)
            for (const std::size_t m : extras)
              romface_rigid_apply(&head, row + 3 * m, row + 3 * m, 1);
          bool jaw_failed = false;
          for (std::size_t c = 0; c < children.size(); ++c)
            jaw_failed = jaw_failed || (child_present[c] && !finite3(row + 3 * children[c]));
          if (jaw_failed) outcome[f] |= kJawFailed;
        }
        const std::size_t so_far = done.fetch_add(end - begin) + (end - begin);
        if (progress && worker == 0) progress(so_far, frames);
      });

  report.stabilise_rms.reserve(report.stabilise_rms.size() + frames);
  for (std::size_t f = 0; f < frames; ++f) {
    if (outcome[f] & kFailed) {
      error = std::string("frame ") + std::to_string(f) + ": " + romface_result_string(results[f]);
      return false;
    }
    if (stabilising) {
      if (outcome[f] & kStabilised) {
        ++report.frames_stabilised;
        report.stabilise_rms.push_back(rms[f]);
      } else {
        ++report.frames_unstabilised;
        if (report.unstabilised_frames.size() < 1000) report.unstabilised_frames.push_back(f);
      }
    }
    report.frames_jaw_failed += (outcome[f] & kJawFailed) ? 1 : 0;
  }
  if (progress) progress(frames, frames);
  return true;
}

bool clean_take(Take& take, const CleanSettings& settings, const nlohmann::json* reference_profile,
                CleanReport& report, std::string& error, const ProgressFn& progress,
                Parallel* parallel) {
  if (reference_profile) {
    // The profile carries the preparation: its rest frames belong to the takes it was built
    // from, and markers it names that this take lacks are simply missing.
    CleanSettings signal_only;
    signal_only.max_gap = settings.max_gap;
    signal_only.cutoff_hz = settings.cutoff_hz;
    signal_only.order = settings.order;
    signal_only.filter = settings.filter;
    if (!check_settings(take, signal_only, error)) return false;
  } else if (!check_settings(take, settings, error)) {
    return false;
  }
  if (!clean_signal(take, settings, report, error, parallel)) return false;
  Json preparation;
  if (reference_profile) {
    preparation = *reference_profile;
  } else {
    if (settings.stable.empty() && settings.jaw.empty()) return true;
    if (!preparation_profile(take, settings, preparation, error)) return false;
  }
  const bool has_steps =
      (preparation.contains("stabilisation") && !preparation["stabilisation"].is_null()) ||
      (preparation.contains("hierarchy") && !preparation["hierarchy"].is_null());
  if (!has_steps) return true;
  return prepare_take(take, preparation, report, error, progress, parallel);
}

bool is_eyelid_marker(const std::string& name) {
  std::string lower;
  for (const char c : name) lower += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  for (const char* word : {"lid", "eye_up", "eye_down", "eyeup", "eyedown"})
    if (lower.find(word) != std::string::npos) return true;
  return false;
}

std::vector<std::string> minmax_range_markers(const RangeChoice& range,
                                              const std::vector<std::string>& names) {
  std::vector<std::string> out;
  if (!range.percentile) return out;
  for (const std::string& name : names)
    if ((range.eyelids_minmax && is_eyelid_marker(name)) ||
        std::find(range.minmax_markers.begin(), range.minmax_markers.end(), name) !=
            range.minmax_markers.end())
      out.push_back(name);
  return out;
}

std::string range_choice_to_string(const RangeChoice& range) {
  if (!range.percentile) return "minmax";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "percentile:%.17g", range.p);
  // Shortest form that reads back the same.
  for (int digits = 1; digits <= 17; ++digits) {
    char shorter[64];
    std::snprintf(shorter, sizeof shorter, "%.*g", digits, range.p);
    if (std::strtod(shorter, nullptr) == range.p) return std::string("percentile:") + shorter;
  }
  return buffer;
}

bool range_choice_from_string(const std::string& text, RangeChoice& out, std::string& error) {
  const std::string usage =
      "expected minmax or percentile:P with 0 <= P < 50 (e.g. percentile:0.5)";
  if (text == "minmax") {
    out = RangeChoice{};
    return true;
  }
  const std::string prefix = "percentile:";
  if (text.compare(0, prefix.size(), prefix) != 0 || text.size() == prefix.size()) {
    error = quote(text) + ": " + usage;
    return false;
  }
  const std::string number = text.substr(prefix.size());
  // A decimal number only: strtod would also read hex ("0x10"), "inf", "nan" and leading blanks.
  if (number.find_first_not_of("0123456789.eE+-") != std::string::npos) {
    error = quote(text) + ": " + usage;
    return false;
  }
  char* end = nullptr;
  const double p = std::strtod(number.c_str(), &end);
  if (end != number.c_str() + number.size() || !std::isfinite(p) || p < 0.0 || p >= 50.0) {
    error = quote(text) + ": " + usage;
    return false;
  }
  out.percentile = true;
  out.p = p;
  return true;
}

namespace {

// What build_profile finds for one marker over every take.
struct MarkerRange {
  double rest[3], low[3], high[3];
  bool rest_fallback = false;  // missing at rest: rest is frame `fallback`
  bool no_sample = false;
  std::size_t fallback = 0;
  double lid_cut = 0.0;  // an eyelid under a percentile: how far its extremes were cut
};

// Column of every first-take marker in every take; false (error naming the take) when a take's
// units differ or it lacks a marker.
bool marker_columns(const std::vector<const Take*>& takes, const std::vector<std::string>& files,
                    std::vector<std::vector<std::size_t>>& columns, std::string& error) {
  const Take& first = *takes[0];
  columns.assign(takes.size(), {});
  for (std::size_t t = 0; t < takes.size(); ++t) {
    if (takes[t]->units != first.units) {
      error = files[t] + ": units " + unit_name(takes[t]->units) + " differ from " + files[0] +
              "'s " + unit_name(first.units);
      return false;
    }
    for (std::size_t m = 0; m < first.marker_count(); ++m) {
      const auto found = takes[t]->find_marker(first.marker_names[m]);
      if (!found) {
        error = files[t] + ": marker " + quote(first.marker_names[m]) + " of " + files[0] +
                " is not in this take";
        return false;
      }
      columns[t].push_back(*found);
    }
  }
  return true;
}

// Every marker's rest (mean over the rest choice of the first take) and range over every take.
// Markers are independent: each one's rest and range land in its own slot (in parallel on the
// pool).
std::vector<MarkerRange> marker_ranges(const std::vector<const Take*>& takes,
                                       const std::vector<std::vector<std::size_t>>& columns,
                                       const CleanSettings& settings, const RangeChoice& range,
                                       const std::vector<char>& minmax, Parallel* parallel) {
  const Take& first = *takes[0];
  const std::size_t markers = first.marker_count();
  std::vector<MarkerRange> ranges(markers);
  std::size_t all_frames = 0;
  for (const Take* take : takes) all_frames += take->frame_count();
  struct Scratch {
    std::vector<double> values[3], heap;
  };
  std::vector<Scratch> scratch(parallel ? parallel->threads() : 1);
  auto range_of = [&](std::size_t m, Scratch& mine) {
    MarkerRange& r = ranges[m];
    if (!mean_position(first, m, settings.rest, r.rest)) {
      if (!nearest_present(first, m, settings.rest, r.fallback)) {
        r.no_sample = true;
        return;
      }
      const double* p = first.position(r.fallback, m);
      for (int k = 0; k < 3; ++k) r.rest[k] = p[k];
      r.rest_fallback = true;
    }
    // The marker's three axes in one pass over every take (one row slice per frame).
    std::vector<double>* values = mine.values;
    for (std::size_t k = 0; k < 3; ++k) {
      values[k].clear();
      values[k].reserve(all_frames);
    }
    for (std::size_t t = 0; t < takes.size(); ++t) {
      const Take& take = *takes[t];
      const std::size_t stride = take.marker_count() * 3;
      const double* p = take.positions.data() + columns[t][m] * 3;
      for (std::size_t f = 0, frames = take.frame_count(); f < frames; ++f, p += stride)
        for (std::size_t k = 0; k < 3; ++k)
          if (!std::isnan(p[k])) values[k].push_back(p[k]);
    }
    for (std::size_t k = 0; k < 3; ++k) {
      if (range.percentile && !minmax[m]) {
        // An eyelid cut anyway (--minmax-markers none or a list): say how much it loses.
        const bool lid = is_eyelid_marker(first.marker_names[m]);
        double lowest = 0.0, highest = 0.0;
        if (lid) {
          const auto mm = std::minmax_element(values[k].begin(), values[k].end());
          lowest = *mm.first;
          highest = *mm.second;
        }
        r.low[k] = percentile(values[k], range.p, mine.heap);
        r.high[k] = percentile(values[k], 100.0 - range.p, mine.heap);
        if (lid) r.lid_cut = std::max({r.lid_cut, r.low[k] - lowest, highest - r.high[k]});
      } else {
        const auto mm = std::minmax_element(values[k].begin(), values[k].end());
        r.low[k] = *mm.first;
        r.high[k] = *mm.second;
      }
      // The runtime requires min <= rest <= max; a robust range must still contain the rest.
      r.low[k] = std::min(r.low[k], r.rest[k]);
      r.high[k] = std::max(r.high[k], r.rest[k]);
    }
  };
  for_each_chunk(parallel, markers, 4, [&](std::size_t begin, std::size_t end, unsigned worker) {
    for (std::size_t m = begin; m < end; ++m) range_of(m, scratch[worker]);
  });
  return ranges;
}

// The profile's "markers" list in marker order, with the warnings; false (error) for a marker
// without a valid sample.
bool marker_list(const Take& first, const std::vector<std::string>& files,
                 const CleanSettings& settings, const RangeChoice& range,
                 const std::vector<MarkerRange>& ranges, nlohmann::ordered_json& list,
                 std::string& error, std::vector<std::string>* warnings) {
  list = nlohmann::ordered_json::array();
  for (std::size_t m = 0; m < ranges.size(); ++m) {
    const std::string& name = first.marker_names[m];
    const MarkerRange& r = ranges[m];
    if (r.no_sample) {
      error = files[0] + ": marker " + quote(name) + " has no valid sample (after cleaning)";
      return false;
    }
    if (r.lid_cut > 0.0 && warnings) {
      char cut[32];
      std::snprintf(cut, sizeof cut, "%.3g", r.lid_cut);
      warnings->push_back("eyelid marker " + quote(name) + ": " + range_choice_to_string(range) +
                          " cuts " + cut + " " + unit_name(first.units) +
                          " off its extremes (a blink is a rare extreme, not a spike: the lid "
                          "would stop short of closed); --minmax-markers auto keeps them");
    }
    if (r.rest_fallback && warnings)
      warnings->push_back(files[0] + ": marker " + quote(name) + " is missing at rest (" +
                          frames_text(settings.rest) + "): its rest is frame " +
                          std::to_string(r.fallback) + ", the nearest where it is present");
    list.push_back(nlohmann::ordered_json{{"name", name},
                                          {"rest", {r.rest[0], r.rest[1], r.rest[2]}},
                                          {"min", {r.low[0], r.low[1], r.low[2]}},
                                          {"max", {r.high[0], r.high[1], r.high[2]}}});
  }
  return true;
}

// The profile's "provenance" block: tool, takes, rest, range.
nlohmann::ordered_json profile_provenance(const std::vector<const Take*>& takes,
                                          const std::vector<std::string>& files,
                                          const CleanSettings& settings, const RangeChoice& range,
                                          const std::vector<std::string>& minmax_names) {
  nlohmann::ordered_json provenance;
  const uint32_t version = romface_version();
  provenance["tool"] = "romface profile";
  provenance["tool_version"] = std::to_string(version >> 16) + "." +
                               std::to_string((version >> 8) & 0xffu) + "." +
                               std::to_string(version & 0xffu);
  nlohmann::ordered_json take_list = nlohmann::ordered_json::array();
  for (std::size_t t = 0; t < takes.size(); ++t)
    take_list.push_back({{"file", files[t]},
                         {"frames", takes[t]->frame_count()},
                         {"markers", takes[t]->marker_count()},
                         {"rate_hz", takes[t]->data_rate_hz}});
  provenance["takes"] = std::move(take_list);
  provenance["rest"] = {
      {"take", files[0]}, {"first_frame", settings.rest.first}, {"last_frame", settings.rest.last}};
  if (range.percentile) {
    provenance["range"] = {{"method", "percentile"}, {"low", range.p}, {"high", 100.0 - range.p}};
    if (!minmax_names.empty()) provenance["range"]["minmax_markers"] = minmax_names;
  } else provenance["range"] = {{"method", "minmax"}};
  provenance["filter"] = {{"choice", filter_choice_name(settings)}};
  if (settings.default_filter)
    provenance["filter"]["note"] = default_filter_note(settings, takes[0]->data_rate_hz);
  return provenance;
}

}  // namespace

bool build_profile(const std::vector<const Take*>& takes, const std::vector<std::string>& files,
                   const CleanSettings& settings, const nlohmann::json& preparation,
                   const RangeChoice& range, nlohmann::ordered_json& out, std::string& error,
                   std::vector<std::string>* warnings, Parallel* parallel) {
  if (takes.empty() || takes.size() != files.size()) {
    error = "no takes to profile";
    return false;
  }
  if (!same_filter_for_takes(settings, takes, files, error)) return false;
  const Take& first = *takes[0];
  const CleanSettings s = settings_for_rate(settings, first.data_rate_hz);
  const std::size_t markers = first.marker_count();
  if (s.rest.last >= first.frame_count() || s.rest.last < s.rest.first) {
    error = files[0] + ": rest " + frames_text(s.rest) + " is outside the take (frames 0.." +
            std::to_string(first.frame_count() - 1) + ")";
    return false;
  }
  std::vector<std::vector<std::size_t>> columns;
  if (!marker_columns(takes, files, columns, error)) return false;

  const std::vector<std::string> minmax_names = minmax_range_markers(range, first.marker_names);
  std::vector<char> minmax(markers, 0);
  for (std::size_t m = 0; m < markers; ++m)
    minmax[m] = std::find(minmax_names.begin(), minmax_names.end(), first.marker_names[m]) !=
                minmax_names.end();
  const std::vector<MarkerRange> ranges = marker_ranges(takes, columns, s, range, minmax, parallel);
  // The list, warnings and errors are assembled in marker order.
  nlohmann::ordered_json list;
  if (!marker_list(first, files, s, range, ranges, list, error, warnings)) return false;

  nlohmann::ordered_json doc;
  doc["format"] = "romface.profile";
  doc["version"] = 1;
  doc["units"] = unit_name(first.units);
  doc["rate_hz"] = first.data_rate_hz;
  doc["markers"] = std::move(list);
  for (const char* block : {"stabilisation", "hierarchy"})
    if (const Json* b = member(preparation, block)) doc[block] = nlohmann::ordered_json(*b);
  doc["cleaning"] = nlohmann::ordered_json(cleaning_to_json(s));
  doc["provenance"] = profile_provenance(takes, files, s, range, minmax_names);

  // The profile must load in the runtime.
  ProfilePtr check;
  if (!load_runtime_profile(Json(doc), check, error)) return false;
  out = std::move(doc);
  return true;
}

const std::vector<std::string>& facerobot_stable_markers() {
  static const std::vector<std::string> names{
      "FaceRobot_LEar",      "FaceRobot_REar",      "FaceRobot_RBHD",       "FaceRobot_LBHD",
      "FaceRobot_LForehead", "FaceRobot_RForehead", "FaceRobot_NoseBridge", "FaceRobot_NoseTip"};
  return names;
}

const std::vector<std::string>& facerobot_jaw_markers() {
  static const std::vector<std::string> names{"FaceRobot_Chin", "FaceRobot_LJawEnd",
                                              "FaceRobot_RJawEnd"};
  return names;
}

const std::vector<std::string>& facerobot_lower_lip_markers() {
  static const std::vector<std::string> names{"FaceRobot_LipLower", "FaceRobot_LLipLowerBend",
                                              "FaceRobot_RLipLowerBend"};
  return names;
}

}  // namespace romface::tools
