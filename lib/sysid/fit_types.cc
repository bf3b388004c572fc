#include "lib/sysid/fit_types.h"

#include <cmath>

namespace samara::sysid {

ResidualSummary SummarizeResiduals(std::vector<double> residuals, int num_parameters) {
  ResidualSummary s;
  double ssr = 0.0;
  for (double r : residuals) ssr += r * r;
  const int n = static_cast<int>(residuals.size());
  s.rmse = n > 0 ? std::sqrt(ssr / n) : 0.0;
  s.sd = n > num_parameters ? std::sqrt(ssr / (n - num_parameters)) : 0.0;
  for (int i = 0; i < n; ++i) {
    if (s.sd > 0.0 && std::abs(residuals[i]) > 3.0 * s.sd) s.outliers.push_back(i);
  }
  s.residuals = std::move(residuals);
  return s;
}

}  // namespace samara::sysid
