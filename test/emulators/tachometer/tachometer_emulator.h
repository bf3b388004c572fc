// Tachometer emulators with fault injection: the UT372's byte stream on a
// pseudo-terminal or as CH9325 HID reports on a SOCK_SEQPACKET socket (one
// report per message, as hidraw delivers them), and a generic line
// tachometer on a pty. The ledger says what a correct driver must count.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "drivers/io/serial/pty.h"
#include "drivers/io/unique_fd.h"
#include "drivers/tachometer/ut372_protocol.h"
#include "lib/common/status.h"

namespace samara::emulators {

struct TachLedger {
  uint64_t valid = 0;
  uint64_t malformed = 0;
};

class Ut372Emulator {
 public:
  /// Byte stream on a pty: the driver opens slave_path() (ut372+serial://).
  static Result<Ut372Emulator> OpenPty();
  /// HID reports on a socket pair; TakeDriverFd() is the driver's end.
  static Result<Ut372Emulator> OpenHidSocket(size_t bytes_per_report = 1);

  const std::string& slave_path() const { return slave_path_; }
  int TakeDriverFd() { return driver_fd_.Release(); }

  /// A valid RPM reading as the meter shows it.
  Status SendReading(double rpm, int decimals = 0);
  /// A packet the driver must reject (held, COUNT, overflow, setup menu…).
  Status SendRejected(std::span<const uint8_t> packet);
  /// A line of garbage ending in LF: one malformed.
  Status SendGarbageLine(std::string_view bytes);
  /// Raw stream bytes, no bookkeeping.
  Status SendBytes(std::span<const uint8_t> bytes);
  /// HID mode: a report whose length byte is wrong (one malformed).
  Status SendBadReport();

  const TachLedger& ledger() const { return ledger_; }

 private:
  Ut372Emulator() = default;
  std::optional<io::PtyPair> pty_;
  io::UniqueFd hid_fd_;
  io::UniqueFd driver_fd_;
  size_t bytes_per_report_ = 1;
  std::string slave_path_;
  TachLedger ledger_;
};

class LineTachEmulator {
 public:
  static Result<LineTachEmulator> OpenPty();
  const std::string& slave_path() const { return slave_path_; }
  /// Sends `text` plus `terminator`; `valid` says whether a driver must
  /// accept it (the ledger counts it as a sample or as malformed).
  Status SendLine(std::string_view text, bool valid, std::string_view terminator = "\n");
  Status SendBytes(std::string_view bytes);
  const TachLedger& ledger() const { return ledger_; }

 private:
  LineTachEmulator() = default;
  std::optional<io::PtyPair> pty_;
  std::string slave_path_;
  TachLedger ledger_;
};

}  // namespace samara::emulators
