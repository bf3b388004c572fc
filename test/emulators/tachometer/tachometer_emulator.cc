#include "test/emulators/tachometer/tachometer_emulator.h"

#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <string>

namespace samara::emulators {
namespace {
constexpr std::chrono::microseconds kWriteTimeout{200'000};
}

Result<Ut372Emulator> Ut372Emulator::OpenPty() {
  Result<io::PtyPair> pty = io::PtyPair::Open();
  if (!pty.ok()) return pty.status();
  Ut372Emulator e;
  e.slave_path_ = pty->slave_path();
  e.pty_ = std::move(pty).value();
  return e;
}

Result<Ut372Emulator> Ut372Emulator::OpenHidSocket(size_t bytes_per_report) {
  int fds[2];
  if (::socketpair(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0, fds) != 0) {
    return UnavailableError("socketpair: " + io::ErrnoText(errno));
  }
  Ut372Emulator e;
  e.hid_fd_.Reset(fds[0]);
  e.driver_fd_.Reset(fds[1]);
  e.bytes_per_report_ = bytes_per_report;
  e.slave_path_ = "hid-socket";
  return e;
}

Status Ut372Emulator::SendBytes(std::span<const uint8_t> bytes) {
  if (pty_) return pty_->master().WriteAll(bytes, kWriteTimeout);
  for (const auto& report : tachometer::Ch9325Reports(bytes, bytes_per_report_)) {
    if (::send(hid_fd_.get(), report.data(), report.size(), MSG_NOSIGNAL) !=
        static_cast<ssize_t>(report.size())) {
      return UnavailableError("hid socket send: " + io::ErrnoText(errno));
    }
  }
  return Status::Ok();
}

Status Ut372Emulator::SendReading(double rpm, int decimals) {
  const auto packet = tachometer::EncodeUt372Packet(rpm, decimals);
  ++ledger_.valid;
  return SendBytes(packet);
}

Status Ut372Emulator::SendRejected(std::span<const uint8_t> packet) {
  ++ledger_.malformed;
  return SendBytes(packet);
}

Status Ut372Emulator::SendGarbageLine(std::string_view bytes) {
  std::string line(bytes);
  line.push_back('\n');
  ++ledger_.malformed;
  return SendBytes(
      std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(line.data()), line.size()));
}

Status Ut372Emulator::SendBadReport() {
  if (pty_) return FailedPreconditionError("bad HID reports need the HID socket");
  const uint8_t report[tachometer::kCh9325ReportBytes] = {0xF9, '1', '2', '3', '4', '5', '6', '7'};
  ++ledger_.malformed;
  if (::send(hid_fd_.get(), report, sizeof(report), MSG_NOSIGNAL) != sizeof(report)) {
    return UnavailableError("hid socket send: " + io::ErrnoText(errno));
  }
  return Status::Ok();
}

Result<LineTachEmulator> LineTachEmulator::OpenPty() {
  Result<io::PtyPair> pty = io::PtyPair::Open();
  if (!pty.ok()) return pty.status();
  LineTachEmulator e;
  e.slave_path_ = pty->slave_path();
  e.pty_ = std::move(pty).value();
  return e;
}

Status LineTachEmulator::SendLine(std::string_view text, bool valid, std::string_view terminator) {
  if (valid) {
    ++ledger_.valid;
  } else {
    ++ledger_.malformed;
  }
  return pty_->master().WriteAll(std::string(text) + std::string(terminator), kWriteTimeout);
}

Status LineTachEmulator::SendBytes(std::string_view bytes) {
  return pty_->master().WriteAll(bytes, kWriteTimeout);
}

}  // namespace samara::emulators
