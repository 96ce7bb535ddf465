// UDP transport of the live marker stream: receiver (bookkeeping per docs/stream.md) and sender.
#include "stream_receiver.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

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

std::string os_reason() { return std::strerror(errno); }

sockaddr_in to_sockaddr(const StreamAddress& a) {
  sockaddr_in sa{};
  sa.sin_family = AF_INET;
  sa.sin_port = htons(a.port);
  sa.sin_addr.s_addr = htonl(a.ipv4);
  return sa;
}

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
  const auto [end, ec] = std::from_chars(port_text.data(), port_text.data() + port_text.size(), port);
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
  const int s = ::socket(AF_INET, SOCK_DGRAM, 0);
  if (s < 0) {
    error = "cannot create a UDP socket: " + os_reason();
    return false;
  }
  const int flags = fcntl(s, F_GETFL, 0);
  if (flags < 0 || fcntl(s, F_SETFL, flags | O_NONBLOCK) < 0) {
    error = "cannot make the UDP socket non-blocking: " + os_reason();
    ::close(s);
    return false;
  }
  // A deeper queue rides out a slow rendered frame; the kernel may cap it (rmem_max).
  const int wanted = 1 << 20;
  (void)setsockopt(s, SOL_SOCKET, SO_RCVBUF, &wanted, sizeof wanted);
  const sockaddr_in sa = to_sockaddr(at);
  if (::bind(s, reinterpret_cast<const sockaddr*>(&sa), sizeof sa) != 0) {
    error = "cannot listen on " + at.to_string() + ": " + os_reason();
    ::close(s);
    return false;
  }
  sockaddr_in bound{};
  socklen_t length = sizeof bound;
  if (getsockname(s, reinterpret_cast<sockaddr*>(&bound), &length) != 0) {
    error = "cannot read the bound address of " + at.to_string() + ": " + os_reason();
    ::close(s);
    return false;
  }
  socket_ = s;
  bound_.ipv4 = ntohl(bound.sin_addr.s_addr);
  bound_.port = ntohs(bound.sin_port);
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
  if (socket_ >= 0) ::close(socket_);
  socket_ = -1;
  bound_ = StreamAddress{};
}

void StreamReceiver::set_marker_order(std::vector<std::string> names) {
  if (names == order_) return;
  order_ = std::move(names);
  has_frame_ = false;
  rebuild_remap();
}

std::size_t StreamReceiver::poll(std::size_t max_datagrams) {
  if (socket_ < 0) return 0;
  const uint64_t accepted_before = counters_.accepted;
  for (std::size_t n = 0; n < max_datagrams; ++n) {
    int flags = MSG_DONTWAIT;
#ifdef MSG_TRUNC
    flags |= MSG_TRUNC;  // Linux: return the datagram's real length even if it was cut
#endif
    const ssize_t got = ::recv(socket_, buffer_.data(), buffer_.size(), flags);
    if (got < 0) {
      if (errno == EINTR) continue;
      break;  // EAGAIN/EWOULDBLOCK: drained; anything else: try again next frame
    }
    const Clock::time_point arrival = Clock::now();
    const std::size_t size = std::min(std::size_t(got), buffer_.size());
    process_datagram(buffer_.data(), size, arrival);
  }
  return std::size_t(counters_.accepted - accepted_before);
}

void StreamReceiver::process_datagram(const void* data, std::size_t size, Clock::time_point arrival) {
  ++counters_.received;
  stream::Packet packet;
  const stream::DecodeStatus status = stream::decode_packet(data, size, packet);
  switch (stream::failure_class(status)) {
    case stream::FailureClass::truncated: ++counters_.truncated; return;
    case stream::FailureClass::bad_crc: ++counters_.bad_crc; return;
    case stream::FailureClass::malformed: ++counters_.malformed; return;
    case stream::FailureClass::none: break;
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
    for (std::size_t m = 0; m < stream_names_.size(); ++m) index.emplace(stream_names_[m], int32_t(m));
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
  if (socket_ < 0) return false;
  pollfd waiting{};
  waiting.fd = socket_;
  waiting.events = POLLIN;
  const double milliseconds = std::ceil(std::clamp(timeout_seconds, 0.0, 3600.0) * 1e3);
  for (;;) {
    const int ready = ::poll(&waiting, 1, static_cast<int>(milliseconds));
    if (ready < 0 && errno == EINTR) continue;  // a signal: waiting a little longer is harmless
    return ready > 0 && (waiting.revents & POLLIN) != 0;
  }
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
          " bad " + number(c.malformed) + "/" + number(c.truncated) + "/" + number(c.bad_crc) + "/" +
          number(c.wrong_session);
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
  const int s = ::socket(AF_INET, SOCK_DGRAM, 0);
  if (s < 0) {
    error = "cannot create a UDP socket: " + os_reason();
    return false;
  }
  socket_ = s;
  to_ = to;
  return true;
}

void StreamSender::close() {
  if (socket_ >= 0) ::close(socket_);
  socket_ = -1;
}

bool StreamSender::send(const void* data, std::size_t size, std::string& error) {
  if (socket_ < 0) {
    error = "the sender is not open";
    return false;
  }
  const sockaddr_in sa = to_sockaddr(to_);
  for (;;) {
    const ssize_t sent =
        ::sendto(socket_, data, size, 0, reinterpret_cast<const sockaddr*>(&sa), sizeof sa);
    if (sent == ssize_t(size)) return true;
    if (sent < 0 && errno == EINTR) continue;
    if (sent < 0 && errno == ECONNREFUSED) return true;
    error = "cannot send " + std::to_string(size) + " bytes to " + to_.to_string() + ": " +
            (sent < 0 ? os_reason() : "short send");
    return false;
  }
}

}  // namespace romface::tools
