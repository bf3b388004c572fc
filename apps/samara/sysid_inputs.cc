#include "apps/samara/sysid_inputs.h"

#include <cmath>

#include <fmt/format.h>

#include "apps/samara/json_output.h"

namespace samara::cli {
namespace {

// A number of a JSON file that must also be plausible.
Result<double> RequirePlausible(const nlohmann::json& object, const char* key,
                                const std::string& source, NumberCheck check,
                                const PlausibleRange& range, std::string_view hint) {
  Result<double> value = RequireNumber(object, key, source, check, hint);
  if (!value.ok()) return value;
  if (*value < range.min || *value > range.max) {
    return OutOfRangeError(
        fmt::format("{}: key '{}': {}", source, key, OutsideRangeText(*value, range)));
  }
  return value;
}

// `converged: false` in a fit's JSON: the fit did not identify.
bool SaysIdentified(const nlohmann::json& object) {
  const auto it = object.find("converged");
  return it == object.end() || !it->is_boolean() || it->get<bool>();
}

}  // namespace

std::string OutsideRangeText(double value, const PlausibleRange& range) {
  return fmt::format("{:g} {} is outside the plausible range {:g} to {:g} {}", value, range.unit,
                     range.min, range.max, range.unit);
}

Status CheckRange(const CsvTable& table, std::string_view column,
                  const std::vector<double>& values, const PlausibleRange& range) {
  for (std::size_t row = 0; row < values.size(); ++row) {
    if (values[row] < range.min || values[row] > range.max) {
      return table.CellError(StatusCode::kOutOfRange, row, column,
                             OutsideRangeText(values[row], range));
    }
  }
  return Status::Ok();
}

Result<std::vector<LoadedWing>> LoadWingGeometries(const CsvTable& table) {
  Result<std::vector<std::string>> names = table.RequireStringColumn("wing");
  if (!names.ok()) return names.status();
  Result<std::vector<double>> r = table.RequireColumn("r", ColumnCheck::kNonNegative);
  if (!r.ok()) return r.status();
  Result<std::vector<double>> chord = table.RequireColumn("chord", ColumnCheck::kNonNegative);
  if (!chord.ok()) return chord.status();
  SAMARA_RETURN_IF_ERROR(CheckRange(table, "r", *r, ranges::kRadius));
  SAMARA_RETURN_IF_ERROR(CheckRange(table, "chord", *chord, ranges::kChord));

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
  Result<double> k_m =
      RequirePlausible(object, "k_m", source, NumberCheck::kPositive, ranges::kMotorConstant, kHint);
  if (!k_m.ok()) return k_m.status();
  Result<double> R_m =
      RequirePlausible(object, "R_m", source, NumberCheck::kPositive, ranges::kResistance, kHint);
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
    PlausibleRange range;
    const char* hint;
  };
  const Key keys[] = {
      {"c1", &file.coefficients.c1, NumberCheck::kPositive, ranges::kC1, kHint},
      {"c2", &file.coefficients.c2, NumberCheck::kPositive, ranges::kC2, kHint},
      {"c3", &file.coefficients.c3, NumberCheck::kPositive, ranges::kC3, kTorqueHint},
      {"kappa_p", &file.coefficients.kappa_p, NumberCheck::kNonNegative, ranges::kKappa, kTorqueHint},
      {"radius", &file.spec.radius_m, NumberCheck::kPositive, ranges::kRadius, kHint},
      {"rho", &file.spec.rho_kg_per_m3, NumberCheck::kPositive, ranges::kAirDensity, kHint},
  };
  for (const Key& key : keys) {
    Result<double> value = RequirePlausible(object, key.name, source, key.check, key.range, key.hint);
    if (!value.ok()) return value.status();
    *key.value = *value;
  }
  file.data_range = DataRangeFromJson(object);
  file.identified = SaysIdentified(object);
  if (object.contains("k_m") || object.contains("R_m")) {
    Result<models::MotorConstants> motor = MotorFromJson(object, source);
    if (!motor.ok()) return motor.status();
    file.motor = *motor;
  }
  return file;
}

std::vector<sysid::QuantityRange> DataRangeFromJson(const nlohmann::json& object) {
  std::vector<sysid::QuantityRange> out;
  const auto it = object.find("data_range");
  if (it == object.end() || !it->is_object()) return out;
  for (const auto& [quantity, range] : it->items()) {
    if (!range.is_object()) continue;
    const auto lo = range.find("min"), hi = range.find("max"), unit = range.find("unit");
    if (lo == range.end() || hi == range.end() || !lo->is_number() || !hi->is_number()) continue;
    const double min = lo->get<double>(), max = hi->get<double>();
    if (!std::isfinite(min) || !std::isfinite(max) || min > max) continue;
    out.push_back({quantity, unit != range.end() && unit->is_string() ? unit->get<std::string>() : "",
                   min, max});
  }
  return out;
}

Result<LiftDragModelFile> LiftDragModelFromJson(const nlohmann::json& object,
                                                const std::string& source) {
  constexpr const char* kHint = "(expected the JSON that `samara sysid wing --json` writes)";
  LiftDragModelFile file;
  struct Key {
    const char* name;
    double* value;
    NumberCheck check;
    PlausibleRange range;
  };
  const Key keys[] = {
      {"C_L0", &file.coefficients.C_L0, NumberCheck::kFinite, ranges::kLiftDrag},
      {"C_L1", &file.coefficients.C_L1, NumberCheck::kFinite, ranges::kLiftDrag},
      {"C_D0", &file.coefficients.C_D0, NumberCheck::kFinite, ranges::kLiftDrag},
      {"C_D1", &file.coefficients.C_D1, NumberCheck::kFinite, ranges::kLiftDrag},
      {"rho", &file.rho, NumberCheck::kPositive, ranges::kAirDensity},
  };
  for (const Key& key : keys) {
    Result<double> value = RequirePlausible(object, key.name, source, key.check, key.range, kHint);
    if (!value.ok()) return value.status();
    *key.value = *value;
  }
  file.data_range = DataRangeFromJson(object);
  file.identified = SaysIdentified(object);
  return file;
}

}  // namespace samara::cli
