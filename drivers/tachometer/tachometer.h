// Tachometer backends.
//
//   ut372:///dev/hidraw0             UNI-T UT372 through its CH9325 HID cable
//   ut372+serial:///dev/ttyUSB0      the same byte stream from a UART adapter
//                                    (?baud=2400, the meter's rate)
//   tachline:///dev/ttyUSB1?unit=rpm one number per line; unit rpm|rad/s|hz,
//                                    ?baud=115200
//
// Settings keys (all optional):
//   ut372:    accept_held = false   accept HOLD/MAX/MIN/AVE displays
//             overflow_rpm = 99999  readings at or above it are a saturated
//                                   display and rejected
//             latency_us = 112500   sample_utime = receive − latency: a
//                                   packet takes 27 × 10 bits / 2400 baud
//                                   on the wire after the meter sampled it
//   tachline: max_rad_per_s = 20000, latency_us = 0
//
// The first line after a start is discarded by both: it may be the tail of
// a line sent before the input was flushed (a "23.4" cut from "1023.4"
// would parse as a wrong speed).
#pragma once

#include <array>
#include <chrono>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <toml++/toml.h>

#include "drivers/interfaces/devices.h"
#include "drivers/tachometer/line_protocol.h"
#include "drivers/tachometer/ut372_protocol.h"
#include "lib/common/status.h"

namespace samara::tachometer {

/// A source of the meter's byte stream.
class ByteTransport {
 public:
  virtual ~ByteTransport() = default;
  virtual Status Open() = 0;
  /// Called at every start: the CH9325 forgets its baud rate on replug.
  virtual Status Start() = 0;
  virtual void Close() = 0;
  /// Appends the stream bytes that arrived within `timeout` (at least one)
  /// to `out`; kDeadlineExceeded when none. `bad_reports` counts HID
  /// reports that failed de-framing.
  virtual Status Read(std::chrono::microseconds timeout, std::vector<uint8_t>* out,
                      uint64_t* bad_reports) = 0;
};

/// Linux hidraw: HIDIOCSFEATURE(Ch9325SetBaudReport(2400)) at start, then
/// 8-byte input reports de-framed with Ch9325Payload.
std::unique_ptr<ByteTransport> MakeHidrawTransport(std::string path);
/// The hidraw report path on a descriptor it takes ownership of, which
/// delivers one report per read (a SOCK_SEQPACKET socket in tests); sends no
/// feature report.
std::unique_ptr<ByteTransport> MakeHidReportTransport(int fd, std::string name);
/// A tty (or a pty in tests) carrying the plain byte stream.
std::unique_ptr<ByteTransport> MakeSerialTransport(std::string path, int baud);

/// De-frames a buffer of concatenated input reports (what read() on hidraw
/// returns, possibly several reports at once) and appends payload bytes;
/// returns how many reports were bad. A trailing partial report is bad.
uint64_t AppendHidPayloads(std::span<const uint8_t> reports, std::vector<uint8_t>* out);

struct Ut372Stats {
  std::array<uint64_t, kUt372ErrorCount> malformed_by_reason{};
  uint64_t skipped_bytes = 0;    // before the first LF after start
  std::string last_malformed;
};

class Ut372Tachometer final : public drivers::Tachometer {
 public:
  Ut372Tachometer(std::string name, std::unique_ptr<ByteTransport> transport, Ut372Policy policy,
                  int64_t latency_us);
  ~Ut372Tachometer() override;
  Status Read(std::chrono::microseconds timeout,
              std::vector<drivers::TachometerSample>* out) override;
  drivers::DeviceCounters counters() const override { return counters_; }
  const Ut372Stats& stats() const { return stats_; }

 protected:
  Status OnConfigure() override;
  Status OnStart() override;
  Status OnStop() override;

 private:
  void CountMalformed(Ut372Error reason, std::string why);
  std::unique_ptr<ByteTransport> transport_;
  Ut372Policy policy_;
  int64_t latency_us_;
  LineFramer framer_;
  std::vector<uint8_t> bytes_;
  std::vector<std::string> lines_;
  drivers::DeviceCounters counters_;
  Ut372Stats stats_;
};

class LineTachometer final : public drivers::Tachometer {
 public:
  LineTachometer(std::string name, std::string path, int baud, SpeedUnit unit,
                 double max_rad_per_s, int64_t latency_us);
  ~LineTachometer() override;
  Status Read(std::chrono::microseconds timeout,
              std::vector<drivers::TachometerSample>* out) override;
  drivers::DeviceCounters counters() const override { return counters_; }
  const std::string& last_malformed() const { return last_malformed_; }

 protected:
  Status OnConfigure() override;
  Status OnStart() override;
  Status OnStop() override;

 private:
  struct Port;
  std::string path_;
  int baud_;
  SpeedUnit unit_;
  double max_rad_per_s_;
  int64_t latency_us_;
  std::unique_ptr<Port> port_;
  bool first_line_ = true;
  drivers::DeviceCounters counters_;
  std::string last_malformed_;
};

}  // namespace samara::tachometer

namespace samara::drivers {
/// Factory for the runtime: ut372://, ut372+serial://, tachline://.
Result<std::unique_ptr<Tachometer>> CreateTachometer(std::string_view uri,
                                                     const toml::table& settings);
}  // namespace samara::drivers
