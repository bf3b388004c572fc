// UDP datagram socket with deadline-bounded receive, for streaming
// instruments (ATI Net F/T RDT) and their emulators.
//
// Every call returns a Status with a specific code: kDeadlineExceeded when
// nothing arrived in time, kUnavailable when the peer is gone (ICMP port
// unreachable on a connected socket) or the socket failed, kInvalidArgument
// for a bad address.
#pragma once

#include <chrono>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "drivers/io/unique_fd.h"
#include "lib/common/status.h"

namespace samara::io {

/// An IPv4 endpoint, host as a dotted quad or a resolvable name.
struct Endpoint {
  std::string host;
  uint16_t port = 0;
  std::string ToString() const;
};

/// Parses "HOST[:PORT]"; `default_port` when no port is given.
Result<Endpoint> ParseHostPort(std::string_view text, uint16_t default_port);

class UdpSocket {
 public:
  /// Opens a socket bound to host:port (port 0 = an ephemeral port; read it
  /// back with local_port()). host "0.0.0.0" binds every interface.
  static Result<UdpSocket> Bind(std::string_view host, uint16_t port);

  UdpSocket() = default;
  UdpSocket(UdpSocket&&) = default;
  UdpSocket& operator=(UdpSocket&&) = default;

  /// Fixes the peer: Send() goes there and only its datagrams are received.
  Status Connect(std::string_view host, uint16_t port);
  /// Sends one datagram to the connected peer.
  Status Send(std::span<const uint8_t> datagram);
  Status SendTo(std::span<const uint8_t> datagram, const Endpoint& to);

  /// Waits up to `timeout` for one datagram and copies it into `buffer`
  /// (truncated to its size: pass a buffer larger than any expected
  /// datagram; the returned length is the datagram's true length, so
  /// truncation is detectable). `from`, when given, receives the sender.
  Result<size_t> Receive(std::span<uint8_t> buffer, std::chrono::microseconds timeout,
                         Endpoint* from = nullptr);

  /// Appends every datagram already queued in the kernel, without waiting
  /// (each at most `max_datagram_bytes`). Returns how many were read.
  /// Reading everything pending is how a client keeps up with a 7 kHz stream
  /// instead of lagging seconds behind in the kernel buffer.
  Result<size_t> DrainPending(std::vector<std::vector<uint8_t>>* out,
                              size_t max_datagram_bytes = 65536);

  /// SO_RCVBUF. The kernel doubles the request and caps it at
  /// net.core.rmem_max; ReceiveBufferSize() reports what was granted.
  Status SetReceiveBufferSize(int bytes);
  Result<int> ReceiveBufferSize() const;

  uint16_t local_port() const { return local_port_; }
  int fd() const { return fd_.get(); }
  bool is_open() const { return fd_.valid(); }
  void Close() { fd_.Reset(); }

 private:
  UniqueFd fd_;
  uint16_t local_port_ = 0;
};

}  // namespace samara::io
