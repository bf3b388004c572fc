#include "lib/design/hover.h"

#include <gtest/gtest.h>

#include <cmath>

#include "lib/models/revolving_wing.h"
#include "test/lib/design/design_fixtures.h"

namespace samara::design {
namespace {

using testing::PaperLikeModels;
using testing::TaperedDesign;

// The trimmed hover satisfies both equations when checked with lib/models
// directly: C_T Ω² = m g and n r_m t_p(u_m, Ω r_m) = C_Q Ω².
TEST(HoverTest, TrimmedHoverBalancesWeightAndYawTorque) {
  const HoverModel model(PaperLikeModels(), MassModel(), 16);
  const VehicleDesign d = TaperedDesign();
  Result<HoverState> h = model.Trimmed(d);
  ASSERT_TRUE(h.ok()) << h.status().message();
  const models::WingGeometry wing =
      *models::WingGeometry::FromPolynomial("w", d.r_root_m, d.r_tip_m, d.gamma);
  const models::WingCoefficients<double> k =
      models::RevolvingWingModel::Create(wing, 16)->Coefficients(PaperLikeModels().lift_drag,
                                                                 d.beta_rad);
  EXPECT_DOUBLE_EQ(h->C_T, k.C_T);
  EXPECT_DOUBLE_EQ(h->C_Q, k.C_Q);
  const double weight = h->mass.total_kg * kStandardGravity;
  const double w2 = h->omega_rad_per_s * h->omega_rad_per_s;
  EXPECT_NEAR(k.C_T * w2, weight, 1e-14 * weight);
  const DesignModels m = PaperLikeModels();
  Result<models::MotorPropellerState<double>> s = models::SolveMotorPropeller(
      m.motor, m.propeller, m.propeller_spec(), h->propulsion.u_m_V, h->omega_rad_per_s * d.r_m);
  ASSERT_TRUE(s.ok());
  EXPECT_NEAR(2 * d.r_m * s->thrust_N, k.C_Q * w2, 1e-9 * k.C_Q * w2);
  EXPECT_NEAR(2 * s->power_W, h->propulsion.power_W, 1e-8 * h->propulsion.power_W);
  EXPECT_LT(std::abs(h->yaw_residual), 1e-12);
  EXPECT_LT(std::abs(h->hover_residual), 1e-14);
  EXPECT_NEAR(h->aspect_ratio, wing.AspectRatio(), 1e-12);
  EXPECT_NEAR(h->area_m2, wing.AreaM2(), 1e-15);
}

TEST(HoverTest, AtVoltageReportsTheYawImbalance) {
  const HoverModel model(PaperLikeModels(), MassModel(), 16);
  const VehicleDesign d = TaperedDesign();
  const HoverState trimmed = *model.Trimmed(d);
  const double u = trimmed.propulsion.u_m_V;
  const HoverState same = *model.AtVoltage(d, u);
  EXPECT_LT(std::abs(same.yaw_residual), 1e-9);
  EXPECT_NEAR(same.propulsion.power_W, trimmed.propulsion.power_W,
              1e-9 * trimmed.propulsion.power_W);
  // More voltage, more thrust than the wing's torque needs.
  EXPECT_GT(model.AtVoltage(d, u + 0.2)->yaw_residual, 0.01);
  EXPECT_LT(model.AtVoltage(d, u - 0.2)->yaw_residual, -0.01);
}

// The inverse propulsion solve agrees with the forward steady state at the
// operating points of docs/models.md §10's table (static, and in a free stream).
TEST(HoverTest, PropulsionForThrustInvertsTheSteadyState) {
  const HoverModel model(PaperLikeModels(), MassModel(), 16);
  for (double u : {1.0, 1.94, 2.75}) {
    for (double vs : {0.0, 4.0, 9.0}) {
      const PropulsionState fwd = *model.PropulsionAtVoltage(u, vs);
      Result<PropulsionState> inv = model.PropulsionForThrust(fwd.thrust_N, vs);
      ASSERT_TRUE(inv.ok()) << inv.status().message();
      EXPECT_NEAR(inv->u_m_V, u, 1e-9 * u) << "u " << u << " v_s " << vs;
      EXPECT_NEAR(inv->current_A, fwd.current_A, 1e-9 * fwd.current_A);
      EXPECT_NEAR(inv->omega_rad_per_s, fwd.omega_rad_per_s, 1e-9 * fwd.omega_rad_per_s);
    }
  }
  // docs/models.md §10: 62.9 mN at 1.94 V static, 1.070 A.
  const PropulsionState p = *model.PropulsionAtVoltage(1.94, 0.0);
  EXPECT_NEAR(p.thrust_N, 62.9e-3, 0.1e-3);
  EXPECT_NEAR(p.current_A, 1.070, 0.001);
  EXPECT_NEAR(p.power_W, 2 * 1.94 * p.current_A, 1e-12);
  EXPECT_EQ(model.PropulsionForThrust(-1.0, 0.0).status().code(), StatusCode::kOutOfRange);
}

TEST(HoverTest, ProfileGivesAlphaAndLiftAlongTheSpan) {
  const HoverModel model(PaperLikeModels(), MassModel(), 16);
  const VehicleDesign d = TaperedDesign();
  Result<std::vector<SpanStation>> p = model.Profile(d, 41);
  ASSERT_TRUE(p.ok());
  ASSERT_EQ(p->size(), 41u);
  EXPECT_DOUBLE_EQ(p->front().r_m, d.r_root_m);
  EXPECT_DOUBLE_EQ(p->back().r_m, d.r_tip_m);
  const HoverState h = *model.Trimmed(d);
  // Trapezoidal ∫ lift dr over both wings is the weight (to the rule's error).
  double thrust = 0.0;
  for (std::size_t k = 1; k < p->size(); ++k) {
    thrust += ((*p)[k].lift_N_per_m + (*p)[k - 1].lift_N_per_m) * ((*p)[k].r_m - (*p)[k - 1].r_m);
  }
  EXPECT_NEAR(thrust, h.mass.total_kg * kStandardGravity,
              0.01 * h.mass.total_kg * kStandardGravity);
  for (const SpanStation& s : *p) {
    ASSERT_TRUE(s.loaded);
    EXPECT_NEAR(s.alpha_rad, d.beta_rad - s.phi_rad, 1e-15);
    EXPECT_GT(s.alpha_rad, 0.0);
  }
}

TEST(HoverTest, DesignsWithoutLiftOrChordAreErrors) {
  const HoverModel model(PaperLikeModels(), MassModel(), 16);
  VehicleDesign d = TaperedDesign();
  d.gamma = {-0.01};
  EXPECT_EQ(model.Trimmed(d).status().code(), StatusCode::kOutOfRange);
  d = TaperedDesign();
  d.r_tip_m = d.r_root_m;
  EXPECT_FALSE(model.Trimmed(d).ok());
  DesignModels no_lift = PaperLikeModels();
  no_lift.lift_drag.C_L0 = -2.0;
  no_lift.lift_drag.C_L1 = 0.5;
  EXPECT_NE(
      HoverModel(no_lift, MassModel()).Trimmed(TaperedDesign()).status().message().find("no lift"),
      std::string::npos);
}

}  // namespace
}  // namespace samara::design
