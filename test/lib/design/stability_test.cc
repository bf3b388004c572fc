#include "lib/design/stability.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <complex>
#include <random>

#include "test/lib/design/design_fixtures.h"

namespace samara::design {
namespace {

// I_z = 2e-3, I_d = 1e-3 kg·m², c = 0.01 N·m·s, b = 0.1 N·s/m,
// γ = 1e-3 kg·m, m = 0.05 kg, g = 10, Ω* = 20 rad/s. By hand:
//   (1) (4e-6·400 + 1e-4)/(0.5·1e-3) + 1e-3·2e-3·20/(0.1·0.01) = 3.4 + 0.04 = 3.44 m
//   (2) −0.04 + 1e-3·0.5·400·1e-6/(0.01·1e-4) = −0.04 + 0.2 = 0.16 m
//   Eq. 12's own bound: 0.2 − 1e-3·2e-3·400/(1e-3) = 0.2 − 0.8 = −0.6 m.
StabilityInputs HandCase(double l_cp) {
  StabilityInputs in;
  in.I_z_kg_m2 = 2e-3;
  in.I_d_kg_m2 = 1e-3;
  in.c_N_m_s = 0.01;
  in.b_N_s_per_m = 0.1;
  in.gamma_kg_m = 1e-3;
  in.mass_kg = 0.05;
  in.g_m_per_s2 = 10.0;
  in.omega_rad_per_s = 20.0;
  in.l_cp_m = l_cp;
  return in;
}

TEST(StabilityTest, Eq13MatchesTheHandComputedCase) {
  const StabilityMargins m = Eq13Margins(HandCase(0.5));
  EXPECT_NEAR(m.bound_1_m, 3.44, 1e-12);
  EXPECT_NEAR(m.bound_2_m, 0.16, 1e-12);
  EXPECT_NEAR(m.margin_1_m, 0.5 - 3.44, 1e-12);
  EXPECT_NEAR(m.margin_2_m, 0.5 - 0.16, 1e-12);
  EXPECT_FALSE(m.stable);
  EXPECT_TRUE(Eq13Margins(HandCase(3.5)).stable);
  EXPECT_FALSE(Eq13Margins(HandCase(3.43)).stable);
  EXPECT_NEAR(ReducedModelRoots(HandCase(0.5)).bound_m, -0.6, 1e-12);
}

// The roots of Eq. 12 cross the imaginary axis exactly at the derived
// Routh–Hurwitz bound (random cases, seed 5).
TEST(StabilityTest, ReducedModelRootsAgreeWithItsHurwitzBound) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.2, 5.0);
  for (int trial = 0; trial < 200; ++trial) {
    StabilityInputs in = HandCase(0.0);
    in.I_z_kg_m2 *= u(rng);
    in.I_d_kg_m2 *= u(rng);
    in.c_N_m_s *= u(rng);
    in.b_N_s_per_m *= u(rng);
    in.gamma_kg_m *= u(rng);
    in.omega_rad_per_s *= u(rng);
    const double bound = ReducedModelRoots(in).bound_m;
    in.l_cp_m = bound + 1e-3 * (1.0 + std::abs(bound));
    EXPECT_TRUE(ReducedModelRoots(in).stable) << trial;
    in.l_cp_m = bound - 1e-3 * (1.0 + std::abs(bound));
    EXPECT_FALSE(ReducedModelRoots(in).stable) << trial;
  }
  // The same system as a real first-order one, x = [ξ_x, ξ_y, ξ̇_x, ξ̇_y]:
  // I_d ξ̈ = −c ξ̇ − I_z Ω J ξ̇ − l m g ξ − (γ Ω m g / b) J ξ, J ξ = [ξ_y, −ξ_x].
  // Its eigenvalues are the roots and their conjugates.
  for (double l : {-1.0, 0.5, 3.0}) {
    const StabilityInputs in = HandCase(l);
    const double W = in.omega_rad_per_s, mg = in.mass_kg * in.g_m_per_s2;
    const double a = in.I_z_kg_m2 * W / in.I_d_kg_m2,
                 e = in.gamma_kg_m * W * mg / in.b_N_s_per_m / in.I_d_kg_m2;
    const double k = l * mg / in.I_d_kg_m2, c = in.c_N_m_s / in.I_d_kg_m2;
    Eigen::Matrix4d A = Eigen::Matrix4d::Zero();
    A(0, 2) = A(1, 3) = 1.0;
    // ξ̈_x = −c ξ̇_x − a ξ̇_y − k ξ_x − e ξ_y;  ξ̈_y = −c ξ̇_y + a ξ̇_x − k ξ_y + e ξ_x
    A(2, 0) = -k;
    A(2, 1) = -e;
    A(2, 2) = -c;
    A(2, 3) = -a;
    A(3, 0) = e;
    A(3, 1) = -k;
    A(3, 2) = a;
    A(3, 3) = -c;
    const Eigen::Vector4cd ev = Eigen::EigenSolver<Eigen::Matrix4d>(A).eigenvalues();
    double max_re = -1e300;
    for (int i = 0; i < 4; ++i) max_re = std::max(max_re, ev(i).real());
    EXPECT_NEAR(ReducedModelRoots(in).max_real_part_per_s, max_re, 1e-9 * (1 + std::abs(max_re)))
        << l;
  }
}

TEST(StabilityTest, BandWithFixedInertiaStartsAtTheLargerBound) {
  const StabilityScan scan = ScanLcp(HandCase(0.5), BatteryShift{}, 0.0, 5.0, 501);
  ASSERT_EQ(scan.bands.size(), 1u);
  EXPECT_NEAR(scan.bands[0].lower_m, 3.44, 1e-8);
  EXPECT_TRUE(scan.bands[0].upper_unbounded);
  EXPECT_EQ(scan.l_cp_m.size(), 501u);
  EXPECT_NEAR(scan.margin_1_m[0], -3.44, 1e-12);
}

// Moving the battery (10 g of 50 g, 0.02 m below the rest) down by δ
// raises l_cp by δ/5 and I_d by μ((d + δ)² − d²), μ = 0.01·0.04/0.05 = 0.008.
TEST(StabilityTest, BatteryShiftRaisesTheTiltInertia) {
  const StabilityInputs at = AtOffset(HandCase(0.5), {0.010, 0.02}, 0.52);
  EXPECT_NEAR(at.I_d_kg_m2, 1e-3 + 0.008 * (0.12 * 0.12 - 0.02 * 0.02), 1e-15);
  EXPECT_EQ(at.l_cp_m, 0.52);
  // A heavy battery far away closes the band from above (condition 2 grows with I_d).
  const StabilityScan scan = ScanLcp(HandCase(3.6), {0.02, 0.02}, 0.0, 8.0, 801);
  ASSERT_FALSE(scan.bands.empty());
  EXPECT_FALSE(scan.bands.back().upper_unbounded);
  for (const StableBand& b : scan.bands) {
    EXPECT_TRUE(
        Eq13Margins(AtOffset(HandCase(3.6), {0.02, 0.02}, 0.5 * (b.lower_m + b.upper_m))).stable);
    EXPECT_FALSE(Eq13Margins(AtOffset(HandCase(3.6), {0.02, 0.02}, b.upper_m + 1e-6)).stable);
  }
}

TEST(StabilityTest, InputsAreValidated) {
  StabilityInputs in = HandCase(0.1);
  EXPECT_TRUE(ValidateStabilityInputs(in).ok());
  in.c_N_m_s = 0.0;
  EXPECT_NE(ValidateStabilityInputs(in).message().find("c must be"), std::string::npos);
  in = HandCase(NAN);
  EXPECT_FALSE(ValidateStabilityInputs(in).ok());
}

// The blade-element derivatives: b and c grow like Ω, γ does not depend
// on it (hover at a heavier mass only raises Ω).
TEST(StabilityTest, BladeElementDerivativesScaleWithTheRevolvingSpeed) {
  const VehicleDesign d = testing::TaperedDesign();
  MassModel light, heavy;
  heavy.payload_kg = 0.03;
  const HoverModel a(testing::PaperLikeModels(), light), b(testing::PaperLikeModels(), heavy);
  const AerodynamicDerivatives da = *EstimateAerodynamicDerivatives(a, d);
  const AerodynamicDerivatives db = *EstimateAerodynamicDerivatives(b, d);
  const double ratio = b.Trimmed(d)->omega_rad_per_s / a.Trimmed(d)->omega_rad_per_s;
  ASSERT_GT(ratio, 1.2);
  EXPECT_NEAR(db.b_N_s_per_m / da.b_N_s_per_m, ratio, 1e-6 * ratio);
  EXPECT_NEAR(db.c_N_m_s / da.c_N_m_s, ratio, 1e-6 * ratio);
  EXPECT_NEAR(db.gamma_kg_m / da.gamma_kg_m, 1.0, 1e-6);
  EXPECT_GT(da.b_N_s_per_m, 0.0);
  EXPECT_GT(da.c_N_m_s, 0.0);
  EXPECT_GT(da.gamma_kg_m, 0.0);
}

}  // namespace
}  // namespace samara::design
