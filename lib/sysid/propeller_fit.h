// Propeller coefficient identification (docs/models.md §5), with and without
// the motor model.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "lib/common/status.h"
#include "lib/models/dc_motor.h"
#include "lib/models/propeller.h"
#include "lib/sysid/fit_types.h"

namespace samara::sysid {

enum class PropellerMethod {
  kCeres,       ///< bounded Levenberg–Marquardt from a coarse grid
  kNelderMead,  ///< NLopt Nelder–Mead from the same grid
};

struct PropellerFitOptions {
  models::PropellerSpec spec;  ///< radius (required) and ρ
  PropellerMethod method = PropellerMethod::kCeres;
};

/// One motor-driven point: supply voltage, free stream, measured thrust and
/// optionally the measured speed.
struct MotorPropellerPoint {
  double u_m_V = 0.0;
  double v_s_m_per_s = 0.0;
  double thrust_N = 0.0;
  std::optional<double> omega_rad_per_s;
};

struct MotorPropellerFit {
  Estimate c1, c2, c3, kappa_p;
  Eigen::Matrix4d covariance = Eigen::Matrix4d::Zero();  ///< order c1, c2, c3, κ_p
  ResidualSummary thrust;                 ///< N; thrust.rmse is `rmse_thrust`
  std::optional<ResidualSummary> omega;   ///< rad/s, when ω was given
  /// Weights used: residuals are thrust/σ_T and ω/σ_ω (see FitMotorPropeller).
  double thrust_sigma_N = 0.0;
  double omega_sigma_rad_per_s = 0.0;
  double objective = 0.0;  ///< ½ Σ weighted residual² at the estimate
  models::PropellerSpec spec;
  models::MotorConstants motor;
  int n = 0;
  std::string method;
  /// Rank and conditioning of the weighted Jacobian, bounds; for static
  /// data only (every v_s = 0) the combinations the data pin (k, k_tau).
  Identification identification;
  /// u_m (V), v_s (m/s), omega (rad/s; measured, else the model's at the
  /// estimate), thrust (N).
  std::vector<QuantityRange> data_range;

  models::PropellerCoefficients<double> coefficients() const {
    return {c1.value, c2.value, c3.value, kappa_p.value};
  }
};

/// Fits {c1, c2, c3, κ_p} with k_m, R_m, r_p, ρ known, to thrust (and ω when
/// every point has it) through the steady state τ_m = τ_p.
/// Weighting when ω is present: residuals are divided by σ_T and σ_ω, taken
/// in a first pass as the RMS of each measured series and then re-estimated
/// once from the per-series residual RMS of that pass (two-step feasible
/// weighted LS), so each series counts by its own noise level.
/// Errors: INVALID_ARGUMENT for non-finite values, n ≤ 4, or ω given on some
/// points only; OUT_OF_RANGE for zero/negative radius, ρ, u_m, or v_s < 0;
/// INTERNAL when no start converges.
Result<MotorPropellerFit> FitMotorPropeller(const std::vector<MotorPropellerPoint>& points,
                                            const models::MotorConstants& motor,
                                            const PropellerFitOptions& options);

/// A propeller point with measured speed (no motor model).
struct PropellerPoint {
  double omega_rad_per_s = 0.0;
  double v_s_m_per_s = 0.0;
  double thrust_N = 0.0;
  std::optional<double> torque_N_m;  ///< shaft torque
};

struct PropellerFit {
  Estimate c1, c2;
  std::optional<Estimate> c3, kappa_p;  ///< when torque was given
  ResidualSummary thrust;
  std::optional<ResidualSummary> torque;
  double objective = 0.0;
  models::PropellerSpec spec;
  int n = 0;
  std::string method;
  /// Order c1, c2 (, c3, κ_p with torque); zero where not fitted.
  Eigen::Matrix4d covariance = Eigen::Matrix4d::Zero();
  /// As MotorPropellerFit's. Static data (every v_s = 0) cannot separate
  /// c1 from c2: thrust = ω² c1 (c2 − X(c1, c2)) for every (c1, c2) on one
  /// curve, so the fit is not identified and reports k = c1 (c2 − X0).
  Identification identification;
  std::vector<QuantityRange> data_range;  ///< omega, v_s, thrust (, torque)
};

/// Thrust only fixes c1, c2 (X depends on both). With torque on every point
/// all four are fitted jointly to thrust and torque, weighted per series as
/// in FitMotorPropeller. Errors as FitMotorPropeller (n ≤ 2 without torque,
/// n ≤ 2 with it (2n residuals, 4 parameters), torque on some points only,
/// ω ≤ 0).
Result<PropellerFit> FitPropeller(const std::vector<PropellerPoint>& points,
                                  const PropellerFitOptions& options);

/// A UIUC-database-style row: n in rev/s, J = V/(n D), C_T = T/(ρ n² D⁴),
/// C_P = P/(ρ n³ D⁵), D = 2 r_p.
struct UiucPropellerRow {
  double rev_per_s = 0.0;
  double advance_ratio = 0.0;
  double C_T = 0.0;
  double C_P = 0.0;
};

/// (ω = 2πn, v_s = J n D, T = C_T ρ n² D⁴, τ = C_P ρ n² D⁵ / 2π).
/// Errors: INVALID_ARGUMENT for non-finite values, OUT_OF_RANGE for n ≤ 0,
/// J < 0 or a bad spec.
Result<std::vector<PropellerPoint>> PropellerPointsFromUiuc(
    const std::vector<UiucPropellerRow>& rows, const models::PropellerSpec& spec);

}  // namespace samara::sysid
