// Power-module emulator: the Arduino's line stream on a pseudo-terminal or
// as UDP datagrams to 127.0.0.1, with fault injection. Every fault it
// injects is entered in a ledger that says what a correct driver must count,
// so tests compare counters with the ledger instead of with magic numbers.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <string_view>

#include "drivers/io/net/udp_socket.h"
#include "drivers/io/serial/pty.h"
#include "drivers/power_module/protocol.h"
#include "lib/common/status.h"

namespace samara::emulators {

/// Random faults, drawn per emitted sample from a seeded generator.
struct PowerFaultRates {
  double drop = 0.0;          // the line is never sent: a sequence gap
  double reorder = 0.0;       // the line is held back and sent after the next
  double garbage = 0.0;       // a line of random printable bytes before it
  double bad_checksum = 0.0;  // one payload character altered, checksum kept
  double partial = 0.0;       // only a prefix of the line is sent
};

/// What a correct driver counts for the faults injected so far.
struct PowerLedger {
  uint64_t valid = 0;      // lines sent intact and in order: samples
  uint64_t dropped = 0;    // sequence numbers never received intact in order
  uint64_t malformed = 0;  // garbage, bad checksums, partial lines
  uint64_t late = 0;       // intact lines that arrive after a newer one
};

class PowerModuleEmulator {
 public:
  /// Serial: the driver opens slave_path().
  static Result<std::unique_ptr<PowerModuleEmulator>> OpenPty();
  /// UDP: datagrams from 127.0.0.1 to 127.0.0.1:`port`.
  static Result<std::unique_ptr<PowerModuleEmulator>> OpenUdp(uint16_t port);

  const std::string& slave_path() const { return slave_path_; }
  /// UDP: the port the datagrams come from (the driver's `peer`), and
  /// where they go.
  uint16_t udp_source_port() const { return udp_ ? udp_->local_port() : 0; }
  void set_udp_destination(uint16_t port) { udp_to_.port = port; }

  /// Module clock at the next sample and its period (30 Hz by default).
  void set_module_time_us(uint32_t t) { module_time_us_ = t; }
  void set_period_us(uint32_t p) { period_us_ = p; }
  void set_sequence(uint32_t s) { sequence_ = s; }
  uint32_t sequence() const { return sequence_; }
  void set_faults(const PowerFaultRates& rates, uint64_t seed) {
    rates_ = rates;
    rng_.seed(seed);
  }
  /// Several lines per datagram on UDP (ignored on the pty).
  void set_lines_per_datagram(int n) { lines_per_datagram_ = n < 1 ? 1 : n; }

  /// Emits the next sample ($PWR), applying the random faults.
  Status Emit(double voltage_V, double current_A);
  /// Emits the next sample as $PWRRAW ADC codes, applying the random faults.
  Status EmitRaw(int64_t voltage_code, int64_t current_code);
  /// Sends anything already held back (by reorder) and any partial datagram.
  Status Flush();

  // Single deterministic faults (each updates the ledger).
  Status SkipSequence(uint32_t n);       // n lines lost
  Status SendGarbageLine(std::string_view bytes);
  /// A well-formed, correctly checksummed line carrying `fields` after the
  /// tag (e.g. "-5.0,0.1"): for out-of-range values and NaN text. Consumes
  /// a sequence number; the driver must count it malformed, not dropped.
  Status SendCrafted(std::string_view tag, std::string_view values);
  /// Raw bytes with no bookkeeping (the test accounts for them).
  Status SendBytes(std::string_view bytes);

  const PowerLedger& ledger() const { return ledger_; }

 private:
  PowerModuleEmulator() = default;
  Status EmitLine(const power_module::PowerLine& line);
  Status Write(std::string_view bytes);
  bool Chance(double p) {
    return p > 0.0 && std::uniform_real_distribution<double>(0, 1)(rng_) < p;
  }
  power_module::PowerLine NextLine();

  std::optional<io::PtyPair> pty_;
  std::optional<io::UdpSocket> udp_;
  io::Endpoint udp_to_;
  std::string slave_path_;
  std::string datagram_;
  int lines_in_datagram_ = 0;
  int lines_per_datagram_ = 1;
  uint32_t sequence_ = 0;
  uint32_t module_time_us_ = 1'000'000;
  uint32_t period_us_ = 33'333;
  PowerFaultRates rates_;
  std::mt19937_64 rng_{1};
  std::optional<std::string> held_;  // a reordered line waiting for the next
  PowerLedger ledger_;
};

}  // namespace samara::emulators
