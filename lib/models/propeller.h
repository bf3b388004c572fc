// Motor-driven propeller with axial free stream (docs/models.md §5, Eqs. 22–25).
//
// The coefficients are those of the dimensionally consistent form: with
// X = v_i/(r_p ω), S = v_s/(r_p ω) and a = c1/(4π ρ r_p⁴),
//   t_p = c1 ω² (c2 − X − S)                 (N)
//   τ_p = c3 ω² + r_p t_p (κ_p X + S)        (N·m)
//   X   = ½ sqrt((a + S)² + 4a(c2 − S)) − ½(a + S).
// (The paper prints c1/(4πρ) for a, i.e. r_p absorbed into its c1.)
#pragma once

#include <cmath>
#include <numbers>
#include <type_traits>

#include "lib/common/status.h"
#include "lib/models/dc_motor.h"
#include "lib/models/revolving_wing.h"  // kAirDensity20C, internal::Value

namespace samara::models {

template <typename T = double>
struct PropellerCoefficients {
  T c1{};       ///< N·s²  (thrust scale)
  T c2{};       ///< dimensionless (zero-thrust inflow ratio)
  T c3{};       ///< N·m·s² (profile torque)
  T kappa_p{};  ///< dimensionless (induced-power factor)
};

struct PropellerSpec {
  double radius_m = 0.0;
  double rho_kg_per_m3 = kAirDensity20C;
};

/// OK when radius and ρ are finite and positive.
Status ValidatePropellerSpec(const PropellerSpec& spec);
/// OK when c1, c2, c3 > 0 and κ_p ≥ 0 (all finite).
Status ValidatePropellerCoefficients(const PropellerCoefficients<double>& coeffs);

/// a = c1 / (4π ρ r_p⁴).
template <typename T>
T InducedGroup(const PropellerCoefficients<T>& p, const PropellerSpec& spec) {
  const double r2 = spec.radius_m * spec.radius_m;
  return p.c1 / (4.0 * std::numbers::pi * spec.rho_kg_per_m3 * r2 * r2);
}

/// Induced velocity v_i = X r_p ω (m/s), written without division so it is
/// finite at ω = 0: v_i = ½ sqrt((a w − v_s)² + 4 a c2 w²) − ½(a w + v_s),
/// w = r_p ω (the radicand is Eq. 25's, rearranged).
template <typename T>
T InducedVelocity(const PropellerCoefficients<T>& p, const T& omega_rad_per_s,
                  const T& v_s_m_per_s, const PropellerSpec& spec) {
  using std::sqrt;
  const T a = InducedGroup(p, spec);
  const T w = spec.radius_m * omega_rad_per_s;
  const T d = a * w - v_s_m_per_s;
  const T radicand = d * d + 4.0 * a * p.c2 * w * w;
  if (!(internal::Value(radicand) > 0.0)) return T(0.0) * w;
  return 0.5 * sqrt(radicand) - 0.5 * (a * w + v_s_m_per_s);
}

/// Thrust t_p = c1 ω² (c2 − X − S), N.
template <typename T>
T PropellerThrustN(const PropellerCoefficients<T>& p, const T& omega_rad_per_s,
                   const T& v_s_m_per_s, const PropellerSpec& spec) {
  const T vi = InducedVelocity(p, omega_rad_per_s, v_s_m_per_s, spec);
  return p.c1 * omega_rad_per_s / spec.radius_m *
         (p.c2 * spec.radius_m * omega_rad_per_s - vi - v_s_m_per_s);
}

/// Shaft torque τ_p = c3 ω² + r_p t_p (κ_p X + S), N·m.
template <typename T>
T PropellerTorqueNm(const PropellerCoefficients<T>& p, const T& omega_rad_per_s,
                    const T& v_s_m_per_s, const PropellerSpec& spec) {
  const T vi = InducedVelocity(p, omega_rad_per_s, v_s_m_per_s, spec);
  // r_p t_p (κ X + S) = (t_p / ω)(κ v_i + v_s), and t_p / ω has no 1/ω.
  const T tp_over_omega =
      p.c1 / spec.radius_m * (p.c2 * spec.radius_m * omega_rad_per_s - vi - v_s_m_per_s);
  return p.c3 * omega_rad_per_s * omega_rad_per_s + tp_over_omega * (p.kappa_p * vi + v_s_m_per_s);
}

/// Steady state of the motor driving the propeller at (u_m, v_s).
template <typename T = double>
struct MotorPropellerState {
  T omega_rad_per_s{};
  T thrust_N{};
  T torque_N_m{};
  T current_A{};
  T power_W{};  ///< electrical input u_m i
};

namespace internal {
// ω solving τ_m(u, ω) = τ_p(ω, v_s) on (0, u/k_m), in double.
Result<double> SolveSteadyOmega(const MotorConstants& motor,
                                const PropellerCoefficients<double>& p, const PropellerSpec& spec,
                                double u_m_V, double v_s_m_per_s);
}  // namespace internal

/// Solves τ_m = τ_p for ω on (0, u_m/k_m) (bracket checked) and returns ω,
/// thrust, torque, current and power. For T = ceres::Jet the derivatives of
/// every output with respect to {c1, c2, c3, κ_p} are exact (the
/// implicit-function theorem on the torque balance).
/// Errors: OUT_OF_RANGE for u_m ≤ 0 or v_s < 0 or bad constants, INTERNAL
/// when the balance has no root in the bracket.
template <typename T>
Result<MotorPropellerState<T>> SolveMotorPropeller(const MotorConstants& motor,
                                                   const PropellerCoefficients<T>& p,
                                                   const PropellerSpec& spec, double u_m_V,
                                                   double v_s_m_per_s) {
  using internal::Value;
  const PropellerCoefficients<double> p0{Value(p.c1), Value(p.c2), Value(p.c3), Value(p.kappa_p)};
  Result<double> omega0 = internal::SolveSteadyOmega(motor, p0, spec, u_m_V, v_s_m_per_s);
  if (!omega0.ok()) return omega0.status();
  const T v_s(v_s_m_per_s);
  T omega;
  if constexpr (std::is_arithmetic_v<T>) {
    omega = *omega0;
  } else {
    // h(ω; θ) = τ_m(ω) − τ_p(ω; θ); dω/dθ = −h_θ / h_ω, h_ω in double by a
    // one-dimensional Jet.
    using J1 = ceres::Jet<double, 1>;
    const PropellerCoefficients<J1> pj{J1(p0.c1), J1(p0.c2), J1(p0.c3), J1(p0.kappa_p)};
    const J1 wj(*omega0, 0);
    const J1 hj = MotorTorqueNm(motor, J1(u_m_V), wj) - PropellerTorqueNm(pj, wj, J1(v_s_m_per_s), spec);
    const double h_omega = hj.v[0];
    const T w0(*omega0);
    const T h = MotorTorqueNm(motor, T(u_m_V), w0) - PropellerTorqueNm(p, w0, v_s, spec);
    omega = w0 - h / h_omega;
  }
  MotorPropellerState<T> s;
  s.omega_rad_per_s = omega;
  s.thrust_N = PropellerThrustN(p, omega, v_s, spec);
  s.torque_N_m = PropellerTorqueNm(p, omega, v_s, spec);
  s.current_A = MotorCurrentA(motor, T(u_m_V), omega);
  s.power_W = u_m_V * s.current_A;
  return s;
}

}  // namespace samara::models
