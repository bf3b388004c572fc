#include "lib/models/wing_station.h"

#include <cmath>
#include <numbers>

namespace samara::models {

WingStation SolveWingStation(const WingGeometry& geometry,
                             const LiftDragCoefficients<double>& coeffs, double pitch_rad,
                             double r_m, double rho_kg_per_m3) {
  WingStation st;
  st.r_m = r_m;
  st.chord_m = geometry.ChordAt(r_m);
  st.weight_m = 1.0;
  const double r_tip = geometry.r_tip_m();
  // ChordAt is 0 outside [r_root, r_tip] and the solve refuses r ≥ r_tip,
  // so such elements come back unloaded.
  const internal::InflowRoot root =
      internal::SolveInflowAngle(coeffs, st.chord_m, r_m, r_tip, pitch_rad);
  st.loaded = root.loaded;
  if (!root.loaded) return st;
  const double phi = root.phi_rad, s = std::sin(phi), co = std::cos(phi);
  const double alpha = pitch_rad - phi;
  const double cl = coeffs.Lift(alpha), cd = coeffs.Drag(alpha);
  const double f = internal::TipLoss(phi, r_m, r_tip);
  const double four_pi_r_f = 4.0 * std::numbers::pi * r_m * f;
  const double v = four_pi_r_f * r_m * s / (st.chord_m * (cl * s + cd * co) + four_pi_r_f * s * co);
  const double q = rho_kg_per_m3 * st.chord_m * v * v;
  st.phi_rad = phi;
  st.alpha_rad = alpha;
  st.tip_loss = f;
  st.v_over_omega_m = v;
  st.dC_T = q * (cl * co - cd * s);
  st.dC_Q = q * r_m * (cl * s + cd * co);
  return st;
}

}  // namespace samara::models
