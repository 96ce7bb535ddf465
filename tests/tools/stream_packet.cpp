// Stream packets (docs/stream.md): byte-exact layout, round trips, and every malformed case
// decoded without a crash and counted by the receiver in the right counter.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "stream_packet.h"
#include "stream_receiver.h"

namespace stream = romface::tools::stream;
using romface::tools::StreamCounters;
using romface::tools::StreamReceiver;
using stream::DecodeStatus;

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr uint32_t kSession = 0xC0FFEE01u;

const std::vector<std::string> kNames = {"Chin", "Nose", "LipUpper"};

std::vector<uint8_t> names_packet(uint32_t session = kSession,
                                  const std::vector<std::string>& names = kNames) {
  std::vector<uint8_t> p;
  std::string error;
  REQUIRE(stream::encode_names(session, names, 60.0, "mm", p, &error));
  return p;
}

std::vector<uint8_t> frame_packet(uint64_t number, uint32_t session = kSession,
                                  std::vector<float> xyz = {}) {
  if (xyz.empty())
    for (std::size_t i = 0; i < kNames.size() * 3; ++i) xyz.push_back(float(number) + 0.25f * float(i));
  std::vector<uint8_t> p;
  REQUIRE(stream::encode_frame(session, number, double(number) / 60.0, xyz.data(), xyz.size() / 3, 0, p));
  return p;
}

uint32_t u32_at(const std::vector<uint8_t>& p, std::size_t at) {
  return uint32_t(p[at]) | (uint32_t(p[at + 1]) << 8) | (uint32_t(p[at + 2]) << 16) |
         (uint32_t(p[at + 3]) << 24);
}
void put_u32(std::vector<uint8_t>& p, std::size_t at, uint32_t v) {
  for (int i = 0; i < 4; ++i) p.at(at + std::size_t(i)) = uint8_t(v >> (8 * i));
}
void put_u16(std::vector<uint8_t>& p, std::size_t at, uint16_t v) {
  p.at(at) = uint8_t(v);
  p.at(at + 1) = uint8_t(v >> 8);
}
void put_f64(std::vector<uint8_t>& p, std::size_t at, double v) {
  uint64_t bits;
  std::memcpy(&bits, &v, 8);
  put_u32(p, at, uint32_t(bits));
  put_u32(p, at + 4, uint32_t(bits >> 32));
}
void reseal(std::vector<uint8_t>& p) { stream::reseal(p.data(), p.size()); }

DecodeStatus decode(const std::vector<uint8_t>& p) {
  stream::Packet packet;
  return stream::decode_packet(p.data(), p.size(), packet);
}

// A receiver bound (without a socket) to kNames, having accepted frame 0.
struct Bound {
  StreamReceiver receiver;
  Bound() {
    feed(names_packet());
    feed(frame_packet(0));
    REQUIRE(receiver.counters().accepted == 1);
  }
  void feed(const std::vector<uint8_t>& p) {
    receiver.process_datagram(p.data(), p.size(), StreamReceiver::Clock::now());
  }
  const StreamCounters& c() const { return receiver.counters(); }
};

}  // namespace

TEST_CASE("CRC-32 is zlib's") {
  const char* text = "123456789";
  CHECK(stream::crc32(text, 9) == 0xCBF43926u);
  CHECK(stream::crc32(text, 0) == 0u);
}

TEST_CASE("a FRAME packet is byte-exact as documented") {
  const float xyz[3] = {1.0f, -2.0f, kNaN};
  std::vector<uint8_t> p;
  REQUIRE(stream::encode_frame(0x04030201u, 0x1122334455667788ull, 0.5, xyz, 1, stream::kFrameCleaned, p));
  REQUIRE(p.size() == 56);
  CHECK(stream::frame_packet_size(1) == 56);
  const uint8_t head[] = {'R', 'F', 'S', 'T', 1, 0, 2, 0, 0x01, 0x02, 0x03, 0x04, 56, 0, 0, 0,
                          1,   0,   0,   0,   1, 0, 0, 0, 0x88, 0x77, 0x66, 0x55, 0x44, 0x33, 0x22, 0x11,
                          0,   0,   0,   0,   0, 0, 0xE0, 0x3F,                       // 0.5
                          0,   0,   0x80, 0x3F, 0, 0, 0, 0xC0, 0, 0, 0xC0, 0x7F};  // 1, -2, NaN
  REQUIRE(sizeof head == 52);
  CHECK(std::memcmp(p.data(), head, sizeof head) == 0);
  CHECK(u32_at(p, 52) == stream::crc32(p.data(), 52));
}

TEST_CASE("a NAMES packet is byte-exact as documented") {
  std::vector<uint8_t> p = names_packet(7, {"ab", "c"});
  REQUIRE(p.size() == 40 + 5 + 4);
  CHECK(std::memcmp(p.data(), "RFST\x01\x00\x01\x00\x07\x00\x00\x00", 12) == 0);
  CHECK(u32_at(p, 12) == 49);
  CHECK(u32_at(p, 16) == 2);
  CHECK(u32_at(p, 20) == 5);
  CHECK(std::memcmp(p.data() + 32, "mm\0\0\0\0\0\0", 8) == 0);
  CHECK(std::memcmp(p.data() + 40, "ab\0c\0", 5) == 0);
  CHECK(u32_at(p, 45) == stream::crc32(p.data(), 45));
}

TEST_CASE("the 41-marker AnimFace frame fits in one 1,400-byte datagram") {
  CHECK(stream::frame_packet_size(41) == 536);
  CHECK(stream::frame_packet_size(113) <= stream::kMtuPacketSize);
  CHECK(stream::frame_packet_size(114) > stream::kMtuPacketSize);
  CHECK(stream::frame_packet_size(stream::kMaxMarkers) <= stream::kMaxPacketSize);
  CHECK(stream::frame_packet_size(stream::kMaxMarkers + 1) == 0);
  CHECK(stream::frame_packet_size(0) == 0);
}

TEST_CASE("codec round trip: names, frame number, timestamp, flags and float bits") {
  std::vector<std::string> names;
  for (int i = 0; i < 41; ++i) names.push_back("Marker_" + std::to_string(i));
  std::vector<uint8_t> p;
  std::string error;
  REQUIRE(stream::encode_names(123u, names, 119.88, "cm", p, &error));
  stream::Packet packet;
  REQUIRE(stream::decode_packet(p.data(), p.size(), packet) == DecodeStatus::ok);
  REQUIRE(packet.type == stream::PacketType::names);
  CHECK(packet.names.session == 123u);
  CHECK(packet.names.marker_count == 41);
  CHECK(packet.names.rate_hz == 119.88);
  CHECK(std::string(packet.names.units) == "cm");
  std::vector<std::string_view> split;
  REQUIRE(packet.names.split_names(split) == DecodeStatus::ok);
  REQUIRE(split.size() == 41);
  for (std::size_t i = 0; i < 41; ++i) CHECK(split[i] == names[i]);

  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-1000.0f, 1000.0f);
  std::vector<float> xyz(41 * 3);
  for (float& v : xyz) v = u(rng);
  xyz[4] = kNaN;
  xyz[7] = -0.0f;
  xyz[8] = std::numeric_limits<float>::denorm_min();
  REQUIRE(stream::encode_frame(123u, 9'000'000'000ull, 1234.5678, xyz.data(), 41, 0, p));
  REQUIRE(stream::decode_packet(p.data(), p.size(), packet) == DecodeStatus::ok);
  REQUIRE(packet.type == stream::PacketType::frame);
  CHECK(packet.frame.session == 123u);
  CHECK(packet.frame.marker_count == 41);
  CHECK(packet.frame.frame_number == 9'000'000'000ull);
  CHECK(packet.frame.timestamp == 1234.5678);
  CHECK(packet.frame.flags == 0);
  std::vector<float> back(41 * 3);
  packet.frame.copy_markers(back.data());
  CHECK(std::memcmp(back.data(), xyz.data(), back.size() * sizeof(float)) == 0);  // bit for bit
}

TEST_CASE("encoding into a caller buffer never overruns it") {
  std::vector<uint8_t> buffer(536, 0xAB);
  const std::vector<float> xyz(41 * 3, 1.0f);
  CHECK(stream::encode_frame(1, 0, 0.0, xyz.data(), 41, 0, buffer.data(), 535) == 0);
  CHECK(stream::encode_frame(1, 0, 0.0, xyz.data(), 41, 0, buffer.data(), 536) == 536);
  std::string error;
  CHECK(stream::encode_names(1, kNames, 60.0, "mm", buffer.data(), 10, &error) == 0);
  CHECK(error.find("smaller than") != std::string::npos);
}

TEST_CASE("the encoder refuses names it cannot send, naming the culprit") {
  std::vector<uint8_t> p;
  std::string error;
  CHECK_FALSE(stream::encode_names(1, {}, 60.0, "mm", p, &error));
  CHECK(error == "no marker names");
  CHECK_FALSE(stream::encode_names(1, {"Chin", ""}, 60.0, "mm", p, &error));
  CHECK(error == "marker 1 has no name");
  CHECK_FALSE(stream::encode_names(1, {"Chin", "Nose", "Chin"}, 60.0, "mm", p, &error));
  CHECK(error == "marker name \"Chin\" appears twice");
  CHECK_FALSE(stream::encode_names(1, {std::string(256, 'x')}, 60.0, "mm", p, &error));
  CHECK(error.find("longer than 255 bytes") != std::string::npos);
  CHECK_FALSE(stream::encode_names(1, {std::string("a\0b", 3)}, 60.0, "mm", p, &error));
  CHECK(error.find("NUL") != std::string::npos);
  CHECK_FALSE(stream::encode_names(1, kNames, 60.0, "furlongs", p, &error));
  CHECK(error.find("longer than 7") != std::string::npos);
  CHECK_FALSE(stream::encode_names(1, kNames, std::nan(""), "mm", p, &error));
  CHECK(error == "rate nan Hz is not within 0 to 1000000");
  CHECK_FALSE(stream::encode_names(1, kNames, 2e6, "mm", p, &error));
  CHECK(error == "rate 2000000.000000 Hz is not within 0 to 1000000");
  CHECK(stream::encode_names(1, kNames, 1e6, "mm", p, &error));
  std::vector<std::string> many(stream::kMaxMarkers + 1);
  for (std::size_t i = 0; i < many.size(); ++i) many[i] = std::to_string(i);
  CHECK_FALSE(stream::encode_names(1, many, 60.0, "mm", p, &error));
  CHECK(error.find("at most 4096") != std::string::npos);
  std::vector<std::string> long_names(stream::kMaxMarkers);
  for (std::size_t i = 0; i < long_names.size(); ++i) long_names[i] = std::string(200, 'n') + std::to_string(i);
  CHECK_FALSE(stream::encode_names(1, long_names, 60.0, "mm", p, &error));
  CHECK(error.find("do not fit in one 65507-byte packet") != std::string::npos);
}

TEST_CASE("malformed packets: each decodes to its status and lands in its counter") {
  Bound b;
  const std::vector<uint8_t> good = frame_packet(1);
  REQUIRE(decode(good) == DecodeStatus::ok);

  SECTION("short header: magic but fewer than 16 bytes -> truncated") {
    for (std::size_t n = 4; n < 16; ++n) {
      const std::vector<uint8_t> p(good.begin(), good.begin() + long(n));
      CHECK(decode(p) == DecodeStatus::truncated);
      b.feed(p);
    }
    CHECK(b.c().truncated == 12);
    CHECK(b.c().malformed == 0);
  }
  SECTION("fewer than 4 bytes, or no magic -> malformed") {
    for (std::size_t n = 0; n < 4; ++n) {
      const std::vector<uint8_t> p(good.begin(), good.begin() + long(n));
      CHECK(decode(p) == DecodeStatus::not_stream);
      b.feed(p);
    }
    std::vector<uint8_t> p = good;
    p[3] = 'X';
    CHECK(decode(p) == DecodeStatus::not_stream);
    b.feed(p);
    CHECK(b.c().malformed == 5);
  }
  SECTION("bad version -> malformed") {
    for (uint16_t version : {uint16_t(0), uint16_t(2), uint16_t(0xFFFF)}) {
      std::vector<uint8_t> p = good;
      put_u16(p, 4, version);
      reseal(p);
      CHECK(decode(p) == DecodeStatus::bad_version);
      b.feed(p);
    }
    CHECK(b.c().malformed == 3);
  }
  SECTION("unknown packet type -> malformed") {
    std::vector<uint8_t> p = good;
    put_u16(p, 6, 3);
    reseal(p);
    CHECK(decode(p) == DecodeStatus::bad_type);
    b.feed(p);
    CHECK(b.c().malformed == 1);
  }
  SECTION("bad CRC: any single flipped bit -> bad_crc") {
    std::size_t flips = 0;
    for (std::size_t byte = 16; byte < good.size(); ++byte)
      for (int bit = 0; bit < 8; ++bit) {
        std::vector<uint8_t> p = good;
        p[byte] = uint8_t(p[byte] ^ (1u << bit));
        CHECK(decode(p) == DecodeStatus::bad_crc);
        b.feed(p);
        ++flips;
      }
    CHECK(b.c().bad_crc == flips);
    CHECK(b.c().accepted == 1);
  }
  SECTION("truncated frame: every cut from 16 bytes up -> truncated") {
    for (std::size_t n = 16; n < good.size(); ++n) {
      const std::vector<uint8_t> p(good.begin(), good.begin() + long(n));
      CHECK(decode(p) == DecodeStatus::truncated);
      b.feed(p);
    }
    CHECK(b.c().truncated == good.size() - 16);
  }
  SECTION("trailing bytes after packet_size -> malformed") {
    std::vector<uint8_t> p = good;
    p.push_back(0);
    CHECK(decode(p) == DecodeStatus::bad_size);
    b.feed(p);
    CHECK(b.c().malformed == 1);
  }
  SECTION("packet_size field impossible -> malformed") {
    for (uint32_t size : {0u, 19u, 65508u, 0xFFFFFFFFu}) {
      std::vector<uint8_t> p = good;
      put_u32(p, 12, size);
      CHECK(decode(p) == DecodeStatus::bad_size);
      b.feed(p);
    }
    CHECK(b.c().malformed == 4);
  }
  SECTION("marker count disagreeing with the packet size -> malformed") {
    std::vector<uint8_t> p = good;
    put_u32(p, 16, 2);
    reseal(p);
    CHECK(decode(p) == DecodeStatus::bad_count);
    b.feed(p);
    CHECK(b.c().malformed == 1);
  }
  SECTION("oversize or zero marker count -> malformed") {
    for (uint32_t count : {0u, 4097u, 0x15555556u /* 12 * count wraps 32 bits */, 0xFFFFFFFFu}) {
      std::vector<uint8_t> p = good;
      put_u32(p, 16, count);
      reseal(p);
      CHECK(decode(p) == DecodeStatus::bad_count);
      b.feed(p);
    }
    CHECK(b.c().malformed == 4);
  }
  SECTION("a well-formed frame with another marker count than the session's -> malformed") {
    const std::vector<uint8_t> p = frame_packet(1, kSession, std::vector<float>(4 * 3, 1.0f));
    CHECK(decode(p) == DecodeStatus::ok);
    b.feed(p);
    CHECK(b.c().malformed == 1);
    CHECK(b.c().accepted == 1);
  }
  SECTION("reserved flag bits -> malformed") {
    std::vector<uint8_t> p = good;
    put_u32(p, 20, 2);
    reseal(p);
    CHECK(decode(p) == DecodeStatus::bad_flags);
    b.feed(p);
    CHECK(b.c().malformed == 1);
  }
  SECTION("non-finite timestamp -> malformed") {
    for (double t : {std::nan(""), std::numeric_limits<double>::infinity()}) {
      std::vector<uint8_t> p = good;
      put_f64(p, 32, t);
      reseal(p);
      CHECK(decode(p) == DecodeStatus::bad_value);
      b.feed(p);
    }
    CHECK(b.c().malformed == 2);
  }
  SECTION("bad NAMES: count, block size, empty, unterminated, duplicate names, units, rate") {
    const std::vector<uint8_t> names = names_packet();  // "Chin\0Nose\0LipUpper\0"
    std::vector<std::vector<uint8_t>> bad;
    std::vector<DecodeStatus> expected;
    auto add = [&](std::vector<uint8_t> p, DecodeStatus s) {
      reseal(p);
      bad.push_back(p);
      expected.push_back(s);
    };
    std::vector<uint8_t> p = names;
    put_u32(p, 16, 4);  // 4 names announced, 3 present
    add(p, DecodeStatus::bad_names);
    p = names;
    put_u32(p, 16, 0);
    add(p, DecodeStatus::bad_count);
    p = names;
    put_u32(p, 16, 5000);
    add(p, DecodeStatus::bad_count);
    p = names;
    put_u32(p, 20, 3);  // names_size disagrees with packet_size
    add(p, DecodeStatus::bad_size);
    p = names;
    p[40 + 4] = 'X';  // "ChinXNose\0LipUpper\0": only 2 names
    add(p, DecodeStatus::bad_names);
    p = names;
    p[40] = 0;  // empty first name
    add(p, DecodeStatus::bad_names);
    p = names;
    p[p.size() - 5] = 'r';  // last name unterminated
    add(p, DecodeStatus::bad_names);
    p = names;
    std::memcpy(p.data() + 40 + 5, "Chin", 4);  // "Chin\0Chin\0LipUpper\0"
    add(p, DecodeStatus::ok);                    // decodes; split_names finds the duplicate
    p = names;
    std::memset(p.data() + 32, 'm', 8);
    add(p, DecodeStatus::bad_units);
    p = names;
    put_f64(p, 24, -60.0);
    add(p, DecodeStatus::bad_value);
    p = names;
    put_f64(p, 24, 1e300);  // finite, but no capture runs at 10^300 Hz
    add(p, DecodeStatus::bad_value);
    p = names;
    put_f64(p, 24, std::nan(""));
    add(p, DecodeStatus::bad_value);
    for (std::size_t i = 0; i < bad.size(); ++i) {
      INFO("case " << i);
      CHECK(decode(bad[i]) == expected[i]);
      b.feed(bad[i]);
    }
    CHECK(b.c().malformed == bad.size());
    CHECK(b.c().sessions == 1);  // none of them rebound the receiver
    CHECK(b.receiver.stream_marker_names() == kNames);
  }
  SECTION("NaN and infinite coordinates are kept, as missing markers") {
    const std::vector<uint8_t> p = frame_packet(1, kSession, {kNaN, 1, 2, kInf, -kInf, 3, 4, 5, 6});
    stream::Packet packet;
    REQUIRE(stream::decode_packet(p.data(), p.size(), packet) == DecodeStatus::ok);
    CHECK(std::isnan(packet.frame.coordinate(0)));
    CHECK(packet.frame.coordinate(3) == kInf);
    b.feed(p);
    REQUIRE(b.c().accepted == 2);
    const std::vector<float>& m = b.receiver.latest().markers;
    REQUIRE(m.size() == 9);
    CHECK(std::isnan(m[0]));
    CHECK(m[1] == 1.0f);
    CHECK(std::isnan(m[3]));
    CHECK(std::isnan(m[4]));
    CHECK(m[5] == 3.0f);
    CHECK(m[8] == 6.0f);
  }
  // Whatever the case, a good frame is still accepted afterwards.
  b.feed(frame_packet(50));
  CHECK(b.receiver.latest().frame_number == 50);
  const StreamCounters& c = b.c();
  CHECK(c.received == c.names + c.accepted + c.duplicates + c.reordered + c.malformed + c.truncated +
                          c.bad_crc + c.wrong_session);
}

TEST_CASE("random bytes and mutated packets never crash the decoder or the receiver") {
  StreamReceiver receiver;
  std::mt19937 rng(12345);
  const std::vector<uint8_t> names = names_packet();
  const std::vector<uint8_t> frame = frame_packet(3);
  std::vector<uint8_t> p;
  for (int i = 0; i < 20000; ++i) {
    const int kind = i % 3;
    if (kind == 0) {  // random length and bytes
      p.resize(std::uniform_int_distribution<std::size_t>(0, 700)(rng));
      for (uint8_t& v : p) v = uint8_t(rng());
    } else {  // a real packet with a few random bytes changed, resealed half the time
      p = kind == 1 ? names : frame;
      const int edits = std::uniform_int_distribution<int>(1, 4)(rng);
      for (int e = 0; e < edits; ++e) p[std::uniform_int_distribution<std::size_t>(0, p.size() - 1)(rng)] = uint8_t(rng());
      if (rng() & 1u) reseal(p);
      if (rng() % 8 == 0) p.resize(std::uniform_int_distribution<std::size_t>(0, p.size())(rng));
    }
    stream::Packet packet;
    const DecodeStatus s = stream::decode_packet(p.data(), p.size(), packet);
    if (s == DecodeStatus::ok && packet.type == stream::PacketType::names) {
      std::vector<std::string_view> split;
      (void)packet.names.split_names(split);
    }
    receiver.process_datagram(p.data(), p.size(), StreamReceiver::Clock::now());
  }
  const StreamCounters& c = receiver.counters();
  CHECK(c.received == 20000);
  CHECK(c.received == c.names + c.accepted + c.duplicates + c.reordered + c.malformed + c.truncated +
                          c.bad_crc + c.wrong_session);
  for (float v : receiver.latest().markers) CHECK((std::isnan(v) || std::isfinite(v)));
}
