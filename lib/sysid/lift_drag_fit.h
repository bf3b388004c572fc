// Lift/drag coefficient identification from empirical (C_T, C_Q) of many
// wing configurations (docs/models.md §3, Eq. 21):
//   min_θ Σ_i ((Ĉ_T,i(θ) − C_T,i)/C̄_T)² + ((Ĉ_Q,i(θ) − C_Q,i)/C̄_Q)²
// with C̄ the means of the empirical coefficients.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "lib/common/status.h"
#include "lib/models/lift_drag.h"
#include "lib/models/revolving_wing.h"
#include "lib/models/wing_geometry.h"
#include "lib/sysid/fit_types.h"

namespace samara::sysid {

/// One configuration's empirical coefficients (the `sysid wing` C.csv row).
struct WingConfiguration {
  WingConfiguration() = default;
  WingConfiguration(std::string config_name, std::string wing_name, double pitch, double c_t,
                    double c_q, std::optional<double> c_t_se = std::nullopt,
                    std::optional<double> c_q_se = std::nullopt)
      : config(std::move(config_name)), wing(std::move(wing_name)), pitch_rad(pitch), C_T(c_t),
        C_Q(c_q), C_T_se(c_t_se), C_Q_se(c_q_se) {}

  std::string config;
  std::string wing;  ///< names a WingGeometry
  double pitch_rad = 0.0;
  double C_T = 0.0;  ///< N·s²
  double C_Q = 0.0;  ///< N·m·s²
  /// Their standard errors from the ctcq fit (`sysid ctcq --out`), when
  /// known: they shape the residual variance of the reported covariance
  /// (never the estimate, which is Eq. 21's).
  std::optional<double> C_T_se, C_Q_se;
};

/// Which covariance the standard errors come from.
enum class LiftDragCovariance {
  /// The sandwich covariance of the Eq. 21 estimate with the residual
  /// variance per series (C_T, C_Q), shaped by the configurations' C_T_se,
  /// C_Q_se when given: calibrated (README, "Standard errors").
  kSandwich,
  /// s² (JᵀJ)⁻¹ with one residual variance s² = Eq. 21 / (2n − 4) for both
  /// series (the textbook Gauss–Newton one, and this project's before):
  /// miscalibrated when the two series' normalized noise differ.
  kPooled,
};

enum class LiftDragMethod {
  kCeres,       ///< Levenberg–Marquardt, IFT derivatives, from a coarse grid
  kNelderMead,  ///< NLopt Nelder–Mead (the paper's method), same starts
};

struct LiftDragFitOptions {
  double rho_kg_per_m3 = models::kAirDensity20C;
  LiftDragMethod method = LiftDragMethod::kCeres;
  /// Also solve with the other method and report its result in cross_check.
  bool cross_check = false;
  /// Gauss nodes per chord panel; ≤ 0 picks a converged count per geometry.
  int nodes_per_panel = 0;
  /// Threads for the geometries' quadratures, the start grid and the starts
  /// (the result does not depend on it).
  int threads = 2;
  LiftDragCovariance covariance = LiftDragCovariance::kSandwich;
};

/// Generic bounds of flat-wing LEV coefficients (order C_L0, C_L1, C_D0,
/// C_D1): an estimate on one of them is not identified.
inline constexpr double kLiftDragLower[4] = {-1.0, 0.05, 0.0, 0.0};
inline constexpr double kLiftDragUpper[4] = {1.5, 5.0, 2.0, 6.0};

struct ConfigurationPrediction {
  std::string config;
  std::string wing;
  double pitch_rad = 0.0;
  double C_T = 0.0, C_Q = 0.0;            ///< empirical
  double C_T_pred = 0.0, C_Q_pred = 0.0;  ///< model at the estimate
  double C_T_residual = 0.0, C_Q_residual = 0.0;  ///< empirical − model
};

/// The other method's answer to the same problem.
struct LiftDragCrossCheck {
  LiftDragMethod method = LiftDragMethod::kNelderMead;
  models::LiftDragCoefficients<double> coefficients;
  double objective = 0.0;
  std::string description;
};

struct LiftDragFit {
  Estimate C_L0, C_L1, C_D0, C_D1;
  /// Order C_L0, C_L1, C_D0, C_D1: the sandwich (robust) covariance of the
  /// Eq. 21 estimate, (JᵀJ)⁻¹ Jᵀ Ω J (JᵀJ)⁻¹, with Ω the residual variance
  /// per series (C_T, C_Q) estimated from the residuals (leverage-corrected)
  /// and shaped across configurations by their C_T_se, C_Q_se when every
  /// configuration has them. identification.covariance says which.
  Eigen::Matrix4d covariance = Eigen::Matrix4d::Zero();
  /// Converged, bounds, rank and conditioning of the normalized Jacobian.
  Identification identification;
  /// beta_deg (the configurations' pitches) and alpha_deg (the angle of
  /// attack of every loaded station at the estimate): where C_L(α), C_D(α)
  /// were seen.
  std::vector<QuantityRange> data_range;
  double objective = 0.0;  ///< Eq. 21 at the estimate
  double rmse_C_T = 0.0;   ///< N·s²
  double rmse_C_Q = 0.0;   ///< N·m·s²
  double rho_kg_per_m3 = 0.0;
  double mean_C_T = 0.0, mean_C_Q = 0.0;  ///< the C̄ normalizers
  std::vector<ConfigurationPrediction> configs;
  /// Normalized residuals (C_T then C_Q per config, i.e. 2i and 2i+1) beyond
  /// 3 residual SDs, reported as config indices.
  std::vector<int> outlier_configs;
  std::map<std::string, int> stations_per_wing;
  int n = 0;  ///< configurations (2n residuals, 4 parameters)
  std::string method;
  std::optional<LiftDragCrossCheck> cross_check;

  models::LiftDragCoefficients<double> coefficients() const {
    return {C_L0.value, C_L1.value, C_D0.value, C_D1.value};
  }
};

/// A fit that did not identify (no start converged, an estimate on a
/// bound, a singular or ill-conditioned Jacobian) is returned with
/// identification.identified() false: callers must check it.
/// Errors: INVALID_ARGUMENT for non-finite inputs, fewer than 3
/// configurations (2n ≤ 4) or a duplicate geometry; NOT_FOUND for a wing
/// name without geometry;
/// OUT_OF_RANGE for non-positive C_T/C_Q means, a negative standard error
/// or |pitch| ≥ 90°.
Result<LiftDragFit> FitLiftDragCoefficients(const std::vector<WingConfiguration>& configs,
                                            const std::vector<models::WingGeometry>& geometries,
                                            const LiftDragFitOptions& options = {});

/// Eq. 21 for given coefficients (what both methods minimize).
Result<double> LiftDragObjective(const std::vector<WingConfiguration>& configs,
                                 const std::vector<models::WingGeometry>& geometries,
                                 const models::LiftDragCoefficients<double>& coeffs,
                                 double rho_kg_per_m3 = models::kAirDensity20C);

}  // namespace samara::sysid
