#include "drivers/io/net/udp_socket.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>

#include <fmt/format.h>

#include "drivers/io/net/socket_address.h"

namespace samara::io {
namespace {

// Errors a connected UDP socket reports when the peer's port is closed
// (an ICMP unreachable arrived) or the network is gone.
bool IsPeerGone(int err) {
  return err == ECONNREFUSED || err == EHOSTUNREACH || err == ENETUNREACH || err == EHOSTDOWN;
}

}  // namespace

std::string Endpoint::ToString() const { return fmt::format("{}:{}", host, port); }

Result<Endpoint> ParseHostPort(std::string_view text, uint16_t default_port) {
  Endpoint ep;
  ep.port = default_port;
  const size_t colon = text.rfind(':');
  std::string_view host = text;
  if (colon != std::string_view::npos) {
    host = text.substr(0, colon);
    std::string_view port_text = text.substr(colon + 1);
    unsigned value = 0;
    auto [ptr, ec] = std::from_chars(port_text.data(), port_text.data() + port_text.size(), value);
    if (port_text.empty() || ec != std::errc() || ptr != port_text.data() + port_text.size() ||
        value == 0 || value > 65535) {
      return InvalidArgumentError(fmt::format("'{}': port '{}' is not in 1..65535", text, port_text));
    }
    ep.port = static_cast<uint16_t>(value);
  }
  if (host.empty()) return InvalidArgumentError(fmt::format("'{}': no host", text));
  ep.host = std::string(host);
  return ep;
}

Result<UdpSocket> UdpSocket::Bind(std::string_view host, uint16_t port) {
  auto addr = internal::ResolveIpv4(host, port);
  if (!addr.ok()) return addr.status();
  UdpSocket s;
  s.fd_.Reset(::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0));
  if (!s.fd_.valid()) return UnavailableError("udp socket(): " + ErrnoText(errno));
  if (::bind(s.fd_.get(), reinterpret_cast<const sockaddr*>(&*addr), sizeof(sockaddr_in)) != 0) {
    return UnavailableError(
        fmt::format("udp bind {}: {}", internal::FormatAddress(*addr), ErrnoText(errno)));
  }
  s.local_port_ = internal::BoundPort(s.fd_.get());
  return s;
}

Status UdpSocket::Connect(std::string_view host, uint16_t port) {
  if (!fd_.valid()) return FailedPreconditionError("udp connect: socket is closed");
  auto addr = internal::ResolveIpv4(host, port);
  if (!addr.ok()) return addr.status();
  if (::connect(fd_.get(), reinterpret_cast<const sockaddr*>(&*addr), sizeof(sockaddr_in)) != 0) {
    return UnavailableError(
        fmt::format("udp connect {}: {}", internal::FormatAddress(*addr), ErrnoText(errno)));
  }
  return Status::Ok();
}

Status UdpSocket::Send(std::span<const uint8_t> datagram) {
  if (!fd_.valid()) return FailedPreconditionError("udp send: socket is closed");
  for (;;) {
    ssize_t n = ::send(fd_.get(), datagram.data(), datagram.size(), MSG_NOSIGNAL);
    if (n >= 0) return Status::Ok();
    if (errno == EINTR) continue;
    if (errno == EAGAIN || errno == EWOULDBLOCK) {
      SAMARA_RETURN_IF_ERROR(
          WaitFd(fd_.get(), POLLOUT, DeadlineAfter(std::chrono::milliseconds(100)), "udp send"));
      continue;
    }
    if (IsPeerGone(errno)) return UnavailableError("udp send: peer unreachable: " + ErrnoText(errno));
    return UnavailableError("udp send: " + ErrnoText(errno));
  }
}

Status UdpSocket::SendTo(std::span<const uint8_t> datagram, const Endpoint& to) {
  if (!fd_.valid()) return FailedPreconditionError("udp sendto: socket is closed");
  auto addr = internal::ResolveIpv4(to.host, to.port);
  if (!addr.ok()) return addr.status();
  for (;;) {
    ssize_t n = ::sendto(fd_.get(), datagram.data(), datagram.size(), MSG_NOSIGNAL,
                         reinterpret_cast<const sockaddr*>(&*addr), sizeof(sockaddr_in));
    if (n >= 0) return Status::Ok();
    if (errno == EINTR) continue;
    if (errno == EAGAIN || errno == EWOULDBLOCK) {
      SAMARA_RETURN_IF_ERROR(
          WaitFd(fd_.get(), POLLOUT, DeadlineAfter(std::chrono::milliseconds(100)), "udp sendto"));
      continue;
    }
    return UnavailableError(fmt::format("udp sendto {}: {}", to.ToString(), ErrnoText(errno)));
  }
}

Result<size_t> UdpSocket::Receive(std::span<uint8_t> buffer, std::chrono::microseconds timeout,
                                  Endpoint* from) {
  if (!fd_.valid()) return FailedPreconditionError("udp receive: socket is closed");
  const Deadline deadline = DeadlineAfter(timeout);
  for (;;) {
    sockaddr_in src{};
    socklen_t len = sizeof(src);
    // MSG_TRUNC makes the kernel report the datagram's real length.
    ssize_t n = ::recvfrom(fd_.get(), buffer.data(), buffer.size(), MSG_TRUNC,
                           reinterpret_cast<sockaddr*>(&src), &len);
    if (n >= 0) {
      if (from != nullptr) {
        char ip[INET_ADDRSTRLEN] = {};
        ::inet_ntop(AF_INET, &src.sin_addr, ip, sizeof(ip));
        from->host = ip;
        from->port = ntohs(src.sin_port);
      }
      return static_cast<size_t>(n);
    }
    if (errno == EINTR) continue;
    if (errno == EAGAIN || errno == EWOULDBLOCK) {
      SAMARA_RETURN_IF_ERROR(WaitFd(fd_.get(), POLLIN, deadline, "udp receive"));
      continue;
    }
    if (IsPeerGone(errno)) {
      return UnavailableError("udp receive: peer unreachable: " + ErrnoText(errno));
    }
    return UnavailableError("udp receive: " + ErrnoText(errno));
  }
}

Result<size_t> UdpSocket::DrainPending(std::vector<std::vector<uint8_t>>* out,
                                       size_t max_datagram_bytes) {
  if (!fd_.valid()) return FailedPreconditionError("udp drain: socket is closed");
  size_t count = 0;
  std::vector<uint8_t> buf(max_datagram_bytes);
  for (;;) {
    ssize_t n = ::recv(fd_.get(), buf.data(), buf.size(), MSG_DONTWAIT);
    if (n >= 0) {
      out->emplace_back(buf.begin(), buf.begin() + std::min<size_t>(n, buf.size()));
      ++count;
      continue;
    }
    if (errno == EINTR) continue;
    if (errno == EAGAIN || errno == EWOULDBLOCK) return count;
    if (IsPeerGone(errno)) {
      if (count > 0) return count;  // the data read so far is still good
      return UnavailableError("udp drain: peer unreachable: " + ErrnoText(errno));
    }
    return UnavailableError("udp drain: " + ErrnoText(errno));
  }
}

Status UdpSocket::SetReceiveBufferSize(int bytes) {
  if (!fd_.valid()) return FailedPreconditionError("udp SO_RCVBUF: socket is closed");
  if (bytes <= 0) return InvalidArgumentError(fmt::format("udp SO_RCVBUF: {} bytes", bytes));
  if (::setsockopt(fd_.get(), SOL_SOCKET, SO_RCVBUF, &bytes, sizeof(bytes)) != 0) {
    return UnavailableError("udp SO_RCVBUF: " + ErrnoText(errno));
  }
  return Status::Ok();
}

Result<int> UdpSocket::ReceiveBufferSize() const {
  int bytes = 0;
  socklen_t len = sizeof(bytes);
  if (::getsockopt(fd_.get(), SOL_SOCKET, SO_RCVBUF, &bytes, &len) != 0) {
    return UnavailableError("udp SO_RCVBUF: " + ErrnoText(errno));
  }
  return bytes;
}

}  // namespace samara::io
