// DC motor constants (docs/models.md §4): ω = a u_m + b i, no intercept,
// k_m = 1/a, R_m = −b/a.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "lib/common/status.h"
#include "lib/models/dc_motor.h"
#include "lib/sysid/fit_types.h"

namespace samara::sysid {

struct MotorPoint {
  double u_m_V = 0.0;
  double current_A = 0.0;
  double omega_rad_per_s = 0.0;
};

struct MotorFit {
  Estimate k_m;  ///< V·s/rad, SE by the delta method from cov(a, b)
  Estimate R_m;  ///< Ω
  Eigen::Matrix2d covariance_ab = Eigen::Matrix2d::Zero();
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Zero();  ///< of (k_m, R_m), delta method
  ResidualSummary omega;  ///< rad/s; omega.rmse is `rmse_omega`
  int n = 0;
  std::string method;
  /// Rank and conditioning of the design matrix (u_m, i); a fit whose
  /// constants are not physical (k_m or R_m ≤ 0) is not identified either.
  Identification identification;
  std::vector<QuantityRange> data_range;  ///< u_m (V), current (A), omega (rad/s)

  models::MotorConstants constants() const { return {k_m.value, R_m.value}; }
};

/// Collinear (u_m, i) or fitted constants that are not physical give a fit
/// with identification.identified() false.
/// Errors: INVALID_ARGUMENT for non-finite values, n ≤ 2, or voltage or
/// current zero on every point; OUT_OF_RANGE for a negative speed.
Result<MotorFit> FitMotorConstants(const std::vector<MotorPoint>& points);

}  // namespace samara::sysid
