// `romface stream TAKE --to HOST:PORT`: replays a take (TRC, C3D or .take) over UDP as a live capture system would
// (docs/stream.md): NAMES first and once a second, FRAME packets paced by the steady clock.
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
#include "stream_packet.h"
#include "stream_receiver.h"
#include "take_flags.h"

namespace romface::cli {
namespace {

namespace stream = romface::tools::stream;
using Clock = std::chrono::steady_clock;

volatile std::sig_atomic_t g_interrupted = 0;
void on_interrupt(int) { g_interrupted = 1; }

struct Options {
  std::string take_path;
  std::string to;
  double rate_hz = 0.0;  // 0: the take's DataRate
  bool loop = false;
  long long frames = -1;  // -1: to the end (forever with --loop)
  long long start = 0;
  double names_interval = 1.0;
  bool cleaned = false;
  TakeReadFlags reading;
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

int run(const Options& o) {
  tools::StreamAddress to;
  std::string error;
  if (!tools::parse_stream_address(o.to, false, to, error)) throw UsageError{"--to: " + error};
  if (o.rate_hz != 0.0 && !(o.rate_hz > 0.0 && o.rate_hz <= 100000.0))
    throw UsageError{"--rate: " + std::to_string(o.rate_hz) + " is not a rate in (0, 100000] Hz"};
  if (!(o.names_interval > 0.0 && o.names_interval <= 3600.0))
    throw UsageError{"--names-every: must be in (0, 3600] seconds"};
  if (o.start < 0) throw UsageError{"--start: must be >= 0"};
  if (o.frames == 0 || o.frames < -1) throw UsageError{"--frames: must be >= 1"};

  const tools::Take take = read_take(o.take_path, o.reading);
  if (take.marker_count() == 0) throw DataError{o.take_path + ": the take has no markers"};
  if (take.marker_count() > stream::kMaxMarkers)
    throw DataError{o.take_path + ": " + std::to_string(take.marker_count()) +
                    " markers; a stream carries at most " + std::to_string(stream::kMaxMarkers)};
  if (std::size_t(o.start) >= take.frame_count())
    throw UsageError{"--start: " + std::to_string(o.start) + " is past the take's last frame (" +
                     std::to_string(take.frame_count() - 1) + ")"};
  const double rate = o.rate_hz > 0.0 ? o.rate_hz : take.data_rate_hz;
  if (!(rate > 0.0 && std::isfinite(rate)))
    throw DataError{o.take_path + ": the take has no DataRate; give --rate"};

  const uint32_t session = random_session();
  std::vector<uint8_t> names_packet;
  if (!stream::encode_names(session, take.marker_names, rate,
                            tools::unit_name(take.units), names_packet, &error))
    throw DataError{o.take_path + ": " + error};

  const std::size_t markers = take.marker_count();
  const std::size_t first = std::size_t(o.start);
  const std::size_t span = take.frame_count() - first;
  const bool forever = o.loop && o.frames < 0;
  const uint64_t total = o.frames < 0 ? uint64_t(span)
                                      : (o.loop ? uint64_t(o.frames) : std::min<uint64_t>(uint64_t(o.frames), span));
  const std::size_t frame_size = stream::frame_packet_size(markers);

  tools::StreamSender sender;
  if (!sender.open(to, error)) throw DataError{error};

  std::printf("romface stream: %s: %zu markers, %zu frames at %g Hz (%s)\n", o.take_path.c_str(),
              markers, take.frame_count(), take.data_rate_hz, tools::unit_name(take.units));
  if (forever)
    std::printf("sending frames from %zu in a loop to %s at %g Hz (Ctrl-C stops)", first,
                to.to_string().c_str(), rate);
  else
    std::printf("sending %llu frames from %zu%s to %s at %g Hz", static_cast<unsigned long long>(total),
                first, o.loop ? " in a loop" : "", to.to_string().c_str(), rate);
  std::printf(", session 0x%08x, %zu-byte FRAME and %zu-byte NAMES packets, NAMES every %g s\n",
              session, frame_size, names_packet.size(), o.names_interval);
  if (frame_size > stream::kMtuPacketSize && (to.ipv4 >> 24) != 127)
    std::fprintf(stderr, "romface stream: warning: %zu-byte frames exceed %zu bytes and will be "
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
      while (next_names <= now) next_names = next_names + std::chrono::duration_cast<Clock::duration>(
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
  std::printf("sent %llu NAMES + %llu FRAME packets (%llu bytes) in %.3f s%s; worst send %.2f ms "
              "behind schedule\n",
              static_cast<unsigned long long>(names_sent), static_cast<unsigned long long>(frames_sent),
              static_cast<unsigned long long>(bytes_sent), elapsed, g_interrupted ? " (interrupted)" : "",
              worst_late * 1e3);
  return kExitOk;
}

const Registration registration(80, [](CLI::App& app) {
  auto options = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand(
      "stream", "Replay a take over UDP as a live capture system would (packet format: docs/stream.md)");
  sub->add_option("take", options->take_path, "Take to send (TRC, C3D or .take)")->required();
  sub->add_option("--to", options->to, "Receiver address HOST:PORT (IPv4, e.g. 127.0.0.1:9763)")
      ->required();
  sub->add_option("--rate", options->rate_hz, "Frames per second (default: the take's DataRate)");
  sub->add_flag("--loop", options->loop, "Start again after the last frame (forever without --frames)");
  sub->add_option("--frames", options->frames, "Number of frames to send (with --loop: in total)");
  sub->add_option("--start", options->start, "First frame to send (0-based row of the take)");
  sub->add_option("--names-every", options->names_interval,
                  "Seconds between NAMES packets, so late listeners can start (default 1)");
  sub->add_flag("--cleaned", options->cleaned,
                "Flag frames as already cleaned (ROMFACE_FRAME_CLEANED): for takes written by "
                "`romface clean`");
  add_take_read_flags(*sub, options->reading);
  return Command{sub, [options] { return run(*options); }};
});

}  // namespace
}  // namespace romface::cli
