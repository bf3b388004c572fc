// How the optimum's power depends on what it was computed from:
//  - the identified parameters: dP*/dp by the envelope theorem (the design
//    held, Ω and u_m re-solved; the constraints do not depend on p), the
//    standard deviation of P* from the parameters' covariance, and the
//    optimum re-solved at p ± SE as a check of the linearization;
//  - the design variables near the optimum (the hover re-trimmed);
//  - the voltage: the least power at each fixed u_m (fig. 2D's curve).
#pragma once

#include <string>
#include <vector>

#include "lib/common/status.h"
#include "lib/design/identified.h"
#include "lib/design/optimizer.h"

namespace samara::design {

struct ParameterSensitivity {
  std::string name;
  std::string unit;
  double value = 0.0;
  double se = 0.0;
  double dP_dp = 0.0;         ///< W per unit of the parameter (envelope theorem)
  double held_minus_W = 0.0;  ///< P with the design held, at p − SE
  double held_plus_W = 0.0;
  double reoptimized_minus_W = 0.0;  ///< the optimum re-solved at p − SE (0: not run)
  double reoptimized_plus_W = 0.0;
  double variance_share = 0.0;  ///< (dP/dp · SE)² / Σ (dP/dp · SE)²
};

struct DesignVariableSensitivity {
  std::string name;  ///< r_m, beta_deg, r_root, r_tip, chord_scale, b_0..b_6
  std::string unit;
  double value = 0.0;
  double step = 0.0;
  double dP_dx = 0.0;                  ///< W per unit (central difference, hover re-trimmed)
  double minus_W = 0.0, plus_W = 0.0;  ///< 0 where the moved design has no hover
  bool minus_feasible = false, plus_feasible = false;
};

/// Power near the optimum as one design variable moves (the rest held):
/// relative change of the variable in %, power, and feasibility.
struct DesignScan {
  std::string name;
  std::vector<double> change_percent;
  std::vector<double> power_W;
  std::vector<bool> feasible;
};

struct VoltagePoint {
  double u_m_V = 0.0;
  bool feasible = false;
  double power_W = 0.0;
  double omega_rad_per_s = 0.0;
  double r_m = 0.0;
  double beta_rad = 0.0;
};

struct SensitivityReport {
  std::vector<ParameterSensitivity> parameters;
  double power_sd_W = 0.0;           ///< sqrt(J Σ Jᵀ), full covariance
  double power_sd_diagonal_W = 0.0;  ///< correlations ignored
  std::vector<DesignVariableSensitivity> design;
  std::vector<DesignScan> scans;
};

struct SensitivityOptions {
  bool reoptimize = true;  ///< re-solve the optimum at p ± SE
  double scan_percent = 10.0;
  int scan_points = 21;
};

/// Sensitivity of `optimum` (a feasible point of `optimizer`).
Result<SensitivityReport> AnalyzeSensitivity(const DesignOptimizer& optimizer,
                                             const IdentifiedParameters& parameters,
                                             const DesignPoint& optimum,
                                             const SensitivityOptions& options = {});

/// The least power at each voltage of `u_m_V` (each solved from its
/// neighbour, starting at the optimum). Below the first infeasible voltage
/// under the optimum's the rest are marked infeasible without a solve.
std::vector<VoltagePoint> SweepVoltage(const DesignOptimizer& optimizer, const DesignPoint& optimum,
                                       const std::vector<double>& u_m_V);

}  // namespace samara::design
