#include "udp_socket.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cstring>

namespace romface::tools {
namespace {

sockaddr_in to_sockaddr(uint32_t ipv4, uint16_t port) {
  sockaddr_in sa{};
  sa.sin_family = AF_INET;
  sa.sin_port = htons(port);
  sa.sin_addr.s_addr = htonl(ipv4);
  return sa;
}

std::string os_reason() { return std::strerror(errno); }

}  // namespace

UdpSocket::UdpSocket(UdpSocket&& other) noexcept
    : fd_(other.fd_), address_(other.address_), port_(other.port_) {
  other.fd_ = -1;
}

UdpSocket& UdpSocket::operator=(UdpSocket&& other) noexcept {
  if (this != &other) {
    close();
    fd_ = other.fd_;
    address_ = other.address_;
    port_ = other.port_;
    other.fd_ = -1;
  }
  return *this;
}

bool UdpSocket::open(uint32_t ipv4, uint16_t port, bool reuse_address, std::string& error) {
  close();
  const std::string where = ipv4_to_string(ipv4) + ":" + std::to_string(port);
  const int s = ::socket(AF_INET, SOCK_DGRAM, 0);
  if (s < 0) {
    error = "cannot create a UDP socket: " + os_reason();
    return false;
  }
  const int flags = fcntl(s, F_GETFL, 0);
  if (flags < 0 || fcntl(s, F_SETFL, flags | O_NONBLOCK) < 0) {
    error = "cannot make the UDP socket for " + where + " non-blocking: " + os_reason();
    ::close(s);
    return false;
  }
  if (reuse_address) {
    const int one = 1;
    (void)setsockopt(s, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  }
  const int wanted = 1 << 20;  // rides out a slow frame of the host; the kernel may cap it
  (void)setsockopt(s, SOL_SOCKET, SO_RCVBUF, &wanted, sizeof wanted);
  const sockaddr_in sa = to_sockaddr(ipv4, port);
  if (::bind(s, reinterpret_cast<const sockaddr*>(&sa), sizeof sa) != 0) {
    error = "cannot listen on " + where + ": " + os_reason();
    ::close(s);
    return false;
  }
  sockaddr_in bound{};
  socklen_t length = sizeof bound;
  if (getsockname(s, reinterpret_cast<sockaddr*>(&bound), &length) != 0) {
    error = "cannot read the bound address of " + where + ": " + os_reason();
    ::close(s);
    return false;
  }
  fd_ = s;
  address_ = ntohl(bound.sin_addr.s_addr);
  port_ = ntohs(bound.sin_port);
  return true;
}

void UdpSocket::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  address_ = 0;
  port_ = 0;
}

bool UdpSocket::join_multicast(uint32_t group, uint32_t interface_ipv4, std::string& error) {
  ip_mreq request{};
  request.imr_multiaddr.s_addr = htonl(group);
  request.imr_interface.s_addr = htonl(interface_ipv4);
  if (setsockopt(fd_, IPPROTO_IP, IP_ADD_MEMBERSHIP, &request, sizeof request) != 0) {
    error = "cannot join the multicast group " + ipv4_to_string(group) + " on the interface " +
            ipv4_to_string(interface_ipv4) + ": " + os_reason();
    return false;
  }
  return true;
}

bool UdpSocket::set_multicast_sending(uint32_t interface_ipv4, int ttl, bool loop,
                                      std::string& error) {
  in_addr iface{};
  iface.s_addr = htonl(interface_ipv4);
  const unsigned char ttl_byte = static_cast<unsigned char>(ttl);
  const unsigned char loop_byte = loop ? 1 : 0;
  if (setsockopt(fd_, IPPROTO_IP, IP_MULTICAST_IF, &iface, sizeof iface) != 0 ||
      setsockopt(fd_, IPPROTO_IP, IP_MULTICAST_TTL, &ttl_byte, sizeof ttl_byte) != 0 ||
      setsockopt(fd_, IPPROTO_IP, IP_MULTICAST_LOOP, &loop_byte, sizeof loop_byte) != 0) {
    error = "cannot send multicast on the interface " + ipv4_to_string(interface_ipv4) + ": " +
            os_reason();
    return false;
  }
  return true;
}

bool UdpSocket::send_to(uint32_t ipv4, uint16_t port, const void* data, std::size_t size,
                        std::string& error) {
  const sockaddr_in sa = to_sockaddr(ipv4, port);
  const ssize_t sent =
      ::sendto(fd_, data, size, 0, reinterpret_cast<const sockaddr*>(&sa), sizeof sa);
  if (sent < 0) {
    if (errno == ECONNREFUSED) return true;
    error =
        "cannot send to " + ipv4_to_string(ipv4) + ":" + std::to_string(port) + ": " + os_reason();
    return false;
  }
  return true;
}

long UdpSocket::receive(void* buffer, std::size_t capacity, uint32_t& from_ipv4,
                        uint16_t& from_port) {
  if (fd_ < 0) return -1;
  for (;;) {
    sockaddr_in from{};
    socklen_t length = sizeof from;
    const ssize_t n =
        ::recvfrom(fd_, buffer, capacity, MSG_TRUNC, reinterpret_cast<sockaddr*>(&from), &length);
    if (n < 0) {
      if (errno == EINTR) continue;
      return -1;  // EAGAIN (nothing pending), or ECONNREFUSED from an earlier send: try later
    }
    from_ipv4 = ntohl(from.sin_addr.s_addr);
    from_port = ntohs(from.sin_port);
    return long(n);
  }
}

bool UdpSocket::wait_readable(int timeout_ms) const {
  if (fd_ < 0) return false;
  pollfd p{fd_, POLLIN, 0};
  for (;;) {
    const int ready = ::poll(&p, 1, timeout_ms);
    if (ready < 0 && errno == EINTR) continue;  // a signal: waiting a little longer is harmless
    return ready > 0 && (p.revents & POLLIN) != 0;
  }
}

bool parse_ipv4(const std::string& text, uint32_t& out) {
  if (text == "localhost") {
    out = INADDR_LOOPBACK;
    return true;
  }
  in_addr addr{};
  if (inet_pton(AF_INET, text.c_str(), &addr) != 1) return false;
  out = ntohl(addr.s_addr);
  return true;
}

std::string ipv4_to_string(uint32_t ipv4) {
  return std::to_string((ipv4 >> 24) & 0xFFu) + "." + std::to_string((ipv4 >> 16) & 0xFFu) + "." +
         std::to_string((ipv4 >> 8) & 0xFFu) + "." + std::to_string(ipv4 & 0xFFu);
}

bool parse_host_port(const std::string& text, uint16_t default_port, uint32_t& ipv4, uint16_t& port,
                     std::string& error) {
  const std::size_t colon = text.rfind(':');
  const std::string host = colon == std::string::npos ? text : text.substr(0, colon);
  if (!parse_ipv4(host, ipv4)) {
    error = "\"" + host + "\" is not an IPv4 address (use dotted form, e.g. 192.168.1.20; names " +
            "are not looked up)";
    return false;
  }
  port = default_port;
  if (colon == std::string::npos) return true;
  const std::string port_text = text.substr(colon + 1);
  unsigned value = 0;
  const auto [end, ec] =
      std::from_chars(port_text.data(), port_text.data() + port_text.size(), value);
  if (port_text.empty() || ec != std::errc() || end != port_text.data() + port_text.size() ||
      value == 0 || value > 65535) {
    error = "port \"" + port_text + "\" in \"" + text + "\" is not a number in 1..65535";
    return false;
  }
  port = uint16_t(value);
  return true;
}

}  // namespace romface::tools
