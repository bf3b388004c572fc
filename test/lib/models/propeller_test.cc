#include "lib/models/propeller.h"

#include <algorithm>
#include <cmath>

#include <ceres/ceres.h>
#include <gtest/gtest.h>

namespace samara::models {
namespace {

const MotorConstants kMotor{6.58e-4, 0.87};
const PropellerCoefficients<double> kProp{6.23e-8, 0.535, 2.32e-10, 1.2};
const PropellerSpec kSpec{0.02, 1.204};

// docs/models.md §10's static operating-point table.
TEST(PropellerTest, ReproducesPaperLikeOperatingPoints) {
  struct Row {
    double u, omega, thrust_mN, current;
  };
  for (const Row& row : {Row{1.00, 962.3, 24.8, 0.422}, Row{1.94, 1533.2, 62.9, 1.070},
                         Row{2.75, 1932.1, 100.0, 1.700}, Row{3.00, 2044.0, 111.9, 1.902}}) {
    Result<MotorPropellerState<double>> s = SolveMotorPropeller(kMotor, kProp, kSpec, row.u, 0.0);
    ASSERT_TRUE(s.ok()) << s.status().ToString();
    EXPECT_NEAR(s->omega_rad_per_s, row.omega, 0.05) << row.u;
    EXPECT_NEAR(s->thrust_N * 1e3, row.thrust_mN, 0.05) << row.u;
    EXPECT_NEAR(s->current_A, row.current, 0.0005) << row.u;
    EXPECT_NEAR(s->power_W, row.u * s->current_A, 1e-12);
    // The balance holds: motor torque = propeller torque.
    EXPECT_NEAR(MotorTorqueNm(kMotor, row.u, s->omega_rad_per_s), s->torque_N_m, 1e-12);
  }
  // ≈150 mN near 3.7 V and ≈50 mN at 2.75 V, 11 m/s (fig. 2E/F).
  EXPECT_NEAR(SolveMotorPropeller(kMotor, kProp, kSpec, 3.7, 0.0)->thrust_N, 0.150, 0.005);
  EXPECT_NEAR(SolveMotorPropeller(kMotor, kProp, kSpec, 2.75, 11.0)->thrust_N, 0.050, 0.002);
}

TEST(PropellerTest, InducedVelocityMatchesNormalizedEq25) {
  const double omega = 1500.0, v_s = 4.0, rp = kSpec.radius_m;
  const double a = kProp.c1 / (4 * M_PI * kSpec.rho_kg_per_m3 * std::pow(rp, 4));
  const double s = v_s / (rp * omega);
  const double x = 0.5 * std::sqrt((a + s) * (a + s) + 4 * a * (kProp.c2 - s)) - 0.5 * (a + s);
  EXPECT_NEAR(InducedVelocity(kProp, omega, v_s, kSpec), x * rp * omega, 1e-12);
  const double t = kProp.c1 * omega * omega * (kProp.c2 - x - s);
  EXPECT_NEAR(PropellerThrustN(kProp, omega, v_s, kSpec), t, 1e-12);
  EXPECT_NEAR(PropellerTorqueNm(kProp, omega, v_s, kSpec),
              kProp.c3 * omega * omega + rp * t * (kProp.kappa_p * x + s), 1e-15);
  // Eq. 24 holds with the same constant: t_p = 4πρ r_p² v_i (v_i + v_s).
  const double vi = x * rp * omega;
  EXPECT_NEAR(t, 4 * M_PI * kSpec.rho_kg_per_m3 * rp * rp * vi * (vi + v_s), 1e-12);
}

TEST(PropellerTest, ThrustFallsWithFreeStream) {
  double previous = 1e9;
  for (double v = 0.0; v <= 11.0; v += 1.0) {
    const double t = SolveMotorPropeller(kMotor, kProp, kSpec, 2.75, v)->thrust_N;
    EXPECT_LT(t, previous) << v;
    previous = t;
  }
  EXPECT_LT(PropellerThrustN(kProp, 1500.0, 5.0, kSpec), PropellerThrustN(kProp, 1500.0, 0.0, kSpec));
}

TEST(PropellerTest, ErrorsAreSpecific) {
  EXPECT_EQ(SolveMotorPropeller(kMotor, kProp, PropellerSpec{0.0, 1.2}, 2.0, 0.0).status().code(),
            StatusCode::kOutOfRange);
  EXPECT_EQ(SolveMotorPropeller(kMotor, kProp, kSpec, -1.0, 0.0).status().code(), StatusCode::kOutOfRange);
  EXPECT_EQ(SolveMotorPropeller(kMotor, kProp, kSpec, 2.0, -1.0).status().code(), StatusCode::kOutOfRange);
  EXPECT_EQ(SolveMotorPropeller(kMotor, kProp, kSpec, NAN, 0.0).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(SolveMotorPropeller(MotorConstants{0.0, 0.87}, kProp, kSpec, 2.0, 0.0).status().code(),
            StatusCode::kOutOfRange);
  // A free stream so fast that it drives the propeller: no steady state in
  // (0, u/k_m) and the message says so.
  const Result<MotorPropellerState<double>> windmill = SolveMotorPropeller(kMotor, kProp, kSpec, 0.2, 40.0);
  EXPECT_EQ(windmill.status().code(), StatusCode::kInternal);
  EXPECT_NE(windmill.status().message().find("no motor-propeller steady state"), std::string::npos);
}

// dω/dθ, dt/dθ, di/dθ by the implicit-function theorem match central
// differences (relative step 1e-6) of the double steady state. (Manual
// differences: ceres::GradientChecker's results cross the Eigen allocator
// boundary of the prebuilt libceres, which ASan builds cannot share.)
TEST(PropellerTest, SteadyStateDerivativesMatchFiniteDifferences) {
  using J = ceres::Jet<double, 4>;
  const double theta[4] = {kProp.c1, kProp.c2, kProp.c3, kProp.kappa_p};
  for (double v_s : {0.0, 6.0}) {
    const PropellerCoefficients<J> pj{J(theta[0], 0), J(theta[1], 1), J(theta[2], 2), J(theta[3], 3)};
    const Result<MotorPropellerState<J>> s = SolveMotorPropeller(kMotor, pj, kSpec, 2.2, v_s);
    ASSERT_TRUE(s.ok());
    for (int j = 0; j < 4; ++j) {
      double plus[4], minus[4];
      std::copy(theta, theta + 4, plus);
      std::copy(theta, theta + 4, minus);
      const double h = 1e-6 * theta[j];
      plus[j] += h;
      minus[j] -= h;
      const auto sp = *SolveMotorPropeller(kMotor, PropellerCoefficients<double>{plus[0], plus[1], plus[2], plus[3]}, kSpec, 2.2, v_s);
      const auto sm = *SolveMotorPropeller(kMotor, PropellerCoefficients<double>{minus[0], minus[1], minus[2], minus[3]}, kSpec, 2.2, v_s);
      const double dw = (sp.omega_rad_per_s - sm.omega_rad_per_s) / (2 * h);
      const double dt = (sp.thrust_N - sm.thrust_N) / (2 * h);
      const double di = (sp.current_A - sm.current_A) / (2 * h);
      EXPECT_NEAR(s->omega_rad_per_s.v[j], dw, 1e-5 * std::abs(dw)) << "v_s " << v_s << " param " << j;
      EXPECT_NEAR(s->thrust_N.v[j], dt, 1e-5 * std::abs(dt)) << "v_s " << v_s << " param " << j;
      EXPECT_NEAR(s->current_A.v[j], di, 1e-5 * std::abs(di)) << "v_s " << v_s << " param " << j;
      EXPECT_NE(s->omega_rad_per_s.v[j], 0.0);
    }
  }
}

}  // namespace
}  // namespace samara::models
