// The UDP receiver on loopback: a sender socket in the test sends in-order frames, duplicates,
// reordered and lost frames, truncated datagrams, junk and frames before NAMES; every counter is
// asserted exactly. Also: remapping to a rig's order, rebinding, the stale-stream policy.
#include <catch2/catch.hpp>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "stream_packet.h"
#include "stream_receiver.h"

namespace stream = romface::tools::stream;
using romface::tools::StreamAddress;
using romface::tools::StreamCounters;
using romface::tools::StreamReceiver;
using romface::tools::StreamSender;

namespace {

constexpr uint32_t kSession = 0x5EED0001u;
const std::vector<std::string> kNames = {"Chin", "Nose", "LipUpper", "LipLower"};

std::vector<float> markers_of(uint64_t number) {
  std::vector<float> xyz;
  for (std::size_t i = 0; i < kNames.size() * 3; ++i) xyz.push_back(float(number) * 10.0f + float(i));
  return xyz;
}

std::vector<uint8_t> names_packet(uint32_t session = kSession, std::vector<std::string> names = kNames) {
  std::vector<uint8_t> p;
  REQUIRE(stream::encode_names(session, names, 60.0, "mm", p));
  return p;
}

std::vector<uint8_t> frame_packet(uint64_t number, uint32_t session = kSession) {
  const std::vector<float> xyz = markers_of(number);
  std::vector<uint8_t> p;
  REQUIRE(stream::encode_frame(session, number, double(number) / 60.0, xyz.data(), kNames.size(), 0, p));
  return p;
}

// A receiver on 127.0.0.1 at a free port and a sender aimed at it.
struct Loopback {
  StreamReceiver receiver;
  StreamSender sender;
  Loopback() {
    std::string error;
    REQUIRE(receiver.open("127.0.0.1:0", error));
    INFO(error);
    REQUIRE(receiver.port() != 0);
    StreamAddress to;
    REQUIRE(romface::tools::parse_stream_address("127.0.0.1:" + std::to_string(receiver.port()), false,
                                                 to, error));
    REQUIRE(sender.open(to, error));
  }
  void send(const std::vector<uint8_t>& p) {
    std::string error;
    INFO(error);
    REQUIRE(sender.send(p.data(), p.size(), error));
  }
  // Loopback delivers in sendto(): the datagram is queued when it returns. Poll until the
  // expected number has been read (bounded, in case the kernel is slow).
  void drain(uint64_t expected_received) {
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    while (receiver.counters().received < expected_received && std::chrono::steady_clock::now() < give_up) {
      receiver.poll();
      if (receiver.counters().received < expected_received) std::this_thread::sleep_for(std::chrono::microseconds(100));
    }
    REQUIRE(receiver.counters().received == expected_received);
  }
  const StreamCounters& c() const { return receiver.counters(); }
};

void check_counters(const StreamCounters& c, const StreamCounters& want) {
  CHECK(c.received == want.received);
  CHECK(c.names == want.names);
  CHECK(c.sessions == want.sessions);
  CHECK(c.accepted == want.accepted);
  CHECK(c.duplicates == want.duplicates);
  CHECK(c.reordered == want.reordered);
  CHECK(c.dropped == want.dropped);
  CHECK(c.malformed == want.malformed);
  CHECK(c.truncated == want.truncated);
  CHECK(c.bad_crc == want.bad_crc);
  CHECK(c.wrong_session == want.wrong_session);
}

}  // namespace

TEST_CASE("addresses: IPv4 HOST:PORT, localhost, port 0 only to listen") {
  StreamAddress a;
  std::string error;
  REQUIRE(romface::tools::parse_stream_address("127.0.0.1:9763", false, a, error));
  CHECK(a.ipv4 == 0x7F000001u);
  CHECK(a.port == 9763);
  CHECK(a.to_string() == "127.0.0.1:9763");
  REQUIRE(romface::tools::parse_stream_address("localhost:1", false, a, error));
  CHECK(a.to_string() == "127.0.0.1:1");
  CHECK(romface::tools::parse_stream_address("0.0.0.0:0", true, a, error));
  CHECK_FALSE(romface::tools::parse_stream_address("127.0.0.1:0", false, a, error));
  CHECK(error.find("1..65535") != std::string::npos);
  CHECK_FALSE(romface::tools::parse_stream_address("127.0.0.1", false, a, error));
  CHECK(error.find("not HOST:PORT") != std::string::npos);
  CHECK_FALSE(romface::tools::parse_stream_address("127.0.0.1:65536", false, a, error));
  CHECK_FALSE(romface::tools::parse_stream_address("127.0.0.1:12ab", false, a, error));
  CHECK_FALSE(romface::tools::parse_stream_address("capture.example.com:9763", false, a, error));
  CHECK(error.find("not an IPv4 address") != std::string::npos);
  CHECK_FALSE(romface::tools::parse_stream_address(":9763", false, a, error));
}

TEST_CASE("open fails with a message naming the address when the port is taken") {
  StreamReceiver first, second;
  std::string error;
  REQUIRE(first.open("127.0.0.1:0", error));
  const std::string address = "127.0.0.1:" + std::to_string(first.port());
  CHECK_FALSE(second.open(address, error));
  CHECK(error.find("cannot listen on " + address) != std::string::npos);
  CHECK_FALSE(second.is_open());
  CHECK(second.poll() == 0);
}

TEST_CASE("loopback: every kind of bad traffic is counted exactly and never stops the stream") {
  Loopback lo;
  StreamCounters want;
  // A frame before any NAMES: counted, ignored.
  lo.send(frame_packet(0));
  lo.drain(1);
  want.received = 1;
  want.wrong_session = 1;
  check_counters(lo.c(), want);
  CHECK_FALSE(lo.receiver.has_session());
  CHECK_FALSE(lo.receiver.has_frame());

  // NAMES, then frames 0..9 in order: all accepted.
  lo.send(names_packet());
  for (uint64_t n = 0; n < 10; ++n) lo.send(frame_packet(n));
  lo.drain(12);
  want.received = 12;
  want.names = 1;
  want.sessions = 1;
  want.accepted = 10;
  check_counters(lo.c(), want);
  REQUIRE(lo.receiver.has_session());
  CHECK(lo.receiver.session() == kSession);
  CHECK(lo.receiver.stream_marker_names() == kNames);
  CHECK(lo.receiver.stream_rate_hz() == 60.0);
  CHECK(lo.receiver.stream_units() == "mm");
  CHECK(lo.receiver.latest().frame_number == 9);
  CHECK(lo.receiver.latest().markers == markers_of(9));
  CHECK(lo.receiver.latest().timestamp == 9.0 / 60.0);

  // A duplicate of 9, a reordered 7, then a NAMES repeat.
  lo.send(frame_packet(9));
  lo.send(frame_packet(7));
  lo.send(names_packet());
  lo.drain(15);
  want.received = 15;
  want.duplicates = 1;
  want.reordered = 1;
  want.names = 2;
  check_counters(lo.c(), want);
  CHECK(lo.receiver.latest().frame_number == 9);

  // A gap: 10..14 lost, 15 arrives.
  lo.send(frame_packet(15));
  lo.drain(16);
  want.received = 16;
  want.accepted = 11;
  want.dropped = 5;
  check_counters(lo.c(), want);
  CHECK(lo.receiver.latest().frame_number == 15);
  CHECK(lo.receiver.latest().markers == markers_of(15));

  // Truncated datagrams: frame 16 cut at every length from 4 bytes up.
  const std::vector<uint8_t> frame16 = frame_packet(16);
  uint64_t truncated = 0;
  for (std::size_t n = 4; n < frame16.size(); ++n, ++truncated) {
    lo.send(std::vector<uint8_t>(frame16.begin(), frame16.begin() + long(n)));
    if (truncated % 64 == 63) lo.drain(16 + truncated + 1);  // keep the socket queue short
  }
  lo.drain(16 + truncated);
  want.received += truncated;
  want.truncated = truncated;
  check_counters(lo.c(), want);

  // 1,000 random junk datagrams (1..1400 bytes; none starts with 'R', so none is a packet).
  std::mt19937 rng(2024);
  for (int i = 0; i < 1000; ++i) {
    std::vector<uint8_t> junk(std::uniform_int_distribution<std::size_t>(1, 1400)(rng));
    for (uint8_t& v : junk) v = uint8_t(rng());
    if (junk[0] == 'R') junk[0] = 'r';
    lo.send(junk);
    if (i % 64 == 63) lo.drain(want.received + uint64_t(i) + 1);
  }
  want.received += 1000;
  want.malformed = 1000;
  lo.drain(want.received);
  check_counters(lo.c(), want);

  // A frame with a good layout but a corrupted byte: bad CRC.
  std::vector<uint8_t> corrupt = frame_packet(16);
  corrupt[60] ^= 0x40;
  lo.send(corrupt);
  // A frame of another session.
  lo.send(frame_packet(16, kSession + 1));
  want.received += 2;
  want.bad_crc = 1;
  want.wrong_session = 2;
  lo.drain(want.received);
  check_counters(lo.c(), want);

  // After all that, the stream carries on: 16 is accepted with no loss counted.
  lo.send(frame_packet(16));
  want.received += 1;
  want.accepted += 1;
  lo.drain(want.received);
  check_counters(lo.c(), want);
  CHECK(lo.receiver.latest().frame_number == 16);
  CHECK(lo.receiver.latest().markers == markers_of(16));
  CHECK(lo.receiver.latest().sequence == want.accepted);
}

TEST_CASE("poll drains every pending datagram and keeps only the latest frame") {
  Loopback lo;
  lo.send(names_packet());
  for (uint64_t n = 0; n < 50; ++n) lo.send(frame_packet(n));
  std::size_t accepted = 0;
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (lo.c().received < 51 && std::chrono::steady_clock::now() < give_up) accepted += lo.receiver.poll();
  CHECK(accepted == 50);
  CHECK(lo.receiver.latest().frame_number == 49);
  CHECK(lo.receiver.poll() == 0);  // nothing pending: returns at once
  // poll(1) reads one datagram at a time.
  lo.send(frame_packet(50));
  lo.send(frame_packet(51));
  lo.drain(53);  // reads both
  lo.send(frame_packet(52));
  lo.send(frame_packet(53));
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (lo.c().received < 54 && std::chrono::steady_clock::now() < until) lo.receiver.poll(1);
  REQUIRE(lo.c().received == 54);
  CHECK(lo.receiver.latest().frame_number == 52);
  while (lo.c().received < 55 && std::chrono::steady_clock::now() < until) lo.receiver.poll(1);
  CHECK(lo.receiver.latest().frame_number == 53);
}

TEST_CASE("frames come out in the rig's marker order, with NaN for markers the stream lacks") {
  StreamReceiver receiver;
  receiver.set_marker_order({"LipLower", "Brow", "Chin"});
  CHECK(receiver.marker_count() == 3);
  const auto now = StreamReceiver::Clock::now();
  const float* before = receiver.markers_for_solve(now);
  REQUIRE(before != nullptr);
  for (int i = 0; i < 9; ++i) CHECK(std::isnan(before[i]));
  const std::vector<uint8_t> names = names_packet();
  const std::vector<uint8_t> frame = frame_packet(3);
  receiver.process_datagram(names.data(), names.size(), now);
  receiver.process_datagram(frame.data(), frame.size(), now);
  CHECK(receiver.matched_marker_count() == 2);
  const std::vector<float> sent = markers_of(3);  // Chin 0..2, Nose 3..5, LipUpper 6..8, LipLower 9..11
  const std::vector<float>& m = receiver.latest().markers;
  REQUIRE(m.size() == 9);
  CHECK(m[0] == sent[9]);
  CHECK(m[2] == sent[11]);
  CHECK(std::isnan(m[3]));
  CHECK(std::isnan(m[5]));
  CHECK(m[6] == sent[0]);
  CHECK(m[8] == sent[2]);
  CHECK(receiver.status_line(now).find("2/3 markers") != std::string::npos);
}

TEST_CASE("a new session rebinds: names remapped, frame numbering starts again") {
  StreamReceiver receiver;
  const auto now = StreamReceiver::Clock::now();
  auto feed = [&](const std::vector<uint8_t>& p) { receiver.process_datagram(p.data(), p.size(), now); };
  feed(names_packet());
  feed(frame_packet(1000));
  REQUIRE(receiver.latest().frame_number == 1000);
  // The sender restarts: new session, other names, numbering from 0.
  const std::vector<std::string> other = {"Nose", "Chin"};
  feed(names_packet(kSession + 7, other));
  CHECK(receiver.counters().sessions == 2);
  CHECK(receiver.stream_marker_names() == other);
  CHECK_FALSE(receiver.has_frame());
  feed(frame_packet(1001));  // a late frame of the old session
  CHECK(receiver.counters().wrong_session == 1);
  const float xyz[6] = {1, 2, 3, 4, 5, 6};
  std::vector<uint8_t> p;
  REQUIRE(stream::encode_frame(kSession + 7, 0, 0.0, xyz, 2, 0, p));
  feed(p);
  CHECK(receiver.counters().accepted == 2);
  CHECK(receiver.counters().reordered == 0);
  CHECK(receiver.counters().dropped == 0);
  CHECK(receiver.latest().markers == std::vector<float>(xyz, xyz + 6));
}

TEST_CASE("a stalled stream: fresh frames are solved again, stale ones give an all-NaN frame") {
  StreamReceiver receiver;
  const auto t0 = StreamReceiver::Clock::now();
  const std::vector<uint8_t> names = names_packet();
  const std::vector<uint8_t> frame = frame_packet(1);
  receiver.process_datagram(names.data(), names.size(), t0);
  CHECK(receiver.stale_seconds() == Approx(0.1));  // 3 periods at 60 Hz = 0.05 s < 0.1 s
  receiver.process_datagram(frame.data(), frame.size(), t0);
  const float* fresh = receiver.markers_for_solve(t0 + std::chrono::milliseconds(99));
  CHECK(fresh == receiver.latest().markers.data());
  CHECK_FALSE(receiver.is_stale(t0 + std::chrono::milliseconds(99)));
  const auto later = t0 + std::chrono::milliseconds(1200);
  CHECK(receiver.is_stale(later));
  const float* stale = receiver.markers_for_solve(later);
  REQUIRE(stale != nullptr);
  for (std::size_t i = 0; i < kNames.size() * 3; ++i) CHECK(std::isnan(stale[i]));
  CHECK(receiver.seconds_since_frame(later) == Approx(1.2));
  CHECK(receiver.status_line(later).find("STALLED 1.2 s") != std::string::npos);
  receiver.set_stale_seconds(2.0);
  CHECK_FALSE(receiver.is_stale(later));
}

TEST_CASE("occluded markers are counted per frame and in total, not those the stream lacks") {
  StreamReceiver receiver;
  receiver.set_marker_order({"LipLower", "Brow", "Chin", "Nose"});  // Brow: not streamed
  const auto now = StreamReceiver::Clock::now();
  const std::vector<uint8_t> names = names_packet();
  receiver.process_datagram(names.data(), names.size(), now);
  auto feed_frame = [&](uint64_t number, std::vector<std::size_t> hidden) {
    std::vector<float> xyz = markers_of(number);
    for (const std::size_t marker : hidden) xyz[marker * 3 + 1] = NAN;  // one coordinate is enough
    std::vector<uint8_t> p;
    REQUIRE(stream::encode_frame(kSession, number, 0.0, xyz.data(), kNames.size(), 0, p));
    receiver.process_datagram(p.data(), p.size(), now);
  };
  feed_frame(1, {0});        // Chin
  CHECK(receiver.latest().occluded == 1);
  feed_frame(2, {});
  CHECK(receiver.latest().occluded == 0);
  feed_frame(3, {1, 2, 3});  // Nose, LipLower; LipUpper is not in the order
  CHECK(receiver.latest().occluded == 2);
  CHECK(receiver.counters().occluded == 3);
}

TEST_CASE("wait_readable returns when a datagram waits, and after the timeout when none does") {
  Loopback lo;
  const auto start = std::chrono::steady_clock::now();
  CHECK_FALSE(lo.receiver.wait_readable(0.05));
  CHECK(std::chrono::steady_clock::now() - start >= std::chrono::milliseconds(45));
  lo.send(names_packet());
  CHECK(lo.receiver.wait_readable(5.0));
  CHECK(lo.receiver.wait_readable(0.0));  // reads nothing: still waiting
  lo.drain(1);
  CHECK_FALSE(lo.receiver.wait_readable(0.0));
  StreamReceiver closed;
  CHECK_FALSE(closed.wait_readable(0.01));
}
