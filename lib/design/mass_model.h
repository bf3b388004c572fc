// Mass (and yaw inertia) of the vehicle as a function of the design
// (docs/models.md §8): the paper's component masses and materials, with every
// quantity it does not give (connectors, glue, rib layout, rod lengths) a
// setting. datasets/design/README.md says what was assumed and why.
#pragma once

#include <string>
#include <vector>

#include "lib/common/status.h"

namespace samara::design {

/// The vehicle's parts. Lengths in m, masses in kg, densities in kg/m³.
struct MassModel {
  // Components (Materials and Methods).
  double propeller_kg = 0.83e-3;     ///< each, one per motor
  double motor_kg = 3.72e-3;         ///< each
  double flight_board_kg = 6.36e-3;  ///< Crazyflie 2.1
  double battery_kg = 8.00e-3;       ///< 250 mAh single cell
  double payload_kg = 0.0;           ///< anything else carried (markers: 2.1 g)
  int motor_count = 2;

  // Materials.
  double carbon_fibre_density = 1550.0;
  double polyimide_density = 1420.0;  ///< Kapton
  double film_thickness_m = 75e-6;

  // Airframe: one solid carbon rod per motor, from `hub_radius_m` to r_m
  // plus `motor_overhang_m`.
  double airframe_rod_diameter_m = 1.8e-3;
  double hub_radius_m = 0.015;
  double motor_overhang_m = 0.0;

  // Each of the two wings: film of c(r) on [r_root, r_tip]; a leading-edge
  // rod from r_root − spar_root_extension_m to r_tip; ribs of the local
  // chord at the given fractions of the span (0 = root, 1 = tip).
  double spar_diameter_m = 1.8e-3;
  double spar_root_extension_m = 0.0;
  double rib_diameter_m = 1.2e-3;
  std::vector<double> rib_span_fractions = {0.0, 0.5};

  // 3D-printed connectors (resin) and adhesive: not given by the paper.
  double hub_connector_kg = 0.0;   ///< joins the rods and the board
  double wing_connector_kg = 0.0;  ///< each of two: sets the wing pitch
  double motor_mount_kg = 0.0;     ///< each
  double glue_kg = 0.0;            ///< cyanoacrylate and epoxy, in total
};

/// OK when every mass and length is finite and ≥ 0, densities and
/// diameters > 0, motor_count ≥ 1 and the rib fractions lie in [0, 1].
Status ValidateMassModel(const MassModel& model);

/// The geometry the mass depends on.
struct MassGeometry {
  double r_m = 0.0;  ///< motor radius
  double r_root_m = 0.0;
  double r_tip_m = 0.0;
  std::vector<double> gamma;  ///< chord polynomial (monomial, m)
};

struct MassItem {
  std::string name;  ///< JSON key, e.g. "wing_film"
  double mass_kg = 0.0;
  double I_z_kg_m2 = 0.0;  ///< about the rotation axis
};

struct MassBreakdown {
  std::vector<MassItem> items;
  double total_kg = 0.0;
  double I_z_kg_m2 = 0.0;  ///< planar parts about the axis; board and battery as points on it
};

/// Mass of every part of the vehicle for this geometry, and the yaw inertia.
MassBreakdown ComputeMass(const MassModel& model, const MassGeometry& geometry);

/// Mass per metre of a solid round rod.
double RodMassPerMetre(double diameter_m, double density);

}  // namespace samara::design
