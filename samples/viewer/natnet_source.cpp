// Live marker frames from an OptiTrack NatNet server (Motive, or `romface stream
// --natnet-server`) as a FrameSource, on the editor tools' NatNetClient (docs/natnet.md). Like
// the UDP LiveSource: no timeline, polled once per display frame right before the solve, all-NaN
// frames while the stream is stalled or not yet there.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <vector>

#include "live_source.h"
#include "natnet_client.h"

namespace romface_viewer {
namespace {

using romface::tools::NatNetClient;
using romface::tools::NatNetState;
using Clock = NatNetClient::Clock;

std::string count(uint64_t value) { return std::to_string(static_cast<unsigned long long>(value)); }

class NatNetSource final : public FrameSource {
 public:
  bool open(const NatNetSourceOptions& options, const romface_rig* rig,
            double profile_metres_per_unit, std::string& error) {
    const romface::tools::NatNetClientOptions client_options =
        romface::tools::natnet_client_options(options.address, options.local, options.marker_set,
                                              options.multicast_group);
    std::vector<std::string> order;
    for (size_t marker = 0; marker < romface_rig_marker_count(rig); ++marker)
      order.emplace_back(romface_rig_marker_name(rig, marker));
    marker_count_ = order.size();
    client_.set_marker_order(std::move(order));
    client_.set_output_units_metres(profile_metres_per_unit);  // NatNet metres -> profile units
    if (!client_.open(client_options, error)) return false;
    start_ = Clock::now();
    return true;
  }

  std::string description() const override {
    return "live NatNet stream from " + client_.server_address();
  }
  uint32_t frame_flags() const override { return ROMFACE_FRAME_RAW; }
  size_t marker_count() const override { return marker_count_; }
  size_t frame_count() const override { return 0; }
  double rate_hz() const override { return client_.frame_rate_hz(); }
  double frame_time(size_t /*frame*/) const override { return 0.0; }
  void read_frame(size_t /*frame*/, float* /*markers*/) const override {}

  bool poll(float* markers, double& time) override {
    const Clock::time_point now = Clock::now();
    client_.poll(now);
    time = std::chrono::duration<double>(now - start_).count();
    const float* latest = client_.markers_for_solve(now);
    for (size_t value = 0; value < marker_count_ * 3; ++value)
      markers[value] = latest ? latest[value] : NAN;
    delivered_sequence_ = client_.has_frame() ? client_.latest().sequence : 0;
    return true;
  }

  bool wait_for_frame(double timeout_seconds) override {
    return wait_for_new_frame(
        timeout_seconds,
        [this] {
          client_.poll();
          if (client_.has_frame() && client_.latest().sequence != delivered_sequence_) return 1;
          return client_.state() == NatNetState::failed ? -1 : 0;
        },
        // Short waits: the client has requests to repeat while it connects.
        [this](double remaining) { client_.wait(int(std::fmin(remaining, 0.05) * 1000.0) + 1); });
  }

  bool live_status(LiveStatus& status) const override {
    const Clock::time_point now = Clock::now();
    const romface::tools::NatNetCounters& c = client_.counters();
    status = LiveStatus();
    status.transport =
        "natnet " + client_.server_address() + (client_.multicast() ? " (multicast)" : "");
    status.server = client_.server_description();
    status.marker_set = client_.marker_set_name();
    status.connected = client_.state() == NatNetState::streaming;
    status.rate_hz = client_.frame_rate_hz();
    status.has_frame = client_.has_frame();
    status.last_frame_number =
        client_.has_frame() ? uint64_t(int64_t(client_.latest().frame_number)) : 0;
    status.frames = c.frames;
    status.dropped = c.dropped;
    status.occluded = client_.has_frame() ? client_.latest().occluded : 0;
    status.occluded_total = c.occluded;
    status.markers_matched =
        client_.state() == NatNetState::streaming ? client_.matched_marker_count() : 0;
    status.markers_expected = marker_count_;
    status.seconds_since_frame = client_.seconds_since_frame(now);
    status.stale = client_.has_frame() && client_.is_stale(now);
    status.details = "received " + count(c.received) + " frames " + count(c.frames) + " dup " +
                     count(c.duplicates) + " reord " + count(c.reordered) + " lost " +
                     count(c.dropped) + " restarts " + count(c.restarts) + " bad " +
                     count(c.malformed) + "/" + count(c.truncated) + "/" + count(c.unknown) + "/" +
                     count(c.foreign) + " (malformed/truncated/unknown/foreign) models read " +
                     count(c.model_reads) + " precision timestamp " +
                     count(c.with_precision_timestamp) + "/" +
                     count(c.without_precision_timestamp) + " (with/without)";
    status.message = message(status);
    return true;
  }

 private:
  std::string message(const LiveStatus& status) const {
    if (client_.state() != NatNetState::streaming) return client_.message();
    if (status.markers_matched == 0)
      return "the marker set \"" + client_.marker_set_name() + "\" carries none of the rig's " +
             std::to_string(marker_count_) + " markers: is it the performer's face (--marker-set)?";
    if (!status.has_frame) return waiting_message();
    if (status.stale) return stalled_message(status.seconds_since_frame);
    return std::string();
  }

  // No frame yet: waiting, or (when frames came and each was refused) how many and why.
  std::string waiting_message() const {
    const auto& c = client_.counters();
    const uint64_t refused = c.truncated + c.malformed + c.model_mismatch;
    if (refused == 0) return "model definitions received, waiting for frames";
    return "model definitions received; every frame packet so far refused (" + count(c.truncated) +
           " truncated, " + count(c.malformed) + " malformed, " + count(c.model_mismatch) +
           " without the marker set or with another marker count): is the server's NatNet "
           "version the one it announced? (Live details)";
  }

  NatNetClient client_;
  size_t marker_count_ = 0;
  Clock::time_point start_;
  uint64_t delivered_sequence_ = 0;
};

}  // namespace

std::unique_ptr<FrameSource> open_natnet_source(const NatNetSourceOptions& options,
                                                const romface_rig* rig,
                                                double profile_metres_per_unit,
                                                std::string& error) {
  auto source = std::make_unique<NatNetSource>();
  if (!source->open(options, rig, profile_metres_per_unit, error)) return nullptr;
  return source;
}

}  // namespace romface_viewer
