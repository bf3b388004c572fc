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
  if (!(a.col(0).norm() > 0.0) || !(a.col(1).norm() > 0.0)) {
    return InvalidArgumentError("voltage or current is zero on every point");
  }
  MotorFit fit;
  fit.n = n;
  Identification& id = fit.identification;
  id.parameters = {"k_m", "R_m"};
  AnalyzeJacobian(a, &id);
  // The least-squares solution on the identified subspace; with (u_m, i)
  // collinear only their combination along the data is determined.
  const Eigen::MatrixXd ata_inv = NormalMatrixPseudoInverse(a);
  const Eigen::Vector2d x = ata_inv * (a.transpose() * y);
  std::vector<double> res(n), u(n), i(n), w(n);
  for (int k = 0; k < n; ++k) {
    res[k] = y(k) - a.row(k).dot(x);
    u[k] = a(k, 0);
    i[k] = a(k, 1);
    w[k] = y(k);
  }
  fit.omega = SummarizeResiduals(std::move(res), 2);
  const double s2 = fit.omega.sd * fit.omega.sd;
  fit.covariance_ab = s2 * ata_inv;
  const double av = x(0), bv = x(1);
  if (id.rank == 2 && (!(av > 0.0) || !(bv < 0.0))) {
    id.failures.push_back(fmt::format(
        "fitted motor constants are not physical (omega = {:.6g} u_m + {:.6g} i): expected "
        "k_m > 0 and R_m > 0",
        av, bv));
  }
  // k_m = 1/a, R_m = −b/a; gradients (−1/a², 0) and (b/a², −1/a).
  const Eigen::Vector2d gk(-1.0 / (av * av), 0.0);
  const Eigen::Vector2d gr(bv / (av * av), -1.0 / av);
  Eigen::Matrix2d jac;  // ∂(k_m, R_m)/∂(a, b)
  jac << gk.transpose(), gr.transpose();
  fit.covariance = jac * fit.covariance_ab * jac.transpose();
  const std::vector<double> se = StandardErrors(fit.covariance, &id);
  fit.k_m = {1.0 / av, se[0]};
  fit.R_m = {-bv / av, se[1]};
  if (id.rank < 2) {
    id.failures.insert(id.failures.begin(),
                       "voltage and current are collinear: k_m and R_m are not separable");
  }
  id.covariance =
      "Gauss-Newton (linear least squares): s^2 (A^T A)^-1 with s^2 = SSR/(n - 2), delta method "
      "for k_m = 1/a, R_m = -b/a";
  SetReason(&id);
  fit.data_range = {RangeOf("u_m", "V", u), RangeOf("current", "A", i), RangeOf("omega", "rad/s", w)};
  fit.method = "linear least squares omega = a u_m + b i (no intercept), delta-method SEs";
  return fit;
}

}  // namespace samara::sysid
