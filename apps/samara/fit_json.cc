#include "apps/samara/fit_json.h"

#include <cmath>

#include "apps/samara/sysid_cli_support.h"
#include "lib/models/lift_drag.h"

namespace samara::cli {

using nlohmann::json;

std::string LiftDragMethodName(sysid::LiftDragMethod method) {
  return method == sysid::LiftDragMethod::kCeres ? "ceres" : "nelder-mead";
}

json CtcqConfigJson(const std::string& config, const std::string& wing, double beta_deg,
                    const sysid::ThrustTorqueFit& fit, const std::vector<int>& lines,
                    const std::string& source) {
  json entry;
  entry["config"] = config;
  entry["wing"] = wing;
  entry["beta_deg"] = beta_deg;
  EstimateJson(&entry, "C_T", fit.C_T);
  EstimateJson(&entry, "C_Q", fit.C_Q);
  entry["n"] = fit.n;
  entry["converged"] = fit.identification.identified();
  DataRangeToJson(fit.data_range, &entry);
  entry["rmse_thrust"] = fit.thrust.rmse;
  entry["rmse_torque"] = fit.torque.rmse;
  entry["lines"] = lines;
  ResidualReport report(source);
  report.Add({"thrust", "N", &fit.thrust, lines});
  report.Add({"torque", "N·m", &fit.torque, lines});
  report.AddToJson(&entry);
  return entry;
}

json LiftDragFitJson(const sysid::LiftDragFit& fit, const std::vector<int>& lines,
                     const std::string& method_name) {
  json out;
  EstimateJson(&out, "C_L0", fit.C_L0);
  EstimateJson(&out, "C_L1", fit.C_L1);
  EstimateJson(&out, "C_D0", fit.C_D0);
  EstimateJson(&out, "C_D1", fit.C_D1);
  out["rmse_C_T"] = fit.rmse_C_T;
  out["rmse_C_Q"] = fit.rmse_C_Q;
  out["objective"] = fit.objective;
  out["rho"] = fit.rho_kg_per_m3;
  out["n"] = fit.n;
  out["method"] = fit.method;
  out["method_name"] = method_name;
  out["mean_C_T"] = fit.mean_C_T;
  out["mean_C_Q"] = fit.mean_C_Q;
  IdentificationToJson(fit.identification, fit.covariance, &out);
  DataRangeToJson(fit.data_range, &out);
  json predictions = json::array();
  json residual_C_T = json::array(), residual_C_Q = json::array();
  for (std::size_t i = 0; i < fit.configs.size(); ++i) {
    const sysid::ConfigurationPrediction& p = fit.configs[i];
    predictions.push_back({{"config", p.config},
                           {"wing", p.wing},
                           {"beta_deg", RadToDeg(p.pitch_rad)},
                           {"line", lines.at(i)},
                           {"C_T", p.C_T},
                           {"C_T_pred", p.C_T_pred},
                           {"C_T_residual", p.C_T_residual},
                           {"C_Q", p.C_Q},
                           {"C_Q_pred", p.C_Q_pred},
                           {"C_Q_residual", p.C_Q_residual}});
    residual_C_T.push_back(p.C_T_residual);
    residual_C_Q.push_back(p.C_Q_residual);
  }
  out["configs"] = std::move(predictions);
  out["residuals"] = {{"C_T", std::move(residual_C_T)}, {"C_Q", std::move(residual_C_Q)}};
  json outliers = json::array();
  for (int i : fit.outlier_configs) {
    const sysid::ConfigurationPrediction& p = fit.configs.at(i);
    outliers.push_back({{"line", lines.at(i)},
                        {"config", p.config},
                        {"C_T_residual", p.C_T_residual},
                        {"C_Q_residual", p.C_Q_residual}});
  }
  out["outliers"] = outliers;
  json stations = json::object();
  for (const auto& [name, count] : fit.stations_per_wing) stations[name] = count;
  out["stations_per_wing"] = std::move(stations);
  json objectives = json::object();
  objectives[method_name] = fit.objective;
  if (fit.cross_check) {
    const sysid::LiftDragCrossCheck& x = *fit.cross_check;
    out["cross_check"] = {
        {"method", x.description},     {"method_name", LiftDragMethodName(x.method)},
        {"objective", x.objective},    {"C_L0", x.coefficients.C_L0},
        {"C_L1", x.coefficients.C_L1}, {"C_D0", x.coefficients.C_D0},
        {"C_D1", x.coefficients.C_D1}};
    objectives[LiftDragMethodName(x.method)] = x.objective;
  }
  out["objectives"] = std::move(objectives);
  const models::LiftDragSummary peaks = models::SummarizeLiftDrag(fit.coefficients());
  // An unbounded ratio (C_D reaching 0) is null in the JSON and said in words.
  auto ratio = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  out["summary"] = {{"peak_C_L", peaks.peak_C_L},
                    {"alpha_peak_C_L_deg", RadToDeg(peaks.alpha_peak_C_L_rad)},
                    {"max_glide_ratio", ratio(peaks.max_glide_ratio)},
                    {"alpha_max_glide_ratio_deg", RadToDeg(peaks.alpha_max_glide_ratio_rad)},
                    {"max_power_factor", ratio(peaks.max_power_factor)},
                    {"alpha_max_power_factor_deg", RadToDeg(peaks.alpha_max_power_factor_rad)}};
  return out;
}

json MotorFitJson(const sysid::MotorFit& fit, const std::vector<int>& lines,
                  const std::string& source) {
  json out;
  EstimateJson(&out, "k_m", fit.k_m);
  EstimateJson(&out, "R_m", fit.R_m);
  out["rmse_omega"] = fit.omega.rmse;
  out["n"] = fit.n;
  out["method"] = fit.method;
  IdentificationToJson(fit.identification, fit.covariance, &out);
  DataRangeToJson(fit.data_range, &out);
  ResidualReport report(source);
  report.Add({"omega", "rad/s", &fit.omega, lines});
  report.AddToJson(&out);
  return out;
}

json TareFitJson(const sysid::PlatformDragFit& fit, const std::vector<int>& lines,
                 const std::string& source) {
  json out;
  EstimateJson(&out, "k_d", fit.k_d);
  out["n"] = fit.n;
  out["rmse_torque"] = fit.torque.rmse;
  out["method"] = fit.method;
  IdentificationToJson(fit.identification, Eigen::MatrixXd::Constant(1, 1, fit.k_d.se * fit.k_d.se),
                       &out);
  DataRangeToJson(fit.data_range, &out);
  ResidualReport report(source);
  report.Add({"torque", "N·m", &fit.torque, lines});
  report.AddToJson(&out);
  return out;
}

json MotorPropellerFitJson(const sysid::MotorPropellerFit& fit, const std::vector<int>& lines,
                           const std::string& source) {
  json out;
  EstimateJson(&out, "c1", fit.c1);
  EstimateJson(&out, "c2", fit.c2);
  EstimateJson(&out, "c3", fit.c3);
  EstimateJson(&out, "kappa_p", fit.kappa_p);
  out["rmse_thrust"] = fit.thrust.rmse;
  if (fit.omega) out["rmse_omega"] = fit.omega->rmse;
  out["n"] = fit.n;
  out["radius"] = fit.spec.radius_m;
  out["rho"] = fit.spec.rho_kg_per_m3;
  out["k_m"] = fit.motor.k_m_V_s_per_rad;
  out["R_m"] = fit.motor.R_m_ohm;
  out["objective"] = fit.objective;
  out["thrust_sigma"] = fit.thrust_sigma_N;
  if (fit.omega) out["omega_sigma"] = fit.omega_sigma_rad_per_s;
  out["method"] = fit.method;
  IdentificationToJson(fit.identification, fit.covariance, &out);
  DataRangeToJson(fit.data_range, &out);
  ResidualReport report(source);
  report.Add({"thrust", "N", &fit.thrust, lines});
  if (fit.omega) report.Add({"omega", "rad/s", &*fit.omega, lines});
  report.AddToJson(&out);
  return out;
}

json PropellerFitJson(const sysid::PropellerFit& fit, const std::vector<int>& lines,
                      const std::string& source) {
  json out;
  EstimateJson(&out, "c1", fit.c1);
  EstimateJson(&out, "c2", fit.c2);
  if (fit.c3) EstimateJson(&out, "c3", *fit.c3);
  if (fit.kappa_p) EstimateJson(&out, "kappa_p", *fit.kappa_p);
  out["rmse_thrust"] = fit.thrust.rmse;
  if (fit.torque) out["rmse_torque"] = fit.torque->rmse;
  out["n"] = fit.n;
  out["radius"] = fit.spec.radius_m;
  out["rho"] = fit.spec.rho_kg_per_m3;
  out["objective"] = fit.objective;
  out["method"] = fit.method;
  IdentificationToJson(fit.identification, fit.covariance, &out);
  DataRangeToJson(fit.data_range, &out);
  ResidualReport report(source);
  report.Add({"thrust", "N", &fit.thrust, lines});
  if (fit.torque) report.Add({"torque", "N·m", &*fit.torque, lines});
  report.AddToJson(&out);
  return out;
}

}  // namespace samara::cli
