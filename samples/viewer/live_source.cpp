#include "live_source.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <vector>

#include "stream_receiver.h"
#include "take.h"

namespace romface_viewer {
namespace {

std::string count(uint64_t value) { return std::to_string(static_cast<unsigned long long>(value)); }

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

  // Every call yields a frame: the latest while fresh, else all missing.
  bool poll(float* markers, double& time) override {
    receiver_.poll();
    const Clock::time_point now = Clock::now();
    time = std::chrono::duration<double>(now - start_).count();
    const float* latest = receiver_.markers_for_solve(now);
    // Unknown units: the profile's (no scaling).
    const std::optional<double> stream_metres =
        romface::tools::metres_per_unit(receiver_.stream_units());
    const float scale =
        stream_metres ? static_cast<float>(*stream_metres / profile_metres_per_unit_) : 1.0f;
    for (size_t value = 0; value < marker_count_ * 3; ++value)
      markers[value] = latest ? latest[value] * scale : NAN;
    delivered_sequence_ = receiver_.has_frame() ? receiver_.latest().sequence : 0;
    return true;
  }

  bool wait_for_frame(double timeout_seconds) override {
    return wait_for_new_frame(
        timeout_seconds,
        [this] {
          receiver_.poll();
          return receiver_.has_frame() && receiver_.latest().sequence != delivered_sequence_ ? 1
                                                                                             : 0;
        },
        [this](double remaining) { receiver_.wait_readable(remaining); });
  }

  bool live_status(LiveStatus& status) const override {
    const Clock::time_point now = Clock::now();
    const romface::tools::StreamCounters& counters = receiver_.counters();
    status = LiveStatus();
    status.transport = "udp " + receiver_.address();
    status.connected = receiver_.has_session();
    status.rate_hz = receiver_.stream_rate_hz();
    status.has_frame = receiver_.has_frame();
    status.last_frame_number = receiver_.latest().frame_number;
    status.frames = counters.accepted;
    status.dropped = counters.dropped;
    status.occluded = receiver_.has_frame() ? receiver_.latest().occluded : 0;
    status.occluded_total = counters.occluded;
    status.markers_matched = receiver_.has_session() ? receiver_.matched_marker_count() : 0;
    status.markers_expected = marker_count_;
    status.seconds_since_frame = receiver_.seconds_since_frame(now);
    status.stale = receiver_.has_frame() && receiver_.is_stale(now);
    status.details = "received " + count(counters.received) + " accepted " +
                     count(counters.accepted) + " dup " + count(counters.duplicates) + " reord " +
                     count(counters.reordered) + " lost " + count(counters.dropped) + " bad " +
                     count(counters.malformed) + "/" + count(counters.truncated) + "/" +
                     count(counters.bad_crc) + "/" + count(counters.wrong_session) +
                     " (malformed/truncated/CRC/session)";
    status.message = message(status, counters);
    return true;
  }

 private:
  using Clock = romface::tools::StreamReceiver::Clock;

  // The first thing wrong, with what to check.
  std::string message(const LiveStatus& status,
                      const romface::tools::StreamCounters& counters) const {
    const std::string address = receiver_.address();
    if (counters.received == 0)
      return "nothing received yet: is a sender running and sending to " + address +
             " (romface stream TAKE --to " + address + ", or the capture system's stream " +
             "settings)? Check the port and any firewall.";
    if (!status.connected) {
      if (counters.wrong_session > 0)
        return "frames arrive but no NAMES packet yet (a sender repeats it every second)";
      return count(counters.received) +
             " packets received, none of them romface stream packets (docs/stream.md): is " +
             "another program sending to " + address + "?";
    }
    if (status.markers_matched == 0)
      return "the stream carries none of the rig's " + std::to_string(marker_count_) +
             " markers: is it the performer's marker set?";
    if (!status.has_frame) return "NAMES received, waiting for frames";
    if (status.stale) return stalled_message(status.seconds_since_frame);
    return std::string();
  }

  romface::tools::StreamReceiver receiver_;
  size_t marker_count_ = 0;
  double profile_metres_per_unit_ = 0.001;
  Clock::time_point start_;
  uint64_t delivered_sequence_ = 0;  // latest().sequence at the last poll(); 0: none delivered
};

}  // namespace

std::unique_ptr<FrameSource> open_live_source(const std::string& address, const romface_rig* rig,
                                              double profile_metres_per_unit, std::string& error) {
  auto source = std::make_unique<LiveSource>();
  if (!source->open(address, rig, profile_metres_per_unit, error)) return nullptr;
  return source;
}

}  // namespace romface_viewer
