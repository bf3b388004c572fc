#include "drivers/power_module/protocol.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <utility>

#include <fmt/format.h>

namespace samara::power_module {
namespace {

Status Fail(LineError reason, LineError* out, std::string message) {
  if (out != nullptr) *out = reason;
  if (reason == LineError::kOutOfRange) return OutOfRangeError(std::move(message));
  return InvalidArgumentError(std::move(message));
}

int HexValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

template <typename Int>
bool ParseInt(std::string_view text, Int* value) {
  if (text.empty()) return false;
  auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), *value);
  return ec == std::errc() && end == text.data() + text.size();
}

bool ParseFiniteDouble(std::string_view text, double* value) {
  if (text.empty()) return false;
  auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), *value,
                                   std::chars_format::fixed);
  return ec == std::errc() && end == text.data() + text.size() && std::isfinite(*value);
}

// Digits before and after the decimal point of a number ParseFiniteDouble
// accepted ([-]digits[.digits]).
std::pair<size_t, size_t> DigitCounts(std::string_view text) {
  if (!text.empty() && text.front() == '-') text.remove_prefix(1);
  const size_t point = text.find('.');
  if (point == std::string_view::npos) return {text.size(), 0};
  return {point, text.size() - point - 1};
}

}  // namespace

const char* LineErrorName(LineError error) {
  switch (error) {
    case LineError::kNone: return "none";
    case LineError::kNoStart: return "no_start";
    case LineError::kNoChecksum: return "no_checksum";
    case LineError::kBadChecksum: return "bad_checksum";
    case LineError::kUnknownTag: return "unknown_tag";
    case LineError::kFieldCount: return "field_count";
    case LineError::kBadNumber: return "bad_number";
    case LineError::kOutOfRange: return "out_of_range";
    case LineError::kTooLong: return "too_long";
    case LineError::kTooManyDigits: return "too_many_digits";
    case LineError::kCount_: break;
  }
  return "unknown";
}

uint8_t LineChecksum(std::string_view body) {
  uint8_t sum = 0;
  for (char c : body) sum ^= static_cast<uint8_t>(c);
  return sum;
}

Result<PowerLine> ParsePowerLine(std::string_view line, LineError* error,
                                 std::optional<uint32_t>* sequence) {
  if (error != nullptr) *error = LineError::kNone;
  if (sequence != nullptr) sequence->reset();
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  if (line.size() > kMaxLineBytes) {
    return Fail(LineError::kTooLong, error,
                fmt::format("line of {} bytes, longer than {}", line.size(), kMaxLineBytes));
  }
  if (line.empty() || line.front() != '$') {
    return Fail(LineError::kNoStart, error, "column 0: line does not start with '$'");
  }
  const size_t star = line.rfind('*');
  if (star == std::string_view::npos || line.size() - star != 3) {
    return Fail(LineError::kNoChecksum, error,
                fmt::format("column {}: no '*XX' checksum at the end (partial line?)",
                            line.size()));
  }
  const int hi = HexValue(line[star + 1]);
  const int lo = HexValue(line[star + 2]);
  if (hi < 0 || lo < 0) {
    return Fail(LineError::kNoChecksum, error,
                fmt::format("column {}: checksum is not two hex digits", star + 1));
  }
  const std::string_view body = line.substr(1, star - 1);
  const uint8_t expected = LineChecksum(body);
  if (expected != static_cast<uint8_t>(hi * 16 + lo)) {
    return Fail(LineError::kBadChecksum, error,
                fmt::format("column {}: checksum {:02X}, computed {:02X}", star + 1, hi * 16 + lo,
                            expected));
  }

  std::array<std::string_view, 6> fields;
  std::array<size_t, 6> columns{};
  size_t count = 0;
  size_t begin = 0;
  while (true) {
    const size_t comma = body.find(',', begin);
    const size_t end = comma == std::string_view::npos ? body.size() : comma;
    if (count == fields.size()) {
      return Fail(LineError::kFieldCount, error, "more than 5 fields");
    }
    fields[count] = body.substr(begin, end - begin);
    columns[count] = begin + 1;  // +1 for the '$'
    ++count;
    if (comma == std::string_view::npos) break;
    begin = comma + 1;
  }

  PowerLine out;
  if (fields[0] == "PWR") {
    out.kind = PowerLine::Kind::kEngineering;
  } else if (fields[0] == "PWRRAW") {
    out.kind = PowerLine::Kind::kRaw;
  } else {
    return Fail(LineError::kUnknownTag, error,
                fmt::format("column 1: unknown tag '{}'", fields[0]));
  }
  if (count != 5) {
    return Fail(LineError::kFieldCount, error,
                fmt::format("{} fields, expected 5 ({},seq,t_us,a,b)", count, fields[0]));
  }
  auto bad = [&](int i, const char* what) {
    return Fail(LineError::kBadNumber, error,
                fmt::format("column {}: {} '{}' is not {}", columns[i],
                            i == 1 ? "sequence" : i == 2 ? "t_us" : "value", fields[i], what));
  };
  if (!ParseInt(fields[1], &out.sequence)) return bad(1, "an unsigned 32-bit integer");
  if (sequence != nullptr) *sequence = out.sequence;
  if (!ParseInt(fields[2], &out.module_time_us)) return bad(2, "an unsigned 32-bit integer");
  if (out.kind == PowerLine::Kind::kEngineering) {
    if (!ParseFiniteDouble(fields[3], &out.voltage_V)) return bad(3, "a finite decimal number");
    if (!ParseFiniteDouble(fields[4], &out.current_A)) return bad(4, "a finite decimal number");
    for (int i : {3, 4}) {
      const auto [integer, fraction] = DigitCounts(fields[i]);
      if (integer > kMaxIntegerDigits || fraction > kMaxFractionDigits) {
        return Fail(LineError::kTooManyDigits, error,
                    fmt::format("column {}: value '{}' has {} digits before the point and {} "
                                "after, at most {} and {} allowed",
                                columns[i], fields[i].size() > 24
                                                ? std::string(fields[i].substr(0, 20)) + "..."
                                                : std::string(fields[i]),
                                integer, fraction, kMaxIntegerDigits, kMaxFractionDigits));
      }
    }
  } else {
    if (!ParseInt(fields[3], &out.voltage_code)) return bad(3, "an integer ADC code");
    if (!ParseInt(fields[4], &out.current_code)) return bad(4, "an integer ADC code");
  }
  return out;
}

std::string WithChecksum(std::string_view dollar_body) {
  const std::string_view body = dollar_body.empty() ? dollar_body : dollar_body.substr(1);
  return fmt::format("{}*{:02X}", dollar_body, LineChecksum(body));
}

std::string FormatPowerLine(const PowerLine& line, int precision) {
  if (line.kind == PowerLine::Kind::kRaw) {
    return WithChecksum(fmt::format("$PWRRAW,{},{},{},{}", line.sequence, line.module_time_us,
                                    line.voltage_code, line.current_code));
  }
  // More fraction digits than the parser accepts would make a line it rejects.
  precision = std::clamp(precision, 0, static_cast<int>(kMaxFractionDigits));
  return WithChecksum(fmt::format("$PWR,{},{},{:.{}f},{:.{}f}", line.sequence,
                                  line.module_time_us, line.voltage_V, precision,
                                  line.current_A, precision));
}

Status CurrentTransducer::Validate() const {
  if (!(std::isfinite(sensitivity_V_per_A) && sensitivity_V_per_A != 0.0)) {
    return InvalidArgumentError("current sensor sensitivity_V_per_A must be finite and non-zero");
  }
  if (!std::isfinite(offset_V)) {
    return InvalidArgumentError("current sensor offset_V must be finite");
  }
  if (!(std::isfinite(range_A) && range_A > 0.0)) {
    return InvalidArgumentError("current sensor range_A must be positive");
  }
  return Status::Ok();
}

Result<double> CurrentTransducer::CurrentFromVolts(double output_V) const {
  if (!std::isfinite(output_V)) return InvalidArgumentError("current sensor output is not finite");
  const double current_A = (output_V - offset_V) / sensitivity_V_per_A;
  if (std::abs(current_A) > range_A) {
    return OutOfRangeError(fmt::format("current {:.3f} A beyond the sensor's ±{:g} A range",
                                       current_A, range_A));
  }
  return current_A;
}

CurrentTransducer Acs712_05B() { return {0.185, 2.5, 5.0}; }
CurrentTransducer Acs712_20A() { return {0.100, 2.5, 20.0}; }
CurrentTransducer Acs712_30A() { return {0.066, 2.5, 30.0}; }
CurrentTransducer LemGhs10Sme() { return {0.080, 2.5, 25.0}; }

Status AdcScaling::Validate() const {
  if (bits < 2 || bits > 32) {
    return InvalidArgumentError(fmt::format("adc bits {} not in [2, 32]", bits));
  }
  if (!(std::isfinite(full_scale_V) && full_scale_V > 0.0)) {
    return InvalidArgumentError("adc full_scale_V must be positive");
  }
  if (!(std::isfinite(divider_ratio) && divider_ratio > 0.0)) {
    return InvalidArgumentError("voltage divider_ratio must be positive");
  }
  return current.Validate();
}

Result<double> AdcScaling::CodeToVolts(int64_t code) const {
  const int64_t span = int64_t{1} << (is_signed ? bits - 1 : bits);
  const int64_t lo = is_signed ? -span : 0;
  const int64_t hi = span - 1;
  if (code < lo || code > hi) {
    return OutOfRangeError(fmt::format("ADC code {} outside [{}, {}]", code, lo, hi));
  }
  return static_cast<double>(code) * full_scale_V / static_cast<double>(span);
}

Status ReadingLimits::Validate() const {
  if (!(min_voltage_V < max_voltage_V)) {
    return InvalidArgumentError("min_voltage_V must be below max_voltage_V");
  }
  if (!(max_abs_current_A > 0.0)) return InvalidArgumentError("max_abs_current_A must be positive");
  return Status::Ok();
}

Result<PowerReading> ToReading(const PowerLine& line, const AdcScaling& scaling,
                               double current_offset_A, const ReadingLimits& limits) {
  PowerReading r;
  if (line.kind == PowerLine::Kind::kRaw) {
    Result<double> v_adc = scaling.CodeToVolts(line.voltage_code);
    if (!v_adc.ok()) return Status(v_adc.status().code(), "voltage " + v_adc.status().message());
    Result<double> i_adc = scaling.CodeToVolts(line.current_code);
    if (!i_adc.ok()) return Status(i_adc.status().code(), "current " + i_adc.status().message());
    Result<double> current = scaling.current.CurrentFromVolts(*i_adc);
    if (!current.ok()) return current.status();
    r.voltage_V = *v_adc * scaling.divider_ratio;
    r.current_A = *current;
  } else {
    r.voltage_V = line.voltage_V;
    r.current_A = line.current_A - current_offset_A;
  }
  if (r.voltage_V < limits.min_voltage_V || r.voltage_V > limits.max_voltage_V) {
    return OutOfRangeError(fmt::format("voltage {:.4f} V outside [{:g}, {:g}] V", r.voltage_V,
                                       limits.min_voltage_V, limits.max_voltage_V));
  }
  if (std::abs(r.current_A) > limits.max_abs_current_A) {
    return OutOfRangeError(fmt::format("current {:.4f} A beyond ±{:g} A", r.current_A,
                                       limits.max_abs_current_A));
  }
  return r;
}

SequenceTracker::Verdict SequenceTracker::Observe(uint32_t sequence) {
  if (!have_last_) {
    have_last_ = true;
    last_ = sequence;
    return Verdict::kAccept;
  }
  const int64_t d = static_cast<int32_t>(sequence - last_);
  if (d >= 1 && d <= static_cast<int64_t>(max_gap_) + 1) {
    dropped_ += static_cast<uint64_t>(d - 1);
    last_ = sequence;
    consecutive_late_ = 0;
    return Verdict::kAccept;
  }
  // Three "late" lines in a row are not reordering but a module that
  // restarted with a counter just below the old one.
  if (d <= 0 && -d <= static_cast<int64_t>(reorder_window_) && consecutive_late_ < 2) {
    ++consecutive_late_;
    ++late_;
    return Verdict::kLate;
  }
  ++restarts_;
  consecutive_late_ = 0;
  last_ = sequence;
  return Verdict::kRestart;
}

int64_t ModuleClock::Map(uint32_t module_time_us, int64_t receive_utime) {
  if (!have_last_) {
    have_last_ = true;
    last_module_us_ = module_time_us;
    unwrapped_us_ = module_time_us;
    offset_us_ = receive_utime - unwrapped_us_;
    rise_budget_us_ = 0.0;
    return receive_utime;
  }
  const int64_t delta = static_cast<int32_t>(module_time_us - last_module_us_);
  last_module_us_ = module_time_us;
  unwrapped_us_ += delta;
  const int64_t observed = receive_utime - unwrapped_us_;
  if (delta > 0) rise_budget_us_ += static_cast<double>(delta) * max_drift_ppm_ * 1e-6;
  if (observed <= offset_us_) {
    offset_us_ = observed;
    rise_budget_us_ = 0.0;
  } else {
    const int64_t rise = std::min<int64_t>(observed - offset_us_,
                                           static_cast<int64_t>(rise_budget_us_));
    offset_us_ += rise;
    rise_budget_us_ -= static_cast<double>(rise);
  }
  return unwrapped_us_ + offset_us_;
}

}  // namespace samara::power_module
