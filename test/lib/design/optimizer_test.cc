#include "lib/design/optimizer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "lib/design/chord_polynomial.h"
#include "lib/models/propeller.h"
#include "lib/models/revolving_wing.h"
#include "test/lib/design/design_fixtures.h"

namespace samara::design {
namespace {

using testing::PaperSettings;

struct Solved {
  DesignSettings settings;
  std::unique_ptr<HoverModel> model;  // outlives the optimum, owned here
  DesignOptimum optimum;
};

const Solved& PaperOptimum() {
  static const Solved solved = [] {
    Solved s;
    s.settings = PaperSettings();
    s.model = std::make_unique<HoverModel>(s.settings.identified.models, s.settings.mass,
                                           s.settings.wing_nodes);
    Result<DesignOptimum> r = OptimizeDesign(*s.model, s.settings.limits, s.settings.solver);
    EXPECT_TRUE(r.ok()) << r.status().message();
    if (r.ok()) s.optimum = *r;
    return s;
  }();
  return solved;
}

// The optimum on the paper's settings, checked against lib/models directly:
// hover, yaw balance and every constraint hold to 1e-6 relative.
TEST(OptimizerTest, OptimumSatisfiesEveryConstraintTo1e6) {
  const Solved& s = PaperOptimum();
  ASSERT_TRUE(s.optimum.constrained.feasible);
  const DesignPoint& p = *s.optimum.constrained.best;
  const VehicleDesign& d = p.design;
  const DesignModels& m = s.settings.identified.models;
  const DesignLimits& l = s.settings.limits;
  const models::WingGeometry wing =
      *models::WingGeometry::FromPolynomial("w", d.r_root_m, d.r_tip_m, d.gamma);
  const models::WingCoefficients<double> k =
      models::RevolvingWingModel::Create(wing, s.settings.wing_nodes)
          ->Coefficients(m.lift_drag, d.beta_rad, m.rho_kg_per_m3);
  const double mass =
      ComputeMass(s.settings.mass, {d.r_m, d.r_root_m, d.r_tip_m, d.gamma}).total_kg;
  const double omega = p.hover.omega_rad_per_s, u = p.hover.propulsion.u_m_V;
  // Hover.
  EXPECT_NEAR(k.C_T * omega * omega, mass * m.g_m_per_s2, 1e-6 * mass * m.g_m_per_s2);
  // Yaw balance through the motor–propeller steady state at (u_m, Ω r_m).
  const models::MotorPropellerState<double> prop =
      *models::SolveMotorPropeller(m.motor, m.propeller, m.propeller_spec(), u, omega * d.r_m);
  const double torque = k.C_Q * omega * omega;
  EXPECT_NEAR(2 * d.r_m * prop.thrust_N, torque, 1e-6 * torque);
  EXPECT_NEAR(2 * prop.power_W, p.hover.propulsion.power_W, 1e-6 * p.hover.propulsion.power_W);
  // Planform: a dense scan of the chord, and AR from lib/models.
  const double span = d.r_tip_m - d.r_root_m;
  double max_c = -1.0, min_c = 1.0;
  for (int i = 0; i <= 100000; ++i) {
    const double c = EvaluatePolynomial(d.gamma, d.r_root_m + span * i / 100000.0);
    max_c = std::max(max_c, c);
    min_c = std::min(min_c, c);
  }
  EXPECT_LE(max_c, l.max_chord_per_span * span * (1 + 1e-6));
  EXPECT_GE(min_c, -1e-6 * l.max_chord_per_span * l.r_max_m);
  EXPECT_GE(wing.AspectRatio(), l.aspect_ratio_min * (1 - 1e-6));
  EXPECT_LE(d.r_m, l.r_max_m * (1 + 1e-6));
  EXPECT_LE(d.r_tip_m, l.r_max_m * (1 + 1e-6));
  EXPECT_GE(u, l.u_m_min_V);
  EXPECT_LE(u, l.u_m_max_V);
  EXPECT_LE(p.max_violation, 1e-6);
  // The optimum uses the platform: tip on its limit, the chord on its cap.
  EXPECT_NEAR(d.r_tip_m, l.r_max_m, 1e-6);
  EXPECT_NEAR(max_c, l.max_chord_per_span * span, 1e-6 * span);
}

// Other seeds and more starts find nothing better than the shipped
// settings' optimum (beyond 1e-4, the flatness of the chord-shape valley).
TEST(OptimizerTest, NoSeedFindsABetterFeasibleDesign) {
  const Solved& s = PaperOptimum();
  const double best = s.optimum.constrained.best->hover.propulsion.power_W;
  const HoverModel model(s.settings.identified.models, s.settings.mass, s.settings.wing_nodes);
  for (std::uint64_t seed : {1u, 2u, 3u, 4u, 5u, 6u}) {
    SolverSettings solver = s.settings.solver;
    solver.seed = seed;
    solver.starts = 8;
    const MethodResult r = DesignOptimizer(model, s.settings.limits, solver).SolveConstrained();
    ASSERT_TRUE(r.feasible);
    EXPECT_GE(r.best->hover.propulsion.power_W, best * (1 - 1e-4)) << "seed " << seed;
    // Every start that ends feasible ends no better either.
    for (const LocalRun& run : r.runs) {
      if (run.feasible) {
        EXPECT_GE(run.power_W, best * (1 - 1e-4)) << run.start;
      }
    }
  }
}

// Feasible moves of each variable from the optimum do not lower the power.
TEST(OptimizerTest, FeasibleNeighboursAreNoBetter) {
  const Solved& s = PaperOptimum();
  const DesignPoint& p = *s.optimum.constrained.best;
  const HoverModel model(s.settings.identified.models, s.settings.mass, s.settings.wing_nodes);
  const std::vector<double> b0 =
      MonomialToBernstein(p.design.gamma, p.design.r_root_m, p.design.r_tip_m);
  int feasible = 0;
  for (int var = 0; var < 11; ++var) {
    for (double step : {-1e-3, 1e-3}) {
      VehicleDesign d = p.design;
      std::vector<double> b = b0;
      if (var == 0) d.r_m += step;
      if (var == 1) d.beta_rad += step;
      if (var == 2) d.r_root_m += step;
      if (var == 3) d.r_tip_m += step;
      if (var >= 4) b[var - 4] += step * 0.1;
      d.gamma = BernsteinToMonomial(b, d.r_root_m, d.r_tip_m);
      Result<DesignPoint> q = AssessDesign(model, s.settings.limits, d);
      if (!q.ok() || !q->feasible) continue;
      ++feasible;
      EXPECT_GE(q->hover.propulsion.power_W, p.hover.propulsion.power_W * (1 - 1e-6))
          << "variable " << var << " step " << step;
    }
  }
  EXPECT_GE(feasible, 8);
}

// The paper's Nelder–Mead on a penalty lands feasible and close, and the
// constrained solver is at least as good.
TEST(OptimizerTest, NelderMeadReferenceAgrees) {
  const Solved& s = PaperOptimum();
  const MethodResult& nm = s.optimum.reference;
  ASSERT_TRUE(nm.best.has_value());
  EXPECT_LE(nm.best->max_violation, 1e-6);
  const double p_slsqp = s.optimum.constrained.best->hover.propulsion.power_W;
  const double p_nm = nm.best->hover.propulsion.power_W;
  EXPECT_GE(p_nm, p_slsqp * (1 - 1e-6));
  EXPECT_LT(p_nm, p_slsqp * 1.01);
  EXPECT_EQ(static_cast<int>(nm.runs.size()), s.settings.solver.nelder_mead_starts);
  EXPECT_NE(nm.method.find("Nelder-Mead"), std::string::npos);
  EXPECT_NE(s.optimum.constrained.method.find("SLSQP"), std::string::npos);
}

// A vehicle the wings and propellers cannot hover within the limits gets
// one clear error, not a design.
TEST(OptimizerTest, InfeasibleVehicleIsAClearError) {
  DesignSettings s = PaperSettings();
  s.mass.payload_kg = 0.200;
  s.solver.starts = 3;
  s.solver.nelder_mead_starts = 0;
  const HoverModel model(s.identified.models, s.mass, s.wing_nodes);
  Result<DesignOptimum> r = OptimizeDesign(model, s.limits, s.solver);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kOutOfRange);
  const std::string& msg = r.status().message();
  EXPECT_NE(msg.find("infeasible"), std::string::npos) << msg;
  EXPECT_NE(msg.find("g vehicle"), std::string::npos) << msg;
  EXPECT_NE(msg.find("u_m"), std::string::npos) << msg;
  EXPECT_EQ(msg.find('\n'), std::string::npos);
}

TEST(OptimizerTest, SettingsAreValidated) {
  DesignSettings s = PaperSettings();
  const HoverModel model(s.identified.models, s.mass, s.wing_nodes);
  SolverSettings bad = s.solver;
  bad.starts = 0;
  EXPECT_EQ(OptimizeDesign(model, s.limits, bad).status().code(), StatusCode::kOutOfRange);
  DesignLimits l = s.limits;
  l.r_root_min_m = 0.28;
  EXPECT_NE(OptimizeDesign(model, l, s.solver).status().message().find("no wing fits"),
            std::string::npos);
}

}  // namespace
}  // namespace samara::design
