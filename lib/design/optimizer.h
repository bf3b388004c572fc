// Design optimization (docs/models.md §8, Eq. 4): minimize the electrical hover
// power P_i = n u_m i over Θ = {r_m, β, r_root, r_tip, γ_0..γ_6} and u_m
// subject to hover, yaw balance, r_m, r_tip ≤ r_max, AR ≥ AR_min,
// max c ≤ (r_tip − r_root)/3 and c(r) ≥ 0.
//
// Two solvers, both NLopt:
//  - the constrained one: SLSQP over all twelve variables with yaw balance
//    as an equality and the planform limits as inequalities (Ω from the
//    hover equation), gradients by central differences, from a multi-start;
//  - the paper's reference: Nelder–Mead over Θ with u_m solved from the
//    yaw balance and an exact (L1) penalty on every inequality.
// The chord is searched in its Bernstein form (chord_polynomial.h); the
// bounds b_i ≥ 1e-6 m keep c(r) ≥ 0 at every evaluation.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "lib/common/status.h"
#include "lib/design/design_problem.h"
#include "lib/design/hover.h"

namespace samara::design {

struct SolverSettings {
  int starts = 12;                ///< multi-start of the constrained solver
  std::uint64_t seed = 20260301;  ///< of the random starts (the first start is fixed)
  int max_evaluations = 4000;     ///< hover evaluations per local solve, differences included
  double xtol_rel = 1e-10;
  double ftol_rel = 1e-12;
  /// NLopt's tolerance on each relative constraint (the point it returns is
  /// the best within it); the result is then put on the constraints exactly.
  double feasibility_tol = 1e-6;
  int nelder_mead_starts = 4;  ///< the first starts of the same sequence
  int nelder_mead_max_evaluations = 6000;
  double penalty_w_per_unit = 100.0;  ///< W per unit relative violation (exact penalty)
  int threads = 0;  ///< independent local solves in parallel; 0: one per core (≤ 8)
};

/// OK when counts are ≥ 1 (Nelder–Mead may be 0: skipped) and tolerances > 0.
Status ValidateSolverSettings(const SolverSettings& settings);

/// One local solve.
struct LocalRun {
  std::string start;   ///< "fixed" or "random 3"
  std::string result;  ///< NLopt's result code
  int evaluations = 0;
  bool feasible = false;
  double power_W = 0.0;
  double max_violation = 0.0;
};

/// The answer of one method: its best feasible design (or, when none was
/// found, the least infeasible one with feasible = false).
struct MethodResult {
  std::string method;
  std::optional<DesignPoint> best;
  bool feasible = false;
  std::vector<LocalRun> runs;
  int evaluations = 0;
  double seconds = 0.0;
};

/// Called after each local solve: phase ("multi-start", "Nelder-Mead"), done, total.
using ProgressFn = std::function<void(const std::string& phase, int done, int total)>;

class DesignOptimizer {
 public:
  DesignOptimizer(const HoverModel& model, const DesignLimits& limits,
                  const SolverSettings& settings)
      : model_(model), limits_(limits), settings_(settings) {}

  /// SLSQP from settings.starts starts (plus `extra_starts`, e.g. a known design).
  MethodResult SolveConstrained(const std::vector<VehicleDesign>& extra_starts = {},
                                const ProgressFn& progress = {}) const;

  /// Nelder–Mead on the penalty from the first settings.nelder_mead_starts starts.
  MethodResult SolveNelderMead(const ProgressFn& progress = {}) const;

  /// A local SLSQP solve from `start` (a warm start: sweeps, re-optimization
  /// for sensitivity). With fixed_u_m the voltage is held there, and the
  /// result is judged at that voltage within 1e-4 relative (the chord cap
  /// is sampled; without the final projection it may overshoot by ~1e-5).
  MethodResult Refine(const DesignPoint& start, std::optional<double> fixed_u_m = {}) const;

  /// The starting designs: the fixed generic one, then random ones (seeded).
  std::vector<VehicleDesign> Starts(int count) const;

  const HoverModel& model() const { return model_; }
  const DesignLimits& limits() const { return limits_; }
  const SolverSettings& settings() const { return settings_; }

 private:
  const HoverModel& model_;
  DesignLimits limits_;
  SolverSettings settings_;
};

/// Both methods, and a clear error when no design within the limits hovers:
/// OUT_OF_RANGE naming the vehicle's mass and the constraint that the least
/// infeasible design still violates.
struct DesignOptimum {
  MethodResult constrained;
  MethodResult reference;
};
Result<DesignOptimum> OptimizeDesign(const HoverModel& model, const DesignLimits& limits,
                                     const SolverSettings& settings,
                                     const ProgressFn& progress = {});

}  // namespace samara::design
