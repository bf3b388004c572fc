// Revolving wing pair: blade elements + general momentum theory with swirl
// and Prandtl tip loss (docs/models.md §1). T = C_T Ω², Q = C_Q Ω² exactly.
#pragma once

#include <cmath>
#include <cstddef>
#include <numbers>
#include <type_traits>
#include <vector>

#include <ceres/jet.h>

#include "lib/common/status.h"
#include "lib/models/lift_drag.h"
#include "lib/models/wing_geometry.h"

namespace samara::models {

/// Air at 20 °C, kg/m³ (the default of every ρ setting).
inline constexpr double kAirDensity20C = 1.204;

/// C_T in N·s², C_Q in N·m·s² (both wings of the pair).
template <typename T = double>
struct WingCoefficients {
  T C_T{};
  T C_Q{};
};

/// The solved state of one blade element (fig. S5).
struct WingStation {
  double r_m = 0.0;
  double chord_m = 0.0;
  double weight_m = 0.0;        ///< quadrature weight (dr)
  bool loaded = false;          ///< false where g(0⁺) ≤ 0: the element carries no load
  double phi_rad = 0.0;         ///< inflow angle, smallest root of g on (0, π/2)
  double alpha_rad = 0.0;       ///< β − φ
  double tip_loss = 1.0;        ///< F(r, φ)
  double v_over_omega_m = 0.0;  ///< V/Ω
  double dC_T = 0.0;            ///< contribution to C_T (already × weight)
  double dC_Q = 0.0;
};

struct WingPrediction {
  double C_T = 0.0;
  double C_Q = 0.0;
  std::vector<WingStation> stations;  ///< root → tip
};

namespace internal {

// g(φ) = c [C_L(β−φ) cos φ − C_D(β−φ) sin φ] − 4π r F(r, φ) sin² φ, the
// thrust balance of blade element and momentum theory with V eliminated.
template <typename S>
S TipLoss(const S& phi, double r, double r_tip) {
  using std::acos;
  using std::exp;
  using std::sin;
  if (r <= 0.0) return S(1.0);
  const S eps = (r_tip - r) / (r * sin(phi));
  return (2.0 / std::numbers::pi) * acos(exp(-eps));
}

template <typename S>
S InflowResidual(const S& phi, const LiftDragCoefficients<S>& k, double chord, double r,
                 double r_tip, double pitch_rad) {
  using std::cos;
  using std::sin;
  const S alpha = pitch_rad - phi;
  const S s = sin(phi);
  return chord * (k.Lift(alpha) * cos(phi) - k.Drag(alpha) * s) -
         4.0 * std::numbers::pi * r * TipLoss(phi, r, r_tip) * s * s;
}

struct InflowRoot {
  bool loaded = false;
  double phi_rad = 0.0;
  double dg_dphi = 0.0;  // at the root, for the implicit-function step
};

// Smallest root of g on (0, π/2): scan from 0⁺ to the first sign change,
// then Brent. Unloaded when g(0⁺) ≤ 0 or no sign change exists. The
// reference implementation (direct evaluations throughout); the model's own
// solve (RevolvingWingModel) finds the same root from precomputed scan
// tables and a safeguarded Newton refinement.
InflowRoot SolveInflowAngle(const LiftDragCoefficients<double>& k, double chord, double r,
                            double r_tip, double pitch_rad);

// The inflow scan: φ_0 = 1e-9 rad, φ_i = i π/96 (1.875°) up to π/2.
inline constexpr int kInflowScanSteps = 48;

// Everything one evaluation of g at φ yields: g and dg/dφ for the root
// solve, and the pieces the loads and their derivatives are made of.
struct InflowState {
  double phi = 0.0;
  double g = 0.0, dg_dphi = 0.0;
  double sin_phi = 0.0, cos_phi = 0.0;
  double sin_2alpha = 0.0, cos_2alpha = 0.0;  // α = β − φ
  double tip_loss = 1.0, dtip_loss_dphi = 0.0;
};

// A solved blade element (the model's fast path).
struct StationSolution {
  bool loaded = false;
  InflowState state;
};

// ∂/∂φ-linear "lift" of a double quantity into T: for a Jet, value + slope·dφ.
template <typename T>
T WithPhiSlope(double value, double slope, const T& dphi) {
  if constexpr (std::is_arithmetic_v<T>) {
    return value;
  } else {
    T out(value);
    out.v = slope * dphi.v;
    return out;
  }
}

template <typename T>
double Value(const T& x) {
  if constexpr (std::is_arithmetic_v<T>) {
    return x;
  } else {
    return x.a;
  }
}

// One station at any radius solved exactly as a model solves its own
// (the same scan and refinement): lib/models/wing_station.
StationSolution SolveStationAlone(const LiftDragCoefficients<double>& coeffs, double chord,
                                  double r, double r_tip, double pitch_rad);
// The state and loads of a solved station into `st` (r_m, chord_m and
// weight_m set by the caller), as RevolvingWingModel::Predict fills them.
void StationLoads(const StationSolution& solved, const LiftDragCoefficients<double>& coeffs,
                  double pitch_rad, double rho_kg_per_m3, WingStation* st);

}  // namespace internal

/// A wing geometry with its quadrature precomputed (composite Gauss–Legendre
/// over the chord-table panels), cheap to evaluate many times.
class RevolvingWingModel {
 public:
  RevolvingWingModel() = default;

  /// Whether to tabulate the momentum term at the inflow scan's angles
  /// (~50 evaluations of the tip loss per station, once): it makes each
  /// later solve several times cheaper, so it pays from ~10 evaluations of
  /// the model (a fit); a model evaluated once or twice (a design point)
  /// is cheaper without. The results are the same either way.
  enum class ScanTables { kNo, kYes };

  /// nodes_per_panel ≤ 0 picks ConvergedNodesPerPanel(geometry), computed
  /// once per planform per process.
  static Result<RevolvingWingModel> Create(const WingGeometry& geometry,
                                           int nodes_per_panel = 0,
                                           ScanTables tables = ScanTables::kNo);

  const WingGeometry& geometry() const { return geometry_; }
  int nodes_per_panel() const { return nodes_per_panel_; }
  /// Total number of blade-element stations.
  int stations() const { return static_cast<int>(r_.size()); }

  /// C_T, C_Q for pitch β (rad) and density ρ. T = double or ceres::Jet:
  /// the inflow angle is solved in double and its derivative with respect
  /// to the coefficients is exact by the implicit-function theorem,
  /// φ_T = φ0 − g(φ0; θ_T) / g_φ(φ0).
  template <typename T>
  WingCoefficients<T> Coefficients(const LiftDragCoefficients<T>& coeffs, double pitch_rad,
                                   double rho_kg_per_m3 = kAirDensity20C) const;

  /// Coefficients plus the per-station state (the α(r) profile).
  WingPrediction Predict(const LiftDragCoefficients<double>& coeffs, double pitch_rad,
                         double rho_kg_per_m3 = kAirDensity20C) const;

  /// Thrust T = C_T Ω² (N) and drag torque Q = C_Q Ω² (N·m) at Ω rad/s.
  WingCoefficients<double> ThrustTorque(const LiftDragCoefficients<double>& coeffs,
                                        double pitch_rad, double omega_rad_per_s,
                                        double rho_kg_per_m3 = kAirDensity20C) const;

  /// C_T, C_Q with every inflow angle estimated by two safeguarded Newton
  /// evaluations of g from the scan's interpolation instead of a converged
  /// root: typically 1e-8 relative, within 1 % wherever C_L(β) > 0.1
  /// (worse only on nearly unloaded wings, which carry almost nothing). For
  /// ranking candidate coefficients (a fit's start grid), never a result.
  WingCoefficients<double> ApproximateCoefficients(const LiftDragCoefficients<double>& coeffs,
                                                   double pitch_rad,
                                                   double rho_kg_per_m3 = kAirDensity20C) const;

  /// The inflow state of every station for (coeffs, pitch): the smallest
  /// root of g (the same root internal::SolveInflowAngle finds, to 1e-13
  /// rad), or with exact = false the scan's interpolated estimate of it.
  /// `hint`, a previous solution of this model (nearby coefficients, same
  /// pitch), only moves the refinement's start within the same scan
  /// bracket. `out` is resized to stations() (it may be `hint`).
  void SolveStations(const LiftDragCoefficients<double>& coeffs, double pitch_rad,
                     std::vector<internal::StationSolution>* out, bool exact = true,
                     const std::vector<internal::StationSolution>* hint = nullptr) const;

  /// C_T, C_Q from stations SolveStations solved for the value part of
  /// `coeffs` (and the same pitch): what Coefficients does after its solve,
  /// for callers that keep the solution (a residual evaluated at the same
  /// coefficients for its value and then its Jacobian).
  template <typename T>
  WingCoefficients<T> CoefficientsFrom(const LiftDragCoefficients<T>& coeffs,
                                       const std::vector<internal::StationSolution>& solved,
                                       double rho_kg_per_m3 = kAirDensity20C) const {
    return Loads(coeffs, solved, rho_kg_per_m3);
  }

 private:
  template <typename T>
  WingCoefficients<T> Loads(const LiftDragCoefficients<T>& coeffs,
                            const std::vector<internal::StationSolution>& solved,
                            double rho_kg_per_m3) const;

  WingGeometry geometry_;
  int nodes_per_panel_ = 0;
  std::vector<double> r_;
  std::vector<double> weight_;
  std::vector<double> chord_;
  // (r_tip − r)/r: the tip-loss exponent is ε = kappa / sin φ.
  std::vector<double> kappa_;
  // Per station, 4π r F(r, φ_i) sin² φ_i at the kInflowScanSteps + 1 scan
  // angles (station-major): g(φ_i) = c u_i(θ, β) − table, with u_i linear
  // in θ, so the scan costs one multiply-add per angle. Empty without
  // ScanTables::kYes: the scan evaluates the term where it needs it.
  std::vector<double> scan_momentum_;
};

/// Smallest Gauss nodes per chord-table panel (each wing quadrature doubles
/// from 2) such that doubling it changes C_T and C_Q by less than rel_tol,
/// checked over a set of generic probe coefficients and pitches 5°–50°.
int ConvergedNodesPerPanel(const WingGeometry& geometry, double rel_tol = 1e-4);

/// One-shot convenience: builds the model and evaluates it.
Result<WingCoefficients<double>> PredictWingCoefficients(
    const WingGeometry& geometry, const LiftDragCoefficients<double>& coeffs, double pitch_rad,
    double rho_kg_per_m3 = kAirDensity20C);

template <typename T>
WingCoefficients<T> RevolvingWingModel::Coefficients(const LiftDragCoefficients<T>& coeffs,
                                                     double pitch_rad,
                                                     double rho_kg_per_m3) const {
  const LiftDragCoefficients<double> k0{internal::Value(coeffs.C_L0), internal::Value(coeffs.C_L1),
                                        internal::Value(coeffs.C_D0), internal::Value(coeffs.C_D1)};
  thread_local std::vector<internal::StationSolution> solved;
  SolveStations(k0, pitch_rad, &solved);
  return Loads(coeffs, solved, rho_kg_per_m3);
}

template <typename T>
WingCoefficients<T> RevolvingWingModel::Loads(
    const LiftDragCoefficients<T>& coeffs, const std::vector<internal::StationSolution>& solved,
    double rho_kg_per_m3) const {
  WingCoefficients<T> out{T(0.0), T(0.0)};
  for (size_t k = 0; k < r_.size(); ++k) {
    if (!solved[k].loaded) continue;
    const internal::InflowState& st = solved[k].state;
    const double r = r_[k], c = chord_[k];
    T dphi{};  // unused for double (the slope helpers ignore it)
    if constexpr (!std::is_arithmetic_v<T>) {
      // Implicit-function theorem on g(φ; θ) = 0: dφ/dθ = −g_θ / g_φ, with
      // g_θ = c (cos φ, sin 2α cos φ, −sin φ, −(1 − cos 2α) sin φ).
      const double scale = -c / st.dg_dphi;
      dphi = T(0.0);
      dphi.v = scale * (st.cos_phi * coeffs.C_L0.v + st.sin_2alpha * st.cos_phi * coeffs.C_L1.v -
                        st.sin_phi * coeffs.C_D0.v -
                        (1.0 - st.cos_2alpha) * st.sin_phi * coeffs.C_D1.v);
    }
    // d sin 2α/dφ = −2 cos 2α and d cos 2α/dφ = 2 sin 2α (α = β − φ).
    const T s = internal::WithPhiSlope<T>(st.sin_phi, st.cos_phi, dphi);
    const T co = internal::WithPhiSlope<T>(st.cos_phi, -st.sin_phi, dphi);
    const T sin_2a = internal::WithPhiSlope<T>(st.sin_2alpha, -2.0 * st.cos_2alpha, dphi);
    const T cos_2a = internal::WithPhiSlope<T>(st.cos_2alpha, 2.0 * st.sin_2alpha, dphi);
    const T f = internal::WithPhiSlope<T>(st.tip_loss, st.dtip_loss_dphi, dphi);
    const T cl = coeffs.C_L0 + coeffs.C_L1 * sin_2a;
    const T cd = coeffs.C_D0 + coeffs.C_D1 * (1.0 - cos_2a);
    const T four_pi_r_f = (4.0 * std::numbers::pi * r) * f;
    const T v = four_pi_r_f * r * s / (c * (cl * s + cd * co) + four_pi_r_f * s * co);
    const T q = (rho_kg_per_m3 * c * weight_[k]) * v * v;
    out.C_T += q * (cl * co - cd * s);
    out.C_Q += q * r * (cl * s + cd * co);
  }
  return out;
}

}  // namespace samara::models
