// Steady-state brushed/coreless DC motor (docs/models.md §4):
// u_m = i R_m + k_m ω,  τ_m = k_m i.
#pragma once

#include "lib/common/status.h"

namespace samara::models {

struct MotorConstants {
  double k_m_V_s_per_rad = 0.0;  ///< back-EMF = torque constant
  double R_m_ohm = 0.0;          ///< winding resistance
};

/// OK when both constants are finite and positive.
Status ValidateMotor(const MotorConstants& motor);

/// i = (u_m − k_m ω) / R_m, amperes.
template <typename T>
T MotorCurrentA(const MotorConstants& motor, const T& u_m_V, const T& omega_rad_per_s) {
  return (u_m_V - motor.k_m_V_s_per_rad * omega_rad_per_s) / motor.R_m_ohm;
}

/// τ_m = k_m (u_m − k_m ω) / R_m, N·m.
template <typename T>
T MotorTorqueNm(const MotorConstants& motor, const T& u_m_V, const T& omega_rad_per_s) {
  return motor.k_m_V_s_per_rad * MotorCurrentA(motor, u_m_V, omega_rad_per_s);
}

/// No-load speed u_m / k_m, rad/s: the upper end of the steady-state bracket.
inline double MotorNoLoadSpeed(const MotorConstants& motor, double u_m_V) {
  return u_m_V / motor.k_m_V_s_per_rad;
}

}  // namespace samara::models
