#include "lib/sysid/platform_drag_fit.h"

#include <cmath>

#include <fmt/format.h>

namespace samara::sysid {

Result<PlatformDragFit> FitPlatformDrag(const std::vector<TarePoint>& points) {
  const int n = static_cast<int>(points.size());
  if (n < 2) {
    return InvalidArgumentError(fmt::format("too few tare points: {} (need at least 2)", n));
  }
  double s4 = 0.0, sq = 0.0;
  for (int k = 0; k < n; ++k) {
    const TarePoint& p = points[k];
    if (!std::isfinite(p.omega_rad_per_s) || !std::isfinite(p.torque_N_m)) {
      return InvalidArgumentError(fmt::format("tare point {}: value is not finite", k + 1));
    }
    if (p.omega_rad_per_s < 0.0) {
      return OutOfRangeError(
          fmt::format("tare point {}: negative speed {} rad/s", k + 1, p.omega_rad_per_s));
    }
    const double w2 = p.omega_rad_per_s * p.omega_rad_per_s;
    s4 += w2 * w2;
    sq += p.torque_N_m * w2;
  }
  if (!(s4 > 0.0)) return OutOfRangeError("every tare speed is zero: k_d is undetermined");
  PlatformDragFit fit;
  fit.n = n;
  fit.k_d.value = -sq / s4;  // τ_z = −k_d Ω²
  std::vector<double> r(n);
  for (int k = 0; k < n; ++k) {
    const double w2 = points[k].omega_rad_per_s * points[k].omega_rad_per_s;
    r[k] = points[k].torque_N_m + fit.k_d.value * w2;
  }
  fit.torque = SummarizeResiduals(std::move(r), 1);
  fit.k_d.se = fit.torque.sd / std::sqrt(s4);
  std::vector<double> omega(n), torque(n);
  Eigen::MatrixXd design(n, 1);
  for (int k = 0; k < n; ++k) {
    omega[k] = points[k].omega_rad_per_s;
    torque[k] = points[k].torque_N_m;
    design(k, 0) = -omega[k] * omega[k];
  }
  fit.identification.parameters = {"k_d"};
  AnalyzeJacobian(design, &fit.identification);
  fit.identification.covariance = "Gauss-Newton (linear least squares): s^2 / sum(Omega^4), "
                                  "s^2 = SSR/(n - 1)";
  SetReason(&fit.identification);
  fit.data_range = {RangeOf("omega", "rad/s", omega), RangeOf("torque", "N·m", torque)};
  fit.method = "linear least squares through the origin, torque_z = -k_d Omega^2";
  return fit;
}

double PropellerThrustFromCellTorque(double torque_z_N_m, double omega_rad_per_s, double k_d,
                                     double arm_m) {
  return (torque_z_N_m + k_d * omega_rad_per_s * omega_rad_per_s) / (2.0 * arm_m);
}

}  // namespace samara::sysid
