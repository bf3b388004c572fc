// Experiment design for the lift/drag set θ = {C_L0, C_L1, C_D0, C_D1}
// (issue 9 item 5, beyond the paper): from a prior θ, choose the (wing,
// pitch) configurations of a wing campaign that minimize the predicted
// variance of the Eq. 21 estimate (D-optimal: the largest log det of the
// inverse covariance), and write them as a campaign plan for `samara run`.
//
// The prediction follows the identification chain exactly:
//  - per configuration, `sysid ctcq` fits T = C_T Ω² through the origin, so
//    var C_T = σ_T² / Σ_points Ω⁴ (σ_T per averaged point of a 20 s window,
//    scaled by 20 s / measure_s for other windows), likewise C_Q;
//  - `sysid wing` minimizes Eq. 21 (residuals normalized by the mean C_T,
//    C_Q of the campaign) and reports the sandwich covariance
//    A⁻¹ B A⁻¹, A = JᵀJ, B = Jᵀ diag(var) J, J the normalized Jacobian of
//    the model's C_T, C_Q (implicit-function derivatives through the
//    inflow solve) at θ.
// The candidates are every wing of the baseline plan's geometry at pitches
// on a grid, each flown with the schedule (speeds, repeats, windows, rests)
// the baseline gives that wing, so that designs and the baseline differ
// only in which configurations they fly.
//
// Pure: lib/models and lib/campaign; no LCM, no solvers.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "lib/campaign/plan.h"
#include "lib/common/status.h"
#include "lib/models/lift_drag.h"
#include "lib/models/revolving_wing.h"
#include "lib/models/wing_geometry.h"

namespace samara::design {

/// Noise of one averaged point (a MEASURE window of kNoiseWindowS), the
/// defaults of the simulated bench (docs/models.md §10: 2–3 mN and 0.1 mN·m per
/// 200 Hz sample; the thrust read through the 0.150 m arm).
struct ExperimentNoise {
  double thrust_sd_N = 0.5e-3;
  double torque_sd_N_m = 0.02e-3;
};
inline constexpr double kNoiseWindowS = 20.0;

struct ExperimentOptions {
  models::LiftDragCoefficients<double> prior{0.10, 1.70, 0.0437, 1.106};
  ExperimentNoise noise;
  /// The candidate pitches: min, min + step, … ≤ max (the pitch jig's range).
  double pitch_min_deg = 0.0;
  double pitch_max_deg = 50.0;
  double pitch_step_deg = 5.0;
  double rho_kg_per_m3 = models::kAirDensity20C;
};

/// The per-point noise a `samara replay --json` file measured: over its
/// "ctcq" configurations, the median of residual_sd (thrust, torque) scaled
/// by C_T_se / C_T_se_fit (C_Q likewise), so that the error of the shared
/// bias knots counts as the configurations' SEs carry it. nullopt when the
/// file has no such entries (a `sysid wing` file). `source` names it in
/// errors: INVALID_ARGUMENT for a missing, non-positive or non-finite value.
Result<std::optional<ExperimentNoise>> NoiseFromReplayJson(const nlohmann::json& replay,
                                                           const std::string& source);

/// One configuration a campaign may fly, with what the prior predicts.
struct CandidateConfiguration {
  std::string wing;
  double beta_deg = 0.0;
  /// Index of the baseline run whose schedule it flies.
  int schedule_run = 0;
  double duration_s = 0.0;  ///< planned, rig clock
  double C_T = 0.0, C_Q = 0.0;          ///< at the prior, N·s², N·m·s²
  double C_T_se = 0.0, C_Q_se = 0.0;    ///< predicted SE of the ctcq fit
  Eigen::Vector4d dC_T = Eigen::Vector4d::Zero();  ///< ∂C_T/∂θ
  Eigen::Vector4d dC_Q = Eigen::Vector4d::Zero();  ///< ∂C_Q/∂θ
};

/// A set of configurations and the predicted uncertainty of θ.
struct PredictedDesign {
  std::vector<int> chosen;  ///< candidate indices, in plan order
  Eigen::Matrix4d covariance = Eigen::Matrix4d::Zero();
  std::array<double, 4> se{};  ///< C_L0, C_L1, C_D0, C_D1
  /// log det of the inverse covariance (the D-criterion; −inf when the
  /// design does not identify θ).
  double log_det_information = 0.0;
  double duration_s = 0.0;  ///< planned bench time, rig clock
};

/// The baseline plan's own wing runs as configurations (the paper's
/// 29-configuration schedule for datasets/plans/wing_campaign.toml).
/// Errors: a plan without wing runs, a wing without geometry, a pitch ≥ 90°.
Result<std::vector<CandidateConfiguration>> BaselineConfigurations(
    const campaign::Plan& baseline, const ExperimentOptions& options);

/// Every wing of the baseline's geometry that it flies × the pitch grid,
/// each with the schedule of the wing's first baseline run.
/// Errors: those of BaselineConfigurations, an empty or invalid grid.
Result<std::vector<CandidateConfiguration>> CandidateConfigurations(
    const campaign::Plan& baseline, const ExperimentOptions& options);

/// The predicted covariance of θ from `chosen` (indices into candidates);
/// NaN SEs and a −inf criterion for fewer than 3 or a singular design.
PredictedDesign PredictDesign(const std::vector<CandidateConfiguration>& candidates,
                              const std::vector<int>& chosen);

/// K distinct candidates maximizing the D-criterion: a greedy start on the
/// weighted information Σ Jᵢᵀ Σᵢ⁻¹ Jᵢ, then Fedorov exchanges on the
/// criterion of the estimator actually used (the sandwich) until no swap
/// improves it. Deterministic. Errors: K < 3 (Eq. 21 needs 2K > 4) or more
/// than there are candidates.
Result<PredictedDesign> SelectDOptimal(const std::vector<CandidateConfiguration>& candidates,
                                       int k);

/// The D-optimal design with the fewest configurations whose every
/// predicted SE is ≤ target_se (each parameter). NOT_FOUND when even all
/// candidates do not reach it.
Result<PredictedDesign> SmallestDesignReaching(
    const std::vector<CandidateConfiguration>& candidates, const std::array<double, 4>& target_se);

/// The design as a campaign plan (datasets/plans/README.md): the geometry
/// of the wings it flies inline, one [[configs]] entry per configuration
/// with its schedule from the baseline, ordered by wing then pitch (one
/// wing change per wing). ParsePlan accepts it.
std::string ExperimentPlanToml(const campaign::Plan& baseline,
                               const std::vector<CandidateConfiguration>& candidates,
                               const PredictedDesign& design, const std::string& name,
                               const std::string& description);

}  // namespace samara::design
