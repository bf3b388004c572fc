#include "lib/sysid/propeller_fit.h"
#include "lib/sysid/solver_options.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>

#include <ceres/ceres.h>
#include <fmt/format.h>
#include <nlopt.hpp>

namespace samara::sysid {
namespace {

using models::PropellerCoefficients;
using models::PropellerSpec;

// The solver works on dimensionless parameters x = (a, c2 | C3, κ_p) with
// c1 = a · 4πρr_p⁴ and c3 = C3 · ρr_p⁵, so every parameter is O(0.01–1)
// whatever the propeller's size, and the bounds and grid are generic.
struct Scales {
  double k1 = 0.0, k3 = 0.0;
  explicit Scales(const PropellerSpec& s) {
    const double r2 = s.radius_m * s.radius_m;
    k1 = 4.0 * std::numbers::pi * s.rho_kg_per_m3 * r2 * r2;
    k3 = s.rho_kg_per_m3 * r2 * r2 * s.radius_m;
  }
};

constexpr std::array<double, 4> kLower = {1e-4, 0.01, 1e-5, 0.0};
constexpr std::array<double, 4> kUpper = {10.0, 5.0, 10.0, 10.0};
const std::vector<double> kGridA = {0.003, 0.01, 0.03, 0.1};
const std::vector<double> kGridC2 = {0.2, 0.4, 0.7, 1.0};
const std::vector<double> kGridC3 = {0.01, 0.05, 0.2};
const std::vector<double> kGridKappa = {0.5, 1.25, 2.5};
constexpr int kStarts = 3;

template <typename T>
PropellerCoefficients<T> ToCoefficients(const T* x0, const T* x1, const Scales& s) {
  return {x0[0] * s.k1, x0[1], x1[0] * s.k3, x1[1]};
}

// Motor-driven point: r = ((t − t̂(u, v_s; θ))/σ_T [, (ω − ω̂)/σ_ω]) with
// t̂, ω̂ from the steady state τ_m = τ_p (exact derivatives by the IFT).
struct MotorPropellerResidual {
  models::MotorConstants motor;
  PropellerSpec spec;
  Scales scales;
  MotorPropellerPoint point;
  double inv_sigma_t, inv_sigma_w;

  template <typename T>
  bool operator()(const T* x0, const T* x1, T* r) const {
    auto state = models::SolveMotorPropeller(motor, ToCoefficients(x0, x1, scales), spec,
                                             point.u_m_V, point.v_s_m_per_s);
    if (!state.ok()) return false;
    r[0] = (point.thrust_N - state->thrust_N) * inv_sigma_t;
    if (point.omega_rad_per_s) r[1] = (*point.omega_rad_per_s - state->omega_rad_per_s) * inv_sigma_w;
    return true;
  }
};

// Measured-speed point: r = ((t − t̂(ω, v_s))/σ_T [, (τ − τ̂)/σ_τ]).
struct PropellerResidual {
  PropellerSpec spec;
  Scales scales;
  PropellerPoint point;
  double inv_sigma_t, inv_sigma_q;

  template <typename T>
  bool operator()(const T* x0, const T* x1, T* r) const {
    const PropellerCoefficients<T> k = ToCoefficients(x0, x1, scales);
    const T w(point.omega_rad_per_s), v(point.v_s_m_per_s);
    r[0] = (point.thrust_N - models::PropellerThrustN(k, w, v, spec)) * inv_sigma_t;
    if (point.torque_N_m) r[1] = (*point.torque_N_m - models::PropellerTorqueNm(k, w, v, spec)) * inv_sigma_q;
    return true;
  }
};

// One weighted problem: builds its residual blocks for Ceres, evaluates its
// objective Σ r² (∞ where the model has no steady state) for grid and NM.
struct Weighted {
  std::function<void(ceres::Problem&, double*, double*)> add;
  std::function<double(const std::array<double, 4>&)> objective;
  int residuals_per_point = 1;
  int num_points = 0;
  bool four = true;  // false: only (a, c2) are free
};

double Evaluate(const Weighted& w, const std::array<double, 4>& x) {
  const double f = w.objective(x);
  return std::isfinite(f) ? f : std::numeric_limits<double>::infinity();
}

struct Solution {
  std::array<double, 4> x{};
  double objective = std::numeric_limits<double>::infinity();
  bool converged = false;
  std::string termination;
};

Solution SolveCeres(const Weighted& w, const std::array<double, 4>& start) {
  Solution s;
  s.x = start;
  ceres::Problem problem;
  w.add(problem, s.x.data(), s.x.data() + 2);
  for (int j = 0; j < 4; ++j) {
    double* block = s.x.data() + (j < 2 ? 0 : 2);
    if (!problem.HasParameterBlock(block)) continue;
    if (!w.four && j >= 2) continue;
    problem.SetParameterLowerBound(block, j % 2, kLower[j]);
    problem.SetParameterUpperBound(block, j % 2, kUpper[j]);
  }
  if (!w.four && problem.HasParameterBlock(s.x.data() + 2)) problem.SetParameterBlockConstant(s.x.data() + 2);
  const ceres::Solver::Options options = internal::TightDenseSolverOptions(200);
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  s.converged = summary.IsSolutionUsable() && summary.termination_type == ceres::CONVERGENCE;
  s.objective = summary.IsSolutionUsable() ? 2.0 * summary.final_cost
                                           : std::numeric_limits<double>::infinity();
  s.termination = summary.message;
  return s;
}

Solution SolveNelderMead(const Weighted& w, const std::array<double, 4>& start) {
  Solution s;
  const unsigned dim = w.four ? 4 : 2;
  nlopt::opt opt(nlopt::LN_NELDERMEAD, dim);
  opt.set_lower_bounds(std::vector<double>(kLower.begin(), kLower.begin() + dim));
  opt.set_upper_bounds(std::vector<double>(kUpper.begin(), kUpper.begin() + dim));
  struct Data {
    const Weighted* w;
    std::array<double, 4> x;
  } data{&w, start};
  opt.set_min_objective(
      [](unsigned n, const double* x, double*, void* d) {
        auto* data = static_cast<Data*>(d);
        std::copy(x, x + n, data->x.begin());
        const double f = Evaluate(*data->w, data->x);
        return std::isfinite(f) ? f : 1e300;
      },
      &data);
  opt.set_xtol_rel(1e-10);
  opt.set_ftol_rel(1e-14);
  opt.set_maxeval(20000);
  std::vector<double> x(start.begin(), start.begin() + dim), step(dim);
  for (unsigned j = 0; j < dim; ++j) step[j] = 0.3 * x[j] + 1e-3;
  opt.set_initial_step(step);
  double f = std::numeric_limits<double>::infinity();
  try {
    const nlopt::result r = opt.optimize(x, f);
    s.converged = r > 0 && r != nlopt::MAXEVAL_REACHED && f < 1e300;
    s.termination = r == nlopt::MAXEVAL_REACHED ? "20000 evaluations without convergence"
                                                : fmt::format("NLopt result {}", static_cast<int>(r));
  } catch (const std::exception& e) {
    s.converged = false;
    s.termination = e.what();
  }
  s.x = start;
  std::copy(x.begin(), x.end(), s.x.begin());
  s.objective = f < 1e300 ? f : std::numeric_limits<double>::infinity();
  return s;
}

std::vector<std::array<double, 4>> GridStarts(const Weighted& w, const std::array<double, 4>& fill,
                                              std::string* text) {
  std::vector<std::pair<double, std::array<double, 4>>> grid;
  const std::vector<double> c3 = w.four ? kGridC3 : std::vector<double>{fill[2]};
  const std::vector<double> kp = w.four ? kGridKappa : std::vector<double>{fill[3]};
  for (double a : kGridA)
    for (double c2 : kGridC2)
      for (double c : c3)
        for (double k : kp) {
          const std::array<double, 4> x = {a, c2, c, k};
          grid.push_back({Evaluate(w, x), x});
        }
  std::sort(grid.begin(), grid.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
  std::vector<std::array<double, 4>> starts;
  for (const auto& [f, x] : grid) {
    if (!std::isfinite(f) || static_cast<int>(starts.size()) == kStarts) break;
    starts.push_back(x);
  }
  *text = w.four ? fmt::format("{}x{}x{}x{} coarse grid", kGridA.size(), kGridC2.size(),
                               kGridC3.size(), kGridKappa.size())
                 : fmt::format("{}x{} coarse grid", kGridA.size(), kGridC2.size());
  return starts;
}

Solution SolveFrom(const Weighted& w, const std::vector<std::array<double, 4>>& starts,
                   PropellerMethod method, int* converged) {
  Solution best;
  *converged = 0;
  for (const auto& x : starts) {
    Solution s = method == PropellerMethod::kCeres ? SolveCeres(w, x) : SolveNelderMead(w, x);
    if (s.converged) ++*converged;
    const bool better = s.converged > best.converged ||
                        (s.converged == best.converged && s.objective < best.objective);
    if (std::isfinite(s.objective) && better) best = s;
  }
  return best;
}

// ∂r/∂x of the weighted residuals at x (m × 4, or m × 2 when only a, c2
// are free), by the implicit-function derivatives of the residuals.
Eigen::MatrixXd WeightedJacobian(const Weighted& w, const std::array<double, 4>& x_opt) {
  std::array<double, 4> x = x_opt;
  ceres::Problem problem;
  w.add(problem, x.data(), x.data() + 2);
  ceres::Problem::EvaluateOptions eo;
  eo.parameter_blocks = {x.data()};
  if (w.four) eo.parameter_blocks.push_back(x.data() + 2);
  double cost = 0.0;
  ceres::CRSMatrix crs;
  problem.Evaluate(eo, &cost, nullptr, nullptr, &crs);
  Eigen::MatrixXd jac = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int row = 0; row < crs.num_rows; ++row) {
    for (int k = crs.rows[row]; k < crs.rows[row + 1]; ++k) jac(row, crs.cols[k]) = crs.values[k];
  }
  return jac;
}

// The static-thrust and static-torque coefficients, thrust = k ω² and
// shaft torque = k_tau ω² at v_s = 0: k = c1 (c2 − X0), k_tau = c3 + r_p k
// κ_p X0, X0 = ½ sqrt(a² + 4 a c2) − a/2 (Eq. 25 at S = 0), as functions of
// the dimensionless x.
template <typename T>
void StaticCoefficients(const T* x, const Scales& scales, double radius_m, T* k, T* k_tau) {
  using std::sqrt;
  const T a = x[0], c2 = x[1];
  const T x0 = 0.5 * sqrt(a * a + 4.0 * a * c2) - 0.5 * a;
  *k = a * scales.k1 * (c2 - x0);
  *k_tau = x[2] * scales.k3 + radius_m * *k * x[3] * x0;
}

// Identification of a propeller fit at its estimate: rank and conditioning
// of the weighted Jacobian, s² (JᵀJ)⁺ with s² = Σr²/(m − rank), bounds
// (in physical units), and for static-only data the combinations the data
// do pin. Returns the covariance of (c1, c2, c3, κ_p) (zero where not fitted).
Eigen::Matrix4d Identify(const Weighted& w, const std::array<double, 4>& x, double objective,
                         const Scales& scales, const PropellerSpec& spec, bool static_only,
                         bool converged, const std::string& convergence, Identification* id) {
  id->parameters = w.four ? std::vector<std::string>{"c1", "c2", "c3", "kappa_p"}
                          : std::vector<std::string>{"c1", "c2"};
  const int p = w.four ? 4 : 2;
  const Eigen::MatrixXd jac = WeightedJacobian(w, x);
  AnalyzeJacobian(jac, id);
  const int m = static_cast<int>(jac.rows());
  const double s2 = m > id->rank ? objective / (m - id->rank) : 0.0;
  const Eigen::MatrixXd cov_x = s2 * NormalMatrixPseudoInverse(jac);
  const Eigen::Vector4d d(scales.k1, 1.0, scales.k3, 1.0);
  Eigen::Matrix4d cov = Eigen::Matrix4d::Zero();
  cov.topLeftCorner(p, p) = d.head(p).asDiagonal() * cov_x * d.head(p).asDiagonal();
  id->converged = converged;
  id->convergence = convergence;
  const std::vector<double> values = {x[0] * scales.k1, x[1], x[2] * scales.k3, x[3]};
  const std::vector<double> lower = {kLower[0] * scales.k1, kLower[1], kLower[2] * scales.k3, kLower[3]};
  const std::vector<double> upper = {kUpper[0] * scales.k1, kUpper[1], kUpper[2] * scales.k3, kUpper[3]};
  CheckBounds({values.begin(), values.begin() + p}, {lower.begin(), lower.begin() + p},
              {upper.begin(), upper.begin() + p}, id);
  id->covariance = "Gauss-Newton: s^2 (J^T J)^-1 of the weighted residuals, s^2 = SSR/(m - p)";
  if (static_only && id->rank < p) {
    using J = ceres::Jet<double, 4>;
    const J xj[4] = {J(x[0], 0), J(x[1], 1), J(x[2], 2), J(x[3], 3)};
    J k, k_tau;
    StaticCoefficients(xj, scales, spec.radius_m, &k, &k_tau);
    auto delta_se = [&](const J& g) {
      const Eigen::VectorXd grad = Eigen::Map<const Eigen::Vector4d>(g.v.data()).head(p);
      return std::sqrt(std::max(0.0, grad.dot(cov_x * grad)));
    };
    id->pinned.push_back({"k", "c1 (c2 - X0)", "thrust = k omega^2 at v_s = 0", "N·s²",
                          {k.a, delta_se(k)}});
    if (w.four) {
      id->pinned.push_back({"k_tau", "c3 + r_p k kappa_p X0",
                            "shaft torque = k_tau omega^2 at v_s = 0", "N·m·s²",
                            {k_tau.a, delta_se(k_tau)}});
    }
  }
  return cov;
}

double Rms(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x * x;
  return v.empty() ? 0.0 : std::sqrt(s / v.size());
}

const char* MethodName(PropellerMethod m) {
  return m == PropellerMethod::kCeres ? "Ceres Levenberg-Marquardt (bounded)"
                                      : "NLopt Nelder-Mead (bounded)";
}

}  // namespace

Result<MotorPropellerFit> FitMotorPropeller(const std::vector<MotorPropellerPoint>& points,
                                            const models::MotorConstants& motor,
                                            const PropellerFitOptions& options) {
  SAMARA_RETURN_IF_ERROR(models::ValidatePropellerSpec(options.spec));
  SAMARA_RETURN_IF_ERROR(models::ValidateMotor(motor));
  const int n = static_cast<int>(points.size());
  if (n <= 4) {
    return InvalidArgumentError(fmt::format("too few propeller points: {} (need at least 5)", n));
  }
  int with_omega = 0;
  std::vector<double> thrust, omega;
  for (int k = 0; k < n; ++k) {
    const MotorPropellerPoint& p = points[k];
    if (!std::isfinite(p.u_m_V) || !std::isfinite(p.v_s_m_per_s) || !std::isfinite(p.thrust_N) ||
        (p.omega_rad_per_s && !std::isfinite(*p.omega_rad_per_s))) {
      return InvalidArgumentError(fmt::format("propeller point {}: value is not finite", k + 1));
    }
    if (p.u_m_V <= 0.0) {
      return OutOfRangeError(fmt::format("propeller point {}: supply voltage {} V is not positive", k + 1, p.u_m_V));
    }
    if (p.v_s_m_per_s < 0.0) {
      return OutOfRangeError(fmt::format("propeller point {}: negative free stream {} m/s", k + 1, p.v_s_m_per_s));
    }
    if (p.omega_rad_per_s && *p.omega_rad_per_s < 0.0) {
      return OutOfRangeError(fmt::format("propeller point {}: negative speed", k + 1));
    }
    thrust.push_back(p.thrust_N);
    if (p.omega_rad_per_s) {
      ++with_omega;
      omega.push_back(*p.omega_rad_per_s);
    }
  }
  if (with_omega != 0 && with_omega != n) {
    return InvalidArgumentError(fmt::format("omega is given on {} of {} points: give it on all or none", with_omega, n));
  }
  const bool use_omega = with_omega == n;
  const Scales scales(options.spec);
  auto make = [&](double sigma_t, double sigma_w) {
    Weighted w;
    w.residuals_per_point = use_omega ? 2 : 1;
    w.num_points = n;
    w.add = [&, sigma_t, sigma_w](ceres::Problem& problem, double* x0, double* x1) {
      for (const MotorPropellerPoint& p : points) {
        auto* cost = new ceres::AutoDiffCostFunction<MotorPropellerResidual, ceres::DYNAMIC, 2, 2>(
            new MotorPropellerResidual{motor, options.spec, scales, p, 1.0 / sigma_t, 1.0 / sigma_w},
            use_omega ? 2 : 1);
        problem.AddResidualBlock(cost, nullptr, x0, x1);
      }
    };
    w.objective = [&, sigma_t, sigma_w](const std::array<double, 4>& x) {
      double sum = 0.0, r[2] = {0.0, 0.0};
      for (const MotorPropellerPoint& p : points) {
        const MotorPropellerResidual f{motor, options.spec, scales, p, 1.0 / sigma_t, 1.0 / sigma_w};
        if (!f(x.data(), x.data() + 2, r)) return std::numeric_limits<double>::infinity();
        sum += r[0] * r[0] + (use_omega ? r[1] * r[1] : 0.0);
      }
      return sum;
    };
    return w;
  };
  double sigma_t = Rms(thrust), sigma_w = use_omega ? Rms(omega) : 1.0;
  if (!(sigma_t > 0.0)) return OutOfRangeError("every thrust is zero");
  std::string grid_text;
  Weighted w = make(sigma_t, sigma_w);
  const std::vector<std::array<double, 4>> starts = GridStarts(w, {}, &grid_text);
  if (starts.empty()) {
    return InternalError("no start of the propeller grid has a motor-propeller steady state at every point");
  }
  int converged = 0;
  Solution best = SolveFrom(w, starts, options.method, &converged);
  if (!std::isfinite(best.objective)) {
    return InternalError(fmt::format(
        "propeller identification found no usable estimate from any of {} starts", starts.size()));
  }
  auto residuals = [&](const std::array<double, 4>& x, std::vector<double>* rt, std::vector<double>* rw) {
    const PropellerCoefficients<double> k = ToCoefficients(x.data(), x.data() + 2, scales);
    rt->clear();
    rw->clear();
    for (const MotorPropellerPoint& p : points) {
      auto s = models::SolveMotorPropeller(motor, k, options.spec, p.u_m_V, p.v_s_m_per_s);
      if (!s.ok()) return s.status();
      rt->push_back(p.thrust_N - s->thrust_N);
      if (use_omega) rw->push_back(*p.omega_rad_per_s - s->omega_rad_per_s);
    }
    return Status::Ok();
  };
  std::vector<double> rt, rw;
  SAMARA_RETURN_IF_ERROR(residuals(best.x, &rt, &rw));
  std::string weighting = "thrust residuals";
  if (use_omega) {
    // Second pass: each series weighted by its own residual RMS.
    sigma_t = std::max(Rms(rt), 1e-12 * sigma_t);
    sigma_w = std::max(Rms(rw), 1e-12 * sigma_w);
    w = make(sigma_t, sigma_w);
    int again = 0;
    const Solution second = SolveFrom(w, {best.x}, options.method, &again);
    if (std::isfinite(second.objective) && residuals(second.x, &rt, &rw).ok()) {
      best = second;
      converged = converged > 0 && again > 0 ? converged : 0;
    } else {
      converged = 0;
      best.termination = "the reweighted pass failed: " + second.termination;
      SAMARA_RETURN_IF_ERROR(residuals(best.x, &rt, &rw));
    }
    weighting = "thrust/sigma_T and omega/sigma_omega residuals, sigmas from a first pass";
  }
  MotorPropellerFit fit;
  bool static_only = true;
  std::vector<double> u_m, v_s, omega_seen;
  for (const MotorPropellerPoint& p : points) {
    static_only &= p.v_s_m_per_s == 0.0;
    u_m.push_back(p.u_m_V);
    v_s.push_back(p.v_s_m_per_s);
  }
  fit.covariance = Identify(w, best.x, best.objective, scales, options.spec, static_only,
                            converged > 0, best.termination, &fit.identification);
  const PropellerCoefficients<double> k = ToCoefficients(best.x.data(), best.x.data() + 2, scales);
  const std::vector<double> se = StandardErrors(fit.covariance, &fit.identification);
  fit.c1 = {k.c1, se[0]};
  fit.c2 = {k.c2, se[1]};
  fit.c3 = {k.c3, se[2]};
  fit.kappa_p = {k.kappa_p, se[3]};
  SetReason(&fit.identification);
  // ω over the data: measured when given, else the model's steady state.
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (use_omega) {
      omega_seen.push_back(*points[i].omega_rad_per_s);
    } else {
      auto st = models::SolveMotorPropeller(motor, k, options.spec, points[i].u_m_V, points[i].v_s_m_per_s);
      if (st.ok()) omega_seen.push_back(st->omega_rad_per_s);
    }
  }
  fit.data_range = {RangeOf("u_m", "V", u_m), RangeOf("v_s", "m/s", v_s),
                    RangeOf("omega", "rad/s", omega_seen), RangeOf("thrust", "N", thrust)};
  fit.thrust = SummarizeResiduals(rt, 4);
  if (use_omega) fit.omega = SummarizeResiduals(rw, 4);
  fit.thrust_sigma_N = use_omega ? sigma_t : 0.0;
  fit.omega_sigma_rad_per_s = use_omega ? sigma_w : 0.0;
  fit.objective = best.objective;
  fit.spec = options.spec;
  fit.motor = motor;
  fit.n = n;
  fit.method = fmt::format("{} on {} through the motor steady state, from a {}, best of {} starts ({} converged)",
                           MethodName(options.method), weighting, grid_text, starts.size(), converged);
  return fit;
}

Result<PropellerFit> FitPropeller(const std::vector<PropellerPoint>& points,
                                  const PropellerFitOptions& options) {
  SAMARA_RETURN_IF_ERROR(models::ValidatePropellerSpec(options.spec));
  const int n = static_cast<int>(points.size());
  int with_torque = 0;
  std::vector<double> thrust, torque;
  for (int k = 0; k < n; ++k) {
    const PropellerPoint& p = points[k];
    if (!std::isfinite(p.omega_rad_per_s) || !std::isfinite(p.v_s_m_per_s) ||
        !std::isfinite(p.thrust_N) || (p.torque_N_m && !std::isfinite(*p.torque_N_m))) {
      return InvalidArgumentError(fmt::format("propeller point {}: value is not finite", k + 1));
    }
    if (p.omega_rad_per_s <= 0.0) {
      return OutOfRangeError(fmt::format("propeller point {}: speed {} rad/s is not positive", k + 1, p.omega_rad_per_s));
    }
    if (p.v_s_m_per_s < 0.0) {
      return OutOfRangeError(fmt::format("propeller point {}: negative free stream {} m/s", k + 1, p.v_s_m_per_s));
    }
    thrust.push_back(p.thrust_N);
    if (p.torque_N_m) {
      ++with_torque;
      torque.push_back(*p.torque_N_m);
    }
  }
  if (with_torque != 0 && with_torque != n) {
    return InvalidArgumentError(fmt::format("torque is given on {} of {} points: give it on all or none", with_torque, n));
  }
  const bool use_torque = n > 0 && with_torque == n;
  if (n <= 2) {
    return InvalidArgumentError(fmt::format("too few propeller points: {} (need at least 3)", n));
  }
  const Scales scales(options.spec);
  auto make = [&](double sigma_t, double sigma_q) {
    Weighted w;
    w.residuals_per_point = use_torque ? 2 : 1;
    w.num_points = n;
    w.four = use_torque;
    w.add = [&, sigma_t, sigma_q](ceres::Problem& problem, double* x0, double* x1) {
      for (const PropellerPoint& p : points) {
        auto* cost = new ceres::AutoDiffCostFunction<PropellerResidual, ceres::DYNAMIC, 2, 2>(
            new PropellerResidual{options.spec, scales, p, 1.0 / sigma_t, 1.0 / sigma_q},
            use_torque ? 2 : 1);
        problem.AddResidualBlock(cost, nullptr, x0, x1);
      }
    };
    w.objective = [&, sigma_t, sigma_q](const std::array<double, 4>& x) {
      double sum = 0.0, r[2] = {0.0, 0.0};
      for (const PropellerPoint& p : points) {
        const PropellerResidual f{options.spec, scales, p, 1.0 / sigma_t, 1.0 / sigma_q};
        f(x.data(), x.data() + 2, r);
        sum += r[0] * r[0] + (use_torque ? r[1] * r[1] : 0.0);
      }
      return sum;
    };
    return w;
  };
  double sigma_t = Rms(thrust), sigma_q = use_torque ? Rms(torque) : 1.0;
  if (!(sigma_t > 0.0)) return OutOfRangeError("every thrust is zero");
  if (use_torque && !(sigma_q > 0.0)) return OutOfRangeError("every torque is zero");
  std::string grid_text;
  Weighted w = make(sigma_t, sigma_q);
  // Without torque c3, κ_p do not enter; they sit at a fixed placeholder
  // that no residual sees and are not reported.
  const std::vector<std::array<double, 4>> starts = GridStarts(w, {0, 0, 0.05, 1.0}, &grid_text);
  int converged = 0;
  Solution best = SolveFrom(w, starts, options.method, &converged);
  if (!std::isfinite(best.objective)) {
    return InternalError(fmt::format(
        "propeller identification found no usable estimate from any of {} starts", starts.size()));
  }
  auto residuals = [&](const std::array<double, 4>& x, std::vector<double>* rt, std::vector<double>* rq) {
    const PropellerCoefficients<double> k = ToCoefficients(x.data(), x.data() + 2, scales);
    rt->clear();
    rq->clear();
    for (const PropellerPoint& p : points) {
      rt->push_back(p.thrust_N - models::PropellerThrustN(k, p.omega_rad_per_s, p.v_s_m_per_s, options.spec));
      if (use_torque) rq->push_back(*p.torque_N_m - models::PropellerTorqueNm(k, p.omega_rad_per_s, p.v_s_m_per_s, options.spec));
    }
  };
  std::vector<double> rt, rq;
  residuals(best.x, &rt, &rq);
  std::string weighting = "thrust residuals";
  if (use_torque) {
    sigma_t = std::max(Rms(rt), 1e-12 * sigma_t);
    sigma_q = std::max(Rms(rq), 1e-12 * sigma_q);
    w = make(sigma_t, sigma_q);
    int again = 0;
    const Solution second = SolveFrom(w, {best.x}, options.method, &again);
    if (std::isfinite(second.objective)) {
      best = second;
      converged = converged > 0 && again > 0 ? converged : 0;
    } else {
      converged = 0;
      best.termination = "the reweighted pass failed: " + second.termination;
    }
    residuals(best.x, &rt, &rq);
    weighting = "thrust/sigma_T and torque/sigma_tau residuals, sigmas from a first pass";
  }
  PropellerFit fit;
  bool static_only = true;
  std::vector<double> omega, v_s;
  for (const PropellerPoint& p : points) {
    static_only &= p.v_s_m_per_s == 0.0;
    omega.push_back(p.omega_rad_per_s);
    v_s.push_back(p.v_s_m_per_s);
  }
  const Eigen::Matrix4d c = Identify(w, best.x, best.objective, scales, options.spec, static_only,
                                     converged > 0, best.termination, &fit.identification);
  fit.covariance = c;
  const PropellerCoefficients<double> k = ToCoefficients(best.x.data(), best.x.data() + 2, scales);
  const std::vector<double> se =
      StandardErrors(c.topLeftCorner(use_torque ? 4 : 2, use_torque ? 4 : 2), &fit.identification);
  fit.c1 = {k.c1, se[0]};
  fit.c2 = {k.c2, se[1]};
  if (use_torque) {
    fit.c3 = Estimate{k.c3, se[2]};
    fit.kappa_p = Estimate{k.kappa_p, se[3]};
    fit.torque = SummarizeResiduals(rq, 4);
  }
  SetReason(&fit.identification);
  fit.data_range = {RangeOf("omega", "rad/s", omega), RangeOf("v_s", "m/s", v_s),
                    RangeOf("thrust", "N", thrust)};
  if (use_torque) fit.data_range.push_back(RangeOf("torque", "N·m", torque));
  fit.thrust = SummarizeResiduals(rt, use_torque ? 4 : 2);
  fit.objective = best.objective;
  fit.spec = options.spec;
  fit.n = n;
  fit.method = fmt::format("{} on {}, from a {}, best of {} starts ({} converged)",
                           MethodName(options.method), weighting, grid_text, starts.size(), converged);
  return fit;
}

Result<std::vector<PropellerPoint>> PropellerPointsFromUiuc(
    const std::vector<UiucPropellerRow>& rows, const models::PropellerSpec& spec) {
  SAMARA_RETURN_IF_ERROR(models::ValidatePropellerSpec(spec));
  const double d = 2.0 * spec.radius_m, rho = spec.rho_kg_per_m3;
  std::vector<PropellerPoint> out;
  for (size_t k = 0; k < rows.size(); ++k) {
    const UiucPropellerRow& r = rows[k];
    if (!std::isfinite(r.rev_per_s) || !std::isfinite(r.advance_ratio) || !std::isfinite(r.C_T) ||
        !std::isfinite(r.C_P)) {
      return InvalidArgumentError(fmt::format("propeller row {}: value is not finite", k + 1));
    }
    if (r.rev_per_s <= 0.0) {
      return OutOfRangeError(fmt::format("propeller row {}: speed {} rev/s is not positive", k + 1, r.rev_per_s));
    }
    if (r.advance_ratio < 0.0) {
      return OutOfRangeError(fmt::format("propeller row {}: negative advance ratio {}", k + 1, r.advance_ratio));
    }
    const double n = r.rev_per_s, n2 = n * n, d4 = d * d * d * d;
    PropellerPoint p;
    p.omega_rad_per_s = 2.0 * std::numbers::pi * n;
    p.v_s_m_per_s = r.advance_ratio * n * d;
    p.thrust_N = r.C_T * rho * n2 * d4;
    p.torque_N_m = r.C_P * rho * n2 * d4 * d / (2.0 * std::numbers::pi);
    out.push_back(p);
  }
  return out;
}

}  // namespace samara::sysid
