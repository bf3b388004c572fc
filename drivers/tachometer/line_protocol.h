// Generic line tachometer: one number per line (an optical sensor on a
// microcontroller, a frequency counter's serial output). Pure parsing.
#pragma once

#include <string_view>

#include "lib/common/status.h"

namespace samara::tachometer {

enum class SpeedUnit { kRpm, kRadPerS, kHz };

/// "rpm", "rad/s" (also "rad_per_s"), "hz" (revolutions per second).
Result<SpeedUnit> ParseSpeedUnit(std::string_view text);
const char* SpeedUnitName(SpeedUnit unit);
double ToRadPerS(double value, SpeedUnit unit);

/// Parses one line (terminator already removed; surrounding blanks and a
/// trailing CR tolerated) as a finite, non-negative decimal speed below
/// `max_rad_per_s` and returns it in rad/s. kInvalidArgument names the
/// column of the first bad character; kOutOfRange for a negative or too
/// large value.
Result<double> ParseSpeedLine(std::string_view line, SpeedUnit unit, double max_rad_per_s);

}  // namespace samara::tachometer
