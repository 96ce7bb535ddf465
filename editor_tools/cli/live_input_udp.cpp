// LiveInput for romface's UDP stream: StreamReceiver read one datagram at a time, so that every
// accepted frame is seen (the receiver itself keeps only the latest).
#include <cstdio>
#include <thread>

#include "live_input.h"

namespace romface::cli {

void LiveInput::wait(std::chrono::milliseconds at_most) { std::this_thread::sleep_for(at_most); }

namespace {

class UdpInput final : public LiveInput {
 public:
  explicit UdpInput(const tools::StreamAddress& address) : address_(address) {}

  std::string name() const override {
    return "udp " + (receiver_.is_open() ? receiver_.address() : address_.to_string());
  }

  std::string sender_hint() const override {
    const uint16_t port = receiver_.is_open() ? receiver_.port() : address_.port;
    const std::string to = address_.ipv4 == 0
                               ? "<this machine's IPv4>:" + std::to_string(port)
                               : tools::StreamAddress{address_.ipv4, port}.to_string();
    return "`romface stream TAKE --to " + to + "` (or the capture system)";
  }

  bool open(std::string& error) override { return receiver_.open(address_.to_string(), error); }

  // Reads datagrams until one is an event (a binding NAMES, an accepted frame) or the queue is
  // empty; NAMES repeats, dropped frames and junk are only counted. At most kBurst datagrams per
  // call, so that the caller's clocks are checked under a flood.
  Event next() override {
    for (std::size_t n = 0; n < kBurst; ++n) {
      const uint64_t received = receiver_.counters().received;
      const uint64_t sessions = receiver_.counters().sessions;
      const std::size_t accepted = receiver_.poll(1);
      const tools::StreamCounters& c = receiver_.counters();
      if (c.received == received) return Event::none;  // nothing pending
      if (c.sessions != sessions) {
        marker_set_.names = receiver_.stream_marker_names();
        marker_set_.units = receiver_.stream_units();
        marker_set_.rate_hz = receiver_.stream_rate_hz();
        char session[32];
        std::snprintf(session, sizeof session, "session 0x%08x", unsigned(receiver_.session()));
        marker_set_.session = session;
        return Event::marker_set;
      }
      if (accepted == 0) continue;
      const tools::StreamFrame& latest = receiver_.latest();
      frame_.frame_number = latest.frame_number;
      frame_.timestamp = latest.timestamp;
      frame_.flags = latest.flags;
      frame_.xyz = latest.markers.data();
      return Event::frame;
    }
    return Event::none;
  }

  const MarkerSet& marker_set() const override { return marker_set_; }
  const Frame& frame() const override { return frame_; }
  bool received_anything() const override { return receiver_.counters().received > 0; }

  std::string counters_line() const override {
    const tools::StreamCounters& c = receiver_.counters();
    const auto n = [](uint64_t v) { return std::to_string(static_cast<unsigned long long>(v)); };
    return "datagrams: " + n(c.received) + " received, " + n(c.names) + " NAMES, " + n(c.accepted) +
           " frames accepted, " + n(c.duplicates) + " duplicates, " + n(c.reordered) +
           " reordered, " + n(c.malformed) + " malformed, " + n(c.truncated) + " truncated, " +
           n(c.bad_crc) + " bad CRC, " + n(c.wrong_session) + " of no or another session";
  }

 private:
  static constexpr std::size_t kBurst = 4096;

  tools::StreamAddress address_;
  tools::StreamReceiver receiver_;
  MarkerSet marker_set_;
  Frame frame_;
};

}  // namespace

std::unique_ptr<LiveInput> make_udp_input(const tools::StreamAddress& address) {
  return std::make_unique<UdpInput>(address);
}

}  // namespace romface::cli
