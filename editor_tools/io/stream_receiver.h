// Live marker streaming over UDP (docs/stream.md): a non-blocking receiver for hosts such as the
// sample viewer, and the sender `romface stream` uses. POSIX sockets, IPv4, numeric addresses.
//
// Usage (a host's frame loop; the viewer does this once per rendered frame):
//   romface::tools::StreamReceiver receiver;
//   std::string error;
//   if (!receiver.open("127.0.0.1:9763", error)) { fprintf(stderr, "%s\n", error.c_str()); ... }
//   receiver.set_marker_order(rig_marker_names);   // frames come out in the rig's order
//   for (;;) {
//     receiver.poll();                               // drains every pending datagram
//     const auto now = std::chrono::steady_clock::now();
//     romface_frame frame = {receiver.markers_for_solve(now), receiver.marker_count(),
//                            seconds_since_start(now), receiver.latest().flags};
//     romface_solve(solver, &frame, poses, bone_count);
//     draw_status(receiver.status_line(now));
//   }
//
// markers_for_solve() returns the latest frame while it is fresh (younger than
// stale_seconds()), else an all-NaN frame: a stalled stream then goes through the solver's
// dropout policy (hold, then ease to rest). Solve at the host's own clock, not the packets'
// capture timestamps: romface_frame.time must not go backwards, and stalls are local events.
//
// Nothing here throws or aborts on bad input: every datagram is counted (StreamCounters) and
// junk is ignored. poll() allocates nothing in steady state; a new session (NAMES) allocates
// once. Not thread-safe: one receiver per thread.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "stream_packet.h"
#include "udp_socket.h"

namespace romface::tools {

// "HOST:PORT" with HOST an IPv4 address in dotted form or "localhost" (= 127.0.0.1); no name
// lookups. Port 0 is accepted only if allow_port_zero (bind to any free port).
struct StreamAddress {
  uint32_t ipv4 = 0;  // host byte order
  uint16_t port = 0;
  std::string to_string() const;  // "127.0.0.1:9763"
};
bool parse_stream_address(std::string_view text, bool allow_port_zero, StreamAddress& out,
                          std::string& error);

// Counters since open() (or reset_counters()). Every received datagram lands in exactly one of
// names, accepted, duplicates, reordered, malformed, truncated, bad_crc, wrong_session.
struct StreamCounters {
  uint64_t received = 0;       // datagrams read from the socket (or given to process_datagram)
  uint64_t names = 0;          // valid NAMES packets (first ones and the periodic repeats)
  uint64_t sessions = 0;       // NAMES that (re)bound the receiver to a new session or name list
  uint64_t accepted = 0;       // FRAME packets accepted (newer than the last accepted one)
  uint64_t duplicates = 0;     // FRAME with the same number as the last accepted: dropped
  uint64_t reordered = 0;      // FRAME older than the last accepted: dropped
  uint64_t dropped = 0;        // frame numbers skipped between accepted frames (lost in transit)
  uint64_t malformed = 0;      // bad magic, version, type, size, count, names, flags, values
  uint64_t truncated = 0;      // shorter than the header or than the size the header gives
  uint64_t bad_crc = 0;        // CRC-32 mismatch
  uint64_t wrong_session = 0;  // FRAME before any NAMES, or of another session than the bound one
  // Not a datagram outcome: NaN marker samples (occluded or not finite) summed over the accepted
  // frames, counting only markers of marker_order() that the stream carries.
  uint64_t occluded = 0;
};

// The latest accepted frame, remapped to the receiver's marker order.
struct StreamFrame {
  uint64_t frame_number = 0;
  double timestamp = 0.0;      // capture time from the packet, seconds
  uint32_t flags = 0;          // stream::kFrameCleaned mirrors ROMFACE_FRAME_CLEANED
  std::vector<float> markers;  // marker_count() * 3; NaN = occluded, not finite or not streamed
  std::chrono::steady_clock::time_point arrival{};  // when the datagram was read
  uint64_t sequence = 0;     // counters().accepted when it was accepted: changes iff a new frame
  std::size_t occluded = 0;  // NaN markers among the matched ones (not those the stream lacks)
};

class StreamReceiver {
 public:
  using Clock = std::chrono::steady_clock;

  StreamReceiver();
  ~StreamReceiver();
  StreamReceiver(const StreamReceiver&) = delete;
  StreamReceiver& operator=(const StreamReceiver&) = delete;

  // Bind a UDP socket to "HOST:PORT" (port 0: any free port, see port()). Non-blocking. Returns
  // false with a message naming the address and the OS reason. Re-opening closes first; counters
  // and session are reset.
  bool open(std::string_view address, std::string& error);
  void close();
  bool is_open() const { return socket_.is_open(); }
  uint16_t port() const { return bound_.port; }  // the bound port (0 if closed)
  std::string address() const { return bound_.to_string(); }

  // The marker order of latest().markers, e.g. the rig's (romface_rig_marker_name order).
  // Empty (the default): the stream's own order. Stream markers not in the list are ignored;
  // listed markers the stream lacks are NaN. Takes effect at once (the current session is
  // rebound; the latest frame is kept only if the order is unchanged).
  void set_marker_order(std::vector<std::string> names);
  const std::vector<std::string>& marker_order() const { return order_; }

  // Reads every pending datagram (at most max_datagrams; the rest stay queued for the next
  // call). Returns the number of frames accepted. Never blocks.
  std::size_t poll(std::size_t max_datagrams = 65536);
  // Blocks until a datagram is waiting (true) or `timeout_seconds` passed (false), for hosts
  // without a frame loop (headless renders). Reads nothing: poll() then does.
  bool wait_readable(double timeout_seconds) const;

  // One datagram from another transport (tests, fuzzers, a file): what poll() does per datagram.
  void process_datagram(const void* data, std::size_t size, Clock::time_point arrival);

  // Session (from the last binding NAMES packet).
  bool has_session() const { return has_session_; }
  uint32_t session() const { return session_; }
  const std::vector<std::string>& stream_marker_names() const { return stream_names_; }
  double stream_rate_hz() const { return stream_rate_hz_; }
  const std::string& stream_units() const { return stream_units_; }
  // Markers of marker_order() that the stream carries (= stream size when the order is empty).
  std::size_t matched_marker_count() const { return matched_; }

  // Floats per marker triple in latest().markers and markers_for_solve(): marker_order().size(),
  // or the stream's marker count when the order is empty (0 before any NAMES).
  std::size_t marker_count() const { return latest_.markers.size() / 3; }
  bool has_frame() const { return has_frame_; }
  const StreamFrame& latest() const { return latest_; }
  const StreamCounters& counters() const { return counters_; }
  void reset_counters() { counters_ = StreamCounters{}; }

  // Host policy (docs/stream.md): the latest frame's markers while it arrived less than
  // stale_seconds() before `now`, else marker_count() * 3 NaNs. Never NULL once marker_count()
  // > 0 (NULL before any NAMES when no order is set; the marker_count() is then 0 too).
  const float* markers_for_solve(Clock::time_point now) const;
  bool is_stale(Clock::time_point now) const;
  // Default 0.1 s, or 3 frame periods of the stream's nominal rate when that is longer.
  void set_stale_seconds(double seconds) { stale_override_ = seconds; }
  double stale_seconds() const;
  // Seconds since the latest frame arrived (infinity if none).
  double seconds_since_frame(Clock::time_point now) const;

  // One line for a HUD: "udp 127.0.0.1:9763  41/41 markers  frame 1234  60 Hz  received 1300
  // accepted 1240 dup 2 reord 1 lost 5 bad 0/0/0 session 0  STALLED 1.2 s".
  std::string status_line(Clock::time_point now) const;

 private:
  void bind_session(const stream::NamesView& names);
  void rebuild_remap();
  void accept_frame(const stream::FrameView& frame, Clock::time_point arrival);

  UdpSocket socket_;
  StreamAddress bound_;
  std::vector<uint8_t> buffer_;  // one datagram
  StreamCounters counters_;
  std::vector<std::string> order_;

  bool has_session_ = false;
  uint32_t session_ = 0;
  std::string names_block_;  // raw NAMES block of the bound session, to spot repeats cheaply
  std::vector<std::string> stream_names_;
  double stream_rate_hz_ = 0.0;
  std::string stream_units_;
  std::vector<int32_t> remap_;  // output slot -> stream marker, or -1
  std::size_t matched_ = 0;
  std::vector<std::string_view> scratch_names_;

  bool has_frame_ = false;
  bool has_last_number_ = false;
  uint64_t last_number_ = 0;
  StreamFrame latest_;
  std::vector<float> missing_;  // all NaN, marker_count() * 3
  double stale_override_ = -1.0;
};

// The sending end: an unbound UDP socket that sends to one address (`romface stream` and the
// tests use it). Never sends anywhere but the address given to open().
class StreamSender {
 public:
  StreamSender() = default;
  ~StreamSender();
  StreamSender(const StreamSender&) = delete;
  StreamSender& operator=(const StreamSender&) = delete;

  bool open(const StreamAddress& to, std::string& error);
  void close();
  // Sends one datagram. Returns false with the OS reason on failure (ECONNREFUSED, reported by
  // the kernel when nobody listens on loopback, is not a failure: UDP does not care).
  bool send(const void* data, std::size_t size, std::string& error);
  bool send(const std::vector<uint8_t>& packet, std::string& error) {
    return send(packet.data(), packet.size(), error);
  }

 private:
  UdpSocket socket_;
  StreamAddress to_;
};

}  // namespace romface::tools
