// Thrust and torque coefficients of one wing configuration (docs/models.md §2):
// least-squares slopes through the origin, T = C_T Ω², Q = C_Q Ω².
#pragma once

#include <string>
#include <vector>

#include "lib/common/status.h"
#include "lib/sysid/fit_types.h"

namespace samara::sysid {

struct ThrustTorquePoint {
  double omega_rad_per_s = 0.0;
  double thrust_N = 0.0;
  double torque_N_m = 0.0;
};

struct ThrustTorqueFit {
  Estimate C_T;  ///< N·s², SE = sqrt(s² / Σ Ω⁴)
  Estimate C_Q;  ///< N·m·s²
  ResidualSummary thrust;
  ResidualSummary torque;
  int n = 0;
  std::string method;
  Identification identification;  ///< of C_T and C_Q (one design column, Ω²)
  std::vector<QuantityRange> data_range;  ///< omega (rad/s)
};

/// Errors: INVALID_ARGUMENT for a non-finite value or n < 2 (n ≤ p),
/// OUT_OF_RANGE for a negative speed or all speeds zero.
Result<ThrustTorqueFit> FitThrustTorqueCoefficients(const std::vector<ThrustTorquePoint>& points);

/// A point of a multi-configuration table (the `sysid ctcq` CSV rows).
struct ConfigurationPoint {
  std::string config;
  std::string wing;
  double pitch_rad = 0.0;
  ThrustTorquePoint point;
};

struct ConfigurationCoefficients {
  std::string config;
  std::string wing;
  double pitch_rad = 0.0;
  ThrustTorqueFit fit;
};

/// Groups by `config` (in order of first appearance) and fits each group.
/// Errors: those of FitThrustTorqueCoefficients (message names the config),
/// INVALID_ARGUMENT when one config's rows disagree on wing or pitch.
Result<std::vector<ConfigurationCoefficients>> FitAllConfigurations(
    const std::vector<ConfigurationPoint>& points);

}  // namespace samara::sysid
