// A NatNet client: live markers from OptiTrack Motive (or any NatNet server, such as
// `romface stream --natnet-server`). Plain non-blocking UDP sockets, no thread: the host calls
// poll() from its own loop (the viewer once per rendered frame, right before solving).
// Protocol and choices in docs/natnet.md.
//
// Usage:
//   romface::tools::NatNetClient client;
//   romface::tools::NatNetClientOptions options;
//   options.server = "192.168.1.20";          // Motive's machine; port 1510 unless ":PORT"
//   options.marker_set = "Face";              // or "" for the only one
//   std::string error;
//   if (!client.open(options, error)) { fprintf(stderr, "%s\n", error.c_str()); ... }
//   client.set_marker_order(rig_marker_names);  // frames come out in the rig's order
//   client.set_output_units_metres(0.001);      // the profile's units are millimetres
//   for (;;) {
//     client.poll();
//     if (client.state() == NatNetState::failed) { print(client.message()); break; }
//     const auto now = NatNetClient::Clock::now();
//     romface_frame frame = {client.markers_for_solve(now), client.marker_count(), host_time, 0};
//     ...
//   }
//
// Connection: open() sends NAT_CONNECT to the server's command port and keeps sending it once a
// second until NAT_SERVERINFO answers (after connect_timeout_seconds without an answer the state
// is no_answer, with a message saying what to check; it keeps trying). The server's NatNet
// version picks the layout (3.0, 3.1, 4.0, 4.1; others fail with a message; 4.0 frames are read
// with or without the precision timestamp, both forms counted in NatNetCounters). Then
// NAT_REQUEST_MODELDEF (repeated until answered) gives the marker sets' marker names, and the
// "FrameRate" request the nominal rate. Unicast: NAT_KEEPALIVE from the command socket every
// keepalive_seconds; frames come to the command socket from the server's data port. Multicast:
// a second socket on the data port joined to the group. Frames are accepted on either socket, only
// from the server's host (others are counted as foreign and dropped).
//
// Markers: those of one marker set (options.marker_set; by default the only one besides Motive's
// "all"), in metres as streamed times the output scale. A marker is missing (NaN) when its
// marker-set position is (0,0,0) or not finite, or when the labeled-marker list of that model
// (known when a rigid body, skeleton or asset shares the set's name) flags it occluded or leaves
// it out while listing others of the model. A frame flagged "models changed", or whose set is
// missing or has another marker count than its description, makes the client re-read the model
// definitions (the frame is dropped and counted).
//
// Frame numbers: a frame older than the last accepted is dropped as reordered, the same one as a
// duplicate; skipped numbers are counted as dropped. A jump back of more than
// max(120, 2 s of frames) is a restart (Motive looping a take): accepted, counted.
//
// Nothing here throws or aborts on bad input: every datagram is counted (NatNetCounters) and
// junk is dropped. poll() allocates nothing while streaming; model definitions allocate.
// Not thread-safe: one client per thread.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "natnet_packet.h"
#include "udp_socket.h"

namespace romface::tools {

struct NatNetClientOptions {
  std::string server = "127.0.0.1";  // "HOST" or "HOST:PORT" (the command port, default 1510)
  std::string local;                 // local interface IPv4; "" = 127.0.0.1 for a loopback
                                     // server, else 0.0.0.0 (any)
  bool multicast = false;
  std::string multicast_group = natnet::kDefaultMulticastGroup;
  uint16_t data_port = natnet::kDefaultDataPort;  // multicast only (unicast frames come to the
                                                  // command socket)
  std::string marker_set;                         // "" = the only marker set besides "all"
  double connect_timeout_seconds = 2.0;        // no_answer after this long without NAT_SERVERINFO
  double retry_seconds = 1.0;                  // NAT_CONNECT / NAT_REQUEST_MODELDEF repeats
  double keepalive_seconds = 0.5;              // unicast
  natnet::Version client_version{4, 1, 0, 0};  // announced in NAT_CONNECT
};

enum class NatNetState {
  connecting,      // NAT_CONNECT sent, no answer yet (less than connect_timeout_seconds)
  no_answer,       // no NAT_SERVERINFO within connect_timeout_seconds: still retrying
  waiting_models,  // server known, model definitions not yet (or being re-read)
  streaming,       // marker set bound, frames accepted
  failed,          // cannot go on: unsupported NatNet version, marker set missing or ambiguous
                   // (re-evaluated when the server's models change)
};
const char* natnet_state_name(NatNetState state);  // "connecting", ...

// The options a user gives (`--natnet HOST --local IP --marker-set NAME --multicast GROUP`, in the
// tool and the viewer): multicast when `multicast_group` is not empty; the rest default.
NatNetClientOptions natnet_client_options(const std::string& server, const std::string& local,
                                          const std::string& marker_set,
                                          const std::string& multicast_group);

// Every received datagram lands in exactly one of the first group.
struct NatNetCounters {
  uint64_t received = 0;        // datagrams read (or given to process_datagram)
  uint64_t frames = 0;          // NAT_FRAMEOFDATA accepted
  uint64_t duplicates = 0;      // same frame number as the last accepted: dropped
  uint64_t reordered = 0;       // older than the last accepted (not a restart): dropped
  uint64_t before_models = 0;   // frames (or models) before the server info / models: dropped
  uint64_t model_mismatch = 0;  // frames without the bound set or with another marker count
  uint64_t control = 0;         // SERVERINFO, MODELDEF, RESPONSE, MESSAGESTRING, keep-alives ...
  uint64_t truncated = 0;       // shorter than their sizes say
  uint64_t malformed = 0;       // any other decoding failure
  uint64_t unknown = 0;         // unknown message ids
  uint64_t foreign = 0;         // from a host other than the server's
  // Not per datagram:
  uint64_t dropped = 0;        // frame numbers skipped between accepted frames
  uint64_t gap_events = 0;     // times frames were skipped
  uint64_t restarts = 0;       // frame numbers that jumped back (accepted)
  uint64_t occluded = 0;       // missing marker samples in accepted frames
  uint64_t model_reads = 0;    // NAT_MODELDEF decoded
  uint64_t connects_sent = 0;  // NAT_CONNECT sent
  // Frames that decoded (accepted or not), by the form of their suffix: 4.1 frames carry the
  // precision timestamp, 3.x frames do not, 4.0 frames either way (natnet_packet.h).
  uint64_t with_precision_timestamp = 0;
  uint64_t without_precision_timestamp = 0;
};

struct NatNetFrame {
  int32_t frame_number = 0;
  double timestamp = 0.0;      // server clock, seconds
  std::vector<float> markers;  // marker_count() * 3, output units; NaN = missing
  uint32_t occluded = 0;       // missing markers in this frame (of marker_count())
  std::chrono::steady_clock::time_point arrival{};
  uint64_t sequence = 0;  // counters().frames when accepted: changes iff a new frame
};

class NatNetClient {
 public:
  using Clock = std::chrono::steady_clock;

  NatNetClient() = default;
  NatNetClient(const NatNetClient&) = delete;
  NatNetClient& operator=(const NatNetClient&) = delete;

  // Sockets, then the first NAT_CONNECT. False with a message naming the address and the OS
  // reason (bad address, port in use ...). Re-opening closes first and resets everything.
  bool open(const NatNetClientOptions& options, std::string& error,
            Clock::time_point now = Clock::now());
  void close();
  bool is_open() const { return command_.is_open(); }

  // Reads every pending datagram of both sockets (at most max_datagrams), then sends what is due
  // (NAT_CONNECT retries, model requests, keep-alives). Returns the frames accepted. Never blocks.
  std::size_t poll(Clock::time_point now = Clock::now(), std::size_t max_datagrams = 4096);
  // Waits up to timeout_ms for a datagram on either socket (a recorder's idle wait).
  void wait(int timeout_ms) const;
  // One datagram from elsewhere (tests, fuzzers): what poll() does with one read from
  // from_ipv4. No sockets needed: a closed client takes the server address from `options` via
  // set_server_for_testing.
  void process_datagram(const void* data, std::size_t size, uint32_t from_ipv4,
                        Clock::time_point now);
  void set_server_for_testing(const NatNetClientOptions& options);

  NatNetState state() const { return state_; }
  // Why the state is not streaming (empty while streaming): "no NatNet server answered at ...".
  const std::string& message() const { return message_; }
  std::string server_address() const;  // "192.168.1.20:1510"
  bool multicast() const { return options_.multicast; }

  bool has_server_info() const { return has_server_info_; }
  const natnet::ServerInfo& server_info() const { return server_info_; }
  // "Motive 3.1.0.0, NatNet 4.1" (empty before NAT_SERVERINFO).
  std::string server_description() const;
  bool has_models() const { return has_models_; }
  const natnet::ModelDefinitions& models() const { return models_; }
  // The bound marker set and its marker names (empty until bound).
  const std::string& marker_set_name() const { return set_name_; }
  const std::vector<std::string>& stream_marker_names() const { return set_markers_; }
  // Nominal rate: the server's answer to "FrameRate", else measured from arrivals (0 if unknown).
  double frame_rate_hz() const;

  // Output order, e.g. the rig's marker names (empty: the set's own order). A name matches a
  // set marker of the same name, or one named "<set>_<name>" or "<set>:<name>".
  void set_marker_order(std::vector<std::string> names);
  const std::vector<std::string>& marker_order() const { return order_; }
  std::size_t matched_marker_count() const { return matched_; }
  // Output units: metres per unit (0.001 for millimetres). Default 1 (metres, as streamed).
  void set_output_units_metres(double metres_per_unit);

  std::size_t marker_count() const { return latest_.markers.size() / 3; }
  bool has_frame() const { return has_frame_; }
  const NatNetFrame& latest() const { return latest_; }
  const NatNetCounters& counters() const { return counters_; }

  // The latest frame's markers while it arrived less than stale_seconds() before `now`, else
  // all NaN (the solver's dropout policy then holds and eases to rest). NULL when
  // marker_count() is 0.
  const float* markers_for_solve(Clock::time_point now) const;
  bool is_stale(Clock::time_point now) const;
  double stale_seconds() const;  // 0.1 s, or 3 frame periods when longer
  double seconds_since_frame(Clock::time_point now) const;

  // One line for a HUD: "natnet 127.0.0.1:1510 Motive 3.1.0.0 NatNet 4.1 set Face 41/41 markers
  // frame 1234 120 Hz frames 1300 lost 2 occluded 15 bad 0/0 foreign 0 precision timestamp
  // 1300/0 ..." (frames with/without it)
  std::string status_line(Clock::time_point now) const;

 private:
  void handle(const uint8_t* data, std::size_t size, uint32_t from_ipv4, Clock::time_point now);
  void on_server_info(const uint8_t* payload, std::size_t size, Clock::time_point now);
  void on_model_definitions(const uint8_t* payload, std::size_t size);
  void on_frame(const uint8_t* payload, std::size_t size, Clock::time_point now);
  bool decode_frame(const uint8_t* payload, std::size_t size, natnet::FrameView& frame);
  bool accept_frame_number(int32_t frame_number);
  uint32_t write_markers(const natnet::FrameView& frame, const natnet::MarkerSetView& set);
  void bind_marker_set();
  void rebuild_remap();
  void request_models(Clock::time_point now);
  void send_message(const std::vector<uint8_t>& packet);
  void set_state(NatNetState state, std::string message);

  NatNetClientOptions options_;
  uint32_t server_ipv4_ = 0;
  uint16_t server_port_ = 0;
  UdpSocket command_;
  UdpSocket data_;  // multicast only
  std::vector<uint8_t> buffer_;
  std::vector<uint8_t> out_;

  NatNetState state_ = NatNetState::connecting;
  std::string message_;
  Clock::time_point opened_{};
  Clock::time_point last_connect_{};
  Clock::time_point last_model_request_{};
  Clock::time_point last_keepalive_{};
  bool models_wanted_ = false;

  bool has_server_info_ = false;
  natnet::ServerInfo server_info_;
  natnet::Layout layout_ = natnet::Layout::v4_1;
  bool has_models_ = false;
  natnet::ModelDefinitions models_;
  float reported_rate_ = 0.0f;

  std::string set_name_;
  std::vector<std::string> set_markers_;
  int32_t model_id_ = -1;               // labeled markers' model id of the set, or -1
  std::vector<int32_t> labeled_index_;  // labeled marker id -> set marker index, or -1
  std::vector<uint8_t> labeled_seen_;   // per set marker: 0 absent, 1 seen, 2 occluded

  std::vector<std::string> order_;
  std::vector<int32_t> remap_;  // output slot -> set marker index, or -1
  std::size_t matched_ = 0;
  float scale_ = 1.0f;  // metres -> output units

  bool has_frame_ = false;
  NatNetFrame latest_;
  std::vector<float> missing_;
  double measured_period_ = 0.0;  // seconds, smoothed
  Clock::time_point last_arrival_{};
  NatNetCounters counters_;
};

}  // namespace romface::tools
