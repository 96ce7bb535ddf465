// Where marker frames come from. A FrameSource delivers frames in the rig's marker order
// (romface_rig_marker_name), capture units of the profile, NaN for a missing marker.
//   TakeSource (take_source.h): a take on disk (TRC, C3D or baked .take), seekable, with a
//   timeline. LiveSource (live_source.h, on editor_tools/io/stream_receiver.h): frames as they
//   arrive over UDP; frame_count() is 0 and the host calls poll() once per display frame instead of
//   seeking (headless renders call wait_for_frame() first), and shows live_status().
// A new live transport (a NatNet client, say) is one more FrameSource with poll(),
// wait_for_frame() and live_status(), opened by its own open_*_source() factory that
// RuntimeHost::open() calls for its command-line option; the viewer needs nothing else.
#pragma once

#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>

namespace romface_viewer {

// What a live source shows in the panel's "Live" section and in headless messages. Counters
// run from when the source was opened; a field a transport does not know stays at its default.
struct LiveStatus {
  std::string transport;   // what it listens on or talks to: "udp 127.0.0.1:9763"
  std::string server;      // who sends, when the transport says: "Motive 3.1.0.0, NatNet 4.1"
  std::string marker_set;  // the stream's marker set, when it has names: "Face"
                           // ("" for romface's UDP stream, whose packets do not say)
  bool connected = false;  // a sender or server is bound (UDP: a NAMES packet arrived)
  // What the user should know or do now, "" when all is well: "nothing received yet: is ...",
  // "no server answered within 2 s, retrying ...", "stalled 1.2 s". Headless errors quote it.
  std::string message;
  double rate_hz = 0.0;            // the sender's nominal frame rate, 0 if unknown
  bool has_frame = false;          // a frame arrived (last_frame_number is valid)
  uint64_t last_frame_number = 0;  // the sender's number of the latest frame
  uint64_t frames = 0;             // frames accepted
  uint64_t dropped = 0;            // frame numbers skipped between accepted frames (lost)
  uint64_t occluded = 0;        // missing marker samples (NaN) in the latest frame, counting only
                                // markers the sender carries (markers_matched of them)
  uint64_t occluded_total = 0;  // the same summed over every accepted frame
  size_t markers_matched = 0;   // rig markers the sender carries ...
  size_t markers_expected = 0;  // ... of this many (the rig's markers)
  // Since the latest frame arrived; infinity before the first.
  double seconds_since_frame = std::numeric_limits<double>::infinity();
  bool stale = false;   // the latest frame is too old to solve: the face goes through the
                        // solver's dropout policy (hold, then ease to rest)
  std::string details;  // transport counters for experts, one line ("" if none): UDP's
                        // "received 1300 accepted 1240 dup 2 reord 1 lost 5 bad 0/0/0/0"
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;

  // For the UI and messages, e.g. "AnimFace_JawMoCap.trc (TRC, raw, 1590 frames at 60 Hz)".
  virtual std::string description() const = 0;
  // ROMFACE_FRAME_RAW (the solver stabilises) or ROMFACE_FRAME_CLEANED (baked, cleaned takes).
  virtual uint32_t frame_flags() const = 0;
  // Number of rig markers per frame.
  virtual size_t marker_count() const = 0;

  // Seekable sources. A live source has no frames to seek (frame_count() == 0).
  virtual size_t frame_count() const = 0;
  virtual double rate_hz() const = 0;
  // Seconds from the first frame (the first frame is at 0), non-decreasing.
  virtual double frame_time(size_t frame) const = 0;
  // Writes marker_count() * 3 floats of frame `frame` (< frame_count()).
  virtual void read_frame(size_t frame, float* markers) const = 0;

  // Live sources: drains what arrived and writes the markers to solve now (marker_count() * 3
  // floats): the latest frame while it is fresh, all NaN once it is stale. `time` is the host's
  // clock in seconds since the source was opened (non-decreasing: solve at it). False for takes.
  virtual bool poll(float* /*markers*/, double& /*time*/) { return false; }
  // Live sources: blocks until a frame newer than the one the last poll() delivered has arrived
  // (true; poll() then delivers it, or a newer one) or `timeout_seconds` passed (false). For
  // hosts without a frame loop (headless renders). False at once for takes.
  virtual bool wait_for_frame(double /*timeout_seconds*/) { return false; }
  // Live sources: fills `status` and returns true; takes return false.
  virtual bool live_status(LiveStatus& /*status*/) const { return false; }

  double duration() const { return frame_count() > 1 ? frame_time(frame_count() - 1) : 0.0; }
  // The last frame whose time is <= `time` (the first frame for earlier times).
  size_t frame_at(double time) const;
};

// For the live sources: "stalled 1.2 s: the face holds, then eases to rest".
std::string stalled_message(double seconds_since_frame);

// For the live sources' wait_for_frame: calls `poll()` (1: a new frame is there, -1: none will
// come, 0: not yet) until it says 1 or -1 or `timeout_seconds` pass, calling
// `wait(remaining_seconds)` to block for input in between.
template <typename Poll, typename Wait>
bool wait_for_new_frame(double timeout_seconds, Poll poll, Wait wait) {
  using Clock = std::chrono::steady_clock;
  const Clock::time_point deadline =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(
                         std::chrono::duration<double>(std::fmax(timeout_seconds, 0.0)));
  for (;;) {
    const int state = poll();
    if (state != 0) return state > 0;
    const double remaining = std::chrono::duration<double>(deadline - Clock::now()).count();
    if (remaining <= 0.0) return false;
    wait(remaining);
  }
}

}  // namespace romface_viewer
