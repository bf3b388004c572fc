#include "drivers/io/serial/serial_port.h"

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <fmt/format.h>

namespace samara::io {
namespace {

struct BaudEntry {
  int baud;
  speed_t speed;
};

constexpr BaudEntry kBauds[] = {
    {50, B50},           {75, B75},           {110, B110},         {134, B134},
    {150, B150},         {200, B200},         {300, B300},         {600, B600},
    {1200, B1200},       {1800, B1800},       {2400, B2400},       {4800, B4800},
    {9600, B9600},       {19200, B19200},     {38400, B38400},     {57600, B57600},
    {115200, B115200},   {230400, B230400},   {460800, B460800},   {500000, B500000},
    {576000, B576000},   {921600, B921600},   {1000000, B1000000}, {1152000, B1152000},
    {1500000, B1500000}, {2000000, B2000000}, {2500000, B2500000}, {3000000, B3000000},
    {3500000, B3500000}, {4000000, B4000000},
};

Result<speed_t> BaudToSpeed(int baud) {
  for (const auto& e : kBauds) {
    if (e.baud == baud) return e.speed;
  }
  return InvalidArgumentError(fmt::format("baud rate {} is not a standard termios rate", baud));
}

}  // namespace

bool IsSupportedBaud(int baud) { return BaudToSpeed(baud).ok(); }

Status ConfigureRawTty(int fd, const SerialOptions& options, std::string_view what) {
  auto speed = BaudToSpeed(options.baud);
  if (!speed.ok()) return Status(speed.status().code(), fmt::format("{}: {}", what, speed.status().message()));
  if (options.data_bits < 5 || options.data_bits > 8) {
    return InvalidArgumentError(fmt::format("{}: {} data bits (5..8)", what, options.data_bits));
  }
  if (options.stop_bits != 1 && options.stop_bits != 2) {
    return InvalidArgumentError(fmt::format("{}: {} stop bits (1 or 2)", what, options.stop_bits));
  }
  termios tio{};
  if (::tcgetattr(fd, &tio) != 0) {
    return UnavailableError(fmt::format("{}: not a terminal: {}", what, ErrnoText(errno)));
  }
  ::cfmakeraw(&tio);
  tio.c_cflag |= CLOCAL | CREAD;
  tio.c_cflag &= ~(CSIZE | PARENB | PARODD | CSTOPB | CRTSCTS);
  static constexpr tcflag_t kSizes[] = {CS5, CS6, CS7, CS8};
  tio.c_cflag |= kSizes[options.data_bits - 5];
  if (options.parity != Parity::kNone) tio.c_cflag |= PARENB;
  if (options.parity == Parity::kOdd) tio.c_cflag |= PARODD;
  if (options.stop_bits == 2) tio.c_cflag |= CSTOPB;
  tio.c_iflag &= ~(IXON | IXOFF | IXANY);
  // Reads are bounded by poll(), never by the tty's VMIN/VTIME.
  tio.c_cc[VMIN] = 0;
  tio.c_cc[VTIME] = 0;
  ::cfsetispeed(&tio, *speed);
  ::cfsetospeed(&tio, *speed);
  if (::tcsetattr(fd, TCSANOW, &tio) != 0) {
    return UnavailableError(fmt::format("{}: tcsetattr: {}", what, ErrnoText(errno)));
  }
  return Status::Ok();
}

Result<size_t> FdStream::ReadFd(std::span<uint8_t> buffer, Deadline deadline) {
  if (!fd_.valid()) return FailedPreconditionError(name_ + ": port is closed");
  for (;;) {
    ssize_t n = ::read(fd_.get(), buffer.data(), buffer.size());
    if (n > 0) return static_cast<size_t>(n);
    if (n == 0) {
      // A tty with VMIN=0 returns 0 when empty; wait for data.
      Status s = WaitFd(fd_.get(), POLLIN, deadline, name_);
      if (!s.ok()) return s;
      // Readable yet read() gives 0 again: the line hung up.
      n = ::read(fd_.get(), buffer.data(), buffer.size());
      if (n > 0) return static_cast<size_t>(n);
      if (n == 0) {
        if (std::chrono::steady_clock::now() >= deadline) {
          return DeadlineExceededError(name_ + ": no data");
        }
        pollfd pfd{fd_.get(), POLLIN, 0};
        if (::poll(&pfd, 1, 0) > 0 && (pfd.revents & POLLHUP)) {
          return UnavailableError(name_ + ": the other end hung up");
        }
        continue;
      }
    }
    if (errno == EINTR) continue;
    if (errno == EAGAIN || errno == EWOULDBLOCK) {
      Status s = WaitFd(fd_.get(), POLLIN, deadline, name_);
      if (!s.ok()) return s;
      continue;
    }
    if (errno == EIO) return UnavailableError(name_ + ": the other end closed (EIO)");
    return UnavailableError(fmt::format("{}: read: {}", name_, ErrnoText(errno)));
  }
}

Result<size_t> FdStream::Read(std::span<uint8_t> buffer, std::chrono::microseconds timeout) {
  if (buffer.empty()) return size_t{0};
  // Bytes the line reader already holds come first, or they would be lost
  // for a caller that mixes ReadLine and Read.
  std::string pending = lines_.TakeBuffered();
  if (!pending.empty()) {
    const size_t n = std::min(pending.size(), buffer.size());
    std::memcpy(buffer.data(), pending.data(), n);
    if (n < pending.size()) lines_.Feed(std::string_view(pending).substr(n));
    return n;
  }
  return ReadFd(buffer, DeadlineAfter(timeout));
}

Status FdStream::ReadExact(std::span<uint8_t> buffer, std::chrono::microseconds timeout) {
  const Deadline deadline = DeadlineAfter(timeout);
  size_t done = 0;
  while (done < buffer.size()) {
    auto remaining = std::chrono::duration_cast<std::chrono::microseconds>(
        deadline - std::chrono::steady_clock::now());
    auto n = Read(buffer.subspan(done), remaining);
    if (!n.ok()) {
      return Status(n.status().code(), fmt::format("{} (got {} of {} bytes)", n.status().message(),
                                                   done, buffer.size()));
    }
    done += *n;
  }
  return Status::Ok();
}

Status FdStream::WriteAll(std::string_view data, std::chrono::microseconds timeout) {
  return WriteAll(std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(data.data()), data.size()),
                  timeout);
}

Status FdStream::WriteAll(std::span<const uint8_t> data, std::chrono::microseconds timeout) {
  if (!fd_.valid()) return FailedPreconditionError(name_ + ": port is closed");
  const Deadline deadline = DeadlineAfter(timeout);
  size_t done = 0;
  while (done < data.size()) {
    ssize_t n = ::write(fd_.get(), data.data() + done, data.size() - done);
    if (n > 0) {
      done += static_cast<size_t>(n);
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n == 0 || errno == EAGAIN || errno == EWOULDBLOCK) {
      Status s = WaitFd(fd_.get(), POLLOUT, deadline, name_ + ": write");
      if (!s.ok()) {
        return Status(s.code(), fmt::format("{} ({} of {} bytes written)", s.message(), done,
                                            data.size()));
      }
      continue;
    }
    if (errno == EIO) return UnavailableError(name_ + ": write: the other end closed (EIO)");
    return UnavailableError(fmt::format("{}: write: {}", name_, ErrnoText(errno)));
  }
  return Status::Ok();
}

Result<std::string> FdStream::ReadLine(std::chrono::microseconds timeout) {
  const Deadline deadline = DeadlineAfter(timeout);
  for (;;) {
    auto line = lines_.Next();
    if (!line.ok()) return Status(line.status().code(), name_ + ": " + line.status().message());
    if (line->has_value()) return std::move(**line);
    uint8_t buf[256];
    auto n = ReadFd(buf, deadline);
    if (!n.ok()) return n.status();
    lines_.Feed(std::string_view(reinterpret_cast<const char*>(buf), *n));
  }
}

Status FdStream::FlushInput() {
  if (!fd_.valid()) return FailedPreconditionError(name_ + ": port is closed");
  lines_.Clear();
  (void)::tcflush(fd_.get(), TCIFLUSH);
  // tcflush does not reach bytes already in flight on some USB adapters and
  // on pty masters; read until the queue is empty as well.
  uint8_t buf[512];
  for (;;) {
    ssize_t n = ::read(fd_.get(), buf, sizeof(buf));
    if (n > 0) continue;
    if (n < 0 && errno == EINTR) continue;
    break;
  }
  return Status::Ok();
}

Result<SerialPort> SerialPort::Open(std::string_view path, const SerialOptions& options) {
  const std::string p(path);
  int fd = ::open(p.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    if (errno == ENOENT || errno == ENODEV || errno == ENXIO) {
      return NotFoundError(fmt::format("{}: {}", p, ErrnoText(errno)));
    }
    return UnavailableError(fmt::format("{}: open: {}", p, ErrnoText(errno)));
  }
  UniqueFd owned(fd);
  SAMARA_RETURN_IF_ERROR(ConfigureRawTty(fd, options, p));
  (void)::tcflush(fd, TCIOFLUSH);
  return SerialPort(std::move(owned), p);
}

Status SerialPort::SetBaud(int baud) {
  auto speed = BaudToSpeed(baud);
  if (!speed.ok()) return Status(speed.status().code(), fmt::format("{}: {}", name(), speed.status().message()));
  termios tio{};
  if (::tcgetattr(fd(), &tio) != 0) return UnavailableError(name() + ": tcgetattr: " + ErrnoText(errno));
  ::cfsetispeed(&tio, *speed);
  ::cfsetospeed(&tio, *speed);
  if (::tcsetattr(fd(), TCSANOW, &tio) != 0) {
    return UnavailableError(name() + ": tcsetattr: " + ErrnoText(errno));
  }
  return Status::Ok();
}

}  // namespace samara::io
