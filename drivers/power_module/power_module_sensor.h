// Power module backend (ACS712 + 16-bit ADC on an Arduino, ~30 Hz), over a
// serial port or UDP. The line protocol is in PROTOCOL.md and protocol.h.
//
//   powermod:///dev/ttyACM1?baud=115200     serial (default 115200 8N1)
//   powermod+udp://0.0.0.0:5005             UDP: bind this local address
//                                           (port 0 = ephemeral, tests)
#pragma once

#include <toml++/toml.h>

#include <array>
#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "drivers/common/backend_settings.h"
#include "drivers/interfaces/devices.h"
#include "drivers/power_module/protocol.h"
#include "lib/common/status.h"

namespace samara::power_module {

/// Where lines come from. Implementations wrap samara::io transports.
class LineTransport {
 public:
  virtual ~LineTransport() = default;
  virtual Status Open() = 0;
  virtual void Close() = 0;
  /// Discards everything received so far.
  virtual Status Flush() = 0;
  /// One line without terminator; kDeadlineExceeded when none completed in
  /// time; kOutOfRange for an over-long line (already discarded).
  virtual Result<std::string> ReadLine(std::chrono::microseconds timeout) = 0;
  /// Local UDP port after Open() (0 for serial).
  virtual uint16_t local_port() const { return 0; }
  /// UDP: datagrams from a sender other than the configured peer, dropped.
  virtual uint64_t foreign_datagrams() const { return 0; }
};

/// Settings keys (all optional), in the device's TOML table:
///   time_base = "module" | "receive"   sample_utime from the module clock
///                                      (default) or the receive time
///   max_drift_ppm = 200.0              module-clock drift the mapper follows
///   max_gap = 3000                     a bigger forward jump = module restart
///   reorder_window = 64                how far back a late line may be
///   min_voltage_V = -0.05, max_voltage_V = 60.0, max_abs_current_A = 30.0
///   current_offset_A = 0.0             subtracted from $PWR currents
///   adc_full_scale_V = 6.144, adc_bits = 16, adc_signed = true
///   divider_ratio = 1.0                battery V / ADC input V ($PWRRAW)
///   current_sensitivity_V_per_A = 0.185, current_zero_V = 2.5,
///   current_range_A = 5.0              the ACS712 ($PWRRAW)
/// and for powermod+udp:// (required there):
///   peer = "ADDRESS:PORT"              the only sender whose datagrams are read
struct PowerModuleSettings {
  enum class TimeBase { kModuleClock, kReceiveTime };
  TimeBase time_base = TimeBase::kModuleClock;
  double max_drift_ppm = 200.0;
  uint32_t max_gap = 3000;
  uint32_t reorder_window = 64;
  ReadingLimits limits;
  double current_offset_A = 0.0;
  AdcScaling adc;

  static Result<PowerModuleSettings> FromSettings(const drivers::BackendSettings& settings);
  Status Validate() const;
};

/// Finer health figures than DeviceCounters.
struct PowerModuleStats {
  std::array<uint64_t, kLineErrorCount> malformed_by_reason{};
  uint64_t late = 0;             // reordered or duplicated lines, discarded
  uint64_t restarts = 0;         // module restarts seen in the sequence
  uint64_t skipped_partial = 0;  // the partial first line after start
  uint64_t foreign = 0;          // UDP datagrams from another sender than `peer`, dropped
  std::string last_malformed;    // the last rejected line's diagnosis
};

/// Result of MeasureZeroCurrent.
struct ZeroCurrentCalibration {
  bool raw = false;         // true: from $PWRRAW, sets current_zero_V
  double offset = 0.0;      // V (raw) or A (engineering lines)
  double stddev = 0.0;      // of the samples, same unit
  int samples = 0;           // lines used
};

class PowerModuleSensor final : public drivers::PowerSensor {
 public:
  PowerModuleSensor(std::string name, std::unique_ptr<LineTransport> transport,
                    PowerModuleSettings settings);
  ~PowerModuleSensor() override;

  /// Waits up to `timeout` for the first valid sample, then takes every line
  /// already received. kDeadlineExceeded (counted as a timeout) when no valid
  /// sample came; kFailedPrecondition unless active.
  Status Read(std::chrono::microseconds timeout, std::vector<drivers::PowerSample>* out) override;
  drivers::DeviceCounters counters() const override { return counters_; }

  /// Measures the zero-current offset from at least `samples` lines while
  /// no current flows (lines already pending when the n-th arrives are used
  /// too, never dropped unseen), and applies it: $PWRRAW lines set the
  /// ACS712's zero output voltage, $PWR lines set current_offset_A. The
  /// lines used are consumed (not returned by Read). Needs the device active.
  Result<ZeroCurrentCalibration> MeasureZeroCurrent(int samples, std::chrono::microseconds timeout);

  const PowerModuleStats& stats() const { return stats_; }
  const PowerModuleSettings& settings() const { return settings_; }
  uint16_t local_port() const { return transport_->local_port(); }

 protected:
  Status OnConfigure() override;
  Status OnStart() override;
  Status OnStop() override;

 private:
  std::string SinceLastSample() const;
  struct Accepted {
    PowerLine line;
    drivers::SampleTime time;
  };
  // Reads lines until `sink` accepted one or the deadline passed, then the
  // lines already pending. `sink` returns false to reject (counted by it).
  Status Pump(std::chrono::microseconds timeout, const std::function<bool(const Accepted&)>& sink);
  // Parses and sequences one line; true with `out` filled when it is new.
  bool Admit(const std::string& text, int64_t receive_utime, Accepted* out);
  void CountMalformed(LineError reason, const std::string& why);

  std::unique_ptr<LineTransport> transport_;
  PowerModuleSettings settings_;
  SequenceTracker sequence_;
  ModuleClock clock_;
  bool first_line_ = true;
  int64_t last_sample_utime_ = 0;
  drivers::DeviceCounters counters_;
  PowerModuleStats stats_;
};

/// Builds the transport and the driver for a powermod URI.
Result<std::unique_ptr<PowerModuleSensor>> OpenPowerModuleSensor(std::string_view uri,
                                                                 const toml::table& settings);

}  // namespace samara::power_module

namespace samara::drivers {
/// Factory for the runtime: `powermod://…` and `powermod+udp://…`.
Result<std::unique_ptr<PowerSensor>> CreatePowerModuleSensor(std::string_view uri,
                                                             const toml::table& settings);
}  // namespace samara::drivers
