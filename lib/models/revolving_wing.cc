#include "lib/models/revolving_wing.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>
#include <numbers>

#include "lib/models/gauss_legendre.h"
#include "lib/models/root_finding.h"

namespace samara::models {
namespace internal {
namespace {

// Scan step for the smallest root. The inflow angle of a lifting element is
// a few degrees to a few tens; 1.875° steps with an early stop cost ~5–15
// evaluations and would only miss a pair of roots closer than that.
constexpr int kScanSteps = 48;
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
                                                      int nodes_per_panel) {
  SAMARA_RETURN_IF_ERROR(geometry.Validate());
  RevolvingWingModel m;
  m.geometry_ = geometry;
  m.nodes_per_panel_ =
      nodes_per_panel > 0 ? nodes_per_panel : CachedConvergedNodesPerPanel(geometry);
  BuildQuadrature(geometry, m.nodes_per_panel_, m.r_, m.weight_, m.chord_);
  return m;
}

WingPrediction RevolvingWingModel::Predict(const LiftDragCoefficients<double>& coeffs,
                                           double pitch_rad, double rho_kg_per_m3) const {
  WingPrediction out;
  const double r_tip = geometry_.r_tip_m();
  for (size_t k = 0; k < r_.size(); ++k) {
    WingStation st;
    st.r_m = r_[k];
    st.chord_m = chord_[k];
    st.weight_m = weight_[k];
    const internal::InflowRoot root =
        internal::SolveInflowAngle(coeffs, chord_[k], r_[k], r_tip, pitch_rad);
    st.loaded = root.loaded;
    if (root.loaded) {
      const double phi = root.phi_rad, s = std::sin(phi), co = std::cos(phi);
      const double alpha = pitch_rad - phi;
      const double cl = coeffs.Lift(alpha), cd = coeffs.Drag(alpha);
      const double f = internal::TipLoss(phi, r_[k], r_tip);
      const double four_pi_r_f = 4.0 * std::numbers::pi * r_[k] * f;
      const double v =
          four_pi_r_f * r_[k] * s / (chord_[k] * (cl * s + cd * co) + four_pi_r_f * s * co);
      const double q = rho_kg_per_m3 * chord_[k] * v * v * weight_[k];
      st.phi_rad = phi;
      st.alpha_rad = alpha;
      st.tip_loss = f;
      st.v_over_omega_m = v;
      st.dC_T = q * (cl * co - cd * s);
      st.dC_Q = q * r_[k] * (cl * s + cd * co);
      out.C_T += st.dC_T;
      out.C_Q += st.dC_Q;
    }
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
  if (!geometry.Validate().ok()) return 2;
  auto changes_less = [&](int k) {
    const RevolvingWingModel a = *RevolvingWingModel::Create(geometry, k);
    const RevolvingWingModel b = *RevolvingWingModel::Create(geometry, 2 * k);
    for (const auto& probe : kProbes) {
      for (double pitch_deg : kPitchesDeg) {
        const double pitch = pitch_deg * std::numbers::pi / 180.0;
        const WingCoefficients<double> x = a.Coefficients(probe, pitch);
        const WingCoefficients<double> y = b.Coefficients(probe, pitch);
        if (std::abs(y.C_T) > 0.0 && std::abs(x.C_T - y.C_T) > rel_tol * std::abs(y.C_T)) return false;
        if (std::abs(y.C_Q) > 0.0 && std::abs(x.C_Q - y.C_Q) > rel_tol * std::abs(y.C_Q)) return false;
      }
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
