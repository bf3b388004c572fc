#include "drivers/tachometer/line_protocol.h"

#include <charconv>
#include <cmath>

#include <fmt/format.h>

namespace samara::tachometer {

Result<SpeedUnit> ParseSpeedUnit(std::string_view text) {
  if (text == "rpm") return SpeedUnit::kRpm;
  if (text == "rad/s" || text == "rad_per_s") return SpeedUnit::kRadPerS;
  if (text == "hz" || text == "Hz") return SpeedUnit::kHz;
  return InvalidArgumentError(fmt::format("unit '{}' is none of rpm, rad/s, hz", text));
}

const char* SpeedUnitName(SpeedUnit unit) {
  switch (unit) {
    case SpeedUnit::kRpm: return "rpm";
    case SpeedUnit::kRadPerS: return "rad/s";
    case SpeedUnit::kHz: return "hz";
  }
  return "unknown";
}

double ToRadPerS(double value, SpeedUnit unit) {
  constexpr double kTwoPi = 2.0 * 3.14159265358979323846;
  switch (unit) {
    case SpeedUnit::kRpm: return value * kTwoPi / 60.0;
    case SpeedUnit::kRadPerS: return value;
    case SpeedUnit::kHz: return value * kTwoPi;
  }
  return value;
}

Result<double> ParseSpeedLine(std::string_view line, SpeedUnit unit, double max_rad_per_s) {
  size_t begin = 0;
  size_t end = line.size();
  auto blank = [](char c) { return c == ' ' || c == '\t' || c == '\r'; };
  while (begin < end && blank(line[begin])) ++begin;
  while (end > begin && blank(line[end - 1])) --end;
  if (begin == end) return InvalidArgumentError("empty line");
  double value = 0.0;
  const char* first = line.data() + begin;
  const char* last = line.data() + end;
  auto [ptr, ec] = std::from_chars(first, last, value, std::chars_format::general);
  if (ec == std::errc::result_out_of_range) {
    return OutOfRangeError(fmt::format("column {}: number out of range", begin));
  }
  if (ec != std::errc() || ptr != last) {
    const size_t column = ec != std::errc() ? begin : static_cast<size_t>(ptr - line.data());
    return InvalidArgumentError(fmt::format("column {}: not a decimal number", column));
  }
  if (!std::isfinite(value)) {
    return InvalidArgumentError(fmt::format("column {}: not a finite number", begin));
  }
  if (value < 0.0) {
    return OutOfRangeError(fmt::format("negative speed {:g} {}", value, SpeedUnitName(unit)));
  }
  const double omega = ToRadPerS(value, unit);
  if (omega > max_rad_per_s) {
    return OutOfRangeError(fmt::format("speed {:g} {} above the limit of {:g} rad/s", value,
                                       SpeedUnitName(unit), max_rad_per_s));
  }
  return omega;
}

}  // namespace samara::tachometer
