#include "drivers/io/unique_fd.h"

#include <fcntl.h>
#include <poll.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <fmt/format.h>

namespace samara::io {

UniqueFd& UniqueFd::operator=(UniqueFd&& other) noexcept {
  if (this != &other) Reset(other.Release());
  return *this;
}

int UniqueFd::Release() {
  int fd = fd_;
  fd_ = -1;
  return fd;
}

void UniqueFd::Reset(int fd) {
  if (fd_ >= 0) ::close(fd_);
  fd_ = fd;
}

Deadline DeadlineAfter(std::chrono::microseconds timeout) {
  if (timeout.count() < 0) timeout = std::chrono::microseconds(0);
  return std::chrono::steady_clock::now() + timeout;
}

std::string ErrnoText(int err) { return fmt::format("{} (errno {})", std::strerror(err), err); }

Status WaitFd(int fd, short events, Deadline deadline, std::string_view what) {
  using namespace std::chrono;
  const auto start = steady_clock::now();
  for (;;) {
    auto now = steady_clock::now();
    auto remaining = duration_cast<nanoseconds>(deadline - now);
    if (remaining.count() < 0) remaining = nanoseconds(0);
    timespec ts{};
    ts.tv_sec = static_cast<time_t>(remaining.count() / 1000000000);
    ts.tv_nsec = static_cast<long>(remaining.count() % 1000000000);
    pollfd pfd{fd, events, 0};
    int n = ::ppoll(&pfd, 1, &ts, nullptr);
    if (n < 0) {
      if (errno == EINTR) continue;
      return UnavailableError(fmt::format("{}: poll failed: {}", what, ErrnoText(errno)));
    }
    if (n == 0) {
      const double waited_ms = duration<double, std::milli>(steady_clock::now() - start).count();
      return DeadlineExceededError(fmt::format("{}: nothing within {:.0f} ms", what, waited_ms));
    }
    if (pfd.revents & POLLNVAL) {
      return UnavailableError(fmt::format("{}: descriptor is not open", what));
    }
    // A hang-up or error is reported as ready: the read that follows returns
    // pending data first, then 0 / an errno that the caller maps.
    if (pfd.revents != 0) return Status::Ok();
  }
}

Status SetNonBlocking(int fd, std::string_view what) {
  int flags = ::fcntl(fd, F_GETFL);
  if (flags < 0 || ::fcntl(fd, F_SETFL, flags | O_NONBLOCK) < 0) {
    return UnavailableError(fmt::format("{}: fcntl(O_NONBLOCK): {}", what, ErrnoText(errno)));
  }
  int fdflags = ::fcntl(fd, F_GETFD);
  if (fdflags >= 0) (void)::fcntl(fd, F_SETFD, fdflags | FD_CLOEXEC);
  return Status::Ok();
}

}  // namespace samara::io
