#include "lib/design/hover.h"

#include <ceres/jet.h>
#include <fmt/format.h>

#include <cmath>
#include <numbers>

#include "lib/design/chord_polynomial.h"
#include "lib/models/root_finding.h"
#include "lib/models/wing_station.h"

namespace samara::design {

Status ValidateDesignModels(const DesignModels& m) {
  SAMARA_RETURN_IF_ERROR(models::ValidateMotor(m.motor));
  SAMARA_RETURN_IF_ERROR(models::ValidatePropellerSpec(m.propeller_spec()));
  SAMARA_RETURN_IF_ERROR(models::ValidatePropellerCoefficients(m.propeller));
  for (double v : {m.lift_drag.C_L0, m.lift_drag.C_L1, m.lift_drag.C_D0, m.lift_drag.C_D1}) {
    if (!std::isfinite(v)) return InvalidArgumentError("lift/drag coefficients must be finite");
  }
  if (!std::isfinite(m.g_m_per_s2) || m.g_m_per_s2 <= 0.0) {
    return OutOfRangeError(fmt::format("gravity must be positive, got {} m/s^2", m.g_m_per_s2));
  }
  return Status::Ok();
}

Result<models::WingGeometry> HoverModel::Wing(const VehicleDesign& d) const {
  if (d.gamma.empty()) return InvalidArgumentError("design: empty chord polynomial");
  return models::WingGeometry::FromPolynomial("design", d.r_root_m, d.r_tip_m, d.gamma);
}

Result<models::RevolvingWingModel> HoverModel::WingModel(const VehicleDesign& d) const {
  Result<models::WingGeometry> geometry = Wing(d);
  if (!geometry.ok()) return geometry.status();
  return models::RevolvingWingModel::Create(*geometry, wing_nodes_);
}

Result<HoverModel::WingAero> HoverModel::Aero(const VehicleDesign& d) const {
  Result<models::RevolvingWingModel> wing = WingModel(d);
  if (!wing.ok()) return wing.status();
  return Aero(d, *wing);
}

Result<HoverModel::WingAero> HoverModel::Aero(const VehicleDesign& d,
                                              const models::RevolvingWingModel& wing) const {
  const models::WingCoefficients<double> k =
      wing.Coefficients(models_.lift_drag, d.beta_rad, models_.rho_kg_per_m3);
  if (!(k.C_T > 0.0) || !std::isfinite(k.C_T) || !std::isfinite(k.C_Q)) {
    return OutOfRangeError(
        fmt::format("design: the wings give no lift (C_T = {:.4g} N·s² at beta = {:.3g} deg)",
                    k.C_T, d.beta_rad * 180.0 / std::numbers::pi));
  }
  return WingAero{wing.geometry(), k.C_T, k.C_Q, wing.stations()};
}

Result<HoverState> HoverModel::Common(const VehicleDesign& d, const WingAero& aero) const {
  if (!(d.r_m > 0.0) || !std::isfinite(d.r_m)) {
    return OutOfRangeError(fmt::format("design: motor radius must be positive, got {} m", d.r_m));
  }
  HoverState h;
  h.C_T = aero.C_T;
  h.C_Q = aero.C_Q;
  h.mass = ComputeMass(mass_, {d.r_m, d.r_root_m, d.r_tip_m, d.gamma});
  const double weight = h.mass.total_kg * models_.g_m_per_s2;
  h.omega_rad_per_s = std::sqrt(weight / h.C_T);
  h.v_s_m_per_s = h.omega_rad_per_s * d.r_m;
  h.thrust_required_N = h.C_Q * h.omega_rad_per_s * h.omega_rad_per_s / (mass_.motor_count * d.r_m);
  h.hover_residual = (h.C_T * h.omega_rad_per_s * h.omega_rad_per_s - weight) / weight;
  h.area_m2 = aero.geometry.AreaM2();
  h.aspect_ratio = aero.geometry.AspectRatio();
  const PolynomialRange range = PolynomialRangeOn(d.gamma, d.r_root_m, d.r_tip_m);
  h.max_chord_m = range.max;
  h.max_chord_r_m = range.argmax;
  h.min_chord_m = range.min;
  h.wing_stations = aero.stations;
  return h;
}

Result<HoverState> HoverModel::AtVoltage(const VehicleDesign& d, double u_m_V) const {
  Result<WingAero> aero = Aero(d);
  if (!aero.ok()) return aero.status();
  return AtVoltage(d, *aero, u_m_V);
}

Result<HoverState> HoverModel::AtVoltage(const VehicleDesign& d, const WingAero& aero,
                                         double u_m_V) const {
  Result<HoverState> h = Common(d, aero);
  if (!h.ok()) return h;
  Result<PropulsionState> p = PropulsionAtVoltage(u_m_V, h->v_s_m_per_s);
  if (!p.ok()) return p.status();
  h->propulsion = *p;
  const double torque = h->C_Q * h->omega_rad_per_s * h->omega_rad_per_s;
  h->yaw_residual = (mass_.motor_count * d.r_m * p->thrust_N - torque) / torque;
  return h;
}

Result<HoverState> HoverModel::Trimmed(const VehicleDesign& d) const {
  Result<WingAero> aero = Aero(d);
  if (!aero.ok()) return aero.status();
  return Trimmed(d, *aero);
}

Result<HoverState> HoverModel::Trimmed(const VehicleDesign& d, const WingAero& aero) const {
  Result<HoverState> h = Common(d, aero);
  if (!h.ok()) return h;
  Result<PropulsionState> p = PropulsionForThrust(h->thrust_required_N, h->v_s_m_per_s);
  if (!p.ok()) return p.status();
  h->propulsion = *p;
  const double torque = h->C_Q * h->omega_rad_per_s * h->omega_rad_per_s;
  h->yaw_residual = (mass_.motor_count * d.r_m * p->thrust_N - torque) / torque;
  return h;
}

Result<std::vector<SpanStation>> HoverModel::Profile(const VehicleDesign& d, int stations) const {
  if (stations < 2) return InvalidArgumentError("profile: need at least 2 stations");
  Result<HoverState> h = Trimmed(d);
  if (!h.ok()) return h.status();
  Result<models::WingGeometry> geometry = Wing(d);
  if (!geometry.ok()) return geometry.status();
  const double span = d.r_tip_m - d.r_root_m, w2 = h->omega_rad_per_s * h->omega_rad_per_s;
  std::vector<SpanStation> out;
  for (int k = 0; k < stations; ++k) {
    SpanStation s;
    s.r_m = d.r_root_m + span * k / (stations - 1);
    s.chord_m = std::max(0.0, EvaluatePolynomial(d.gamma, s.r_m));
    const double r_eval = k == stations - 1 ? d.r_tip_m - 1e-4 * span : s.r_m;
    const models::WingStation st = models::SolveWingStation(
        *geometry, models_.lift_drag, d.beta_rad, r_eval, models_.rho_kg_per_m3);
    s.loaded = st.loaded;
    if (st.loaded) {
      s.alpha_rad = st.alpha_rad;
      s.phi_rad = st.phi_rad;
      s.lift_N_per_m = 0.5 * st.dC_T * w2;
    }
    out.push_back(s);
  }
  return out;
}

namespace {

// τ_m − τ_p at (u, ω, v_s) and its ω-derivative, for the Newton polish.
std::pair<double, double> TorqueBalance(const DesignModels& m, double u_m, double omega,
                                        double v_s) {
  using J = ceres::Jet<double, 1>;
  const models::PropellerCoefficients<J> p{J(m.propeller.c1), J(m.propeller.c2), J(m.propeller.c3),
                                           J(m.propeller.kappa_p)};
  const J w(omega, 0);
  const J h = models::MotorTorqueNm(m.motor, J(u_m), w) -
              models::PropellerTorqueNm(p, w, J(v_s), m.propeller_spec());
  return {h.a, h.v[0]};
}

}  // namespace

Result<PropulsionState> HoverModel::PropulsionAtVoltage(double u_m_V, double v_s) const {
  Result<models::MotorPropellerState<double>> s = models::SolveMotorPropeller(
      models_.motor, models_.propeller, models_.propeller_spec(), u_m_V, v_s);
  if (!s.ok()) return s.status();
  // The bracketed solve stops at 1e-10 of the no-load speed; two Newton
  // steps make ω (and so the power) smooth to rounding for the optimizer's
  // finite differences.
  double omega = s->omega_rad_per_s;
  for (int i = 0; i < 2; ++i) {
    const auto [h, dh] = TorqueBalance(models_, u_m_V, omega, v_s);
    if (!(std::abs(dh) > 0.0)) break;
    const double next = omega - h / dh;
    if (!(std::abs(next - omega) < 1e-6 * omega)) break;  // stay on the bracketed root
    omega = next;
  }
  const models::PropellerSpec spec = models_.propeller_spec();
  PropulsionState out;
  out.u_m_V = u_m_V;
  out.omega_rad_per_s = omega;
  out.thrust_N = models::PropellerThrustN(models_.propeller, omega, v_s, spec);
  out.current_A = models::MotorCurrentA(models_.motor, u_m_V, omega);
  out.power_W = mass_.motor_count * u_m_V * out.current_A;
  return out;
}

Result<PropulsionState> HoverModel::PropulsionForThrust(double thrust_N, double v_s) const {
  if (!(thrust_N > 0.0) || !std::isfinite(thrust_N) || !(v_s >= 0.0) || !std::isfinite(v_s)) {
    return OutOfRangeError(
        fmt::format("propulsion: need a positive thrust and free stream >= 0, got {} N at {} m/s",
                    thrust_N, v_s));
  }
  const models::PropellerSpec spec = models_.propeller_spec();
  auto f = [&](double omega) {
    return models::PropellerThrustN(models_.propeller, omega, v_s, spec) - thrust_N;
  };
  // t_p(ω) is negative at small ω when v_s > 0 (windmilling) and zero at
  // ω = 0 when v_s = 0; it grows like c1 ω² (c2 − X∞) at large ω.
  double lo = 0.0, f_lo = -thrust_N, hi = 100.0, f_hi = f(hi);
  while (!(f_hi > 0.0) && hi < 1e7) {
    lo = hi;
    f_lo = f_hi;
    hi *= 2.0;
    f_hi = f(hi);
  }
  if (!(f_hi > 0.0)) {
    return OutOfRangeError(fmt::format(
        "propulsion: no propeller speed gives {:.4g} N at v_s = {:.4g} m/s", thrust_N, v_s));
  }
  const std::optional<double> root = models::BrentRoot(f, lo, hi, f_lo, f_hi, 1e-12 * hi);
  if (!root) return InternalError("propulsion: thrust solve did not converge");
  double omega = *root;
  // Newton polish on t_p(ω) = thrust.
  using J = ceres::Jet<double, 1>;
  const models::PropellerCoefficients<J> pj{J(models_.propeller.c1), J(models_.propeller.c2),
                                            J(models_.propeller.c3), J(models_.propeller.kappa_p)};
  for (int i = 0; i < 2; ++i) {
    const J t = models::PropellerThrustN(pj, J(omega, 0), J(v_s), spec);
    if (!(t.v[0] > 0.0)) break;
    const double next = omega - (t.a - thrust_N) / t.v[0];
    if (!(std::abs(next - omega) < 1e-6 * omega)) break;
    omega = next;
  }
  const double torque = models::PropellerTorqueNm(models_.propeller, omega, v_s, spec);
  PropulsionState out;
  out.omega_rad_per_s = omega;
  out.thrust_N = models::PropellerThrustN(models_.propeller, omega, v_s, spec);
  out.current_A = torque / models_.motor.k_m_V_s_per_rad;
  out.u_m_V = models_.motor.R_m_ohm * out.current_A + models_.motor.k_m_V_s_per_rad * omega;
  out.power_W = mass_.motor_count * out.u_m_V * out.current_A;
  if (!(out.current_A > 0.0) || !(out.u_m_V > 0.0)) {
    return OutOfRangeError(fmt::format(
        "propulsion: {:.4g} N at v_s = {:.4g} m/s needs no motor torque (the free stream drives "
        "the propeller)",
        thrust_N, v_s));
  }
  return out;
}

}  // namespace samara::design
