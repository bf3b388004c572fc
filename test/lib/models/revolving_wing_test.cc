#include "lib/models/revolving_wing.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include "test/support/synthetic_bench.h"

namespace samara::models {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
const LiftDragCoefficients<double> kTruth{0.10, 1.70, 0.0437, 1.106};

RevolvingWingModel Tapered() {
  return *RevolvingWingModel::Create(
      *WingGeometry::FromStations("tapered", {0.03, 0.1, 0.2}, {0.05, 0.06, 0.03}));
}

// The solved state satisfies both thrust and both torque expressions of
// §1 (blade element = momentum) at every loaded station, and scales with Ω².
TEST(RevolvingWingTest, StationsBalanceBladeElementAndMomentum) {
  const RevolvingWingModel model = Tapered();
  const double rho = 1.204;
  for (double omega : {2 * std::numbers::pi, 14 * std::numbers::pi}) {
    const WingPrediction p = model.Predict(kTruth, 25 * kDeg, rho);
    int loaded = 0;
    for (const WingStation& s : p.stations) {
      if (!s.loaded) continue;
      ++loaded;
      const double v = s.v_over_omega_m * omega, phi = s.phi_rad;
      const double cl = kTruth.Lift(s.alpha_rad), cd = kTruth.Drag(s.alpha_rad);
      const double va = v * std::sin(phi), vt = omega * s.r_m - v * std::cos(phi);
      const double dt_bem = rho * s.chord_m * v * v * (cl * std::cos(phi) - cd * std::sin(phi));
      const double dt_mt = 4 * std::numbers::pi * rho * s.r_m * s.tip_loss * va * va;
      const double dq_bem = rho * s.chord_m * v * v * s.r_m * (cl * std::sin(phi) + cd * std::cos(phi));
      const double dq_mt = 4 * std::numbers::pi * rho * s.r_m * s.r_m * s.tip_loss * va * vt;
      EXPECT_NEAR(dt_bem, dt_mt, 1e-9 * std::abs(dt_mt));
      EXPECT_NEAR(dq_bem, dq_mt, 1e-9 * std::abs(dq_mt));
      EXPECT_NEAR(s.alpha_rad, 25 * kDeg - phi, 1e-15);
    }
    EXPECT_EQ(loaded, model.stations());
    const WingCoefficients<double> tq = model.ThrustTorque(kTruth, 25 * kDeg, omega, rho);
    EXPECT_NEAR(tq.C_T / (omega * omega), p.C_T, 1e-15 * p.C_T);
    EXPECT_NEAR(tq.C_Q / (omega * omega), p.C_Q, 1e-15 * p.C_Q);
  }
}

// φ is the smallest root of g on (0, π/2): g > 0 everywhere below it.
TEST(RevolvingWingTest, InflowAngleIsTheSmallestRoot) {
  const RevolvingWingModel model = Tapered();
  for (double beta : {5.0, 30.0, 50.0}) {
    for (const WingStation& s : model.Predict(kTruth, beta * kDeg).stations) {
      const double g = internal::InflowResidual(s.phi_rad, kTruth, s.chord_m, s.r_m, 0.2, beta * kDeg);
      EXPECT_NEAR(g, 0.0, 1e-12);
      for (int k = 1; k < 400; ++k) {
        const double phi = s.phi_rad * k / 400.0;
        ASSERT_GT(internal::InflowResidual(phi, kTruth, s.chord_m, s.r_m, 0.2, beta * kDeg), 0.0);
      }
    }
  }
}

// The model's own solve (scan tables + safeguarded Newton) finds the same
// smallest root as the reference scan + Brent of internal::SolveInflowAngle,
// station by station, on random planforms, coefficients and pitches (seed
// 31); the estimate used to rank a fit's starts is typically within 1e-5
// of the exact coefficients and within 1 % wherever the wing is loaded
// (C_L(β) > 0.1; nearly unloaded wings carry nothing to rank).
TEST(RevolvingWingTest, FastInflowSolveMatchesTheReference) {
  std::mt19937_64 rng(31);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int stations = 0, loaded = 0;
  std::vector<double> errors;
  for (int trial = 0; trial < 60; ++trial) {
    const double root = 0.01 + 0.04 * u(rng), tip = 0.1 + 0.2 * u(rng);
    const WingGeometry g = *WingGeometry::FromStations(
        "w", {root, root + 0.5 * (tip - root), tip},
        {0.01 + 0.1 * u(rng), 0.01 + 0.1 * u(rng), 0.005 + 0.1 * u(rng)});
    const RevolvingWingModel model = *RevolvingWingModel::Create(g);
    const RevolvingWingModel tabled =
        *RevolvingWingModel::Create(g, model.nodes_per_panel(), RevolvingWingModel::ScanTables::kYes);
    const LiftDragCoefficients<double> k{-0.3 + 0.8 * u(rng), 0.3 + 3.0 * u(rng),
                                         0.005 + 0.3 * u(rng), 0.1 + 3.0 * u(rng)};
    const double beta = (-5.0 + 60.0 * u(rng)) * kDeg;
    const WingPrediction p = model.Predict(k, beta);
    // With or without the scan tables, the same stations.
    const WingPrediction pt = tabled.Predict(k, beta);
    ASSERT_EQ(pt.stations.size(), p.stations.size());
    for (std::size_t i = 0; i < p.stations.size(); ++i) {
      EXPECT_EQ(pt.stations[i].loaded, p.stations[i].loaded);
      EXPECT_NEAR(pt.stations[i].phi_rad, p.stations[i].phi_rad, 1e-13);
    }
    for (const WingStation& s : p.stations) {
      const internal::InflowRoot ref = internal::SolveInflowAngle(k, s.chord_m, s.r_m, tip, beta);
      ++stations;
      ASSERT_EQ(s.loaded, ref.loaded) << "trial " << trial << " r " << s.r_m;
      if (!ref.loaded) continue;
      ++loaded;
      EXPECT_NEAR(s.phi_rad, ref.phi_rad, 1e-12) << "trial " << trial << " r " << s.r_m;
    }
    const WingCoefficients<double> exact = model.Coefficients(k, beta);
    const WingCoefficients<double> approx = tabled.ApproximateCoefficients(k, beta);
    if (k.Lift(beta) > 0.1) {
      EXPECT_NEAR(approx.C_T, exact.C_T, 1e-2 * std::abs(exact.C_T)) << trial;
      EXPECT_NEAR(approx.C_Q, exact.C_Q, 1e-2 * std::abs(exact.C_Q)) << trial;
      errors.push_back(std::abs(approx.C_T / exact.C_T - 1.0));
    }
    EXPECT_NEAR(exact.C_T, p.C_T, 1e-15 * std::abs(p.C_T) + 1e-20);
  }
  EXPECT_GT(loaded, stations / 2);
  std::sort(errors.begin(), errors.end());
  EXPECT_LT(errors[errors.size() / 2], 1e-5);
}

TEST(RevolvingWingTest, TipLossVanishesAtTheTip) {
  EXPECT_NEAR(internal::TipLoss(0.2, 0.2 - 1e-12, 0.2), 0.0, 1e-4);
  EXPECT_NEAR(internal::TipLoss(0.2, 0.05, 0.2), 1.0, 1e-6);
  double previous = 1.0;
  for (double r = 0.15; r < 0.2; r += 0.005) {
    const double f = internal::TipLoss(0.2, r, 0.2);
    EXPECT_LT(f, previous);
    previous = f;
  }
  // The outermost stations carry the tip loss.
  const WingPrediction p = Tapered().Predict(kTruth, 20 * kDeg);
  EXPECT_LT(p.stations.back().tip_loss, 0.6);
  EXPECT_GT(p.stations.front().tip_loss, 0.99);
}

TEST(RevolvingWingTest, NonLiftingElementsCarryNoLoad) {
  // C_L(β) = 0.1 + 1.7 sin 2β ≤ 0 below β ≈ −1.7°: nothing lifts.
  const WingPrediction p = Tapered().Predict(kTruth, -5 * kDeg);
  EXPECT_EQ(p.C_T, 0.0);
  EXPECT_EQ(p.C_Q, 0.0);
  for (const WingStation& s : p.stations) EXPECT_FALSE(s.loaded);
}

// The chosen station count is converged: doubling it changes C_T and C_Q by
// less than 1e-4, on every paper-like wing, at coefficients and pitches that
// are not the probes the count was chosen with.
TEST(RevolvingWingTest, ChosenStationCountIsConverged) {
  const LiftDragCoefficients<double> others[] = {kTruth, {0.3, 1.2, 0.08, 1.6}, {-0.05, 2.0, 0.03, 0.8}};
  for (const WingGeometry& g : testing::PaperLikeWings()) {
    const RevolvingWingModel a = *RevolvingWingModel::Create(g);
    const RevolvingWingModel b = *RevolvingWingModel::Create(g, 2 * a.nodes_per_panel());
    EXPECT_LE(a.stations(), 24) << g.name();
    for (const auto& k : others) {
      for (double beta : {3.0, 12.0, 27.0, 42.0, 48.0}) {
        const auto x = a.Coefficients(k, beta * kDeg), y = b.Coefficients(k, beta * kDeg);
        EXPECT_NEAR(x.C_T, y.C_T, 1e-4 * y.C_T) << g.name() << " beta " << beta;
        EXPECT_NEAR(x.C_Q, y.C_Q, 1e-4 * y.C_Q) << g.name() << " beta " << beta;
      }
    }
  }
}

TEST(RevolvingWingTest, RejectsInvalidGeometry) {
  WingGeometry empty;
  EXPECT_EQ(RevolvingWingModel::Create(empty).status().code(), StatusCode::kInvalidArgument);
}

// Derivatives through the inflow solve by the implicit-function theorem
// match central differences (absolute step 1e-5) of the double model.
TEST(RevolvingWingTest, ImplicitFunctionDerivativesMatchFiniteDifferences) {
  using J = ceres::Jet<double, 4>;
  const RevolvingWingModel model = Tapered();
  const double theta[4] = {kTruth.C_L0, kTruth.C_L1, kTruth.C_D0, kTruth.C_D1};
  for (double beta : {8.0, 25.0, 47.0}) {
    const LiftDragCoefficients<J> kj{J(theta[0], 0), J(theta[1], 1), J(theta[2], 2), J(theta[3], 3)};
    const WingCoefficients<J> c = model.Coefficients(kj, beta * kDeg);
    EXPECT_NEAR(c.C_T.a, model.Coefficients(kTruth, beta * kDeg).C_T, 1e-18);
    for (int j = 0; j < 4; ++j) {
      double plus[4], minus[4];
      std::copy(theta, theta + 4, plus);
      std::copy(theta, theta + 4, minus);
      constexpr double h = 1e-5;
      plus[j] += h;
      minus[j] -= h;
      const auto cp = model.Coefficients(LiftDragCoefficients<double>{plus[0], plus[1], plus[2], plus[3]}, beta * kDeg);
      const auto cm = model.Coefficients(LiftDragCoefficients<double>{minus[0], minus[1], minus[2], minus[3]}, beta * kDeg);
      const double dt = (cp.C_T - cm.C_T) / (2 * h), dq = (cp.C_Q - cm.C_Q) / (2 * h);
      EXPECT_NEAR(c.C_T.v[j], dt, 1e-6 * std::abs(dt) + 1e-15) << "beta " << beta << " param " << j;
      EXPECT_NEAR(c.C_Q.v[j], dq, 1e-6 * std::abs(dq) + 1e-16) << "beta " << beta << " param " << j;
      EXPECT_NE(c.C_T.v[j], 0.0);
    }
  }
}

}  // namespace
}  // namespace samara::models
