// Live frames -> an evenly sampled take (rules in live_recorder.h).
#include "live_recorder.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <unordered_set>

namespace romface::tools {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double median_of(const std::vector<double>& values, std::vector<double>& scratch) {
  if (values.empty()) return 0.0;
  scratch.assign(values.begin(), values.end());
  const std::size_t middle = scratch.size() / 2;
  std::nth_element(scratch.begin(), scratch.begin() + std::ptrdiff_t(middle), scratch.end());
  const double upper = scratch[middle];
  if (scratch.size() % 2 == 1) return upper;
  const double lower = *std::max_element(scratch.begin(), scratch.begin() + std::ptrdiff_t(middle));
  return 0.5 * (lower + upper);
}

}  // namespace

bool LiveRecorder::begin(std::vector<std::string> marker_names, std::string_view units,
                         double nominal_rate_hz, std::string& error) {
  const std::optional<LengthUnit> unit = parse_unit(units);
  if (!unit) {
    recording_ = false;
    error = "unknown units \"" + std::string(units) + "\" (mm, cm or m)";
    return false;
  }
  if (!begin(std::move(marker_names), *unit, nominal_rate_hz, error)) return false;
  return true;
}

bool LiveRecorder::begin(std::vector<std::string> marker_names, LengthUnit units,
                         double nominal_rate_hz, std::string& error) {
  recording_ = false;
  if (marker_names.empty()) {
    error = "no markers";
    return false;
  }
  std::unordered_set<std::string_view> seen;
  for (std::size_t m = 0; m < marker_names.size(); ++m) {
    if (marker_names[m].empty()) {
      error = "marker " + std::to_string(m) + " has no name";
      return false;
    }
    if (!seen.insert(marker_names[m]).second) {
      error = "marker \"" + marker_names[m] + "\" appears twice";
      return false;
    }
  }
  if (!(std::isfinite(nominal_rate_hz) && nominal_rate_hz >= 0.0)) {
    error = "the rate " + std::to_string(nominal_rate_hz) + " Hz is not >= 0";
    return false;
  }
  take_ = Take{};
  take_.marker_names = std::move(marker_names);
  take_.units = units;
  take_.units_text = unit_name(units);
  nominal_rate_hz_ = nominal_rate_hz;
  counters_ = LiveRecorderCounters{};
  first_number_ = last_number_ = 0;
  first_timestamp_ = last_timestamp_ = 0.0;
  intervals_.clear();
  recording_ = true;
  return true;
}

void LiveRecorder::reserve(std::size_t frames) {
  take_.frame_numbers.reserve(frames);
  take_.times.reserve(frames);
  take_.positions.reserve(frames * marker_count() * 3);
  intervals_.reserve(frames);
}

LiveRecorder::AddResult LiveRecorder::add(uint64_t frame_number, double timestamp_seconds,
                                          const float* xyz) {
  assert(recording_ && xyz);
  const std::size_t markers = marker_count();
  const bool first = counters_.recorded == 0;
  // Times within +-2^32 s that never go back, as every take reader requires of a file.
  if (!(std::fabs(timestamp_seconds) < 4294967296.0) ||
      (!first && timestamp_seconds < last_timestamp_ && frame_number > last_number_)) {
    ++counters_.bad_timestamps;
    return kBadTimestamp;
  }
  if (!first) {
    if (frame_number <= last_number_) {
      ++counters_.out_of_order;
      return kOutOfOrder;
    }
    const uint64_t skipped = frame_number - last_number_ - 1;
    if (skipped > max_gap_frames_) {
      ++counters_.gaps_too_long;
      return kGapTooLong;
    }
    const double step = (timestamp_seconds - last_timestamp_) / double(skipped + 1);
    const double last_time = last_timestamp_ - first_timestamp_;
    for (uint64_t k = 1; k <= skipped; ++k) {
      take_.frame_numbers.push_back(long(last_number_ + k - first_number_ + 1));
      take_.times.push_back(last_time + step * double(k));
      take_.positions.insert(take_.positions.end(), markers * 3, kNaN);
    }
    if (skipped > 0) {
      counters_.gaps += skipped;
      ++counters_.gap_events;
    }
    intervals_.push_back(step);
  } else {
    first_number_ = frame_number;
    first_timestamp_ = timestamp_seconds;
  }
  take_.frame_numbers.push_back(long(frame_number - first_number_ + 1));
  take_.times.push_back(timestamp_seconds - first_timestamp_);
  const std::size_t at = take_.positions.size();
  take_.positions.resize(at + markers * 3);
  double* out = take_.positions.data() + at;
  for (std::size_t m = 0; m < markers; ++m, out += 3, xyz += 3) {
    if (std::isfinite(xyz[0]) && std::isfinite(xyz[1]) && std::isfinite(xyz[2])) {
      out[0] = xyz[0];
      out[1] = xyz[1];
      out[2] = xyz[2];
    } else {
      out[0] = out[1] = out[2] = kNaN;
      ++counters_.occluded;
    }
  }
  ++counters_.recorded;
  last_number_ = frame_number;
  last_timestamp_ = timestamp_seconds;
  return kRecorded;
}

double LiveRecorder::seconds() const {
  return counters_.recorded < 2 ? 0.0 : last_timestamp_ - first_timestamp_;
}

double LiveRecorder::estimated_rate_hz() const {
  const double interval = median_of(intervals_, scratch_);
  return interval > 0.0 && std::isfinite(interval) ? 1.0 / interval : 0.0;
}

bool LiveRecorder::finish(Take& take, std::string& error) {
  const bool was_recording = recording_;
  recording_ = false;
  if (!was_recording || counters_.recorded == 0) {
    error = "no frames recorded";
    return false;
  }
  double rate = nominal_rate_hz_;
  if (rate <= 0.0) {
    if (counters_.recorded < 2) {
      error =
          "1 frame recorded and the source gives no frame rate: the rate cannot be estimated "
          "from fewer than 2 frames";
      return false;
    }
    rate = estimated_rate_hz();
    if (rate <= 0.0) {
      error = "the frame rate cannot be estimated: the timestamps of the " +
              std::to_string(counters_.recorded) + " frames recorded do not advance";
      return false;
    }
  }
  take_.data_rate_hz = rate;
  take_.camera_rate_hz = rate;
  take_.orig_data_rate_hz = rate;
  take_.orig_data_start_frame = 1;
  take_.orig_num_frames = long(take_.frame_count());
  take_.header_num_frames = long(take_.frame_count());
  take_.header_num_markers = long(take_.marker_count());
  take_.format = TakeFormat::trc;
  take = std::move(take_);
  take_ = Take{};
  intervals_.clear();
  return true;
}

}  // namespace romface::tools
