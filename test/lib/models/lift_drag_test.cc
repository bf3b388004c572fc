#include "lib/models/lift_drag.h"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

namespace samara::models {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

TEST(LiftDragTest, CurvesFollowTheirDefinitions) {
  const LiftDragCoefficients<double> k{0.1, 1.7, 0.0437, 1.106};
  EXPECT_DOUBLE_EQ(k.Lift(0.0), 0.1);
  EXPECT_DOUBLE_EQ(k.Drag(0.0), 0.0437);
  EXPECT_NEAR(k.Lift(45 * kDeg), 1.8, 1e-15);
  EXPECT_NEAR(k.Drag(90 * kDeg), 0.0437 + 2 * 1.106, 1e-15);
  EXPECT_NEAR(k.GlideRatio(10 * kDeg), k.Lift(10 * kDeg) / k.Drag(10 * kDeg), 1e-15);
  EXPECT_EQ(LiftDragCoefficients<double>({-1.0, 0.5, 0.1, 0.1}).PowerFactor(0.1), 0.0);
}

// §9 / fig. S3: the paper-like coefficients give peak C_L 1.80, max C_L/C_D
// ≈ 6.7 and max C_L^{3/2}/C_D ≈ 5.1.
TEST(LiftDragTest, PaperLikeCoefficientsReproduceFigureS3) {
  const LiftDragSummary s = SummarizeLiftDrag({0.10, 1.70, 0.0437, 1.106});
  EXPECT_NEAR(s.peak_C_L, 1.80, 1e-9);
  EXPECT_NEAR(s.alpha_peak_C_L_rad, 45 * kDeg, 1e-6);
  EXPECT_NEAR(s.max_glide_ratio, 6.7, 0.05);
  EXPECT_NEAR(s.max_power_factor, 5.1, 0.05);
  // The power factor peaks at a moderate angle (the design's α ≈ 11°).
  EXPECT_GT(s.alpha_max_power_factor_rad, 5 * kDeg);
  EXPECT_LT(s.alpha_max_power_factor_rad, 20 * kDeg);
}

// C_D0 = C_D1 = 0: C_L/C_D has no maximum; the summary says +∞ rather
// than a huge number that reads like a result.
TEST(LiftDragTest, RatiosWithoutDragAreUnbounded) {
  const LiftDragSummary s = SummarizeLiftDrag({0.10, 1.70, 0.0, 0.0});
  EXPECT_TRUE(std::isinf(s.max_glide_ratio) && s.max_glide_ratio > 0.0);
  EXPECT_TRUE(std::isinf(s.max_power_factor) && s.max_power_factor > 0.0);
  EXPECT_NEAR(s.peak_C_L, 1.80, 1e-9);
}

}  // namespace
}  // namespace samara::models
