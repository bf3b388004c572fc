#include "lib/models/revolving_wing.h"

#include <algorithm>
#include <array>
#include <iterator>
#include <cmath>
#include <map>
#include <mutex>
#include <numbers>
#include <optional>

#include "lib/models/gauss_legendre.h"
#include "lib/models/root_finding.h"

namespace samara::models {
namespace internal {
namespace {

// Scan step for the smallest root. The inflow angle of a lifting element is
// a few degrees to a few tens; 1.875° steps with an early stop cost ~5–15
// evaluations and would only miss a pair of roots closer than that.
constexpr int kScanSteps = kInflowScanSteps;
constexpr double kPhiMin = 1e-9;

}  // namespace

InflowRoot SolveInflowAngle(const LiftDragCoefficients<double>& k, double chord, double r,
                            double r_tip, double pitch_rad) {
  InflowRoot out;
  if (!(chord > 0.0) || !(r < r_tip)) return out;
  auto g = [&](double phi) { return InflowResidual(phi, k, chord, r, r_tip, pitch_rad); };
  double lo = kPhiMin, g_lo = g(lo);
  if (!(g_lo > 0.0)) return out;  // the element does not lift: no load
  const double step = (std::numbers::pi / 2.0) / kScanSteps;
  for (int i = 1; i <= kScanSteps; ++i) {
    const double hi = i == kScanSteps ? std::numbers::pi / 2.0 : i * step;
    const double g_hi = g(hi);
    if (!std::isfinite(g_hi)) return out;
    if (g_hi <= 0.0) {
      const std::optional<double> phi = BrentRoot(g, lo, hi, g_lo, g_hi, 1e-13);
      if (!phi) return out;
      out.loaded = true;
      out.phi_rad = *phi;
      using J1 = ceres::Jet<double, 1>;
      const LiftDragCoefficients<J1> kj{J1(k.C_L0), J1(k.C_L1), J1(k.C_D0), J1(k.C_D1)};
      out.dg_dphi = InflowResidual(J1(*phi, 0), kj, chord, r, r_tip, pitch_rad).v[0];
      if (!(std::abs(out.dg_dphi) > 0.0) || !std::isfinite(out.dg_dphi)) out.loaded = false;
      return out;
    }
    lo = hi;
    g_lo = g_hi;
  }
  return out;
}

namespace {

// sin, cos of φ_i and 2φ_i at the scan angles (the reference scan's).
struct ScanAngles {
  double phi[kInflowScanSteps + 1];
  double sin_phi[kInflowScanSteps + 1], cos_phi[kInflowScanSteps + 1];
  double sin_2phi[kInflowScanSteps + 1], cos_2phi[kInflowScanSteps + 1];
  ScanAngles() {
    const double step = (std::numbers::pi / 2.0) / kInflowScanSteps;
    for (int i = 0; i <= kInflowScanSteps; ++i) {
      phi[i] = i == 0 ? kPhiMin : (i == kInflowScanSteps ? std::numbers::pi / 2.0 : i * step);
      sin_phi[i] = std::sin(phi[i]);
      cos_phi[i] = std::cos(phi[i]);
      sin_2phi[i] = std::sin(2.0 * phi[i]);
      cos_2phi[i] = std::cos(2.0 * phi[i]);
    }
  }
};

const ScanAngles& Scan() {
  static const ScanAngles angles;
  return angles;
}

// F(r, φ) = (2/π) arccos(exp(−κ / sin φ)), κ = (r_tip − r)/r, and dF/dφ.
void TipLossAndSlope(double kappa, double s, double co, double* f, double* df) {
  const double e = std::exp(-kappa / s);
  *f = (2.0 / std::numbers::pi) * std::acos(e);
  const double one_minus_e2 = (1.0 - e) * (1.0 + e);
  *df = e > 0.0 && one_minus_e2 > 0.0
            ? -(2.0 / std::numbers::pi) * e * kappa * co / (s * s * std::sqrt(one_minus_e2))
            : 0.0;
}

// g and dg/dφ at φ (one sincos, one exp, one acos): α = β − φ enters
// through sin 2α, cos 2α by the angle-sum identities.
InflowState EvaluateInflow(double phi, const LiftDragCoefficients<double>& k, double chord,
                           double r, double kappa, double sin_2beta, double cos_2beta) {
  InflowState st;
  st.phi = phi;
  const double s = std::sin(phi), co = std::cos(phi);
  const double cos_2phi = 1.0 - 2.0 * s * s, sin_2phi = 2.0 * s * co;
  st.sin_phi = s;
  st.cos_phi = co;
  st.sin_2alpha = sin_2beta * cos_2phi - cos_2beta * sin_2phi;
  st.cos_2alpha = cos_2beta * cos_2phi + sin_2beta * sin_2phi;
  const double cl = k.C_L0 + k.C_L1 * st.sin_2alpha;
  const double cd = k.C_D0 + k.C_D1 * (1.0 - st.cos_2alpha);
  const double dcl = -2.0 * k.C_L1 * st.cos_2alpha, dcd = -2.0 * k.C_D1 * st.sin_2alpha;
  if (r > 0.0) {
    TipLossAndSlope(kappa, s, co, &st.tip_loss, &st.dtip_loss_dphi);
  }
  const double four_pi_r = 4.0 * std::numbers::pi * r;
  st.g = chord * (cl * co - cd * s) - four_pi_r * st.tip_loss * s * s;
  st.dg_dphi = chord * (dcl * co - cl * s - dcd * s - cd * co) -
               four_pi_r * (st.dtip_loss_dphi * s * s + 2.0 * st.tip_loss * s * co);
  return st;
}

// A start inside [lo, hi] for the refinement: inverse quadratic
// interpolation through the bracket's two scan values and a third scan
// value beside it (error ~ step³), else false position.
double InterpolatedRoot(double lo, double hi, double g_lo, double g_hi, double x3, double g3) {
  const double false_position = lo + (hi - lo) * g_lo / (g_lo - g_hi);
  if (!std::isfinite(g3) || g3 == g_lo || g3 == g_hi || g_lo == g_hi) return false_position;
  const double x = lo * g_hi * g3 / ((g_lo - g_hi) * (g_lo - g3)) +
                   hi * g_lo * g3 / ((g_hi - g_lo) * (g_hi - g3)) +
                   x3 * g_lo * g_hi / ((g3 - g_lo) * (g3 - g_hi));
  return x > lo && x < hi ? x : false_position;
}

// The state moved by δφ to first order (δφ ≤ 1e-8 rad: the error is δφ²).
InflowState Advance(InflowState st, double dphi) {
  const double s = st.sin_phi, co = st.cos_phi, s2 = st.sin_2alpha, c2 = st.cos_2alpha;
  st.phi += dphi;
  st.sin_phi = s + co * dphi;
  st.cos_phi = co - s * dphi;
  st.sin_2alpha = s2 - 2.0 * c2 * dphi;
  st.cos_2alpha = c2 + 2.0 * s2 * dphi;
  st.tip_loss += st.dtip_loss_dphi * dphi;
  st.g = 0.0;
  return st;
}

// The root in [lo, hi] (g(lo) > 0 ≥ g(hi)) from `phi`, by Newton steps kept
// inside the shrinking bracket (bisection when a step would leave it). Once
// a Newton step is below 1e-8 rad the state is advanced by it to first
// order, which puts φ within ~1e-15 rad of the root (the reference's Brent
// stops at 1e-13 rad). With max_evaluations < 100, an estimate: the state
// at the last of that many evaluations.
std::optional<InflowState> RefineInflowRoot(double phi, double lo, double hi,
                                            const LiftDragCoefficients<double>& k, double chord,
                                            double r, double kappa, double sin_2beta,
                                            double cos_2beta, int max_evaluations = 100) {
  constexpr double kLinearStep = 1e-8;
  constexpr double kTolerance = 1e-14;
  for (int iter = 0; iter < max_evaluations; ++iter) {
    const InflowState st = EvaluateInflow(phi, k, chord, r, kappa, sin_2beta, cos_2beta);
    if (iter + 1 == max_evaluations && max_evaluations < 100) {
      // An estimate, not a converged root: the last evaluation as it is.
      if (!std::isfinite(st.g) || !std::isfinite(st.dg_dphi)) return std::nullopt;
      return st;
    }
    if (!std::isfinite(st.g) || !std::isfinite(st.dg_dphi)) return std::nullopt;
    if (st.g == 0.0) return st;
    if (st.g > 0.0) {
      lo = phi;
    } else {
      hi = phi;
    }
    const double step = st.dg_dphi != 0.0 ? -st.g / st.dg_dphi : 0.0;
    double next = phi + step;
    if (st.dg_dphi != 0.0 && std::abs(step) <= kLinearStep && next >= lo && next <= hi) {
      return Advance(st, step);
    }
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (hi - lo <= kTolerance) return st;
    phi = next;
  }
  return std::nullopt;
}

}  // namespace
}  // namespace internal

namespace {

// Exponent of the tip-panel substitution; 3 converged in the fewest nodes
// of 2, 3 and 4 on rectangular and tapered wings.
constexpr double kTipPower = 3.0;

// Composite Gauss–Legendre: k nodes on each chord-table panel, so the kinks
// of the linear interpolation sit on panel ends where they cost no accuracy.
void BuildQuadrature(const WingGeometry& g, int k, std::vector<double>& r,
                     std::vector<double>& w, std::vector<double>& c) {
  std::vector<double> edges = g.is_polynomial()
                                  ? std::vector<double>{g.r_root_m(), g.r_tip_m()}
                                  : g.r_m();
  const QuadratureRule rule = GaussLegendre(k);
  r.clear();
  w.clear();
  c.clear();
  for (size_t p = 1; p < edges.size(); ++p) {
    const double a = edges[p - 1], b = edges[p];
    const bool tip_panel = p + 1 == edges.size();
    for (int i = 0; i < k; ++i) {
      const double t = 0.5 * (rule.nodes[i] + 1.0);  // on [0, 1]
      double x, dx_dt;
      if (tip_panel) {
        // The tip loss makes the loading vanish like a fractional power of
        // (r_tip − r); r = r_tip − L (1 − t)^m makes the integrand smooth
        // in t, so Gauss converges much faster than the k^-2.7 of plain Gauss.
        const double u = 1.0 - t;
        x = b - (b - a) * std::pow(u, kTipPower);
        dx_dt = kTipPower * (b - a) * std::pow(u, kTipPower - 1.0);
      } else {
        x = a + (b - a) * t;
        dx_dt = b - a;
      }
      const double chord = g.ChordAt(x);
      if (!(chord > 0.0)) continue;
      r.push_back(x);
      w.push_back(0.5 * rule.weights[i] * dx_dt);
      c.push_back(chord);
    }
  }
}

// The converged count depends only on the planform, and the search costs
// ~1 ms: remember it per planform for the life of the process.
int CachedConvergedNodesPerPanel(const WingGeometry& g) {
  static std::mutex mutex;
  static std::map<std::vector<double>, int> cache;
  std::vector<double> key = {g.is_polynomial() ? 1.0 : 0.0, g.r_root_m(), g.r_tip_m()};
  key.insert(key.end(), g.r_m().begin(), g.r_m().end());
  key.insert(key.end(), g.chord_m().begin(), g.chord_m().end());
  key.insert(key.end(), g.gamma().begin(), g.gamma().end());
  {
    std::lock_guard<std::mutex> lock(mutex);
    auto it = cache.find(key);
    if (it != cache.end()) return it->second;
  }
  const int nodes = ConvergedNodesPerPanel(g);
  std::lock_guard<std::mutex> lock(mutex);
  cache.emplace(std::move(key), nodes);
  return nodes;
}

}  // namespace

Result<RevolvingWingModel> RevolvingWingModel::Create(const WingGeometry& geometry,
                                                      int nodes_per_panel, ScanTables tables) {
  SAMARA_RETURN_IF_ERROR(geometry.Validate());
  RevolvingWingModel m;
  m.geometry_ = geometry;
  m.nodes_per_panel_ =
      nodes_per_panel > 0 ? nodes_per_panel : CachedConvergedNodesPerPanel(geometry);
  BuildQuadrature(geometry, m.nodes_per_panel_, m.r_, m.weight_, m.chord_);
  const double r_tip = geometry.r_tip_m();
  const internal::ScanAngles& scan = internal::Scan();
  constexpr int kAngles = internal::kInflowScanSteps + 1;
  for (double r : m.r_) m.kappa_.push_back(r > 0.0 ? (r_tip - r) / r : 0.0);
  if (tables == ScanTables::kNo) return m;
  m.scan_momentum_.resize(m.r_.size() * kAngles);
  for (std::size_t k = 0; k < m.r_.size(); ++k) {
    const double r = m.r_[k];
    for (int i = 0; i < kAngles; ++i) {
      double f = 1.0, df = 0.0;
      if (r > 0.0) internal::TipLossAndSlope(m.kappa_[k], scan.sin_phi[i], scan.cos_phi[i], &f, &df);
      m.scan_momentum_[k * kAngles + i] =
          4.0 * std::numbers::pi * r * f * scan.sin_phi[i] * scan.sin_phi[i];
    }
  }
  return m;
}

namespace internal {

void ScanLift(const LiftDragCoefficients<double>& coeffs, double sin_2beta, double cos_2beta,
              double* lift) {
  const ScanAngles& scan = Scan();
  for (int i = 0; i <= kInflowScanSteps; ++i) {
    const double sin_2a = sin_2beta * scan.cos_2phi[i] - cos_2beta * scan.sin_2phi[i];
    const double cos_2a = cos_2beta * scan.cos_2phi[i] + sin_2beta * scan.sin_2phi[i];
    const double cl = coeffs.C_L0 + coeffs.C_L1 * sin_2a;
    const double cd = coeffs.C_D0 + coeffs.C_D1 * (1.0 - cos_2a);
    lift[i] = cl * scan.cos_phi[i] - cd * scan.sin_phi[i];
  }
}

StationSolution SolveStationScan(const double* scan_lift, const double* momentum,
                                 const LiftDragCoefficients<double>& coeffs, double c, double r,
                                 double kappa, double r_tip, double sin_2beta, double cos_2beta,
                                 bool exact, const StationSolution* hint) {
  StationSolution out;
  if (!(c > 0.0) || !(r < r_tip)) return out;
  const ScanAngles& scan = Scan();
  constexpr int kAngles = kInflowScanSteps + 1;
  // g at scan angle i: c u_i − 4π r F sin² φ_i, the momentum term from the
  // table when there is one.
  auto g_at = [&](int i) {
    if (momentum != nullptr) return c * scan_lift[i] - momentum[i];
    double f = 1.0, df = 0.0;
    if (r > 0.0) TipLossAndSlope(kappa, scan.sin_phi[i], scan.cos_phi[i], &f, &df);
    return c * scan_lift[i] - 4.0 * std::numbers::pi * r * f * scan.sin_phi[i] * scan.sin_phi[i];
  };
  double g_lo = g_at(0);
  if (!(g_lo > 0.0)) return out;  // the element does not lift: no load
  for (int i = 1; i < kAngles; ++i) {
    const double g_hi = g_at(i);
    if (!std::isfinite(g_hi)) return out;
    if (g_hi <= 0.0) {
      const int third = i < kInflowScanSteps ? i + 1 : i - 2;
      // A previous root in this bracket is the better start near a
      // converging fit; else inverse quadratic interpolation.
      const bool hinted = hint != nullptr && hint->loaded && hint->state.phi > scan.phi[i - 1] &&
                          hint->state.phi < scan.phi[i];
      const double start = hinted ? hint->state.phi
                                  : InterpolatedRoot(scan.phi[i - 1], scan.phi[i], g_lo, g_hi,
                                                     scan.phi[third], g_at(third));
      // Exact: to the root; else two safeguarded Newton evaluations.
      const std::optional<InflowState> st =
          RefineInflowRoot(start, scan.phi[i - 1], scan.phi[i], coeffs, c, r, kappa, sin_2beta,
                           cos_2beta, exact ? 100 : 2);
      if (!st || !std::isfinite(st->g) || !(std::abs(st->dg_dphi) > 0.0) ||
          !std::isfinite(st->dg_dphi)) {
        return out;
      }
      out.loaded = true;
      out.state = *st;
      return out;
    }
    g_lo = g_hi;
  }
  return out;
}

StationSolution SolveStationAlone(const LiftDragCoefficients<double>& coeffs, double chord,
                                  double r, double r_tip, double pitch_rad) {
  const double sin_2beta = std::sin(2.0 * pitch_rad), cos_2beta = std::cos(2.0 * pitch_rad);
  double lift[kInflowScanSteps + 1];
  ScanLift(coeffs, sin_2beta, cos_2beta, lift);
  const double kappa = r > 0.0 ? (r_tip - r) / r : 0.0;
  return SolveStationScan(lift, nullptr, coeffs, chord, r, kappa, r_tip, sin_2beta, cos_2beta,
                          true, nullptr);
}

void StationLoads(const StationSolution& solved, const LiftDragCoefficients<double>& coeffs,
                  double pitch_rad, double rho_kg_per_m3, WingStation* st) {
  st->loaded = solved.loaded;
  if (!solved.loaded) return;
  const InflowState& in = solved.state;
  const double s = in.sin_phi, co = in.cos_phi, r = st->r_m, c = st->chord_m;
  const double cl = coeffs.C_L0 + coeffs.C_L1 * in.sin_2alpha;
  const double cd = coeffs.C_D0 + coeffs.C_D1 * (1.0 - in.cos_2alpha);
  const double four_pi_r_f = 4.0 * std::numbers::pi * r * in.tip_loss;
  const double v = four_pi_r_f * r * s / (c * (cl * s + cd * co) + four_pi_r_f * s * co);
  const double q = rho_kg_per_m3 * c * st->weight_m * v * v;
  st->phi_rad = in.phi;
  st->alpha_rad = pitch_rad - in.phi;
  st->tip_loss = in.tip_loss;
  st->v_over_omega_m = v;
  st->dC_T = q * (cl * co - cd * s);
  st->dC_Q = q * r * (cl * s + cd * co);
}

}  // namespace internal

void RevolvingWingModel::SolveStations(const LiftDragCoefficients<double>& coeffs,
                                       double pitch_rad,
                                       std::vector<internal::StationSolution>* out, bool exact,
                                       const std::vector<internal::StationSolution>* hint) const {
  // u_i = C_L(β − φ_i) cos φ_i − C_D(β − φ_i) sin φ_i: shared by every station.
  const double sin_2beta = std::sin(2.0 * pitch_rad), cos_2beta = std::cos(2.0 * pitch_rad);
  double lift[internal::kInflowScanSteps + 1];
  internal::ScanLift(coeffs, sin_2beta, cos_2beta, lift);
  const bool use_hint = hint != nullptr && hint->size() == r_.size();
  out->resize(r_.size());
  for (std::size_t k = 0; k < r_.size(); ++k) {
    const internal::StationSolution* h = use_hint ? &(*hint)[k] : nullptr;
    constexpr int kAngles = internal::kInflowScanSteps + 1;
    const double* momentum = scan_momentum_.empty() ? nullptr : &scan_momentum_[k * kAngles];
    const internal::StationSolution solved =
        internal::SolveStationScan(lift, momentum, coeffs, chord_[k], r_[k], kappa_[k],
                                   geometry_.r_tip_m(), sin_2beta, cos_2beta, exact, h);
    (*out)[k] = solved;
  }
}

WingCoefficients<double> RevolvingWingModel::ApproximateCoefficients(
    const LiftDragCoefficients<double>& coeffs, double pitch_rad, double rho_kg_per_m3) const {
  thread_local std::vector<internal::StationSolution> solved;
  SolveStations(coeffs, pitch_rad, &solved, /*exact=*/false);
  return Loads(coeffs, solved, rho_kg_per_m3);
}

WingPrediction RevolvingWingModel::Predict(const LiftDragCoefficients<double>& coeffs,
                                           double pitch_rad, double rho_kg_per_m3) const {
  WingPrediction out;
  std::vector<internal::StationSolution> solved;
  SolveStations(coeffs, pitch_rad, &solved);
  for (size_t k = 0; k < r_.size(); ++k) {
    WingStation st;
    st.r_m = r_[k];
    st.chord_m = chord_[k];
    st.weight_m = weight_[k];
    internal::StationLoads(solved[k], coeffs, pitch_rad, rho_kg_per_m3, &st);
    out.C_T += st.dC_T;
    out.C_Q += st.dC_Q;
    out.stations.push_back(st);
  }
  return out;
}

WingCoefficients<double> RevolvingWingModel::ThrustTorque(
    const LiftDragCoefficients<double>& coeffs, double pitch_rad, double omega_rad_per_s,
    double rho_kg_per_m3) const {
  const WingCoefficients<double> k = Coefficients(coeffs, pitch_rad, rho_kg_per_m3);
  const double w2 = omega_rad_per_s * omega_rad_per_s;
  return {k.C_T * w2, k.C_Q * w2};
}

int ConvergedNodesPerPanel(const WingGeometry& geometry, double rel_tol) {
  // Probes span the coefficient range seen on flat wings at these Reynolds
  // numbers; they only decide the quadrature, never a fit.
  static const LiftDragCoefficients<double> kProbes[] = {
      {0.0, 1.5, 0.05, 1.0}, {0.2, 1.0, 0.1, 2.0}, {-0.1, 2.5, 0.02, 0.6}};
  static const double kPitchesDeg[] = {1.0, 10.0, 25.0, 40.0, 50.0};
  constexpr int kMaxNodes = 64;
  constexpr int kChecks = std::size(kProbes) * std::size(kPitchesDeg);
  if (!geometry.Validate().ok()) return 2;
  // Coefficients per node count, each computed once: the doubling and the
  // bisection compare the same counts more than once.
  std::map<int, RevolvingWingModel> models;
  std::map<int, std::array<std::optional<WingCoefficients<double>>, kChecks>> memo;
  auto coefficients = [&](int k, int check) {
    std::optional<WingCoefficients<double>>& slot = memo[k][check];
    if (!slot) {
      auto it = models.find(k);
      if (it == models.end()) {
        it = models.emplace(k, *RevolvingWingModel::Create(geometry, k, RevolvingWingModel::ScanTables::kYes)).first;
      }
      const auto& probe = kProbes[check / std::size(kPitchesDeg)];
      const double pitch = kPitchesDeg[check % std::size(kPitchesDeg)] * std::numbers::pi / 180.0;
      slot = it->second.Coefficients(probe, pitch);
    }
    return *slot;
  };
  auto changes_less = [&](int k) {
    for (int check = 0; check < kChecks; ++check) {
      const WingCoefficients<double> x = coefficients(k, check);
      const WingCoefficients<double> y = coefficients(2 * k, check);
      if (std::abs(y.C_T) > 0.0 && std::abs(x.C_T - y.C_T) > rel_tol * std::abs(y.C_T)) return false;
      if (std::abs(y.C_Q) > 0.0 && std::abs(x.C_Q - y.C_Q) > rel_tol * std::abs(y.C_Q)) return false;
    }
    return true;
  };
  // Doubling search, then bisection between the last failing and the first
  // passing count (the error falls monotonically with k in practice).
  int pass = 2;
  while (pass < kMaxNodes && !changes_less(pass)) pass *= 2;
  if (pass >= kMaxNodes) return kMaxNodes;
  int fail = pass / 2;
  if (fail < 2) return pass;
  while (pass - fail > 1) {
    const int mid = (pass + fail) / 2;
    if (changes_less(mid)) pass = mid; else fail = mid;
  }
  return pass;
}

Result<WingCoefficients<double>> PredictWingCoefficients(
    const WingGeometry& geometry, const LiftDragCoefficients<double>& coeffs, double pitch_rad,
    double rho_kg_per_m3) {
  Result<RevolvingWingModel> model = RevolvingWingModel::Create(geometry);
  if (!model.ok()) return model.status();
  return model->Coefficients(coeffs, pitch_rad, rho_kg_per_m3);
}

}  // namespace samara::models
