// Quasi-steady lift and drag coefficients of a flat wing in the LEV regime
// (docs/models.md §1).
#pragma once

#include <cmath>

namespace samara::models {

/// C_L(α) = C_L0 + C_L1 sin 2α,  C_D(α) = C_D0 + C_D1 (1 − cos 2α), α in rad.
/// T is double or a ceres::Jet (the identification differentiates through it).
template <typename T = double>
struct LiftDragCoefficients {
  T C_L0{};
  T C_L1{};
  T C_D0{};
  T C_D1{};

  T Lift(const T& alpha_rad) const {
    using std::sin;
    return C_L0 + C_L1 * sin(2.0 * alpha_rad);
  }
  T Drag(const T& alpha_rad) const {
    using std::cos;
    return C_D0 + C_D1 * (1.0 - cos(2.0 * alpha_rad));
  }
  /// C_L / C_D.
  T GlideRatio(const T& alpha_rad) const { return Lift(alpha_rad) / Drag(alpha_rad); }
  /// C_L^{3/2} / C_D (0 where C_L ≤ 0): the hover-efficiency figure of fig. S3.
  T PowerFactor(const T& alpha_rad) const {
    using std::sqrt;
    const T cl = Lift(alpha_rad);
    if (cl <= T(0.0)) return T(0.0);
    return cl * sqrt(cl) / Drag(alpha_rad);
  }
};

/// The peaks of fig. S3 over α ∈ [0, π/2], with the α where each occurs.
struct LiftDragSummary {
  double peak_C_L = 0.0;
  double alpha_peak_C_L_rad = 0.0;
  double max_glide_ratio = 0.0;
  double alpha_max_glide_ratio_rad = 0.0;
  double max_power_factor = 0.0;
  double alpha_max_power_factor_rad = 0.0;
};

/// Dense scan plus golden-section refinement; exact to ~1e-9 in α. The
/// glide ratio and power factor are +∞ when C_D reaches 0 where C_L > 0.
LiftDragSummary SummarizeLiftDrag(const LiftDragCoefficients<double>& coeffs);

}  // namespace samara::models
