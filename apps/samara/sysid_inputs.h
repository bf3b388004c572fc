// Inputs of the identification and model commands that are more than one
// column: wing geometries from a station table, and the motor.json /
// prop.json files that `sysid motor` and `sysid prop` write. Errors name
// the file, line and column, or the file and key.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "lib/common/csv_reader.h"
#include "lib/common/status.h"
#include "lib/models/dc_motor.h"
#include "lib/models/propeller.h"
#include "lib/models/lift_drag.h"
#include "lib/models/revolving_wing.h"
#include "lib/models/wing_geometry.h"
#include "lib/sysid/fit_types.h"

namespace samara::cli {

/// The plausible physical range of an input quantity (README, "Input
/// ranges"): wide enough for any bench this tool serves, narrow enough that
/// a value like 1e308 (a unit mix-up, a corrupt cell) is refused before a
/// fit turns it into NaN. Bounds are inclusive.
struct PlausibleRange {
  double min = 0.0;
  double max = 0.0;
  const char* unit = "";
};

namespace ranges {
inline constexpr PlausibleRange kOmega{0.0, 2e4, "rad/s"};          // ≈ 190,000 rpm
inline constexpr PlausibleRange kThrust{-1e3, 1e3, "N"};
inline constexpr PlausibleRange kTorque{-1e2, 1e2, "N·m"};
inline constexpr PlausibleRange kVoltage{-1e2, 1e2, "V"};
inline constexpr PlausibleRange kCurrent{-1e2, 1e2, "A"};
inline constexpr PlausibleRange kFreeStream{0.0, 1e2, "m/s"};
inline constexpr PlausibleRange kPitch{-90.0, 90.0, "deg"};          // open: checked apart
inline constexpr PlausibleRange kThrustCoefficient{-10.0, 10.0, "N·s²"};
inline constexpr PlausibleRange kTorqueCoefficient{-10.0, 10.0, "N·m·s²"};
inline constexpr PlausibleRange kThrustCoefficientSe{0.0, 10.0, "N·s²"};
inline constexpr PlausibleRange kTorqueCoefficientSe{0.0, 10.0, "N·m·s²"};
inline constexpr PlausibleRange kRadius{0.0, 10.0, "m"};             // wing stations, propeller
inline constexpr PlausibleRange kChord{0.0, 10.0, "m"};
inline constexpr PlausibleRange kAirDensity{0.0, 20.0, "kg/m³"};
inline constexpr PlausibleRange kMotorConstant{0.0, 10.0, "V·s/rad"};
inline constexpr PlausibleRange kResistance{0.0, 1e4, "Ω"};
inline constexpr PlausibleRange kLiftDrag{-10.0, 10.0, "-"};         // C_L0, C_L1, C_D0, C_D1
inline constexpr PlausibleRange kC1{0.0, 1e3, "N·s²"};
inline constexpr PlausibleRange kC2{0.0, 1e2, "-"};
inline constexpr PlausibleRange kC3{0.0, 1e3, "N·m·s²"};
inline constexpr PlausibleRange kKappa{0.0, 1e2, "-"};
}  // namespace ranges

/// "1e+308 rad/s is outside the plausible range 0 to 20000 rad/s".
std::string OutsideRangeText(double value, const PlausibleRange& range);

/// OUT_OF_RANGE naming file:line, the column, the value and the range for
/// the first of `values` (column `column` of `table`) outside `range`.
Status CheckRange(const CsvTable& table, std::string_view column,
                  const std::vector<double>& values, const PlausibleRange& range);

/// A wing geometry with the first CSV line of its stations.
struct LoadedWing {
  models::WingGeometry geometry;
  int first_line = 0;
};

/// Every wing of a `wing,r,chord` table, in order of first appearance.
/// A wing's stations must be consecutive rows, root → tip (r strictly
/// increasing), r and chord within ranges::kRadius, kChord, some chord > 0,
/// at least 2 stations.
Result<std::vector<LoadedWing>> LoadWingGeometries(const CsvTable& table);

/// The names of `wings`, comma-separated, for "(found: A, B)" messages.
std::string WingNames(const std::vector<LoadedWing>& wings);

/// k_m and R_m of a motor.json (keys `k_m`, `R_m`, both > 0 and within
/// ranges::kMotorConstant, kResistance).
Result<models::MotorConstants> MotorFromJson(const nlohmann::json& object,
                                             const std::string& source);

/// A fit's `data_range` as `sysid` writes it: {quantity: {min, max, unit}}.
std::vector<sysid::QuantityRange> DataRangeFromJson(const nlohmann::json& object);

/// What `model prop` needs: the coefficients, the spec and, when the fit
/// was motor-driven, the motor; and the range of the data it was made from.
struct PropellerModelFile {
  models::PropellerCoefficients<double> coefficients;
  models::PropellerSpec spec;
  std::optional<models::MotorConstants> motor;
  std::vector<sysid::QuantityRange> data_range;
  bool identified = true;  ///< false when the fit said `converged: false`
};

/// Reads c1, c2, c3, kappa_p, radius, rho and, when present, k_m and R_m.
/// c3 and kappa_p are required: a thrust-only fit (no torque) cannot drive
/// the steady state, and the message says so.
Result<PropellerModelFile> PropellerModelFromJson(const nlohmann::json& object,
                                                  const std::string& source);

/// What `model wing --lift-drag` reads from the JSON `sysid wing` wrote.
struct LiftDragModelFile {
  models::LiftDragCoefficients<double> coefficients;
  double rho = models::kAirDensity20C;
  std::vector<sysid::QuantityRange> data_range;
  bool identified = true;
};
Result<LiftDragModelFile> LiftDragModelFromJson(const nlohmann::json& object,
                                                const std::string& source);

}  // namespace samara::cli
