#include "lib/models/lift_drag.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>
#include <numbers>

namespace samara::models {
namespace {

// Maximizes f on [0, π/2]: a dense scan finds the basin, golden section
// polishes it. Returns {argmax, max}.
template <typename F>
std::pair<double, double> Maximize(F&& f) {
  constexpr int kScan = 2000;
  const double hi = std::numbers::pi / 2.0;
  int best = 0;
  double best_value = f(0.0);
  for (int k = 1; k <= kScan; ++k) {
    const double v = f(hi * k / kScan);
    if (v > best_value) best_value = v, best = k;
  }
  double a = hi * std::max(0, best - 1) / kScan, b = hi * std::min(kScan, best + 1) / kScan;
  const double inv_phi = (std::sqrt(5.0) - 1.0) / 2.0;
  double x1 = b - inv_phi * (b - a), x2 = a + inv_phi * (b - a);
  double f1 = f(x1), f2 = f(x2);
  for (int iter = 0; iter < 100 && b - a > 1e-12; ++iter) {
    if (f1 < f2) {
      a = x1; x1 = x2; f1 = f2;
      x2 = a + inv_phi * (b - a); f2 = f(x2);
    } else {
      b = x2; x2 = x1; f2 = f1;
      x1 = b - inv_phi * (b - a); f1 = f(x1);
    }
  }
  const double x = 0.5 * (a + b), v = f(x);
  return v >= best_value ? std::pair{x, v} : std::pair{hi * best / kScan, best_value};
}

}  // namespace

LiftDragSummary SummarizeLiftDrag(const LiftDragCoefficients<double>& k) {
  LiftDragSummary s;
  std::tie(s.alpha_peak_C_L_rad, s.peak_C_L) = Maximize([&](double a) { return k.Lift(a); });
  // Where C_D ≤ 0 with C_L > 0 the ratios are unbounded: +∞, not a number
  // that looks like a result.
  constexpr double kInf = std::numeric_limits<double>::infinity();
  std::tie(s.alpha_max_glide_ratio_rad, s.max_glide_ratio) = Maximize([&](double a) {
    const double d = k.Drag(a), l = k.Lift(a);
    return d > 0.0 ? l / d : (l > 0.0 ? kInf : -kInf);
  });
  std::tie(s.alpha_max_power_factor_rad, s.max_power_factor) = Maximize([&](double a) {
    const double d = k.Drag(a), l = k.Lift(a);
    return d > 0.0 ? k.PowerFactor(a) : (l > 0.0 ? kInf : -kInf);
  });
  return s;
}

}  // namespace samara::models
