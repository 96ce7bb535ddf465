// Where `romface record` gets live frames from: one small interface per source, so the recorder
// (cmd_record.cpp) does not care whether frames come from romface's UDP stream (--listen) or a
// capture system's own protocol (NatNet: live_input_natnet.cpp).
//
// Contract (the recorder's loop):
//   std::unique_ptr<LiveInput> input = make_udp_input(address);
//   if (!input->open(error)) throw DataError{error};
//   for (;;) {
//     switch (input->next()) {                   // never blocks; one event per call
//       case LiveInput::Event::none:  input->wait(1 ms); break;   // nothing pending
//       case LiveInput::Event::marker_set: ... input->marker_set() ...; break;  // (re)bound
//       case LiveInput::Event::frame: ... input->frame() ...; break;  // one accepted frame
//     }
//   }
//
// - A source reports every frame it accepts, one by one, in arrival order (a host that shows
//   only the latest frame may skip; a recorder may not). Dropping duplicates and reordered
//   frames is the source's business (it counts them for counters_line()); the recorder also
//   drops a frame number <= the last, as a safety net.
// - marker_set is reported when the source binds a marker set: before the first frame, and again
//   whenever the sender's session or names change. Frames then follow in that set's order.
// - Pointers returned (frame().xyz) stay valid until the next call to next().
// - Not thread-safe; a source may run its own threads internally, but next() is called from one.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "natnet_client.h"
#include "stream_receiver.h"

namespace romface::cli {

class LiveInput {
 public:
  enum class Event { none, marker_set, frame };

  struct MarkerSet {
    std::vector<std::string> names;
    std::string units;     // "mm", "cm", "m", or "" when the source does not say
    double rate_hz = 0.0;  // nominal frame rate, 0 = unknown
    std::string session;   // names the binding in messages: "session 0x1a2b3c4d"
  };

  struct Frame {
    uint64_t frame_number = 0;   // the source's frame counter, +1 per captured frame
    double timestamp = 0.0;      // capture time, seconds (any epoch)
    uint32_t flags = 0;          // tools::stream::kFrameCleaned when already cleaned
    const float* xyz = nullptr;  // marker_set().names.size() * 3 floats, NaN = missing
  };

  virtual ~LiveInput() = default;

  // The source as messages name it: "udp 127.0.0.1:9763" (after open(): the bound port).
  virtual std::string name() const = 0;
  // What should be sending, for the "no frames" error: "`romface stream TAKE --to
  // 127.0.0.1:9763` (or the capture system)".
  virtual std::string sender_hint() const = 0;
  // Binds / connects. False with `error` naming the address and the OS reason.
  virtual bool open(std::string& error) = 0;
  // The next event, without blocking.
  virtual Event next() = 0;
  // Valid after Event::marker_set (and until the next one).
  virtual const MarkerSet& marker_set() const = 0;
  // Valid after Event::frame, until the next call to next().
  virtual const Frame& frame() const = 0;
  // Waits until data may be pending, at most `at_most` (default: sleeps; a source with a file
  // descriptor may poll() it).
  virtual void wait(std::chrono::milliseconds at_most);
  // Whether anything at all arrived (for the "no frames" error: junk or another session).
  virtual bool received_anything() const = 0;
  // The transport's counters for the summary: "datagrams: 102 received, 2 NAMES, ..." (one line,
  // no newline).
  virtual std::string counters_line() const = 0;
};

// romface's own UDP stream (docs/stream.md) on `address` (port 0: any free port).
std::unique_ptr<LiveInput> make_udp_input(const tools::StreamAddress& address);
// An OptiTrack NatNet server (docs/natnet.md). Frames in the marker set's order, in metres;
// next() throws DataError when the client fails (unsupported version, marker set not found or
// ambiguous) and tells "no server answered" once on stderr.
std::unique_ptr<LiveInput> make_natnet_input(const tools::NatNetClientOptions& options);

}  // namespace romface::cli
