// One blade element of a wing at any radius, solved exactly as
// RevolvingWingModel::Predict solves its quadrature stations (docs/models.md §1).
// For profiles at radii of the caller's choosing (fig. S5), where Predict
// only gives the quadrature nodes.
#pragma once

#include "lib/models/lift_drag.h"
#include "lib/models/revolving_wing.h"
#include "lib/models/wing_geometry.h"

namespace samara::models {

/// The element at r (chord from `geometry`), with weight_m = 1: dC_T and
/// dC_Q are then per metre of span (N·s²/m, N·m·s²/m, both wings). Outside
/// (r_root, r_tip), or where the element does not lift, loaded = false and
/// the load is zero.
WingStation SolveWingStation(const WingGeometry& geometry,
                             const LiftDragCoefficients<double>& coeffs, double pitch_rad,
                             double r_m, double rho_kg_per_m3 = kAirDensity20C);

}  // namespace samara::models
