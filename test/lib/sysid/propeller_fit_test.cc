#include "lib/sysid/propeller_fit.h"

#include <cmath>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

#include "test/lib/sysid/mc_stats.h"
#include "test/support/synthetic_bench.h"

namespace samara::sysid {
namespace {

using testing_util::SpreadOf;

PropellerFitOptions PaperOptions() {
  PropellerFitOptions o;
  o.spec = testing::PaperPropellerSpec();
  return o;
}

void ExpectWithin3Se(const Estimate& e, double truth, const char* name) {
  EXPECT_LT(std::abs(e.value - truth), 3 * e.se) << name << " = " << e.value << " ± " << e.se;
}

// The paper's 95-point design (synthetic_bench.h seed 7, 2.6 mN thrust
// noise): thrust-only and thrust + ω fits recover the truth within 3 SE,
// with an RMSE at the noise level and a max thrust near 0.12 N.
TEST(MotorPropellerFitTest, RecoversPaperLikePropeller) {
  const auto rows = testing::SyntheticPropRows(7);
  const auto truth = testing::PaperPropeller();
  double max_thrust = 0.0;
  for (const auto& r : rows) max_thrust = std::max(max_thrust, r.thrust);
  EXPECT_NEAR(max_thrust, 0.12, 0.015);
  for (bool with_omega : {false, true}) {
    Result<MotorPropellerFit> fit =
        FitMotorPropeller(testing::ToSysid(rows, with_omega), testing::PaperMotor(), PaperOptions());
    ASSERT_TRUE(fit.ok()) << fit.status().ToString();
    ExpectWithin3Se(fit->c1, truth.c1, "c1");
    ExpectWithin3Se(fit->c2, truth.c2, "c2");
    ExpectWithin3Se(fit->c3, truth.c3, "c3");
    ExpectWithin3Se(fit->kappa_p, truth.kappa_p, "kappa_p");
    EXPECT_EQ(fit->n, 95);
    EXPECT_NEAR(fit->thrust.rmse, 2.6e-3, 0.6e-3);
    EXPECT_EQ(fit->omega.has_value(), with_omega);
    if (with_omega) {
      EXPECT_NEAR(fit->omega->rmse, 25.0, 6.0);
      EXPECT_NEAR(fit->omega_sigma_rad_per_s, fit->omega->rmse, 0.2 * fit->omega->rmse);
    }
  }
}

// 30 repetitions each (seeds 900…929): SEs match the spread within 1.5×.
TEST(MotorPropellerFitTest, StandardErrorsMatchMonteCarloSpread) {
  for (bool with_omega : {false, true}) {
    std::vector<std::vector<double>> value(4), se(4);
    for (int k = 0; k < 30; ++k) {
      Result<MotorPropellerFit> fit = FitMotorPropeller(
          testing::ToSysid(testing::SyntheticPropRows(900 + k), with_omega), testing::PaperMotor(), PaperOptions());
      ASSERT_TRUE(fit.ok()) << fit.status().ToString();
      const Estimate e[4] = {fit->c1, fit->c2, fit->c3, fit->kappa_p};
      for (int j = 0; j < 4; ++j) {
        value[j].push_back(e[j].value);
        se[j].push_back(e[j].se);
      }
    }
    for (int j = 0; j < 4; ++j) {
      const double ratio = SpreadOf(se[j]).mean / SpreadOf(value[j]).sd;
      EXPECT_GT(ratio, 1 / 1.5) << "param " << j << " omega " << with_omega;
      EXPECT_LT(ratio, 1.5) << "param " << j << " omega " << with_omega;
    }
  }
}

// A different propeller and motor (r_p = 5 cm, exact data): the generic
// dimensionless grid is not tuned to the paper-like values.
TEST(MotorPropellerFitTest, ConvergesFromGenericStartsOnAnotherPropeller) {
  const models::PropellerSpec spec{0.05, 1.1};
  const double r4 = std::pow(spec.radius_m, 4);
  const models::PropellerCoefficients<double> truth{0.05 * 4 * std::numbers::pi * spec.rho_kg_per_m3 * r4, 0.8,
                                                    0.1 * spec.rho_kg_per_m3 * r4 * spec.radius_m, 1.6};
  const models::MotorConstants motor{2e-3, 0.3};
  std::vector<MotorPropellerPoint> pts;
  std::vector<PropellerPoint> measured;
  for (double u : {2.0, 4.0, 6.0, 8.0}) {
    for (double v : {0.0, 3.0, 6.0, 9.0}) {
      auto s = models::SolveMotorPropeller(motor, truth, spec, u, v);
      ASSERT_TRUE(s.ok()) << s.status().ToString();
      pts.push_back({u, v, s->thrust_N, s->omega_rad_per_s});
      measured.push_back({s->omega_rad_per_s, v, s->thrust_N, s->torque_N_m});
    }
  }
  PropellerFitOptions o;
  o.spec = spec;
  Result<MotorPropellerFit> fit = FitMotorPropeller(pts, motor, o);
  ASSERT_TRUE(fit.ok()) << fit.status().ToString();
  EXPECT_NEAR(fit->c1.value, truth.c1, 1e-5 * truth.c1);
  EXPECT_NEAR(fit->c2.value, truth.c2, 1e-5);
  EXPECT_NEAR(fit->c3.value, truth.c3, 1e-5 * truth.c3);
  EXPECT_NEAR(fit->kappa_p.value, truth.kappa_p, 1e-4);
  Result<PropellerFit> direct = FitPropeller(measured, o);
  ASSERT_TRUE(direct.ok()) << direct.status().ToString();
  EXPECT_NEAR(direct->c1.value, truth.c1, 1e-5 * truth.c1);
  EXPECT_NEAR(direct->kappa_p->value, truth.kappa_p, 1e-4);
}

TEST(MotorPropellerFitTest, NelderMeadReachesTheSameOptimum) {
  const auto pts = testing::ToSysid(testing::SyntheticPropRows(8), false);
  Result<MotorPropellerFit> lm = FitMotorPropeller(pts, testing::PaperMotor(), PaperOptions());
  PropellerFitOptions o = PaperOptions();
  o.method = PropellerMethod::kNelderMead;
  Result<MotorPropellerFit> nm = FitMotorPropeller(pts, testing::PaperMotor(), o);
  ASSERT_TRUE(lm.ok());
  ASSERT_TRUE(nm.ok()) << nm.status().ToString();
  EXPECT_LE(lm->objective, nm->objective * (1 + 1e-8));
  EXPECT_NEAR(nm->c2.value, lm->c2.value, 0.1 * lm->c2.se);
}

TEST(MotorPropellerFitTest, ErrorsAreSpecific) {
  const auto pts = testing::ToSysid(testing::SyntheticPropRows(7), true);
  PropellerFitOptions zero = PaperOptions();
  zero.spec.radius_m = 0.0;
  EXPECT_EQ(FitMotorPropeller(pts, testing::PaperMotor(), zero).status().code(), StatusCode::kOutOfRange);
  std::vector<MotorPropellerPoint> few(pts.begin(), pts.begin() + 4);
  EXPECT_EQ(FitMotorPropeller(few, testing::PaperMotor(), PaperOptions()).status().code(),
            StatusCode::kInvalidArgument);
  auto nan = pts;
  nan[10].thrust_N = NAN;
  EXPECT_EQ(FitMotorPropeller(nan, testing::PaperMotor(), PaperOptions()).status().code(),
            StatusCode::kInvalidArgument);
  auto partial = pts;
  partial[3].omega_rad_per_s.reset();
  EXPECT_EQ(FitMotorPropeller(partial, testing::PaperMotor(), PaperOptions()).status().code(),
            StatusCode::kInvalidArgument);
  auto negative = pts;
  negative[5].v_s_m_per_s = -1.0;
  EXPECT_EQ(FitMotorPropeller(negative, testing::PaperMotor(), PaperOptions()).status().code(),
            StatusCode::kOutOfRange);
  EXPECT_EQ(FitMotorPropeller(pts, models::MotorConstants{6.58e-4, 0.0}, PaperOptions()).status().code(),
            StatusCode::kOutOfRange);
}

// Measured speed, no motor model (seed 9): c1, c2 from thrust alone; all
// four with torque.
TEST(PropellerFitTest, RecoversCoefficientsWithAndWithoutTorque) {
  const auto rows = testing::SyntheticPropOmegaRows(9);
  const auto truth = testing::PaperPropeller();
  Result<PropellerFit> thrust_only = FitPropeller(testing::ToSysid(rows, false), PaperOptions());
  ASSERT_TRUE(thrust_only.ok()) << thrust_only.status().ToString();
  ExpectWithin3Se(thrust_only->c1, truth.c1, "c1");
  ExpectWithin3Se(thrust_only->c2, truth.c2, "c2");
  EXPECT_FALSE(thrust_only->c3.has_value());
  EXPECT_FALSE(thrust_only->torque.has_value());
  Result<PropellerFit> both = FitPropeller(testing::ToSysid(rows, true), PaperOptions());
  ASSERT_TRUE(both.ok()) << both.status().ToString();
  ExpectWithin3Se(both->c1, truth.c1, "c1");
  ExpectWithin3Se(both->c2, truth.c2, "c2");
  ASSERT_TRUE(both->c3 && both->kappa_p && both->torque);
  ExpectWithin3Se(*both->c3, truth.c3, "c3");
  ExpectWithin3Se(*both->kappa_p, truth.kappa_p, "kappa_p");
  EXPECT_NEAR(both->torque->rmse, 1e-5, 0.3e-5);
}

// 40 repetitions (seeds 700…739).
TEST(PropellerFitTest, StandardErrorsMatchMonteCarloSpread) {
  std::vector<std::vector<double>> value(4), se(4);
  for (int k = 0; k < 40; ++k) {
    Result<PropellerFit> fit = FitPropeller(testing::ToSysid(testing::SyntheticPropOmegaRows(700 + k), true), PaperOptions());
    ASSERT_TRUE(fit.ok());
    const Estimate e[4] = {fit->c1, fit->c2, *fit->c3, *fit->kappa_p};
    for (int j = 0; j < 4; ++j) {
      value[j].push_back(e[j].value);
      se[j].push_back(e[j].se);
    }
  }
  for (int j = 0; j < 4; ++j) {
    const double ratio = SpreadOf(se[j]).mean / SpreadOf(value[j]).sd;
    EXPECT_GT(ratio, 1 / 1.5) << j;
    EXPECT_LT(ratio, 1.5) << j;
  }
}

// UIUC-style rows made from the model convert back to the model's thrust
// and torque, and fit to the same coefficients.
TEST(PropellerFitTest, ConvertsUiucRows) {
  const models::PropellerSpec spec = testing::PaperPropellerSpec();
  const auto truth = testing::PaperPropeller();
  const double d = 2 * spec.radius_m, rho = spec.rho_kg_per_m3;
  std::vector<UiucPropellerRow> rows;
  for (double n : {150.0, 250.0, 330.0}) {
    for (double j : {0.0, 0.1, 0.2, 0.3}) {
      const double omega = 2 * std::numbers::pi * n, v = j * n * d;
      const double t = models::PropellerThrustN(truth, omega, v, spec);
      const double q = models::PropellerTorqueNm(truth, omega, v, spec);
      rows.push_back({n, j, t / (rho * n * n * std::pow(d, 4)), q * omega / (rho * n * n * n * std::pow(d, 5))});
    }
  }
  Result<std::vector<PropellerPoint>> pts = PropellerPointsFromUiuc(rows, spec);
  ASSERT_TRUE(pts.ok());
  ASSERT_EQ(pts->size(), 12u);
  const PropellerPoint& p = (*pts)[5];  // n = 250, J = 0.1
  EXPECT_NEAR(p.omega_rad_per_s, 2 * std::numbers::pi * 250, 1e-12);
  EXPECT_NEAR(p.v_s_m_per_s, 0.1 * 250 * d, 1e-12);
  EXPECT_NEAR(p.thrust_N, models::PropellerThrustN(truth, p.omega_rad_per_s, p.v_s_m_per_s, spec), 1e-15);
  EXPECT_NEAR(*p.torque_N_m, models::PropellerTorqueNm(truth, p.omega_rad_per_s, p.v_s_m_per_s, spec), 1e-17);
  Result<PropellerFit> fit = FitPropeller(*pts, PaperOptions());
  ASSERT_TRUE(fit.ok()) << fit.status().ToString();
  EXPECT_NEAR(fit->c1.value, truth.c1, 1e-6 * truth.c1);
  EXPECT_NEAR(fit->c2.value, truth.c2, 1e-6);
  EXPECT_NEAR(fit->c3->value, truth.c3, 1e-6 * truth.c3);
  EXPECT_NEAR(fit->kappa_p->value, truth.kappa_p, 1e-5);

  EXPECT_EQ(PropellerPointsFromUiuc({{0.0, 0.1, 0.1, 0.05}}, spec).status().code(), StatusCode::kOutOfRange);
  EXPECT_EQ(PropellerPointsFromUiuc({{100.0, -0.1, 0.1, 0.05}}, spec).status().code(), StatusCode::kOutOfRange);
  EXPECT_EQ(PropellerPointsFromUiuc({{100.0, NAN, 0.1, 0.05}}, spec).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(PropellerPointsFromUiuc({{100.0, 0.1, 0.1, 0.05}}, {0.0, 1.2}).status().code(), StatusCode::kOutOfRange);
}

// Static data only (v_s = 0, a thrust stand): thrust = ω² c1 (c2 − X(c1,
// c2)) is one function of (c1, c2), so the Jacobian has rank 1. The fit
// says so, gives c1 and c2 no SE, and reports k = c1 (c2 − X0) with the SE
// of the least-squares slope of thrust on ω². With torque, rank 2 and
// k_tau too. Seed 87, 87 points, a Crazyflie-sized rotor.
TEST(PropellerFitTest, StaticDataPinOneCombinationNotC1AndC2) {
  const models::PropellerSpec spec{0.0235, 1.204};
  const models::PropellerCoefficients<double> truth{1.407e-7, 0.2121, 1e-10, 1.2};
  std::mt19937_64 rng(87);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::vector<PropellerPoint> pts;
  double s4 = 0.0, st = 0.0;
  for (int i = 0; i < 87; ++i) {
    const double w = 500.0 + 2000.0 * i / 86.0;
    pts.push_back({w, 0.0, models::PropellerThrustN(truth, w, 0.0, spec) + 2e-3 * n01(rng),
                   models::PropellerTorqueNm(truth, w, 0.0, spec) + 1e-5 * n01(rng)});
    s4 += w * w * w * w;
    st += pts.back().thrust_N * w * w;
  }
  const double k = st / s4;
  double ss = 0.0;
  for (const auto& p : pts) ss += std::pow(p.thrust_N - k * p.omega_rad_per_s * p.omega_rad_per_s, 2);
  const double k_se = std::sqrt(ss / 86.0 / s4);

  PropellerFitOptions o;
  o.spec = spec;
  std::vector<PropellerPoint> thrust_only = pts;
  for (auto& p : thrust_only) p.torque_N_m.reset();
  Result<PropellerFit> fit = FitPropeller(thrust_only, o);
  ASSERT_TRUE(fit.ok()) << fit.status().ToString();
  const Identification& id = fit->identification;
  EXPECT_FALSE(id.identified());
  EXPECT_EQ(id.rank, 1);
  EXPECT_EQ(id.not_identifiable, (std::vector<std::string>{"c1", "c2"}));
  EXPECT_TRUE(std::isnan(fit->c1.se) && std::isnan(fit->c2.se));
  ASSERT_EQ(id.pinned.size(), 1u);
  EXPECT_EQ(id.pinned[0].name, "k");
  EXPECT_NEAR(id.pinned[0].estimate.value, k, 1e-9 * k);
  EXPECT_NEAR(id.pinned[0].estimate.se, k_se, 1e-3 * k_se);
  EXPECT_LT(std::abs(id.pinned[0].estimate.value - 2.04633e-8), 3 * k_se);

  Result<PropellerFit> both = FitPropeller(pts, o);
  ASSERT_TRUE(both.ok());
  EXPECT_EQ(both->identification.rank, 2);
  ASSERT_EQ(both->identification.pinned.size(), 2u);
  EXPECT_EQ(both->identification.pinned[1].name, "k_tau");
  EXPECT_GT(both->identification.pinned[1].estimate.se, 0.0);
  // With the free stream varied, the same propeller is identified.
  Result<PropellerFit> moving = FitPropeller(testing::ToSysid(testing::SyntheticPropOmegaRows(9), false), PaperOptions());
  ASSERT_TRUE(moving.ok());
  EXPECT_TRUE(moving->identification.identified()) << moving->identification.reason;
  EXPECT_EQ(moving->identification.rank, 2);
  EXPECT_TRUE(moving->identification.pinned.empty());
}

// Motor-driven static data: the steady state sees k and k_tau only.
TEST(MotorPropellerFitTest, StaticDataAreNotIdentified) {
  auto pts = testing::ToSysid(testing::SyntheticPropRows(7), false);
  std::vector<MotorPropellerPoint> static_only;
  for (const auto& p : pts) {
    if (p.v_s_m_per_s == 0.0) static_only.push_back(p);
  }
  ASSERT_GE(static_only.size(), 20u);
  Result<MotorPropellerFit> fit = FitMotorPropeller(static_only, testing::PaperMotor(), PaperOptions());
  ASSERT_TRUE(fit.ok()) << fit.status().ToString();
  EXPECT_FALSE(fit->identification.identified());
  EXPECT_LT(fit->identification.rank, 4);
  EXPECT_EQ(fit->identification.pinned.size(), 2u);
  // The full design is identified, with its data range.
  Result<MotorPropellerFit> full = FitMotorPropeller(pts, testing::PaperMotor(), PaperOptions());
  ASSERT_TRUE(full.ok());
  EXPECT_TRUE(full->identification.identified()) << full->identification.reason;
  ASSERT_EQ(full->data_range.size(), 4u);
  EXPECT_EQ(full->data_range[1].quantity, "v_s");
  EXPECT_DOUBLE_EQ(full->data_range[1].max, 11.0);
}

TEST(PropellerFitTest, ErrorsAreSpecific) {
  const auto pts = testing::ToSysid(testing::SyntheticPropOmegaRows(9), true);
  std::vector<PropellerPoint> few(pts.begin(), pts.begin() + 2);
  EXPECT_EQ(FitPropeller(few, PaperOptions()).status().code(), StatusCode::kInvalidArgument);
  auto zero_speed = pts;
  zero_speed[0].omega_rad_per_s = 0.0;
  EXPECT_EQ(FitPropeller(zero_speed, PaperOptions()).status().code(), StatusCode::kOutOfRange);
  auto partial = pts;
  partial[1].torque_N_m.reset();
  EXPECT_EQ(FitPropeller(partial, PaperOptions()).status().code(), StatusCode::kInvalidArgument);
  PropellerFitOptions zero = PaperOptions();
  zero.spec.radius_m = 0.0;
  EXPECT_EQ(FitPropeller(pts, zero).status().code(), StatusCode::kOutOfRange);
}

}  // namespace
}  // namespace samara::sysid
