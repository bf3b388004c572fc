#include "drivers/io/net/tcp.h"

#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>

#include <fmt/format.h>

#include "drivers/io/net/socket_address.h"

namespace samara::io {

Result<TcpConnection> TcpConnection::Connect(std::string_view host, uint16_t port,
                                             std::chrono::microseconds timeout) {
  auto addr = internal::ResolveIpv4(host, port);
  if (!addr.ok()) return addr.status();
  const std::string peer = internal::FormatAddress(*addr);
  UniqueFd fd(::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0));
  if (!fd.valid()) return UnavailableError("tcp socket(): " + ErrnoText(errno));
  int one = 1;
  (void)::setsockopt(fd.get(), IPPROTO_TCP, TCP_NODELAY, &one, sizeof(one));
  if (::connect(fd.get(), reinterpret_cast<const sockaddr*>(&*addr), sizeof(sockaddr_in)) != 0) {
    if (errno != EINPROGRESS) {
      return UnavailableError(fmt::format("tcp connect {}: {}", peer, ErrnoText(errno)));
    }
    Status s = WaitFd(fd.get(), POLLOUT, DeadlineAfter(timeout), "tcp connect " + peer);
    if (!s.ok()) return s;
    int err = 0;
    socklen_t len = sizeof(err);
    ::getsockopt(fd.get(), SOL_SOCKET, SO_ERROR, &err, &len);
    if (err != 0) return UnavailableError(fmt::format("tcp connect {}: {}", peer, ErrnoText(err)));
  }
  return TcpConnection(std::move(fd), peer);
}

Status TcpConnection::WriteAll(std::string_view data, std::chrono::microseconds timeout) {
  return WriteAll(std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(data.data()), data.size()),
                  timeout);
}

Status TcpConnection::WriteAll(std::span<const uint8_t> data, std::chrono::microseconds timeout) {
  if (!fd_.valid()) return FailedPreconditionError("tcp write: connection is closed");
  const Deadline deadline = DeadlineAfter(timeout);
  size_t done = 0;
  while (done < data.size()) {
    ssize_t n = ::send(fd_.get(), data.data() + done, data.size() - done, MSG_NOSIGNAL);
    if (n > 0) {
      done += static_cast<size_t>(n);
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
      SAMARA_RETURN_IF_ERROR(WaitFd(fd_.get(), POLLOUT, deadline, "tcp write " + peer_));
      continue;
    }
    return UnavailableError(fmt::format("tcp write {}: {}", peer_, ErrnoText(errno)));
  }
  return Status::Ok();
}

Result<size_t> TcpConnection::ReadSome(std::span<uint8_t> buffer,
                                       std::chrono::microseconds timeout) {
  if (!fd_.valid()) return FailedPreconditionError("tcp read: connection is closed");
  const Deadline deadline = DeadlineAfter(timeout);
  for (;;) {
    ssize_t n = ::recv(fd_.get(), buffer.data(), buffer.size(), 0);
    if (n > 0) return static_cast<size_t>(n);
    if (n == 0) return UnavailableError(fmt::format("tcp read {}: connection closed by peer", peer_));
    if (errno == EINTR) continue;
    if (errno == EAGAIN || errno == EWOULDBLOCK) {
      Status s = WaitFd(fd_.get(), POLLIN, deadline, "tcp read " + peer_);
      if (!s.ok()) return s;
      continue;
    }
    return UnavailableError(fmt::format("tcp read {}: {}", peer_, ErrnoText(errno)));
  }
}

Status TcpConnection::ReadExact(std::span<uint8_t> buffer, std::chrono::microseconds timeout) {
  const Deadline deadline = DeadlineAfter(timeout);
  size_t done = 0;
  while (done < buffer.size()) {
    auto remaining = std::chrono::duration_cast<std::chrono::microseconds>(
        deadline - std::chrono::steady_clock::now());
    auto n = ReadSome(buffer.subspan(done), remaining);
    if (!n.ok()) {
      if (n.status().code() == StatusCode::kDeadlineExceeded || done > 0) {
        return Status(n.status().code(),
                      fmt::format("{} (got {} of {} bytes)", n.status().message(), done,
                                  buffer.size()));
      }
      return n.status();
    }
    done += *n;
  }
  return Status::Ok();
}

Result<std::string> TcpConnection::ReadToEnd(std::chrono::microseconds timeout, size_t max_bytes) {
  if (!fd_.valid()) return FailedPreconditionError("tcp read: connection is closed");
  const Deadline deadline = DeadlineAfter(timeout);
  std::string out;
  uint8_t buf[4096];
  for (;;) {
    ssize_t n = ::recv(fd_.get(), buf, sizeof(buf), 0);
    if (n > 0) {
      out.append(reinterpret_cast<const char*>(buf), static_cast<size_t>(n));
      if (out.size() > max_bytes) {
        return OutOfRangeError(fmt::format("tcp read {}: more than {} bytes", peer_, max_bytes));
      }
      // A peer that trickles bytes must not hold the reader past the
      // deadline fixed on entry.
      if (std::chrono::steady_clock::now() >= deadline) {
        return DeadlineExceededError(fmt::format(
            "tcp read {}: the reply did not end within {} ms ({} bytes so far)", peer_,
            std::chrono::duration_cast<std::chrono::milliseconds>(timeout).count(), out.size()));
      }
      continue;
    }
    if (n == 0) return out;
    if (errno == EINTR) continue;
    if (errno == EAGAIN || errno == EWOULDBLOCK) {
      Status s = WaitFd(fd_.get(), POLLIN, deadline, "tcp read " + peer_);
      if (!s.ok()) return s;
      continue;
    }
    return UnavailableError(fmt::format("tcp read {}: {}", peer_, ErrnoText(errno)));
  }
}

void TcpConnection::ShutdownWrite() {
  if (fd_.valid()) ::shutdown(fd_.get(), SHUT_WR);
}

Result<TcpListener> TcpListener::Listen(std::string_view host, uint16_t port, int backlog) {
  auto addr = internal::ResolveIpv4(host, port);
  if (!addr.ok()) return addr.status();
  TcpListener l;
  l.fd_.Reset(::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0));
  if (!l.fd_.valid()) return UnavailableError("tcp socket(): " + ErrnoText(errno));
  int one = 1;
  (void)::setsockopt(l.fd_.get(), SOL_SOCKET, SO_REUSEADDR, &one, sizeof(one));
  if (::bind(l.fd_.get(), reinterpret_cast<const sockaddr*>(&*addr), sizeof(sockaddr_in)) != 0 ||
      ::listen(l.fd_.get(), backlog) != 0) {
    return UnavailableError(
        fmt::format("tcp listen {}: {}", internal::FormatAddress(*addr), ErrnoText(errno)));
  }
  l.local_port_ = internal::BoundPort(l.fd_.get());
  return l;
}

Result<TcpConnection> TcpListener::Accept(std::chrono::microseconds timeout) {
  if (!fd_.valid()) return FailedPreconditionError("tcp accept: listener is closed");
  const Deadline deadline = DeadlineAfter(timeout);
  for (;;) {
    sockaddr_in peer{};
    socklen_t len = sizeof(peer);
    int fd = ::accept4(fd_.get(), reinterpret_cast<sockaddr*>(&peer), &len,
                       SOCK_CLOEXEC | SOCK_NONBLOCK);
    if (fd >= 0) return TcpConnection(UniqueFd(fd), internal::FormatAddress(peer));
    if (errno == EINTR || errno == ECONNABORTED) continue;
    if (errno == EAGAIN || errno == EWOULDBLOCK) {
      Status s = WaitFd(fd_.get(), POLLIN, deadline, "tcp accept");
      if (!s.ok()) return s;
      continue;
    }
    return UnavailableError("tcp accept: " + ErrnoText(errno));
  }
}

Result<std::string> HttpGet(std::string_view host, uint16_t port, std::string_view path,
                            std::chrono::microseconds timeout) {
  const Deadline deadline = DeadlineAfter(timeout);
  auto remaining = [&] {
    return std::chrono::duration_cast<std::chrono::microseconds>(deadline -
                                                                 std::chrono::steady_clock::now());
  };
  auto conn = TcpConnection::Connect(host, port, remaining());
  if (!conn.ok()) return conn.status();
  const std::string request = fmt::format(
      "GET {} HTTP/1.0\r\nHost: {}\r\nConnection: close\r\n\r\n", path, host);
  SAMARA_RETURN_IF_ERROR(conn->WriteAll(request, remaining()));
  auto reply = conn->ReadToEnd(remaining());
  if (!reply.ok()) return reply.status();
  const std::string& r = *reply;
  const std::string where = fmt::format("http://{}:{}{}", host, port, path);
  // "HTTP/1.x NNN reason\r\n"
  if (r.size() < 12 || r.compare(0, 5, "HTTP/") != 0) {
    return DataLossError(where + ": reply is not HTTP");
  }
  const size_t sp = r.find(' ');
  int code = 0;
  if (sp == std::string::npos || sp + 4 > r.size() ||
      std::from_chars(r.data() + sp + 1, r.data() + sp + 4, code).ec != std::errc()) {
    return DataLossError(where + ": malformed HTTP status line");
  }
  if (code == 404) return NotFoundError(where + ": 404 Not Found");
  if (code != 200) return UnavailableError(fmt::format("{}: HTTP status {}", where, code));
  size_t body = r.find("\r\n\r\n");
  if (body != std::string::npos) return r.substr(body + 4);
  body = r.find("\n\n");
  if (body != std::string::npos) return r.substr(body + 2);
  return DataLossError(where + ": HTTP reply has no header terminator");
}

}  // namespace samara::io
