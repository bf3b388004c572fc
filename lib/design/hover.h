// The hover problem of docs/models.md §8 for one design: the identified models,
// the design vector Θ = {r_m, β, r_root, r_tip, γ_0..γ_6}, and the steady
// hover that follows from them.
//
// Hover fixes the revolving speed, C_T(Θ) Ω² = m(Θ) g; yaw balance fixes
// the propellers' thrust, C_Q(Θ) Ω² = n r_m t_p(u_m, Ω r_m) (n = 2 motors),
// and through the motor–propeller steady state (docs/models.md §5) the voltage
// u_m and the electrical power P_i = n u_m i.
#pragma once

#include <string>
#include <vector>

#include "lib/common/status.h"
#include "lib/design/mass_model.h"
#include "lib/models/dc_motor.h"
#include "lib/models/lift_drag.h"
#include "lib/models/propeller.h"
#include "lib/models/revolving_wing.h"
#include "lib/models/wing_geometry.h"

namespace samara::design {

inline constexpr double kStandardGravity = 9.80665;

/// The identified models and the air the design flies in.
struct DesignModels {
  models::LiftDragCoefficients<double> lift_drag;
  models::MotorConstants motor;
  models::PropellerCoefficients<double> propeller;
  double propeller_radius_m = 0.02;
  double rho_kg_per_m3 = models::kAirDensity20C;  ///< wings and propellers alike
  double g_m_per_s2 = kStandardGravity;

  models::PropellerSpec propeller_spec() const { return {propeller_radius_m, rho_kg_per_m3}; }
};

/// OK when the motor, propeller and air are valid (lib/models' checks) and g > 0.
Status ValidateDesignModels(const DesignModels& models);

/// Θ: motor radius, pitch, root and tip radii and the chord polynomial
/// c(r) = Σ γ_i r^i (m), i = 0..6.
struct VehicleDesign {
  double r_m = 0.0;
  double beta_rad = 0.0;
  double r_root_m = 0.0;
  double r_tip_m = 0.0;
  std::vector<double> gamma;
};

/// Motor–propeller steady state of one of the n motors.
struct PropulsionState {
  double u_m_V = 0.0;
  double omega_rad_per_s = 0.0;  ///< propeller speed
  double thrust_N = 0.0;         ///< t_p of one propeller
  double current_A = 0.0;        ///< one motor
  double power_W = 0.0;          ///< all motors: n u_m i
};

/// The steady hover of one design.
struct HoverState {
  double C_T = 0.0;  ///< N·s² (wing pair)
  double C_Q = 0.0;  ///< N·m·s²
  MassBreakdown mass;
  double omega_rad_per_s = 0.0;    ///< revolving speed from C_T Ω² = m g
  double v_s_m_per_s = 0.0;        ///< Ω r_m, the propellers' free stream
  double thrust_required_N = 0.0;  ///< per propeller: C_Q Ω² / (n r_m)
  PropulsionState propulsion;
  /// (C_T Ω² − m g) / (m g) and (n r_m t_p − C_Q Ω²) / (C_Q Ω²).
  double hover_residual = 0.0;
  double yaw_residual = 0.0;
  // Planform.
  double area_m2 = 0.0;  ///< one wing
  double aspect_ratio = 0.0;
  double max_chord_m = 0.0;
  double max_chord_r_m = 0.0;
  double min_chord_m = 0.0;
  int wing_stations = 0;  ///< quadrature stations of the C_T, C_Q integral
};

/// α(r) and the sectional load along the span (fig. S5).
struct SpanStation {
  double r_m = 0.0;
  double chord_m = 0.0;
  bool loaded = false;
  double alpha_rad = 0.0;
  double phi_rad = 0.0;
  double lift_N_per_m = 0.0;  ///< thrust per metre of span of one wing at the hover Ω
};

/// Evaluates designs for one set of models, vehicle and quadrature.
class HoverModel {
 public:
  /// wing_nodes: Gauss nodes of the C_T, C_Q integral (polynomial wings have
  /// one panel; 16 changes C_T, C_Q by < 1e-7 against 256 on paper-like
  /// planforms).
  HoverModel(DesignModels models, MassModel mass, int wing_nodes = 16)
      : models_(std::move(models)), mass_(std::move(mass)), wing_nodes_(wing_nodes) {}

  const DesignModels& models() const { return models_; }
  const MassModel& mass_model() const { return mass_; }
  int wing_nodes() const { return wing_nodes_; }

  /// The wing of `design` as a lib/models geometry (validated: finite,
  /// r_tip > r_root ≥ 0, c ≥ 0 and not all zero).
  Result<models::WingGeometry> Wing(const VehicleDesign& design) const;

  /// The wing's C_T, C_Q (the costly part of a hover), so that callers
  /// that vary only r_m or u_m can reuse it.
  struct WingAero {
    models::WingGeometry geometry;
    double C_T = 0.0, C_Q = 0.0;
    int stations = 0;
  };
  /// The planform's quadrature, reusable across pitch angles.
  Result<models::RevolvingWingModel> WingModel(const VehicleDesign& design) const;
  Result<WingAero> Aero(const VehicleDesign& design) const;
  Result<WingAero> Aero(const VehicleDesign& design, const models::RevolvingWingModel& wing) const;

  /// Hover with the motors at u_m: yaw_residual says how far the
  /// propellers are from balancing the wing torque.
  Result<HoverState> AtVoltage(const VehicleDesign& design, double u_m_V) const;
  Result<HoverState> AtVoltage(const VehicleDesign& design, const WingAero& aero,
                               double u_m_V) const;

  /// Hover with u_m solved from the yaw balance (yaw_residual ≈ 1e-15);
  /// u_m is not limited here: compare it with the supply's limits.
  Result<HoverState> Trimmed(const VehicleDesign& design) const;
  Result<HoverState> Trimmed(const VehicleDesign& design, const WingAero& aero) const;

  /// The span from root to tip at `stations` equally spaced radii, at the
  /// hover of `design` (the tip is taken 1e-4 of the span inside, where
  /// the element's limit is defined).
  Result<std::vector<SpanStation>> Profile(const VehicleDesign& design, int stations) const;

  /// Motor–propeller steady state at (u_m, v_s) (docs/models.md §5), ω refined
  /// by Newton steps to machine precision.
  Result<PropulsionState> PropulsionAtVoltage(double u_m_V, double v_s_m_per_s) const;
  /// The inverse: the voltage and power at which each propeller gives
  /// thrust t_p at free stream v_s (t_p from ω by a bracketed solve, then
  /// i = τ_p / k_m and u_m = R_m i + k_m ω).
  Result<PropulsionState> PropulsionForThrust(double thrust_N, double v_s_m_per_s) const;

 private:
  Result<HoverState> Common(const VehicleDesign& design, const WingAero& aero) const;

  DesignModels models_;
  MassModel mass_;
  int wing_nodes_;
};

}  // namespace samara::design
