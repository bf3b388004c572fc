#include "lib/inputs/model_files.h"

#include <cmath>

#include <fmt/format.h>

#include "lib/inputs/json_file.h"
#include "lib/inputs/ranges.h"

namespace samara::inputs {
namespace {

// `converged: false` in a fit's JSON: the fit did not identify.
bool SaysIdentified(const nlohmann::json& object) {
  const auto it = object.find("converged");
  return it == object.end() || !it->is_boolean() || it->get<bool>();
}

// A key of a model file: where its value goes and what it must satisfy.
struct Key {
  const char* name;
  double* value;
  NumberCheck check;
  PlausibleRange range;
  const char* hint;
};

Status ReadKeys(const nlohmann::json& object, const std::string& source,
                const std::vector<Key>& keys) {
  for (const Key& key : keys) {
    Result<double> value =
        RequirePlausibleNumber(object, key.name, source, key.check, key.range, key.hint);
    if (!value.ok()) return value.status();
    *key.value = *value;
  }
  return Status::Ok();
}

template <typename T, typename FromJson>
Result<T> LoadFile(const std::string& path, FromJson from_json) {
  Result<nlohmann::json> object = ReadJsonObject(path);
  if (!object.ok()) return object.status();
  return from_json(*object, path);
}

}  // namespace

Result<models::MotorConstants> MotorFromJson(const nlohmann::json& object,
                                             const std::string& source) {
  constexpr const char* kHint = "(expected the JSON that `samara sysid motor --json` writes)";
  models::MotorConstants motor{0.0, 0.0};
  SAMARA_RETURN_IF_ERROR(ReadKeys(
      object, source,
      {{"k_m", &motor.k_m_V_s_per_rad, NumberCheck::kPositive, ranges::kMotorConstant, kHint},
       {"R_m", &motor.R_m_ohm, NumberCheck::kPositive, ranges::kResistance, kHint}}));
  return motor;
}

Result<models::MotorConstants> LoadMotorModel(const std::string& path) {
  return LoadFile<models::MotorConstants>(path, MotorFromJson);
}

std::vector<sysid::QuantityRange> DataRangeFromJson(const nlohmann::json& object) {
  std::vector<sysid::QuantityRange> out;
  const auto it = object.find("data_range");
  if (it == object.end() || !it->is_object()) return out;
  for (auto item = it->begin(); item != it->end(); ++item) {
    const nlohmann::json& range = item.value();
    if (!range.is_object()) continue;
    const auto lo = range.find("min"), hi = range.find("max"), unit = range.find("unit");
    if (lo == range.end() || hi == range.end() || !lo->is_number() || !hi->is_number()) continue;
    const double min = lo->get<double>(), max = hi->get<double>();
    if (!std::isfinite(min) || !std::isfinite(max) || min > max) continue;
    out.push_back({item.key(),
                   unit != range.end() && unit->is_string() ? unit->get<std::string>() : "", min,
                   max});
  }
  return out;
}

Result<PropellerModelFile> PropellerModelFromJson(const nlohmann::json& object,
                                                  const std::string& source) {
  constexpr const char* kHint = "(expected the JSON that `samara sysid prop --json` writes)";
  constexpr const char* kTorqueHint =
      "(the propeller was fitted to thrust only; fit it with --motor, or give a `torque` "
      "column, to get the torque coefficients)";
  PropellerModelFile file;
  SAMARA_RETURN_IF_ERROR(ReadKeys(
      object, source,
      {{"c1", &file.coefficients.c1, NumberCheck::kPositive, ranges::kC1, kHint},
       {"c2", &file.coefficients.c2, NumberCheck::kPositive, ranges::kC2, kHint},
       {"c3", &file.coefficients.c3, NumberCheck::kPositive, ranges::kC3, kTorqueHint},
       {"kappa_p", &file.coefficients.kappa_p, NumberCheck::kNonNegative, ranges::kKappa,
        kTorqueHint},
       {"radius", &file.spec.radius_m, NumberCheck::kPositive, ranges::kRadius, kHint},
       {"rho", &file.spec.rho_kg_per_m3, NumberCheck::kPositive, ranges::kAirDensity, kHint}}));
  file.data_range = DataRangeFromJson(object);
  file.identified = SaysIdentified(object);
  if (object.contains("k_m") || object.contains("R_m")) {
    Result<models::MotorConstants> motor = MotorFromJson(object, source);
    if (!motor.ok()) return motor.status();
    file.motor = *motor;
  }
  return file;
}

Result<PropellerModelFile> LoadPropellerModel(const std::string& path) {
  return LoadFile<PropellerModelFile>(path, PropellerModelFromJson);
}

Result<LiftDragModelFile> LiftDragModelFromJson(const nlohmann::json& object,
                                                const std::string& source) {
  constexpr const char* kHint = "(expected the JSON that `samara sysid wing --json` writes)";
  LiftDragModelFile file;
  SAMARA_RETURN_IF_ERROR(
      ReadKeys(object, source,
               {{"C_L0", &file.coefficients.C_L0, NumberCheck::kFinite, ranges::kLiftDrag, kHint},
                {"C_L1", &file.coefficients.C_L1, NumberCheck::kFinite, ranges::kLiftDrag, kHint},
                {"C_D0", &file.coefficients.C_D0, NumberCheck::kFinite, ranges::kLiftDrag, kHint},
                {"C_D1", &file.coefficients.C_D1, NumberCheck::kFinite, ranges::kLiftDrag, kHint},
                {"rho", &file.rho, NumberCheck::kPositive, ranges::kAirDensity, kHint}}));
  file.data_range = DataRangeFromJson(object);
  file.identified = SaysIdentified(object);
  return file;
}

Result<LiftDragModelFile> LoadLiftDragModel(const std::string& path) {
  return LoadFile<LiftDragModelFile>(path, LiftDragModelFromJson);
}

}  // namespace samara::inputs
