// `romface record --natnet` against `romface stream --natnet-server`: the real executables on
// loopback (127.0.0.1 only), the server on a port it picks itself (--command-port 0), in every
// NatNet bitstream version.
#include <catch2/catch.hpp>

#include <signal.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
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
const std::string kPortLine = "command port ";

Take load(const std::string& path) {
  Take take;
  TakeError error;
  const bool loaded = romface::tools::load_take(path, take, error);
  INFO(error.to_string());
  REQUIRE(loaded);
  return take;
}

// A NatNet replay server of `take` started with `args`, once it serves: its command port.
struct Server {
  Server(const std::string& take, const std::string& args)
      : process(kCli + " stream '" + take + "' --natnet-server --command-port 0 --data-port 0 " + args) {
    REQUIRE(process.started());
    const bool serving = process.wait_for_output("waiting for a NatNet client", 10.0);
    INFO(process.out() << process.err());
    REQUIRE(serving);
    const std::string out = process.out();
    port = std::stoi(out.substr(out.find(kPortLine) + kPortLine.size()));
    REQUIRE(port > 0);
  }
  ~Server() { process.send_signal(SIGINT); }
  std::string address() const { return "127.0.0.1:" + std::to_string(port); }
  BackgroundProcess process;
  int port = 0;
};

// `recorded` holds `frames` frames equal to `want`'s first ones: names, rate, presence, values
// within float32 rounding of metres.
void check_recording(const Take& want, const Take& got, std::size_t frames) {
  CHECK(got.marker_names == want.marker_names);
  CHECK(got.data_rate_hz == 60.0);
  CHECK(got.units_text == "mm");
  REQUIRE(got.frame_count() == frames);
  double worst = 0.0;
  for (std::size_t f = 0; f < frames; ++f) {
    CHECK(got.frame_numbers[f] == long(f + 1));
    CHECK(got.times[f] == Approx(double(f) / 60.0).margin(1e-9));  // the server sends k / rate
    for (std::size_t m = 0; m < want.marker_count(); ++m) {
      INFO("frame " << f << " marker " << want.marker_names[m]);
      REQUIRE(got.present(f, m) == want.present(f, m));
      if (!want.present(f, m)) continue;
      for (std::size_t c = 0; c < 3; ++c) {
        const double truth = want.position(f, m)[c];
        const double error = std::fabs(got.position(f, m)[c] - truth);
        worst = std::max(worst, error);
        // float32 metres, back to millimetres: within 2 ulp of the value.
        CHECK(error <= 2.0 * 1.2e-7 * std::fabs(truth) + 1e-9);
      }
    }
  }
  INFO("worst difference " << worst << " mm");
  CHECK(worst < 2e-4);
}

}  // namespace

TEST_CASE("romface record --natnet writes the jaw take back in every NatNet version, TRC C3D and .take") {
  const Take want = load(kSampleJawTrc);
  struct Case {
    const char* version;
    const char* server_flags;
    const char* extension;
    bool precision;  // the frames carry the precision timestamp
  };
  // 4.0 both ways: with the precision timestamp (NatNetClient.py's 4.0) and without
  // (PacketClient.cpp's 4.0).
  const Case cases[] = {{"3.0", "", ".trc", false},
                        {"3.1", "", ".c3d", false},
                        {"4.0", "", ".take", true},
                        {"4.0", " --no-precision-timestamp", ".c3d", false},
                        {"4.1", "", ".trc", true}};
  for (const Case& c : cases) {
    INFO("NatNet " << c.version << c.server_flags << " to " << c.extension);
    romface_test::TempDir dir("cli_record_natnet");
    const std::string out = dir.file(std::string("jaw") + c.extension);
    Server server(kSampleJawTrc, std::string("--bitstream ") + c.version + c.server_flags + " --frames 150");
    const ProcessResult r = run_process(kCli + " record --natnet " + server.address() +
                                        " --frames 120 --units mm --timeout 10 -o '" + out + "'");
    INFO(r.out << r.err);
    REQUIRE(r.exit_code == 0);
    CHECK(r.out.find("romface record: listening on natnet " + server.address() + "; recording 120 frames") !=
          std::string::npos);
    CHECK(r.out.find("recorded 120 frames from natnet " + server.address() +
                     ", marker set \"Face\" of romface stream 0.1.0.0, NatNet " + c.version +
                     ": 41 markers, 60 Hz, m written as mm\n") != std::string::npos);
    CHECK(r.out.find("gaps: 0 frames lost in transit, in 0 holes (written as missing frames); occluded: 0 "
                     "marker samples\n") != std::string::npos);
    CHECK(r.out.find(" 0 truncated, 0 malformed, 0 unknown, 0 from other hosts; 1 model reads, 0 restarts; "
                     "frames with the precision timestamp: ") != std::string::npos);
    // Every decoded frame in the one form (at least the 120 recorded; the server sends 150).
    const std::size_t at = r.out.find("frames with the precision timestamp: ");
    REQUIRE(at != std::string::npos);
    unsigned long long with = 0, without = 0;
    REQUIRE(std::sscanf(r.out.c_str() + at, "frames with the precision timestamp: %llu, without: %llu", &with,
                        &without) == 2);
    CHECK((c.precision ? with : without) >= 120);
    CHECK((c.precision ? without : with) == 0);
    check_recording(want, load(out), 120);
    CHECK(romface_test::no_temp_files_of(out));
  }
}

TEST_CASE("romface record --natnet: occluded markers come back missing, flagged, left out or as zeros") {
  romface_test::TempDir dir("cli_record_natnet");
  // The jaw take with holes: marker 3 in frames 10-19, marker 7 in frame 50, marker 40 in 0-4.
  Take holes = load(kSampleJawTrc);
  const auto blank = [&](std::size_t f, std::size_t m) {
    for (std::size_t c = 0; c < 3; ++c)
      holes.positions[(f * holes.marker_count() + m) * 3 + c] = std::nan("");
  };
  for (std::size_t f = 10; f < 20; ++f) blank(f, 3);
  blank(50, 7);
  for (std::size_t f = 0; f < 5; ++f) blank(f, 40);
  const std::string source = dir.file("holes.trc");
  TakeError error;
  REQUIRE(romface::tools::save_take(source, holes, error));
  const Take want = load(source);
  const char* cases[][2] = {{"4.1", "flagged"}, {"4.1", "left-out"}, {"4.0", "flagged"}, {"3.0", "none"}};
  for (const auto& c : cases) {
    INFO("NatNet " << c[0] << ", labeled markers " << c[1]);
    const std::string out = dir.file(std::string("rec_") + c[0] + "_" + c[1] + ".c3d");
    Server server(source, std::string("--bitstream ") + c[0] + " --occluded " + c[1] + " --frames 80");
    const ProcessResult r = run_process(kCli + " record --natnet " + server.address() +
                                        " --frames 60 --units mm --timeout 10 -o '" + out + "'");
    INFO(r.out << r.err);
    REQUIRE(r.exit_code == 0);
    CHECK(r.out.find("occluded: 16 marker samples\n") != std::string::npos);
    check_recording(want, load(out), 60);
  }
}

TEST_CASE("romface record --natnet: a marker set the server does not have is an error listing its sets") {
  Server server(kSampleJawTrc, "--frames 30 --marker-set Face");
  romface_test::TempDir dir("cli_record_natnet");
  const std::string out = dir.file("x.trc");
  const ProcessResult r = run_process(kCli + " record --natnet " + server.address() +
                                      " --marker-set Head --frames 10 --timeout 10 -o '" + out + "'");
  CHECK(r.exit_code == 1);
  CHECK(r.err == "romface record: natnet " + server.address() +
                     ": the server has no marker set \"Head\" (it has: Face)\n");
  CHECK_FALSE(std::filesystem::exists(out));
}

TEST_CASE("romface record --natnet: no server answering says so, then times out naming what to check") {
  romface_test::TempDir dir("cli_record_natnet");
  const std::string out = dir.file("x.trc");
  const auto start = std::chrono::steady_clock::now();
  // Port 9 (discard) on loopback: nobody answers there.
  const ProcessResult r = run_process(kCli + " record --natnet 127.0.0.1:9 --frames 10 --timeout 3 -o '" +
                                      out + "'");
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  CHECK(r.exit_code == 1);
  CHECK(r.err.find("romface record: no NatNet server answered at 127.0.0.1:9 within 2 s (still trying): is "
                   "Motive running with streaming on (Settings > Streaming), and is this its address and "
                   "command port?\n") != std::string::npos);
  CHECK(r.err.find("romface record: no frames on natnet 127.0.0.1:9 within 3 s: is Motive (or another NatNet "
                   "server) streaming at 127.0.0.1:9 (Settings > Streaming), or `romface stream TAKE "
                   "--natnet-server` running?") != std::string::npos);
  CHECK(took < 8.0);
  CHECK_FALSE(std::filesystem::exists(out));
}

TEST_CASE("romface record --natnet: a bad server address or multicast group is refused naming it") {
  romface_test::TempDir dir("cli_record_natnet");
  const std::string out = dir.file("x.trc");
  // (usage errors, exit 2, are in cli_record.cpp; these fail when the client opens.)
  ProcessResult r = run_process(kCli + " record --natnet motive.local --frames 1 -o '" + out + "'");
  CHECK(r.exit_code == 1);
  CHECK(r.err == "romface record: --natnet: \"motive.local\" is not an IPv4 address (use dotted form, e.g. "
                 "192.168.1.20; names are not looked up)\n");
  r = run_process(kCli + " record --natnet 127.0.0.1 --multicast 10.0.0.1 --frames 1 -o '" + out + "'");
  CHECK(r.exit_code == 1);
  CHECK(r.err == "romface record: --multicast: \"10.0.0.1\" is not a multicast group (224.0.0.0 to "
                 "239.255.255.255; Motive's default is 239.255.42.99)\n");
}

TEST_CASE("romface stream --natnet-server: bad flags are refused before serving") {
  struct Case {
    std::string args, error;
    int code;
  };
  const Case cases[] = {
      {"--natnet-server --bitstream 2.0", "--bitstream: \"2.0\" is not a NatNet version romface writes "
                                          "(3.0, 3.1, 4.0 and 4.1)", 2},
      {"--natnet-server --occluded maybe", "--occluded: \"maybe\" is not flagged, left-out or none", 2},
      {"--natnet-server --to 127.0.0.1:9763", "--to and --natnet-server exclude each other", 2},
      {"", "--to HOST:PORT (or --natnet-server) is required", 2},
      {"--natnet-server --command-port 70000",
       "--command-port: 70000 is out of range: expected a whole number from 0 to 65535 (see romface "
       "stream --help)",
       2},
      {"--natnet-server --multicast 10.0.0.1 --command-port 0 --data-port 0",
       "--multicast: \"10.0.0.1\" is not a multicast group (224.0.0.0 to 239.255.255.255)", 1},
      {"--natnet-server --bind 10.1.2.3.4", "\"10.1.2.3.4\" is not an IPv4 address of this machine", 1},
      {"--natnet-server --start 10 --end 5", "--end: 5 is not a row from --start (10) to the take's last (1589)", 2},
      {"--natnet-server --no-precision-timestamp",
       "--no-precision-timestamp needs --bitstream 4.0: only NatNet 4.0 frames come with or without the "
       "precision timestamp (3.x never has it, 4.1 always)",
       2},
      {"--natnet-server --bitstream 3.1 --no-precision-timestamp",
       "--no-precision-timestamp needs --bitstream 4.0: only NatNet 4.0 frames come with or without the "
       "precision timestamp (3.x never has it, 4.1 always)",
       2},
      {"--to 127.0.0.1:9763 --no-precision-timestamp", "--no-precision-timestamp is for --natnet-server", 2},
  };
  for (const Case& c : cases) {
    INFO(c.args);
    const ProcessResult r = run_process(kCli + " stream '" + kSampleJawTrc + "' " + c.args);
    CHECK(r.exit_code == c.code);
    CHECK(r.err == "romface stream: " + c.error + "\n");
  }
}
