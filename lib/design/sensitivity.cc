#include "lib/design/sensitivity.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "lib/design/chord_polynomial.h"
#include "lib/design/parallel.h"

namespace samara::design {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// Power of `design` with the hover re-trimmed, or NaN when it has none.
double TrimmedPower(const HoverModel& model, const VehicleDesign& design) {
  Result<HoverState> h = model.Trimmed(design);
  return h.ok() ? h->propulsion.power_W : std::nan("");
}

// A design variable as get/set on a design (the chord in Bernstein form).
struct Variable {
  std::string name;
  std::string unit;
  double step;
  double scale;  // displayed value = internal × scale
  std::function<double(const VehicleDesign&)> get;
  std::function<VehicleDesign(const VehicleDesign&, double)> set;
};

std::vector<Variable> DesignVariables() {
  std::vector<Variable> v;
  v.push_back({"r_m", "m", 1e-3, 1.0, [](const VehicleDesign& d) { return d.r_m; },
               [](VehicleDesign d, double x) {
                 d.r_m = x;
                 return d;
               }});
  v.push_back({"beta_deg", "deg", 0.5 * kDeg, 1.0 / kDeg,
               [](const VehicleDesign& d) { return d.beta_rad; },
               [](VehicleDesign d, double x) {
                 d.beta_rad = x;
                 return d;
               }});
  // Root and tip move with the chord shape kept in span fractions.
  auto rescale_span = [](VehicleDesign d, double root, double tip) {
    std::vector<double> b = MonomialToBernstein(d.gamma, d.r_root_m, d.r_tip_m);
    d.r_root_m = root;
    d.r_tip_m = tip;
    d.gamma = BernsteinToMonomial(b, root, tip);
    return d;
  };
  v.push_back(
      {"r_root", "m", 1e-3, 1.0, [](const VehicleDesign& d) { return d.r_root_m; },
       [rescale_span](const VehicleDesign& d, double x) { return rescale_span(d, x, d.r_tip_m); }});
  v.push_back({"r_tip", "m", 1e-3, 1.0, [](const VehicleDesign& d) { return d.r_tip_m; },
               [rescale_span](const VehicleDesign& d, double x) {
                 return rescale_span(d, d.r_root_m, x);
               }});
  v.push_back({"chord_scale", "", 0.01, 1.0, [](const VehicleDesign&) { return 1.0; },
               [](VehicleDesign d, double x) {
                 for (double& g : d.gamma) g *= x;
                 return d;
               }});
  for (int i = 0; i <= kChordDegree; ++i) {
    v.push_back({fmt::format("b_{}", i), "m", 1e-3, 1.0,
                 [i](const VehicleDesign& d) {
                   return MonomialToBernstein(d.gamma, d.r_root_m, d.r_tip_m)[i];
                 },
                 [i](VehicleDesign d, double x) {
                   std::vector<double> b = MonomialToBernstein(d.gamma, d.r_root_m, d.r_tip_m);
                   b[i] = x;
                   d.gamma = BernsteinToMonomial(b, d.r_root_m, d.r_tip_m);
                   return d;
                 }});
  }
  return v;
}

}  // namespace

Result<SensitivityReport> AnalyzeSensitivity(const DesignOptimizer& optimizer,
                                             const IdentifiedParameters& parameters,
                                             const DesignPoint& optimum,
                                             const SensitivityOptions& options) {
  const HoverModel& model = optimizer.model();
  SensitivityReport report;
  const double p0 = optimum.hover.propulsion.power_W;

  // Parameters.
  Eigen::Matrix<double, 1, kParameterCount> J = Eigen::Matrix<double, 1, kParameterCount>::Zero();
  for (int i = 0; i < kParameterCount; ++i) {
    ParameterSensitivity s;
    s.name = std::string(kParameterNames[i]);
    s.unit = std::string(kParameterUnits[i]);
    s.value = GetParameter(model.models(), i);
    s.se = parameters.se(i);
    auto held = [&](double value) {
      DesignModels m = model.models();
      SetParameter(&m, i, value);
      return TrimmedPower(HoverModel(m, model.mass_model(), model.wing_nodes()), optimum.design);
    };
    // Step: the SE where there is one (it is the scale that matters),
    // else 1e-4 of the value.
    const double h = s.se > 0.0 ? s.se : 1e-4 * std::max(std::abs(s.value), 1e-12);
    const double a = held(s.value - 1e-3 * h), b = held(s.value + 1e-3 * h);
    if (!std::isfinite(a) || !std::isfinite(b)) {
      return OutOfRangeError(fmt::format(
          "sensitivity: the optimum has no hover when {} moves by {:.3g}", s.name, 1e-3 * h));
    }
    s.dP_dp = (b - a) / (2e-3 * h);
    J(i) = s.dP_dp;
    if (s.se > 0.0) {
      s.held_minus_W = held(s.value - s.se);
      s.held_plus_W = held(s.value + s.se);
    }
    report.parameters.push_back(s);
  }
  // The re-optimizations at p ± SE are independent: in parallel.
  if (options.reoptimize) {
    ParallelFor(2 * kParameterCount, optimizer.settings().threads, [&](int job) {
      const int i = job / 2, sign = job % 2 == 0 ? -1 : 1;
      ParameterSensitivity& s = report.parameters[i];
      if (!(s.se > 0.0)) return;
      DesignModels m = model.models();
      SetParameter(&m, i, s.value + sign * s.se);
      const HoverModel perturbed(m, model.mass_model(), model.wing_nodes());
      const DesignOptimizer again(perturbed, optimizer.limits(), optimizer.settings());
      // Start from the optimum re-trimmed under the perturbed models.
      Result<DesignPoint> start = AssessDesign(perturbed, optimizer.limits(), optimum.design);
      if (!start.ok()) return;
      const MethodResult r = again.Refine(*start);
      const double power = r.feasible ? r.best->hover.propulsion.power_W : std::nan("");
      // The warm start is feasible, so the refined optimum is never worse.
      const double best =
          std::isfinite(power) && (!start->feasible || power <= start->hover.propulsion.power_W)
              ? power
              : start->hover.propulsion.power_W;
      (sign < 0 ? s.reoptimized_minus_W : s.reoptimized_plus_W) = best;
    });
  }
  report.power_sd_W = std::sqrt(std::max(0.0, (J * parameters.covariance * J.transpose())(0, 0)));
  double diagonal = 0.0;
  for (const ParameterSensitivity& s : report.parameters) diagonal += std::pow(s.dP_dp * s.se, 2);
  report.power_sd_diagonal_W = std::sqrt(diagonal);
  for (ParameterSensitivity& s : report.parameters) {
    s.variance_share = diagonal > 0.0 ? std::pow(s.dP_dp * s.se, 2) / diagonal : 0.0;
  }

  // Design variables.
  const DesignLimits& limits = optimizer.limits();
  auto assess = [&](const VehicleDesign& d, double* power) {
    Result<DesignPoint> p = AssessDesign(model, limits, d, optimizer.settings().feasibility_tol);
    *power = p.ok() ? p->hover.propulsion.power_W : std::nan("");
    return p.ok() && p->feasible;
  };
  for (const Variable& v : DesignVariables()) {
    DesignVariableSensitivity s;
    s.name = v.name;
    s.unit = v.unit;
    const double x0 = v.get(optimum.design);
    s.value = x0 * v.scale;
    s.step = v.step * v.scale;
    const double h = 1e-4 * v.step;
    const double a = TrimmedPower(model, v.set(optimum.design, x0 - h));
    const double b = TrimmedPower(model, v.set(optimum.design, x0 + h));
    s.dP_dx = std::isfinite(a) && std::isfinite(b) ? (b - a) / (2.0 * h) / v.scale : 0.0;
    s.minus_feasible = assess(v.set(optimum.design, x0 - v.step), &s.minus_W);
    s.plus_feasible = assess(v.set(optimum.design, x0 + v.step), &s.plus_W);
    if (!std::isfinite(s.minus_W)) s.minus_W = 0.0;
    if (!std::isfinite(s.plus_W)) s.plus_W = 0.0;
    report.design.push_back(s);
    if (v.name == "r_m" || v.name == "beta_deg" || v.name == "r_root" || v.name == "r_tip" ||
        v.name == "chord_scale") {
      DesignScan scan;
      scan.name = v.name;
      const int n = std::max(3, options.scan_points);
      for (int k = 0; k < n; ++k) {
        const double pct = -options.scan_percent + 2.0 * options.scan_percent * k / (n - 1);
        double power = 0.0;
        const bool ok = assess(v.set(optimum.design, x0 * (1.0 + pct / 100.0)), &power);
        if (!std::isfinite(power)) continue;
        scan.change_percent.push_back(pct);
        scan.power_W.push_back(power);
        scan.feasible.push_back(ok);
      }
      report.scans.push_back(std::move(scan));
    }
  }
  (void)p0;
  return report;
}

std::vector<VoltagePoint> SweepVoltage(const DesignOptimizer& optimizer, const DesignPoint& optimum,
                                       const std::vector<double>& u_m_V) {
  std::vector<double> grid = u_m_V;
  std::sort(grid.begin(), grid.end());
  std::vector<VoltagePoint> out(grid.size());
  const double u_star = optimum.hover.propulsion.u_m_V;
  const auto first_up = std::lower_bound(grid.begin(), grid.end(), u_star) - grid.begin();
  // At a fixed voltage the power depends on the design only through the
  // propellers' free stream, and two kinds of design (slow and fast wings)
  // compete: each voltage is solved from its neighbour's design and from
  // the optimum, and the better is kept.
  auto solve = [&](std::size_t k, const DesignPoint& from) -> std::optional<DesignPoint> {
    VoltagePoint& v = out[k];
    v.u_m_V = grid[k];
    std::optional<DesignPoint> best;
    for (const DesignPoint* start : {&from, &optimum}) {
      if (start != &from && from.hover.propulsion.u_m_V == u_star) break;
      const MethodResult r = optimizer.Refine(*start, grid[k]);
      if (r.feasible &&
          (!best || r.best->hover.propulsion.power_W < best->hover.propulsion.power_W)) {
        best = r.best;
      }
    }
    if (!best) return std::nullopt;
    v.feasible = true;
    v.power_W = best->hover.propulsion.power_W;
    v.omega_rad_per_s = best->hover.omega_rad_per_s;
    v.r_m = best->design.r_m;
    v.beta_rad = best->design.beta_rad;
    return best;
  };
  std::optional<DesignPoint> from = optimum;
  for (std::size_t k = first_up; k < grid.size(); ++k) {
    std::optional<DesignPoint> next = solve(k, *from);
    if (next) from = next;
  }
  // Downward, below the first voltage with no feasible design there is
  // none: less voltage gives the propellers less thrust at every speed.
  from = optimum;
  bool below_feasible = false;
  for (std::size_t k = first_up; k-- > 0;) {
    if (below_feasible) {
      out[k].u_m_V = grid[k];
      continue;
    }
    std::optional<DesignPoint> next = solve(k, *from);
    if (next) {
      from = next;
    } else {
      below_feasible = true;
    }
  }
  return out;
}

}  // namespace samara::design
