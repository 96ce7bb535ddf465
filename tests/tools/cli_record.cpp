// `romface record`: the real executable records what the real `romface stream` sends, on
// loopback (127.0.0.1 only), on a port the recorder picks itself (--listen 127.0.0.1:0).
#include <catch2/catch.hpp>

#include <signal.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "no_temp_files.h"
#include "run_process.h"
#include "sample_data.h"
#include "take_io.h"
#include "temp_dir.h"

using romface::tools::Take;
using romface::tools::TakeError;
using romface_test::BackgroundProcess;
using romface_test::ProcessResult;
using romface_test::run_process;
using romface_test::kSampleJawTrc;

namespace {

const std::string kCli = romface_test::cli_command();
const std::string kListening = "romface record: listening on udp 127.0.0.1:";

Take load(const std::string& path) {
  Take take;
  TakeError error;
  const bool loaded = romface::tools::load_take(path, take, error);
  INFO(error.to_string());
  REQUIRE(loaded);
  return take;
}

// A recorder started with `args`, once it listens: its port.
struct Recorder {
  explicit Recorder(const std::string& args)
      : process(kCli + " record --listen 127.0.0.1:0 " + args) {
    REQUIRE(process.started());
    const bool listening = process.wait_for_output(kListening, 10.0);
    INFO(process.out() << process.err());
    REQUIRE(listening);
    const std::string out = process.out();
    port = std::stoi(out.substr(out.find(kListening) + kListening.size()));
    REQUIRE(port > 0);
  }
  std::string to() const { return "127.0.0.1:" + std::to_string(port); }
  // Runs `romface stream` to this recorder (blocking).
  ProcessResult stream(const std::string& args) const {
    return run_process(kCli + " stream '" + kSampleJawTrc + "' --to " + to() + " " + args);
  }
  BackgroundProcess process;
  int port = 0;
};

void check_recording(const std::string& path, std::size_t frames) {
  const Take want = load(kSampleJawTrc);
  const Take got = load(path);
  CHECK(got.marker_names == want.marker_names);
  CHECK(got.data_rate_hz == 60.0);
  CHECK(got.units_text == "mm");
  REQUIRE(got.frame_count() == frames);
  double worst = 0.0;
  for (std::size_t f = 0; f < frames; ++f) {
    CHECK(got.frame_numbers[f] == long(f + 1));
    CHECK(got.times[f] == Approx(double(f) / 60.0).margin(1e-6));
    for (std::size_t m = 0; m < want.marker_count(); ++m) {
      INFO("frame " << f << " marker " << want.marker_names[m]);
      REQUIRE(got.present(f, m) == want.present(f, m));
      if (!want.present(f, m)) continue;
      for (std::size_t c = 0; c < 3; ++c)
        worst = std::max(worst, std::fabs(got.position(f, m)[c] - want.position(f, m)[c]));
    }
  }
  CHECK(worst < 1e-3);  // mm: the stream sends float32
  CHECK(romface_test::no_temp_files_of(path));
}

void record_100_of_120(const std::string& extension) {
  romface_test::TempDir dir("cli_record");
  const std::string out = dir.file("jaw" + extension);
  Recorder recorder("--frames 100 --timeout 10 -o '" + out + "'");
  const ProcessResult sent = recorder.stream("--frames 120");
  INFO(sent.out << sent.err);
  REQUIRE(sent.exit_code == 0);
  const ProcessResult r = recorder.process.wait(10.0);
  INFO(r.out << r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(r.out.find("recorded 100 frames from udp " + recorder.to() + ", session 0x") != std::string::npos);
  CHECK(r.out.find(": 41 markers, 60 Hz, mm\n") != std::string::npos);
  CHECK(r.out.find("gaps: 0 frames lost in transit, in 0 holes (written as missing frames); occluded: 0 "
                   "marker samples\n") != std::string::npos);
  CHECK(r.out.find(" 0 duplicates, 0 reordered, 0 malformed, 0 truncated, 0 bad CRC, ") != std::string::npos);
  CHECK(r.out.find("duration: 1.667 s of capture (100 frames)") != std::string::npos);
  CHECK(r.out.find("wrote " + out + ": ") != std::string::npos);
  check_recording(out, 100);
}

}  // namespace

TEST_CASE("romface record --frames 100 of a 120-frame stream writes the take's first 100 frames: TRC") {
  record_100_of_120(".trc");
}

TEST_CASE("romface record --frames 100 of a 120-frame stream writes the take's first 100 frames: C3D") {
  record_100_of_120(".c3d");
}

TEST_CASE("romface record --frames 100 of a 120-frame stream writes the take's first 100 frames: .take") {
  record_100_of_120(".take");
}

TEST_CASE("romface record --seconds 0.5 at 60 Hz records 30 frames, --units m rescales") {
  romface_test::TempDir dir("cli_record");
  const std::string out = dir.file("half.trc");
  Recorder recorder("--seconds 0.5 --units m --timeout 10 -o '" + out + "'");
  const ProcessResult sent = recorder.stream("--frames 45");
  REQUIRE(sent.exit_code == 0);
  const ProcessResult r = recorder.process.wait(10.0);
  INFO(r.out << r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(r.out.find("recording 0.5 s to") != std::string::npos);
  CHECK(r.out.find(": 41 markers, 60 Hz, mm written as m\n") != std::string::npos);
  const Take got = load(out);
  const Take want = load(kSampleJawTrc);
  REQUIRE(got.frame_count() == 30);
  CHECK(got.units_text == "m");
  CHECK(got.position(29, 3)[1] == Approx(want.position(29, 3)[1] / 1000.0).margin(1e-6));
}

TEST_CASE("romface record: nobody streaming is an error after --timeout, naming the address") {
  romface_test::TempDir dir("cli_record");
  const std::string out = dir.file("nothing.trc");
  Recorder recorder("--frames 10 --timeout 0.3 -o '" + out + "'");
  const ProcessResult r = recorder.process.wait(10.0);
  CHECK(r.exit_code == 1);
  CHECK(r.err == "romface record: no frames on udp " + recorder.to() + " within 0.3 s: is `romface stream "
                 "TAKE --to " + recorder.to() + "` (or the capture system) running?\n");
  CHECK_FALSE(std::filesystem::exists(out));
  CHECK(romface_test::no_temp_files_of(out));
}

TEST_CASE("romface record: a stream that stalls before --frames is an error, nothing is written") {
  romface_test::TempDir dir("cli_record");
  const std::string out = dir.file("stalled.trc");
  Recorder recorder("--frames 1000 --timeout 0.5 -o '" + out + "'");
  REQUIRE(recorder.stream("--frames 10 --rate 200").exit_code == 0);
  const ProcessResult r = recorder.process.wait(10.0);
  CHECK(r.exit_code == 1);
  CHECK(r.err.find("romface record: udp " + recorder.to() + ": the stream stalled: no frame for 0.5 s after "
                   "10 frames; nothing written (Ctrl-C during a stall writes what was recorded)\n") !=
        std::string::npos);
  CHECK_FALSE(std::filesystem::exists(out));
}

TEST_CASE("romface record: Ctrl-C writes what was recorded and says so") {
  romface_test::TempDir dir("cli_record");
  const std::string out = dir.file("interrupted.c3d");
  Recorder recorder("--frames 100000 --timeout 10 -o '" + out + "'");
  REQUIRE(recorder.stream("--frames 20 --rate 200").exit_code == 0);
  recorder.process.send_signal(SIGINT);
  const ProcessResult r = recorder.process.wait(10.0);
  INFO(r.out << r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(r.out.find("recorded 20 frames (interrupted by Ctrl-C) from udp ") != std::string::npos);
  CHECK(load(out).frame_count() == 20);
  CHECK(romface_test::no_temp_files_of(out));
}

TEST_CASE("romface record: a new session mid-recording stops with an error, nothing is written") {
  romface_test::TempDir dir("cli_record");
  const std::string out = dir.file("two_sessions.trc");
  Recorder recorder("--frames 100000 --timeout 10 -o '" + out + "'");
  REQUIRE(recorder.stream("--frames 5 --rate 200").exit_code == 0);
  REQUIRE(recorder.stream("--frames 5 --rate 200").exit_code == 0);  // another session id
  const ProcessResult r = recorder.process.wait(10.0);
  CHECK(r.exit_code == 1);
  INFO(r.err);
  CHECK(r.err.find("romface record: udp " + recorder.to() + ": the stream changed from session 0x") !=
        std::string::npos);
  CHECK(r.err.find(" (41 markers, the same names) after 5 frames; nothing written (a take holds one marker "
                   "set: record each session on its own)\n") != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(out));
}

TEST_CASE("romface record: usage errors (exit 2) come before listening") {
  const std::string out = std::string(ROMFACE_TEST_TMP_DIR) + "/never.trc";
  const std::string listen = " --listen 127.0.0.1:0 ";
  struct Case {
    std::string args;
    std::string message;
  };
  for (const Case& c : {
           Case{listen + "--frames 10 -o " + std::string(ROMFACE_TEST_TMP_DIR) + "/x.txt",
                "-o " + std::string(ROMFACE_TEST_TMP_DIR) +
                    "/x.txt: unknown take format: the name must end in .trc, .c3d or .take"},
           Case{listen + "--frames 10 --seconds 2 -o " + out, "--frames and --seconds: give one"},
           Case{listen + "-o " + out, "give how much to record: --frames N or --seconds S"},
           Case{listen + "--frames 0 -o " + out, "--frames: 0 is out of range: expected a whole number from 1 to 2147483647 (see romface "
                "record --help)"},
           Case{listen + "--seconds -1 -o " + out, "--seconds: -1 is out of range: expected a number above 0 and at most 86400 (see romface "
                "record --help)"},
           Case{listen + "--frames 5 --timeout 0 -o " + out, "--timeout: 0 is out of range: expected a number above 0 and at most 86400 (see "
                "romface record --help)"},
           Case{" --frames 5 -o " + out,
                "give the source: --listen HOST:PORT (romface's UDP stream) or --natnet HOST"},
           Case{listen + "--natnet 127.0.0.1 --frames 5 -o " + out, "--listen and --natnet: give one source"},
           Case{" --natnet 127.0.0.1 --data-port 1600 --frames 5 -o " + out,
                "--data-port is for --multicast (unicast frames come to the command socket)"},
           Case{" --natnet 127.0.0.1 --multicast 239.255.42.99 --data-port 0 --frames 5 -o " + out,
                "--data-port: 0 is out of range: expected a whole number from 1 to 65535 (see romface "
                "record --help)"},
           Case{listen + "--marker-set Face --frames 5 -o " + out,
                "--marker-set is for --natnet; a --listen stream carries one marker set and needs no more"},
           Case{" --listen 127.0.0.1 --frames 5 -o " + out,
                "--listen: \"127.0.0.1\" is not HOST:PORT (e.g. 127.0.0.1:9763)"},
       }) {
    const ProcessResult r = run_process(kCli + " record" + c.args);
    INFO(c.args);
    CHECK(r.exit_code == 2);
    CHECK(r.err == "romface record: " + c.message + "\n");
    CHECK(r.out.empty());  // never listened
  }
  const ProcessResult units = run_process(kCli + " record" + listen + "--frames 5 --units in -o " + out);
  CHECK(units.exit_code == 2);
  CHECK(units.err.find("--units") != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(out));
}
