#include "lib/sysid/lift_drag_fit.h"

#include <cmath>

#include <gtest/gtest.h>

#include "lib/sysid/thrust_torque_fit.h"
#include "test/lib/sysid/mc_stats.h"
#include "test/support/synthetic_bench.h"

namespace samara::sysid {
namespace {

using testing_util::SpreadOf;

void ExpectWithin3Se(const LiftDragFit& fit, const models::LiftDragCoefficients<double>& truth) {
  EXPECT_LT(std::abs(fit.C_L0.value - truth.C_L0), 3 * fit.C_L0.se) << fit.C_L0.value;
  EXPECT_LT(std::abs(fit.C_L1.value - truth.C_L1), 3 * fit.C_L1.se) << fit.C_L1.value;
  EXPECT_LT(std::abs(fit.C_D0.value - truth.C_D0), 3 * fit.C_D0.se) << fit.C_D0.value;
  EXPECT_LT(std::abs(fit.C_D1.value - truth.C_D1), 3 * fit.C_D1.se) << fit.C_D1.value;
}

// Exact model coefficients of the 29 configurations: the fit from the
// generic grid recovers the coefficients that made them, for the paper-like
// truth and for two others (the starts are not tuned to any of them).
TEST(LiftDragFitTest, ConvergesFromGenericStartsOnExactData) {
  const auto wings = testing::PaperLikeWings();
  for (const models::LiftDragCoefficients<double>& truth :
       {testing::PaperLiftDrag(), models::LiftDragCoefficients<double>{0.3, 1.2, 0.08, 1.6},
        models::LiftDragCoefficients<double>{-0.1, 2.4, 0.02, 0.7}}) {
    const auto configs = testing::ToSysid(testing::SyntheticWingCoefficients(1, 0.0, 0.0, truth));
    Result<LiftDragFit> fit = FitLiftDragCoefficients(configs, wings);
    ASSERT_TRUE(fit.ok()) << fit.status().ToString();
    EXPECT_NEAR(fit->C_L0.value, truth.C_L0, 1e-6);
    EXPECT_NEAR(fit->C_L1.value, truth.C_L1, 1e-6);
    EXPECT_NEAR(fit->C_D0.value, truth.C_D0, 1e-6);
    EXPECT_NEAR(fit->C_D1.value, truth.C_D1, 1e-6);
    EXPECT_LT(fit->objective, 1e-14);
  }
}

// 2 % scatter on the empirical coefficients (seed 21): within 3 SE, the
// report is complete, and §9's derived figures follow from the estimate.
TEST(LiftDragFitTest, RecoversPaperLikeCoefficientsFromNoisyData) {
  const auto wings = testing::PaperLikeWings();
  const auto configs = testing::ToSysid(testing::SyntheticWingCoefficients(21));
  Result<LiftDragFit> fit = FitLiftDragCoefficients(configs, wings);
  ASSERT_TRUE(fit.ok()) << fit.status().ToString();
  ExpectWithin3Se(*fit, testing::PaperLiftDrag());
  EXPECT_EQ(fit->n, 29);
  ASSERT_EQ(fit->configs.size(), 29u);
  EXPECT_EQ(fit->stations_per_wing.size(), 6u);
  EXPECT_NE(fit->method.find("coarse grid"), std::string::npos);
  EXPECT_DOUBLE_EQ(fit->rho_kg_per_m3, 1.204);
  double sst = 0.0, obj = 0.0;
  for (const auto& c : fit->configs) {
    EXPECT_NEAR(c.C_T_residual, c.C_T - c.C_T_pred, 1e-18);
    sst += c.C_T_residual * c.C_T_residual;
    obj += std::pow(c.C_T_residual / fit->mean_C_T, 2) + std::pow(c.C_Q_residual / fit->mean_C_Q, 2);
  }
  EXPECT_NEAR(fit->rmse_C_T, std::sqrt(sst / 29), 1e-18);
  EXPECT_NEAR(fit->objective, obj, 1e-12);
  const models::LiftDragSummary s = models::SummarizeLiftDrag(fit->coefficients());
  EXPECT_NEAR(s.peak_C_L, 1.80, 0.05);
  EXPECT_NEAR(s.max_glide_ratio, 6.7, 0.4);
  EXPECT_NEAR(s.max_power_factor, 5.1, 0.3);
}

// The whole chain: wing-test points → C_T, C_Q per configuration → θ.
TEST(LiftDragFitTest, EndToEndFromThrustTorquePoints) {
  Result<std::vector<ConfigurationCoefficients>> cc =
      FitAllConfigurations(testing::ToSysid(testing::SyntheticWingPoints(8)));
  ASSERT_TRUE(cc.ok());
  std::vector<WingConfiguration> configs;
  for (const auto& c : *cc) configs.push_back({c.config, c.wing, c.pitch_rad, c.fit.C_T.value, c.fit.C_Q.value});
  Result<LiftDragFit> fit = FitLiftDragCoefficients(configs, testing::PaperLikeWings());
  ASSERT_TRUE(fit.ok()) << fit.status().ToString();
  ExpectWithin3Se(*fit, testing::PaperLiftDrag());
}

// 30 repetitions (seeds 500…529): SEs match the spread within 1.5×.
TEST(LiftDragFitTest, StandardErrorsMatchMonteCarloSpread) {
  const auto wings = testing::PaperLikeWings();
  std::vector<std::vector<double>> value(4), se(4);
  for (int k = 0; k < 30; ++k) {
    Result<LiftDragFit> fit =
        FitLiftDragCoefficients(testing::ToSysid(testing::SyntheticWingCoefficients(500 + k)), wings);
    ASSERT_TRUE(fit.ok());
    const Estimate e[4] = {fit->C_L0, fit->C_L1, fit->C_D0, fit->C_D1};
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

// Nelder–Mead reaches the same optimum; Ceres is no worse, and the
// cross-check reports the other method's objective.
TEST(LiftDragFitTest, NelderMeadCrossCheckAgrees) {
  const auto wings = testing::PaperLikeWings();
  const auto configs = testing::ToSysid(testing::SyntheticWingCoefficients(22));
  LiftDragFitOptions options;
  options.cross_check = true;
  Result<LiftDragFit> ceres = FitLiftDragCoefficients(configs, wings, options);
  ASSERT_TRUE(ceres.ok());
  ASSERT_TRUE(ceres->cross_check.has_value());
  EXPECT_EQ(ceres->cross_check->method, LiftDragMethod::kNelderMead);
  EXPECT_LE(ceres->objective, ceres->cross_check->objective * (1 + 1e-9));
  EXPECT_NEAR(ceres->cross_check->objective, ceres->objective, 1e-6 * ceres->objective);
  options.method = LiftDragMethod::kNelderMead;
  options.cross_check = false;
  Result<LiftDragFit> nm = FitLiftDragCoefficients(configs, wings, options);
  ASSERT_TRUE(nm.ok());
  EXPECT_NE(nm->method.find("Nelder-Mead"), std::string::npos);
  EXPECT_NEAR(nm->C_L1.value, ceres->C_L1.value, 0.1 * ceres->C_L1.se);
  EXPECT_NEAR(nm->C_D1.value, ceres->C_D1.value, 0.1 * ceres->C_D1.se);
  Result<double> obj = LiftDragObjective(configs, wings, ceres->coefficients());
  ASSERT_TRUE(obj.ok());
  EXPECT_NEAR(*obj, ceres->objective, 1e-12);
}

// The shipped-like coefficients on wings with a tenth of the chords: the
// optimum sits on the upper bounds of C_L0, C_L1 and C_D1. Reported as not
// identified, those three without SEs.
TEST(LiftDragFitTest, EstimateOnItsBoundsIsNotIdentified) {
  std::vector<models::WingGeometry> thin;
  for (const models::WingGeometry& g : testing::PaperLikeWings()) {
    std::vector<double> chord = g.chord_m();
    for (double& c : chord) c *= 0.1;
    thin.push_back(*models::WingGeometry::FromStations(g.name(), g.r_m(), chord));
  }
  Result<LiftDragFit> fit =
      FitLiftDragCoefficients(testing::ToSysid(testing::SyntheticWingCoefficients(21)), thin);
  ASSERT_TRUE(fit.ok()) << fit.status().ToString();
  const Identification& id = fit->identification;
  EXPECT_FALSE(id.identified());
  EXPECT_TRUE(id.converged);
  EXPECT_EQ(id.at_bounds, (std::vector<std::string>{"C_L0", "C_L1", "C_D1"}));
  EXPECT_DOUBLE_EQ(fit->C_L1.value, kLiftDragUpper[1]);
  EXPECT_TRUE(std::isnan(fit->C_L0.se) && std::isnan(fit->C_L1.se) && std::isnan(fit->C_D1.se));
  EXPECT_GT(fit->C_D0.se, 0.0);
  EXPECT_NE(id.reason.find("C_L1 = 5 (upper bound 5)"), std::string::npos) << id.reason;
}

// A good fit: identified, full rank, the covariance named, the data range
// (pitches and the angles of attack the stations saw) recorded; with
// ctcq standard errors the covariance says it used them.
TEST(LiftDragFitTest, ReportsIdentificationCovarianceAndDataRange) {
  auto configs = testing::ToSysid(testing::SyntheticWingCoefficients(21));
  Result<LiftDragFit> fit = FitLiftDragCoefficients(configs, testing::PaperLikeWings());
  ASSERT_TRUE(fit.ok());
  const Identification& id = fit->identification;
  EXPECT_TRUE(id.identified()) << id.reason;
  EXPECT_EQ(id.rank, 4);
  EXPECT_LT(id.condition_number, 1e3);
  EXPECT_EQ(id.correlation.rows(), 4);
  EXPECT_NE(id.covariance.find("no C_T_se, C_Q_se given"), std::string::npos);
  ASSERT_EQ(fit->data_range.size(), 2u);
  EXPECT_EQ(fit->data_range[0].quantity, "beta_deg");
  EXPECT_DOUBLE_EQ(fit->data_range[0].min, 0.0);
  EXPECT_DOUBLE_EQ(fit->data_range[0].max, 50.0);
  EXPECT_EQ(fit->data_range[1].quantity, "alpha_deg");
  EXPECT_GT(fit->data_range[1].max, 20.0);
  EXPECT_LT(fit->data_range[1].max, 50.0);
  // SEs from ctcq change the covariance, never the estimate.
  for (auto& c : configs) {
    c.C_T_se = 0.02 * fit->mean_C_T;
    c.C_Q_se = 0.02 * fit->mean_C_Q * (c.pitch_rad > 0.5 ? 2.0 : 0.5);
  }
  Result<LiftDragFit> shaped = FitLiftDragCoefficients(configs, testing::PaperLikeWings());
  ASSERT_TRUE(shaped.ok());
  EXPECT_EQ(shaped->C_D1.value, fit->C_D1.value);
  EXPECT_NE(shaped->C_D1.se, fit->C_D1.se);
  EXPECT_NE(shaped->identification.covariance.find("shaped across configurations by their C_T_se"),
            std::string::npos);
}

// The quadratures, grid and starts run on several threads; the answer is
// the same on one.
TEST(LiftDragFitTest, ResultDoesNotDependOnTheThreadCount) {
  const auto configs = testing::ToSysid(testing::SyntheticWingCoefficients(23));
  LiftDragFitOptions one, four;
  one.threads = 1;
  four.threads = 4;
  Result<LiftDragFit> a = FitLiftDragCoefficients(configs, testing::PaperLikeWings(), one);
  Result<LiftDragFit> b = FitLiftDragCoefficients(configs, testing::PaperLikeWings(), four);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->C_L0.value, b->C_L0.value);
  EXPECT_EQ(a->C_D1.value, b->C_D1.value);
  EXPECT_EQ(a->C_D1.se, b->C_D1.se);
  EXPECT_EQ(a->objective, b->objective);
}

TEST(LiftDragFitTest, ErrorsAreSpecific) {
  const auto wings = testing::PaperLikeWings();
  auto configs = testing::ToSysid(testing::SyntheticWingCoefficients(1));
  std::vector<WingConfiguration> two(configs.begin(), configs.begin() + 2);
  EXPECT_EQ(FitLiftDragCoefficients(two, wings).status().code(), StatusCode::kInvalidArgument);
  auto nan = configs;
  nan[4].C_Q = NAN;
  EXPECT_EQ(FitLiftDragCoefficients(nan, wings).status().code(), StatusCode::kInvalidArgument);
  auto unknown = configs;
  unknown[3].wing = "w9";
  const Status s = FitLiftDragCoefficients(unknown, wings).status();
  EXPECT_EQ(s.code(), StatusCode::kNotFound);
  EXPECT_NE(s.message().find("w9"), std::string::npos);
  auto dup = wings;
  dup.push_back(wings[0]);
  EXPECT_EQ(FitLiftDragCoefficients(configs, dup).status().code(), StatusCode::kInvalidArgument);
  LiftDragFitOptions bad_rho;
  bad_rho.rho_kg_per_m3 = 0.0;
  EXPECT_EQ(FitLiftDragCoefficients(configs, wings, bad_rho).status().code(), StatusCode::kOutOfRange);
  auto steep = configs;
  steep[0].pitch_rad = 2.0;
  EXPECT_EQ(FitLiftDragCoefficients(steep, wings).status().code(), StatusCode::kOutOfRange);
  auto negative_se = configs;
  negative_se[2].C_T_se = -1e-7;
  negative_se[2].C_Q_se = 1e-8;
  EXPECT_EQ(FitLiftDragCoefficients(negative_se, wings).status().code(), StatusCode::kOutOfRange);
}

}  // namespace
}  // namespace samara::sysid
