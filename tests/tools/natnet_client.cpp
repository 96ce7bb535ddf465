// NatNet client against the replay server, in process, on loopback (127.0.0.1 only): the
// handshake, every bitstream version, occlusion both ways, model changes mid-stream, a server
// that does not answer, and junk.
#include <catch2/catch.hpp>

#include <chrono>
#include <cmath>
#include <cstring>
#include <functional>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "natnet_client.h"
#include "natnet_server.h"
#include "sample_data.h"
#include "take_io.h"

namespace natnet = romface::tools::natnet;
using romface::tools::LabeledOcclusion;
using romface::tools::NatNetClient;
using romface::tools::NatNetClientOptions;
using romface::tools::NatNetServer;
using romface::tools::NatNetServerOptions;
using romface::tools::NatNetState;
using Clock = std::chrono::steady_clock;
using romface_test::kSampleJawTrc;

namespace {

constexpr uint32_t kLoopback = 0x7F000001;

// Polls both ends until `done` or the deadline; true when done.
bool pump(NatNetClient& client, NatNetServer& server, const std::function<bool()>& done,
          double seconds = 3.0) {
  const auto deadline = Clock::now() + std::chrono::duration<double>(seconds);
  while (Clock::now() < deadline) {
    server.poll();
    client.poll();
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  return false;
}

NatNetServerOptions server_options(const char* version, std::vector<std::string> names) {
  NatNetServerOptions o;
  o.command_port = 0;
  o.data_port = 0;
  REQUIRE(natnet::parse_version(version, o.bitstream));
  o.application = "romface test";
  o.application_version = {1, 2, 3, 4};
  o.marker_names = std::move(names);
  o.frame_rate = 60.0f;
  return o;
}

NatNetClientOptions client_options(const NatNetServer& server) {
  NatNetClientOptions o;
  o.server = "127.0.0.1:" + std::to_string(server.command_port());
  return o;
}

// Connects and waits until the client streams.
void connect(NatNetClient& client, NatNetServer& server, NatNetClientOptions options) {
  std::string error;
  REQUIRE(client.open(options, error));
  REQUIRE(pump(client, server, [&] { return client.state() == NatNetState::streaming; }));
  REQUIRE(pump(client, server, [&] { return client.frame_rate_hz() == 60.0; }));
}

// Sends one frame and waits for the client to accept it.
bool send_and_receive(NatNetClient& client, NatNetServer& server, int32_t number, const float* xyz) {
  const uint64_t before = client.counters().frames;
  std::string error;
  if (!server.send_frame(number, number / 60.0, xyz, error)) return false;
  return pump(client, server, [&] { return client.counters().frames > before; }, 1.0);
}

}  // namespace

TEST_CASE("NatNet client: the jaw take streams back equal in every bitstream version") {
  romface::tools::Take take;
  romface::tools::TakeError take_error;
  REQUIRE(romface::tools::load_take(kSampleJawTrc,
                                    take, take_error));
  const std::size_t markers = take.marker_names.size();
  REQUIRE(markers == 41);
  for (const char* version : {"3.0", "3.1", "4.0", "4.1"}) {
    INFO("NatNet " << version);
    NatNetServer server;
    std::string error;
    REQUIRE(server.open(server_options(version, take.marker_names), error));
    NatNetClient client;
    client.set_output_units_metres(0.001);  // millimetres, as the take
    connect(client, server, client_options(server));
    CHECK(client.server_description() == std::string("romface test 1.2.3.4, NatNet ") + version);
    CHECK(client.marker_set_name() == "Face");
    CHECK(client.stream_marker_names() == take.marker_names);
    CHECK(client.marker_count() == markers);
    CHECK(client.message().empty());
    std::vector<float> metres(markers * 3);
    for (std::size_t frame = 0; frame < 30; ++frame) {
      for (std::size_t i = 0; i < markers * 3; ++i)
        metres[i] = float(take.positions[frame * markers * 3 + i] * 0.001);
      REQUIRE(send_and_receive(client, server, int32_t(1000 + frame), metres.data()));
      CHECK(client.latest().frame_number == int32_t(1000 + frame));
      CHECK(client.latest().timestamp == Approx(double(1000 + frame) / 60.0));
      for (std::size_t i = 0; i < markers * 3; ++i) {
        const double truth = take.positions[frame * markers * 3 + i];
        if (std::isnan(truth)) {
          CHECK(std::isnan(client.latest().markers[i]));
        } else {
          CHECK(client.latest().markers[i] == Approx(truth).epsilon(1e-6));
        }
      }
    }
    CHECK(client.counters().frames == 30);
    CHECK(client.counters().dropped == 0);
    CHECK(client.counters().malformed == 0);
    CHECK(client.counters().truncated == 0);
    CHECK(client.counters().foreign == 0);
  }
}

TEST_CASE("NatNet client: a 4.0 server's frames are read with or without the precision timestamp, each form counted") {
  // The SDK's PacketClient.cpp reads the precision timestamp from 4.1 on, NatNetClient.py from 4.0:
  // a 4.0 server may send either form, and a client that expects the one refuses every frame of
  // the other.
  struct Case {
    const char* version;
    bool precision;
    uint64_t with, without;  // counted after 20 frames
  };
  const Case cases[] = {{"4.0", false, 0, 20}, {"4.0", true, 20, 0}, {"3.0", true, 0, 20}, {"4.1", true, 20, 0}};
  for (const Case& c : cases) {
    INFO("NatNet " << c.version << (c.precision ? "" : " without the precision timestamp"));
    NatNetServerOptions o = server_options(c.version, {"A", "B"});
    o.precision_timestamp = c.precision;
    NatNetServer server;
    std::string error;
    REQUIRE(server.open(o, error));
    NatNetClient client;
    connect(client, server, client_options(server));
    for (int32_t number = 1; number <= 20; ++number) {
      const float xyz[6] = {0.001f * float(number), 0.2f, 0.3f, 0.4f, 0.5f, 0.6f};
      REQUIRE(send_and_receive(client, server, number, xyz));
      CHECK(client.latest().markers[0] == 0.001f * float(number));
      CHECK(client.latest().markers[5] == 0.6f);
    }
    const auto& counters = client.counters();
    CHECK(counters.frames == 20);
    CHECK(counters.truncated == 0);
    CHECK(counters.malformed == 0);
    CHECK(counters.with_precision_timestamp == c.with);
    CHECK(counters.without_precision_timestamp == c.without);
    CHECK(client.status_line(Clock::now()).find("  precision timestamp " + std::to_string(c.with) + "/" +
                                                std::to_string(c.without)) != std::string::npos);
  }
}

TEST_CASE("NatNet client: one 4.0 stream may mix both forms, and a suffix of neither length is malformed") {
  NatNetServer server;
  std::string error;
  REQUIRE(server.open(server_options("4.0", {"A"}), error));
  NatNetClient client;
  connect(client, server, client_options(server));
  const float xyz[3] = {0.1f, 0.2f, 0.3f};
  natnet::FrameContent f;
  f.marker_sets.push_back({"Face", xyz, 1});
  std::vector<uint8_t> d;
  for (int32_t number = 1; number <= 4; ++number) {
    f.frame_number = number;
    f.precision_timestamp = number % 2 == 0;
    REQUIRE(natnet::encode_frame(f, natnet::Layout::v4_0, d));
    client.process_datagram(d.data(), d.size(), kLoopback, Clock::now());
  }
  CHECK(client.counters().frames == 4);
  CHECK(client.counters().with_precision_timestamp == 2);
  CHECK(client.counters().without_precision_timestamp == 2);
  // 2 stray bytes after the tag: 48 suffix bytes are neither 42, 46, 50 nor 54.
  f.frame_number = 5;
  f.precision_timestamp = false;
  REQUIRE(natnet::encode_frame(f, natnet::Layout::v4_0, d));
  d.push_back(0);
  d.push_back(0);
  const uint16_t payload = uint16_t(d.size() - 4);
  std::memcpy(d.data() + 2, &payload, 2);
  client.process_datagram(d.data(), d.size(), kLoopback, Clock::now());
  CHECK(client.counters().malformed == 1);
  CHECK(client.counters().frames == 4);
  CHECK(client.counters().without_precision_timestamp == 2);
}

TEST_CASE("NatNet server: frames without the precision timestamp are 4.0's form alone") {
  for (const char* version : {"3.0", "3.1", "4.1"}) {
    INFO(version);
    NatNetServerOptions o = server_options(version, {"A"});
    o.precision_timestamp = false;
    NatNetServer server;
    std::string error;
    CHECK_FALSE(server.open(o, error));
    CHECK(error == std::string("--no-precision-timestamp: only NatNet 4.0 frames come with or without the "
                               "precision timestamp (3.x never has it, 4.1 always), not ") +
                       version);
  }
}

TEST_CASE("NatNet client: occluded markers are missing, whether flagged, left out or zero") {
  const std::vector<std::string> names = {"A", "B", "C"};
  for (LabeledOcclusion style : {LabeledOcclusion::flagged, LabeledOcclusion::left_out, LabeledOcclusion::none}) {
    for (const char* version : {"3.1", "4.1"}) {
      INFO("version " << version << " style " << int(style));
      NatNetServerOptions o = server_options(version, names);
      o.labeled = style;
      NatNetServer server;
      std::string error;
      REQUIRE(server.open(o, error));
      NatNetClient client;
      connect(client, server, client_options(server));
      const float nan = NAN;
      const float frame[9] = {0.1f, 0.2f, 0.3f, nan, nan, nan, 0.7f, 0.8f, 0.9f};
      REQUIRE(send_and_receive(client, server, 1, frame));
      CHECK(client.latest().markers[0] == 0.1f);
      CHECK(std::isnan(client.latest().markers[3]));
      CHECK(std::isnan(client.latest().markers[5]));
      CHECK(client.latest().markers[8] == 0.9f);
      CHECK(client.latest().occluded == 1);
      CHECK(client.counters().occluded == 1);
    }
  }
}

TEST_CASE("NatNet client: a labeled marker flagged occluded wins over a stale marker-set position") {
  // A server that keeps the last position in the marker set but flags the labeled marker.
  NatNetServer server;
  std::string error;
  REQUIRE(server.open(server_options("4.1", {"A", "B"}), error));
  NatNetClient client;
  connect(client, server, client_options(server));
  const float xyz[6] = {0.1f, 0.2f, 0.3f, 0.4f, 0.5f, 0.6f};
  natnet::FrameContent extra;
  natnet::LabeledMarker a, b;
  a.id = (1 << 16) | 1;
  b.id = (1 << 16) | 2;
  b.params = natnet::kMarkerOccluded;
  // The server adds its own labeled list; this one is for a second model id that must be ignored,
  // then a forged frame whose labeled list flags B.
  natnet::FrameContent forged;
  forged.frame_number = 5;
  forged.marker_sets.push_back({"Face", xyz, 2});
  forged.labeled = {a, b};
  std::vector<uint8_t> datagram;
  REQUIRE(natnet::encode_frame(forged, natnet::Layout::v4_1, datagram));
  REQUIRE(server.send_raw(datagram, error));
  REQUIRE(pump(client, server, [&] { return client.counters().frames == 1; }));
  CHECK(client.latest().markers[0] == 0.1f);
  CHECK(std::isnan(client.latest().markers[3]));
  // Left out: only A listed.
  forged.frame_number = 6;
  forged.labeled = {a};
  REQUIRE(natnet::encode_frame(forged, natnet::Layout::v4_1, datagram));
  REQUIRE(server.send_raw(datagram, error));
  REQUIRE(pump(client, server, [&] { return client.counters().frames == 2; }));
  CHECK(std::isnan(client.latest().markers[3]));
  // No labeled markers of the model at all: the marker set decides.
  forged.frame_number = 7;
  forged.labeled.clear();
  REQUIRE(natnet::encode_frame(forged, natnet::Layout::v4_1, datagram));
  REQUIRE(server.send_raw(datagram, error));
  REQUIRE(pump(client, server, [&] { return client.counters().frames == 3; }));
  CHECK(client.latest().markers[3] == 0.4f);
}

TEST_CASE("NatNet client: frames out of order, duplicated, lost, and a looping take") {
  NatNetServer server;
  std::string error;
  REQUIRE(server.open(server_options("4.0", {"A"}), error));
  NatNetClient client;
  connect(client, server, client_options(server));
  const float xyz[3] = {1, 2, 3};
  REQUIRE(send_and_receive(client, server, 500, xyz));
  REQUIRE(server.send_frame(500, 0, xyz, error));  // duplicate
  REQUIRE(server.send_frame(499, 0, xyz, error));  // reordered
  REQUIRE(pump(client, server, [&] { return client.counters().duplicates == 1 && client.counters().reordered == 1; }));
  REQUIRE(send_and_receive(client, server, 504, xyz));  // 501..503 lost
  CHECK(client.counters().dropped == 3);
  CHECK(client.counters().gap_events == 1);
  REQUIRE(send_and_receive(client, server, 2, xyz));  // Motive looped the take
  CHECK(client.counters().restarts == 1);
  CHECK(client.latest().frame_number == 2);
  CHECK(client.counters().frames == 3);
}

TEST_CASE("NatNet client: the rig's marker order, with Motive's set-prefixed names") {
  NatNetServer server;
  std::string error;
  REQUIRE(server.open(server_options("4.1", {"Face_Chin", "Face_LBrow", "Nose"}), error));
  NatNetClient client;
  client.set_marker_order({"LBrow", "Chin", "Nose", "Ear"});
  connect(client, server, client_options(server));
  CHECK(client.matched_marker_count() == 3);
  CHECK(client.marker_count() == 4);
  const float xyz[9] = {1, 1, 1, 2, 2, 2, 3, 3, 3};
  REQUIRE(send_and_receive(client, server, 1, xyz));
  CHECK(client.latest().markers[0] == 2.0f);  // LBrow
  CHECK(client.latest().markers[3] == 1.0f);  // Chin
  CHECK(client.latest().markers[6] == 3.0f);  // Nose
  CHECK(std::isnan(client.latest().markers[9]));  // Ear: not streamed
}

TEST_CASE("NatNet client: a server that changes its model definitions mid-stream is re-read") {
  NatNetServer server;
  std::string error;
  REQUIRE(server.open(server_options("4.1", {"A", "B"}), error));
  NatNetClient client;
  client.set_marker_order({"A", "B"});
  connect(client, server, client_options(server));
  const float two[6] = {1, 1, 1, 2, 2, 2};
  REQUIRE(send_and_receive(client, server, 1, two));
  CHECK(client.counters().model_reads == 1);
  server.set_marker_names({"B", "X", "A"});  // reordered, one more
  const float three[9] = {2, 2, 2, 9, 9, 9, 1, 1, 1};
  // The first frames after the change are dropped until the new definitions arrive.
  int32_t number = 2;
  REQUIRE(pump(client, server, [&] {
    std::string e;
    server.send_frame(number++, 0, three, e);
    return client.counters().model_reads == 2 && client.latest().frame_number >= 2;
  }));
  CHECK(client.stream_marker_names() == std::vector<std::string>{"B", "X", "A"});
  CHECK(client.latest().markers[0] == 1.0f);  // A
  CHECK(client.latest().markers[3] == 2.0f);  // B
}

TEST_CASE("NatNet client: no server within the timeout says so, and keeps trying") {
  // A bound socket that never answers: a server that is not there.
  romface::tools::UdpSocket silent;
  std::string error;
  REQUIRE(silent.open(kLoopback, 0, false, error));
  NatNetClient client;
  NatNetClientOptions o;
  o.server = "127.0.0.1:" + std::to_string(silent.port());
  o.connect_timeout_seconds = 0.3;
  o.retry_seconds = 0.1;
  const auto start = Clock::now();
  REQUIRE(client.open(o, error, start));
  CHECK(client.state() == NatNetState::connecting);
  while (Clock::now() - start < std::chrono::milliseconds(450)) {
    client.poll();
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  CHECK(client.state() == NatNetState::no_answer);
  CHECK(client.message() == "no NatNet server answered at " + o.server +
                                " within 0.3 s (still trying): is Motive running with streaming on "
                                "(Settings > Streaming), and is this its address and command port?");
  CHECK(client.counters().connects_sent >= 3);
  // The retries reached the silent socket.
  uint8_t buffer[512];
  uint32_t from = 0;
  uint16_t port = 0;
  int connects = 0;
  while (silent.receive(buffer, sizeof buffer, from, port) > 0) ++connects;
  CHECK(connects >= 3);
}

TEST_CASE("NatNet client: an unsupported NatNet version fails with a message naming it") {
  NatNetClient client;
  NatNetClientOptions o;
  o.server = "127.0.0.1:1510";
  client.set_server_for_testing(o);
  natnet::ServerInfo info;
  info.application = "Motive";
  info.application_version = {2, 3, 0, 0};
  info.natnet_version = {2, 10, 0, 0};
  std::vector<uint8_t> d;
  REQUIRE(natnet::encode_server_info(info, d));
  client.process_datagram(d.data(), d.size(), kLoopback, Clock::now());
  CHECK(client.state() == NatNetState::failed);
  CHECK(client.message() ==
        "the server (Motive 2.3.0.0) streams NatNet 2.10; romface reads NatNet 3.0, 3.1, 4.0 and 4.1: "
        "choose one of those as Motive's bitstream version (Settings > Streaming)");
}

TEST_CASE("NatNet client: marker set choice, by name or the only one besides \"all\"") {
  NatNetClientOptions o;
  o.server = "127.0.0.1";
  natnet::ServerInfo info;
  info.application = "Motive";
  info.natnet_version = {4, 1, 0, 0};
  std::vector<uint8_t> server_info, models_datagram;
  REQUIRE(natnet::encode_server_info(info, server_info));
  auto feed = [&](NatNetClient& client, const natnet::ModelDefinitions& models) {
    client.set_server_for_testing(o);
    client.process_datagram(server_info.data(), server_info.size(), kLoopback, Clock::now());
    REQUIRE(natnet::encode_model_definitions(models, natnet::Layout::v4_1, models_datagram));
    client.process_datagram(models_datagram.data(), models_datagram.size(), kLoopback, Clock::now());
  };
  natnet::ModelDefinitions models;
  models.marker_sets = {{"all", {"Face_A", "Body_B"}}, {"Face", {"A"}}, {"Body", {"B"}}};
  NatNetClient client;
  feed(client, models);
  CHECK(client.state() == NatNetState::failed);
  CHECK(client.message() ==
        "the server streams 2 marker sets (all, Face, Body): choose one with --marker-set NAME");
  o.marker_set = "Head";
  feed(client, models);
  CHECK(client.message() == "the server has no marker set \"Head\" (it has: all, Face, Body)");
  o.marker_set = "Body";
  feed(client, models);
  CHECK(client.state() == NatNetState::streaming);
  CHECK(client.marker_set_name() == "Body");
  o.marker_set.clear();
  models.marker_sets = {{"all", {"Face_A"}}, {"Face", {"A"}}};
  feed(client, models);
  CHECK(client.state() == NatNetState::streaming);
  CHECK(client.marker_set_name() == "Face");
  models.marker_sets.clear();
  feed(client, models);
  CHECK(client.state() == NatNetState::failed);
  CHECK(client.message().rfind("the server streams no marker set", 0) == 0);
}

TEST_CASE("NatNet client: junk, truncated packets, unknown ids and other hosts are counted and dropped") {
  NatNetServer server;
  std::string error;
  REQUIRE(server.open(server_options("4.1", {"A", "B"}), error));
  NatNetClient client;
  connect(client, server, client_options(server));
  const float xyz[6] = {1, 2, 3, 4, 5, 6};
  REQUIRE(send_and_receive(client, server, 1, xyz));
  const auto before = client.counters();

  // From the server's data port over the real socket: 1,000 random datagrams.
  std::mt19937 random(99);
  for (int i = 0; i < 1000; ++i) {
    std::vector<uint8_t> junk(random() % 300);
    for (uint8_t& b : junk) b = uint8_t(random());
    if (junk.size() >= 2 && i % 3 == 0) {  // frames of data that are not
      junk[0] = natnet::kFrameOfData;
      junk[1] = 0;
    }
    REQUIRE(server.send_raw(junk, error));
    if (i % 100 == 0) client.poll();
  }
  REQUIRE(pump(client, server, [&] { return client.counters().received >= before.received + 1000; }));
  const auto& c = client.counters();
  CHECK(c.frames == before.frames);
  CHECK(c.truncated + c.malformed + c.unknown + c.control + c.duplicates + c.reordered + c.model_mismatch >=
        before.truncated + before.malformed + before.unknown + before.control + 1000 - 5);

  // Forged: a frame whose marker count exceeds the packet, a truncated frame, an unknown id.
  natnet::FrameContent forged;
  forged.frame_number = 2;
  forged.marker_sets.push_back({"Face", xyz, 2});
  std::vector<uint8_t> d;
  REQUIRE(natnet::encode_frame(forged, natnet::Layout::v4_1, d));
  std::vector<uint8_t> cut(d.begin(), d.end() - 10);
  const auto t0 = client.counters();
  client.process_datagram(cut.data(), cut.size(), kLoopback, Clock::now());  // header says more
  CHECK(client.counters().truncated == t0.truncated + 1);
  std::vector<uint8_t> big = d;
  const int32_t huge = 1000;
  std::memcpy(big.data() + 4 + 17, &huge, 4);  // the marker count of "Face"
  client.process_datagram(big.data(), big.size(), kLoopback, Clock::now());
  CHECK(client.counters().truncated == t0.truncated + 2);
  std::vector<uint8_t> unknown = {200, 0, 0, 0};
  client.process_datagram(unknown.data(), unknown.size(), kLoopback, Clock::now());
  CHECK(client.counters().unknown == t0.unknown + 1);
  // From another host: the same good frame is dropped.
  client.process_datagram(d.data(), d.size(), 0x0A000001, Clock::now());
  CHECK(client.counters().foreign == t0.foreign + 1);
  CHECK(client.counters().frames == t0.frames);
  // And a good frame still goes through.
  client.process_datagram(d.data(), d.size(), kLoopback, Clock::now());
  CHECK(client.counters().frames == t0.frames + 1);
  CHECK(client.latest().markers[4] == 5.0f);
}

TEST_CASE("NatNet client: multicast mode listens on the data port and takes frames there") {
  // Multicast sockets are set up (joined on the loopback interface); the frames themselves are
  // sent to the data port on 127.0.0.1: no test ever sends to another address.
  NatNetServer server;
  std::string error;
  REQUIRE(server.open(server_options("4.1", {"A"}), error));
  romface::tools::UdpSocket probe;  // find a free port for the data port
  REQUIRE(probe.open(kLoopback, 0, false, error));
  const uint16_t data_port = probe.port();
  probe.close();
  NatNetClient client;
  NatNetClientOptions o = client_options(server);
  o.multicast = true;
  o.data_port = data_port;
  REQUIRE(client.open(o, error));
  REQUIRE(pump(client, server, [&] { return client.state() == NatNetState::streaming; }));
  CHECK(client.multicast());
  natnet::FrameContent f;
  const float xyz[3] = {0.5f, 0.25f, 0.125f};
  f.frame_number = 77;
  f.marker_sets.push_back({"Face", xyz, 1});
  std::vector<uint8_t> d;
  REQUIRE(natnet::encode_frame(f, natnet::Layout::v4_1, d));
  romface::tools::UdpSocket sender;
  REQUIRE(sender.open(kLoopback, 0, false, error));
  REQUIRE(sender.send_to(kLoopback, data_port, d.data(), d.size(), error));
  REQUIRE(pump(client, server, [&] { return client.counters().frames == 1; }));
  CHECK(client.latest().frame_number == 77);
  CHECK(client.latest().markers[2] == 0.125f);
  NatNetClient bad;
  o.multicast_group = "10.1.2.3";
  CHECK_FALSE(bad.open(o, error));
  CHECK(error == "--multicast: \"10.1.2.3\" is not a multicast group (224.0.0.0 to 239.255.255.255; "
                 "Motive's default is 239.255.42.99)");
}

TEST_CASE("NatNet client: a stalled stream goes missing after the stale time") {
  NatNetServer server;
  std::string error;
  REQUIRE(server.open(server_options("4.1", {"A"}), error));
  NatNetClient client;
  connect(client, server, client_options(server));
  const float xyz[3] = {1, 2, 3};
  REQUIRE(send_and_receive(client, server, 1, xyz));
  const auto now = Clock::now();
  CHECK(client.markers_for_solve(now)[0] == 1.0f);
  CHECK(client.stale_seconds() == Approx(0.1));  // 3 frames at 60 Hz = 0.05 s < 0.1 s floor
  CHECK(std::isnan(client.markers_for_solve(now + std::chrono::milliseconds(150))[0]));
  CHECK(client.status_line(now + std::chrono::seconds(2)).find("STALLED") != std::string::npos);
}

TEST_CASE("NatNet client: bad addresses are refused with the culprit") {
  NatNetClient client;
  NatNetClientOptions o;
  std::string error;
  o.server = "motive.local";
  CHECK_FALSE(client.open(o, error));
  CHECK(error == "--natnet: \"motive.local\" is not an IPv4 address (use dotted form, e.g. "
                 "192.168.1.20; names are not looked up)");
  o.server = "127.0.0.1:70000";
  CHECK_FALSE(client.open(o, error));
  CHECK(error == "--natnet: port \"70000\" in \"127.0.0.1:70000\" is not a number in 1..65535");
  o.server = "127.0.0.1";
  o.local = "eth0";
  CHECK_FALSE(client.open(o, error));
  CHECK(error == "--local: \"eth0\" is not an IPv4 address of this machine");
}

TEST_CASE("NatNet client: a coordinate that overflows in the output units is missing, not infinite") {
  // Found by fuzz_natnet: 3e38 m is a finite float, but not in millimetres.
  NatNetServer server;
  std::string error;
  REQUIRE(server.open(server_options("4.1", {"A", "B"}), error));
  NatNetClient client;
  client.set_output_units_metres(0.001);
  connect(client, server, client_options(server));
  const float xyz[6] = {3e38f, 0.1f, 0.1f, 0.2f, 0.2f, 0.2f};
  REQUIRE(send_and_receive(client, server, 1, xyz));
  CHECK(std::isnan(client.latest().markers[0]));
  CHECK(std::isnan(client.latest().markers[2]));
  CHECK(client.latest().markers[3] == Approx(200.0f));
  CHECK(client.latest().occluded == 1);
}
