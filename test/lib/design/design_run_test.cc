#include "lib/design/design_run.h"

#include <gtest/gtest.h>

#include <cmath>

#include "test/lib/design/design_fixtures.h"

namespace samara::design {
namespace {

bool HasNonFinite(const nlohmann::json& j) {
  if (j.is_number_float()) return !std::isfinite(j.get<double>());
  if (j.is_array() || j.is_object()) {
    for (const auto& e : j) {
      if (HasNonFinite(e)) return true;
    }
  }
  return false;
}

DesignSettings FastPaperSettings() {
  DesignSettings s = testing::PaperSettings();
  s.solver.starts = 6;
  s.solver.nelder_mead_starts = 1;
  s.sweep_points = 5;
  return s;
}

TEST(DesignRunTest, JsonHoldsTheContractKeys) {
  const DesignSettings s = FastPaperSettings();
  Result<DesignRun> run = RunDesign(s);
  ASSERT_TRUE(run.ok()) << run.status().message();
  const nlohmann::json j = DesignRunToJson(s, *run);
  for (const char* key :
       {"mass_kg", "mass_breakdown", "power_W",      "u_m",   "omega",     "r_m",      "beta_deg",
        "r_root",  "r_tip",          "aspect_ratio", "wing",  "alpha_deg", "C_L0",     "C_L1",
        "C_D0",    "C_D1",           "rho",          "motor", "prop",      "stability"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  for (const char* key : {"k_m", "R_m", "count"}) EXPECT_TRUE(j["motor"].contains(key)) << key;
  for (const char* key : {"c1", "c2", "c3", "kappa_p", "r_p"})
    EXPECT_TRUE(j["prop"].contains(key)) << key;
  for (const char* key : {"stable", "margin_1_m", "margin_2_m"})
    EXPECT_TRUE(j["stability"].contains(key)) << key;
  EXPECT_TRUE(j["stability"]["stable"].is_boolean());
  EXPECT_EQ(j["wing"]["r"].size(), j["wing"]["chord"].size());
  EXPECT_EQ(j["alpha_deg"].size(), j["wing"]["r"].size());
  EXPECT_DOUBLE_EQ(j["wing"]["r"].front().get<double>(), j["r_root"].get<double>());
  EXPECT_DOUBLE_EQ(j["wing"]["r"].back().get<double>(), j["r_tip"].get<double>());
  double sum = 0.0;
  for (const auto& [k, v] : j["mass_breakdown"].items()) sum += v.get<double>();
  EXPECT_NEAR(sum, j["mass_kg"].get<double>(), 1e-15);
  EXPECT_FALSE(HasNonFinite(j));
  EXPECT_EQ(j["mode"], "optimize");
  EXPECT_TRUE(j["methods"]["constrained"]["feasible"].get<bool>());
  EXPECT_EQ(j["motor"]["count"], 2);
}

// Evaluating the optimum (from its JSON) gives the optimum's figures.
TEST(DesignRunTest, EvaluatingTheOptimumGivesItsFigures) {
  const DesignSettings s = FastPaperSettings();
  Result<DesignRun> opt = RunDesign(s);
  ASSERT_TRUE(opt.ok());
  const nlohmann::json j = DesignRunToJson(s, *opt);
  DesignFile file;
  file.name = "optimum.json";
  file.design.r_m = j["r_m"];
  file.design.beta_rad = j["beta_deg"].get<double>() * M_PI / 180.0;
  file.design.r_root_m = j["r_root"];
  file.design.r_tip_m = j["r_tip"];
  file.design.gamma = j["gamma"].get<std::vector<double>>();
  RunOptions o;
  o.evaluate = file;
  Result<DesignRun> ev = RunDesign(s, o);
  ASSERT_TRUE(ev.ok()) << ev.status().message();
  const HoverState& a = opt->point.hover;
  const HoverState& b = ev->point.hover;
  EXPECT_NEAR(b.propulsion.power_W, a.propulsion.power_W, 1e-9 * a.propulsion.power_W);
  EXPECT_NEAR(b.propulsion.u_m_V, a.propulsion.u_m_V, 1e-9);
  EXPECT_NEAR(b.omega_rad_per_s, a.omega_rad_per_s, 1e-9 * a.omega_rad_per_s);
  EXPECT_NEAR(b.mass.total_kg, a.mass.total_kg, 1e-15);
  EXPECT_NEAR(b.aspect_ratio, a.aspect_ratio, 1e-12);
  EXPECT_TRUE(ev->point.feasible);
  EXPECT_FALSE(ev->optimum.has_value());
  EXPECT_TRUE(ev->sweep.empty());
  const nlohmann::json je = DesignRunToJson(s, *ev);
  EXPECT_EQ(je["mode"], "evaluate");
  EXPECT_EQ(je["alpha_deg"], j["alpha_deg"]);
  EXPECT_EQ(je["stability"]["stable"], j["stability"]["stable"]);
}

TEST(DesignRunTest, EvaluatingTheShippedPrototype) {
  const DesignSettings s = FastPaperSettings();
  Result<DesignFile> f =
      LoadDesignFile(std::string(SAMARA_DATASETS_DIR) + "/design/prototype.toml");
  ASSERT_TRUE(f.ok()) << f.status().message();
  RunOptions o;
  o.evaluate = *f;
  Result<DesignRun> run = RunDesign(s, o);
  ASSERT_TRUE(run.ok()) << run.status().message();
  EXPECT_TRUE(run->point.feasible);
  EXPECT_NEAR(run->point.design.r_m, 0.247, 1e-12);
  EXPECT_NEAR(run->point.hover.aspect_ratio, 3.7, 0.1);
  EXPECT_LT(run->fit_error_m, 0.5e-3);
  // The paper-like planform at the paper's pitch flies near the paper's α ≈ 11°.
  double sum = 0.0, n = 0.0;
  for (const SpanStation& st : run->profile) {
    if (st.loaded) {
      sum += st.alpha_rad * 180 / M_PI;
      n += 1;
    }
  }
  EXPECT_NEAR(sum / n, 11.0, 1.5);
  const std::string text = DesignRunSummary(s, *run);
  EXPECT_NE(text.find("evaluated 'paper-like prototype'"), std::string::npos);
}

}  // namespace
}  // namespace samara::design
