#include "lib/sysid/lift_drag_fit.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <set>

#include <ceres/ceres.h>
#include <fmt/format.h>
#include <nlopt.hpp>

#include "lib/sysid/parallel.h"
#include "lib/sysid/solver_options.h"

namespace samara::sysid {
namespace {

using models::LiftDragCoefficients;
using models::RevolvingWingModel;

// The bounds (lift_drag_fit.h) are wide enough that no plausible answer
// sits on them, narrow enough to keep the inner root solve meaningful
// (C_D ≥ 0 makes g(π/2) < 0, so every lifting element has a root).
constexpr const double* kLower = kLiftDragLower;
constexpr const double* kUpper = kLiftDragUpper;
const std::vector<std::string> kNames = {"C_L0", "C_L1", "C_D0", "C_D1"};
// The coarse start grid: generic values spanning the bounds, 4x4x3x3.
const std::vector<double> kGridCL0 = {-0.3, 0.0, 0.3, 0.6};
const std::vector<double> kGridCL1 = {0.5, 1.2, 2.0, 3.0};
const std::vector<double> kGridCD0 = {0.02, 0.1, 0.3};
const std::vector<double> kGridCD1 = {0.3, 1.0, 2.5};
constexpr int kStarts = 3;
constexpr int kGridNodesPerPanel = 4;

struct Problem {
  std::vector<const RevolvingWingModel*> model;  // per config
  std::vector<double> pitch, C_T, C_Q;
  double inv_mean_T = 0.0, inv_mean_Q = 0.0, rho = 0.0;
};

// r = ((Ĉ_T(θ) − C_T)/C̄_T, (Ĉ_Q(θ) − C_Q)/C̄_Q): the two terms of Eq. 21
// for one configuration; θ = {C_L0, C_L1, C_D0, C_D1}.
struct LiftDragResidual {
  const RevolvingWingModel* model;
  double pitch_rad, C_T, C_Q, inv_mean_T, inv_mean_Q, rho;
  // The last inflow solve. Levenberg–Marquardt evaluates a point's value,
  // then (once accepted) its Jacobian at the same θ, and its points come
  // closer and closer: the same θ reuses the solve, a new one starts each
  // station's refinement from its last root (the root itself is the same).
  mutable std::array<double, 4> last{};
  mutable std::vector<models::internal::StationSolution> solved;

  template <typename T>
  bool operator()(const T* theta, T* residual) const {
    const std::array<double, 4> value = {models::internal::Value(theta[0]),
                                         models::internal::Value(theta[1]),
                                         models::internal::Value(theta[2]),
                                         models::internal::Value(theta[3])};
    if (solved.empty() || value != last) {
      model->SolveStations({value[0], value[1], value[2], value[3]}, pitch_rad, &solved, true,
                           solved.empty() ? nullptr : &solved);
      last = value;
    }
    const LiftDragCoefficients<T> k{theta[0], theta[1], theta[2], theta[3]};
    const models::WingCoefficients<T> c = model->CoefficientsFrom(k, solved, rho);
    residual[0] = (c.C_T - C_T) * inv_mean_T;
    residual[1] = (c.C_Q - C_Q) * inv_mean_Q;
    return true;
  }
};

LiftDragResidual ResidualOf(const Problem& p, std::size_t i) {
  return {p.model[i], p.pitch[i], p.C_T[i], p.C_Q[i], p.inv_mean_T, p.inv_mean_Q, p.rho, {}, {}};
}

// Eq. 21; `approximate` ranks grid points with the scan-interpolated
// inflow angles (RevolvingWingModel::ApproximateCoefficients).
double Objective(const Problem& p, const LiftDragCoefficients<double>& k,
                 const std::vector<const RevolvingWingModel*>& models, bool approximate = false) {
  double sum = 0.0;
  for (size_t i = 0; i < p.pitch.size(); ++i) {
    const models::WingCoefficients<double> c =
        approximate ? models[i]->ApproximateCoefficients(k, p.pitch[i], p.rho)
                    : models[i]->Coefficients(k, p.pitch[i], p.rho);
    const double a = (c.C_T - p.C_T[i]) * p.inv_mean_T, b = (c.C_Q - p.C_Q[i]) * p.inv_mean_Q;
    sum += a * a + b * b;
  }
  return std::isfinite(sum) ? sum : std::numeric_limits<double>::infinity();
}

struct Solution {
  std::array<double, 4> theta{};
  double objective = std::numeric_limits<double>::infinity();
  bool converged = false;
  std::string termination;
  int evaluations = 0;
};

Solution SolveCeres(const Problem& p, const std::array<double, 4>& start) {
  Solution s;
  s.theta = start;
  ceres::Problem problem;
  for (size_t i = 0; i < p.pitch.size(); ++i) {
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<LiftDragResidual, 2, 4>(new LiftDragResidual(ResidualOf(p, i))),
        nullptr, s.theta.data());
  }
  for (int j = 0; j < 4; ++j) {
    problem.SetParameterLowerBound(s.theta.data(), j, kLower[j]);
    problem.SetParameterUpperBound(s.theta.data(), j, kUpper[j]);
  }
  const ceres::Solver::Options options = internal::TightDenseSolverOptions(100);
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  s.converged = summary.IsSolutionUsable() && summary.termination_type == ceres::CONVERGENCE;
  s.termination = summary.message;
  s.objective = 2.0 * summary.final_cost;
  s.evaluations = summary.num_residual_evaluations;
  return s;
}

Solution SolveNelderMead(const Problem& p, const std::array<double, 4>& start) {
  Solution s;
  nlopt::opt opt(nlopt::LN_NELDERMEAD, 4);
  opt.set_lower_bounds(std::vector<double>(kLower, kLower + 4));
  opt.set_upper_bounds(std::vector<double>(kUpper, kUpper + 4));
  struct Data {
    const Problem* p;
    int evaluations;
  } data{&p, 0};
  opt.set_min_objective(
      [](unsigned n, const double* x, double* grad, void* d) {
        auto* data = static_cast<Data*>(d);
        ++data->evaluations;
        return Objective(*data->p, {x[0], x[1], x[2], x[3]}, data->p->model);
      },
      &data);
  opt.set_xtol_rel(1e-10);
  opt.set_ftol_rel(1e-14);
  opt.set_maxeval(20000);
  // Initial simplex steps of a fifth of each range: the scale of the grid.
  opt.set_initial_step({0.2, 0.3, 0.05, 0.3});
  std::vector<double> x(start.begin(), start.end());
  double f = 0.0;
  try {
    const nlopt::result r = opt.optimize(x, f);
    s.converged = r > 0 && r != nlopt::MAXEVAL_REACHED;
    s.termination = r == nlopt::MAXEVAL_REACHED ? "20000 evaluations without convergence"
                                                : fmt::format("NLopt result {}", static_cast<int>(r));
  } catch (const std::exception& e) {
    s.converged = false;
    s.termination = e.what();
    f = std::numeric_limits<double>::infinity();
  }
  std::copy(x.begin(), x.end(), s.theta.begin());
  s.objective = f;
  s.evaluations = data.evaluations;
  return s;
}

const char* MethodName(LiftDragMethod m) {
  return m == LiftDragMethod::kCeres ? "Ceres Levenberg-Marquardt (bounded, implicit-function "
                                       "derivatives through the inflow solve)"
                                     : "NLopt Nelder-Mead (bounded)";
}

// Best of the runs of `method` from the grid's best points, the starts
// solved concurrently (the best is chosen in start order, so the answer
// does not depend on the thread count).
Solution SolveFromStarts(const Problem& p, const std::vector<std::array<double, 4>>& starts,
                         LiftDragMethod method, int threads, int* converged_starts) {
  std::vector<Solution> solutions(starts.size());
  internal::ParallelFor(static_cast<int>(starts.size()), threads, [&](int i) {
    solutions[i] =
        method == LiftDragMethod::kCeres ? SolveCeres(p, starts[i]) : SolveNelderMead(p, starts[i]);
  });
  Solution best;
  *converged_starts = 0;
  for (const Solution& s : solutions) {
    if (s.converged) ++*converged_starts;
    const bool better = s.converged > best.converged ||
                        (s.converged == best.converged && s.objective < best.objective);
    if (std::isfinite(s.objective) && better) best = s;
  }
  if (!std::isfinite(best.objective) && !solutions.empty()) best = solutions.front();
  return best;
}

// ∂r/∂θ (2n × 4, rows C_T then C_Q of each config) at θ, by the
// implicit-function derivatives of the model.
Eigen::MatrixXd Jacobian(const Problem& p, const std::array<double, 4>& theta) {
  using J = ceres::Jet<double, 4>;
  const J t[4] = {J(theta[0], 0), J(theta[1], 1), J(theta[2], 2), J(theta[3], 3)};
  Eigen::MatrixXd jac(2 * p.pitch.size(), 4);
  for (std::size_t i = 0; i < p.pitch.size(); ++i) {
    J r[2];
    ResidualOf(p, i)(t, r);
    for (int j = 0; j < 4; ++j) {
      jac(2 * i, j) = r[0].v[j];
      jac(2 * i + 1, j) = r[1].v[j];
    }
  }
  return jac;
}

}  // namespace

Result<double> LiftDragObjective(const std::vector<WingConfiguration>& configs,
                                 const std::vector<models::WingGeometry>& geometries,
                                 const models::LiftDragCoefficients<double>& coeffs,
                                 double rho_kg_per_m3) {
  // Shares the validation and normalization of the fit.
  std::map<std::string, RevolvingWingModel> by_wing;
  for (const auto& g : geometries) {
    Result<RevolvingWingModel> m = RevolvingWingModel::Create(g, 0, RevolvingWingModel::ScanTables::kYes);
    if (!m.ok()) return m.status();
    by_wing.emplace(g.name(), std::move(m).value());
  }
  Problem p;
  double sum_t = 0.0, sum_q = 0.0;
  for (const auto& c : configs) {
    auto it = by_wing.find(c.wing);
    if (it == by_wing.end()) {
      return NotFoundError(fmt::format("config '{}': no geometry for wing '{}'", c.config, c.wing));
    }
    p.model.push_back(&it->second);
    p.pitch.push_back(c.pitch_rad);
    p.C_T.push_back(c.C_T);
    p.C_Q.push_back(c.C_Q);
    sum_t += c.C_T;
    sum_q += c.C_Q;
  }
  if (configs.empty() || !(sum_t > 0.0) || !(sum_q > 0.0)) {
    return OutOfRangeError("mean C_T and C_Q must be positive");
  }
  p.inv_mean_T = configs.size() / sum_t;
  p.inv_mean_Q = configs.size() / sum_q;
  p.rho = rho_kg_per_m3;
  return Objective(p, coeffs, p.model);
}

Result<LiftDragFit> FitLiftDragCoefficients(const std::vector<WingConfiguration>& configs,
                                            const std::vector<models::WingGeometry>& geometries,
                                            const LiftDragFitOptions& options) {
  const int n = static_cast<int>(configs.size());
  if (!std::isfinite(options.rho_kg_per_m3) || options.rho_kg_per_m3 <= 0.0) {
    return OutOfRangeError(fmt::format("air density must be positive, got {}", options.rho_kg_per_m3));
  }
  if (2 * n <= 4) {
    return InvalidArgumentError(fmt::format(
        "too few configurations for 4 lift/drag coefficients: {} (need at least 3)", n));
  }
  // The quadratures (each geometry's converged node count) concurrently.
  std::set<std::string> names;
  for (const auto& g : geometries) {
    if (!names.insert(g.name()).second) {
      return InvalidArgumentError(fmt::format("wing '{}' has two geometries", g.name()));
    }
  }
  std::vector<std::optional<Result<RevolvingWingModel>>> built_full(geometries.size()),
      built_coarse(geometries.size());
  internal::ParallelFor(static_cast<int>(geometries.size()), options.threads, [&](int w) {
    constexpr auto kTables = RevolvingWingModel::ScanTables::kYes;
    built_full[w] = RevolvingWingModel::Create(geometries[w], options.nodes_per_panel, kTables);
    if (built_full[w]->ok()) {
      built_coarse[w] = RevolvingWingModel::Create(
          geometries[w], std::min(kGridNodesPerPanel, (*built_full[w])->nodes_per_panel()), kTables);
    }
  });
  std::map<std::string, RevolvingWingModel> full, coarse;
  for (std::size_t w = 0; w < geometries.size(); ++w) {
    if (!built_full[w]->ok()) return built_full[w]->status();
    if (!built_coarse[w]->ok()) return built_coarse[w]->status();
    full.emplace(geometries[w].name(), std::move(*built_full[w]).value());
    coarse.emplace(geometries[w].name(), std::move(*built_coarse[w]).value());
  }
  Problem p;
  std::vector<const RevolvingWingModel*> coarse_model;
  double sum_t = 0.0, sum_q = 0.0;
  int with_se = 0;
  for (int i = 0; i < n; ++i) {
    const WingConfiguration& c = configs[i];
    if (!std::isfinite(c.pitch_rad) || !std::isfinite(c.C_T) || !std::isfinite(c.C_Q) ||
        (c.C_T_se && !std::isfinite(*c.C_T_se)) || (c.C_Q_se && !std::isfinite(*c.C_Q_se))) {
      return InvalidArgumentError(fmt::format("config '{}': value is not finite", c.config));
    }
    if ((c.C_T_se && *c.C_T_se < 0.0) || (c.C_Q_se && *c.C_Q_se < 0.0)) {
      return OutOfRangeError(fmt::format("config '{}': negative standard error", c.config));
    }
    if (std::abs(c.pitch_rad) >= std::numbers::pi / 2.0) {
      return OutOfRangeError(fmt::format("config '{}': pitch {} rad is not within ±90°", c.config,
                                         c.pitch_rad));
    }
    auto it = full.find(c.wing);
    if (it == full.end()) {
      return NotFoundError(fmt::format("config '{}': no geometry for wing '{}'", c.config, c.wing));
    }
    p.model.push_back(&it->second);
    coarse_model.push_back(&coarse.at(c.wing));
    p.pitch.push_back(c.pitch_rad);
    p.C_T.push_back(c.C_T);
    p.C_Q.push_back(c.C_Q);
    sum_t += c.C_T;
    sum_q += c.C_Q;
    with_se += c.C_T_se && c.C_Q_se && *c.C_T_se > 0.0 && *c.C_Q_se > 0.0;
  }
  if (!(sum_t > 0.0) || !(sum_q > 0.0)) {
    return OutOfRangeError(fmt::format(
        "mean C_T ({:.6g}) and mean C_Q ({:.6g}) must be positive to normalize Eq. 21",
        sum_t / n, sum_q / n));
  }
  p.inv_mean_T = n / sum_t;
  p.inv_mean_Q = n / sum_q;
  p.rho = options.rho_kg_per_m3;

  // Coarse grid on the cheap quadrature and the interpolated inflow angles;
  // keep the best few points.
  std::vector<std::array<double, 4>> points;
  for (double a : kGridCL0)
    for (double b : kGridCL1)
      for (double c : kGridCD0)
        for (double d : kGridCD1) points.push_back({a, b, c, d});
  std::vector<std::pair<double, std::array<double, 4>>> grid(points.size());
  internal::ParallelFor(static_cast<int>(points.size()), options.threads, [&](int g) {
    const auto& x = points[g];
    grid[g] = {Objective(p, {x[0], x[1], x[2], x[3]}, coarse_model, /*approximate=*/true), x};
  });
  std::stable_sort(grid.begin(), grid.end(),
                   [](const auto& x, const auto& y) { return x.first < y.first; });
  std::vector<std::array<double, 4>> starts;
  for (int i = 0; i < kStarts; ++i) starts.push_back(grid[i].second);
  const std::string grid_text =
      fmt::format("from a {}x{}x{}x{} coarse grid, best of {} starts", kGridCL0.size(),
                  kGridCL1.size(), kGridCD0.size(), kGridCD1.size(), kStarts);

  int converged = 0;
  const Solution best = SolveFromStarts(p, starts, options.method, options.threads, &converged);

  LiftDragFit fit;
  fit.n = n;
  fit.rho_kg_per_m3 = p.rho;
  fit.mean_C_T = sum_t / n;
  fit.mean_C_Q = sum_q / n;
  fit.objective = Objective(p, {best.theta[0], best.theta[1], best.theta[2], best.theta[3]}, p.model);
  fit.method = fmt::format("{} {} ({} converged)", MethodName(options.method), grid_text, converged);
  for (const auto& [name, m] : full) fit.stations_per_wing[name] = m.stations();

  Identification& id = fit.identification;
  id.parameters = kNames;
  id.converged = converged > 0;
  id.convergence = converged > 0 ? best.termination
                                 : fmt::format("none of {} starts converged: {}", kStarts, best.termination);
  CheckBounds({best.theta.begin(), best.theta.end()}, {kLower, kLower + 4}, {kUpper, kUpper + 4}, &id);

  // Residuals (normalized, C_T then C_Q of each config) and predictions.
  const LiftDragCoefficients<double> k{best.theta[0], best.theta[1], best.theta[2], best.theta[3]};
  Eigen::VectorXd residual(2 * n);
  std::vector<double> normalized, alpha_deg, beta_deg;
  double sst = 0.0, ssq = 0.0;
  for (int i = 0; i < n; ++i) {
    const models::WingPrediction pred = p.model[i]->Predict(k, p.pitch[i], p.rho);
    ConfigurationPrediction pr;
    pr.config = configs[i].config;
    pr.wing = configs[i].wing;
    pr.pitch_rad = p.pitch[i];
    pr.C_T = p.C_T[i];
    pr.C_Q = p.C_Q[i];
    pr.C_T_pred = pred.C_T;
    pr.C_Q_pred = pred.C_Q;
    pr.C_T_residual = p.C_T[i] - pred.C_T;
    pr.C_Q_residual = p.C_Q[i] - pred.C_Q;
    sst += pr.C_T_residual * pr.C_T_residual;
    ssq += pr.C_Q_residual * pr.C_Q_residual;
    residual(2 * i) = -pr.C_T_residual * p.inv_mean_T;
    residual(2 * i + 1) = -pr.C_Q_residual * p.inv_mean_Q;
    normalized.push_back(pr.C_T_residual * p.inv_mean_T);
    normalized.push_back(pr.C_Q_residual * p.inv_mean_Q);
    beta_deg.push_back(p.pitch[i] * 180.0 / std::numbers::pi);
    for (const models::WingStation& st : pred.stations) {
      if (st.loaded) alpha_deg.push_back(st.alpha_rad * 180.0 / std::numbers::pi);
    }
    fit.configs.push_back(std::move(pr));
  }
  fit.rmse_C_T = std::sqrt(sst / n);
  fit.rmse_C_Q = std::sqrt(ssq / n);
  std::set<int> outliers;
  for (int j : SummarizeResiduals(normalized, 4).outliers) outliers.insert(j / 2);
  fit.outlier_configs.assign(outliers.begin(), outliers.end());
  fit.data_range = {RangeOf("beta_deg", "deg", beta_deg), RangeOf("alpha_deg", "deg", alpha_deg)};

  // The sandwich covariance of the Eq. 21 estimate. Residual variance per
  // series s (C_T, C_Q): ω_i = φ_s w_i, w_i = (se_i/C̄)² when every config
  // has standard errors (else 1), φ_s = mean over s of r_i² / ((1 − h_i) w_i)
  // with h the leverages, so the level comes from the residuals (model error
  // included) and the shape across configurations from the ctcq fits.
  const Eigen::MatrixXd jac = Jacobian(p, best.theta);
  AnalyzeJacobian(jac, &id);
  const bool shaped = with_se == n;
  Eigen::VectorXd shape = Eigen::VectorXd::Ones(2 * n);
  if (shaped) {
    for (int i = 0; i < n; ++i) {
      shape(2 * i) = std::pow(*configs[i].C_T_se * p.inv_mean_T, 2);
      shape(2 * i + 1) = std::pow(*configs[i].C_Q_se * p.inv_mean_Q, 2);
    }
  }
  const Eigen::VectorXd h = Leverages(jac);
  double level[2] = {0.0, 0.0};
  for (int i = 0; i < 2 * n; ++i) {
    level[i % 2] += residual(i) * residual(i) / (std::max(1.0 - h(i), 1e-6) * shape(i)) / n;
  }
  Eigen::VectorXd variance(2 * n);
  for (int i = 0; i < 2 * n; ++i) variance(i) = level[i % 2] * shape(i);
  fit.covariance = SandwichCovariance(jac, variance);
  id.covariance =
      options.covariance == LiftDragCovariance::kPooled
          ? "Gauss-Newton s^2 (J^T J)^-1 with one residual variance s^2 = Eq. 21 / (2n - 4) for "
            "both series (pooled)"
      : shaped ? "sandwich (robust) covariance of the Eq. 21 estimate: residual variance per series "
               "(C_T, C_Q) from the residuals, shaped across configurations by their C_T_se, "
               "C_Q_se from sysid ctcq"
             : "sandwich (robust) covariance of the Eq. 21 estimate: residual variance per series "
               "(C_T, C_Q) from the residuals, equal across configurations (no C_T_se, C_Q_se "
               "given)";
  if (options.covariance == LiftDragCovariance::kPooled) {
    fit.covariance = fit.objective / (2 * n - 4) * NormalMatrixPseudoInverse(jac);
  }
  const std::vector<double> se = StandardErrors(fit.covariance, &id);
  fit.C_L0 = {best.theta[0], se[0]};
  fit.C_L1 = {best.theta[1], se[1]};
  fit.C_D0 = {best.theta[2], se[2]};
  fit.C_D1 = {best.theta[3], se[3]};
  SetReason(&id);

  if (options.cross_check) {
    const LiftDragMethod other = options.method == LiftDragMethod::kCeres
                                     ? LiftDragMethod::kNelderMead
                                     : LiftDragMethod::kCeres;
    int other_converged = 0;
    const Solution s = SolveFromStarts(p, starts, other, options.threads, &other_converged);
    LiftDragCrossCheck cc;
    cc.method = other;
    cc.coefficients = {s.theta[0], s.theta[1], s.theta[2], s.theta[3]};
    cc.objective = s.objective;
    cc.description = fmt::format("{} {} ({} converged)", MethodName(other), grid_text, other_converged);
    fit.cross_check = cc;
  }
  return fit;
}

}  // namespace samara::sysid
