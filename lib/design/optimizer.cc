#include "lib/design/optimizer.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
#include <nlopt.hpp>
#include <random>

#include "lib/design/chord_polynomial.h"
#include "lib/design/parallel.h"

namespace samara::design {
namespace {

// The full variable vector: r_m, β, r_root, r_tip, b_0..b_6, u_m.
constexpr int kRm = 0, kBeta = 1, kRoot = 2, kTip = 3, kB0 = 4, kU = 11, kVars = 12;
constexpr int kCoefficients = kChordDegree + 1;
// Smallest Bernstein coefficient: c ≥ 1e-6 m everywhere, so rounding in the
// monomial form can never make a chord negative.
constexpr double kMinBernstein = 1e-6;
// Central-difference step in the unit-scaled variables: the models are
// smooth to ~1e-12 relative (inflow roots to 1e-13 rad, ω Newton-polished),
// so the error is ~1e-7 from rounding and ~1e-10 from truncation.
constexpr double kStep = 1e-5;
// Objective and constraints where a design cannot be evaluated at all (no
// lift, no motor steady state): far worse than any real design.
constexpr double kFailedPowerW = 1e3;
// Chord-cap samples for SLSQP. Between samples a degree-6 chord can rise
// above the cap by ~1e-5 of it; Restore removes that (a power change of
// ~1e-6 relative).
constexpr int kChordSamples = 129;
// With u_m held no projection keeps yaw balance and the chord cap exact
// together; such points (voltage sweeps) are judged within the samples'
// overshoot.
constexpr double kHeldVoltageTol = 1e-4;

using Vars = std::array<double, kVars>;

struct Bounds {
  Vars lo{}, hi{};
};

Bounds MakeBounds(const DesignLimits& l) {
  Bounds b;
  const double b_max = 2.0 * l.max_chord_per_span * (l.r_max_m - l.r_root_min_m);
  b.lo[kRm] = l.r_m_min_m;
  b.hi[kRm] = l.r_max_m;
  b.lo[kBeta] = l.beta_min_rad;
  b.hi[kBeta] = l.beta_max_rad;
  b.lo[kRoot] = l.r_root_min_m;
  b.hi[kRoot] = l.r_max_m - l.span_min_m;
  b.lo[kTip] = l.r_root_min_m + l.span_min_m;
  b.hi[kTip] = l.r_max_m;
  for (int i = 0; i < kCoefficients; ++i) {
    b.lo[kB0 + i] = kMinBernstein;
    b.hi[kB0 + i] = b_max;
  }
  b.lo[kU] = l.u_m_min_V;
  b.hi[kU] = l.u_m_max_V;
  return b;
}

VehicleDesign ToDesign(const Vars& x) {
  VehicleDesign d;
  d.r_m = x[kRm];
  d.beta_rad = x[kBeta];
  d.r_root_m = x[kRoot];
  d.r_tip_m = x[kTip];
  const std::vector<double> b(x.begin() + kB0, x.begin() + kB0 + kCoefficients);
  d.gamma = BernsteinToMonomial(b, d.r_root_m, d.r_tip_m);
  return d;
}

Vars FromDesign(const VehicleDesign& d, double u_m, const Bounds& bounds) {
  Vars x{};
  x[kRm] = d.r_m;
  x[kBeta] = d.beta_rad;
  x[kRoot] = d.r_root_m;
  x[kTip] = d.r_tip_m;
  std::vector<double> gamma = d.gamma;
  gamma.resize(kCoefficients, 0.0);
  const std::vector<double> b = MonomialToBernstein(gamma, d.r_root_m, d.r_tip_m);
  for (int i = 0; i < kCoefficients; ++i) x[kB0 + i] = b[i];
  x[kU] = u_m;
  for (int j = 0; j < kVars; ++j) x[j] = std::clamp(x[j], bounds.lo[j], bounds.hi[j]);
  return x;
}

enum class Mode {
  kVoltageVariable,  // u_m a variable, yaw balance an equality (SLSQP)
  kTrimmed,          // u_m from the yaw balance, its limits inequalities (Nelder–Mead)
};

// Objective, inequalities (≤ 0, relative as in ConstraintMargins) and the
// yaw equality of one point, with central-difference Jacobians on request,
// cached for the NLopt callbacks that ask for them one after the other.
class Evaluator {
 public:
  Evaluator(const HoverModel& model, const DesignLimits& limits, Bounds bounds, Mode mode,
            std::vector<int> free, Vars base)
      : model_(model),
        limits_(limits),
        bounds_(bounds),
        mode_(mode),
        free_(std::move(free)),
        base_(base) {}

  int n() const { return static_cast<int>(free_.size()); }
  // Inequalities: span, AR, then the chord cap — one exact max in the
  // trimmed mode (Nelder–Mead does not mind a kink), kChordSamples smooth
  // samples for SLSQP (the optimum's chord runs along the cap over a stretch
  // of the span, where the single max switches between local maxima and
  // its gradient jumps) — and in the trimmed mode the two u_m limits.
  int m() const { return mode_ == Mode::kTrimmed ? 5 : 2 + kChordSamples; }
  bool has_equality() const { return mode_ == Mode::kVoltageVariable; }
  int evaluations() const { return evaluations_; }

  struct Values {
    bool ok = false;
    double f = kFailedPowerW;
    std::vector<double> g;
    double h = 1.0;
    double violation = 1.0;
  };

  Vars ToVars(const double* z) const {
    Vars x = base_;
    for (int k = 0; k < n(); ++k) {
      const int j = free_[k];
      x[j] = bounds_.lo[j] + std::clamp(z[k], 0.0, 1.0) * (bounds_.hi[j] - bounds_.lo[j]);
    }
    return x;
  }
  std::vector<double> ToScaled(const Vars& x) const {
    std::vector<double> z(n());
    for (int k = 0; k < n(); ++k) {
      const int j = free_[k];
      z[k] = (x[j] - bounds_.lo[j]) / (bounds_.hi[j] - bounds_.lo[j]);
    }
    return z;
  }

  Values At(const double* z) {
    ++evaluations_;
    const Vars x = ToVars(z);
    const VehicleDesign d = ToDesign(x);
    Values v;
    v.g.assign(m(), 1.0);
    const HoverModel::WingAero* aero = CachedAero(d);
    if (aero == nullptr) return v;
    Result<HoverState> h =
        mode_ == Mode::kTrimmed ? model_.Trimmed(d, *aero) : model_.AtVoltage(d, *aero, x[kU]);
    if (!h.ok()) return v;
    const DesignLimits& l = limits_;
    const double span = d.r_tip_m - d.r_root_m;
    v.ok = true;
    v.f = h->propulsion.power_W;
    v.g[0] = (l.span_min_m - span) / l.r_max_m;
    v.g[1] = (l.aspect_ratio_min - h->aspect_ratio) / l.aspect_ratio_min;
    const double cap = l.max_chord_per_span * span, scale = l.max_chord_per_span * l.r_max_m;
    if (mode_ == Mode::kTrimmed) {
      v.g[2] = (h->max_chord_m - cap) / scale;
      v.g[3] = (h->propulsion.u_m_V - l.u_m_max_V) / l.u_m_max_V;
      v.g[4] = (l.u_m_min_V - h->propulsion.u_m_V) / l.u_m_max_V;
    } else {
      for (int k = 0; k < kChordSamples; ++k) {
        const double r = d.r_root_m + span * k / (kChordSamples - 1);
        v.g[2 + k] = (EvaluatePolynomial(d.gamma, r) - cap) / scale;
      }
    }
    v.h = h->yaw_residual;
    v.violation = has_equality() ? std::abs(v.h) : 0.0;
    for (int k = 0; k < m(); ++k) v.violation = std::max(v.violation, v.g[k]);
    return v;
  }

  // NLopt callbacks share one cache: the objective is asked first, then the
  // constraints at the same point.
  const Values& Ensure(const double* z, bool need_jacobian) {
    const bool same = cache_valid_ && std::equal(z, z + n(), cache_z_.begin());
    if (!same) {
      cache_z_.assign(z, z + n());
      cache_ = At(z);
      cache_valid_ = true;
      jacobian_valid_ = false;
    }
    if (need_jacobian && !jacobian_valid_) {
      ComputeJacobian();
      if (cache_.ok) last_iterate_ = ToVars(z);
    }
    return cache_;
  }
  const std::vector<double>& jf() const { return jf_; }
  const std::vector<double>& jg() const { return jg_; }  // m × n, row-major
  const std::vector<double>& jh() const { return jh_; }
  /// The last point SLSQP asked a gradient at: its latest iterate.
  const std::optional<Vars>& last_iterate() const { return last_iterate_; }

 private:
  // The wing's quadrature and C_T, C_Q for the last planform and pitch:
  // differences in r_m and u_m reuse both, differences in β the quadrature.
  const HoverModel::WingAero* CachedAero(const VehicleDesign& d) {
    std::vector<double> key = {d.r_root_m, d.r_tip_m};
    key.insert(key.end(), d.gamma.begin(), d.gamma.end());
    if (!wing_ || key != wing_key_) {
      aero_.reset();
      Result<models::RevolvingWingModel> wing = model_.WingModel(d);
      if (!wing.ok()) {
        wing_.reset();
        return nullptr;
      }
      wing_ = std::move(*wing);
      wing_key_ = std::move(key);
    }
    if (!aero_ || aero_beta_ != d.beta_rad) {
      Result<HoverModel::WingAero> aero = model_.Aero(d, *wing_);
      if (!aero.ok()) {
        aero_.reset();
        return nullptr;
      }
      aero_ = std::move(*aero);
      aero_beta_ = d.beta_rad;
    }
    return &*aero_;
  }

  void ComputeJacobian() {
    const int nn = n(), mm = m();
    jf_.assign(nn, 0.0);
    jg_.assign(static_cast<std::size_t>(mm) * nn, 0.0);
    jh_.assign(nn, 0.0);
    std::vector<double> z = cache_z_;
    for (int k = 0; k < nn; ++k) {
      const double z0 = z[k];
      std::optional<Values> plus, minus;
      if (z0 + kStep <= 1.0) {
        z[k] = z0 + kStep;
        Values v = At(z.data());
        if (v.ok) plus = v;
      }
      if (z0 - kStep >= 0.0) {
        z[k] = z0 - kStep;
        Values v = At(z.data());
        if (v.ok) minus = v;
      }
      z[k] = z0;
      const Values* a = plus ? &*plus : &cache_;
      const Values* b = minus ? &*minus : &cache_;
      const double dz = (plus ? kStep : 0.0) + (minus ? kStep : 0.0);
      if (dz == 0.0 || (!cache_.ok && (!plus || !minus))) continue;
      jf_[k] = (a->f - b->f) / dz;
      for (int i = 0; i < mm; ++i) jg_[i * nn + k] = (a->g[i] - b->g[i]) / dz;
      jh_[k] = (a->h - b->h) / dz;
    }
    jacobian_valid_ = true;
  }

  const HoverModel& model_;
  const DesignLimits& limits_;
  Bounds bounds_;
  Mode mode_;
  std::vector<int> free_;
  Vars base_;
  int evaluations_ = 0;
  bool cache_valid_ = false, jacobian_valid_ = false;
  std::vector<double> cache_z_;
  Values cache_;
  std::vector<double> jf_, jg_, jh_;
  std::optional<Vars> last_iterate_;
  std::vector<double> wing_key_;
  std::optional<models::RevolvingWingModel> wing_;
  std::optional<HoverModel::WingAero> aero_;
  double aero_beta_ = 0.0;
};

double Objective(unsigned n, const double* z, double* grad, void* data) {
  auto* e = static_cast<Evaluator*>(data);
  const Evaluator::Values& v = e->Ensure(z, grad != nullptr);
  if (grad != nullptr) std::copy(e->jf().begin(), e->jf().end(), grad);
  return v.f;
}

void Inequalities(unsigned m, double* result, unsigned n, const double* z, double* grad,
                  void* data) {
  auto* e = static_cast<Evaluator*>(data);
  const Evaluator::Values& v = e->Ensure(z, grad != nullptr);
  for (unsigned i = 0; i < m; ++i) result[i] = v.g[i];
  if (grad != nullptr) std::copy(e->jg().begin(), e->jg().end(), grad);
}

void Equality(unsigned m, double* result, unsigned n, const double* z, double* grad, void* data) {
  auto* e = static_cast<Evaluator*>(data);
  const Evaluator::Values& v = e->Ensure(z, grad != nullptr);
  result[0] = v.h;
  if (grad != nullptr) std::copy(e->jh().begin(), e->jh().end(), grad);
}

struct PenaltyData {
  Evaluator* evaluator;
  double weight;
};

double PenalizedObjective(unsigned n, const double* z, double* grad, void* data) {
  auto* p = static_cast<PenaltyData*>(data);
  const Evaluator::Values v = p->evaluator->At(z);
  double penalty = 0.0;
  for (int k = 0; k < p->evaluator->m(); ++k) penalty += std::max(0.0, v.g[k]);
  return v.f + p->weight * penalty;
}

std::string ResultName(nlopt::result r) {
  return nlopt_result_to_string(static_cast<nlopt_result>(r));
}

// Runs `opt` from z, catching NLopt's exceptions (roundoff-limited and
// forced stops still leave the best point in z).
std::string RunNlopt(nlopt::opt& opt, std::vector<double>& z) {
  double f = 0.0;
  try {
    return ResultName(opt.optimize(z, f));
  } catch (const nlopt::roundoff_limited&) {
    return "NLOPT_ROUNDOFF_LIMITED";
  } catch (const nlopt::forced_stop&) {
    return "NLOPT_FORCED_STOP";
  } catch (const std::exception& e) {
    return std::string("NLOPT_FAILURE: ") + e.what();
  }
}

std::vector<int> AllBut(int excluded) {
  std::vector<int> v;
  for (int j = 0; j < kVars; ++j) {
    if (j != excluded) v.push_back(j);
  }
  return v;
}

// A start point from a design: u_m from the yaw balance, clamped to its limits.
Vars StartVars(const HoverModel& model, const DesignLimits& l, const Bounds& bounds,
               const VehicleDesign& d) {
  double u = 0.5 * (l.u_m_min_V + l.u_m_max_V);
  Result<HoverState> h = model.Trimmed(d);
  if (h.ok()) u = std::clamp(h->propulsion.u_m_V, l.u_m_min_V, l.u_m_max_V);
  return FromDesign(d, u, bounds);
}

struct LocalOutcome {
  std::optional<DesignPoint> point;
  LocalRun run;
};

// Judges a point of the search: hover at its u_m (constrained mode) or
// trimmed (reference), with the margins of ConstraintMargins.
std::optional<DesignPoint> Judge(const HoverModel& model, const DesignLimits& l,
                                 const VehicleDesign& d, double u_m, Mode mode, double tol) {
  Result<HoverState> h = mode == Mode::kTrimmed ? model.Trimmed(d) : model.AtVoltage(d, u_m);
  if (!h.ok()) return std::nullopt;
  DesignPoint p;
  p.design = d;
  p.hover = *h;
  p.margins = ConstraintMargins(d, *h, l);
  p.max_violation = MaxViolation(p.margins);
  p.feasible = p.max_violation <= tol;
  return p;
}

// Puts a converged point exactly on its constraints: the chord scaled down
// (by a factor 1 − O(tolerance)) until max c ≤ k·span and AR ≥ AR_min hold,
// and u_m from the yaw balance. Judged with the trimmed hover.
std::optional<DesignPoint> Restore(const HoverModel& model, const DesignLimits& l, const Vars& x,
                                   double tol) {
  VehicleDesign d = ToDesign(x);
  const double span = d.r_tip_m - d.r_root_m;
  auto scale_chord = [&](double factor) {
    for (double& g : d.gamma) g *= factor;
  };
  const double max_c = PolynomialRangeOn(d.gamma, d.r_root_m, d.r_tip_m).max;
  const double cap = l.max_chord_per_span * span;
  if (max_c > cap) scale_chord(cap / max_c * (1.0 - 1e-14));
  Result<models::WingGeometry> wing = model.Wing(d);
  if (wing.ok() && wing->AspectRatio() < l.aspect_ratio_min) {
    scale_chord(wing->AspectRatio() / l.aspect_ratio_min * (1.0 - 1e-14));
  }
  return Judge(model, l, d, x[kU], Mode::kTrimmed, tol);
}

// Better: feasible beats infeasible; then lower power, or lower violation.
bool Better(const DesignPoint& a, const std::optional<DesignPoint>& b) {
  if (!b) return true;
  if (a.feasible != b->feasible) return a.feasible;
  if (a.feasible) return a.hover.propulsion.power_W < b->hover.propulsion.power_W;
  return a.max_violation < b->max_violation;
}

LocalOutcome LocalSlsqp(const HoverModel& model, const DesignLimits& l, const Bounds& bounds,
                        const SolverSettings& s, const Vars& start, std::vector<int> free,
                        const std::string& name, bool restore = true, double judge_tol = 0.0) {
  Evaluator e(model, l, bounds, Mode::kVoltageVariable, std::move(free), start);
  const int n = e.n();
  nlopt::opt opt(nlopt::LD_SLSQP, n);
  opt.set_lower_bounds(std::vector<double>(n, 0.0));
  opt.set_upper_bounds(std::vector<double>(n, 1.0));
  opt.set_min_objective(Objective, &e);
  opt.add_inequality_mconstraint(Inequalities, &e, std::vector<double>(e.m(), s.feasibility_tol));
  opt.add_equality_mconstraint(Equality, &e, std::vector<double>(1, s.feasibility_tol));
  opt.set_xtol_rel(s.xtol_rel);
  opt.set_ftol_rel(s.ftol_rel);
  opt.set_maxeval(std::max(10, s.max_evaluations / (2 * n + 1)));
  std::vector<double> z = e.ToScaled(start);
  LocalOutcome out;
  out.run.start = name;
  out.run.result = RunNlopt(opt, z);
  out.run.evaluations = e.evaluations();
  // NLopt returns the best point within its constraint tolerance, which is
  // the start when every iterate sat just outside it; the last iterate is
  // the other candidate. Each is put exactly on the constraints (Restore)
  // before it is judged.
  // With u_m held (restore = false) the point is judged at that voltage
  // as it stands.
  auto judge = [&](const Vars& x) {
    return restore ? Restore(model, l, x, s.feasibility_tol)
                   : Judge(model, l, ToDesign(x), x[kU], Mode::kVoltageVariable,
                           std::max(judge_tol, s.feasibility_tol));
  };
  std::optional<DesignPoint> p = judge(e.ToVars(z.data()));
  if (e.last_iterate()) {
    std::optional<DesignPoint> q = judge(*e.last_iterate());
    if (q && Better(*q, p)) p = std::move(q);
  }
  if (p) {
    out.run.feasible = p->feasible;
    out.run.power_W = p->hover.propulsion.power_W;
    out.run.max_violation = p->max_violation;
  }
  out.point = std::move(p);
  return out;
}

double Seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

Status ValidateSolverSettings(const SolverSettings& s) {
  if (s.starts < 1) return OutOfRangeError("solver: starts must be >= 1");
  if (s.nelder_mead_starts < 0) return OutOfRangeError("solver: nelder_mead_starts must be >= 0");
  if (s.threads < 0) return OutOfRangeError("solver: threads must be >= 0 (0: one per core)");
  if (s.max_evaluations < 100 ||
      (s.nelder_mead_starts > 0 && s.nelder_mead_max_evaluations < 100)) {
    return OutOfRangeError("solver: evaluation budgets must be >= 100");
  }
  for (double v : {s.xtol_rel, s.ftol_rel, s.feasibility_tol, s.penalty_w_per_unit}) {
    if (!std::isfinite(v) || v <= 0.0) {
      return OutOfRangeError("solver: tolerances and the penalty weight must be positive");
    }
  }
  return Status::Ok();
}

std::vector<VehicleDesign> DesignOptimizer::Starts(int count) const {
  const DesignLimits& l = limits_;
  std::vector<VehicleDesign> out;
  auto planform = [&](double r_root, double r_tip, double aspect_ratio, std::vector<double> b,
                      double r_m, double beta) {
    const double span = r_tip - r_root;
    double mean = 0.0;
    for (double v : b) mean += v / b.size();
    const double area = span * span / aspect_ratio;  // ∫c dr = span × mean(b)
    for (double& v : b) v *= area / (span * mean);
    std::vector<double> gamma = BernsteinToMonomial(b, r_root, r_tip);
    const double max_c = PolynomialRangeOn(gamma, r_root, r_tip).max;
    const double cap = 0.95 * l.max_chord_per_span * span;
    if (max_c > cap) {
      for (double& v : b) v *= cap / max_c;
      gamma = BernsteinToMonomial(b, r_root, r_tip);
    }
    out.push_back({r_m, beta, r_root, r_tip, std::move(gamma)});
  };
  // The fixed start: generic proportions, nothing tuned to a vehicle.
  {
    const double r_tip = l.r_max_m;
    const double r_root = l.r_root_min_m + 0.2 * (r_tip - l.span_min_m - l.r_root_min_m);
    planform(r_root, r_tip, l.aspect_ratio_min + 0.5, std::vector<double>(kCoefficients, 1.0),
             l.r_m_min_m + 0.8 * (l.r_max_m - l.r_m_min_m),
             l.beta_min_rad + 0.3 * (l.beta_max_rad - l.beta_min_rad));
  }
  std::mt19937_64 rng(settings_.seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  auto uniform = [&](double a, double b) { return a + (b - a) * u01(rng); };
  while (static_cast<int>(out.size()) < count) {
    const double r_tip = l.r_root_min_m + l.span_min_m +
                         uniform(0.5, 1.0) * (l.r_max_m - l.r_root_min_m - l.span_min_m);
    const double r_root =
        l.r_root_min_m + uniform(0.0, 0.5) * (r_tip - l.span_min_m - l.r_root_min_m);
    std::vector<double> b(kCoefficients);
    for (double& v : b) v = uniform(0.3, 1.0);
    const double aspect_ratio = uniform(l.aspect_ratio_min, l.aspect_ratio_min + 2.0);
    const double r_m = l.r_m_min_m + uniform(0.3, 1.0) * (l.r_max_m - l.r_m_min_m);
    const double beta = l.beta_min_rad + uniform(0.1, 0.6) * (l.beta_max_rad - l.beta_min_rad);
    planform(r_root, r_tip, aspect_ratio, std::move(b), r_m, beta);
  }
  out.resize(count);
  return out;
}

MethodResult DesignOptimizer::SolveConstrained(const std::vector<VehicleDesign>& extra_starts,
                                               const ProgressFn& progress) const {
  const auto t0 = std::chrono::steady_clock::now();
  const Bounds bounds = MakeBounds(limits_);
  std::vector<VehicleDesign> starts = Starts(settings_.starts);
  starts.insert(starts.end(), extra_starts.begin(), extra_starts.end());
  MethodResult result;
  result.method = fmt::format(
      "NLopt SLSQP (yaw balance an equality, central differences) from {} starts: 1 fixed "
      "generic, {} random (seed {}){}",
      starts.size(), settings_.starts - 1, settings_.seed,
      extra_starts.empty() ? "" : fmt::format(", {} given", extra_starts.size()));
  // The starts are independent: solved in parallel, merged in order.
  std::vector<LocalOutcome> outcomes(starts.size());
  std::mutex mutex;
  int done = 0;
  ParallelFor(static_cast<int>(starts.size()), settings_.threads, [&](int k) {
    const std::string name = k == 0 ? "fixed"
                             : k < settings_.starts
                                 ? fmt::format("random {}", k)
                                 : fmt::format("given {}", k - settings_.starts + 1);
    outcomes[k] = LocalSlsqp(model_, limits_, bounds, settings_,
                             StartVars(model_, limits_, bounds, starts[k]), AllBut(-1), name);
    std::lock_guard<std::mutex> lock(mutex);
    if (progress) progress("multi-start", ++done, static_cast<int>(starts.size()));
  });
  for (LocalOutcome& o : outcomes) {
    result.evaluations += o.run.evaluations;
    result.runs.push_back(o.run);
    if (o.point && Better(*o.point, result.best)) result.best = std::move(o.point);
  }
  // Polish the best from where it stopped (a second SLSQP pass often gains
  // the last digits when the first ended on its evaluation budget).
  if (result.best) {
    const Vars x = FromDesign(result.best->design, result.best->hover.propulsion.u_m_V, bounds);
    LocalOutcome o = LocalSlsqp(model_, limits_, bounds, settings_, x, AllBut(-1), "polish");
    result.evaluations += o.run.evaluations;
    result.runs.push_back(o.run);
    if (o.point && Better(*o.point, result.best)) result.best = std::move(o.point);
  }
  result.feasible = result.best && result.best->feasible;
  result.seconds = Seconds(t0);
  return result;
}

MethodResult DesignOptimizer::Refine(const DesignPoint& start,
                                     std::optional<double> fixed_u_m) const {
  const auto t0 = std::chrono::steady_clock::now();
  const Bounds bounds = MakeBounds(limits_);
  Vars x = FromDesign(start.design, fixed_u_m.value_or(start.hover.propulsion.u_m_V), bounds);
  if (fixed_u_m) x[kU] = *fixed_u_m;
  MethodResult result;
  result.method = fixed_u_m
                      ? fmt::format("NLopt SLSQP from a warm start, u_m held at {} V", *fixed_u_m)
                      : "NLopt SLSQP from a warm start";
  LocalOutcome o =
      LocalSlsqp(model_, limits_, bounds, settings_, x, fixed_u_m ? AllBut(kU) : AllBut(-1), "warm",
                 !fixed_u_m, kHeldVoltageTol);
  result.evaluations = o.run.evaluations;
  result.runs.push_back(o.run);
  result.best = std::move(o.point);
  result.feasible = result.best && result.best->feasible;
  result.seconds = Seconds(t0);
  return result;
}

MethodResult DesignOptimizer::SolveNelderMead(const ProgressFn& progress) const {
  const auto t0 = std::chrono::steady_clock::now();
  const Bounds bounds = MakeBounds(limits_);
  MethodResult result;
  result.method = fmt::format(
      "NLopt Nelder-Mead on P + {:g} W x (sum of relative violations), u_m from the yaw balance, "
      "from the first {} starts (the paper's method)",
      settings_.penalty_w_per_unit, settings_.nelder_mead_starts);
  const std::vector<VehicleDesign> starts = Starts(settings_.nelder_mead_starts);
  struct NmOutcome {
    LocalRun run;
    std::optional<DesignPoint> point;
  };
  std::vector<NmOutcome> outcomes(starts.size());
  std::mutex mutex;
  int done = 0;
  ParallelFor(static_cast<int>(starts.size()), settings_.threads, [&](int k) {
    const Vars x0 = StartVars(model_, limits_, bounds, starts[k]);
    Evaluator e(model_, limits_, bounds, Mode::kTrimmed, AllBut(kU), x0);
    PenaltyData data{&e, settings_.penalty_w_per_unit};
    std::vector<double> z = e.ToScaled(x0);
    // Keep the simplex off the bounds: NLopt cannot build it on a face.
    for (double& v : z) v = std::clamp(v, 1e-3, 1.0 - 1e-3);
    LocalRun& run = outcomes[k].run;
    run.start = k == 0 ? "fixed" : fmt::format("random {}", k);
    // Nelder–Mead stalls on a ridge; a restart from where it stopped with
    // a fresh simplex is the standard remedy (at most three passes).
    for (int pass = 0; pass < 3 && e.evaluations() < settings_.nelder_mead_max_evaluations;
         ++pass) {
      nlopt::opt opt(nlopt::LN_NELDERMEAD, e.n());
      opt.set_lower_bounds(std::vector<double>(e.n(), 0.0));
      opt.set_upper_bounds(std::vector<double>(e.n(), 1.0));
      opt.set_min_objective(PenalizedObjective, &data);
      opt.set_xtol_rel(1e-9);
      opt.set_ftol_rel(1e-12);
      opt.set_initial_step(std::vector<double>(e.n(), pass == 0 ? 0.05 : 0.01));
      opt.set_maxeval(settings_.nelder_mead_max_evaluations - e.evaluations());
      for (double& v : z) v = std::clamp(v, 1e-6, 1.0 - 1e-6);
      run.result = RunNlopt(opt, z);
    }
    run.evaluations = e.evaluations();
    const Vars x = e.ToVars(z.data());
    outcomes[k].point =
        Judge(model_, limits_, ToDesign(x), x[kU], Mode::kTrimmed, settings_.feasibility_tol);
    if (outcomes[k].point) {
      run.feasible = outcomes[k].point->feasible;
      run.power_W = outcomes[k].point->hover.propulsion.power_W;
      run.max_violation = outcomes[k].point->max_violation;
    }
    std::lock_guard<std::mutex> lock(mutex);
    if (progress) progress("Nelder-Mead", ++done, static_cast<int>(starts.size()));
  });
  // The reference ranks by its own penalized objective.
  const auto penalized = [&](const DesignPoint& q) {
    double pen = 0.0;
    for (const ConstraintMargin& c : q.margins) {
      if (!c.equality) pen += std::max(0.0, -c.relative);
    }
    return q.hover.propulsion.power_W + settings_.penalty_w_per_unit * pen;
  };
  for (NmOutcome& o : outcomes) {
    if (o.point && (!result.best || penalized(*o.point) < penalized(*result.best))) {
      result.best = std::move(o.point);
    }
    result.evaluations += o.run.evaluations;
    result.runs.push_back(o.run);
  }
  result.feasible = result.best && result.best->feasible;
  result.seconds = Seconds(t0);
  return result;
}

Result<DesignOptimum> OptimizeDesign(const HoverModel& model, const DesignLimits& limits,
                                     const SolverSettings& settings, const ProgressFn& progress) {
  SAMARA_RETURN_IF_ERROR(ValidateDesignModels(model.models()));
  SAMARA_RETURN_IF_ERROR(ValidateMassModel(model.mass_model()));
  SAMARA_RETURN_IF_ERROR(ValidateDesignLimits(limits));
  SAMARA_RETURN_IF_ERROR(ValidateSolverSettings(settings));
  const DesignOptimizer optimizer(model, limits, settings);
  DesignOptimum out;
  out.constrained = optimizer.SolveConstrained({}, progress);
  if (!out.constrained.feasible) {
    std::string why = "every start failed to evaluate";
    if (out.constrained.best) {
      // Say what the least infeasible design lacks, with u_m unlimited.
      Result<DesignPoint> trimmed = AssessDesign(model, limits, out.constrained.best->design);
      const DesignPoint& p = trimmed.ok() ? *trimmed : *out.constrained.best;
      const ConstraintMargin* worst = nullptr;
      for (const ConstraintMargin& c : p.margins) {
        if (worst == nullptr || c.relative < worst->relative) worst = &c;
      }
      if (worst != nullptr && worst->name == "u_m_max") {
        why = fmt::format(
            "the least infeasible design found needs u_m = {:.3f} V for yaw balance, over the "
            "{:g} V limit",
            worst->value, worst->limit);
      } else if (worst != nullptr) {
        why = fmt::format("the least infeasible design found still violates {} ({:.3g} {})",
                          worst->text, worst->value, worst->unit);
      }
    }
    const double mass = out.constrained.best ? out.constrained.best->hover.mass.total_kg : 0.0;
    return OutOfRangeError(fmt::format(
        "infeasible: no design within the limits (r_m, r_tip <= {:g} m, AR >= {:g}, u_m <= {:g} "
        "V) hovers the {:.1f} g vehicle: {} ({} starts)",
        limits.r_max_m, limits.aspect_ratio_min, limits.u_m_max_V, mass * 1e3, why,
        out.constrained.runs.size()));
  }
  if (settings.nelder_mead_starts > 0) out.reference = optimizer.SolveNelderMead(progress);
  return out;
}

}  // namespace samara::design
