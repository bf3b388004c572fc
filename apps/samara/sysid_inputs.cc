#include "apps/samara/sysid_inputs.h"

#include <fmt/format.h>

#include "apps/samara/json_output.h"

namespace samara::cli {

Result<std::vector<LoadedWing>> LoadWingGeometries(const CsvTable& table) {
  Result<std::vector<std::string>> names = table.RequireStringColumn("wing");
  if (!names.ok()) return names.status();
  Result<std::vector<double>> r = table.RequireColumn("r", ColumnCheck::kNonNegative);
  if (!r.ok()) return r.status();
  Result<std::vector<double>> chord = table.RequireColumn("chord", ColumnCheck::kNonNegative);
  if (!chord.ok()) return chord.status();

  std::vector<LoadedWing> wings;
  std::size_t row = 0;
  while (row < names->size()) {
    const std::string& name = (*names)[row];
    for (const LoadedWing& done : wings) {
      if (done.geometry.name() == name) {
        return table.CellError(
            StatusCode::kInvalidArgument, row, "wing",
            fmt::format("stations of wing '{}' resume after another wing's (they started on "
                        "line {}); keep each wing's stations together, root to tip",
                        name, done.first_line));
      }
    }
    const std::size_t first = row;
    std::vector<double> wing_r, wing_chord;
    for (; row < names->size() && (*names)[row] == name; ++row) {
      if (!wing_r.empty() && !((*r)[row] > wing_r.back())) {
        return table.CellError(
            StatusCode::kOutOfRange, row, "r",
            fmt::format("{} m is not beyond the previous station ({} m) of wing '{}'; "
                        "list stations root to tip",
                        (*r)[row], wing_r.back(), name));
      }
      wing_r.push_back((*r)[row]);
      wing_chord.push_back((*chord)[row]);
    }
    if (wing_r.size() < 2) {
      return table.CellError(StatusCode::kInvalidArgument, first, "wing",
                             fmt::format("wing '{}' has 1 station; it needs at least 2 (root "
                                         "and tip)",
                                         name));
    }
    Result<models::WingGeometry> geometry =
        models::WingGeometry::FromStations(name, std::move(wing_r), std::move(wing_chord));
    if (!geometry.ok()) {
      return Status(geometry.status().code(),
                    fmt::format("{}: {}", table.Where(first), geometry.status().message()));
    }
    wings.push_back({std::move(geometry).value(), table.line(first)});
  }
  return wings;
}

std::string WingNames(const std::vector<LoadedWing>& wings) {
  std::string names;
  for (const LoadedWing& wing : wings) {
    if (!names.empty()) names += ", ";
    names += wing.geometry.name();
  }
  return names;
}

Result<models::MotorConstants> MotorFromJson(const nlohmann::json& object,
                                             const std::string& source) {
  constexpr const char* kHint = "(expected the JSON that `samara sysid motor --json` writes)";
  Result<double> k_m = RequireNumber(object, "k_m", source, NumberCheck::kPositive, kHint);
  if (!k_m.ok()) return k_m.status();
  Result<double> R_m = RequireNumber(object, "R_m", source, NumberCheck::kPositive, kHint);
  if (!R_m.ok()) return R_m.status();
  return models::MotorConstants{*k_m, *R_m};
}

Result<PropellerModelFile> PropellerModelFromJson(const nlohmann::json& object,
                                                  const std::string& source) {
  constexpr const char* kHint = "(expected the JSON that `samara sysid prop --json` writes)";
  constexpr const char* kTorqueHint =
      "(the propeller was fitted to thrust only; fit it with --motor, or give a `torque` "
      "column, to get the torque coefficients)";
  PropellerModelFile file;
  struct Key {
    const char* name;
    double* value;
    NumberCheck check;
    const char* hint;
  };
  const Key keys[] = {
      {"c1", &file.coefficients.c1, NumberCheck::kPositive, kHint},
      {"c2", &file.coefficients.c2, NumberCheck::kPositive, kHint},
      {"c3", &file.coefficients.c3, NumberCheck::kPositive, kTorqueHint},
      {"kappa_p", &file.coefficients.kappa_p, NumberCheck::kNonNegative, kTorqueHint},
      {"radius", &file.spec.radius_m, NumberCheck::kPositive, kHint},
      {"rho", &file.spec.rho_kg_per_m3, NumberCheck::kPositive, kHint},
  };
  for (const Key& key : keys) {
    Result<double> value = RequireNumber(object, key.name, source, key.check, key.hint);
    if (!value.ok()) return value.status();
    *key.value = *value;
  }
  if (object.contains("k_m") || object.contains("R_m")) {
    Result<models::MotorConstants> motor = MotorFromJson(object, source);
    if (!motor.ok()) return motor.status();
    file.motor = *motor;
  }
  return file;
}

}  // namespace samara::cli
