#include "lib/sysid/lift_drag_fit.h"
#include "lib/sysid/solver_options.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <set>

#include <ceres/ceres.h>
#include <fmt/format.h>
#include <nlopt.hpp>

namespace samara::sysid {
namespace {

using models::LiftDragCoefficients;
using models::RevolvingWingModel;

// Generic bounds of flat-wing LEV coefficients; wide enough that no
// plausible answer sits on them, narrow enough to keep the inner root solve
// meaningful (C_D ≥ 0 makes g(π/2) < 0, so every lifting element has a root).
constexpr std::array<double, 4> kLower = {-1.0, 0.05, 0.0, 0.0};
constexpr std::array<double, 4> kUpper = {1.5, 5.0, 2.0, 6.0};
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

  template <typename T>
  bool operator()(const T* theta, T* residual) const {
    const LiftDragCoefficients<T> k{theta[0], theta[1], theta[2], theta[3]};
    const models::WingCoefficients<T> c = model->Coefficients(k, pitch_rad, rho);
    residual[0] = (c.C_T - C_T) * inv_mean_T;
    residual[1] = (c.C_Q - C_Q) * inv_mean_Q;
    return true;
  }
};

double Objective(const Problem& p, const LiftDragCoefficients<double>& k,
                 const std::vector<const RevolvingWingModel*>& models) {
  double sum = 0.0;
  for (size_t i = 0; i < p.pitch.size(); ++i) {
    const models::WingCoefficients<double> c = models[i]->Coefficients(k, p.pitch[i], p.rho);
    const double a = (c.C_T - p.C_T[i]) * p.inv_mean_T, b = (c.C_Q - p.C_Q[i]) * p.inv_mean_Q;
    sum += a * a + b * b;
  }
  return std::isfinite(sum) ? sum : std::numeric_limits<double>::infinity();
}

struct Solution {
  std::array<double, 4> theta{};
  double objective = std::numeric_limits<double>::infinity();
  bool converged = false;
  int evaluations = 0;
};

Solution SolveCeres(const Problem& p, const std::array<double, 4>& start) {
  Solution s;
  s.theta = start;
  ceres::Problem problem;
  for (size_t i = 0; i < p.pitch.size(); ++i) {
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<LiftDragResidual, 2, 4>(new LiftDragResidual{
            p.model[i], p.pitch[i], p.C_T[i], p.C_Q[i], p.inv_mean_T, p.inv_mean_Q, p.rho}),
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
  s.objective = 2.0 * summary.final_cost;
  s.evaluations = summary.num_residual_evaluations;
  return s;
}

Solution SolveNelderMead(const Problem& p, const std::array<double, 4>& start) {
  Solution s;
  nlopt::opt opt(nlopt::LN_NELDERMEAD, 4);
  opt.set_lower_bounds(std::vector<double>(kLower.begin(), kLower.end()));
  opt.set_upper_bounds(std::vector<double>(kUpper.begin(), kUpper.end()));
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
  } catch (const std::exception&) {
    s.converged = false;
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

// Best of kStarts runs of `method` from the grid's best points.
Solution SolveFromStarts(const Problem& p, const std::vector<std::array<double, 4>>& starts,
                         LiftDragMethod method, int* converged_starts) {
  Solution best;
  *converged_starts = 0;
  for (const auto& start : starts) {
    Solution s = method == LiftDragMethod::kCeres ? SolveCeres(p, start) : SolveNelderMead(p, start);
    if (s.converged) ++*converged_starts;
    if (std::isfinite(s.objective) && (s.objective < best.objective)) best = s;
  }
  return best;
}

}  // namespace

Result<double> LiftDragObjective(const std::vector<WingConfiguration>& configs,
                                 const std::vector<models::WingGeometry>& geometries,
                                 const models::LiftDragCoefficients<double>& coeffs,
                                 double rho_kg_per_m3) {
  LiftDragFitOptions options;
  options.rho_kg_per_m3 = rho_kg_per_m3;
  // Shares the validation and normalization of the fit.
  std::map<std::string, RevolvingWingModel> by_wing;
  for (const auto& g : geometries) {
    Result<RevolvingWingModel> m = RevolvingWingModel::Create(g);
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
  std::map<std::string, RevolvingWingModel> full, coarse;
  for (const auto& g : geometries) {
    if (full.count(g.name())) {
      return InvalidArgumentError(fmt::format("wing '{}' has two geometries", g.name()));
    }
    Result<RevolvingWingModel> m = RevolvingWingModel::Create(g, options.nodes_per_panel);
    if (!m.ok()) return m.status();
    Result<RevolvingWingModel> mc = RevolvingWingModel::Create(
        g, std::min(kGridNodesPerPanel, m->nodes_per_panel()));
    if (!mc.ok()) return mc.status();
    full.emplace(g.name(), std::move(m).value());
    coarse.emplace(g.name(), std::move(mc).value());
  }
  Problem p;
  std::vector<const RevolvingWingModel*> coarse_model;
  double sum_t = 0.0, sum_q = 0.0;
  for (int i = 0; i < n; ++i) {
    const WingConfiguration& c = configs[i];
    if (!std::isfinite(c.pitch_rad) || !std::isfinite(c.C_T) || !std::isfinite(c.C_Q)) {
      return InvalidArgumentError(fmt::format("config '{}': value is not finite", c.config));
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
  }
  if (!(sum_t > 0.0) || !(sum_q > 0.0)) {
    return OutOfRangeError(fmt::format(
        "mean C_T ({:.6g}) and mean C_Q ({:.6g}) must be positive to normalize Eq. 21",
        sum_t / n, sum_q / n));
  }
  p.inv_mean_T = n / sum_t;
  p.inv_mean_Q = n / sum_q;
  p.rho = options.rho_kg_per_m3;

  // Coarse grid on the cheap quadrature; keep the best few distinct points.
  std::vector<std::pair<double, std::array<double, 4>>> grid;
  for (double a : kGridCL0)
    for (double b : kGridCL1)
      for (double c : kGridCD0)
        for (double d : kGridCD1) {
          grid.push_back({Objective(p, {a, b, c, d}, coarse_model), {a, b, c, d}});
        }
  std::partial_sort(grid.begin(), grid.begin() + kStarts, grid.end(),
                    [](const auto& x, const auto& y) { return x.first < y.first; });
  std::vector<std::array<double, 4>> starts;
  for (int i = 0; i < kStarts; ++i) starts.push_back(grid[i].second);
  const std::string grid_text =
      fmt::format("from a {}x{}x{}x{} coarse grid, best of {} starts", kGridCL0.size(),
                  kGridCL1.size(), kGridCD0.size(), kGridCD1.size(), kStarts);

  int converged = 0;
  const Solution best = SolveFromStarts(p, starts, options.method, &converged);
  if (!std::isfinite(best.objective) || converged == 0) {
    return InternalError(fmt::format("lift/drag identification did not converge from any of {} starts ({})",
                                     kStarts, MethodName(options.method)));
  }

  LiftDragFit fit;
  fit.n = n;
  fit.rho_kg_per_m3 = p.rho;
  fit.mean_C_T = sum_t / n;
  fit.mean_C_Q = sum_q / n;
  fit.objective = Objective(p, {best.theta[0], best.theta[1], best.theta[2], best.theta[3]}, p.model);
  fit.method = fmt::format("{} {} ({} converged)", MethodName(options.method), grid_text, converged);
  for (const auto& [name, m] : full) fit.stations_per_wing[name] = m.stations();

  // Covariance from the Jacobian at the optimum (for either method), scaled
  // by s² = objective / (2n − 4).
  {
    std::array<double, 4> theta = best.theta;
    ceres::Problem problem;
    for (int i = 0; i < n; ++i) {
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<LiftDragResidual, 2, 4>(new LiftDragResidual{
              p.model[i], p.pitch[i], p.C_T[i], p.C_Q[i], p.inv_mean_T, p.inv_mean_Q, p.rho}),
          nullptr, theta.data());
    }
    ceres::Covariance::Options copt;
    copt.algorithm_type = ceres::DENSE_SVD;
    copt.null_space_rank = -1;
    ceres::Covariance covariance(copt);
    std::vector<std::pair<const double*, const double*>> blocks = {{theta.data(), theta.data()}};
    Eigen::Matrix<double, 4, 4, Eigen::RowMajor> cov;
    if (!covariance.Compute(blocks, &problem) ||
        !covariance.GetCovarianceBlock(theta.data(), theta.data(), cov.data())) {
      return InternalError("lift/drag covariance is singular: the configurations do not determine all four coefficients");
    }
    const double s2 = fit.objective / (2 * n - 4);
    fit.covariance = s2 * cov;
  }
  fit.C_L0 = {best.theta[0], std::sqrt(fit.covariance(0, 0))};
  fit.C_L1 = {best.theta[1], std::sqrt(fit.covariance(1, 1))};
  fit.C_D0 = {best.theta[2], std::sqrt(fit.covariance(2, 2))};
  fit.C_D1 = {best.theta[3], std::sqrt(fit.covariance(3, 3))};

  const LiftDragCoefficients<double> k = fit.coefficients();
  std::vector<double> normalized;
  double sst = 0.0, ssq = 0.0;
  for (int i = 0; i < n; ++i) {
    const models::WingCoefficients<double> c = p.model[i]->Coefficients(k, p.pitch[i], p.rho);
    ConfigurationPrediction pr;
    pr.config = configs[i].config;
    pr.wing = configs[i].wing;
    pr.pitch_rad = p.pitch[i];
    pr.C_T = p.C_T[i];
    pr.C_Q = p.C_Q[i];
    pr.C_T_pred = c.C_T;
    pr.C_Q_pred = c.C_Q;
    pr.C_T_residual = p.C_T[i] - c.C_T;
    pr.C_Q_residual = p.C_Q[i] - c.C_Q;
    sst += pr.C_T_residual * pr.C_T_residual;
    ssq += pr.C_Q_residual * pr.C_Q_residual;
    normalized.push_back(pr.C_T_residual * p.inv_mean_T);
    normalized.push_back(pr.C_Q_residual * p.inv_mean_Q);
    fit.configs.push_back(std::move(pr));
  }
  fit.rmse_C_T = std::sqrt(sst / n);
  fit.rmse_C_Q = std::sqrt(ssq / n);
  std::set<int> outliers;
  for (int j : SummarizeResiduals(normalized, 4).outliers) outliers.insert(j / 2);
  fit.outlier_configs.assign(outliers.begin(), outliers.end());

  if (options.cross_check) {
    const LiftDragMethod other = options.method == LiftDragMethod::kCeres
                                     ? LiftDragMethod::kNelderMead
                                     : LiftDragMethod::kCeres;
    int other_converged = 0;
    const Solution s = SolveFromStarts(p, starts, other, &other_converged);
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
