#include "lib/report/fit_figures.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace samara::report {
namespace {

constexpr const char* kColors[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd",
                                   "#ff7f0e", "#8c564b", "#e377c2", "#17becf"};
constexpr int kNumColors = sizeof(kColors) / sizeof(kColors[0]);
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::pair<double, double> Extent(const std::vector<double>& v) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (double x : v) {
    if (!std::isfinite(x)) continue;
    lo = std::min(lo, x);
    hi = std::max(hi, x);
  }
  if (!(lo <= hi)) return {0.0, 1.0};
  if (lo == hi) return {lo - 0.5, hi + 0.5};
  return {lo, hi};
}

}  // namespace

Figure DataAndModelFigure(std::string title, Axis x, Axis y,
                          const std::vector<MeasuredSeries>& measured,
                          const std::vector<ModelLine>& model) {
  Figure f;
  f.title = std::move(title);
  f.x = std::move(x);
  f.y = std::move(y);
  f.legend = "outside right top";
  f.width_px = 900;
  for (size_t i = 0; i < measured.size(); ++i) {
    Series s(measured[i].label, measured[i].x, measured[i].y, SeriesStyle::kPoints,
             kColors[i % kNumColors]);
    if (measured[i].y_error.size() == measured[i].x.size()) s.y_error = measured[i].y_error;
    f.series.push_back(std::move(s));
  }
  for (size_t i = 0; i < model.size(); ++i) {
    Series s(model[i].label, model[i].x, model[i].y, SeriesStyle::kLines, kColors[i % kNumColors]);
    s.dashed = true;
    s.line_width = 1.5;
    f.series.push_back(std::move(s));
  }
  return f;
}

Figure MeasuredVsPredictedFigure(std::string title, const std::string& quantity_with_unit,
                                 const std::vector<double>& predicted,
                                 const std::vector<double>& measured) {
  Figure f;
  f.title = std::move(title);
  f.x = Axis("predicted " + quantity_with_unit);
  f.y = Axis("measured " + quantity_with_unit);
  f.legend = "top left";
  f.width_px = 800;
  f.series.emplace_back("points", predicted, measured, SeriesStyle::kPoints, kColors[0]);
  std::vector<double> both = predicted;
  both.insert(both.end(), measured.begin(), measured.end());
  const auto [lo, hi] = Extent(both);
  Series line("measured = predicted", {lo, hi}, {lo, hi}, SeriesStyle::kLines, "#555555");
  line.dashed = true;
  line.line_width = 1.0;
  f.series.push_back(std::move(line));
  return f;
}

Figure ResidualsFigure(std::string title, const std::string& fitted_with_unit,
                       const std::string& residual_with_unit, const std::vector<double>& fitted,
                       const std::vector<double>& residuals, double sigma) {
  Figure f;
  f.title = std::move(title);
  f.x = Axis("fitted " + fitted_with_unit);
  f.y = Axis("residual " + residual_with_unit);
  f.legend = "outside right top";
  f.width_px = 900;
  f.series.emplace_back("residuals", fitted, residuals, SeriesStyle::kPoints, kColors[0]);
  const auto [lo, hi] = Extent(fitted);
  f.series.emplace_back("0", std::vector<double>{lo, hi}, std::vector<double>{0.0, 0.0},
                        SeriesStyle::kLines, "#555555");
  f.series.back().line_width = 1.0;
  if (std::isfinite(sigma) && sigma > 0.0) {
    // ±3σ as one series with a gap between its two lines.
    Series band("±3σ", {lo, hi, lo, lo, hi}, {3 * sigma, 3 * sigma, kNaN, -3 * sigma, -3 * sigma},
                SeriesStyle::kLines, kColors[1]);
    band.dashed = true;
    band.line_width = 1.5;
    f.series.push_back(std::move(band));
  }
  return f;
}

Whiteness TestWhiteness(const std::vector<double>& residuals, int lags) {
  Whiteness w;
  std::vector<double> e;
  for (double v : residuals)
    if (std::isfinite(v)) e.push_back(v);
  w.n = static_cast<int>(e.size());
  if (w.n < 8) {
    w.verdict = fmt::format("{} residuals: too few for a whiteness test", w.n);
    return w;
  }
  const int k_max = lags > 0 ? std::min(lags, w.n - 1) : std::max(1, std::min(20, w.n / 4));
  double mean = 0.0;
  for (double v : e) mean += v;
  mean /= w.n;
  double c0 = 0.0;
  for (double v : e) c0 += (v - mean) * (v - mean);
  w.bound = 2.5758293035489 / std::sqrt(static_cast<double>(w.n));
  for (int k = 1; k <= k_max; ++k) {
    double ck = 0.0;
    for (int t = k; t < w.n; ++t) ck += (e[t] - mean) * (e[t - k] - mean);
    const double r = c0 > 0.0 ? ck / c0 : 0.0;
    w.lags.push_back(k);
    w.acf.push_back(r);
    if (std::abs(r) > w.bound) ++w.outside;
    w.ljung_box_q += r * r / (w.n - k);
  }
  w.ljung_box_q *= static_cast<double>(w.n) * (w.n + 2);
  // Wilson–Hilferty: χ²_k(p) ≈ k (1 − 2/(9k) + z_p √(2/(9k)))³, z_0.99 = 2.3263.
  const double kk = k_max;
  const double a = 2.0 / (9.0 * kk);
  w.chi2_99 = kk * std::pow(1.0 - a + 2.3263478740 * std::sqrt(a), 3);
  w.white = w.ljung_box_q <= w.chi2_99;
  w.verdict = fmt::format(
      "{}: Ljung–Box Q = {:.3g} over {} lags {} the 99 % point {:.3g} of χ²({}); {} of {} lags "
      "outside ±{:.3f}",
      w.white ? "white (consistent with independent errors)"
              : "NOT white (the residuals are correlated in measurement order: the model misses "
                "structure, or the points are not independent)",
      w.ljung_box_q, k_max, w.white ? "≤" : ">", w.chi2_99, k_max, w.outside, k_max, w.bound);
  return w;
}

Figure AutocorrelationFigure(std::string title, const Whiteness& w) {
  Figure f;
  f.title = std::move(title);
  f.x = Axis("lag (points)");
  f.y = Axis("autocorrelation (-)");
  f.legend = "outside right top";
  f.width_px = 900;
  // Impulses: a vertical segment per lag, separated by gaps.
  std::vector<double> x, y;
  for (size_t i = 0; i < w.lags.size(); ++i) {
    x.insert(x.end(), {double(w.lags[i]), double(w.lags[i]), double(w.lags[i])});
    y.insert(y.end(), {0.0, w.acf[i], kNaN});
  }
  if (x.empty()) {
    x = {1.0};
    y = {0.0};
  }
  f.series.emplace_back("r_k", x, y, SeriesStyle::kLines, kColors[0]);
  const double hi = w.lags.empty() ? 1.0 : w.lags.back() + 0.5;
  Series bounds("99 % bounds of white noise", {0.5, hi, 0.5, 0.5, hi},
                {w.bound, w.bound, kNaN, -w.bound, -w.bound}, SeriesStyle::kLines, kColors[1]);
  bounds.dashed = true;
  bounds.line_width = 1.5;
  f.series.push_back(std::move(bounds));
  f.x.min = 0.0;
  f.x.max = hi;
  return f;
}

}  // namespace samara::report
