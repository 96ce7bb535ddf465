#include "live_source.h"

#include <chrono>
#include <cmath>
#include <vector>

#include "stream_receiver.h"

namespace romface_viewer {
namespace {

double metres_per_unit_of(const std::string& units) {
  if (units == "cm") return 0.01;
  if (units == "m") return 1.0;
  if (units == "mm") return 0.001;
  return 0.0;  // unknown: take the profile's
}

class LiveSource final : public FrameSource {
 public:
  bool open(const std::string& address, const romface_rig* rig, double profile_metres_per_unit,
            std::string& error) {
    if (!receiver_.open(address, error)) {
      error = "--listen: " + error;
      return false;
    }
    std::vector<std::string> order;
    for (size_t marker = 0; marker < romface_rig_marker_count(rig); ++marker)
      order.emplace_back(romface_rig_marker_name(rig, marker));
    marker_count_ = order.size();
    receiver_.set_marker_order(std::move(order));
    profile_metres_per_unit_ = profile_metres_per_unit;
    start_ = Clock::now();
    return true;
  }

  std::string description() const override { return "live stream on udp " + receiver_.address(); }
  uint32_t frame_flags() const override {
    return (receiver_.latest().flags & romface::tools::stream::kFrameCleaned)
               ? ROMFACE_FRAME_CLEANED
               : ROMFACE_FRAME_RAW;
  }
  size_t marker_count() const override { return marker_count_; }
  size_t frame_count() const override { return 0; }
  double rate_hz() const override { return receiver_.stream_rate_hz(); }
  double frame_time(size_t /*frame*/) const override { return 0.0; }
  void read_frame(size_t /*frame*/, float* /*markers*/) const override {}

  // Every display frame yields a frame: the latest while fresh, else all missing.
  bool poll(float* markers, double& time) override {
    receiver_.poll();
    const Clock::time_point now = Clock::now();
    time = std::chrono::duration<double>(now - start_).count();
    const float* latest = receiver_.markers_for_solve(now);
    const double stream_metres = metres_per_unit_of(receiver_.stream_units());
    const float scale = stream_metres > 0.0
                            ? static_cast<float>(stream_metres / profile_metres_per_unit_)
                            : 1.0f;
    for (size_t value = 0; value < marker_count_ * 3; ++value)
      markers[value] = latest ? latest[value] * scale : NAN;
    return true;
  }
  std::string status() const override { return receiver_.status_line(Clock::now()); }

 private:
  using Clock = romface::tools::StreamReceiver::Clock;
  romface::tools::StreamReceiver receiver_;
  size_t marker_count_ = 0;
  double profile_metres_per_unit_ = 0.001;
  Clock::time_point start_;
};

}  // namespace

std::unique_ptr<FrameSource> open_live_source(const std::string& address, const romface_rig* rig,
                                              double profile_metres_per_unit, std::string& error) {
  auto source = std::make_unique<LiveSource>();
  if (!source->open(address, rig, profile_metres_per_unit, error)) return nullptr;
  return source;
}

}  // namespace romface_viewer
