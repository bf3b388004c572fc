#include "lib/design/mass_model.h"

#include <fmt/format.h>

#include <cmath>
#include <numbers>

#include "lib/design/chord_polynomial.h"

namespace samara::design {

double RodMassPerMetre(double diameter_m, double density) {
  return std::numbers::pi * 0.25 * diameter_m * diameter_m * density;
}

Status ValidateMassModel(const MassModel& m) {
  const std::pair<const char*, double> non_negative[] = {
      {"propeller_kg", m.propeller_kg},
      {"motor_kg", m.motor_kg},
      {"flight_board_kg", m.flight_board_kg},
      {"battery_kg", m.battery_kg},
      {"payload_kg", m.payload_kg},
      {"hub_radius_m", m.hub_radius_m},
      {"motor_overhang_m", m.motor_overhang_m},
      {"spar_root_extension_m", m.spar_root_extension_m},
      {"hub_connector_kg", m.hub_connector_kg},
      {"wing_connector_kg", m.wing_connector_kg},
      {"motor_mount_kg", m.motor_mount_kg},
      {"glue_kg", m.glue_kg}};
  for (const auto& [name, v] : non_negative) {
    if (!std::isfinite(v) || v < 0.0) {
      return OutOfRangeError(
          fmt::format("mass model: {} must be finite and >= 0, got {}", name, v));
    }
  }
  const std::pair<const char*, double> positive[] = {
      {"carbon_fibre_density", m.carbon_fibre_density},
      {"polyimide_density", m.polyimide_density},
      {"film_thickness_m", m.film_thickness_m},
      {"airframe_rod_diameter_m", m.airframe_rod_diameter_m},
      {"spar_diameter_m", m.spar_diameter_m},
      {"rib_diameter_m", m.rib_diameter_m}};
  for (const auto& [name, v] : positive) {
    if (!std::isfinite(v) || v <= 0.0) {
      return OutOfRangeError(fmt::format("mass model: {} must be finite and > 0, got {}", name, v));
    }
  }
  if (m.motor_count < 1) return OutOfRangeError("mass model: motor_count must be >= 1");
  for (double f : m.rib_span_fractions) {
    if (!std::isfinite(f) || f < 0.0 || f > 1.0) {
      return OutOfRangeError(
          fmt::format("mass model: rib span fractions must lie in [0, 1], got {}", f));
    }
  }
  return Status::Ok();
}

MassBreakdown ComputeMass(const MassModel& m, const MassGeometry& g) {
  constexpr int kWings = 2;
  MassBreakdown out;
  auto add = [&](std::string name, double mass, double I_z) {
    out.items.push_back({std::move(name), mass, I_z});
    out.total_kg += mass;
    out.I_z_kg_m2 += I_z;
  };
  const double n_motors = m.motor_count;
  const double r_m2 = g.r_m * g.r_m;
  add("propellers", n_motors * m.propeller_kg, n_motors * m.propeller_kg * r_m2);
  add("motors", n_motors * m.motor_kg, n_motors * m.motor_kg * r_m2);
  add("flight_board", m.flight_board_kg, 0.0);
  add("battery", m.battery_kg, 0.0);
  add("payload", m.payload_kg, 0.0);

  // A rod of line density λ on [a, b]: mass λ(b − a), I_z = λ(b³ − a³)/3.
  auto rod = [](double lambda, double a, double b, double* mass, double* I_z) {
    if (!(b > a)) {
      *mass = 0.0;
      *I_z = 0.0;
      return;
    }
    *mass = lambda * (b - a);
    *I_z = lambda * (b * b * b - a * a * a) / 3.0;
  };
  double mass = 0.0, I_z = 0.0;
  rod(RodMassPerMetre(m.airframe_rod_diameter_m, m.carbon_fibre_density), m.hub_radius_m,
      g.r_m + m.motor_overhang_m, &mass, &I_z);
  add("airframe_rods", n_motors * mass, n_motors * I_z);

  // Film: areal density × ∫c dr and × ∫c r² dr, exact for the polynomial
  // (a chord is never negative on a valid wing).
  const double areal = m.polyimide_density * m.film_thickness_m;
  double area = 0.0, area_r2 = 0.0;
  {
    const double a = g.r_root_m, b = g.r_tip_m;
    double pa = a, pb = b;  // a^(i+1), b^(i+1)
    for (std::size_t i = 0; i < g.gamma.size(); ++i, pa *= a, pb *= b) {
      area += g.gamma[i] * (pb - pa) / (i + 1.0);
      area_r2 += g.gamma[i] * (pb * b * b - pa * a * a) / (i + 3.0);
    }
  }
  add("wing_film", kWings * areal * area, kWings * areal * area_r2);

  rod(RodMassPerMetre(m.spar_diameter_m, m.carbon_fibre_density),
      std::max(0.0, g.r_root_m - m.spar_root_extension_m), g.r_tip_m, &mass, &I_z);
  add("wing_spars", kWings * mass, kWings * I_z);

  const double rib_lambda = RodMassPerMetre(m.rib_diameter_m, m.carbon_fibre_density);
  double rib_mass = 0.0, rib_I_z = 0.0;
  for (double f : m.rib_span_fractions) {
    const double r = g.r_root_m + f * (g.r_tip_m - g.r_root_m);
    const double length = std::max(0.0, EvaluatePolynomial(g.gamma, r));
    rib_mass += rib_lambda * length;
    rib_I_z += rib_lambda * length * r * r;
  }
  add("wing_ribs", kWings * rib_mass, kWings * rib_I_z);

  add("connectors", m.hub_connector_kg + kWings * m.wing_connector_kg + n_motors * m.motor_mount_kg,
      kWings * m.wing_connector_kg * g.r_root_m * g.r_root_m + n_motors * m.motor_mount_kg * r_m2);
  add("glue", m.glue_kg, 0.0);
  return out;
}

}  // namespace samara::design
