// The model files the commands read: motor.json, prop.json and wing.json,
// as `samara sysid motor|prop|wing --json` write them. Every number is
// checked (finite, sign, plausible range); errors name the file and the key.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "lib/common/status.h"
#include "lib/models/dc_motor.h"
#include "lib/models/lift_drag.h"
#include "lib/models/propeller.h"
#include "lib/models/revolving_wing.h"
#include "lib/sysid/fit_types.h"

namespace samara::inputs {

/// k_m and R_m of a motor.json (keys `k_m`, `R_m`, both > 0 and within
/// ranges::kMotorConstant, kResistance).
Result<models::MotorConstants> MotorFromJson(const nlohmann::json& object,
                                             const std::string& source);
/// MotorFromJson of the file `path`.
Result<models::MotorConstants> LoadMotorModel(const std::string& path);

/// A fit's `data_range` as `sysid` writes it: {quantity: {min, max, unit}};
/// entries that are not finite numbers with min ≤ max are skipped.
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
/// PropellerModelFromJson of the file `path`.
Result<PropellerModelFile> LoadPropellerModel(const std::string& path);

/// What `model wing --lift-drag` reads from the JSON `sysid wing` wrote.
struct LiftDragModelFile {
  models::LiftDragCoefficients<double> coefficients;
  double rho = models::kAirDensity20C;
  std::vector<sysid::QuantityRange> data_range;
  bool identified = true;
};
Result<LiftDragModelFile> LiftDragModelFromJson(const nlohmann::json& object,
                                                const std::string& source);
/// LiftDragModelFromJson of the file `path`.
Result<LiftDragModelFile> LoadLiftDragModel(const std::string& path);

}  // namespace samara::inputs
