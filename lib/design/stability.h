// Passive attitude stability (docs/models.md §8, the paper's Eq. 13): the two
// Routh–Hurwitz conditions on the offset l_cp of the centre of mass below
// the centre of pressure,
//   (1)  (I_z² Ω*² + c²)/(m g I_d) + γ I_z Ω*/(b c) < l_cp
//   (2)  −I_z Ω* γ/(b c) + I_d m g Ω*² γ²/(b² c²) < l_cp
// with Ω* the hover yaw rate magnitude, I_z and I_d the yaw and tilt
// inertias, c the rotational (tilt-rate) damping, b the linear drag and γ
// the dissymmetry of lift (Eq. 9: a torque γ Ω* v for a lateral speed v).
//
// Units: I in kg·m², c in N·m·s, b in N·s/m, γ in kg·m, l_cp in m. As
// printed, the γ I_z Ω*/(b c) terms have units m·s where the others have m
// (the same analysis of Eq. 12 gives γ I_z Ω*²/(b c)); they are kept as
// docs/models.md states them, and ReducedModelCheck gives the eigenvalues of
// Eq. 12 as an independent cross-check.
#pragma once

#include <vector>

#include "lib/common/status.h"
#include "lib/design/hover.h"

namespace samara::design {

struct StabilityInputs {
  double I_z_kg_m2 = 0.0;
  double I_d_kg_m2 = 0.0;
  double c_N_m_s = 0.0;      ///< rotational damping
  double b_N_s_per_m = 0.0;  ///< linear drag
  double gamma_kg_m = 0.0;   ///< dissymmetry of lift
  double l_cp_m = 0.0;
  double mass_kg = 0.0;
  double g_m_per_s2 = kStandardGravity;
  double omega_rad_per_s = 0.0;  ///< |Ω*|
};

/// OK when every input is finite, l_cp aside all are positive (γ ≥ 0).
Status ValidateStabilityInputs(const StabilityInputs& in);

struct StabilityMargins {
  double bound_1_m = 0.0;   ///< left side of condition (1)
  double bound_2_m = 0.0;   ///< left side of condition (2)
  double margin_1_m = 0.0;  ///< l_cp − bound_1 (> 0: satisfied)
  double margin_2_m = 0.0;
  bool stable = false;  ///< both margins > 0
};

/// Eq. 13 at the inputs' l_cp.
StabilityMargins Eq13Margins(const StabilityInputs& in);

/// The reduced attitude model Eq. 12 with the translational inertia
/// neglected, written for z = ξ_x + i ξ_y:
///   I_d z̈ + (c − i I_z Ω*) ż + (l_cp m g − i γ Ω* m g / b) z = 0.
/// Its two roots; stable when both real parts are negative.
/// Its Routh–Hurwitz condition (c > 0 given) is l_cp > bound_m with
///   bound_m = γ² Ω*² m g I_d / (b² c²) − γ I_z Ω*² / (b c),
/// Eq. 13's condition (2) with Ω*² in its first term.
struct ReducedModelCheck {
  double max_real_part_per_s = 0.0;
  bool stable = false;
  double bound_m = 0.0;
  double margin_m = 0.0;  ///< l_cp − bound_m
};
ReducedModelCheck ReducedModelRoots(const StabilityInputs& in);

/// How I_d follows l_cp when l_cp is changed by moving the battery (the
/// paper's experiment): moving it down by δ lowers the centre of mass by
/// m_b δ / m and adds μ((d + δ)² − d²) to I_d, μ = m_b (m − m_b)/m, with d
/// the battery's distance below the centre of mass of the rest at the
/// reference. Without it (battery_kg = 0) I_d stays fixed.
struct BatteryShift {
  double battery_kg = 0.0;
  double offset_m = 0.0;  ///< d at the reference l_cp
};

/// The inputs at another l_cp, with I_d following the battery shift.
StabilityInputs AtOffset(const StabilityInputs& reference, const BatteryShift& shift,
                         double l_cp_m);

/// One stable interval of l_cp; upper_unbounded when it reaches the end
/// of the scanned range with both margins still growing (I_d fixed).
struct StableBand {
  double lower_m = 0.0;
  double upper_m = 0.0;
  bool upper_unbounded = false;
};

/// Margins of Eq. 13 against l_cp on [lo, hi] (points, for the figure) and
/// the stable intervals, their ends refined by bisection to 1e-9 m.
struct StabilityScan {
  std::vector<double> l_cp_m;
  std::vector<double> margin_1_m;
  std::vector<double> margin_2_m;
  std::vector<double> reduced_margin_m;  ///< ReducedModelCheck::margin_m
  std::vector<StableBand> bands;         ///< of Eq. 13
};
StabilityScan ScanLcp(const StabilityInputs& reference, const BatteryShift& shift, double lo_m,
                      double hi_m, int points = 401);

/// Quasi-steady blade-element estimates of b, c and γ at the hover of a
/// design (frozen inflow, rigid wings, both wings): for a blade element
/// with tangential and axial relative speeds U = V cos φ, v = V sin φ and
/// force coefficients C_n = C_L cos φ − C_D sin φ (thrust), C_x = C_L sin φ
/// + C_D cos φ (in-plane), averaged over the revolution,
///   b = ∫ ½ρc (2U C_x − v dC_x/dφ) dr                  (H-force per lateral speed)
///   γ = (1/Ω) ∫ ½ρc r (2U C_n − v dC_n/dφ) dr          (roll moment per Ω·speed)
///   c = −∫ ½ρc r² (2v C_n + U dC_n/dφ) dr              (moment per tilt rate)
/// with the derivatives total (α = β − φ).
struct AerodynamicDerivatives {
  double b_N_s_per_m = 0.0;
  double c_N_m_s = 0.0;
  double gamma_kg_m = 0.0;
};
Result<AerodynamicDerivatives> EstimateAerodynamicDerivatives(const HoverModel& model,
                                                              const VehicleDesign& design);

}  // namespace samara::design
