// The constraints of docs/models.md §8 and the margins of a design to each.
#pragma once

#include <numbers>
#include <string>
#include <vector>

#include "lib/common/status.h"
#include "lib/design/hover.h"

namespace samara::design {

/// The paper's constraints, and the bounds that keep the search physical
/// (the paper does not give those; each is a setting).
struct DesignLimits {
  double r_max_m = 0.30;                  ///< r_m, r_tip ≤ r_max (platform size)
  double aspect_ratio_min = 3.5;          ///< AR = (r_tip − r_root)² / ∫c dr ≥ this
  double max_chord_per_span = 1.0 / 3.0;  ///< max c ≤ this × (r_tip − r_root)
  double r_m_min_m = 0.05;
  double r_root_min_m = 0.015;  ///< the hub: board and connectors
  double span_min_m = 0.05;
  double beta_min_rad = 2.0 * std::numbers::pi / 180.0;
  double beta_max_rad = 50.0 * std::numbers::pi / 180.0;  ///< the identified range
  double u_m_min_V = 0.3;
  double u_m_max_V = 3.7;  ///< what the battery and driver can give
};

/// OK when the limits are finite and consistent (min < max, a span fits).
Status ValidateDesignLimits(const DesignLimits& limits);

/// One constraint at one design: margin ≥ 0 is satisfied; relative is the
/// margin over `scale` (the limit's size), the figure tolerances apply to.
struct ConstraintMargin {
  std::string name;  ///< JSON key, e.g. "aspect_ratio_min"
  std::string text;  ///< for people, e.g. "AR >= 3.5"
  std::string unit;
  double value = 0.0;
  double limit = 0.0;
  double margin = 0.0;
  double relative = 0.0;
  bool equality = false;  ///< hover and yaw balance: |relative| is the error
};

/// Every constraint of §8 plus the search bounds, at `hover` of `design`.
std::vector<ConstraintMargin> ConstraintMargins(const VehicleDesign& design,
                                                const HoverState& hover,
                                                const DesignLimits& limits);

/// The largest relative violation (0 when every constraint holds).
double MaxViolation(const std::vector<ConstraintMargin>& margins);

/// A design with its hover and margins.
struct DesignPoint {
  VehicleDesign design;
  HoverState hover;
  std::vector<ConstraintMargin> margins;
  double max_violation = 0.0;
  bool feasible = false;  ///< max_violation ≤ the tolerance it was judged with
};

/// Hover of `design` with u_m from the yaw balance, and its margins.
Result<DesignPoint> AssessDesign(const HoverModel& model, const DesignLimits& limits,
                                 const VehicleDesign& design, double feasibility_tol = 1e-6);

}  // namespace samara::design
