// The plausible physical range of every quantity the identification and
// model inputs carry (README, "Input ranges"), and the checks that refuse
// a value outside it naming file:line, the column, the value and the range.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "lib/common/csv_reader.h"
#include "lib/common/status.h"

namespace samara::inputs {

/// Wide enough for any bench this tool serves, narrow enough that a value
/// like 1e308 (a unit mix-up, a corrupt cell) is refused before a fit turns
/// it into NaN. Bounds are inclusive.
struct PlausibleRange {
  double min = 0.0;
  double max = 0.0;
  const char* unit = "";
};

namespace ranges {
inline constexpr PlausibleRange kOmega{0.0, 2e4, "rad/s"};  // ≈ 190,000 rpm
inline constexpr PlausibleRange kThrust{-1e3, 1e3, "N"};
inline constexpr PlausibleRange kTorque{-1e2, 1e2, "N·m"};
inline constexpr PlausibleRange kVoltage{-1e2, 1e2, "V"};
inline constexpr PlausibleRange kCurrent{-1e2, 1e2, "A"};
inline constexpr PlausibleRange kFreeStream{0.0, 1e2, "m/s"};
inline constexpr PlausibleRange kPitch{-90.0, 90.0, "deg"};  // open: checked apart
inline constexpr PlausibleRange kThrustCoefficient{-10.0, 10.0, "N·s²"};
inline constexpr PlausibleRange kTorqueCoefficient{-10.0, 10.0, "N·m·s²"};
inline constexpr PlausibleRange kThrustCoefficientSe{0.0, 10.0, "N·s²"};
inline constexpr PlausibleRange kTorqueCoefficientSe{0.0, 10.0, "N·m·s²"};
inline constexpr PlausibleRange kRadius{0.0, 10.0, "m"};  // wing stations, propeller
inline constexpr PlausibleRange kChord{0.0, 10.0, "m"};
inline constexpr PlausibleRange kAirDensity{0.0, 20.0, "kg/m³"};
inline constexpr PlausibleRange kMotorConstant{0.0, 10.0, "V·s/rad"};
inline constexpr PlausibleRange kResistance{0.0, 1e4, "Ω"};
inline constexpr PlausibleRange kLiftDrag{-10.0, 10.0, "-"};  // C_L0, C_L1, C_D0, C_D1
inline constexpr PlausibleRange kC1{0.0, 1e3, "N·s²"};
inline constexpr PlausibleRange kC2{0.0, 1e2, "-"};
inline constexpr PlausibleRange kC3{0.0, 1e3, "N·m·s²"};
inline constexpr PlausibleRange kKappa{0.0, 1e2, "-"};
}  // namespace ranges

/// "1e+308 rad/s is outside the plausible range 0 to 20000 rad/s".
std::string OutsideRangeText(double value, const PlausibleRange& range);

/// OUT_OF_RANGE naming file:line, the column, the value and the range for
/// the first of `values` (column `column` of `table`) outside `range`.
Status CheckRange(const CsvTable& table, std::string_view column, const std::vector<double>& values,
                  const PlausibleRange& range);

}  // namespace samara::inputs
