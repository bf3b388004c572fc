// Inputs of the identification and model commands that are more than one
// column: wing geometries from a station table, and the motor.json /
// prop.json files that `sysid motor` and `sysid prop` write. Errors name
// the file, line and column, or the file and key.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "lib/common/csv_reader.h"
#include "lib/common/status.h"
#include "lib/models/dc_motor.h"
#include "lib/models/propeller.h"
#include "lib/models/wing_geometry.h"

namespace samara::cli {

/// A wing geometry with the first CSV line of its stations.
struct LoadedWing {
  models::WingGeometry geometry;
  int first_line = 0;
};

/// Every wing of a `wing,r,chord` table, in order of first appearance.
/// A wing's stations must be consecutive rows, root → tip (r strictly
/// increasing), r ≥ 0, chord ≥ 0 and some chord > 0, at least 2 stations.
Result<std::vector<LoadedWing>> LoadWingGeometries(const CsvTable& table);

/// The names of `wings`, comma-separated, for "(found: A, B)" messages.
std::string WingNames(const std::vector<LoadedWing>& wings);

/// k_m and R_m of a motor.json (keys `k_m`, `R_m`, both finite and > 0).
Result<models::MotorConstants> MotorFromJson(const nlohmann::json& object,
                                             const std::string& source);

/// What `model prop` needs: the coefficients, the spec and, when the fit
/// was motor-driven, the motor.
struct PropellerModelFile {
  models::PropellerCoefficients<double> coefficients;
  models::PropellerSpec spec;
  std::optional<models::MotorConstants> motor;
};

/// Reads c1, c2, c3, kappa_p, radius, rho and, when present, k_m and R_m.
/// c3 and kappa_p are required: a thrust-only fit (no torque) cannot drive
/// the steady state, and the message says so.
Result<PropellerModelFile> PropellerModelFromJson(const nlohmann::json& object,
                                                  const std::string& source);

}  // namespace samara::cli
