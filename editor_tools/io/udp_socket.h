// A non-blocking IPv4 UDP socket (POSIX): the transport under the NatNet client and server.
// Addresses are host byte order IPv4 numbers; nothing here looks names up.
//
//   UdpSocket s;
//   std::string error;
//   if (!s.open(0x7F000001, 0, false, error)) ...    // 127.0.0.1, any free port
//   s.send_to(0x7F000001, 1510, bytes, size, error);
//   uint32_t from = 0; uint16_t port = 0;
//   const long n = s.receive(buffer, sizeof buffer, from, port);  // -1: nothing pending
//
// Not thread-safe (one owner); move-only; the destructor closes.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace romface::tools {

class UdpSocket {
 public:
  UdpSocket() = default;
  ~UdpSocket() { close(); }
  UdpSocket(const UdpSocket&) = delete;
  UdpSocket& operator=(const UdpSocket&) = delete;
  UdpSocket(UdpSocket&& other) noexcept;
  UdpSocket& operator=(UdpSocket&& other) noexcept;

  // Creates the socket and binds it to ipv4:port (port 0: any free port; see port()).
  // reuse_address sets SO_REUSEADDR first (several multicast listeners on one port). Returns
  // false with the OS reason and the address in `error`.
  bool open(uint32_t ipv4, uint16_t port, bool reuse_address, std::string& error);
  void close();
  bool is_open() const { return fd_ >= 0; }
  int fd() const { return fd_; }
  uint32_t address() const { return address_; }
  uint16_t port() const { return port_; }

  // IP_ADD_MEMBERSHIP of `group` on the interface with address `interface_ipv4` (0: the
  // default interface).
  bool join_multicast(uint32_t group, uint32_t interface_ipv4, std::string& error);
  // Outgoing multicast: interface, TTL, and whether this host's sockets hear it.
  bool set_multicast_sending(uint32_t interface_ipv4, int ttl, bool loop, std::string& error);

  // One datagram; false with the OS reason (ECONNREFUSED, which a loopback send may report
  // when nobody listens, is not a failure).
  bool send_to(uint32_t ipv4, uint16_t port, const void* data, std::size_t size,
               std::string& error);
  // One pending datagram into `buffer`: its size (a datagram longer than `capacity` is cut to
  // it and reported with its true size when the OS says so), or -1 when none is pending.
  long receive(void* buffer, std::size_t capacity, uint32_t& from_ipv4, uint16_t& from_port);
  // Waits until a datagram is pending or `timeout_ms` passed; true when one is.
  bool wait_readable(int timeout_ms) const;

 private:
  int fd_ = -1;
  uint32_t address_ = 0;
  uint16_t port_ = 0;
};

// "A.B.C.D" or "localhost" -> host-order IPv4; false for anything else (names are not looked
// up).
bool parse_ipv4(const std::string& text, uint32_t& out);
std::string ipv4_to_string(uint32_t ipv4);
// "HOST" or "HOST:PORT" (default_port when none is given). Error names the culprit.
bool parse_host_port(const std::string& text, uint16_t default_port, uint32_t& ipv4, uint16_t& port,
                     std::string& error);
inline bool is_loopback(uint32_t ipv4) { return (ipv4 >> 24) == 127; }
inline bool is_multicast(uint32_t ipv4) { return (ipv4 >> 28) == 0xE; }

}  // namespace romface::tools
