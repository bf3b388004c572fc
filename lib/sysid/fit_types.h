// Pieces shared by every identification result.
#pragma once

#include <string>
#include <vector>

namespace samara::sysid {

/// An estimate with its standard error. Every SE in lib/sysid is from the
/// (Gauss–Newton) covariance SCALED by the residual variance
/// s² = SSR / (n − p), so it is meaningful whatever the data's units.
struct Estimate {
  double value = 0.0;
  double se = 0.0;
};

/// Residuals (measured − predicted) of one measured quantity, input order.
struct ResidualSummary {
  std::vector<double> residuals;
  double rmse = 0.0;          ///< sqrt(SSR / n) (the paper's RMSE)
  double sd = 0.0;            ///< s = sqrt(SSR / (n − p))
  std::vector<int> outliers;  ///< indices with |residual| > 3 s
};

/// Builds the summary of residuals from a fit with p parameters (the p that
/// these residuals carry; for joint fits the caller passes its share).
ResidualSummary SummarizeResiduals(std::vector<double> residuals, int num_parameters);

}  // namespace samara::sysid
