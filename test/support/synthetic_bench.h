// Header-only synthetic bench: paper-like wing geometries and
// configurations, and seeded noisy datasets for every identification, made
// with the forward models of lib/models and the docs/models.md §10 truths.
//
// Rows are plain structs whose fields are named like the CSV columns of
// docs/cli.md, so writing an example dataset is one loop. Everything is
// deterministic given the seed (std::mt19937_64 + std::normal_distribution
// of libstdc++). Users link samara::models (and samara::sysid for the To*
// converters).
#pragma once

#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "lib/models/dc_motor.h"
#include "lib/models/lift_drag.h"
#include "lib/models/propeller.h"
#include "lib/models/revolving_wing.h"
#include "lib/models/wing_geometry.h"
#include "lib/sysid/lift_drag_fit.h"
#include "lib/sysid/motor_fit.h"
#include "lib/sysid/platform_drag_fit.h"
#include "lib/sysid/propeller_fit.h"
#include "lib/sysid/thrust_torque_fit.h"

namespace samara::testing {

// ---- Truths (docs/models.md §10) -------------------------------------------------

inline constexpr double kRho = 1.204;
inline models::MotorConstants PaperMotor() { return {6.58e-4, 0.87}; }
inline models::LiftDragCoefficients<double> PaperLiftDrag() { return {0.10, 1.70, 0.0437, 1.106}; }
inline models::PropellerCoefficients<double> PaperPropeller() {
  return {6.23e-8, 0.535, 2.32e-10, 1.2};
}
inline models::PropellerSpec PaperPropellerSpec() { return {0.02, kRho}; }
/// Platform drag of the propeller turntable. Not in the paper; chosen so the
/// platform alone takes ~7 mN·m at the hover speed 18.8 rad/s.
inline constexpr double kPaperPlatformDrag_N_m_s2 = 2.0e-5;
inline constexpr double kPropellerArm_m = 0.247;

inline double DegToRad(double deg) { return deg * std::numbers::pi / 180.0; }

// ---- Geometry ----------------------------------------------------------------

struct GeometryRow {  // W.csv: wing,r,chord
  std::string wing;
  double r = 0.0;
  double chord = 0.0;
};

/// Six wings, AR 1.6–5.7, ~10–20 cm: w1 widens to a wide tip and w2 tapers
/// to a sharp one (the paper's nos. 1 and 2, for the tip loss), w3/w4/w6
/// rectangular, w5 tapered.
inline std::vector<GeometryRow> PaperLikeGeometryRows() {
  return {
      {"w1", 0.030, 0.040}, {"w1", 0.180, 0.090},                        // AR 2.31, wide tip
      {"w2", 0.030, 0.060}, {"w2", 0.100, 0.050}, {"w2", 0.160, 0.010},  // AR 2.99, sharp tip
      {"w3", 0.030, 0.075}, {"w3", 0.150, 0.075},                        // AR 1.60
      {"w4", 0.020, 0.030}, {"w4", 0.191, 0.030},                        // AR 5.70
      {"w5", 0.030, 0.060}, {"w5", 0.200, 0.030},                        // AR 3.78, tapered
      {"w6", 0.025, 0.035}, {"w6", 0.165, 0.035},                        // AR 4.00
  };
}

inline std::vector<models::WingGeometry> GeometriesFromRows(const std::vector<GeometryRow>& rows) {
  std::vector<models::WingGeometry> out;
  for (size_t i = 0; i < rows.size();) {
    std::vector<double> r, c;
    size_t j = i;
    for (; j < rows.size() && rows[j].wing == rows[i].wing; ++j) {
      r.push_back(rows[j].r);
      c.push_back(rows[j].chord);
    }
    out.push_back(*models::WingGeometry::FromStations(rows[i].wing, r, c));
    i = j;
  }
  return out;
}

inline std::vector<models::WingGeometry> PaperLikeWings() {
  return GeometriesFromRows(PaperLikeGeometryRows());
}

struct WingConfigRow {
  std::string config;
  std::string wing;
  double beta_deg = 0.0;
};

/// 29 configurations: five pitches on w1–w5, four on w6, 0–50°.
inline std::vector<WingConfigRow> PaperLikeConfigurations() {
  const std::vector<std::pair<std::string, std::vector<double>>> pitches = {
      {"w1", {10, 20, 30, 40, 50}}, {"w2", {5, 15, 25, 35, 45}}, {"w3", {10, 20, 30, 40, 50}},
      {"w4", {0, 10, 20, 30, 40}},  {"w5", {10, 20, 30, 40, 50}}, {"w6", {15, 25, 35, 45}}};
  std::vector<WingConfigRow> out;
  for (const auto& [wing, betas] : pitches) {
    for (double b : betas) out.push_back({wing + "_b" + std::to_string(static_cast<int>(b)), wing, b});
  }
  return out;
}

// ---- Wing test: points and coefficients -----------------------------------

struct WingPointRow {  // P.csv of `sysid ctcq`: config,wing,beta_deg,omega,thrust,torque
  std::string config;
  std::string wing;
  double beta_deg = 0.0;
  double omega = 0.0;
  double thrust = 0.0;
  double torque = 0.0;
};

/// Per averaged point (20 s at 200 Hz): thrust read through the 0.150 m arm.
struct WingNoise {
  double thrust_sd_N = 0.5e-3;
  double torque_sd_N_m = 0.02e-3;
};

struct WingCoefficientRow {  // C.csv of `sysid wing`: config,wing,beta_deg,C_T,C_Q
  std::string config;
  std::string wing;
  double beta_deg = 0.0;
  double C_T = 0.0;
  double C_Q = 0.0;
};

/// The model's C_T, C_Q of the 29 configurations for `truth` (no noise).
inline std::vector<WingCoefficientRow> PaperLikeModelCoefficients(
    const models::LiftDragCoefficients<double>& truth = PaperLiftDrag()) {
  std::vector<WingCoefficientRow> out;
  std::vector<std::pair<std::string, models::RevolvingWingModel>> by_wing;
  for (const auto& w : PaperLikeWings()) by_wing.push_back({w.name(), *models::RevolvingWingModel::Create(w)});
  for (const WingConfigRow& c : PaperLikeConfigurations()) {
    for (const auto& [name, model] : by_wing) {
      if (name != c.wing) continue;
      const auto k = model.Coefficients(truth, DegToRad(c.beta_deg), kRho);
      out.push_back({c.config, c.wing, c.beta_deg, k.C_T, k.C_Q});
    }
  }
  return out;
}

/// Model coefficients plus homoscedastic scatter: SD rel_sd × the mean
/// coefficient over the configurations (the weighting Eq. 21 assumes).
/// rel_sd = 0 gives the exact model values.
inline std::vector<WingCoefficientRow> SyntheticWingCoefficients(
    std::uint64_t seed, double rel_sd_C_T = 0.02, double rel_sd_C_Q = 0.02,
    const models::LiftDragCoefficients<double>& truth = PaperLiftDrag()) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::vector<WingCoefficientRow> out = PaperLikeModelCoefficients(truth);
  double mean_t = 0.0, mean_q = 0.0;
  for (const auto& r : out) mean_t += r.C_T / out.size(), mean_q += r.C_Q / out.size();
  for (auto& r : out) {
    r.C_T += rel_sd_C_T * mean_t * n01(rng);
    r.C_Q += rel_sd_C_Q * mean_q * n01(rng);
  }
  return out;
}

/// Wing-test points for given exact coefficients: five speeds 2π…14π rad/s
/// × 3 repeats per configuration (15 points), noise per averaged point.
inline std::vector<WingPointRow> SyntheticWingPointsFrom(const std::vector<WingCoefficientRow>& exact,
                                                         std::uint64_t seed, const WingNoise& noise = {}) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::vector<WingPointRow> out;
  for (const WingCoefficientRow& c : exact) {
    for (double m : {2.0, 5.0, 8.0, 11.0, 14.0}) {
      for (int rep = 0; rep < 3; ++rep) {
        const double w = m * std::numbers::pi;
        out.push_back({c.config, c.wing, c.beta_deg, w,
                       c.C_T * w * w + noise.thrust_sd_N * n01(rng),
                       c.C_Q * w * w + noise.torque_sd_N_m * n01(rng)});
      }
    }
  }
  return out;
}

/// The 29 configurations' points for the paper-like truth (435 rows).
inline std::vector<WingPointRow> SyntheticWingPoints(std::uint64_t seed, const WingNoise& noise = {},
                                                     const models::LiftDragCoefficients<double>& truth = PaperLiftDrag()) {
  return SyntheticWingPointsFrom(PaperLikeModelCoefficients(truth), seed, noise);
}

// ---- Motor -----------------------------------------------------------------

struct MotorRow {  // M.csv: u_m,current,omega
  double u_m = 0.0;
  double current = 0.0;
  double omega = 0.0;
};

struct MotorNoise {
  double omega_sd_rad_per_s = 25.0;  ///< tachometer
  double current_rel_sd = 0.005;     ///< 0.5 % of reading …
  double current_abs_sd_A = 0.002;   ///< … + 2 mA
};

/// Three propellers (the paper-like one with c1, c3 scaled by 0.8, 0.9, 1.0)
/// × five voltages 0.1–3.0 V × `repeats`; ω, i from the steady state.
inline std::vector<MotorRow> SyntheticMotorRows(std::uint64_t seed, const MotorNoise& noise = {},
                                                int repeats = 1) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::vector<MotorRow> out;
  for (double scale : {0.8, 0.9, 1.0}) {
    auto p = PaperPropeller();
    p.c1 *= scale;
    p.c3 *= scale;
    for (double u : {0.1, 0.8, 1.5, 2.2, 3.0}) {
      const auto s = *models::SolveMotorPropeller(PaperMotor(), p, PaperPropellerSpec(), u, 0.0);
      for (int rep = 0; rep < repeats; ++rep) {
        const double i_sd = noise.current_rel_sd * s.current_A + noise.current_abs_sd_A;
        out.push_back({u, s.current_A + i_sd * n01(rng),
                       s.omega_rad_per_s + noise.omega_sd_rad_per_s * n01(rng)});
      }
    }
  }
  return out;
}

// ---- Platform tare ---------------------------------------------------------

struct TareRow {  // T.csv: omega,torque (τ_z = −k_d Ω², see platform_drag_fit.h)
  double omega = 0.0;
  double torque = 0.0;
};

/// Eleven speeds 2–30 rad/s, τ_z noise 0.1 mN·m per point.
inline std::vector<TareRow> SyntheticTareRows(std::uint64_t seed, double torque_sd_N_m = 1e-4,
                                              double k_d = kPaperPlatformDrag_N_m_s2) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::vector<TareRow> out;
  for (int k = 0; k < 11; ++k) {
    const double w = 2.0 + 2.8 * k;
    out.push_back({w, -k_d * w * w + torque_sd_N_m * n01(rng)});
  }
  return out;
}

// ---- Propeller -------------------------------------------------------------

struct PropRow {  // P.csv of `sysid prop --motor`: u_m,v_s,thrust[,omega]
  double u_m = 0.0;
  double v_s = 0.0;
  double thrust = 0.0;
  double omega = 0.0;  ///< the tachometer reading (write it only when wanted)
};

struct PropNoise {
  double thrust_sd_N = 2.6e-3;       ///< the paper's fit RMSE
  double omega_sd_rad_per_s = 25.0;  ///< tachometer
};

/// The paper's 95 points: 23 static (seven voltages 0.5–3.0 V × 3, plus two
/// more at 3.0 V) and u_m = 1.94 V, 2.75 V at v_s = 0…11 m/s × 3 repeats.
inline std::vector<PropRow> SyntheticPropRows(std::uint64_t seed, const PropNoise& noise = {}) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::vector<std::pair<double, double>> uv;
  for (double u : {0.5, 1.0, 1.5, 1.94, 2.25, 2.75, 3.0}) for (int r = 0; r < 3; ++r) uv.push_back({u, 0.0});
  uv.push_back({3.0, 0.0});
  uv.push_back({3.0, 0.0});
  for (double u : {1.94, 2.75})
    for (int v = 0; v <= 11; ++v)
      for (int r = 0; r < 3; ++r) uv.push_back({u, static_cast<double>(v)});
  std::vector<PropRow> out;
  for (const auto& [u, v] : uv) {
    const auto s = *models::SolveMotorPropeller(PaperMotor(), PaperPropeller(), PaperPropellerSpec(), u, v);
    out.push_back({u, v, s.thrust_N + noise.thrust_sd_N * n01(rng),
                   s.omega_rad_per_s + noise.omega_sd_rad_per_s * n01(rng)});
  }
  return out;
}

struct PropOmegaRow {  // P.csv of `sysid prop` without --motor: omega,v_s,thrust[,torque]
  double omega = 0.0;
  double v_s = 0.0;
  double thrust = 0.0;
  double torque = 0.0;
};

/// Same operating points with the speed measured exactly and the shaft
/// torque measured with torque_sd (default 10 µN·m, ~1.5 %).
inline std::vector<PropOmegaRow> SyntheticPropOmegaRows(std::uint64_t seed,
                                                        double thrust_sd_N = 2.6e-3,
                                                        double torque_sd_N_m = 1e-5) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::vector<PropOmegaRow> out;
  for (const PropRow& r : SyntheticPropRows(seed, {0.0, 0.0})) {
    const double w = r.omega;
    out.push_back({w, r.v_s,
                   models::PropellerThrustN(PaperPropeller(), w, r.v_s, PaperPropellerSpec()) +
                       thrust_sd_N * n01(rng),
                   models::PropellerTorqueNm(PaperPropeller(), w, r.v_s, PaperPropellerSpec()) +
                       torque_sd_N_m * n01(rng)});
  }
  return out;
}

// ---- Converters to the lib/sysid inputs --------------------------------------

inline std::vector<sysid::ConfigurationPoint> ToSysid(const std::vector<WingPointRow>& rows) {
  std::vector<sysid::ConfigurationPoint> out;
  for (const auto& r : rows) out.push_back({r.config, r.wing, DegToRad(r.beta_deg), {r.omega, r.thrust, r.torque}});
  return out;
}
inline std::vector<sysid::WingConfiguration> ToSysid(const std::vector<WingCoefficientRow>& rows) {
  std::vector<sysid::WingConfiguration> out;
  for (const auto& r : rows) out.push_back({r.config, r.wing, DegToRad(r.beta_deg), r.C_T, r.C_Q});
  return out;
}
inline std::vector<sysid::MotorPoint> ToSysid(const std::vector<MotorRow>& rows) {
  std::vector<sysid::MotorPoint> out;
  for (const auto& r : rows) out.push_back({r.u_m, r.current, r.omega});
  return out;
}
inline std::vector<sysid::TarePoint> ToSysid(const std::vector<TareRow>& rows) {
  std::vector<sysid::TarePoint> out;
  for (const auto& r : rows) out.push_back({r.omega, r.torque});
  return out;
}
inline std::vector<sysid::MotorPropellerPoint> ToSysid(const std::vector<PropRow>& rows, bool with_omega) {
  std::vector<sysid::MotorPropellerPoint> out;
  for (const auto& r : rows) {
    sysid::MotorPropellerPoint p{r.u_m, r.v_s, r.thrust, std::nullopt};
    if (with_omega) p.omega_rad_per_s = r.omega;
    out.push_back(p);
  }
  return out;
}
inline std::vector<sysid::PropellerPoint> ToSysid(const std::vector<PropOmegaRow>& rows, bool with_torque) {
  std::vector<sysid::PropellerPoint> out;
  for (const auto& r : rows) {
    sysid::PropellerPoint p{r.omega, r.v_s, r.thrust, std::nullopt};
    if (with_torque) p.torque_N_m = r.torque;
    out.push_back(p);
  }
  return out;
}

}  // namespace samara::testing
