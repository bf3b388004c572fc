#include "lib/sysid/thrust_torque_fit.h"

#include <cmath>
#include <map>

#include <fmt/format.h>

namespace samara::sysid {

Result<ThrustTorqueFit> FitThrustTorqueCoefficients(const std::vector<ThrustTorquePoint>& points) {
  const int n = static_cast<int>(points.size());
  if (n < 2) {
    return InvalidArgumentError(
        fmt::format("too few points for C_T, C_Q: {} (need at least 2)", n));
  }
  double s4 = 0.0, st = 0.0, sq = 0.0;
  for (int k = 0; k < n; ++k) {
    const ThrustTorquePoint& p = points[k];
    if (!std::isfinite(p.omega_rad_per_s) || !std::isfinite(p.thrust_N) ||
        !std::isfinite(p.torque_N_m)) {
      return InvalidArgumentError(fmt::format("point {}: value is not finite", k + 1));
    }
    if (p.omega_rad_per_s < 0.0) {
      return OutOfRangeError(
          fmt::format("point {}: negative speed {} rad/s", k + 1, p.omega_rad_per_s));
    }
    const double w2 = p.omega_rad_per_s * p.omega_rad_per_s;
    s4 += w2 * w2;
    st += p.thrust_N * w2;
    sq += p.torque_N_m * w2;
  }
  if (!(s4 > 0.0)) return OutOfRangeError("every speed is zero: C_T, C_Q are undetermined");
  ThrustTorqueFit fit;
  fit.n = n;
  fit.C_T.value = st / s4;
  fit.C_Q.value = sq / s4;
  std::vector<double> rt(n), rq(n);
  for (int k = 0; k < n; ++k) {
    const double w2 = points[k].omega_rad_per_s * points[k].omega_rad_per_s;
    rt[k] = points[k].thrust_N - fit.C_T.value * w2;
    rq[k] = points[k].torque_N_m - fit.C_Q.value * w2;
  }
  fit.thrust = SummarizeResiduals(std::move(rt), 1);
  fit.torque = SummarizeResiduals(std::move(rq), 1);
  fit.C_T.se = fit.thrust.sd / std::sqrt(s4);
  fit.C_Q.se = fit.torque.sd / std::sqrt(s4);
  std::vector<double> omega(n);
  Eigen::MatrixXd design = Eigen::MatrixXd::Zero(2 * n, 2);
  for (int k = 0; k < n; ++k) {
    omega[k] = points[k].omega_rad_per_s;
    design(2 * k, 0) = design(2 * k + 1, 1) = omega[k] * omega[k];
  }
  fit.identification.parameters = {"C_T", "C_Q"};
  AnalyzeJacobian(design, &fit.identification);
  fit.identification.covariance =
      "Gauss-Newton (linear least squares) per series: s^2 / sum(Omega^4), s^2 = SSR/(n - 1)";
  SetReason(&fit.identification);
  fit.data_range = {RangeOf("omega", "rad/s", omega)};
  fit.method = "linear least squares through the origin in Omega^2";
  return fit;
}

Result<std::vector<ConfigurationCoefficients>> FitAllConfigurations(
    const std::vector<ConfigurationPoint>& points) {
  std::vector<ConfigurationCoefficients> out;
  std::vector<std::vector<ThrustTorquePoint>> groups;
  std::map<std::string, size_t> index;
  for (const ConfigurationPoint& p : points) {
    auto [it, inserted] = index.try_emplace(p.config, out.size());
    if (inserted) {
      out.push_back({p.config, p.wing, p.pitch_rad, {}});
      groups.emplace_back();
    } else {
      const ConfigurationCoefficients& c = out[it->second];
      if (c.wing != p.wing || c.pitch_rad != p.pitch_rad) {
        return InvalidArgumentError(fmt::format(
            "config '{}': rows disagree on wing or pitch ('{}' at {} rad vs '{}' at {} rad)",
            p.config, c.wing, c.pitch_rad, p.wing, p.pitch_rad));
      }
    }
    groups[it->second].push_back(p.point);
  }
  for (size_t i = 0; i < out.size(); ++i) {
    Result<ThrustTorqueFit> fit = FitThrustTorqueCoefficients(groups[i]);
    if (!fit.ok()) {
      return Status(fit.status().code(),
                    fmt::format("config '{}': {}", out[i].config, fit.status().message()));
    }
    out[i].fit = std::move(fit).value();
  }
  return out;
}

}  // namespace samara::sysid
