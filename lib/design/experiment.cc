#include "lib/design/experiment.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <numbers>
#include <set>

#include <ceres/jet.h>
#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "lib/models/revolving_wing.h"

namespace samara::design {
namespace {

using Jet = ceres::Jet<double, 4>;
constexpr double kNegInf = -std::numeric_limits<double>::infinity();

Result<std::map<std::string, models::RevolvingWingModel>> BuildModels(const campaign::Plan& plan) {
  std::map<std::string, models::RevolvingWingModel> out;
  for (const auto& [name, st] : plan.geometry) {
    Result<models::WingGeometry> g = models::WingGeometry::FromStations(name, st.r_m, st.chord_m);
    if (!g.ok()) return g.status();
    Result<models::RevolvingWingModel> m = models::RevolvingWingModel::Create(*g);
    if (!m.ok()) return m.status();
    out.emplace(name, std::move(*m));
  }
  return out;
}

// The configuration's prediction: coefficients, their derivatives (Jets
// through the implicit-function inflow solve) and the ctcq fit's SEs for
// the points its schedule measures.
Result<CandidateConfiguration> Predict(const models::RevolvingWingModel& model,
                                       const campaign::PlannedRun& run, int run_index,
                                       double beta_deg, const ExperimentOptions& o) {
  if (!(beta_deg >= 0.0 && beta_deg < 90.0)) {
    return OutOfRangeError(fmt::format("{}{}: pitch {}° is not within [0, 90)", run.where,
                                       run.what, beta_deg));
  }
  CandidateConfiguration c;
  c.wing = run.wing;
  c.beta_deg = beta_deg;
  c.schedule_run = run_index;
  c.duration_s = run.PlannedDurationS();
  const models::LiftDragCoefficients<Jet> k{Jet(o.prior.C_L0, 0), Jet(o.prior.C_L1, 1),
                                            Jet(o.prior.C_D0, 2), Jet(o.prior.C_D1, 3)};
  const models::WingCoefficients<Jet> w =
      model.Coefficients(k, beta_deg * std::numbers::pi / 180.0, o.rho_kg_per_m3);
  c.C_T = w.C_T.a;
  c.C_Q = w.C_Q.a;
  c.dC_T = w.C_T.v;
  c.dC_Q = w.C_Q.v;
  // Σ Ω⁴ weighted by the window (a longer window averages more samples).
  double sum_w4 = 0.0;
  for (const campaign::PlanStep& s : run.steps) {
    sum_w4 += run.repeats * std::pow(s.rate_rad_per_s, 4) * s.measure_s / kNoiseWindowS;
  }
  if (!(sum_w4 > 0.0)) {
    return InvalidArgumentError(
        fmt::format("{}{}: a wing run without a non-zero speed measures no C_T", run.where,
                    run.what));
  }
  c.C_T_se = o.noise.thrust_sd_N / std::sqrt(sum_w4);
  c.C_Q_se = o.noise.torque_sd_N_m / std::sqrt(sum_w4);
  if (!std::isfinite(c.C_T) || !std::isfinite(c.C_Q) || !c.dC_T.allFinite() ||
      !c.dC_Q.allFinite()) {
    return OutOfRangeError(fmt::format(
        "wing {} at {}°: the model has no finite prediction at the prior", run.wing, beta_deg));
  }
  return c;
}

Status CheckOptions(const ExperimentOptions& o) {
  const auto& p = o.prior;
  if (!std::isfinite(p.C_L0) || !std::isfinite(p.C_L1) || !std::isfinite(p.C_D0) ||
      !std::isfinite(p.C_D1)) {
    return InvalidArgumentError("the prior's lift/drag coefficients must be finite");
  }
  if (!(o.noise.thrust_sd_N > 0.0) || !(o.noise.torque_sd_N_m > 0.0) ||
      !std::isfinite(o.noise.thrust_sd_N) || !std::isfinite(o.noise.torque_sd_N_m)) {
    return OutOfRangeError("the thrust and torque noise must be positive and finite");
  }
  if (!(o.rho_kg_per_m3 > 0.0) || !std::isfinite(o.rho_kg_per_m3)) {
    return OutOfRangeError("the air density must be positive");
  }
  return Status::Ok();
}

// Weighted (GLS) information of one candidate: Jᵢᵀ Σᵢ⁻¹ Jᵢ (normalization
// free), for the greedy start.
Eigen::Matrix4d Information(const CandidateConfiguration& c) {
  return c.dC_T * c.dC_T.transpose() / (c.C_T_se * c.C_T_se) +
         c.dC_Q * c.dC_Q.transpose() / (c.C_Q_se * c.C_Q_se);
}

double LogDet(const Eigen::Matrix4d& m) {
  const Eigen::LDLT<Eigen::Matrix4d> ldlt(m);
  if (ldlt.info() != Eigen::Success) return kNegInf;
  const Eigen::Vector4d d = ldlt.vectorD();
  if ((d.array() <= 0.0).any()) return kNegInf;
  return d.array().log().sum();
}

}  // namespace

Result<std::optional<ExperimentNoise>> NoiseFromReplayJson(const nlohmann::json& replay,
                                                           const std::string& source) {
  const auto ctcq = replay.is_object() ? replay.find("ctcq") : replay.end();
  if (!replay.is_object() || ctcq == replay.end() || !ctcq->is_array() || ctcq->empty()) {
    return std::optional<ExperimentNoise>{};
  }
  std::vector<double> thrust, torque;
  for (std::size_t i = 0; i < ctcq->size(); ++i) {
    const nlohmann::json& c = (*ctcq)[i];
    const auto number = [&](const nlohmann::json& o, const char* key) -> Result<double> {
      if (!o.is_object() || !o.contains(key) || !o[key].is_number()) {
        return InvalidArgumentError(fmt::format("{}: ctcq[{}]: no number {}", source, i, key));
      }
      const double v = o[key].get<double>();
      if (!std::isfinite(v) || !(v > 0.0)) {
        return InvalidArgumentError(
            fmt::format("{}: ctcq[{}]: {} = {} is not positive", source, i, key, v));
      }
      return v;
    };
    const nlohmann::json empty;
    const nlohmann::json& sd = c.is_object() && c.contains("residual_sd") ? c["residual_sd"] : empty;
    Result<double> t = number(sd, "thrust"), q = number(sd, "torque");
    Result<double> ts = number(c, "C_T_se"), tf = number(c, "C_T_se_fit");
    Result<double> qs = number(c, "C_Q_se"), qf = number(c, "C_Q_se_fit");
    for (const Result<double>* r : {&t, &q, &ts, &tf, &qs, &qf}) {
      if (!r->ok()) return r->status();
    }
    thrust.push_back(*t * *ts / *tf);
    torque.push_back(*q * *qs / *qf);
  }
  const auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  };
  return std::optional<ExperimentNoise>(ExperimentNoise{median(thrust), median(torque)});
}

Result<std::vector<CandidateConfiguration>> BaselineConfigurations(
    const campaign::Plan& baseline, const ExperimentOptions& options) {
  SAMARA_RETURN_IF_ERROR(CheckOptions(options));
  Result<std::map<std::string, models::RevolvingWingModel>> built = BuildModels(baseline);
  if (!built.ok()) return built.status();
  std::vector<CandidateConfiguration> out;
  for (std::size_t i = 0; i < baseline.runs.size(); ++i) {
    const campaign::PlannedRun& run = baseline.runs[i];
    if (run.kind != "wing") continue;
    auto it = built->find(run.wing);
    if (it == built->end()) {
      return NotFoundError(
          fmt::format("{}{}: no geometry for wing '{}'", run.where, run.what, run.wing));
    }
    Result<CandidateConfiguration> c =
        Predict(it->second, run, static_cast<int>(i), run.beta_deg, options);
    if (!c.ok()) return c.status();
    out.push_back(std::move(*c));
  }
  if (out.size() < 3) {
    return InvalidArgumentError(fmt::format(
        "{}: {} wing runs; the lift/drag fit needs at least 3", baseline.source, out.size()));
  }
  return out;
}

Result<std::vector<CandidateConfiguration>> CandidateConfigurations(
    const campaign::Plan& baseline, const ExperimentOptions& options) {
  SAMARA_RETURN_IF_ERROR(CheckOptions(options));
  const double lo = options.pitch_min_deg, hi = options.pitch_max_deg;
  const double step = options.pitch_step_deg;
  if (!std::isfinite(lo) || !std::isfinite(hi) || !std::isfinite(step) || lo < 0.0 || hi >= 90.0 ||
      hi < lo || !(step > 0.0)) {
    return OutOfRangeError(fmt::format(
        "pitch grid {}°..{}° by {}°: needs 0 ≤ min ≤ max < 90 and a positive step", lo, hi, step));
  }
  const int count = static_cast<int>(std::floor((hi - lo) / step + 1e-9)) + 1;
  if (count > 1000) {
    return OutOfRangeError(fmt::format("pitch grid of {} pitches: too fine", count));
  }
  Result<std::map<std::string, models::RevolvingWingModel>> built = BuildModels(baseline);
  if (!built.ok()) return built.status();
  std::vector<CandidateConfiguration> out;
  std::set<std::string> seen;
  for (std::size_t i = 0; i < baseline.runs.size(); ++i) {
    const campaign::PlannedRun& run = baseline.runs[i];
    if (run.kind != "wing" || !seen.insert(run.wing).second) continue;
    auto it = built->find(run.wing);
    if (it == built->end()) {
      return NotFoundError(
          fmt::format("{}{}: no geometry for wing '{}'", run.where, run.what, run.wing));
    }
    for (int j = 0; j < count; ++j) {
      // Rounded to 1e-9° so that a grid of 2.5° writes 22.5, not 22.500000000000004.
      const double beta = std::round((lo + j * step) * 1e9) / 1e9;
      Result<CandidateConfiguration> c =
          Predict(it->second, run, static_cast<int>(i), beta, options);
      if (!c.ok()) return c.status();
      out.push_back(std::move(*c));
    }
  }
  if (out.size() < 3) {
    return InvalidArgumentError(fmt::format("{}: {} candidate configurations; the lift/drag fit "
                                            "needs at least 3",
                                            baseline.source, out.size()));
  }
  return out;
}

PredictedDesign PredictDesign(const std::vector<CandidateConfiguration>& candidates,
                              const std::vector<int>& chosen) {
  PredictedDesign d;
  d.chosen = chosen;
  double mean_t = 0.0, mean_q = 0.0;
  for (int i : chosen) {
    mean_t += candidates[i].C_T;
    mean_q += candidates[i].C_Q;
    d.duration_s += candidates[i].duration_s;
  }
  const double n = static_cast<double>(chosen.size());
  d.se.fill(std::numeric_limits<double>::quiet_NaN());
  d.covariance.setConstant(std::numeric_limits<double>::quiet_NaN());
  d.log_det_information = kNegInf;
  // Eq. 21 needs more residuals (2n) than parameters (4), as the fit does.
  if (chosen.size() < 3 || !(mean_t > 0.0) || !(mean_q > 0.0)) return d;
  // Eq. 21's normalization by the design's own means (Ĉ ≈ C at the prior).
  const double a = n / mean_t, b = n / mean_q;
  Eigen::Matrix4d jtj = Eigen::Matrix4d::Zero(), meat = Eigen::Matrix4d::Zero();
  for (int i : chosen) {
    const CandidateConfiguration& c = candidates[i];
    const Eigen::Matrix4d tt = c.dC_T * c.dC_T.transpose(), qq = c.dC_Q * c.dC_Q.transpose();
    jtj += a * a * tt + b * b * qq;
    meat += std::pow(a * a * c.C_T_se, 2) * tt + std::pow(b * b * c.C_Q_se, 2) * qq;
  }
  // log det Cov⁻¹ = 2 log det A − log det B.
  const double log_det_a = LogDet(jtj), log_det_b = LogDet(meat);
  if (!std::isfinite(log_det_a) || !std::isfinite(log_det_b)) return d;
  // A singular normal matrix (after scaling) is a design that does not see θ.
  const Eigen::Vector4d scale = jtj.diagonal().cwiseSqrt().cwiseInverse();
  const Eigen::Matrix4d equilibrated = scale.asDiagonal() * jtj * scale.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> eig(equilibrated);
  if (!(eig.eigenvalues()(0) > 1e-12 * eig.eigenvalues()(3))) return d;
  const Eigen::Matrix4d inv = jtj.inverse();
  d.covariance = inv * meat * inv;
  for (int j = 0; j < 4; ++j) d.se[j] = std::sqrt(d.covariance(j, j));
  d.log_det_information = 2.0 * log_det_a - log_det_b;
  return d;
}

Result<PredictedDesign> SelectDOptimal(const std::vector<CandidateConfiguration>& candidates,
                                       int k) {
  const int m = static_cast<int>(candidates.size());
  if (k < 3) {
    return InvalidArgumentError(
        fmt::format("{} configurations: the lift/drag fit needs at least 3", k));
  }
  if (k > m) {
    return InvalidArgumentError(
        fmt::format("{} configurations asked for, {} candidates available", k, m));
  }
  // Greedy on the weighted information, regularized by a trace-scaled ridge
  // so that the first three choices (a rank-deficient information) rank.
  Eigen::Matrix4d total = Eigen::Matrix4d::Zero();
  for (const auto& c : candidates) total += Information(c);
  const Eigen::Matrix4d ridge = 1e-9 * total.diagonal().asDiagonal();
  Eigen::Matrix4d info = ridge;
  std::vector<int> chosen;
  std::vector<bool> in(m, false);
  while (static_cast<int>(chosen.size()) < k) {
    int best = -1;
    double best_value = kNegInf;
    for (int i = 0; i < m; ++i) {
      if (in[i]) continue;
      const double v = LogDet(info + Information(candidates[i]));
      if (v > best_value) best = i, best_value = v;
    }
    if (best < 0) best = static_cast<int>(std::find(in.begin(), in.end(), false) - in.begin());
    in[best] = true;
    chosen.push_back(best);
    info += Information(candidates[best]);
  }
  // Fedorov exchange on the sandwich criterion: the best improving swap of
  // a chosen configuration for an unchosen one, until none improves by more
  // than a relative 1e-12 (log det is bounded, so this ends).
  PredictedDesign current = PredictDesign(candidates, chosen);
  for (int pass = 0; pass < 1000; ++pass) {
    int swap_out = -1, swap_in = -1;
    double best_value = current.log_det_information;
    for (int p = 0; p < k; ++p) {
      for (int i = 0; i < m; ++i) {
        if (in[i]) continue;
        std::vector<int> trial = chosen;
        trial[p] = i;
        const double v = PredictDesign(candidates, trial).log_det_information;
        if (v > best_value + 1e-12 * std::max(1.0, std::abs(best_value))) {
          best_value = v, swap_out = p, swap_in = i;
        }
      }
    }
    if (swap_out < 0) break;
    in[chosen[swap_out]] = false;
    in[swap_in] = true;
    chosen[swap_out] = swap_in;
    current = PredictDesign(candidates, chosen);
  }
  // Plan order: by wing (one wing change each), then pitch.
  std::sort(chosen.begin(), chosen.end());
  PredictedDesign out = PredictDesign(candidates, chosen);
  if (!std::isfinite(out.log_det_information)) {
    return FailedPreconditionError(fmt::format(
        "no {} of the {} candidate configurations identify the lift/drag set at the prior", k, m));
  }
  return out;
}

Result<PredictedDesign> SmallestDesignReaching(
    const std::vector<CandidateConfiguration>& candidates, const std::array<double, 4>& target_se) {
  const int m = static_cast<int>(candidates.size());
  for (int k = 3; k <= m; ++k) {
    Result<PredictedDesign> d = SelectDOptimal(candidates, k);
    if (!d.ok()) continue;
    bool reached = true;
    for (int j = 0; j < 4; ++j) reached = reached && d->se[j] <= target_se[j];
    if (reached) return d;
  }
  return NotFoundError(fmt::format(
      "even all {} candidate configurations do not reach the target standard errors", m));
}

std::string ExperimentPlanToml(const campaign::Plan& baseline,
                               const std::vector<CandidateConfiguration>& candidates,
                               const PredictedDesign& design, const std::string& name,
                               const std::string& description) {
  // TOML basic strings: escape what needs it.
  const auto quote = [](const std::string& s) {
    std::string q = "\"";
    for (char ch : s) {
      if (ch == '"' || ch == '\\') q += '\\';
      if (static_cast<unsigned char>(ch) < 0x20) continue;
      q += ch;
    }
    return q + "\"";
  };
  const auto list = [](const std::vector<double>& v) {
    std::string s = "[";
    for (std::size_t i = 0; i < v.size(); ++i) s += fmt::format("{}{}", i ? ", " : "", v[i]);
    return s + "]";
  };
  std::string out = fmt::format(
      "# A D-optimal wing campaign for the lift/drag set (written by `samara experiment`):\n"
      "# {} configurations chosen from the candidates of {} to minimize\n"
      "# the predicted variance of C_L0, C_L1, C_D0, C_D1; each flies the schedule the\n"
      "# baseline gives its wing.\n\n[campaign]\nname = {}\ndescription = {}\n\n",
      design.chosen.size(),
      std::filesystem::path(baseline.source).filename().string(), quote(name), quote(description));
  const campaign::PlannedRun& first = baseline.runs[candidates[design.chosen.front()].schedule_run];
  const campaign::SettleSpec& st = first.settle;
  out += fmt::format(
      "[settle]\nmode = {}\ntimeout_s = {}\nrate_tolerance_rad_per_s = {}\n"
      "rate_tolerance_fraction = {}\nload_window_s = {}\nload_drift_fraction = {}\n"
      "load_drift_sigmas = {}\n\n",
      st.detect ? "\"detect\"" : "\"fixed\"", st.timeout_s, st.rate_tolerance_rad_per_s,
      st.rate_tolerance_fraction, st.load_window_s, st.load_drift_fraction, st.load_drift_sigmas);
  std::set<std::string> wings;
  for (int i : design.chosen) wings.insert(candidates[i].wing);
  for (const std::string& w : wings) {
    const campaign::WingStations* g = baseline.Wing(w);
    if (g == nullptr) continue;
    out += fmt::format("[geometry.{}]\nr_m = {}\nchord_m = {}\n\n", w, list(g->r_m),
                       list(g->chord_m));
  }
  for (int i : design.chosen) {
    const CandidateConfiguration& c = candidates[i];
    const campaign::PlannedRun& run = baseline.runs[c.schedule_run];
    out += fmt::format(
        "[[configs]]\nkind = \"wing\"\nconfig = {}\nwing = {}\nbeta_deg = {}\nrest_s = {}\n"
        "end_rest_s = {}\nrepeats = {}\n",
        quote(fmt::format("{}_b{}", c.wing, c.beta_deg)), quote(c.wing), c.beta_deg, run.rest_s,
        run.end_rest_s, run.repeats);
    for (const campaign::PlanStep& s : run.steps) {
      out += fmt::format("[[configs.steps]]\nrate_rad_per_s = {}\nsettle_s = {}\nmeasure_s = {}\n",
                         s.rate_rad_per_s, s.settle_s, s.measure_s);
    }
    out += "\n";
  }
  return out;
}

}  // namespace samara::design
