// Monte-Carlo calibration of the reported standard errors: fresh simulated
// truths per identification family, each fitted once, and the fraction of
// estimates within 1 and 2 reported SEs of their truth. Shared by the ctest
// coverage test (test/lib/sysid/coverage_test.cc, ≥ 40 truths per family)
// and the benchmark (test/benchmarks/sysid/sysid_coverage.cc, 200 truths).
//
// Every truth and every noise draw comes from std::mt19937_64 seeded with
// the trial's seed, so a trial is reproducible by its seed alone.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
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
#include "test/support/synthetic_bench.h"

namespace samara::sysid::coverage {

/// One fitted parameter of one trial against its truth.
struct Draw {
  std::string name;
  double truth = 0.0;
  double value = 0.0;
  double se = 0.0;
};

struct Trial {
  bool ok = false;
  std::string failure;  ///< why the fit was refused, when !ok
  std::vector<Draw> draws;
};

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : rng_(seed) {}
  double Uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng_); }
  double Normal() { return n01_(rng_); }
  int Integer(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng_); }

 private:
  std::mt19937_64 rng_;
  std::normal_distribution<double> n01_{0.0, 1.0};
};

// ---------------------------------------------------------------- wing

/// Six random wings: root 20–40 mm, tip 120–220 mm, two or three stations
/// with chords 15–90 mm (rectangular, tapered, widening or kinked).
inline std::vector<models::WingGeometry> RandomWings(Rng& rng) {
  std::vector<models::WingGeometry> wings;
  for (int w = 1; w <= 6; ++w) {
    const double root = rng.Uniform(0.02, 0.04), tip = rng.Uniform(0.12, 0.22);
    std::vector<double> r = {root}, c = {rng.Uniform(0.015, 0.09)};
    if (rng.Integer(0, 1) == 1) {
      r.push_back(root + rng.Uniform(0.3, 0.7) * (tip - root));
      c.push_back(rng.Uniform(0.015, 0.09));
    }
    r.push_back(tip);
    c.push_back(rng.Uniform(0.015, 0.09));
    wings.push_back(*models::WingGeometry::FromStations("w" + std::to_string(w), r, c));
  }
  return wings;
}

/// A random flat-wing lift/drag set, clear of the fit's bounds.
inline models::LiftDragCoefficients<double> RandomLiftDrag(Rng& rng) {
  return {rng.Uniform(-0.2, 0.4), rng.Uniform(1.0, 2.5), rng.Uniform(0.02, 0.2),
          rng.Uniform(0.5, 2.0)};
}

/// A random lift/drag problem as `sysid wing` sees it: six random wings,
/// the 29 configurations of the example dataset (their wings' names and
/// pitches), and each configuration's C_T, C_Q with standard errors from
/// `sysid ctcq`'s fit of five speeds × 3 repeats with the example dataset's
/// per-point noise.
struct WingProblem {
  models::LiftDragCoefficients<double> truth;
  std::vector<models::WingGeometry> wings;
  std::vector<ConfigurationCoefficients> ctcq;
  std::string failure;  ///< when the ctcq fit refused the points
};

inline WingProblem RandomWingProblem(std::uint64_t seed, const testing::WingNoise& noise = {}) {
  Rng rng(seed);
  WingProblem problem;
  problem.wings = RandomWings(rng);
  problem.truth = RandomLiftDrag(rng);
  std::vector<testing::WingCoefficientRow> exact;
  for (const testing::WingConfigRow& c : testing::PaperLikeConfigurations()) {
    const auto& g = problem.wings[c.wing[1] - '1'];
    const auto model = *models::RevolvingWingModel::Create(g);
    const auto k = model.Coefficients(problem.truth, testing::DegToRad(c.beta_deg), testing::kRho);
    exact.push_back({c.config, c.wing, c.beta_deg, k.C_T, k.C_Q});
  }
  Result<std::vector<ConfigurationCoefficients>> cc = FitAllConfigurations(
      testing::ToSysid(testing::SyntheticWingPointsFrom(exact, seed ^ 0x5eed, noise)));
  if (cc.ok()) {
    problem.ctcq = std::move(cc).value();
  } else {
    problem.failure = cc.status().ToString();
  }
  return problem;
}

struct WingTrialOptions {
  /// Carry each configuration's C_T/C_Q standard errors from the ctcq fit
  /// into the lift/drag fit (the `sysid ctcq --out` columns).
  bool use_ctcq_se = true;
  testing::WingNoise noise;  ///< the example dataset's per-point noise
  LiftDragFitOptions fit;
};

/// RandomWingProblem, then the lift/drag fit.
inline Trial WingTrial(std::uint64_t seed, const WingTrialOptions& options = {}) {
  const WingProblem problem = RandomWingProblem(seed, options.noise);
  const models::LiftDragCoefficients<double>& truth = problem.truth;
  Trial trial;
  if (!problem.failure.empty()) {
    trial.failure = problem.failure;
    return trial;
  }
  std::vector<WingConfiguration> configs;
  for (const ConfigurationCoefficients& c : problem.ctcq) {
    WingConfiguration w{c.config, c.wing, c.pitch_rad, c.fit.C_T.value, c.fit.C_Q.value};
    if (options.use_ctcq_se) {
      w.C_T_se = c.fit.C_T.se;
      w.C_Q_se = c.fit.C_Q.se;
    }
    configs.push_back(w);
  }
  Result<LiftDragFit> fit = FitLiftDragCoefficients(configs, problem.wings, options.fit);
  if (!fit.ok()) {
    trial.failure = fit.status().ToString();
    return trial;
  }
  if (!fit->identification.identified()) {
    trial.failure = fit->identification.reason;
    return trial;
  }
  trial.ok = true;
  trial.draws = {{"C_L0", truth.C_L0, fit->C_L0.value, fit->C_L0.se},
                 {"C_L1", truth.C_L1, fit->C_L1.value, fit->C_L1.se},
                 {"C_D0", truth.C_D0, fit->C_D0.value, fit->C_D0.se},
                 {"C_D1", truth.C_D1, fit->C_D1.value, fit->C_D1.se}};
  return trial;
}

// ---------------------------------------------------------------- motor

/// Random k_m, R_m; the example dataset's design (three propellers × five
/// voltages 0.1–3.0 V) and noise (tachometer 25 rad/s, current 0.5 % + 2 mA).
inline Trial MotorTrial(std::uint64_t seed) {
  Rng rng(seed);
  const models::MotorConstants motor{rng.Uniform(4e-4, 1e-3), rng.Uniform(0.5, 1.5)};
  const testing::MotorNoise noise;
  std::vector<MotorPoint> points;
  for (double scale : {0.8, 0.9, 1.0}) {
    auto p = testing::PaperPropeller();
    p.c1 *= scale;
    p.c3 *= scale;
    for (double u : {0.1, 0.8, 1.5, 2.2, 3.0}) {
      const auto s = *models::SolveMotorPropeller(motor, p, testing::PaperPropellerSpec(), u, 0.0);
      const double i_sd = noise.current_rel_sd * s.current_A + noise.current_abs_sd_A;
      points.push_back({u, s.current_A + i_sd * rng.Normal(),
                        s.omega_rad_per_s + noise.omega_sd_rad_per_s * rng.Normal()});
    }
  }
  Trial trial;
  Result<MotorFit> fit = FitMotorConstants(points);
  if (!fit.ok() || !fit->identification.identified()) {
    trial.failure = fit.ok() ? fit->identification.reason : fit.status().ToString();
    return trial;
  }
  trial.ok = true;
  trial.draws = {{"k_m", motor.k_m_V_s_per_rad, fit->k_m.value, fit->k_m.se},
                 {"R_m", motor.R_m_ohm, fit->R_m.value, fit->R_m.se}};
  return trial;
}

// ---------------------------------------------------------------- tare

/// Random k_d; eleven speeds 2–30 rad/s, τ_z noise 0.1 mN·m (the example).
inline Trial TareTrial(std::uint64_t seed) {
  Rng rng(seed);
  const double k_d = rng.Uniform(0.5e-5, 5e-5);
  std::vector<TarePoint> points;
  for (int k = 0; k < 11; ++k) {
    const double w = 2.0 + 2.8 * k;
    points.push_back({w, -k_d * w * w + 1e-4 * rng.Normal()});
  }
  Trial trial;
  Result<PlatformDragFit> fit = FitPlatformDrag(points);
  if (!fit.ok() || !fit->identification.identified()) {
    trial.failure = fit.ok() ? fit->identification.reason : fit.status().ToString();
    return trial;
  }
  trial.ok = true;
  trial.draws = {{"k_d", k_d, fit->k_d.value, fit->k_d.se}};
  return trial;
}

// ---------------------------------------------------------------- propeller

/// The paper-like propeller with each coefficient scaled by a random factor.
inline models::PropellerCoefficients<double> RandomPropeller(Rng& rng) {
  models::PropellerCoefficients<double> p = testing::PaperPropeller();
  p.c1 *= rng.Uniform(0.7, 1.3);
  p.c2 *= rng.Uniform(0.8, 1.2);
  p.c3 *= rng.Uniform(0.7, 1.3);
  p.kappa_p *= rng.Uniform(0.7, 1.3);
  return p;
}

/// The paper's 95-point design (seven static voltages, 1.94 V and 2.75 V at
/// 0–11 m/s), the example's noise (thrust 2.6 mN, tachometer 25 rad/s).
inline std::vector<std::pair<double, double>> PaperPropellerDesign() {
  std::vector<std::pair<double, double>> uv;
  for (double u : {0.5, 1.0, 1.5, 1.94, 2.25, 2.75, 3.0}) {
    for (int r = 0; r < 3; ++r) uv.push_back({u, 0.0});
  }
  uv.push_back({3.0, 0.0});
  uv.push_back({3.0, 0.0});
  for (double u : {1.94, 2.75}) {
    for (int v = 0; v <= 11; ++v) {
      for (int r = 0; r < 3; ++r) uv.push_back({u, static_cast<double>(v)});
    }
  }
  return uv;
}

inline void AddPropellerDraws(const models::PropellerCoefficients<double>& truth, const Estimate& c1,
                              const Estimate& c2, const Estimate& c3, const Estimate& kappa_p,
                              Trial* trial) {
  trial->draws = {{"c1", truth.c1, c1.value, c1.se},
                  {"c2", truth.c2, c2.value, c2.se},
                  {"c3", truth.c3, c3.value, c3.se},
                  {"kappa_p", truth.kappa_p, kappa_p.value, kappa_p.se}};
}

/// Motor-driven (`sysid prop --motor`): thrust only or thrust and ω.
inline Trial PropMotorTrial(std::uint64_t seed, bool with_omega) {
  Rng rng(seed);
  const models::PropellerCoefficients<double> truth = RandomPropeller(rng);
  const models::MotorConstants motor = testing::PaperMotor();
  const models::PropellerSpec spec = testing::PaperPropellerSpec();
  std::vector<MotorPropellerPoint> points;
  for (const auto& [u, v] : PaperPropellerDesign()) {
    const auto s = *models::SolveMotorPropeller(motor, truth, spec, u, v);
    MotorPropellerPoint p{u, v, s.thrust_N + 2.6e-3 * rng.Normal(), std::nullopt};
    const double omega = s.omega_rad_per_s + 25.0 * rng.Normal();
    if (with_omega) p.omega_rad_per_s = omega;
    points.push_back(p);
  }
  PropellerFitOptions options;
  options.spec = spec;
  Trial trial;
  Result<MotorPropellerFit> fit = FitMotorPropeller(points, motor, options);
  if (!fit.ok() || !fit->identification.identified()) {
    trial.failure = fit.ok() ? fit->identification.reason : fit.status().ToString();
    return trial;
  }
  trial.ok = true;
  AddPropellerDraws(truth, fit->c1, fit->c2, fit->c3, fit->kappa_p, &trial);
  return trial;
}

/// Measured speed (`sysid prop` without --motor): the same operating points,
/// thrust noise 2.6 mN and shaft-torque noise 10 µN·m (the database example);
/// without torque only c1, c2 are fitted.
inline Trial PropDatabaseTrial(std::uint64_t seed, bool with_torque = true) {
  Rng rng(seed);
  const models::PropellerCoefficients<double> truth = RandomPropeller(rng);
  const models::PropellerSpec spec = testing::PaperPropellerSpec();
  std::vector<PropellerPoint> points;
  for (const auto& [u, v] : PaperPropellerDesign()) {
    const auto s = *models::SolveMotorPropeller(testing::PaperMotor(), truth, spec, u, v);
    const double w = s.omega_rad_per_s;
    points.push_back({w, v, models::PropellerThrustN(truth, w, v, spec) + 2.6e-3 * rng.Normal(),
                      models::PropellerTorqueNm(truth, w, v, spec) + 1e-5 * rng.Normal()});
  }
  PropellerFitOptions options;
  options.spec = spec;
  Trial trial;
  if (!with_torque) {
    for (PropellerPoint& p : points) p.torque_N_m.reset();
  }
  Result<PropellerFit> fit = FitPropeller(points, options);
  if (!fit.ok() || !fit->identification.identified()) {
    trial.failure = fit.ok() ? fit->identification.reason : fit.status().ToString();
    return trial;
  }
  trial.ok = true;
  if (with_torque) {
    AddPropellerDraws(truth, fit->c1, fit->c2, *fit->c3, *fit->kappa_p, &trial);
  } else {
    trial.draws = {{"c1", truth.c1, fit->c1.value, fit->c1.se},
                   {"c2", truth.c2, fit->c2.value, fit->c2.se}};
  }
  return trial;
}

// ---------------------------------------------------------------- tally

struct CoverageRow {
  std::string parameter;  ///< "all" for the family's pooled row
  int n = 0;
  double within_1se = 0.0;  ///< fraction with |value − truth| < 1 SE
  double within_2se = 0.0;
  double rms_z = 0.0;       ///< RMS of (value − truth)/SE (1 when calibrated)
  double mean_z = 0.0;      ///< mean of (value − truth)/SE (0 when unbiased)
};

struct Coverage {
  int trials = 0;
  int refused = 0;  ///< fits that reported not identified (not counted)
  std::vector<std::string> failures;
  std::vector<CoverageRow> rows;  ///< per parameter, then "all"
};

inline Coverage Tally(const std::vector<Trial>& trials) {
  Coverage out;
  out.trials = static_cast<int>(trials.size());
  std::vector<std::string> order;
  std::map<std::string, std::vector<double>> z;
  for (const Trial& t : trials) {
    if (!t.ok) {
      ++out.refused;
      out.failures.push_back(t.failure);
      continue;
    }
    for (const Draw& d : t.draws) {
      if (!z.count(d.name)) order.push_back(d.name);
      z[d.name].push_back((d.value - d.truth) / d.se);
    }
  }
  auto row = [](const std::string& name, const std::vector<double>& zs) {
    CoverageRow r;
    r.parameter = name;
    r.n = static_cast<int>(zs.size());
    double ss = 0.0;
    for (double v : zs) {
      r.within_1se += std::abs(v) < 1.0;
      r.within_2se += std::abs(v) < 2.0;
      ss += v * v;
      r.mean_z += v;
    }
    if (r.n > 0) {
      r.within_1se /= r.n;
      r.within_2se /= r.n;
      r.rms_z = std::sqrt(ss / r.n);
      r.mean_z /= r.n;
    }
    return r;
  };
  std::vector<double> all;
  for (const std::string& name : order) {
    out.rows.push_back(row(name, z[name]));
    all.insert(all.end(), z[name].begin(), z[name].end());
  }
  out.rows.push_back(row("all", all));
  return out;
}

}  // namespace samara::sysid::coverage
