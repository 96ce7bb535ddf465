// A NatNet server that replays markers as Motive streams them, for `romface stream
// --natnet-server`, the tests and users without Motive (docs/natnet.md). It answers NAT_CONNECT
// with NAT_SERVERINFO, NAT_REQUEST_MODELDEF with the model definitions (one marker set; from 4.1
// also an asset of the same name, whose labeled markers carry occlusion flags), "FrameRate" with
// the rate, and other requests with NAT_UNRECOGNIZED_REQUEST; it sends frames in the chosen
// bitstream version, from its data socket, to every client that connected (unicast) or to a
// multicast group.
//
//   NatNetServer server;
//   NatNetServerOptions options;            // 127.0.0.1:1510, data port 1511, NatNet 4.1
//   options.marker_names = take.marker_names;
//   if (!server.open(options, error)) ...
//   for (each frame) { server.poll(); server.send_frame(number, time, xyz_metres, error); }
//
// Not thread-safe; poll() and send_frame() never block.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "natnet_packet.h"
#include "udp_socket.h"

namespace romface::tools {

// How a missing marker appears in the frame's labeled-marker list (in the marker set it is
// always (0,0,0), as Motive sends it).
enum class LabeledOcclusion {
  flagged,   // listed with kMarkerOccluded and its last position
  left_out,  // not listed
  none,      // no labeled list for the set (3.x/4.0 servers without an asset do this)
};

struct NatNetServerOptions {
  std::string address = "127.0.0.1";                    // the interface the sockets bind to
  uint16_t command_port = natnet::kDefaultCommandPort;  // 0: any free port (see command_port())
  uint16_t data_port = natnet::kDefaultDataPort;        // 0: any free port
  natnet::Version bitstream{4, 1, 0, 0};
  // 4.0 only: false sends frames without the precision timestamp, as the SDK's PacketClient.cpp
  // reads 4.0 (true: with it, as NatNetClient.py reads 4.0). open() refuses false in 3.x (never
  // carries it) and 4.1 (always does).
  bool precision_timestamp = true;
  std::string application = "romface";
  natnet::Version application_version{0, 0, 0, 0};
  std::string multicast_group;  // "" = unicast to the clients that connected
  std::string marker_set = "Face";
  std::vector<std::string> marker_names;
  int32_t asset_id = 1;  // the 4.1 asset's id (the labeled markers' model id)
  LabeledOcclusion labeled = LabeledOcclusion::flagged;
  float frame_rate = 0.0f;               // answered to "FrameRate" (0: unrecognized)
  double client_timeout_seconds = 10.0;  // unicast clients silent longer than this are dropped
};

struct NatNetServerCounters {
  uint64_t received = 0;
  uint64_t connects = 0;
  uint64_t model_requests = 0;
  uint64_t requests = 0;  // NAT_REQUEST (commands)
  uint64_t keepalives = 0;
  uint64_t ignored = 0;      // junk and unknown messages
  uint64_t frames_sent = 0;  // frames (one per send_frame, whatever the client count)
};

class NatNetServer {
 public:
  using Clock = std::chrono::steady_clock;

  bool open(const NatNetServerOptions& options, std::string& error);
  void close();
  uint16_t command_port() const { return command_.port(); }
  uint16_t data_port() const { return data_.port(); }
  natnet::Layout layout() const { return layout_; }

  // Answers pending requests. Returns the number of datagrams handled.
  std::size_t poll(Clock::time_point now = Clock::now());
  // Waits up to timeout_ms for a request.
  void wait(int timeout_ms) const { command_.wait_readable(timeout_ms); }
  // A client has asked for the model definitions (it can read frames).
  bool has_ready_client() const { return ready_; }
  std::size_t client_count() const { return clients_.size(); }

  // Sends one frame: marker_names().size() * 3 floats in metres, NaN = missing (sent as
  // (0,0,0), and in the labeled list as the options say). Extra content for tests (rigid
  // bodies, a skeleton, force plates ...) goes in `extra`'s other fields.
  bool send_frame(int32_t frame_number, double timestamp, const float* xyz_metres,
                  std::string& error, const natnet::FrameContent* extra = nullptr);
  // Changes the marker names (a server whose models change mid-stream): the next frame carries
  // kFrameModelsChanged.
  void set_marker_names(std::vector<std::string> names);
  // Raw datagram to every client (tests: junk, forged packets) from the data socket.
  bool send_raw(const std::vector<uint8_t>& datagram, std::string& error);

  const natnet::ModelDefinitions& models() const { return models_; }
  const NatNetServerCounters& counters() const { return counters_; }

 private:
  struct Client {
    uint32_t ipv4 = 0;
    uint16_t port = 0;
    Clock::time_point last_heard{};
  };
  void build_models();
  void touch_client(uint32_t ipv4, uint16_t port, Clock::time_point now);

  NatNetServerOptions options_;
  natnet::Layout layout_ = natnet::Layout::v4_1;
  uint32_t group_ = 0;
  UdpSocket command_;
  UdpSocket data_;
  std::vector<Client> clients_;
  bool ready_ = false;
  bool models_changed_ = false;
  natnet::ModelDefinitions models_;
  std::vector<uint8_t> in_;
  std::vector<uint8_t> out_;
  std::vector<float> set_xyz_;  // the marker set as sent: (0,0,0) for missing
  std::vector<float> last_known_;
  natnet::FrameContent frame_;
  NatNetServerCounters counters_;
};

}  // namespace romface::tools
