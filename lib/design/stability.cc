#include "lib/design/stability.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <complex>

#include "lib/models/gauss_legendre.h"
#include "lib/models/wing_station.h"

namespace samara::design {

Status ValidateStabilityInputs(const StabilityInputs& in) {
  const std::pair<const char*, double> positive[] = {
      {"I_z", in.I_z_kg_m2},        {"I_d", in.I_d_kg_m2}, {"c", in.c_N_m_s},
      {"b", in.b_N_s_per_m},        {"mass", in.mass_kg},  {"g", in.g_m_per_s2},
      {"omega", in.omega_rad_per_s}};
  for (const auto& [name, v] : positive) {
    if (!std::isfinite(v) || v <= 0.0) {
      return OutOfRangeError(fmt::format("stability: {} must be finite and > 0, got {}", name, v));
    }
  }
  if (!std::isfinite(in.gamma_kg_m) || in.gamma_kg_m < 0.0) {
    return OutOfRangeError(
        fmt::format("stability: gamma must be finite and >= 0, got {}", in.gamma_kg_m));
  }
  if (!std::isfinite(in.l_cp_m)) return InvalidArgumentError("stability: l_cp must be finite");
  return Status::Ok();
}

StabilityMargins Eq13Margins(const StabilityInputs& in) {
  const double W = in.omega_rad_per_s, mg = in.mass_kg * in.g_m_per_s2;
  const double bc = in.b_N_s_per_m * in.c_N_m_s;
  StabilityMargins m;
  m.bound_1_m =
      (in.I_z_kg_m2 * in.I_z_kg_m2 * W * W + in.c_N_m_s * in.c_N_m_s) / (mg * in.I_d_kg_m2) +
      in.gamma_kg_m * in.I_z_kg_m2 * W / bc;
  m.bound_2_m = -in.I_z_kg_m2 * W * in.gamma_kg_m / bc +
                in.I_d_kg_m2 * mg * W * W * in.gamma_kg_m * in.gamma_kg_m / (bc * bc);
  m.margin_1_m = in.l_cp_m - m.bound_1_m;
  m.margin_2_m = in.l_cp_m - m.bound_2_m;
  m.stable = m.margin_1_m > 0.0 && m.margin_2_m > 0.0;
  return m;
}

ReducedModelCheck ReducedModelRoots(const StabilityInputs& in) {
  using C = std::complex<double>;
  const double W = in.omega_rad_per_s, mg = in.mass_kg * in.g_m_per_s2;
  const C a(in.I_d_kg_m2, 0.0);
  const C b(in.c_N_m_s, -in.I_z_kg_m2 * W);
  const C c(in.l_cp_m * mg, -in.gamma_kg_m * W * mg / in.b_N_s_per_m);
  const C root = std::sqrt(b * b - 4.0 * a * c);
  // The cancellation-free pair of the quadratic formula.
  const C q = -0.5 * (b + (std::real(std::conj(b) * root) >= 0.0 ? root : -root));
  const C s1 = q / a;
  const C s2 = std::abs(q) > 0.0 ? c / q : C(0.0);
  ReducedModelCheck out;
  out.max_real_part_per_s = std::max(s1.real(), s2.real());
  out.stable = out.max_real_part_per_s < 0.0;
  const double bc = in.b_N_s_per_m * in.c_N_m_s;
  out.bound_m = in.gamma_kg_m * in.gamma_kg_m * W * W * mg * in.I_d_kg_m2 / (bc * bc) -
                in.gamma_kg_m * in.I_z_kg_m2 * W * W / bc;
  out.margin_m = in.l_cp_m - out.bound_m;
  return out;
}

StabilityInputs AtOffset(const StabilityInputs& reference, const BatteryShift& shift,
                         double l_cp_m) {
  StabilityInputs in = reference;
  in.l_cp_m = l_cp_m;
  if (shift.battery_kg > 0.0 && shift.battery_kg < reference.mass_kg) {
    const double m = reference.mass_kg, mb = shift.battery_kg;
    const double delta = (l_cp_m - reference.l_cp_m) * m / mb;  // battery moved down by δ
    const double mu = mb * (m - mb) / m;
    const double d = shift.offset_m;
    in.I_d_kg_m2 = reference.I_d_kg_m2 + mu * ((d + delta) * (d + delta) - d * d);
  }
  return in;
}

StabilityScan ScanLcp(const StabilityInputs& reference, const BatteryShift& shift, double lo,
                      double hi, int points) {
  StabilityScan scan;
  points = std::max(points, 3);
  auto margins = [&](double l) { return Eq13Margins(AtOffset(reference, shift, l)); };
  auto stable = [&](double l) {
    const StabilityInputs in = AtOffset(reference, shift, l);
    return in.I_d_kg_m2 > 0.0 && Eq13Margins(in).stable;
  };
  auto edge = [&](double a, double b) {  // stable(a) != stable(b)
    const bool sa = stable(a);
    for (int i = 0; i < 200 && std::abs(b - a) > 1e-9; ++i) {
      const double mid = 0.5 * (a + b);
      (stable(mid) == sa ? a : b) = mid;
    }
    return 0.5 * (a + b);
  };
  bool is_open = false;  // inside a stable interval that started at `open_at`
  double open_at = lo;
  double prev_l = lo;
  bool prev = false;
  for (int k = 0; k < points; ++k) {
    const double l = lo + (hi - lo) * k / (points - 1);
    const StabilityMargins m = margins(l);
    scan.l_cp_m.push_back(l);
    scan.margin_1_m.push_back(m.margin_1_m);
    scan.margin_2_m.push_back(m.margin_2_m);
    scan.reduced_margin_m.push_back(ReducedModelRoots(AtOffset(reference, shift, l)).margin_m);
    const bool s = stable(l);
    if (k == 0) {
      if (s) {
        is_open = true;
        open_at = l;
      }
    } else if (s != prev) {
      const double x = edge(prev_l, l);
      if (s) {
        is_open = true;
        open_at = x;
      } else if (is_open) {
        scan.bands.push_back({open_at, x, false});
        is_open = false;
      }
    }
    prev = s;
    prev_l = l;
  }
  if (is_open) {
    // Still stable at the end of the range: unbounded when both margins grow there.
    const StabilityMargins a = margins(hi - 1e-3 * (hi - lo)), b = margins(hi);
    const bool growing = b.margin_1_m >= a.margin_1_m && b.margin_2_m >= a.margin_2_m;
    scan.bands.push_back({open_at, hi, growing});
  }
  return scan;
}

Result<AerodynamicDerivatives> EstimateAerodynamicDerivatives(const HoverModel& model,
                                                              const VehicleDesign& design) {
  Result<HoverState> hover = model.Trimmed(design);
  if (!hover.ok()) return hover.status();
  Result<models::WingGeometry> wing = model.Wing(design);
  if (!wing.ok()) return wing.status();
  const models::LiftDragCoefficients<double>& k = model.models().lift_drag;
  const double rho = model.models().rho_kg_per_m3, W = hover->omega_rad_per_s;
  const double beta = design.beta_rad;
  // The loads vanish at the tip like a fractional power; 64 Gauss nodes
  // give these three integrals to better than 1e-4, plenty for estimates.
  const models::QuadratureRule rule = models::GaussLegendre(64);
  const double half = 0.5 * (design.r_tip_m - design.r_root_m);
  const double mid = 0.5 * (design.r_tip_m + design.r_root_m);
  AerodynamicDerivatives out;
  for (std::size_t i = 0; i < rule.nodes.size(); ++i) {
    const double r = mid + half * rule.nodes[i], w = half * rule.weights[i];
    const models::WingStation s = models::SolveWingStation(*wing, k, beta, r, rho);
    if (!s.loaded) continue;
    const double phi = s.phi_rad, alpha = s.alpha_rad, sp = std::sin(phi), cp = std::cos(phi);
    const double V = s.v_over_omega_m * W, U = V * cp, v = V * sp;
    const double cl = k.Lift(alpha), cd = k.Drag(alpha);
    const double dcl = 2.0 * k.C_L1 * std::cos(2.0 * alpha);  // dC_L/dα
    const double dcd = 2.0 * k.C_D1 * std::sin(2.0 * alpha);
    const double cn = cl * cp - cd * sp, cx = cl * sp + cd * cp;
    // d/dφ with α = β − φ: dα/dφ = −1.
    const double dcn = -dcl * cp - cl * sp + dcd * sp - cd * cp;
    const double dcx = -dcl * sp + cl * cp - dcd * cp - cd * sp;
    const double q = 0.5 * rho * s.chord_m * w;
    out.b_N_s_per_m += q * (2.0 * U * cx - v * dcx);
    out.gamma_kg_m += q * r * (2.0 * U * cn - v * dcn) / W;
    out.c_N_m_s += -q * r * r * (2.0 * v * cn + U * dcn);
  }
  if (!(out.b_N_s_per_m > 0.0) || !(out.c_N_m_s > 0.0) || !(out.gamma_kg_m >= 0.0)) {
    return OutOfRangeError(fmt::format(
        "stability: blade-element estimates out of range (b = {:.3g} N·s/m, c = {:.3g} N·m·s, "
        "gamma = {:.3g} kg·m); give b, c and gamma in the settings",
        out.b_N_s_per_m, out.c_N_m_s, out.gamma_kg_m));
  }
  return out;
}

}  // namespace samara::design
