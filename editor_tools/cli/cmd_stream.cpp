// `romface stream TAKE --to HOST:PORT`: replays a take (TRC, C3D or .take) over UDP as a live
// capture system would (docs/stream.md): NAMES first and once a second, FRAME packets paced by the
// steady clock.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "command.h"
#include "natnet_server.h"
#include "number_flags.h"
#include "stream_packet.h"
#include "stream_receiver.h"
#include "take_flags.h"

namespace romface::cli {
namespace {

namespace stream = romface::tools::stream;
using Clock = std::chrono::steady_clock;

// The rates a stream is sent at (--rate, or the take's own).
constexpr double kMinRateHz = 1.0, kMaxRateHz = 100000.0;

volatile std::sig_atomic_t g_interrupted = 0;
void on_interrupt(int) { g_interrupted = 1; }

struct Options {
  std::string take_path;
  std::string to;
  double rate_hz = 0.0;  // 0: the take's DataRate
  bool loop = false;
  long long frames = -1;  // -1: to the end (forever with --loop)
  long long start = 0;
  long long end = -1;  // last row sent (the loop's end); -1: the take's last
  double names_interval = 1.0;
  bool cleaned = false;
  TakeReadFlags reading;
  // --natnet-server
  bool natnet = false;
  std::string bind = "127.0.0.1";
  int command_port = tools::natnet::kDefaultCommandPort;
  int data_port = tools::natnet::kDefaultDataPort;
  std::string bitstream = "4.1";
  std::string marker_set = "Face";
  std::string multicast;
  std::string occluded = "flagged";
  bool no_precision_timestamp = false;
  bool no_wait = false;
};

uint32_t random_session() {
  std::random_device device;
  uint32_t session = 0;
  while (session == 0) session = device();
  return session;
}

// Sleeps until `when`, in slices, so Ctrl-C stops a slow stream promptly.
void sleep_until(Clock::time_point when) {
  for (;;) {
    const Clock::time_point now = Clock::now();
    if (now >= when || g_interrupted) return;
    std::this_thread::sleep_until(std::min(when, now + std::chrono::milliseconds(50)));
  }
}

// `romface stream TAKE --natnet-server`: the take as Motive streams it (natnet_server.h).
// Over 80 lines: the server's set-up, its paced send loop and the summary, in order.
int run_natnet(const Options& o, const tools::Take& take, std::size_t first, std::size_t span,
               uint64_t total, bool forever, double rate) {
  tools::NatNetServerOptions so;
  so.address = o.bind;
  so.command_port = uint16_t(o.command_port);
  so.data_port = uint16_t(o.data_port);
  if (!tools::natnet::parse_version(o.bitstream, so.bitstream))
    throw UsageError{"--bitstream: \"" + o.bitstream +
                     "\" is not a NatNet version romface writes (" +
                     tools::natnet::supported_versions_text() + ")"};
  so.application = "romface stream";
  so.application_version = {ROMFACE_VERSION_MAJOR, ROMFACE_VERSION_MINOR, ROMFACE_VERSION_PATCH, 0};
  so.multicast_group = o.multicast;
  so.marker_set = o.marker_set;
  so.marker_names = take.marker_names;
  so.frame_rate = float(rate);
  so.precision_timestamp = !o.no_precision_timestamp;
  if (o.occluded == "flagged") so.labeled = tools::LabeledOcclusion::flagged;
  else if (o.occluded == "left-out") so.labeled = tools::LabeledOcclusion::left_out;
  else if (o.occluded == "none") so.labeled = tools::LabeledOcclusion::none;
  else throw UsageError{"--occluded: \"" + o.occluded + "\" is not flagged, left-out or none"};
  tools::NatNetServer server;
  std::string error;
  if (!server.open(so, error)) throw DataError{error};

  const std::size_t markers = take.marker_count();
  const double metres = tools::millimetres_per_unit(take.units) / 1000.0;
  std::printf("romface stream: %s: %zu markers, %zu frames at %g Hz (%s)\n", o.take_path.c_str(),
              markers, take.frame_count(), take.data_rate_hz, tools::unit_name(take.units));
  std::printf(
      "NatNet %s%s server \"%s\" on %s: command port %u, data port %u, marker set \"%s\", %s\n",
      o.bitstream.c_str(), o.no_precision_timestamp ? " (without the precision timestamp)" : "",
      so.application.c_str(), o.bind.c_str(), unsigned(server.command_port()),
      unsigned(server.data_port()), o.marker_set.c_str(),
      o.multicast.empty() ? "unicast to the clients that connect"
                          : ("multicast to " + o.multicast).c_str());
  g_interrupted = 0;
  void (*previous)(int) = std::signal(SIGINT, on_interrupt);
  if (!o.no_wait) {
    std::printf("waiting for a NatNet client (Ctrl-C stops)\n");
    std::fflush(stdout);
    while (!server.has_ready_client() && !g_interrupted) {
      server.wait(50);
      server.poll();
    }
  }
  if (forever)
    std::printf("sending frames from %zu in a loop at %g Hz (Ctrl-C stops)\n", first, rate);
  else
    std::printf("sending %llu frames from %zu%s at %g Hz\n", static_cast<unsigned long long>(total),
                first, o.loop ? " in a loop" : "", rate);
  std::fflush(stdout);

  std::vector<float> xyz(markers * 3);
  uint64_t frames_sent = 0;
  double worst_late = 0.0;
  const Clock::time_point t0 = Clock::now();
  const auto at = [&](double seconds) {
    return t0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
  };
  for (uint64_t k = 0; (forever || k < total) && !g_interrupted; ++k) {
    const double when = double(k) / rate;
    // Answer requests while waiting for the frame's time.
    for (;;) {
      server.poll();
      const Clock::time_point now = Clock::now();
      if (now >= at(when) || g_interrupted) break;
      const auto left =
          std::chrono::duration_cast<std::chrono::milliseconds>(at(when) - now).count();
      if (left > 1) server.wait(int(std::min<long long>(left - 1, 50)));
      else std::this_thread::sleep_until(at(when));
    }
    if (g_interrupted) break;
    worst_late =
        std::max(worst_late, std::chrono::duration<double>(Clock::now() - at(when)).count());
    const std::size_t row = first + std::size_t(k % span);
    for (std::size_t m = 0; m < markers; ++m)
      for (std::size_t c = 0; c < 3; ++c) xyz[3 * m + c] = float(take.position(row, m)[c] * metres);
    if (!server.send_frame(int32_t(uint64_t(first) + k), when, xyz.data(), error))
      throw DataError{error};
    ++frames_sent;
  }
  // Give late requests an answer before going away.
  server.poll();
  std::signal(SIGINT, previous);
  const double elapsed = std::chrono::duration<double>(Clock::now() - t0).count();
  const tools::NatNetServerCounters& c = server.counters();
  std::printf(
      "sent %llu NatNet frames in %.3f s%s to %zu client(s); answered %llu connects, %llu "
      "model requests, %llu commands; worst send %.2f ms behind schedule\n",
      static_cast<unsigned long long>(frames_sent), elapsed, g_interrupted ? " (interrupted)" : "",
      server.client_count(), static_cast<unsigned long long>(c.connects),
      static_cast<unsigned long long>(c.model_requests),
      static_cast<unsigned long long>(c.requests), worst_late * 1e3);
  return kExitOk;
}

// The flags' checks together (before the take is read; each value's own range is checked while
// parsing: number_flags.h); the UDP destination unless --natnet-server.
tools::StreamAddress check_stream_flags(const Options& o) {
  tools::StreamAddress to;
  std::string error;
  if (o.natnet && !o.to.empty()) throw UsageError{"--to and --natnet-server exclude each other"};
  if (!o.natnet && o.to.empty())
    throw UsageError{"--to HOST:PORT (or --natnet-server) is required"};
  if (!o.natnet && !tools::parse_stream_address(o.to, false, to, error))
    throw UsageError{"--to: " + error};
  if (o.no_precision_timestamp) {
    tools::natnet::Version version;
    tools::natnet::Layout layout = tools::natnet::Layout::v4_1;
    if (!o.natnet) throw UsageError{"--no-precision-timestamp is for --natnet-server"};
    if (tools::natnet::parse_version(o.bitstream, version) &&
        (!tools::natnet::layout_of(version, layout) || layout != tools::natnet::Layout::v4_0))
      throw UsageError{
          "--no-precision-timestamp needs --bitstream 4.0: only NatNet 4.0 frames "
          "come with or without the precision timestamp (3.x never has it, 4.1 "
          "always)"};
  }
  return to;
}

// Frames to send over `rows` rows: --frames (looping past the end with --loop), else each row once.
uint64_t frames_to_send(const Options& o, std::size_t rows) {
  if (o.frames < 0) return uint64_t(rows);
  return o.loop ? uint64_t(o.frames) : std::min<uint64_t>(uint64_t(o.frames), rows);
}

// Over 80 lines: one straight sequence (checks, the take, the span, the UDP send loop and its
// summary) whose parts share a dozen locals; the NatNet path is run_natnet.
int run(const Options& o) {
  std::string error;
  const tools::StreamAddress to = check_stream_flags(o);

  const tools::Take take = read_take(o.take_path, o.reading);
  if (take.marker_count() == 0) throw DataError{o.take_path + ": the take has no markers"};
  if (take.marker_count() > stream::kMaxMarkers)
    throw DataError{o.take_path + ": " + std::to_string(take.marker_count()) +
                    " markers; a stream carries at most " + std::to_string(stream::kMaxMarkers)};
  if (std::size_t(o.start) >= take.frame_count())
    throw UsageError{"--start: " + std::to_string(o.start) + " is past the take's last frame (" +
                     std::to_string(take.frame_count() - 1) + ")"};
  if (o.end >= 0 && (o.end < o.start || std::size_t(o.end) >= take.frame_count()))
    throw UsageError{"--end: " + std::to_string(o.end) + " is not a row from --start (" +
                     std::to_string(o.start) + ") to the take's last (" +
                     std::to_string(take.frame_count() - 1) + ")"};
  const std::size_t last_row = o.end >= 0 ? std::size_t(o.end) : take.frame_count() - 1;
  const double rate = o.rate_hz > 0.0 ? o.rate_hz : take.data_rate_hz;
  if (!(rate >= kMinRateHz && rate <= kMaxRateHz)) {  // at 1e-9 Hz it would never end
    char why[128];
    std::snprintf(why, sizeof why,
                  "the take's rate %g Hz is not one to stream at (%g to %g Hz); "
                  "give --rate",
                  take.data_rate_hz, kMinRateHz, kMaxRateHz);
    throw DataError{o.take_path + ": " + why};
  }

  if (o.natnet) {
    const std::size_t first_row = std::size_t(o.start);
    const std::size_t rows = last_row + 1 - first_row;
    return run_natnet(o, take, first_row, rows, frames_to_send(o, rows), o.loop && o.frames < 0,
                      rate);
  }

  const uint32_t session = random_session();
  std::vector<uint8_t> names_packet;
  if (!stream::encode_names(session, take.marker_names, rate, tools::unit_name(take.units),
                            names_packet, &error))
    throw DataError{o.take_path + ": " + error};

  const std::size_t markers = take.marker_count();
  const std::size_t first = std::size_t(o.start);
  const std::size_t span = last_row + 1 - first;
  const bool forever = o.loop && o.frames < 0;
  const uint64_t total = frames_to_send(o, span);
  const std::size_t frame_size = stream::frame_packet_size(markers);

  tools::StreamSender sender;
  if (!sender.open(to, error)) throw DataError{error};

  std::printf("romface stream: %s: %zu markers, %zu frames at %g Hz (%s)\n", o.take_path.c_str(),
              markers, take.frame_count(), take.data_rate_hz, tools::unit_name(take.units));
  if (forever)
    std::printf("sending frames from %zu in a loop to %s at %g Hz (Ctrl-C stops)", first,
                to.to_string().c_str(), rate);
  else
    std::printf("sending %llu frames from %zu%s to %s at %g Hz",
                static_cast<unsigned long long>(total), first, o.loop ? " in a loop" : "",
                to.to_string().c_str(), rate);
  std::printf(", session 0x%08x, %zu-byte FRAME and %zu-byte NAMES packets, NAMES every %g s\n",
              session, frame_size, names_packet.size(), o.names_interval);
  if (frame_size > stream::kMtuPacketSize && (to.ipv4 >> 24) != 127)
    std::fprintf(stderr,
                 "romface stream: warning: %zu-byte frames exceed %zu bytes and will be "
                 "IP-fragmented off loopback (a lost fragment loses the frame)\n",
                 frame_size, stream::kMtuPacketSize);
  std::fflush(stdout);

  g_interrupted = 0;
  void (*previous)(int) = std::signal(SIGINT, on_interrupt);
  std::vector<float> xyz(markers * 3);
  std::vector<uint8_t> frame_packet;
  uint64_t frames_sent = 0, names_sent = 0, bytes_sent = 0;
  double worst_late = 0.0;
  const Clock::time_point t0 = Clock::now();
  const auto at = [&](double seconds) {
    return t0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
  };
  Clock::time_point next_names = t0;
  for (uint64_t k = 0; (forever || k < total) && !g_interrupted; ++k) {
    const double when = double(k) / rate;
    sleep_until(at(when));
    if (g_interrupted) break;
    const Clock::time_point now = Clock::now();
    worst_late = std::max(worst_late, std::chrono::duration<double>(now - at(when)).count());
    if (now >= next_names) {
      if (!sender.send(names_packet, error)) throw DataError{error};
      ++names_sent;
      bytes_sent += names_packet.size();
      while (next_names <= now)
        next_names = next_names + std::chrono::duration_cast<Clock::duration>(
                                      std::chrono::duration<double>(o.names_interval));
    }
    const std::size_t row = first + std::size_t(k % span);
    for (std::size_t m = 0; m < markers; ++m)
      for (std::size_t c = 0; c < 3; ++c) xyz[3 * m + c] = float(take.position(row, m)[c]);
    stream::encode_frame(session, uint64_t(first) + k, when, xyz.data(), markers,
                         o.cleaned ? stream::kFrameCleaned : 0u, frame_packet);
    if (!sender.send(frame_packet, error)) throw DataError{error};
    ++frames_sent;
    bytes_sent += frame_packet.size();
  }
  std::signal(SIGINT, previous);
  const double elapsed = std::chrono::duration<double>(Clock::now() - t0).count();
  std::printf(
      "sent %llu NAMES + %llu FRAME packets (%llu bytes) in %.3f s%s; worst send %.2f ms "
      "behind schedule\n",
      static_cast<unsigned long long>(names_sent), static_cast<unsigned long long>(frames_sent),
      static_cast<unsigned long long>(bytes_sent), elapsed, g_interrupted ? " (interrupted)" : "",
      worst_late * 1e3);
  return kExitOk;
}

const Registration registration(80, "stream", [](CLI::App& app) {
  auto options = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand(
      "stream",
      "Replay a take over UDP as a live capture system would (packet format: docs/stream.md)");
  sub->add_option("take", options->take_path, "Take to send (TRC, C3D or .take)")->required();
  sub->add_option("--to", options->to, "Receiver address HOST:PORT (IPv4, e.g. 127.0.0.1:9763)");
  real_number(sub->add_option("--rate", options->rate_hz,
                              "Frames per second (default: the take's DataRate)"),
              kMinRateHz, kMaxRateHz);
  sub->add_flag("--loop", options->loop,
                "Start again after the last frame (forever without --frames)");
  whole_number(sub->add_option("--frames", options->frames,
                               "Number of frames to send (with --loop: in total)"),
               1, kMaxFrameCount);
  whole_number(
      sub->add_option("--start", options->start, "First frame to send (0-based row of the take)"),
      0, kMaxFrameCount);
  whole_number(
      sub->add_option("--end", options->end,
                      "Last frame to send (0-based row; with --loop, where the loop turns)"),
      0, kMaxFrameCount);
  real_number(sub->add_option("--names-every", options->names_interval,
                              "Seconds between NAMES packets, so late listeners can start (default "
                              "1)"),
              0.0, 3600.0, true);
  sub->add_flag("--cleaned", options->cleaned,
                "Flag frames as already cleaned (ROMFACE_FRAME_CLEANED): for takes written by "
                "`romface clean`");
  sub->add_flag(
      "--natnet-server", options->natnet,
      "Be an OptiTrack NatNet server instead (as Motive streams: docs/natnet.md); waits for a "
      "client, then plays");
  sub->add_option("--bind", options->bind,
                  "--natnet-server: local IPv4 to serve on (default 127.0.0.1)");
  port_number(sub->add_option("--command-port", options->command_port,
                              "--natnet-server: command port (default 1510; 0 = any free port)"),
              true);
  port_number(sub->add_option("--data-port", options->data_port,
                              "--natnet-server: data port (default 1511)"),
              true);
  sub->add_option("--bitstream", options->bitstream,
                  "--natnet-server: NatNet version of the packets: 3.0, 3.1, 4.0 or 4.1 (default)");
  sub->add_option("--marker-set", options->marker_set,
                  "--natnet-server: marker set name (default Face)");
  sub->add_option("--multicast", options->multicast,
                  "--natnet-server: send frames to this multicast group instead of unicast");
  sub->add_option("--occluded", options->occluded,
                  "--natnet-server: missing markers in the labeled list (4.1): flagged (default), "
                  "left-out or none");
  sub->add_flag("--no-precision-timestamp", options->no_precision_timestamp,
                "--natnet-server --bitstream 4.0: leave the precision timestamp out of the frames, "
                "as the NatNet SDK's PacketClient.cpp reads 4.0 (default: in, as its "
                "NatNetClient.py reads 4.0; docs/natnet.md)");
  sub->add_flag("--no-wait", options->no_wait,
                "--natnet-server: play at once, without waiting for a client");
  add_take_read_flags(*sub, options->reading);
  return Command{sub, [options] { return run(*options); }};
});

}  // namespace
}  // namespace romface::cli
