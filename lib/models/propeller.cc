#include "lib/models/propeller.h"

#include <cmath>

#include <fmt/format.h>

#include "lib/models/root_finding.h"

namespace samara::models {

Status ValidatePropellerSpec(const PropellerSpec& spec) {
  if (!std::isfinite(spec.radius_m) || !std::isfinite(spec.rho_kg_per_m3)) {
    return InvalidArgumentError("propeller radius and air density must be finite");
  }
  if (spec.radius_m <= 0.0) {
    return OutOfRangeError(fmt::format("propeller radius must be positive, got {} m", spec.radius_m));
  }
  if (spec.rho_kg_per_m3 <= 0.0) {
    return OutOfRangeError(
        fmt::format("air density must be positive, got {} kg/m^3", spec.rho_kg_per_m3));
  }
  return Status::Ok();
}

Status ValidatePropellerCoefficients(const PropellerCoefficients<double>& p) {
  for (double v : {p.c1, p.c2, p.c3, p.kappa_p}) {
    if (!std::isfinite(v)) return InvalidArgumentError("propeller coefficients must be finite");
  }
  if (p.c1 <= 0.0 || p.c2 <= 0.0 || p.c3 <= 0.0 || p.kappa_p < 0.0) {
    return OutOfRangeError(fmt::format(
        "propeller coefficients out of range (need c1, c2, c3 > 0, kappa_p >= 0): "
        "c1 = {}, c2 = {}, c3 = {}, kappa_p = {}",
        p.c1, p.c2, p.c3, p.kappa_p));
  }
  return Status::Ok();
}

namespace internal {

Result<double> SolveSteadyOmega(const MotorConstants& motor,
                                const PropellerCoefficients<double>& p, const PropellerSpec& spec,
                                double u_m_V, double v_s_m_per_s) {
  SAMARA_RETURN_IF_ERROR(ValidateMotor(motor));
  SAMARA_RETURN_IF_ERROR(ValidatePropellerSpec(spec));
  SAMARA_RETURN_IF_ERROR(ValidatePropellerCoefficients(p));
  if (!std::isfinite(u_m_V) || !std::isfinite(v_s_m_per_s)) {
    return InvalidArgumentError("supply voltage and free-stream speed must be finite");
  }
  if (u_m_V <= 0.0) {
    return OutOfRangeError(fmt::format("supply voltage must be positive, got {} V", u_m_V));
  }
  if (v_s_m_per_s < 0.0) {
    return OutOfRangeError(
        fmt::format("free-stream speed must not be negative, got {} m/s", v_s_m_per_s));
  }
  // h(ω) = τ_m − τ_p: positive at rest (the motor's stall torque against a
  // propeller that at most windmills), negative at the no-load speed unless
  // the free stream drives the propeller.
  auto h = [&](double omega) {
    return MotorTorqueNm(motor, u_m_V, omega) - PropellerTorqueNm(p, omega, v_s_m_per_s, spec);
  };
  const double hi = MotorNoLoadSpeed(motor, u_m_V);
  const double h_lo = h(0.0), h_hi = h(hi);
  if (!(h_lo > 0.0) || !(h_hi < 0.0)) {
    return InternalError(fmt::format(
        "no motor-propeller steady state on (0, {:.6g}) rad/s at u_m = {} V, v_s = {} m/s "
        "(torque balance {:.3g} N·m at rest, {:.3g} N·m at the no-load speed)",
        hi, u_m_V, v_s_m_per_s, h_lo, h_hi));
  }
  const std::optional<double> omega = BrentRoot(h, 0.0, hi, h_lo, h_hi, 1e-10 * hi);
  if (!omega) {
    return InternalError(fmt::format(
        "motor-propeller steady state did not converge at u_m = {} V, v_s = {} m/s", u_m_V,
        v_s_m_per_s));
  }
  return *omega;
}

}  // namespace internal
}  // namespace samara::models
