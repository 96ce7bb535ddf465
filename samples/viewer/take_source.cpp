#include "take_source.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <vector>

#include "take_io.h"

namespace romface_viewer {
namespace {

std::string file_name_of(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

bool ends_with(const std::string& text, const std::string& suffix) {
  return text.size() >= suffix.size() &&
         text.compare(text.size() - suffix.size(), suffix.size(), suffix) == 0;
}

std::string format_rate(double rate_hz) {
  char text[32];
  std::snprintf(text, sizeof text, "%g Hz", rate_hz);
  return text;
}

// "take.trc lacks 2 of the profile's 41 markers (A, B): they count as missing".
std::string missing_markers_note(const std::string& path, const romface_rig* rig,
                                 const std::vector<int32_t>& remap) {
  std::string names;
  size_t missing = 0;
  for (size_t marker = 0; marker < remap.size(); ++marker) {
    if (remap[marker] >= 0) continue;
    if (missing < 8)
      names += std::string(missing ? ", " : "") + romface_rig_marker_name(rig, marker);
    ++missing;
  }
  if (missing == 0) return std::string();
  if (missing > 8) names += ", ...";
  return path + " lacks " + std::to_string(missing) + " of the profile's " +
         std::to_string(remap.size()) + " markers (" + names + "): they count as missing";
}

// A TRC or C3D (or a .take under another name) read into a tools::Take.
class RawTakeSource final : public FrameSource {
 public:
  bool open(const std::string& path, const romface_rig* rig, double profile_metres_per_unit,
            const romface::tools::TakeReadOptions& read_options, std::string& warning,
            std::string& error) {
    romface::tools::TakeError take_error;
    if (!romface::tools::load_take(path, take_, take_error, read_options)) {
      error = take_error.to_string();
      return false;
    }
    if (take_.frame_count() == 0) {
      error = path + ": the take has no frames";
      return false;
    }
    name_ = file_name_of(path);
    remap_.assign(romface_rig_marker_count(rig), -1);
    size_t found = 0;
    for (size_t marker = 0; marker < remap_.size(); ++marker) {
      const auto index = take_.find_marker(romface_rig_marker_name(rig, marker));
      if (index) {
        remap_[marker] = static_cast<int32_t>(*index);
        ++found;
      }
    }
    if (found == 0) {
      error = path + ": none of the profile's " + std::to_string(remap_.size()) +
              " markers is in the take (first profile marker \"" + romface_rig_marker_name(rig, 0) +
              "\")";
      return false;
    }
    warning = missing_markers_note(path, rig, remap_);
    unit_scale_ = romface::tools::metres_per_unit(take_.units) / profile_metres_per_unit;
    rate_hz_ = take_.data_rate_hz > 0.0 ? take_.data_rate_hz : 60.0;
    // The Time column when it is usable, else frame / rate (and the warning says so).
    std::string replaced;
    times_ = romface::tools::times_from_zero(take_, rate_hz_, false, &replaced);
    if (!replaced.empty())
      warning += (warning.empty() ? "" : "; ") + path + ": playing at " + replaced;
    return true;
  }

  std::string description() const override {
    return name_ + " (" + romface::tools::format_name(take_.format) + ", raw, " +
           std::to_string(frame_count()) + " frames at " + format_rate(rate_hz_) + ")";
  }
  uint32_t frame_flags() const override { return ROMFACE_FRAME_RAW; }
  size_t marker_count() const override { return remap_.size(); }
  size_t frame_count() const override { return take_.frame_count(); }
  double rate_hz() const override { return rate_hz_; }
  double frame_time(size_t frame) const override { return times_[frame]; }
  void read_frame(size_t frame, float* markers) const override {
    for (size_t marker = 0; marker < remap_.size(); ++marker) {
      float* out = markers + marker * 3;
      if (remap_[marker] < 0) {
        out[0] = out[1] = out[2] = std::numeric_limits<float>::quiet_NaN();
        continue;
      }
      const double* position = take_.position(frame, static_cast<size_t>(remap_[marker]));
      for (int axis = 0; axis < 3; ++axis)
        out[axis] = static_cast<float>(position[axis] * unit_scale_);
    }
  }

 private:
  romface::tools::Take take_;
  std::string name_;
  std::vector<int32_t> remap_;  // rig marker -> take marker, -1 if absent
  std::vector<double> times_;
  double rate_hz_ = 60.0;
  double unit_scale_ = 1.0;
};

class BakedTakeSource final : public FrameSource {
 public:
  ~BakedTakeSource() override { romface_take_destroy(take_); }

  bool open(const std::string& path, const romface_rig* rig, double profile_metres_per_unit,
            std::string& warning, std::string& error) {
    romface_error take_error;
    if (romface_take_load_file(path.c_str(), nullptr, &take_, &take_error) != ROMFACE_OK) {
      error = take_error.message;
      return false;
    }
    if (romface_take_frame_count(take_) == 0) {
      error = path + ": the take has no frames";
      return false;
    }
    name_ = file_name_of(path);
    remap_.assign(romface_rig_marker_count(rig), -1);
    if (romface_take_bind_rig(take_, rig, remap_.data()) == 0) {
      error = path + ": none of the profile's " + std::to_string(remap_.size()) +
              " markers is in the take (first profile marker \"" + romface_rig_marker_name(rig, 0) +
              "\")";
      return false;
    }
    warning = missing_markers_note(path, rig, remap_);
    // The runtime refuses a .take with other units than mm, cm or m; unknown would mean the
    // profile's (no scaling), as for a live stream.
    const std::optional<double> take_metres =
        romface::tools::metres_per_unit(romface_take_units(take_));
    unit_scale_ = take_metres ? static_cast<float>(*take_metres / profile_metres_per_unit) : 1.0f;
    start_time_ = romface_take_frame_time(take_, 0);
    return true;
  }

  std::string description() const override {
    return name_ + " (baked take, " + (frame_flags() == ROMFACE_FRAME_CLEANED ? "cleaned" : "raw") +
           ", " + std::to_string(frame_count()) + " frames at " + format_rate(rate_hz()) + ")";
  }
  uint32_t frame_flags() const override {
    return (romface_take_flags(take_) & ROMFACE_TAKE_CLEANED) ? ROMFACE_FRAME_CLEANED
                                                              : ROMFACE_FRAME_RAW;
  }
  size_t marker_count() const override { return remap_.size(); }
  size_t frame_count() const override { return romface_take_frame_count(take_); }
  double rate_hz() const override { return romface_take_rate_hz(take_); }
  double frame_time(size_t frame) const override {
    return romface_take_frame_time(take_, frame) - start_time_;
  }
  void read_frame(size_t frame, float* markers) const override {
    romface_take_sample_remapped(take_, romface_take_frame_time(take_, frame), remap_.data(),
                                 markers, remap_.size());
    if (unit_scale_ != 1.0f)
      for (size_t value = 0; value < remap_.size() * 3; ++value) markers[value] *= unit_scale_;
  }

 private:
  romface_take* take_ = nullptr;
  std::string name_;
  std::vector<int32_t> remap_;
  double start_time_ = 0.0;
  float unit_scale_ = 1.0f;
};

}  // namespace

std::unique_ptr<FrameSource> open_take_source(const std::string& path, const romface_rig* rig,
                                              double profile_metres_per_unit, std::string& warning,
                                              std::string& error,
                                              const romface::tools::TakeReadOptions& read_options) {
  warning.clear();
  if (ends_with(path, ".take")) {
    auto source = std::make_unique<BakedTakeSource>();
    if (!source->open(path, rig, profile_metres_per_unit, warning, error)) return nullptr;
    return source;
  }
  auto source = std::make_unique<RawTakeSource>();
  if (!source->open(path, rig, profile_metres_per_unit, read_options, warning, error))
    return nullptr;
  return source;
}

}  // namespace romface_viewer
