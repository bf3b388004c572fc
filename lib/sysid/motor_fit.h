// DC motor constants (MODELS.md §4): ω = a u_m + b i, no intercept,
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
  ResidualSummary omega;  ///< rad/s; omega.rmse is `rmse_omega`
  int n = 0;
  std::string method;

  models::MotorConstants constants() const { return {k_m.value, R_m.value}; }
};

/// Errors: INVALID_ARGUMENT for non-finite values, n ≤ 2 or collinear
/// (u_m, i); OUT_OF_RANGE for a negative speed or the fitted k_m or R_m not
/// positive.
Result<MotorFit> FitMotorConstants(const std::vector<MotorPoint>& points);

}  // namespace samara::sysid
