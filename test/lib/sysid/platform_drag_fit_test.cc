#include "lib/sysid/platform_drag_fit.h"

#include <cmath>

#include <gtest/gtest.h>

#include "test/lib/sysid/mc_stats.h"
#include "test/support/synthetic_bench.h"

namespace samara::sysid {
namespace {

using testing_util::SpreadOf;

// Sign convention: the tare torque is τ_z = −k_d Ω², so a dragging
// platform (negative cell torque) has k_d > 0.
TEST(PlatformDragFitTest, SignConventionGivesPositiveDrag) {
  Result<PlatformDragFit> fit = FitPlatformDrag({{10.0, -2e-3}, {20.0, -8e-3}});
  ASSERT_TRUE(fit.ok());
  EXPECT_NEAR(fit->k_d.value, 2e-5, 1e-18);
  // The same k_d removed from a propeller run gives back the thrust.
  const double omega = 15.0, arm = 0.247, thrust = 0.06;
  const double tz = 2 * arm * thrust - fit->k_d.value * omega * omega;
  EXPECT_NEAR(PropellerThrustFromCellTorque(tz, omega, fit->k_d.value, arm), thrust, 1e-15);
}

// Eleven tare speeds (synthetic_bench.h, seeds 40…239), 0.1 mN·m noise.
TEST(PlatformDragFitTest, RecoversDragAndSeMatchesMonteCarlo) {
  std::vector<double> kd, se;
  for (int k = 0; k < 200; ++k) {
    Result<PlatformDragFit> fit = FitPlatformDrag(testing::ToSysid(testing::SyntheticTareRows(40 + k)));
    ASSERT_TRUE(fit.ok());
    if (k == 0) {
      EXPECT_LT(std::abs(fit->k_d.value - testing::kPaperPlatformDrag_N_m_s2), 3 * fit->k_d.se);
      EXPECT_EQ(fit->n, 11);
    }
    kd.push_back(fit->k_d.value);
    se.push_back(fit->k_d.se);
  }
  const auto s = SpreadOf(kd);
  EXPECT_NEAR(s.mean, testing::kPaperPlatformDrag_N_m_s2, 4 * s.sd / std::sqrt(200.0));
  EXPECT_GT(SpreadOf(se).mean / s.sd, 1 / 1.5);
  EXPECT_LT(SpreadOf(se).mean / s.sd, 1.5);
}

TEST(PlatformDragFitTest, ErrorsAreSpecific) {
  EXPECT_EQ(FitPlatformDrag({{10.0, -2e-3}}).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(FitPlatformDrag({{10.0, NAN}, {20.0, -8e-3}}).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(FitPlatformDrag({{-10.0, -2e-3}, {20.0, -8e-3}}).status().code(), StatusCode::kOutOfRange);
  EXPECT_EQ(FitPlatformDrag({{0.0, -2e-3}, {0.0, -8e-3}}).status().code(), StatusCode::kOutOfRange);
}

}  // namespace
}  // namespace samara::sysid
