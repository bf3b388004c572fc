#include "lib/sysid/motor_fit.h"

#include <cmath>

#include <gtest/gtest.h>

#include "test/lib/sysid/mc_stats.h"
#include "test/support/synthetic_bench.h"

namespace samara::sysid {
namespace {

using testing_util::SpreadOf;

// §9: a paper-like dataset (three propellers × five voltages, tachometer
// 25 rad/s, current 0.5 % + 2 mA; synthetic_bench.h seed 3) gives
// k_m ≈ 6.58e-4 V·s/rad and R_m ≈ 0.87 Ω with SEs of the paper's order and
// an ω RMSE near 25 rad/s.
TEST(MotorFitTest, PaperLikeDatasetRecoversPaperConstants) {
  Result<MotorFit> fit = FitMotorConstants(testing::ToSysid(testing::SyntheticMotorRows(3)));
  ASSERT_TRUE(fit.ok()) << fit.status().ToString();
  EXPECT_LT(std::abs(fit->k_m.value - 6.58e-4), 3 * fit->k_m.se);
  EXPECT_LT(std::abs(fit->R_m.value - 0.87), 3 * fit->R_m.se);
  EXPECT_GT(fit->k_m.se, 0.02e-4);
  EXPECT_LT(fit->k_m.se, 0.3e-4);
  EXPECT_GT(fit->R_m.se, 0.003);
  EXPECT_LT(fit->R_m.se, 0.05);
  EXPECT_NEAR(fit->omega.rmse, 25.0, 10.0);
  EXPECT_EQ(fit->n, 15);
  EXPECT_FALSE(fit->method.empty());
  EXPECT_NEAR(fit->constants().k_m_V_s_per_rad, fit->k_m.value, 0.0);
}

// 200 repetitions (seeds 100…299): delta-method SEs match the spread.
TEST(MotorFitTest, StandardErrorsMatchMonteCarloSpread) {
  std::vector<double> km, rm, km_se, rm_se;
  for (int k = 0; k < 200; ++k) {
    Result<MotorFit> fit = FitMotorConstants(testing::ToSysid(testing::SyntheticMotorRows(100 + k)));
    ASSERT_TRUE(fit.ok());
    km.push_back(fit->k_m.value);
    rm.push_back(fit->R_m.value);
    km_se.push_back(fit->k_m.se);
    rm_se.push_back(fit->R_m.se);
  }
  const auto sk = SpreadOf(km), sr = SpreadOf(rm);
  EXPECT_NEAR(sk.mean, 6.58e-4, 4 * sk.sd / std::sqrt(200.0));
  EXPECT_NEAR(sr.mean, 0.87, 4 * sr.sd / std::sqrt(200.0));
  for (double ratio : {SpreadOf(km_se).mean / sk.sd, SpreadOf(rm_se).mean / sr.sd}) {
    EXPECT_GT(ratio, 1 / 1.5);
    EXPECT_LT(ratio, 1.5);
  }
}

TEST(MotorFitTest, ExactDataGiveExactConstants) {
  std::vector<MotorPoint> pts;
  for (double u : {0.5, 1.0, 2.0}) {
    for (double i : {0.1, 0.5}) pts.push_back({u, i, (u - 0.87 * i) / 6.58e-4});
  }
  Result<MotorFit> fit = FitMotorConstants(pts);
  ASSERT_TRUE(fit.ok());
  EXPECT_NEAR(fit->k_m.value, 6.58e-4, 1e-15);
  EXPECT_NEAR(fit->R_m.value, 0.87, 1e-11);
}

TEST(MotorFitTest, ErrorsAreSpecific) {
  EXPECT_EQ(FitMotorConstants({{1, 0.1, 1000}, {2, 0.2, 2000}}).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(FitMotorConstants({{1, 0.1, 1000}, {2, NAN, 2000}, {3, 0.5, 3000}}).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(FitMotorConstants({{1, 0.1, -1000}, {2, 0.3, 2000}, {3, 0.5, 3000}}).status().code(),
            StatusCode::kOutOfRange);
}

// Fits the data cannot support are returned, not identified, with the
// reason and no standard error for what the data do not determine.
TEST(MotorFitTest, UnidentifiableFitsSayWhy) {
  // Current proportional to voltage: k_m and R_m cannot be separated.
  Result<MotorFit> collinear = FitMotorConstants({{1, 0.1, 1000}, {2, 0.2, 2000}, {3, 0.3, 3000}});
  ASSERT_TRUE(collinear.ok()) << collinear.status().ToString();
  const Identification& c = collinear->identification;
  EXPECT_FALSE(c.identified());
  EXPECT_EQ(c.rank, 1);
  EXPECT_EQ(c.not_identifiable, (std::vector<std::string>{"k_m", "R_m"}));
  EXPECT_NE(c.reason.find("voltage and current are collinear"), std::string::npos) << c.reason;
  EXPECT_NE(c.reason.find("singular covariance"), std::string::npos) << c.reason;
  EXPECT_TRUE(std::isnan(collinear->k_m.se));
  EXPECT_TRUE(std::isnan(collinear->R_m.se));
  // Speed rising with current at fixed voltage: R_m < 0 is not a motor.
  Result<MotorFit> negative =
      FitMotorConstants({{1, 0.1, 1000}, {1, 0.5, 1500}, {2, 0.2, 2000}, {2, 0.6, 2600}});
  ASSERT_TRUE(negative.ok());
  EXPECT_FALSE(negative->identification.identified());
  EXPECT_NE(negative->identification.reason.find("not physical"), std::string::npos);
  // A good fit is identified, full rank, with its data range.
  Result<MotorFit> good = FitMotorConstants(testing::ToSysid(testing::SyntheticMotorRows(3)));
  ASSERT_TRUE(good.ok());
  EXPECT_TRUE(good->identification.identified()) << good->identification.reason;
  EXPECT_EQ(good->identification.rank, 2);
  EXPECT_LT(good->identification.condition_number, 100.0);
  ASSERT_EQ(good->data_range.size(), 3u);
  EXPECT_EQ(good->data_range[0].quantity, "u_m");
  EXPECT_DOUBLE_EQ(good->data_range[0].min, 0.1);
  EXPECT_DOUBLE_EQ(good->data_range[0].max, 3.0);
}

}  // namespace
}  // namespace samara::sysid
