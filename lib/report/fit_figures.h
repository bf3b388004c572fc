// Figures that hold identification results against their data (docs/models.md
// §9; the paper's fig. 2C, 2E/F): measured points with error bars and the
// fitted model's lines, and the residual diagnostics every fit gets —
// residuals against fitted values with ±3σ bands, and the residuals'
// autocorrelation (in measurement order) with 99 % bounds and a whiteness
// verdict. Plain vectors in, Figures out: the caller evaluates the models;
// nothing here knows of LCM, drivers or solvers.
#pragma once

#include <string>
#include <vector>

#include "lib/report/figure.h"

namespace samara::report {

/// Measured points of one group (a wing, a voltage), ± error bars.
struct MeasuredSeries {
  std::string label;
  std::vector<double> x, y, y_error;  ///< y_error empty: no bars
};
/// The model's line for the same group.
struct ModelLine {
  std::string label;
  std::vector<double> x, y;
};

/// Points with error bars and model lines, the i-th line in the colour of
/// the i-th series (dashed), for as many groups as given.
Figure DataAndModelFigure(std::string title, Axis x, Axis y,
                          const std::vector<MeasuredSeries>& measured,
                          const std::vector<ModelLine>& model);

/// Measured against predicted with the identity line (e.g. motor ω).
Figure MeasuredVsPredictedFigure(std::string title, const std::string& quantity_with_unit,
                                 const std::vector<double>& predicted,
                                 const std::vector<double>& measured);

/// Residuals against fitted values, with 0 and ±3σ lines (σ the fit's
/// residual SD).
Figure ResidualsFigure(std::string title, const std::string& fitted_with_unit,
                       const std::string& residual_with_unit, const std::vector<double>& fitted,
                       const std::vector<double>& residuals, double sigma);

/// Sample autocorrelation r_k of a series (in its order) for k = 1..lags,
/// the 99 % bounds ±2.576/√n of white noise, and the Ljung–Box test.
struct Whiteness {
  int n = 0;
  std::vector<int> lags;
  std::vector<double> acf;
  double bound = 0.0;        ///< 2.576 / √n
  int outside = 0;           ///< lags with |r_k| > bound
  double ljung_box_q = 0.0;  ///< n(n+2) Σ r_k² / (n−k)
  double chi2_99 = 0.0;      ///< χ²(lags) 99 % quantile (Wilson–Hilferty)
  bool white = true;         ///< Q ≤ χ²₀.₉₉
  std::string verdict;       ///< one sentence for the page
};
/// lags ≤ 0: min(20, n/4) (at least 1). Fewer than 8 values: no test
/// (white stays true, the verdict says so).
Whiteness TestWhiteness(const std::vector<double>& residuals, int lags = 0);

/// The autocorrelation bars (as impulses drawn by lines) with ±bound lines.
Figure AutocorrelationFigure(std::string title, const Whiteness& w);

}  // namespace samara::report
