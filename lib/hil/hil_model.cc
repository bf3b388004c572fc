#include "lib/hil/hil_model.h"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <cmath>
#include <numbers>

#include "lib/models/lift_drag.h"
#include "lib/models/revolving_wing.h"
#include "lib/models/wing_geometry.h"

namespace samara::hil {
namespace {

Result<double> Number(const toml::table* t, const char* key, double fallback,
                      const std::string& where) {
  if (t == nullptr) return fallback;
  const toml::node* n = t->get(key);
  if (n == nullptr) return fallback;
  if (auto v = n->value<double>()) return *v;
  const auto& b = n->source().begin;
  return InvalidArgumentError(
      fmt::format("{}:{}:{}: {}.{}: expected a number", where, b.line, b.column, "sim", key));
}

Result<std::vector<double>> Numbers(const toml::table* t, const char* key) {
  std::vector<double> out;
  const toml::array* a = t != nullptr ? t->get_as<toml::array>(key) : nullptr;
  if (a == nullptr) return out;
  for (const toml::node& n : *a) {
    auto v = n.value<double>();
    if (!v) return InvalidArgumentError(std::string("sim.wing.") + key + ": expected numbers");
    out.push_back(*v);
  }
  return out;
}

}  // namespace

Result<std::optional<HilTruth>> ParseHilTruth(std::string_view rig_toml,
                                              const std::string& source) {
  toml::table root;
  try {
    root = toml::parse(rig_toml, source);
  } catch (const toml::parse_error& e) {
    const auto& b = e.source().begin;
    return InvalidArgumentError(
        fmt::format("{}:{}:{}: {}", source, b.line, b.column, e.description()));
  }
  const toml::table* sim = root.get_as<toml::table>("sim");
  if (sim == nullptr) return std::optional<HilTruth>();
  const std::string payload =
      sim->get("payload") ? sim->get("payload")->value_or<std::string>("") : std::string("wing");
  if (payload != "hil") return std::optional<HilTruth>();
  const toml::table* motor = sim->get_as<toml::table>("motor");
  const toml::table* prop = sim->get_as<toml::table>("propeller");
  const toml::table* wing = sim->get_as<toml::table>("wing");
  HilTruth t;
#define HIL_NUM(var, table, key, fallback)                    \
  do {                                                        \
    Result<double> v_ = Number(table, key, fallback, source); \
    if (!v_.ok()) return v_.status();                         \
    var = *v_;                                                \
  } while (0)
  double rho = 0, count = 0, beta_deg = 0, C_L0 = 0, C_L1 = 0, C_D0 = 0, C_D1 = 0;
  HIL_NUM(rho, sim, "rho", models::kAirDensity20C);
  HIL_NUM(t.motor.k_m_V_s_per_rad, motor, "k_m", 6.58e-4);
  HIL_NUM(t.motor.R_m_ohm, motor, "R_m", 0.87);
  HIL_NUM(count, motor, "count", 2.0);
  HIL_NUM(t.prop.c1, prop, "c1", 6.23e-8);
  HIL_NUM(t.prop.c2, prop, "c2", 0.535);
  HIL_NUM(t.prop.c3, prop, "c3", 2.32e-10);
  HIL_NUM(t.prop.kappa_p, prop, "kappa_p", 1.2);
  HIL_NUM(t.prop_spec.radius_m, prop, "r_p", 0.02);
  HIL_NUM(t.r_m, prop, "r_m", 0.247);
  HIL_NUM(C_L0, sim, "C_L0", 0.10);
  HIL_NUM(C_L1, sim, "C_L1", 1.70);
  HIL_NUM(C_D0, sim, "C_D0", 0.0437);
  HIL_NUM(C_D1, sim, "C_D1", 1.106);
  HIL_NUM(beta_deg, wing, "beta_deg", 0.0);
#undef HIL_NUM
  t.prop_spec.rho_kg_per_m3 = rho;
  t.motor_count = static_cast<int>(count);
  Result<std::vector<double>> r = Numbers(wing, "r_m"), c = Numbers(wing, "chord_m");
  if (!r.ok()) return r.status();
  if (!c.ok()) return c.status();
  if (!r->empty()) {
    Result<models::WingGeometry> g = models::WingGeometry::FromStations("sim", *r, *c);
    if (!g.ok()) return InvalidArgumentError(source + ": sim.wing: " + g.status().message());
    Result<models::WingCoefficients<double>> k = models::PredictWingCoefficients(
        *g, {C_L0, C_L1, C_D0, C_D1}, beta_deg * std::numbers::pi / 180.0, rho);
    if (!k.ok()) return InvalidArgumentError(source + ": sim.wing: " + k.status().message());
    t.C_T = k->C_T;
    t.C_Q = k->C_Q;
  }
  return std::optional<HilTruth>(t);
}

Result<double> PredictPowerW(const HilTruth& truth, double u_m_V, double rate_rad_per_s) {
  if (!(u_m_V > 0.0)) return 0.0;
  Result<models::MotorPropellerState<double>> s = models::SolveMotorPropeller(
      truth.motor, truth.prop, truth.prop_spec, u_m_V, std::abs(rate_rad_per_s) * truth.r_m);
  if (!s.ok()) return s.status();
  return truth.motor_count * u_m_V * models::MotorCurrentA(truth.motor, u_m_V, s->omega_rad_per_s);
}

}  // namespace samara::hil
