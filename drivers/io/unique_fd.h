// File-descriptor ownership and deadline-aware polling shared by the net and
// serial transports.
#pragma once

#include <chrono>
#include <string>
#include <string_view>

#include "lib/common/status.h"

namespace samara::io {

/// Owns a POSIX file descriptor; closes it on destruction. Move-only.
class UniqueFd {
 public:
  UniqueFd() = default;
  explicit UniqueFd(int fd) : fd_(fd) {}
  ~UniqueFd() { Reset(); }
  UniqueFd(UniqueFd&& other) noexcept : fd_(other.Release()) {}
  UniqueFd& operator=(UniqueFd&& other) noexcept;
  UniqueFd(const UniqueFd&) = delete;
  UniqueFd& operator=(const UniqueFd&) = delete;

  int get() const { return fd_; }
  bool valid() const { return fd_ >= 0; }
  int Release();
  void Reset(int fd = -1);

 private:
  int fd_ = -1;
};

/// A point in time after which an I/O call gives up (steady clock).
using Deadline = std::chrono::steady_clock::time_point;
Deadline DeadlineAfter(std::chrono::microseconds timeout);

/// Waits until `fd` has `events` (POLLIN / POLLOUT) or the deadline passes.
/// kDeadlineExceeded on timeout ("`what`: no data within N ms"), kUnavailable
/// when the descriptor reports an error or hang-up with nothing to read.
/// Retries on EINTR with the remaining time.
Status WaitFd(int fd, short events, Deadline deadline, std::string_view what);

/// "strerror(err) (errno N)".
std::string ErrnoText(int err);

/// Sets O_NONBLOCK (and FD_CLOEXEC).
Status SetNonBlocking(int fd, std::string_view what);

}  // namespace samara::io
