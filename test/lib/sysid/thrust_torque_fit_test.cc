#include "lib/sysid/thrust_torque_fit.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "test/lib/sysid/mc_stats.h"
#include "test/support/synthetic_bench.h"

namespace samara::sysid {
namespace {

using testing_util::SpreadOf;

std::vector<ThrustTorquePoint> ConfigPoints(const std::vector<testing::WingPointRow>& rows,
                                            const std::string& config) {
  std::vector<ThrustTorquePoint> out;
  for (const auto& r : rows) if (r.config == config) out.push_back({r.omega, r.thrust, r.torque});
  return out;
}

TEST(ThrustTorqueFitTest, ExactDataGiveExactSlopes) {
  std::vector<ThrustTorquePoint> pts;
  for (double w : {5.0, 10.0, 20.0}) pts.push_back({w, 3e-5 * w * w, 2e-6 * w * w});
  Result<ThrustTorqueFit> fit = FitThrustTorqueCoefficients(pts);
  ASSERT_TRUE(fit.ok());
  EXPECT_NEAR(fit->C_T.value, 3e-5, 1e-18);
  EXPECT_NEAR(fit->C_Q.value, 2e-6, 1e-19);
  EXPECT_NEAR(fit->C_T.se, 0.0, 1e-18);
  EXPECT_EQ(fit->n, 3);
}

// Synthetic wing-test points (synthetic_bench.h, seed 11 + k): each
// estimate within 3 SE of the model truth, and over 200 repetitions the
// reported SE matches the spread within a factor 1.5.
TEST(ThrustTorqueFitTest, RecoversCoefficientsAndSeMatchesMonteCarlo) {
  const auto exact = testing::PaperLikeModelCoefficients();
  const auto truth = *FitThrustTorqueCoefficients(ConfigPoints(testing::SyntheticWingPointsFrom(exact, 0, {0.0, 0.0}), "w5_b30"));
  std::vector<double> ct, cq, se_t, se_q;
  for (int k = 0; k < 200; ++k) {
    const auto rows = testing::SyntheticWingPointsFrom(exact, 11 + k);
    Result<ThrustTorqueFit> fit = FitThrustTorqueCoefficients(ConfigPoints(rows, "w5_b30"));
    ASSERT_TRUE(fit.ok());
    if (k == 0) {
      EXPECT_LT(std::abs(fit->C_T.value - truth.C_T.value), 3 * fit->C_T.se);
      EXPECT_LT(std::abs(fit->C_Q.value - truth.C_Q.value), 3 * fit->C_Q.se);
      EXPECT_EQ(fit->n, 15);
      EXPECT_NEAR(fit->thrust.rmse, 0.5e-3, 0.25e-3);  // the generator's noise
    }
    ct.push_back(fit->C_T.value);
    cq.push_back(fit->C_Q.value);
    se_t.push_back(fit->C_T.se);
    se_q.push_back(fit->C_Q.se);
  }
  const auto st = SpreadOf(ct), sq = SpreadOf(cq);
  EXPECT_NEAR(st.mean, truth.C_T.value, 4 * st.sd / std::sqrt(200.0));
  EXPECT_GT(SpreadOf(se_t).mean / st.sd, 1 / 1.5);
  EXPECT_LT(SpreadOf(se_t).mean / st.sd, 1.5);
  EXPECT_GT(SpreadOf(se_q).mean / sq.sd, 1 / 1.5);
  EXPECT_LT(SpreadOf(se_q).mean / sq.sd, 1.5);
}

TEST(ThrustTorqueFitTest, FlagsAGrossOutlier) {
  auto pts = ConfigPoints(testing::SyntheticWingPoints(5), "w1_b20");
  pts[7].thrust_N += 0.02;  // 40 noise SDs
  Result<ThrustTorqueFit> fit = FitThrustTorqueCoefficients(pts);
  ASSERT_TRUE(fit.ok());
  ASSERT_EQ(fit->thrust.outliers.size(), 1u);
  EXPECT_EQ(fit->thrust.outliers[0], 7);
  EXPECT_TRUE(fit->torque.outliers.empty());
}

TEST(ThrustTorqueFitTest, GroupsEveryConfiguration) {
  Result<std::vector<ConfigurationCoefficients>> all =
      FitAllConfigurations(testing::ToSysid(testing::SyntheticWingPoints(3)));
  ASSERT_TRUE(all.ok()) << all.status().ToString();
  ASSERT_EQ(all->size(), 29u);
  EXPECT_EQ((*all)[0].config, "w1_b10");
  EXPECT_EQ((*all)[0].wing, "w1");
  EXPECT_EQ((*all)[0].fit.n, 15);
  EXPECT_NEAR((*all)[0].pitch_rad, testing::DegToRad(10), 1e-15);
}

TEST(ThrustTorqueFitTest, ErrorsAreSpecific) {
  EXPECT_EQ(FitThrustTorqueCoefficients({{10.0, 1e-3, 1e-5}}).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(FitThrustTorqueCoefficients({{10.0, NAN, 1e-5}, {20.0, 1e-3, 1e-5}}).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(FitThrustTorqueCoefficients({{-10.0, 1e-3, 1e-5}, {20.0, 1e-3, 1e-5}}).status().code(),
            StatusCode::kOutOfRange);
  EXPECT_EQ(FitThrustTorqueCoefficients({{0.0, 1e-3, 1e-5}, {0.0, 1e-3, 1e-5}}).status().code(),
            StatusCode::kOutOfRange);
  std::vector<ConfigurationPoint> mixed = {{"c1", "w1", 0.1, {10, 1e-3, 1e-5}},
                                           {"c1", "w2", 0.1, {20, 4e-3, 4e-5}}};
  EXPECT_EQ(FitAllConfigurations(mixed).status().code(), StatusCode::kInvalidArgument);
  std::vector<ConfigurationPoint> one = {{"c9", "w1", 0.1, {10, 1e-3, 1e-5}}};
  const Status s = FitAllConfigurations(one).status();
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("c9"), std::string::npos);
}

}  // namespace
}  // namespace samara::sysid
