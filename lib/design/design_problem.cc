#include "lib/design/design_problem.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace samara::design {

Status ValidateDesignLimits(const DesignLimits& l) {
  const double values[] = {l.r_max_m,      l.aspect_ratio_min, l.max_chord_per_span, l.r_m_min_m,
                           l.r_root_min_m, l.span_min_m,       l.beta_min_rad,       l.beta_max_rad,
                           l.u_m_min_V,    l.u_m_max_V};
  for (double v : values) {
    if (!std::isfinite(v)) return InvalidArgumentError("design limits must be finite");
  }
  if (!(l.r_max_m > 0.0) || !(l.aspect_ratio_min > 0.0) || !(l.max_chord_per_span > 0.0) ||
      !(l.span_min_m > 0.0) || l.r_root_min_m < 0.0 || !(l.u_m_min_V > 0.0)) {
    return OutOfRangeError(
        "design limits: r_max, aspect_ratio_min, max_chord_per_span, span_min and u_m_min must "
        "be positive and r_root_min >= 0");
  }
  if (!(l.r_m_min_m < l.r_max_m)) {
    return OutOfRangeError(
        fmt::format("design limits: r_m_min {} m is not below r_max {} m", l.r_m_min_m, l.r_max_m));
  }
  if (!(l.r_root_min_m + l.span_min_m < l.r_max_m)) {
    return OutOfRangeError(
        fmt::format("design limits: no wing fits: r_root_min {} m + span_min {} m >= r_max {} m",
                    l.r_root_min_m, l.span_min_m, l.r_max_m));
  }
  if (!(l.beta_min_rad < l.beta_max_rad) || l.beta_min_rad < 0.0 ||
      l.beta_max_rad > std::numbers::pi / 2) {
    return OutOfRangeError("design limits: need 0 <= beta_min < beta_max <= 90 deg");
  }
  if (!(l.u_m_min_V < l.u_m_max_V)) {
    return OutOfRangeError(fmt::format("design limits: u_m_min {} V is not below u_m_max {} V",
                                       l.u_m_min_V, l.u_m_max_V));
  }
  return Status::Ok();
}

std::vector<ConstraintMargin> ConstraintMargins(const VehicleDesign& d, const HoverState& h,
                                                const DesignLimits& l) {
  constexpr double kDeg = 180.0 / std::numbers::pi;
  const double span = d.r_tip_m - d.r_root_m;
  std::vector<ConstraintMargin> out;
  auto upper = [&](std::string name, std::string text, std::string unit, double value, double limit,
                   double scale) {
    out.push_back({std::move(name), std::move(text), std::move(unit), value, limit, limit - value,
                   (limit - value) / scale, false});
  };
  auto lower = [&](std::string name, std::string text, std::string unit, double value, double limit,
                   double scale) {
    out.push_back({std::move(name), std::move(text), std::move(unit), value, limit, value - limit,
                   (value - limit) / scale, false});
  };
  const double weight =
      h.mass.total_kg;  // scale of the hover equation is m g; residual is relative
  (void)weight;
  out.push_back({"hover", "C_T Omega^2 = m g", "", h.hover_residual, 0.0,
                 -std::abs(h.hover_residual), -std::abs(h.hover_residual), true});
  out.push_back({"yaw_balance", "C_Q Omega^2 = n r_m t_p", "", h.yaw_residual, 0.0,
                 -std::abs(h.yaw_residual), -std::abs(h.yaw_residual), true});
  upper("r_m_max", fmt::format("r_m <= {:g} m", l.r_max_m), "m", d.r_m, l.r_max_m, l.r_max_m);
  upper("r_tip_max", fmt::format("r_tip <= {:g} m", l.r_max_m), "m", d.r_tip_m, l.r_max_m,
        l.r_max_m);
  lower("aspect_ratio_min", fmt::format("AR >= {:g}", l.aspect_ratio_min), "", h.aspect_ratio,
        l.aspect_ratio_min, l.aspect_ratio_min);
  upper("max_chord", fmt::format("max c <= {:.4g} (r_tip - r_root)", l.max_chord_per_span), "m",
        h.max_chord_m, l.max_chord_per_span * span, l.max_chord_per_span * l.r_max_m);
  lower("min_chord", "c(r) >= 0", "m", h.min_chord_m, 0.0, l.max_chord_per_span * l.r_max_m);
  lower("r_m_min", fmt::format("r_m >= {:g} m", l.r_m_min_m), "m", d.r_m, l.r_m_min_m, l.r_max_m);
  lower("r_root_min", fmt::format("r_root >= {:g} m", l.r_root_min_m), "m", d.r_root_m,
        l.r_root_min_m, l.r_max_m);
  lower("span_min", fmt::format("r_tip - r_root >= {:g} m", l.span_min_m), "m", span, l.span_min_m,
        l.r_max_m);
  lower("beta_min", fmt::format("beta >= {:g} deg", l.beta_min_rad * kDeg), "deg",
        d.beta_rad * kDeg, l.beta_min_rad * kDeg, l.beta_max_rad * kDeg);
  upper("beta_max", fmt::format("beta <= {:g} deg", l.beta_max_rad * kDeg), "deg",
        d.beta_rad * kDeg, l.beta_max_rad * kDeg, l.beta_max_rad * kDeg);
  lower("u_m_min", fmt::format("u_m >= {:g} V", l.u_m_min_V), "V", h.propulsion.u_m_V, l.u_m_min_V,
        l.u_m_max_V);
  upper("u_m_max", fmt::format("u_m <= {:g} V", l.u_m_max_V), "V", h.propulsion.u_m_V, l.u_m_max_V,
        l.u_m_max_V);
  return out;
}

double MaxViolation(const std::vector<ConstraintMargin>& margins) {
  double v = 0.0;
  for (const ConstraintMargin& m : margins) v = std::max(v, -m.relative);
  return v;
}

Result<DesignPoint> AssessDesign(const HoverModel& model, const DesignLimits& limits,
                                 const VehicleDesign& design, double feasibility_tol) {
  Result<HoverState> h = model.Trimmed(design);
  if (!h.ok()) return h.status();
  DesignPoint p;
  p.design = design;
  p.hover = *h;
  p.margins = ConstraintMargins(design, *h, limits);
  p.max_violation = MaxViolation(p.margins);
  p.feasible = p.max_violation <= feasibility_tol;
  return p;
}

}  // namespace samara::design
