#include "lib/design/sensitivity.h"

#include <gtest/gtest.h>

#include <cmath>

#include "test/lib/design/design_fixtures.h"

namespace samara::design {
namespace {

struct Fixture {
  DesignSettings settings;
  std::unique_ptr<HoverModel> model;
  std::unique_ptr<DesignOptimizer> optimizer;
  DesignPoint optimum;
};

const Fixture& Solved() {
  static const Fixture* f = [] {
    auto* x = new Fixture;
    x->settings = testing::PaperSettings();
    x->settings.solver.starts = 6;
    x->model = std::make_unique<HoverModel>(x->settings.identified.models, x->settings.mass,
                                            x->settings.wing_nodes);
    x->optimizer =
        std::make_unique<DesignOptimizer>(*x->model, x->settings.limits, x->settings.solver);
    const MethodResult r = x->optimizer->SolveConstrained();
    EXPECT_TRUE(r.feasible);
    x->optimum = *r.best;
    return x;
  }();
  return *f;
}

// The envelope theorem: the re-optimized power at p ± SE moves like the
// held design's first-order prediction, and never above the held design.
TEST(SensitivityTest, ReoptimizedPowerFollowsTheEnvelopeDerivative) {
  const Fixture& f = Solved();
  Result<SensitivityReport> r = AnalyzeSensitivity(*f.optimizer, f.settings.identified, f.optimum);
  ASSERT_TRUE(r.ok()) << r.status().message();
  ASSERT_EQ(r->parameters.size(), static_cast<std::size_t>(kParameterCount));
  const double p0 = f.optimum.hover.propulsion.power_W;
  for (const ParameterSensitivity& q : r->parameters) {
    ASSERT_GT(q.se, 0.0) << q.name;
    const double linear = q.dP_dp * q.se;
    for (double sign : {-1.0, 1.0}) {
      const double held = sign < 0 ? q.held_minus_W : q.held_plus_W;
      const double reopt = sign < 0 ? q.reoptimized_minus_W : q.reoptimized_plus_W;
      EXPECT_LE(reopt, held + 1e-6 * held) << q.name;
      // First order within 15 % of the change (or 1e-4 W).
      EXPECT_NEAR(reopt - p0, sign * linear, std::max(0.15 * std::abs(linear), 1e-4)) << q.name;
    }
  }
  // Lower drag, less power; more profile torque on the propeller, more power.
  EXPECT_GT(r->parameters[2].dP_dp, 0.0);  // C_D0
  EXPECT_LT(r->parameters[0].dP_dp, 0.0);  // C_L0
  EXPECT_GT(r->parameters[8].dP_dp, 0.0);  // c3
}

TEST(SensitivityTest, PowerSdIsTheCovariancePropagatedThroughTheGradient) {
  const Fixture& f = Solved();
  IdentifiedParameters p = f.settings.identified;
  // Correlate C_L0 with C_L1 (ρ = −0.8) and c2 with c3 (ρ = 0.5).
  p.covariance(0, 1) = p.covariance(1, 0) = -0.8 * p.se(0) * p.se(1);
  p.covariance(7, 8) = p.covariance(8, 7) = 0.5 * p.se(7) * p.se(8);
  SensitivityOptions o;
  o.reoptimize = false;
  Result<SensitivityReport> r = AnalyzeSensitivity(*f.optimizer, p, f.optimum, o);
  ASSERT_TRUE(r.ok());
  double var = 0.0, diag = 0.0;
  for (int i = 0; i < kParameterCount; ++i) {
    diag += std::pow(r->parameters[i].dP_dp * p.se(i), 2);
    for (int j = 0; j < kParameterCount; ++j) {
      var += r->parameters[i].dP_dp * p.covariance(i, j) * r->parameters[j].dP_dp;
    }
  }
  EXPECT_NEAR(r->power_sd_W, std::sqrt(var), 1e-12);
  EXPECT_NEAR(r->power_sd_diagonal_W, std::sqrt(diag), 1e-12);
  EXPECT_NE(r->power_sd_W, r->power_sd_diagonal_W);
  double shares = 0.0;
  for (const ParameterSensitivity& q : r->parameters) shares += q.variance_share;
  EXPECT_NEAR(shares, 1.0, 1e-12);
  EXPECT_EQ(r->parameters[0].reoptimized_plus_W, 0.0);  // not run
}

// The optimum is the least power over every voltage.
TEST(SensitivityTest, VoltageSweepNeverBeatsTheOptimum) {
  const Fixture& f = Solved();
  const double u_star = f.optimum.hover.propulsion.u_m_V;
  const std::vector<VoltagePoint> sweep =
      SweepVoltage(*f.optimizer, f.optimum,
                   {u_star - 0.2, u_star - 0.1, u_star + 0.05, u_star + 0.3, u_star + 0.6});
  ASSERT_EQ(sweep.size(), 5u);
  int feasible = 0;
  for (const VoltagePoint& v : sweep) {
    if (!v.feasible) continue;
    ++feasible;
    EXPECT_GE(v.power_W, f.optimum.hover.propulsion.power_W * (1 - 1e-6)) << v.u_m_V;
  }
  EXPECT_GE(feasible, 3);
  // Below the optimum's voltage no design balances the wing torque.
  EXPECT_FALSE(sweep[0].feasible);
  EXPECT_TRUE(sweep[2].feasible);
  EXPECT_LT(sweep[2].power_W, sweep[4].power_W);
}

TEST(SensitivityTest, DesignVariablesNearTheOptimum) {
  const Fixture& f = Solved();
  SensitivityOptions o;
  o.reoptimize = false;
  Result<SensitivityReport> r =
      AnalyzeSensitivity(*f.optimizer, f.settings.identified, f.optimum, o);
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r->design.size(), 12u);  // r_m, beta, r_root, r_tip, chord scale, b_0..b_6
  EXPECT_EQ(r->design[0].name, "r_m");
  // r_m is free at the optimum: stationary, and both neighbours feasible and no better.
  const DesignVariableSensitivity& rm = r->design[0];
  EXPECT_TRUE(rm.minus_feasible && rm.plus_feasible);
  EXPECT_LT(std::abs(rm.dP_dx) * rm.step, 1e-4 * f.optimum.hover.propulsion.power_W);
  EXPECT_GE(rm.minus_W, f.optimum.hover.propulsion.power_W * (1 - 1e-6));
  // r_tip sits on its limit: moving it out is infeasible and would save power.
  const DesignVariableSensitivity& tip = r->design[3];
  EXPECT_FALSE(tip.plus_feasible);
  EXPECT_LT(tip.dP_dx, 0.0);
  ASSERT_EQ(r->scans.size(), 5u);
  for (const DesignScan& s : r->scans) EXPECT_EQ(s.change_percent.size(), s.power_W.size());
}

}  // namespace
}  // namespace samara::design
