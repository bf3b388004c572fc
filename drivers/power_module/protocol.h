// Power-module line protocol (drivers/power_module/PROTOCOL.md): pure
// parsing, formatting, ADC scaling, sequence and clock bookkeeping. No I/O,
// so every rule here is tested on byte buffers and fuzzed.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "lib/common/status.h"

namespace samara::power_module {

/// Longest line the host accepts, terminator excluded. A longer run of
/// bytes without a newline is garbage and is discarded as malformed.
inline constexpr size_t kMaxLineBytes = 96;

/// Most digits a $PWR value may have before and after its decimal point.
/// Six and six hold any reading of a bench supply (limits: 60 V, 30 A) to
/// a microvolt, finer than a 16-bit ADC's code (187.5 µV at ±6.144 V); a
/// longer number is not a reading. The bound also keeps every accepted
/// value printable by FormatPowerLine (precision up to 6) within
/// kMaxLineBytes, so what the parser accepts formats back into a line it
/// accepts again.
inline constexpr size_t kMaxIntegerDigits = 6;
inline constexpr size_t kMaxFractionDigits = 6;

/// Why a line was rejected; each reason is counted separately by the driver.
enum class LineError {
  kNone = 0,
  kNoStart,        // does not begin with '$'
  kNoChecksum,     // no "*XX" at the end (also: a partial line)
  kBadChecksum,    // XOR does not match
  kUnknownTag,     // neither PWR nor PWRRAW
  kFieldCount,     // wrong number of comma-separated fields
  kBadNumber,      // a field is not a number of the required kind (NaN, inf too)
  kOutOfRange,     // well-formed but outside the configured physical limits
  kTooLong,        // more than kMaxLineBytes without a newline
  kTooManyDigits,  // a $PWR value with more digits than kMaxIntegerDigits/kMaxFractionDigits
  kCount_,         // number of reasons, not a reason
};
inline constexpr int kLineErrorCount = static_cast<int>(LineError::kCount_);
const char* LineErrorName(LineError error);

/// One parsed line, before scaling.
struct PowerLine {
  enum class Kind { kEngineering, kRaw };
  Kind kind = Kind::kEngineering;
  uint32_t sequence = 0;
  uint32_t module_time_us = 0;  // module micros(), wraps at 2^32
  // kEngineering: the module's own conversion.
  double voltage_V = 0.0;
  double current_A = 0.0;
  // kRaw: ADC codes, converted on the host with AdcScaling.
  int64_t voltage_code = 0;
  int64_t current_code = 0;
};

/// XOR of every byte of `body` (the text between '$' and '*').
uint8_t LineChecksum(std::string_view body);

/// Parses one line without its terminator (a trailing '\r' is tolerated).
/// On failure the Status says what and at which column (0-based), and
/// `*error` (when given) receives the counted reason. `*sequence` (when
/// given) receives the sequence number of a line whose checksum and
/// sequence field were good even if a later field was not, so a line
/// rejected for its values is not also counted as a sequence gap.
Result<PowerLine> ParsePowerLine(std::string_view line, LineError* error = nullptr,
                                 std::optional<uint32_t>* sequence = nullptr);

/// The exact line the module sends, "\r\n" not included; `precision` digits
/// after the decimal point for the engineering form (at most
/// kMaxFractionDigits; more is written as kMaxFractionDigits).
std::string FormatPowerLine(const PowerLine& line, int precision = 4);
/// Appends "*XX" to a body that already starts with '$' (for fault injection:
/// lines with crafted fields but a correct checksum).
std::string WithChecksum(std::string_view dollar_body);

/// A linear transducer: output_V = offset_V + sensitivity_V_per_A * I.
/// ACS712 (Allegro datasheet: 185 mV/A for -05B, 100 mV/A for -20A,
/// 66 mV/A for -30A, zero-current output Vcc/2) and the LEM GHS 10-SME
/// (LEM datasheet: G = 800 mV / I_PN = 80 mV/A at I_PN = 10 A, reference
/// 2.5 V, measuring range ±25 A) are both of this form.
struct CurrentTransducer {
  double sensitivity_V_per_A = 0.185;
  double offset_V = 2.5;           // output at zero current; measure it at rest
  double range_A = 5.0;            // |I| beyond this is rejected as out of range

  Status Validate() const;
  /// Current for a transducer output voltage; kOutOfRange beyond range_A,
  /// kInvalidArgument for a non-finite input.
  Result<double> CurrentFromVolts(double output_V) const;
};

CurrentTransducer Acs712_05B();   // 0.185 V/A, ±5 A
CurrentTransducer Acs712_20A();   // 0.100 V/A, ±20 A
CurrentTransducer Acs712_30A();   // 0.066 V/A, ±30 A
CurrentTransducer LemGhs10Sme();  // 0.080 V/A, ±25 A

/// Host-side conversion of PWRRAW codes.
struct AdcScaling {
  double full_scale_V = 6.144;     // ADS1115 at PGA ±6.144 V
  int bits = 16;
  bool is_signed = true;           // signed: codes in [-2^(bits-1), 2^(bits-1)-1]
  double divider_ratio = 1.0;      // battery voltage / ADC input voltage
  CurrentTransducer current;

  Status Validate() const;
  /// ADC input voltage of a code; kOutOfRange for a code the ADC cannot emit.
  Result<double> CodeToVolts(int64_t code) const;
};

struct PowerReading {
  double voltage_V = 0.0;
  double current_A = 0.0;
};

/// Physical limits a reading is checked against before it is published.
struct ReadingLimits {
  double min_voltage_V = -0.05;   // a little below 0 for ADC offset at 0 V
  double max_voltage_V = 60.0;
  double max_abs_current_A = 30.0;
  Status Validate() const;
};

/// Turns a parsed line into volts and amperes (raw lines through `scaling`,
/// engineering lines minus `current_offset_A`), checked against `limits`.
/// kOutOfRange (reason kOutOfRange) when outside them.
Result<PowerReading> ToReading(const PowerLine& line, const AdcScaling& scaling,
                               double current_offset_A, const ReadingLimits& limits);

/// Sequence bookkeeping, wrap-safe (differences taken as signed 32-bit).
class SequenceTracker {
 public:
  enum class Verdict {
    kAccept,     // next in order, or after a gap (counted in dropped())
    kLate,       // older than or equal to the newest accepted: discard
    kRestart,    // the module restarted (or a jump too large to be a gap)
  };
  /// `max_gap`: a forward jump larger than this is a restart, not losses.
  /// `reorder_window`: how far back a sequence may be to count as late.
  explicit SequenceTracker(uint32_t max_gap = 3000, uint32_t reorder_window = 64)
      : max_gap_(max_gap), reorder_window_(reorder_window) {}

  Verdict Observe(uint32_t sequence);
  void Reset() { have_last_ = false; consecutive_late_ = 0; }
  uint64_t dropped() const { return dropped_; }
  uint64_t late() const { return late_; }
  uint64_t restarts() const { return restarts_; }

 private:
  uint32_t max_gap_;
  uint32_t reorder_window_;
  bool have_last_ = false;
  uint32_t last_ = 0;
  int consecutive_late_ = 0;
  uint64_t dropped_ = 0;
  uint64_t late_ = 0;
  uint64_t restarts_ = 0;
};

/// Maps the module's 32-bit microsecond clock to host time. The offset
/// host − module is estimated by the lower envelope of (receive − module):
/// transport delay is never negative, so the smallest observed difference is
/// the closest to the true offset. Every observation below the estimate pulls
/// it down at once; otherwise it may rise by at most `max_drift_ppm` of the
/// module time elapsed, which follows a module crystal slower than the host
/// clock. The estimate therefore never puts a sample after its receive time,
/// and receive jitter (Wi-Fi: tens of ms) does not reach sample_utime.
class ModuleClock {
 public:
  explicit ModuleClock(double max_drift_ppm = 200.0) : max_drift_ppm_(max_drift_ppm) {}
  /// Host sample time for a sample stamped `module_time_us` and received at
  /// `receive_utime`.
  int64_t Map(uint32_t module_time_us, int64_t receive_utime);
  /// Forget the history (module restarted).
  void Reset() { have_last_ = false; }
  /// Current offset estimate, host epoch µs − unwrapped module µs.
  int64_t offset_us() const { return offset_us_; }

 private:
  double max_drift_ppm_;
  bool have_last_ = false;
  uint32_t last_module_us_ = 0;
  int64_t unwrapped_us_ = 0;
  int64_t offset_us_ = 0;
  double rise_budget_us_ = 0.0;
};

}  // namespace samara::power_module
