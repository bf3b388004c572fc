// Serial ports in raw mode (termios), and the byte-stream operations they
// share with the master side of a pseudo-terminal (pty.h).
//
// Codes: kDeadlineExceeded when the instrument did not answer in time,
// kUnavailable when the port is gone (unplugged, EIO, the other end of a
// pty closed), kNotFound for a missing device path, kInvalidArgument for an
// unsupported baud rate or framing.
#pragma once

#include <chrono>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include "drivers/io/serial/line_splitter.h"
#include "drivers/io/unique_fd.h"
#include "lib/common/status.h"

namespace samara::io {

/// Read/write with deadlines on a byte-stream descriptor (tty or pty master),
/// plus a line reader. Move-only; owns the descriptor.
class FdStream {
 public:
  FdStream() = default;
  FdStream(UniqueFd fd, std::string name) : fd_(std::move(fd)), name_(std::move(name)) {}
  FdStream(FdStream&&) = default;
  FdStream& operator=(FdStream&&) = default;
  ~FdStream() = default;

  /// Reads what is available (at least one byte) within `timeout`. Bytes the
  /// line reader has buffered are returned first.
  Result<size_t> Read(std::span<uint8_t> buffer, std::chrono::microseconds timeout);
  /// Reads exactly buffer.size() bytes, one deadline for all.
  Status ReadExact(std::span<uint8_t> buffer, std::chrono::microseconds timeout);
  /// Writes every byte (waiting for the output queue as needed).
  Status WriteAll(std::span<const uint8_t> data, std::chrono::microseconds timeout);
  Status WriteAll(std::string_view data, std::chrono::microseconds timeout);
  /// One line ended by LF, CR or CR LF, terminator stripped. kOutOfRange
  /// for a line over `max_line_bytes` (the reader resynchronizes on the
  /// next terminator).
  Result<std::string> ReadLine(std::chrono::microseconds timeout);
  /// Discards every byte received and not yet read — kernel queue and the
  /// line reader's buffer — so the next reply cannot be a stale one.
  Status FlushInput();

  void set_max_line_bytes(size_t n) { lines_ = LineSplitter(n); }
  int fd() const { return fd_.get(); }
  bool is_open() const { return fd_.valid(); }
  void Close() { fd_.Reset(); }
  const std::string& name() const { return name_; }

 private:
  Result<size_t> ReadFd(std::span<uint8_t> buffer, Deadline deadline);
  UniqueFd fd_;
  std::string name_;
  LineSplitter lines_;
};

enum class Parity { kNone, kEven, kOdd };

struct SerialOptions {
  int baud = 9600;  ///< any standard rate 50..4000000 (2400, 9600, 57600, 115200, …)
  int data_bits = 8;  ///< 5..8
  Parity parity = Parity::kNone;
  int stop_bits = 1;  ///< 1 or 2
};

/// A serial device (/dev/ttyUSB0, /dev/ttyACM0, or a pty slave in tests).
class SerialPort : public FdStream {
 public:
  /// Opens `path` non-blocking, without becoming its controlling terminal,
  /// and puts it in raw mode with `options` (default 9600 8N1).
  static Result<SerialPort> Open(std::string_view path, const SerialOptions& options = {});
  SerialPort() = default;
  SerialPort(SerialPort&&) = default;
  SerialPort& operator=(SerialPort&&) = default;

  /// Changes the baud rate of an open port.
  Status SetBaud(int baud);

 private:
  using FdStream::FdStream;
};

/// Puts a tty descriptor in raw mode (no echo, no line editing, no CR/LF
/// translation, no flow control) with the given framing.
Status ConfigureRawTty(int fd, const SerialOptions& options, std::string_view what);

/// True for baud rates termios supports (B50 … B4000000).
bool IsSupportedBaud(int baud);

}  // namespace samara::io
