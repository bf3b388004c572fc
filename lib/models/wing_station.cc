#include "lib/models/wing_station.h"

namespace samara::models {

WingStation SolveWingStation(const WingGeometry& geometry,
                             const LiftDragCoefficients<double>& coeffs, double pitch_rad,
                             double r_m, double rho_kg_per_m3) {
  WingStation st;
  st.r_m = r_m;
  st.chord_m = geometry.ChordAt(r_m);
  st.weight_m = 1.0;
  // ChordAt is 0 outside [r_root, r_tip] and the solve refuses r ≥ r_tip,
  // so such elements come back unloaded. The solve is the model's own.
  const internal::StationSolution solved = internal::SolveStationAlone(
      coeffs, st.chord_m, r_m, geometry.r_tip_m(), pitch_rad);
  internal::StationLoads(solved, coeffs, pitch_rad, rho_kg_per_m3, &st);
  return st;
}

}  // namespace samara::models
