#include "lib/design/settings.h"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <Eigen/Dense>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <numbers>
#include <set>

#include "lib/common/file_io.h"
#include "lib/design/chord_polynomial.h"
#include "lib/inputs/json_file.h"

namespace samara::design {
namespace {

namespace fs = std::filesystem;
constexpr double kDeg = std::numbers::pi / 180.0;

std::string WhereIs(const toml::node* node, const std::string& source) {
  if (node == nullptr || !node->source().begin) return source + ": ";
  const auto& b = node->source().begin;
  return fmt::format("{}:{}:{}: ", source, b.line, b.column);
}

// Typed reads of one table; every key read is remembered so that Finish()
// can reject the ones nobody reads (a typo must not leave a default on).
class Reader {
 public:
  Reader(const toml::table* table, std::string source, std::string prefix)
      : table_(table), source_(std::move(source)), prefix_(std::move(prefix)) {}

  bool present() const { return table_ != nullptr; }
  bool Has(std::string_view key) const { return table_ != nullptr && table_->contains(key); }

  std::string Where(std::string_view key) {
    known_.insert(std::string(key));
    const toml::node* node = table_ ? table_->get(key) : nullptr;
    return WhereIs(node ? node : table_, source_) + prefix_ + "." + std::string(key);
  }

  Result<std::optional<double>> Optional(std::string_view key) {
    known_.insert(std::string(key));
    const toml::node* node = table_ ? table_->get(key) : nullptr;
    if (node == nullptr) return std::optional<double>();
    std::optional<double> v;
    if (auto d = node->value_exact<double>()) v = *d;
    if (auto i = node->value_exact<int64_t>()) v = static_cast<double>(*i);
    if (!v) return InvalidArgumentError(Where(key) + ": expected a number");
    if (!std::isfinite(*v)) return InvalidArgumentError(Where(key) + ": must be finite");
    return v;
  }

  // `check`: 'n' none, '+' > 0, '0' ≥ 0.
  Status Number(std::string_view key, double* out, char check = 'n', double scale = 1.0) {
    Result<std::optional<double>> v = Optional(key);
    if (!v.ok()) return v.status();
    if (!*v) return Status::Ok();
    if (check == '+' && !(**v > 0.0))
      return OutOfRangeError(Where(key) + fmt::format(": must be > 0, got {}", **v));
    if (check == '0' && **v < 0.0)
      return OutOfRangeError(Where(key) + fmt::format(": must be >= 0, got {}", **v));
    *out = **v * scale;
    return Status::Ok();
  }
  Status Required(std::string_view key, double* out, char check = 'n', double scale = 1.0) {
    if (!Has(key)) {
      known_.insert(std::string(key));
      return NotFoundError(WhereIs(table_, source_) + "[" + prefix_ + "]: missing key '" +
                           std::string(key) + "'");
    }
    return Number(key, out, check, scale);
  }
  Status OptionalInto(std::string_view key, std::optional<double>* out, char check = 'n') {
    double v = 0.0;
    if (!Has(key)) {
      known_.insert(std::string(key));
      return Status::Ok();
    }
    SAMARA_RETURN_IF_ERROR(Number(key, &v, check));
    *out = v;
    return Status::Ok();
  }
  Status Int(std::string_view key, int* out, int min, int max) {
    known_.insert(std::string(key));
    const toml::node* node = table_ ? table_->get(key) : nullptr;
    if (node == nullptr) return Status::Ok();
    auto v = node->value_exact<int64_t>();
    if (!v) return InvalidArgumentError(Where(key) + ": expected an integer");
    if (*v < min || *v > max) {
      return OutOfRangeError(Where(key) +
                             fmt::format(": must be in [{}, {}], got {}", min, max, *v));
    }
    *out = static_cast<int>(*v);
    return Status::Ok();
  }
  Status Bool(std::string_view key, bool* out) {
    known_.insert(std::string(key));
    const toml::node* node = table_ ? table_->get(key) : nullptr;
    if (node == nullptr) return Status::Ok();
    auto v = node->value_exact<bool>();
    if (!v) return InvalidArgumentError(Where(key) + ": expected true or false");
    *out = *v;
    return Status::Ok();
  }
  Status String(std::string_view key, std::string* out) {
    known_.insert(std::string(key));
    const toml::node* node = table_ ? table_->get(key) : nullptr;
    if (node == nullptr) return Status::Ok();
    auto v = node->value_exact<std::string>();
    if (!v) return InvalidArgumentError(Where(key) + ": expected a string");
    *out = *v;
    return Status::Ok();
  }
  // An array of finite numbers (size checked when expected > 0).
  Status Array(std::string_view key, std::vector<double>* out, std::size_t expected = 0) {
    known_.insert(std::string(key));
    const toml::node* node = table_ ? table_->get(key) : nullptr;
    if (node == nullptr) return Status::Ok();
    const toml::array* arr = node->as_array();
    if (arr == nullptr) return InvalidArgumentError(Where(key) + ": expected an array of numbers");
    std::vector<double> v;
    for (std::size_t i = 0; i < arr->size(); ++i) {
      const toml::node& e = (*arr)[i];
      std::optional<double> x;
      if (auto d = e.value_exact<double>()) x = *d;
      if (auto n = e.value_exact<int64_t>()) x = static_cast<double>(*n);
      if (!x || !std::isfinite(*x)) {
        return InvalidArgumentError(WhereIs(&e, source_) + prefix_ + "." + std::string(key) +
                                    fmt::format("[{}]: expected a finite number", i));
      }
      v.push_back(*x);
    }
    if (expected > 0 && v.size() != expected) {
      return InvalidArgumentError(Where(key) +
                                  fmt::format(": expected {} numbers, got {}", expected, v.size()));
    }
    *out = std::move(v);
    return Status::Ok();
  }
  const toml::table* Sub(std::string_view key) {
    known_.insert(std::string(key));
    const toml::node* node = table_ ? table_->get(key) : nullptr;
    return node ? node->as_table() : nullptr;
  }
  Status Finish() const {
    if (table_ == nullptr) return Status::Ok();
    for (const auto& [key, node] : *table_) {
      if (!known_.count(std::string(key.str()))) {
        return InvalidArgumentError(WhereIs(&node, source_) + prefix_ + "." +
                                    std::string(key.str()) + ": unknown key");
      }
    }
    return Status::Ok();
  }

 private:
  const toml::table* table_;
  std::string source_;
  std::string prefix_;
  std::set<std::string> known_;
};

const toml::table* TableAt(const toml::table& root, std::string_view key) {
  const toml::node* n = root.get(key);
  return n ? n->as_table() : nullptr;
}

// --- identified parameters from TOML

Status ReadWingTable(Reader& r, IdentifiedParameters* p) {
  const char* names[] = {"C_L0", "C_L1", "C_D0", "C_D1"};
  for (int i = 0; i < 4; ++i) {
    double v = 0.0;
    SAMARA_RETURN_IF_ERROR(r.Required(names[i], &v));
    SetParameter(&p->models, i, v);
    double se = 0.0;
    SAMARA_RETURN_IF_ERROR(r.Number(std::string(names[i]) + "_se", &se, '0'));
    p->covariance(i, i) = se * se;
  }
  return Status::Ok();
}

Status ReadMotorTable(Reader& r, IdentifiedParameters* p) {
  SAMARA_RETURN_IF_ERROR(r.Required("k_m", &p->models.motor.k_m_V_s_per_rad, '+'));
  SAMARA_RETURN_IF_ERROR(r.Required("R_m", &p->models.motor.R_m_ohm, '+'));
  double se = 0.0;
  SAMARA_RETURN_IF_ERROR(r.Number("k_m_se", &se, '0'));
  p->covariance(4, 4) = se * se;
  se = 0.0;
  SAMARA_RETURN_IF_ERROR(r.Number("R_m_se", &se, '0'));
  p->covariance(5, 5) = se * se;
  return Status::Ok();
}

Status ReadPropTable(Reader& r, IdentifiedParameters* p) {
  const char* names[] = {"c1", "c2", "c3", "kappa_p"};
  for (int i = 0; i < 4; ++i) {
    double v = 0.0;
    SAMARA_RETURN_IF_ERROR(r.Required(names[i], &v, i == 3 ? '0' : '+'));
    SetParameter(&p->models, 6 + i, v);
    double se = 0.0;
    SAMARA_RETURN_IF_ERROR(r.Number(std::string(names[i]) + "_se", &se, '0'));
    p->covariance(6 + i, 6 + i) = se * se;
  }
  SAMARA_RETURN_IF_ERROR(r.Required("radius_m", &p->models.propeller_radius_m, '+'));
  return Status::Ok();
}

// --- identified parameters from JSON

Result<double> JsonNumber(const nlohmann::json& o, const std::string& key,
                          const std::string& source, bool required, double fallback = 0.0) {
  const auto it = o.find(key);
  if (it == o.end()) {
    if (!required) return fallback;
    return NotFoundError(fmt::format("{}: missing key '{}'", source, key));
  }
  if (!it->is_number()) {
    return InvalidArgumentError(
        fmt::format("{}: key '{}' must be a number, found {}", source, key, it->type_name()));
  }
  const double v = it->get<double>();
  if (!std::isfinite(v))
    return InvalidArgumentError(fmt::format("{}: key '{}' is not finite", source, key));
  return v;
}

// A sysid result that says `converged: false` did not identify (issue 8):
// its numbers are not parameters to design with. Older results without the
// key are taken as they are.
Status RefuseUnidentified(const nlohmann::json& o, const std::string& source) {
  const auto it = o.find("converged");
  if (it == o.end() || !it->is_boolean() || it->get<bool>()) return Status::Ok();
  const auto reason = o.find("reason");
  return InvalidArgumentError(fmt::format(
      "{}: the fit did not identify (converged: false{}); the design needs identified parameters",
      source, reason != o.end() && reason->is_string() ? ": " + reason->get<std::string>() : ""));
}

Status WingFromJson(const nlohmann::json& o, const std::string& source, IdentifiedParameters* p) {
  SAMARA_RETURN_IF_ERROR(RefuseUnidentified(o, source));
  const char* names[] = {"C_L0", "C_L1", "C_D0", "C_D1"};
  ParameterCovariance& cov = p->covariance;
  cov.block<4, 4>(0, 0).setZero();
  for (int i = 0; i < 4; ++i) {
    Result<double> v = JsonNumber(o, names[i], source, true);
    if (!v.ok()) return v.status();
    SetParameter(&p->models, i, *v);
    Result<double> se = JsonNumber(o, std::string(names[i]) + "_se", source, false);
    if (!se.ok()) return se.status();
    if (*se < 0.0) return OutOfRangeError(fmt::format("{}: {}_se is negative", source, names[i]));
    cov(i, i) = *se * *se;
  }
  const auto c = o.find("covariance");
  if (c != o.end()) {
    // Rows in covariance_order (sysid wing: C_L0, C_L1, C_D0, C_D1).
    std::vector<int> order = {0, 1, 2, 3};
    const auto ord = o.find("covariance_order");
    if (ord != o.end()) {
      if (!ord->is_array() || ord->size() != 4) {
        return InvalidArgumentError(fmt::format("{}: covariance_order must list 4 names", source));
      }
      for (int i = 0; i < 4; ++i) {
        const std::string name = (*ord)[i].is_string() ? (*ord)[i].get<std::string>() : "";
        int found = -1;
        for (int k = 0; k < 4; ++k) {
          if (name == names[k]) found = k;
        }
        if (found < 0) {
          return InvalidArgumentError(fmt::format(
              "{}: covariance_order[{}] '{}' is not a lift/drag parameter", source, i, name));
        }
        order[i] = found;
      }
    }
    if (!c->is_array() || c->size() != 4) {
      return InvalidArgumentError(fmt::format("{}: covariance must be a 4x4 array", source));
    }
    for (int i = 0; i < 4; ++i) {
      const nlohmann::json& row = (*c)[i];
      if (!row.is_array() || row.size() != 4) {
        return InvalidArgumentError(fmt::format("{}: covariance must be a 4x4 array", source));
      }
      for (int j = 0; j < 4; ++j) {
        if (!row[j].is_number() || !std::isfinite(row[j].get<double>())) {
          return InvalidArgumentError(
              fmt::format("{}: covariance[{}][{}] is not a finite number", source, i, j));
        }
        cov(order[i], order[j]) = row[j].get<double>();
      }
    }
  }
  return Status::Ok();
}

Status MotorFromJsonObject(const nlohmann::json& o, const std::string& source,
                           IdentifiedParameters* p) {
  SAMARA_RETURN_IF_ERROR(RefuseUnidentified(o, source));
  for (int i : {4, 5}) {
    const std::string name(kParameterNames[i]);
    Result<double> v = JsonNumber(o, name, source, true);
    if (!v.ok()) return v.status();
    if (!(*v > 0.0))
      return OutOfRangeError(fmt::format("{}: key '{}' must be positive", source, name));
    SetParameter(&p->models, i, *v);
    Result<double> se = JsonNumber(o, name + "_se", source, false);
    if (!se.ok()) return se.status();
    p->covariance.row(i).setZero();
    p->covariance.col(i).setZero();
    p->covariance(i, i) = *se * *se;
  }
  return Status::Ok();
}

Status PropFromJsonObject(const nlohmann::json& o, const std::string& source,
                          IdentifiedParameters* p, bool take_motor) {
  SAMARA_RETURN_IF_ERROR(RefuseUnidentified(o, source));
  for (int i = 6; i < 10; ++i) {
    const std::string name(kParameterNames[i]);
    if (!o.contains(name) && (i == 8 || i == 9)) {
      return NotFoundError(fmt::format(
          "{}: missing key '{}' (the propeller was fitted without torque; the design needs c3 "
          "and kappa_p: fit it with `samara sysid prop --motor`)",
          source, name));
    }
    Result<double> v = JsonNumber(o, name, source, true);
    if (!v.ok()) return v.status();
    SetParameter(&p->models, i, *v);
    Result<double> se = JsonNumber(o, name + "_se", source, false);
    if (!se.ok()) return se.status();
    p->covariance.row(i).setZero();
    p->covariance.col(i).setZero();
    p->covariance(i, i) = *se * *se;
  }
  Result<double> radius = JsonNumber(o, "radius", source, true);
  if (!radius.ok()) return radius.status();
  if (!(*radius > 0.0)) return OutOfRangeError(fmt::format("{}: radius must be positive", source));
  p->models.propeller_radius_m = *radius;
  // A motor-driven fit carries the motor it was fitted with; a separate
  // motor file, when given, wins (the caller applies it after).
  if (take_motor && o.contains("k_m") && o.contains("R_m")) {
    SAMARA_RETURN_IF_ERROR(MotorFromJsonObject(o, source, p));
  }
  return Status::Ok();
}

std::string Resolve(const std::string& base_dir, const std::string& path) {
  if (path.empty() || fs::path(path).is_absolute() || base_dir.empty()) return path;
  return (fs::path(base_dir) / path).lexically_normal().string();
}

}  // namespace

Status ApplyIdentifiedJson(DesignSettings* s, const std::string& kind, const std::string& path) {
  // Read as `samara model` reads the same files (lib/inputs).
  Result<nlohmann::json> object = inputs::ReadJsonObject(path);
  if (!object.ok()) return object.status();
  nlohmann::json o = std::move(object).value();
  if (kind == "wing") {
    SAMARA_RETURN_IF_ERROR(WingFromJson(o, path, &s->identified));
  } else if (kind == "motor") {
    SAMARA_RETURN_IF_ERROR(MotorFromJsonObject(o, path, &s->identified));
  } else if (kind == "prop") {
    SAMARA_RETURN_IF_ERROR(PropFromJsonObject(o, path, &s->identified, true));
  } else if (kind == "replay") {
    bool any = false;
    if (o.contains("wing") && o["wing"].is_object()) {
      SAMARA_RETURN_IF_ERROR(WingFromJson(o["wing"], path + " (wing)", &s->identified));
      any = true;
    }
    if (o.contains("prop") && o["prop"].is_object()) {
      SAMARA_RETURN_IF_ERROR(PropFromJsonObject(o["prop"], path + " (prop)", &s->identified, true));
      any = true;
    }
    if (o.contains("motor") && o["motor"].is_object()) {
      SAMARA_RETURN_IF_ERROR(MotorFromJsonObject(o["motor"], path + " (motor)", &s->identified));
      any = true;
    }
    if (!any) {
      return NotFoundError(fmt::format("{}: holds no 'wing', 'motor' or 'prop' object", path));
    }
  } else {
    return InvalidArgumentError(fmt::format("unknown parameter file kind '{}'", kind));
  }
  s->parameter_sources.push_back(fmt::format("{}: {}", kind, path));
  return Status::Ok();
}

Result<DesignSettings> ParseDesignSettings(const std::string& text, const std::string& source,
                                           const std::string& base_dir) {
  toml::table root;
  try {
    root = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    const auto& b = e.source().begin;
    return InvalidArgumentError(
        fmt::format("{}:{}:{}: {}", source, b.line, b.column, std::string(e.description())));
  }
  DesignSettings s;
  s.source = source;
  Reader top(&root, source, "settings");

  // [air]
  Reader air(top.Sub("air"), source, "air");
  SAMARA_RETURN_IF_ERROR(air.Number("rho_kg_per_m3", &s.identified.models.rho_kg_per_m3, '+'));
  SAMARA_RETURN_IF_ERROR(air.Number("g_m_per_s2", &s.identified.models.g_m_per_s2, '+'));
  SAMARA_RETURN_IF_ERROR(air.Finish());

  // [identified]: tables or files, one way per group.
  const toml::table* identified_table = top.Sub("identified");
  if (identified_table == nullptr) {
    return NotFoundError(source +
                         ": missing [identified] (the wing, motor and propeller parameters)");
  }
  Reader identified(identified_table, source, "identified");
  std::string files[4];
  const char* file_keys[] = {"wing_json", "motor_json", "prop_json", "replay_json"};
  for (int i = 0; i < 4; ++i) SAMARA_RETURN_IF_ERROR(identified.String(file_keys[i], &files[i]));
  const char* groups[] = {"wing", "motor", "prop"};
  bool have[3] = {false, false, false};
  if (!files[3].empty()) {
    SAMARA_RETURN_IF_ERROR(ApplyIdentifiedJson(&s, "replay", Resolve(base_dir, files[3])));
    const Result<nlohmann::json> o = inputs::ReadJsonObject(Resolve(base_dir, files[3]));
    for (int g = 0; g < 3; ++g) have[g] = o.ok() && o->contains(groups[g]);
  }
  // prop before motor: a motor file or table overrides the prop fit's motor.
  for (int g : {0, 2, 1}) {
    const toml::table* t = identified.Sub(groups[g]);
    const std::string& file = files[g];
    if (t != nullptr && !file.empty()) {
      return InvalidArgumentError(fmt::format("{}[identified.{}]: given both as a table and as {}",
                                              WhereIs(t, source), groups[g], file_keys[g]));
    }
    if (!file.empty()) {
      SAMARA_RETURN_IF_ERROR(ApplyIdentifiedJson(&s, groups[g], Resolve(base_dir, file)));
      have[g] = true;
    } else if (t != nullptr) {
      Reader r(t, source, std::string("identified.") + groups[g]);
      if (g == 0) SAMARA_RETURN_IF_ERROR(ReadWingTable(r, &s.identified));
      if (g == 1) SAMARA_RETURN_IF_ERROR(ReadMotorTable(r, &s.identified));
      if (g == 2) SAMARA_RETURN_IF_ERROR(ReadPropTable(r, &s.identified));
      SAMARA_RETURN_IF_ERROR(r.Finish());
      s.parameter_sources.push_back(
          fmt::format("{}: {} [identified.{}]", groups[g], source, groups[g]));
      have[g] = true;
    }
  }
  for (int g = 0; g < 3; ++g) {
    if (!have[g]) {
      return NotFoundError(fmt::format(
          "{}: no {} parameters: give [identified.{}] or identified.{}_json (or replay_json)",
          source, groups[g], groups[g], groups[g]));
    }
  }
  SAMARA_RETURN_IF_ERROR(identified.Finish());

  // [vehicle]: the mass model.
  Reader v(top.Sub("vehicle"), source, "vehicle");
  MassModel& m = s.mass;
  SAMARA_RETURN_IF_ERROR(v.Int("motor_count", &m.motor_count, 1, 8));
  SAMARA_RETURN_IF_ERROR(v.Number("propeller_g", &m.propeller_kg, '0', 1e-3));
  SAMARA_RETURN_IF_ERROR(v.Number("motor_g", &m.motor_kg, '0', 1e-3));
  SAMARA_RETURN_IF_ERROR(v.Number("flight_board_g", &m.flight_board_kg, '0', 1e-3));
  SAMARA_RETURN_IF_ERROR(v.Number("battery_g", &m.battery_kg, '0', 1e-3));
  SAMARA_RETURN_IF_ERROR(v.Number("payload_g", &m.payload_kg, '0', 1e-3));
  SAMARA_RETURN_IF_ERROR(v.Number("carbon_fibre_density_kg_per_m3", &m.carbon_fibre_density, '+'));
  SAMARA_RETURN_IF_ERROR(v.Number("polyimide_density_kg_per_m3", &m.polyimide_density, '+'));
  SAMARA_RETURN_IF_ERROR(v.Number("film_thickness_um", &m.film_thickness_m, '+', 1e-6));
  SAMARA_RETURN_IF_ERROR(
      v.Number("airframe_rod_diameter_mm", &m.airframe_rod_diameter_m, '+', 1e-3));
  SAMARA_RETURN_IF_ERROR(v.Number("hub_radius_m", &m.hub_radius_m, '0'));
  SAMARA_RETURN_IF_ERROR(v.Number("motor_overhang_m", &m.motor_overhang_m, '0'));
  SAMARA_RETURN_IF_ERROR(v.Number("spar_diameter_mm", &m.spar_diameter_m, '+', 1e-3));
  SAMARA_RETURN_IF_ERROR(v.Number("spar_root_extension_m", &m.spar_root_extension_m, '0'));
  SAMARA_RETURN_IF_ERROR(v.Number("rib_diameter_mm", &m.rib_diameter_m, '+', 1e-3));
  SAMARA_RETURN_IF_ERROR(v.Array("rib_span_fractions", &m.rib_span_fractions));
  SAMARA_RETURN_IF_ERROR(v.Number("hub_connector_g", &m.hub_connector_kg, '0', 1e-3));
  SAMARA_RETURN_IF_ERROR(v.Number("wing_connector_g", &m.wing_connector_kg, '0', 1e-3));
  SAMARA_RETURN_IF_ERROR(v.Number("motor_mount_g", &m.motor_mount_kg, '0', 1e-3));
  SAMARA_RETURN_IF_ERROR(v.Number("glue_g", &m.glue_kg, '0', 1e-3));
  SAMARA_RETURN_IF_ERROR(v.Finish());
  if (Status st = ValidateMassModel(m); !st.ok()) {
    return Status(st.code(), WhereIs(TableAt(root, "vehicle"), source) + st.message());
  }

  // [constraints]
  Reader c(top.Sub("constraints"), source, "constraints");
  DesignLimits& l = s.limits;
  SAMARA_RETURN_IF_ERROR(c.Number("r_max_m", &l.r_max_m, '+'));
  SAMARA_RETURN_IF_ERROR(c.Number("aspect_ratio_min", &l.aspect_ratio_min, '+'));
  SAMARA_RETURN_IF_ERROR(c.Number("max_chord_per_span", &l.max_chord_per_span, '+'));
  SAMARA_RETURN_IF_ERROR(c.Number("r_m_min_m", &l.r_m_min_m, '0'));
  SAMARA_RETURN_IF_ERROR(c.Number("r_root_min_m", &l.r_root_min_m, '0'));
  SAMARA_RETURN_IF_ERROR(c.Number("span_min_m", &l.span_min_m, '+'));
  SAMARA_RETURN_IF_ERROR(c.Number("beta_min_deg", &l.beta_min_rad, '0', kDeg));
  SAMARA_RETURN_IF_ERROR(c.Number("beta_max_deg", &l.beta_max_rad, '+', kDeg));
  SAMARA_RETURN_IF_ERROR(c.Number("u_m_min_V", &l.u_m_min_V, '+'));
  SAMARA_RETURN_IF_ERROR(c.Number("u_m_max_V", &l.u_m_max_V, '+'));
  SAMARA_RETURN_IF_ERROR(c.Finish());
  if (Status st = ValidateDesignLimits(l); !st.ok()) {
    return Status(st.code(), WhereIs(TableAt(root, "constraints"), source) + st.message());
  }

  // [solver]
  Reader so(top.Sub("solver"), source, "solver");
  SolverSettings& sv = s.solver;
  SAMARA_RETURN_IF_ERROR(so.Int("starts", &sv.starts, 1, 10000));
  int seed = static_cast<int>(sv.seed);
  SAMARA_RETURN_IF_ERROR(so.Int("seed", &seed, 0, 2147483647));
  sv.seed = static_cast<std::uint64_t>(seed);
  SAMARA_RETURN_IF_ERROR(so.Int("max_evaluations", &sv.max_evaluations, 100, 100000000));
  SAMARA_RETURN_IF_ERROR(so.Int("nelder_mead_starts", &sv.nelder_mead_starts, 0, 10000));
  SAMARA_RETURN_IF_ERROR(
      so.Int("nelder_mead_max_evaluations", &sv.nelder_mead_max_evaluations, 100, 100000000));
  SAMARA_RETURN_IF_ERROR(so.Number("penalty_w_per_unit", &sv.penalty_w_per_unit, '+'));
  SAMARA_RETURN_IF_ERROR(so.Number("feasibility_tol", &sv.feasibility_tol, '+'));
  SAMARA_RETURN_IF_ERROR(so.Number("xtol_rel", &sv.xtol_rel, '+'));
  SAMARA_RETURN_IF_ERROR(so.Number("ftol_rel", &sv.ftol_rel, '+'));
  SAMARA_RETURN_IF_ERROR(so.Int("wing_nodes", &s.wing_nodes, 4, 256));
  SAMARA_RETURN_IF_ERROR(so.Int("threads", &sv.threads, 0, 256));
  SAMARA_RETURN_IF_ERROR(so.Finish());

  // [sensitivity]
  Reader se(top.Sub("sensitivity"), source, "sensitivity");
  SAMARA_RETURN_IF_ERROR(se.Bool("reoptimize", &s.sensitivity.reoptimize));
  SAMARA_RETURN_IF_ERROR(se.Number("scan_percent", &s.sensitivity.scan_percent, '+'));
  SAMARA_RETURN_IF_ERROR(se.Int("scan_points", &s.sensitivity.scan_points, 3, 1001));
  std::vector<double> sweep;
  SAMARA_RETURN_IF_ERROR(se.Array("sweep_u_m_V", &sweep, 2));
  if (!sweep.empty()) {
    if (!(sweep[0] > 0.0 && sweep[0] < sweep[1])) {
      return OutOfRangeError(se.Where("sweep_u_m_V") + ": need 0 < low < high");
    }
    s.sweep_u_m_min_V = sweep[0];
    s.sweep_u_m_max_V = sweep[1];
  }
  SAMARA_RETURN_IF_ERROR(se.Int("sweep_points", &s.sweep_points, 0, 1001));
  SAMARA_RETURN_IF_ERROR(se.Finish());

  // [stability]
  Reader st(top.Sub("stability"), source, "stability");
  StabilitySettings& sb = s.stability;
  SAMARA_RETURN_IF_ERROR(st.OptionalInto("I_z_kg_m2", &sb.I_z_kg_m2, '+'));
  SAMARA_RETURN_IF_ERROR(st.OptionalInto("I_d_kg_m2", &sb.I_d_kg_m2, '+'));
  SAMARA_RETURN_IF_ERROR(st.OptionalInto("b_N_s_per_m", &sb.b_N_s_per_m, '+'));
  SAMARA_RETURN_IF_ERROR(st.OptionalInto("c_N_m_s", &sb.c_N_m_s, '+'));
  SAMARA_RETURN_IF_ERROR(st.OptionalInto("gamma_kg_m", &sb.gamma_kg_m, '0'));
  SAMARA_RETURN_IF_ERROR(st.Number("l_cp_m", &sb.l_cp_m));
  SAMARA_RETURN_IF_ERROR(st.Number("battery_offset_m", &sb.battery_offset_m));
  SAMARA_RETURN_IF_ERROR(st.Bool("inertia_follows_battery", &sb.inertia_follows_battery));
  std::vector<double> range;
  SAMARA_RETURN_IF_ERROR(st.Array("l_cp_range_m", &range, 2));
  if (!range.empty()) {
    if (!(range[0] < range[1]))
      return OutOfRangeError(st.Where("l_cp_range_m") + ": need low < high");
    sb.l_cp_min_m = range[0];
    sb.l_cp_max_m = range[1];
  }
  SAMARA_RETURN_IF_ERROR(st.Finish());

  // [paper]
  Reader pp(top.Sub("paper"), source, "paper");
  PaperOptimum& po = s.paper;
  SAMARA_RETURN_IF_ERROR(pp.OptionalInto("mass_g", &po.mass_g, '+'));
  SAMARA_RETURN_IF_ERROR(pp.OptionalInto("power_W", &po.power_W, '+'));
  SAMARA_RETURN_IF_ERROR(pp.OptionalInto("u_m_V", &po.u_m_V, '+'));
  SAMARA_RETURN_IF_ERROR(pp.OptionalInto("r_m", &po.r_m, '+'));
  SAMARA_RETURN_IF_ERROR(pp.OptionalInto("beta_deg", &po.beta_deg));
  SAMARA_RETURN_IF_ERROR(pp.OptionalInto("aspect_ratio", &po.aspect_ratio, '+'));
  SAMARA_RETURN_IF_ERROR(pp.OptionalInto("r_tip", &po.r_tip, '+'));
  SAMARA_RETURN_IF_ERROR(pp.OptionalInto("alpha_deg", &po.alpha_deg));
  SAMARA_RETURN_IF_ERROR(pp.OptionalInto("omega_rad_per_s", &po.omega_rad_per_s, '+'));
  SAMARA_RETURN_IF_ERROR(pp.Finish());

  SAMARA_RETURN_IF_ERROR(top.Finish());
  if (Status st2 = ValidateDesignModels(s.identified.models); !st2.ok()) {
    return Status(st2.code(), source + ": identified parameters: " + st2.message());
  }
  return s;
}

Result<DesignSettings> LoadDesignSettings(const std::string& path) {
  Result<std::string> text = ReadFileToString(path, 1 << 22);
  if (!text.ok()) return text.status();
  return ParseDesignSettings(*text, path, fs::path(path).parent_path().string());
}

namespace {

// Least-squares polynomial through chord stations, in the Bernstein basis
// on the span (well conditioned), converted to γ.
Result<std::vector<double>> FitChord(const std::vector<double>& r, const std::vector<double>& chord,
                                     const std::string& source, double* max_error) {
  if (r.size() != chord.size() || r.size() < 2) {
    return InvalidArgumentError(source + ": design stations need r and chord of equal length >= 2");
  }
  for (std::size_t i = 1; i < r.size(); ++i) {
    if (!(r[i] > r[i - 1]))
      return InvalidArgumentError(source + ": design stations: r must increase");
  }
  const double a = r.front(), b = r.back();
  // Degree 6 from 7 stations on (least squares); fewer stations are
  // interpolated by the polynomial of their own degree.
  const int n = std::min<int>(kChordDegree, static_cast<int>(r.size()) - 1);
  Eigen::MatrixXd A(r.size(), n + 1);
  Eigen::VectorXd y(r.size());
  for (std::size_t i = 0; i < r.size(); ++i) {
    const double t = (r[i] - a) / (b - a);
    for (int k = 0; k <= n; ++k) {
      double binom = 1.0;
      for (int j = 1; j <= k; ++j) binom = binom * (n - k + j) / j;
      A(i, k) = binom * std::pow(t, k) * std::pow(1.0 - t, n - k);
    }
    y(i) = chord[i];
  }
  const Eigen::VectorXd bern = A.colPivHouseholderQr().solve(y);
  std::vector<double> bv(bern.data(), bern.data() + bern.size());
  std::vector<double> gamma = BernsteinToMonomial(bv, a, b);
  gamma.resize(kChordDegree + 1, 0.0);
  *max_error = 0.0;
  for (std::size_t i = 0; i < r.size(); ++i) {
    *max_error = std::max(*max_error, std::abs(EvaluatePolynomial(gamma, r[i]) - chord[i]));
  }
  return gamma;
}

}  // namespace

Result<DesignFile> LoadDesignFile(const std::string& path) {
  Result<std::string> text = ReadFileToString(path, 1 << 22);
  if (!text.ok()) return text.status();
  DesignFile out;
  out.name = fs::path(path).stem().string();
  const bool json = fs::path(path).extension() == ".json";
  if (json) {
    nlohmann::json o = nlohmann::json::parse(*text, nullptr, false);
    if (o.is_discarded() || !o.is_object()) {
      return InvalidArgumentError(path +
                                  ": not a JSON object (expected `samara design --json` output)");
    }
    VehicleDesign& d = out.design;
    const std::pair<const char*, double*> keys[] = {
        {"r_m", &d.r_m}, {"beta_deg", &d.beta_rad}, {"r_root", &d.r_root_m}, {"r_tip", &d.r_tip_m}};
    for (const auto& [key, slot] : keys) {
      Result<double> v = JsonNumber(o, key, path, true);
      if (!v.ok()) return v.status();
      *slot = *v;
    }
    d.beta_rad *= kDeg;
    if (o.contains("gamma")) {
      if (!o["gamma"].is_array()) return InvalidArgumentError(path + ": gamma must be an array");
      for (const auto& g : o["gamma"]) {
        if (!g.is_number() || !std::isfinite(g.get<double>())) {
          return InvalidArgumentError(path + ": gamma holds a non-number");
        }
        d.gamma.push_back(g.get<double>());
      }
    } else {
      const auto w = o.find("wing");
      if (w == o.end() || !w->is_object() || !(*w)["r"].is_array() || !(*w)["chord"].is_array()) {
        return NotFoundError(path + ": missing key 'gamma' or 'wing' {r, chord}");
      }
      std::vector<double> r, c;
      for (const auto& x : (*w)["r"]) r.push_back(x.is_number() ? x.get<double>() : std::nan(""));
      for (const auto& x : (*w)["chord"])
        c.push_back(x.is_number() ? x.get<double>() : std::nan(""));
      for (double x : r)
        if (!std::isfinite(x)) return InvalidArgumentError(path + ": wing.r holds a non-number");
      for (double x : c)
        if (!std::isfinite(x))
          return InvalidArgumentError(path + ": wing.chord holds a non-number");
      Result<std::vector<double>> g = FitChord(r, c, path, &out.fit_error_m);
      if (!g.ok()) return g.status();
      d.gamma = *g;
    }
    if (o.contains("name") && o["name"].is_string()) out.name = o["name"].get<std::string>();
    return out;
  }
  toml::table root;
  try {
    root = toml::parse(*text, path);
  } catch (const toml::parse_error& e) {
    const auto& b = e.source().begin;
    return InvalidArgumentError(
        fmt::format("{}:{}:{}: {}", path, b.line, b.column, std::string(e.description())));
  }
  Reader top(&root, path, "file");
  const toml::table* t = top.Sub("design");
  if (t == nullptr) return NotFoundError(path + ": missing [design] table");
  Reader r(t, path, "design");
  VehicleDesign& d = out.design;
  SAMARA_RETURN_IF_ERROR(r.String("name", &out.name));
  SAMARA_RETURN_IF_ERROR(r.Required("r_m", &d.r_m, '+'));
  SAMARA_RETURN_IF_ERROR(r.Required("beta_deg", &d.beta_rad, 'n', kDeg));
  SAMARA_RETURN_IF_ERROR(r.Required("r_root", &d.r_root_m, '0'));
  SAMARA_RETURN_IF_ERROR(r.Required("r_tip", &d.r_tip_m, '+'));
  std::vector<double> gamma, stations, chord;
  SAMARA_RETURN_IF_ERROR(r.Array("gamma", &gamma));
  SAMARA_RETURN_IF_ERROR(r.Array("r", &stations));
  SAMARA_RETURN_IF_ERROR(r.Array("chord", &chord));
  SAMARA_RETURN_IF_ERROR(r.Finish());
  SAMARA_RETURN_IF_ERROR(top.Finish());
  if (!gamma.empty() == !stations.empty()) {
    return InvalidArgumentError(r.Where("gamma") +
                                ": give either gamma or the stations r and chord");
  }
  if (!gamma.empty()) {
    if (gamma.size() > static_cast<std::size_t>(kChordDegree + 1)) {
      return InvalidArgumentError(r.Where("gamma") + ": at most 7 coefficients (degree 6)");
    }
    gamma.resize(kChordDegree + 1, 0.0);
    d.gamma = gamma;
  } else {
    if (std::abs(stations.front() - d.r_root_m) > 1e-12 ||
        std::abs(stations.back() - d.r_tip_m) > 1e-12) {
      return InvalidArgumentError(r.Where("r") + ": the stations must run from r_root to r_tip");
    }
    Result<std::vector<double>> g = FitChord(stations, chord, path, &out.fit_error_m);
    if (!g.ok()) return g.status();
    d.gamma = *g;
  }
  return out;
}

}  // namespace samara::design
