// TCP client (with connect, read and write deadlines) and a listener for
// emulators. Used for the ATI Net F/T READCALINFO command (port 49151) and
// its HTTP configuration page (port 80).
//
// Codes: kDeadlineExceeded when the peer did not answer in time,
// kUnavailable when the connection was refused or closed by the peer,
// kInvalidArgument for a bad address.
#pragma once

#include <chrono>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include "drivers/io/net/udp_socket.h"
#include "drivers/io/unique_fd.h"
#include "lib/common/status.h"

namespace samara::io {

class TcpConnection {
 public:
  /// Connects to host:port, giving up after `timeout`.
  static Result<TcpConnection> Connect(std::string_view host, uint16_t port,
                                       std::chrono::microseconds timeout);

  TcpConnection() = default;
  TcpConnection(TcpConnection&&) = default;
  TcpConnection& operator=(TcpConnection&&) = default;

  /// Writes every byte or fails.
  Status WriteAll(std::span<const uint8_t> data, std::chrono::microseconds timeout);
  Status WriteAll(std::string_view data, std::chrono::microseconds timeout);
  /// Reads what is available (at least one byte) within `timeout`;
  /// kUnavailable when the peer has closed the connection.
  Result<size_t> ReadSome(std::span<uint8_t> buffer, std::chrono::microseconds timeout);
  /// Reads exactly buffer.size() bytes within `timeout` (one deadline for all).
  Status ReadExact(std::span<uint8_t> buffer, std::chrono::microseconds timeout);
  /// Reads until the peer closes (HTTP/1.0 style), at most `max_bytes`
  /// (kOutOfRange beyond), all within `timeout`.
  Result<std::string> ReadToEnd(std::chrono::microseconds timeout, size_t max_bytes = 1 << 20);
  /// Half-closes the sending side (the peer reads end-of-stream).
  void ShutdownWrite();

  int fd() const { return fd_.get(); }
  bool is_open() const { return fd_.valid(); }
  void Close() { fd_.Reset(); }
  const std::string& peer() const { return peer_; }

 private:
  friend class TcpListener;
  TcpConnection(UniqueFd fd, std::string peer) : fd_(std::move(fd)), peer_(std::move(peer)) {}
  UniqueFd fd_;
  std::string peer_;
};

/// A listening socket, for emulators (bind 127.0.0.1 port 0 in tests).
class TcpListener {
 public:
  static Result<TcpListener> Listen(std::string_view host, uint16_t port, int backlog = 8);
  TcpListener() = default;
  TcpListener(TcpListener&&) = default;
  TcpListener& operator=(TcpListener&&) = default;

  /// Waits up to `timeout` for one connection.
  Result<TcpConnection> Accept(std::chrono::microseconds timeout);
  uint16_t local_port() const { return local_port_; }
  int fd() const { return fd_.get(); }
  void Close() { fd_.Reset(); }

 private:
  UniqueFd fd_;
  uint16_t local_port_ = 0;
};

/// One HTTP/1.0 GET over TcpConnection; returns the body of a 200 reply.
/// kNotFound for 404, kUnavailable for other statuses or a closed socket,
/// kDataLoss for a reply that is not HTTP.
Result<std::string> HttpGet(std::string_view host, uint16_t port, std::string_view path,
                            std::chrono::microseconds timeout);

}  // namespace samara::io
