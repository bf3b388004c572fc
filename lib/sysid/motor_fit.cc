#include "lib/sysid/motor_fit.h"

#include <cmath>

#include <Eigen/Dense>
#include <fmt/format.h>

namespace samara::sysid {

Result<MotorFit> FitMotorConstants(const std::vector<MotorPoint>& points) {
  const int n = static_cast<int>(points.size());
  if (n <= 2) {
    return InvalidArgumentError(fmt::format("too few motor points: {} (need at least 3)", n));
  }
  Eigen::MatrixXd a(n, 2);
  Eigen::VectorXd y(n);
  for (int k = 0; k < n; ++k) {
    const MotorPoint& p = points[k];
    if (!std::isfinite(p.u_m_V) || !std::isfinite(p.current_A) ||
        !std::isfinite(p.omega_rad_per_s)) {
      return InvalidArgumentError(fmt::format("motor point {}: value is not finite", k + 1));
    }
    if (p.omega_rad_per_s < 0.0) {
      return OutOfRangeError(
          fmt::format("motor point {}: negative speed {} rad/s", k + 1, p.omega_rad_per_s));
    }
    a(k, 0) = p.u_m_V;
    a(k, 1) = p.current_A;
    y(k) = p.omega_rad_per_s;
  }
  // Column scaling keeps the normal matrix well conditioned whatever the units.
  const Eigen::Vector2d scale(a.col(0).norm(), a.col(1).norm());
  if (!(scale(0) > 0.0) || !(scale(1) > 0.0)) {
    return InvalidArgumentError("voltage or current is zero on every point");
  }
  const Eigen::MatrixXd as = a * scale.cwiseInverse().asDiagonal();
  const Eigen::Matrix2d ata = as.transpose() * as;
  Eigen::JacobiSVD<Eigen::Matrix2d> svd(ata);
  if (svd.singularValues()(1) < 1e-10 * svd.singularValues()(0)) {
    return InvalidArgumentError("voltage and current are collinear: k_m and R_m are not separable");
  }
  const Eigen::Matrix2d ata_inv = ata.inverse();
  const Eigen::Vector2d xs = ata_inv * (as.transpose() * y);
  const Eigen::Vector2d x = xs.cwiseQuotient(scale);
  std::vector<double> res(n);
  for (int k = 0; k < n; ++k) res[k] = y(k) - a.row(k).dot(x);
  MotorFit fit;
  fit.n = n;
  fit.omega = SummarizeResiduals(std::move(res), 2);
  const double s2 = fit.omega.sd * fit.omega.sd;
  fit.covariance_ab =
      s2 * scale.cwiseInverse().asDiagonal() * ata_inv * scale.cwiseInverse().asDiagonal();
  const double av = x(0), bv = x(1);
  if (!(av > 0.0) || !(bv < 0.0)) {
    return OutOfRangeError(fmt::format(
        "fitted motor constants are not physical (omega = {:.6g} u_m + {:.6g} i): "
        "expected k_m > 0 and R_m > 0",
        av, bv));
  }
  // k_m = 1/a, R_m = −b/a; gradients (−1/a², 0) and (b/a², −1/a).
  const Eigen::Vector2d gk(-1.0 / (av * av), 0.0);
  const Eigen::Vector2d gr(bv / (av * av), -1.0 / av);
  fit.k_m = {1.0 / av, std::sqrt(gk.dot(fit.covariance_ab * gk))};
  fit.R_m = {-bv / av, std::sqrt(gr.dot(fit.covariance_ab * gr))};
  fit.method = "linear least squares omega = a u_m + b i (no intercept), delta-method SEs";
  return fit;
}

}  // namespace samara::sysid
