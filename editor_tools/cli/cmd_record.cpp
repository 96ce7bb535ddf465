// `romface record --listen HOST:PORT (--frames N | --seconds S) -o OUT.trc|.c3d|.take`: records a
// live marker stream to a take (tools::LiveRecorder fed by a LiveInput, live_input.h).
//
// - The recording starts at the first frame after a NAMES packet binds the session, and holds
//   that session's markers in its order and units (--units rescales).
// - --frames N counts frames *received*: frames lost in transit are inserted as all-missing
//   frames (the take stays evenly sampled) and do not count, so the take may have more than N
//   rows. --seconds S records the frames captured in the first S seconds by the stream's own
//   timestamps (at 60 Hz, --seconds 1 gives 60 frames: times 0 .. 59/60).
// - A new binding (another session, or other names) before anything was recorded simply
//   replaces the first; after, it stops with an error: one take holds one marker set.
// - --timeout S (default 5): no frame within S seconds of starting, or none for S seconds once
//   recording, is an error and nothing is written (a partial take is not what was asked for).
//   To keep what was recorded during a stall, press Ctrl-C before the timeout.
// - Ctrl-C stops early and writes what was recorded (the summary says "interrupted"), frames
//   the OS had already queued included. A second Ctrl-C kills the recorder at once without
//   writing (an output being written is left as it was; its temporary file may remain).
// - Progress: one line on stderr, updated in place on a terminal, else one line per second.
//   The summary (counters, output) goes to stdout.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <unistd.h>

#include "command.h"
#include "live_input.h"
#include "live_recorder.h"
#include "number_flags.h"
#include "take_output.h"

namespace romface::cli {
namespace {

using Clock = std::chrono::steady_clock;

volatile std::sig_atomic_t g_interrupts = 0;
void on_interrupt(int) {
  if (g_interrupts > 0) {  // the second: die as the signal would have
    std::signal(SIGINT, SIG_DFL);
    std::raise(SIGINT);
    return;
  }
  g_interrupts = 1;
}

struct Options {
  std::string listen;
  std::string natnet;
  std::string local;
  std::string multicast;
  int data_port = 0;
  std::string marker_set;
  long long frames = 0;
  double seconds = 0.0;
  std::string out_path;
  std::string units;  // empty: the stream's
  double timeout = 5.0;
  CLI::Option* frames_option = nullptr;
  CLI::Option* seconds_option = nullptr;
  CLI::Option* local_option = nullptr;
  CLI::Option* multicast_option = nullptr;
  CLI::Option* data_port_option = nullptr;
  CLI::Option* marker_set_option = nullptr;
};

double seconds_between(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

std::string number(uint64_t v) { return std::to_string(static_cast<unsigned long long>(v)); }

// Checks every flag and opens nothing: a usage error never waits for a stream.
std::unique_ptr<LiveInput> make_input(const Options& o) {
  if (o.listen.empty() && o.natnet.empty())
    throw UsageError{"give the source: --listen HOST:PORT (romface's UDP stream) or --natnet HOST"};
  if (!o.listen.empty() && !o.natnet.empty())
    throw UsageError{"--listen and --natnet: give one source"};
  if (!o.natnet.empty()) {
    tools::NatNetClientOptions options =
        tools::natnet_client_options(o.natnet, o.local, o.marker_set, o.multicast);
    if (o.data_port_option->count() > 0) {
      if (o.multicast.empty())
        throw UsageError{
            "--data-port is for --multicast (unicast frames come to the command socket)"};
      options.data_port = uint16_t(o.data_port);
    }
    return make_natnet_input(options);
  }
  for (const CLI::Option* natnet_only :
       {o.local_option, o.multicast_option, o.data_port_option, o.marker_set_option})
    if (natnet_only && natnet_only->count() > 0)
      throw UsageError{natnet_only->get_name() +
                       " is for --natnet; a --listen stream carries one "
                       "marker set and needs no more"};
  tools::StreamAddress address;
  std::string error;
  if (!tools::parse_stream_address(o.listen, true, address, error))
    throw UsageError{"--listen: " + error};
  return make_udp_input(address);
}

// The amount: --frames or --seconds (before anything is opened; each value's own range is
// checked while parsing: number_flags.h).
void check_record_flags(const Options& o) {
  const bool by_frames = o.frames_option->count() > 0;
  const bool by_seconds = o.seconds_option->count() > 0;
  if (by_frames && by_seconds) throw UsageError{"--frames and --seconds: give one"};
  if (!by_frames && !by_seconds)
    throw UsageError{"give how much to record: --frames N or --seconds S"};
}

// One recording: the input's events fed to the recorder until the amount is recorded, Ctrl-C,
// or an error (thrown as DataError; nothing is written then).
class Recording {
 public:
  Recording(const Options& o, LiveInput& input)
      : o_(o),
        input_(input),
        source_(input.name()),
        by_frames_(o.frames_option->count() > 0),
        by_seconds_(o.seconds_option->count() > 0),
        terminal_(isatty(STDERR_FILENO) == 1),
        start_(Clock::now()),
        last_frame_at_(start_),
        next_progress_(start_ + std::chrono::seconds(1)) {}

  // Runs the event loop; true when the amount was recorded, false when Ctrl-C stopped it.
  bool record() {
    // After Ctrl-C, what the OS has already queued is still recorded (for at most 0.1 s).
    std::optional<Clock::time_point> drain_until;
    while (!done_) {
      if (g_interrupts && !drain_until) drain_until = Clock::now() + std::chrono::milliseconds(100);
      const LiveInput::Event event = input_.next();
      const Clock::time_point now = Clock::now();
      if (drain_until && (event == LiveInput::Event::none || now >= *drain_until)) break;
      if (event == LiveInput::Event::none) {
        on_idle(now);
        continue;
      }
      if (event == LiveInput::Event::marker_set) {
        if (drain_until) break;  // interrupted: the new session is not this recording's
        on_marker_set(input_.marker_set());
        continue;
      }
      if (!on_frame(input_.frame(), now)) break;
    }
    return done_;
  }

  void progress(Clock::time_point now, bool last) {
    if (!terminal_ && !last && now < next_progress_) return;
    if (terminal_ && !last && now < next_progress_ - std::chrono::milliseconds(900)) return;
    next_progress_ = now + std::chrono::seconds(1);
    if (recorder_.counters().recorded == 0 && !last) {
      if (terminal_) {
        std::fprintf(stderr, "\rwaiting for frames on %s (%.0f s)\x1b[K", source_.c_str(),
                     seconds_between(start_, now));
        progress_shown_ = true;
      }
      return;
    }
    const tools::LiveRecorderCounters& c = recorder_.counters();
    std::string target = by_frames_ ? "/" + number(uint64_t(o_.frames)) : std::string();
    std::fprintf(stderr, "%srecording: %s%s frames, %.2f s, %s lost, %s occluded%s",
                 terminal_ ? "\r" : "", number(c.recorded).c_str(), target.c_str(),
                 recorder_.seconds(), number(c.gaps).c_str(), number(c.occluded).c_str(),
                 terminal_ ? (last ? "\x1b[K\n" : "\x1b[K") : "\n");
    progress_shown_ = !last && terminal_;
  }
  void clear_progress() {
    if (progress_shown_) std::fprintf(stderr, "\r\x1b[K");
    progress_shown_ = false;
  }

  const std::string& source() const { return source_; }
  tools::LiveRecorder& recorder() { return recorder_; }
  const LiveInput::MarkerSet& bound() const { return bound_; }
  bool all_cleaned() const { return all_cleaned_; }
  Clock::time_point start() const { return start_; }

 private:
  // No event: a timeout is an error; else progress, and a short wait.
  void on_idle(Clock::time_point now) {
    if (seconds_between(last_frame_at_, now) >= o_.timeout) {
      clear_progress();
      char within[64];
      std::snprintf(within, sizeof within, "%g s", o_.timeout);
      if (recorder_.counters().recorded == 0)
        throw DataError{
            "no frames on " + source_ + " within " + within + ": is " + input_.sender_hint() +
            " running?" +
            (input_.received_anything() ? " (" + input_.counters_line() + ")" : std::string())};
      throw DataError{source_ + ": the stream stalled: no frame for " + within + " after " +
                      number(recorder_.counters().recorded) +
                      " frames; nothing written (Ctrl-C during a "
                      "stall writes what was recorded)"};
    }
    progress(now, false);
    input_.wait(std::chrono::milliseconds(1));
  }

  // A binding: the recording's markers (replaced while nothing is recorded, an error after).
  void on_marker_set(const LiveInput::MarkerSet& set) {
    if (recorder_.counters().recorded > 0) {
      clear_progress();
      throw DataError{source_ + ": the stream changed from " + bound_.session + " (" +
                      std::to_string(bound_.names.size()) + " markers) to " + set.session + " (" +
                      std::to_string(set.names.size()) + " markers" +
                      (set.names == bound_.names ? ", the same names" : ", other names") +
                      ") after " + number(recorder_.counters().recorded) +
                      " frames; nothing written (a take holds "
                      "one marker set: record each session on its own)"};
    }
    std::string units = set.units;
    if (units.empty()) {
      clear_progress();
      std::fprintf(stderr, "warning: %s: %s gives no units; taking mm\n", source_.c_str(),
                   set.session.c_str());
      units = "mm";
    }
    std::string error;
    if (!recorder_.begin(set.names, units, set.rate_hz, error))
      throw DataError{source_ + ": " + set.session + ": " + error};
    // Room for what was asked (plus a few lost frames), up to 256 MB of positions: past that
    // the take grows as it goes.
    const double expected =
        by_frames_ ? double(o_.frames) : o_.seconds * (set.rate_hz > 0.0 ? set.rate_hz : 120.0);
    const double most = double(std::size_t(256) << 20) / (24.0 * double(set.names.size()));
    recorder_.reserve(std::size_t(std::min(expected * 1.01 + 16.0, most)));
    bound_ = set;
    has_set_ = true;
  }

  // A frame: recorded (after a binding); false for the first frame past --seconds (not recorded).
  bool on_frame(const LiveInput::Frame& frame, Clock::time_point now) {
    if (!has_set_) return true;
    const double period = bound_.rate_hz > 0.0 ? 1.0 / bound_.rate_hz : 0.0;
    const bool first = recorder_.counters().recorded == 0;
    if (by_seconds_ && !first && frame.timestamp - first_timestamp_ >= o_.seconds - 0.5 * period) {
      done_ = true;  // the first frame past the span: not recorded
      return false;
    }
    const tools::LiveRecorder::AddResult added =
        recorder_.add(frame.frame_number, frame.timestamp, frame.xyz);
    if (added == tools::LiveRecorder::kGapTooLong) {
      clear_progress();
      throw DataError{source_ + ": frame " + number(frame.frame_number) + " came after frame " +
                      number(recorder_.last_frame_number()) + ": more than " +
                      number(recorder_.max_gap_frames()) +
                      " frames missing (did the capture restart?); "
                      "nothing written"};
    }
    if (added != tools::LiveRecorder::kRecorded) return true;
    if (first) first_timestamp_ = frame.timestamp;
    last_frame_at_ = now;
    all_cleaned_ = all_cleaned_ && (frame.flags & tools::stream::kFrameCleaned) != 0;
    if (by_frames_ && recorder_.counters().recorded >= uint64_t(o_.frames)) done_ = true;
    if (by_seconds_ && frame.timestamp - first_timestamp_ + period >= o_.seconds - 0.5 * period)
      done_ = true;
    progress(now, false);
    return true;
  }

  const Options& o_;
  LiveInput& input_;
  const std::string source_;
  const bool by_frames_, by_seconds_, terminal_;
  tools::LiveRecorder recorder_;
  LiveInput::MarkerSet bound_;
  bool has_set_ = false;
  bool all_cleaned_ = true;
  double first_timestamp_ = 0.0;
  bool done_ = false;
  const Clock::time_point start_;
  Clock::time_point last_frame_at_;
  Clock::time_point next_progress_;
  bool progress_shown_ = false;
};

// The summary on stdout.
void print_record_summary(const Options& o, const Recording& recording, LiveInput& input,
                          const tools::LiveRecorderCounters& counters, bool interrupted,
                          double elapsed, const tools::Take& take, tools::TakeFormat format,
                          const std::optional<tools::LengthUnit>& out_units) {
  const LiveInput::MarkerSet& bound = recording.bound();
  std::printf("recorded %s frames%s from %s, %s: %zu markers, %g Hz, %s%s\n",
              number(counters.recorded).c_str(), interrupted ? " (interrupted by Ctrl-C)" : "",
              recording.source().c_str(), bound.session.c_str(), take.marker_count(),
              take.data_rate_hz, bound.units.empty() ? "mm" : bound.units.c_str(),
              out_units && tools::unit_name(*out_units) != bound.units
                  ? (std::string(" written as ") + tools::unit_name(*out_units)).c_str()
                  : "");
  std::printf(
      "gaps: %s frames lost in transit, in %s holes (written as missing frames); occluded: %s "
      "marker samples\n",
      number(counters.gaps).c_str(), number(counters.gap_events).c_str(),
      number(counters.occluded).c_str());
  std::printf("%s\n", input.counters_line().c_str());
  std::printf("duration: %.3f s of capture (%zu frames), %.3f s listening\n",
              take.frame_count() > 0 ? take.times.back() + 1.0 / take.data_rate_hz : 0.0,
              take.frame_count(), elapsed);
  std::printf("wrote %s: %s, %zu frames, %zu markers, %g Hz, %s\n", o.out_path.c_str(),
              tools::format_name(format), take.frame_count(), take.marker_count(),
              take.data_rate_hz, tools::unit_name(take.units));
}

int run(const Options& o) {
  check_record_flags(o);
  const tools::TakeFormat format = output_take_format(o.out_path, "-o");
  OutputSet outputs;  // checked before listening
  outputs.add(o.out_path);
  std::optional<tools::LengthUnit> out_units;
  if (!o.units.empty()) out_units = tools::parse_unit(o.units);
  std::unique_ptr<LiveInput> input = make_input(o);

  std::string error;
  if (!input->open(error)) throw DataError{error};
  char amount[64];
  if (o.frames_option->count() > 0) std::snprintf(amount, sizeof amount, "%lld frames", o.frames);
  else std::snprintf(amount, sizeof amount, "%g s", o.seconds);
  std::printf(
      "romface record: listening on %s; recording %s to %s (Ctrl-C stops early and writes "
      "what was recorded)\n",
      input->name().c_str(), amount, o.out_path.c_str());
  std::fflush(stdout);

  Recording recording(o, *input);
  g_interrupts = 0;
  void (*previous)(int) = std::signal(SIGINT, on_interrupt);
  bool done = false;
  try {
    done = recording.record();
  } catch (...) {
    std::signal(SIGINT, previous);
    throw;
  }
  const bool interrupted = !done;
  const double elapsed = seconds_between(recording.start(), Clock::now());
  tools::LiveRecorder& recorder = recording.recorder();
  const tools::LiveRecorderCounters counters = recorder.counters();
  const double measured_rate = recorder.estimated_rate_hz();
  recording.clear_progress();
  if (counters.recorded > 0) recording.progress(Clock::now(), true);

  tools::Take take;
  if (!recorder.finish(take, error)) {
    std::signal(SIGINT, previous);
    throw DataError{
        recording.source() + ": " + error +
        (interrupted ? " (interrupted by Ctrl-C); nothing written" : "; nothing written")};
  }
  const double stream_rate = recording.bound().rate_hz;
  if (stream_rate > 0.0 && measured_rate > 0.0 &&
      std::fabs(measured_rate / stream_rate - 1.0) > 0.02)
    std::fprintf(stderr,
                 "warning: %s: the stream says %g Hz but its timestamps run at %.3g Hz; the take "
                 "says %g Hz\n",
                 recording.source().c_str(), stream_rate, measured_rate, stream_rate);
  if (out_units) tools::convert_units(take, *out_units);
  write_take_output(outputs, o.out_path, take, format, 6, recording.all_cleaned());
  outputs.commit();
  std::signal(SIGINT, previous);
  print_record_summary(o, recording, *input, counters, interrupted, elapsed, take, format,
                       out_units);
  return kExitOk;
}

const Registration registration(85, "record", [](CLI::App& app) {
  auto o = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand(
      "record",
      "Record a live marker stream to a take (TRC, C3D or .take): romface's UDP stream "
      "(docs/stream.md)");
  sub->footer(
      "Examples:\n"
      "  romface record --listen 127.0.0.1:9763 --seconds 30 -o session.trc\n"
      "  romface record --listen 0.0.0.0:9763 --frames 3600 -o take.c3d --units m\n"
      "--frames counts frames received (lost ones are written as missing frames and do not "
      "count). Ctrl-C stops early and writes what was recorded; twice aborts without writing.");
  sub->add_option(
      "--listen", o->listen,
      "Receive romface's UDP stream on HOST:PORT (IPv4, e.g. 127.0.0.1:9763; port 0: any "
      "free port, printed)");
  sub->add_option(
      "--natnet", o->natnet,
      "Record from an OptiTrack NatNet server HOST[:PORT] (Motive; command port 1510 by default)");
  o->local_option =
      sub->add_option("--local", o->local, "NatNet: the local interface's IPv4 address");
  o->multicast_option = sub->add_option(
      "--multicast", o->multicast,
      "NatNet: receive multicast frames from this group (Motive's default 239.255.42.99)");
  o->data_port_option =
      port_number(sub->add_option("--data-port", o->data_port,
                                  "NatNet multicast: the data port (default 1511)"),
                  false);
  o->marker_set_option =
      sub->add_option("--marker-set", o->marker_set,
                      "NatNet: the marker set to record (default: the only one besides all)");
  o->frames_option = whole_number(
      sub->add_option("--frames", o->frames, "Stop after N frames received"), 1, kMaxFrameCount);
  o->seconds_option =
      real_number(sub->add_option("--seconds", o->seconds,
                                  "Stop after S seconds of capture (by its timestamps)"),
                  0.0, kMaxSeconds, true);
  sub->add_option("-o,--output", o->out_path, "The take to write: OUT.trc, OUT.c3d or OUT.take")
      ->required()
      ->type_name("OUT");
  sub->add_option("--units", o->units,
                  "Write positions in mm, cm or m (default: the stream's units)")
      ->check(CLI::IsMember({"mm", "cm", "m"}));
  real_number(
      sub->add_option(
          "--timeout", o->timeout,
          "Seconds to wait for the first frame, or for the next once recording (default 5)"),
      0.0, kMaxSeconds, true);
  return Command{sub, [o] { return run(*o); }};
});

}  // namespace
}  // namespace romface::cli
