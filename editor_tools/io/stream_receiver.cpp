// UDP transport of the live marker stream: receiver (bookkeeping per docs/stream.md) and sender.
#include "stream_receiver.h"

#include <arpa/inet.h>
#include <netinet/in.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <unordered_map>

#include "romface/romface.h"

namespace romface::tools {
namespace {

static_assert(stream::kFrameCleaned == ROMFACE_FRAME_CLEANED, "FRAME flag bit 0 is the runtime's");

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr std::size_t kReceiveBufferSize = 65536;  // > the largest UDP payload over IPv4

}  // namespace

std::string StreamAddress::to_string() const {
  char text[32];
  std::snprintf(text, sizeof text, "%u.%u.%u.%u:%u", (ipv4 >> 24) & 0xFFu, (ipv4 >> 16) & 0xFFu,
                (ipv4 >> 8) & 0xFFu, ipv4 & 0xFFu, unsigned(port));
  return text;
}

bool parse_stream_address(std::string_view text, bool allow_port_zero, StreamAddress& out,
                          std::string& error) {
  const std::size_t colon = text.rfind(':');
  if (colon == std::string_view::npos || colon == 0 || colon + 1 == text.size()) {
    error = "\"" + std::string(text) + "\" is not HOST:PORT (e.g. 127.0.0.1:9763)";
    return false;
  }
  const std::string host(text.substr(0, colon));
  const std::string_view port_text = text.substr(colon + 1);
  in_addr addr{};
  if (host == "localhost") {
    addr.s_addr = htonl(INADDR_LOOPBACK);
  } else if (inet_pton(AF_INET, host.c_str(), &addr) != 1) {
    error = "\"" + host + "\" is not an IPv4 address (use dotted form, e.g. 127.0.0.1; names are " +
            "not looked up)";
    return false;
  }
  unsigned port = 0;
  const auto [end, ec] =
      std::from_chars(port_text.data(), port_text.data() + port_text.size(), port);
  if (ec != std::errc() || end != port_text.data() + port_text.size() || port > 65535 ||
      (port == 0 && !allow_port_zero)) {
    error = "port \"" + std::string(port_text) + "\" is not a number in " +
            (allow_port_zero ? "0" : "1") + "..65535";
    return false;
  }
  out.ipv4 = ntohl(addr.s_addr);
  out.port = uint16_t(port);
  return true;
}

// ---- receiver --------------------------------------------------------------------------------

StreamReceiver::StreamReceiver() = default;
StreamReceiver::~StreamReceiver() { close(); }

bool StreamReceiver::open(std::string_view address, std::string& error) {
  close();
  StreamAddress at;
  if (!parse_stream_address(address, true, at, error)) return false;
  if (!socket_.open(at.ipv4, at.port, false, error)) return false;
  bound_.ipv4 = socket_.address();
  bound_.port = socket_.port();
  buffer_.assign(kReceiveBufferSize, 0);
  counters_ = StreamCounters{};
  has_session_ = false;
  has_frame_ = false;
  has_last_number_ = false;
  stream_names_.clear();
  names_block_.clear();
  rebuild_remap();
  return true;
}

void StreamReceiver::close() {
  socket_.close();
  bound_ = StreamAddress{};
}

void StreamReceiver::set_marker_order(std::vector<std::string> names) {
  if (names == order_) return;
  order_ = std::move(names);
  has_frame_ = false;
  rebuild_remap();
}

std::size_t StreamReceiver::poll(std::size_t max_datagrams) {
  if (!socket_.is_open()) return 0;
  const uint64_t accepted_before = counters_.accepted;
  for (std::size_t n = 0; n < max_datagrams; ++n) {
    uint32_t from = 0;
    uint16_t port = 0;
    const long got = socket_.receive(buffer_.data(), buffer_.size(), from, port);
    if (got < 0) break;  // drained (or an error: try again next frame)
    const Clock::time_point arrival = Clock::now();
    // A datagram cut to the buffer keeps its real length in `got`: it fails the size checks.
    const std::size_t size = std::min(std::size_t(got), buffer_.size());
    process_datagram(buffer_.data(), size, arrival);
  }
  return std::size_t(counters_.accepted - accepted_before);
}

void StreamReceiver::process_datagram(const void* data, std::size_t size,
                                      Clock::time_point arrival) {
  ++counters_.received;
  stream::Packet packet;
  const stream::DecodeStatus status = stream::decode_packet(data, size, packet);
  switch (stream::failure_class(status)) {
    case stream::FailureClass::truncated:
      ++counters_.truncated;
      return;
    case stream::FailureClass::bad_crc:
      ++counters_.bad_crc;
      return;
    case stream::FailureClass::malformed:
      ++counters_.malformed;
      return;
    case stream::FailureClass::none:
      break;
  }
  if (packet.type == stream::PacketType::names) {
    const stream::NamesView& names = packet.names;
    if (has_session_ && names.session == session_ &&
        std::string_view(names.names, names.names_size) == names_block_) {
      ++counters_.names;  // the periodic repeat
      return;
    }
    if (names.split_names(scratch_names_) != stream::DecodeStatus::ok) {
      ++counters_.malformed;
      return;
    }
    ++counters_.names;
    ++counters_.sessions;
    bind_session(names);
    return;
  }
  const stream::FrameView& frame = packet.frame;
  if (!has_session_ || frame.session != session_) {
    ++counters_.wrong_session;
    return;
  }
  if (frame.marker_count != stream_names_.size()) {
    ++counters_.malformed;
    return;
  }
  if (has_last_number_ && frame.frame_number == last_number_) {
    ++counters_.duplicates;
    return;
  }
  if (has_last_number_ && frame.frame_number < last_number_) {
    ++counters_.reordered;
    return;
  }
  if (has_last_number_) counters_.dropped += frame.frame_number - last_number_ - 1;
  accept_frame(frame, arrival);
}

void StreamReceiver::bind_session(const stream::NamesView& names) {
  has_session_ = true;
  session_ = names.session;
  names_block_.assign(names.names, names.names_size);
  stream_names_.assign(scratch_names_.begin(), scratch_names_.end());
  stream_rate_hz_ = names.rate_hz;
  stream_units_ = names.units;
  has_frame_ = false;
  has_last_number_ = false;
  rebuild_remap();
}

void StreamReceiver::rebuild_remap() {
  remap_.clear();
  matched_ = 0;
  if (order_.empty()) {
    for (std::size_t m = 0; m < stream_names_.size(); ++m) remap_.push_back(int32_t(m));
    matched_ = stream_names_.size();
  } else {
    std::unordered_map<std::string_view, int32_t> index;
    for (std::size_t m = 0; m < stream_names_.size(); ++m)
      index.emplace(stream_names_[m], int32_t(m));
    for (const std::string& name : order_) {
      const auto found = index.find(name);
      remap_.push_back(found == index.end() ? -1 : found->second);
      if (found != index.end()) ++matched_;
    }
  }
  latest_.markers.assign(remap_.size() * 3, kNaN);
  missing_.assign(remap_.size() * 3, kNaN);
}

bool StreamReceiver::wait_readable(double timeout_seconds) const {
  const double milliseconds = std::ceil(std::clamp(timeout_seconds, 0.0, 3600.0) * 1e3);
  return socket_.wait_readable(static_cast<int>(milliseconds));
}

void StreamReceiver::accept_frame(const stream::FrameView& frame, Clock::time_point arrival) {
  ++counters_.accepted;
  has_last_number_ = true;
  last_number_ = frame.frame_number;
  has_frame_ = true;
  latest_.frame_number = frame.frame_number;
  latest_.timestamp = frame.timestamp;
  latest_.flags = frame.flags;
  latest_.arrival = arrival;
  latest_.sequence = counters_.accepted;
  latest_.occluded = 0;
  float* out = latest_.markers.data();
  for (std::size_t slot = 0; slot < remap_.size(); ++slot, out += 3) {
    const int32_t m = remap_[slot];
    bool missing = false;
    for (std::size_t k = 0; k < 3; ++k) {
      const float v = m < 0 ? kNaN : frame.coordinate(3 * std::size_t(m) + k);
      out[k] = std::isfinite(v) ? v : kNaN;
      missing = missing || !std::isfinite(v);
    }
    if (m >= 0 && missing) ++latest_.occluded;
  }
  counters_.occluded += latest_.occluded;
}

double StreamReceiver::stale_seconds() const {
  if (stale_override_ >= 0.0) return stale_override_;
  const double periods = stream_rate_hz_ > 0.0 ? 3.0 / stream_rate_hz_ : 0.0;
  return std::max(0.1, periods);
}

double StreamReceiver::seconds_since_frame(Clock::time_point now) const {
  if (!has_frame_) return std::numeric_limits<double>::infinity();
  return std::chrono::duration<double>(now - latest_.arrival).count();
}

bool StreamReceiver::is_stale(Clock::time_point now) const {
  return seconds_since_frame(now) >= stale_seconds();
}

const float* StreamReceiver::markers_for_solve(Clock::time_point now) const {
  return is_stale(now) ? missing_.data() : latest_.markers.data();
}

std::string StreamReceiver::status_line(Clock::time_point now) const {
  const StreamCounters& c = counters_;
  const auto number = [](uint64_t v) { return std::to_string(static_cast<unsigned long long>(v)); };
  std::string text = "udp " + (is_open() ? address() : std::string("(closed)"));
  if (!has_session_) {
    text += "  waiting for NAMES";
  } else {
    text += "  " + std::to_string(matched_) + "/" +
            std::to_string(order_.empty() ? stream_names_.size() : order_.size()) + " markers";
    if (has_frame_) text += "  frame " + number(latest_.frame_number);
    if (stream_rate_hz_ > 0.0) text += "  " + std::to_string(std::lround(stream_rate_hz_)) + " Hz";
  }
  text += "  received " + number(c.received) + " accepted " + number(c.accepted) + " dup " +
          number(c.duplicates) + " reord " + number(c.reordered) + " lost " + number(c.dropped) +
          " bad " + number(c.malformed) + "/" + number(c.truncated) + "/" + number(c.bad_crc) +
          "/" + number(c.wrong_session);
  if (has_frame_ && is_stale(now)) {
    char stalled[48];
    std::snprintf(stalled, sizeof stalled, "  STALLED %.1f s", seconds_since_frame(now));
    text += stalled;
  }
  return text;
}

// ---- sender ----------------------------------------------------------------------------------

StreamSender::~StreamSender() { close(); }

bool StreamSender::open(const StreamAddress& to, std::string& error) {
  close();
  // Any local port: the kernel would pick one at the first send anyway.
  if (!socket_.open(0, 0, false, error)) return false;
  to_ = to;
  return true;
}

void StreamSender::close() { socket_.close(); }

bool StreamSender::send(const void* data, std::size_t size, std::string& error) {
  if (!socket_.is_open()) {
    error = "the sender is not open";
    return false;
  }
  return socket_.send_to(to_.ipv4, to_.port, data, size, error);
}

}  // namespace romface::tools
