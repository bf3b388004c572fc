// Platform drag of the propeller-test turntable (docs/models.md §6).
//
// Sign convention: `torque` is the cell's vertical torque τ_z read with the
// same axis and sign as in the propeller test, where
//   τ_z = 2 r_m t_p − k_d Ω².
// Spun without propellers, τ_z = −k_d Ω², so k_d = −(LS slope of τ_z on Ω²)
// and a dragging platform has k_d > 0. The same k_d is then removed with
// PropellerThrustFromCellTorque.
#pragma once

#include <string>
#include <vector>

#include "lib/common/status.h"
#include "lib/sysid/fit_types.h"

namespace samara::sysid {

struct TarePoint {
  double omega_rad_per_s = 0.0;
  double torque_N_m = 0.0;  ///< τ_z, sign as above
};

struct PlatformDragFit {
  Estimate k_d;  ///< N·m·s²
  ResidualSummary torque;
  int n = 0;
  std::string method;
  Identification identification;
  std::vector<QuantityRange> data_range;  ///< omega (rad/s), torque (N·m)
};

/// Errors: INVALID_ARGUMENT for non-finite values or n < 2, OUT_OF_RANGE
/// for a negative or all-zero speed.
Result<PlatformDragFit> FitPlatformDrag(const std::vector<TarePoint>& points);

/// t_p = (τ_z + k_d Ω²) / (2 r_m): one propeller's thrust from the cell.
double PropellerThrustFromCellTorque(double torque_z_N_m, double omega_rad_per_s, double k_d,
                                     double arm_m);

}  // namespace samara::sysid
