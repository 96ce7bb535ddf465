// LiveInput for an OptiTrack NatNet server (Motive, or `romface stream --natnet-server`):
// NatNetClient read one datagram at a time, so that every accepted frame is seen.
#include <cstdio>
#include <string>

#include "command.h"
#include "live_input.h"
#include "natnet_client.h"

namespace romface::cli {
namespace {

using Clock = tools::NatNetClient::Clock;

class NatNetInput final : public LiveInput {
 public:
  explicit NatNetInput(tools::NatNetClientOptions options) : options_(std::move(options)) {}

  std::string name() const override {
    std::string text = "natnet " + (client_.is_open() ? client_.server_address() : options_.server);
    if (options_.multicast) text += " (multicast " + options_.multicast_group + ")";
    return text;
  }

  std::string sender_hint() const override {
    return "Motive (or another NatNet server) streaming at " + name().substr(7) +
           " (Settings > Streaming), or `romface stream TAKE --natnet-server`";
  }

  bool open(std::string& error) override { return client_.open(options_, error); }

  Event next() override {
    if (pending_frame_) {
      pending_frame_ = false;
      return Event::frame;
    }
    for (std::size_t n = 0; n < kBurst; ++n) {
      const uint64_t received = client_.counters().received;
      const Clock::time_point now = Clock::now();
      const std::size_t accepted = client_.poll(now, 1);
      check_state();
      if (client_.state() == tools::NatNetState::streaming && !accepted && !bound_now(now)) {
        // Bound, but the nominal rate may be on its way: give it half a second (a frame does not
        // wait: the recorder then estimates the rate from the timestamps).
      } else if (client_.state() == tools::NatNetState::streaming && set_changed()) {
        marker_set_.names = client_.stream_marker_names();
        marker_set_.units = "m";  // NatNet streams metres
        marker_set_.rate_hz = client_.frame_rate_hz();
        marker_set_.session =
            "marker set \"" + client_.marker_set_name() + "\" of " + client_.server_description();
        reported_set_ = client_.marker_set_name();
        reported_names_ = client_.stream_marker_names();
        has_reported_ = true;
        if (accepted) {
          fill_frame();
          pending_frame_ = true;
        }
        return Event::marker_set;
      }
      if (accepted && has_reported_ && !set_changed()) {
        fill_frame();
        return Event::frame;
      }
      if (client_.counters().received == received) return Event::none;
    }
    return Event::none;
  }

  const MarkerSet& marker_set() const override { return marker_set_; }
  const Frame& frame() const override { return frame_; }
  bool received_anything() const override { return client_.counters().received > 0; }
  void wait(std::chrono::milliseconds at_most) override { client_.wait(int(at_most.count())); }

  std::string counters_line() const override {
    const tools::NatNetCounters& c = client_.counters();
    const auto n = [](uint64_t v) { return std::to_string(static_cast<unsigned long long>(v)); };
    return "datagrams: " + n(c.received) + " received, " + n(c.frames) + " frames accepted, " +
           n(c.duplicates) + " duplicates, " + n(c.reordered) + " reordered, " +
           n(c.before_models) + " before the models, " + n(c.model_mismatch) +
           " not matching the models, " + n(c.control) + " control, " + n(c.truncated) +
           " truncated, " + n(c.malformed) + " malformed, " + n(c.unknown) + " unknown, " +
           n(c.foreign) + " from other hosts; " + n(c.model_reads) + " model reads, " +
           n(c.restarts) +
           " restarts; frames with the precision timestamp: " + n(c.with_precision_timestamp) +
           ", without: " + n(c.without_precision_timestamp);
  }

 private:
  static constexpr std::size_t kBurst = 4096;

  // Unrecoverable states end the recording with the client's message; "no answer" is shown once.
  void check_state() {
    const tools::NatNetState state = client_.state();
    if (state == tools::NatNetState::failed) throw DataError{name() + ": " + client_.message()};
    if (state == tools::NatNetState::no_answer && !told_no_answer_) {
      std::fprintf(stderr, "romface record: %s\n", client_.message().c_str());
      told_no_answer_ = true;
    }
  }

  bool set_changed() const {
    return !has_reported_ || reported_set_ != client_.marker_set_name() ||
           reported_names_ != client_.stream_marker_names();
  }

  // True once the binding may be reported: the rate answered, or half a second since binding.
  bool bound_now(Clock::time_point now) {
    if (bound_at_ == Clock::time_point{}) bound_at_ = now;
    return client_.frame_rate_hz() > 0.0 || now - bound_at_ >= std::chrono::milliseconds(500);
  }

  void fill_frame() {
    const tools::NatNetFrame& latest = client_.latest();
    // NatNet frame numbers are int32: shifted to stay positive and ordered.
    frame_.frame_number = uint64_t(int64_t(latest.frame_number) + 2147483648LL);
    frame_.timestamp = latest.timestamp;
    frame_.flags = 0;
    frame_.xyz = latest.markers.data();
  }

  tools::NatNetClientOptions options_;
  tools::NatNetClient client_;
  MarkerSet marker_set_;
  Frame frame_;
  bool has_reported_ = false;
  bool pending_frame_ = false;
  bool told_no_answer_ = false;
  std::string reported_set_;
  std::vector<std::string> reported_names_;
  Clock::time_point bound_at_{};
};

}  // namespace

std::unique_ptr<LiveInput> make_natnet_input(const tools::NatNetClientOptions& options) {
  return std::make_unique<NatNetInput>(options);
}

}  // namespace romface::cli
