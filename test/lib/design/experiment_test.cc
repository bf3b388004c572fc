#include "lib/design/experiment.h"

#include <cmath>
#include <numbers>
#include <set>
#include <string>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "lib/campaign/plan.h"
#include "lib/sysid/lift_drag_fit.h"
#include "lib/sysid/thrust_torque_fit.h"
#include "test/support/synthetic_bench.h"

namespace samara::design {
namespace {

campaign::Plan PaperPlan() {
  Result<campaign::Plan> plan = campaign::LoadPlan(SAMARA_DATASETS_DIR "/plans/wing_campaign.toml");
  EXPECT_TRUE(plan.ok()) << plan.status().ToString();
  return std::move(*plan);
}

// The synthetic bench's 29 configurations (test/support/synthetic_bench.h)
// as a plan: its geometry inline, every configuration at 2, 5, 8, 11, 14 π
// rad/s × 3 repeats with 20 s windows, as SyntheticWingPoints measures them.
campaign::Plan SyntheticBenchPlan() {
  std::string text = "[campaign]\nname = \"synthetic\"\n";
  std::string wing;
  for (const auto& g : testing::PaperLikeGeometryRows()) {
    if (g.wing != wing) {
      wing = g.wing;
      text += fmt::format("[geometry.{}]\n", wing);
      std::string r = "r_m = [", c = "chord_m = [";
      for (const auto& h : testing::PaperLikeGeometryRows()) {
        if (h.wing != wing) continue;
        r += fmt::format("{}, ", h.r);
        c += fmt::format("{}, ", h.chord);
      }
      text += r + "]\n" + c + "]\n";
    }
  }
  text += "[defaults]\nkind = \"wing\"\nrepeats = 3\nmeasure_s = 20\nrates_rad_per_s = [";
  for (double m : {2.0, 5.0, 8.0, 11.0, 14.0}) text += fmt::format("{}, ", m * std::numbers::pi);
  text += "]\n";
  for (const auto& c : testing::PaperLikeConfigurations()) {
    text += fmt::format("[[configs]]\nwing = \"{}\"\nbeta_deg = {}\n", c.wing, c.beta_deg);
  }
  Result<campaign::Plan> plan = campaign::ParsePlan(text, "synthetic.toml", ".");
  EXPECT_TRUE(plan.ok()) << plan.status().ToString();
  return std::move(*plan);
}

std::vector<int> All(std::size_t n) {
  std::vector<int> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = static_cast<int>(i);
  return v;
}

TEST(ExperimentDesignTest, BaselineIsThePlansWingRuns) {
  const campaign::Plan plan = PaperPlan();
  Result<std::vector<CandidateConfiguration>> base = BaselineConfigurations(plan, {});
  ASSERT_TRUE(base.ok()) << base.status().ToString();
  ASSERT_EQ(base->size(), 29u);
  const PredictedDesign d = PredictDesign(*base, All(base->size()));
  EXPECT_NEAR(d.duration_s, plan.PlannedDurationS(), 1e-9);
  for (double se : d.se) EXPECT_TRUE(std::isfinite(se) && se > 0.0);
  // A wing with 4 speeds at 2, 6, 10, 14 π: var C_T = σ² / (3 Σ Ω⁴).
  const CandidateConfiguration& w1 = base->front();
  EXPECT_EQ(w1.wing, "w1");
  double s4 = 0.0;
  for (double m : {2.0, 6.0, 10.0, 14.0}) s4 += 3 * std::pow(m * std::numbers::pi, 4);
  EXPECT_NEAR(w1.C_T_se, 0.5e-3 / std::sqrt(s4), 1e-6 * w1.C_T_se);
}

// The D-optimal choice of K configurations from the grid has at least the
// D-criterion of the paper's schedule of K = 29, and at K = 29 every SE is
// smaller; it is a set (no configuration twice).
TEST(ExperimentDesignTest, DOptimalBeatsPaperScheduleAtEqualK) {
  const campaign::Plan plan = PaperPlan();
  const auto base = BaselineConfigurations(plan, {});
  const auto cand = CandidateConfigurations(plan, {});
  ASSERT_TRUE(base.ok() && cand.ok());
  EXPECT_EQ(cand->size(), 6u * 11u);  // 6 wings × 0..50° by 5°
  const PredictedDesign paper = PredictDesign(*base, All(base->size()));
  Result<PredictedDesign> opt = SelectDOptimal(*cand, 29);
  ASSERT_TRUE(opt.ok()) << opt.status().ToString();
  EXPECT_EQ(opt->chosen.size(), 29u);
  EXPECT_EQ(std::set<int>(opt->chosen.begin(), opt->chosen.end()).size(), 29u);
  EXPECT_GT(opt->log_det_information, paper.log_det_information);
  // Exchange optimality: no single swap improves the chosen design.
  for (int p = 0; p < 29; p += 7) {
    for (int i = 0; i < static_cast<int>(cand->size()); i += 5) {
      std::vector<int> trial = opt->chosen;
      if (std::find(trial.begin(), trial.end(), i) != trial.end()) continue;
      trial[p] = i;
      EXPECT_LE(PredictDesign(*cand, trial).log_det_information,
                opt->log_det_information + 1e-9);
    }
  }
  // Fewer configurations reach the paper schedule's SEs in less bench time.
  Result<PredictedDesign> smallest = SmallestDesignReaching(*cand, paper.se);
  ASSERT_TRUE(smallest.ok()) << smallest.status().ToString();
  EXPECT_LT(smallest->chosen.size(), 29u);
  EXPECT_LT(smallest->duration_s, paper.duration_s);
  for (int j = 0; j < 4; ++j) EXPECT_LE(smallest->se[j], paper.se[j]);
}

// The prediction is what the identification chain reports: on simulated
// points (the synthetic bench's noise), `sysid ctcq` then the Eq. 21 fit,
// seeds 31–70.
//  - The spread of the estimates (the true SE) is within 25 % of the
//    predicted SE (40 seeds: the SD's own sampling error is ~11 %).
//  - The fit's reported SE, averaged over the seeds, is within 15 %: it
//    runs ~8 % above the prediction because the fit shapes its residual
//    variance by ctcq's estimated SEs (14 degrees of freedom each), and
//    E[σ²/ŝ²] = 14/12 inflates the level it estimates.
TEST(ExperimentDesignTest, PredictedSeMatchesTheFitsReportedSe) {
  const campaign::Plan plan = SyntheticBenchPlan();
  const auto base = BaselineConfigurations(plan, {});
  ASSERT_TRUE(base.ok()) << base.status().ToString();
  const PredictedDesign predicted = PredictDesign(*base, All(base->size()));
  const models::LiftDragCoefficients<double> truth = testing::PaperLiftDrag();
  const double truth_v[4] = {truth.C_L0, truth.C_L1, truth.C_D0, truth.C_D1};
  std::array<double, 4> mean_se{}, sum_sq{};
  constexpr int kSeeds = 40;
  for (int seed = 31; seed < 31 + kSeeds; ++seed) {
    auto cc = sysid::FitAllConfigurations(testing::ToSysid(testing::SyntheticWingPoints(seed)));
    ASSERT_TRUE(cc.ok());
    std::vector<sysid::WingConfiguration> configs;
    for (const auto& c : *cc) {
      configs.push_back({c.config, c.wing, c.pitch_rad, c.fit.C_T.value, c.fit.C_Q.value,
                         c.fit.C_T.se, c.fit.C_Q.se});
    }
    auto fit = sysid::FitLiftDragCoefficients(configs, testing::PaperLikeWings());
    ASSERT_TRUE(fit.ok() && fit->identification.identified());
    const double se[4] = {fit->C_L0.se, fit->C_L1.se, fit->C_D0.se, fit->C_D1.se};
    const double v[4] = {fit->C_L0.value, fit->C_L1.value, fit->C_D0.value, fit->C_D1.value};
    for (int j = 0; j < 4; ++j) {
      mean_se[j] += se[j] / kSeeds;
      sum_sq[j] += std::pow(v[j] - truth_v[j], 2);
    }
  }
  for (int j = 0; j < 4; ++j) {
    const double spread = std::sqrt(sum_sq[j] / kSeeds);
    EXPECT_NEAR(spread / predicted.se[j], 1.0, 0.25)
        << "parameter " << j << ": spread " << spread << ", predicted " << predicted.se[j];
    EXPECT_NEAR(mean_se[j] / predicted.se[j], 1.0, 0.15)
        << "parameter " << j << ": fit " << mean_se[j] << ", predicted " << predicted.se[j];
  }
}

// The written plan is a valid campaign plan with the chosen runs, their
// schedule and the baseline's duration per run.
TEST(ExperimentDesignTest, PlanRoundTripsThroughParsePlan) {
  const campaign::Plan plan = PaperPlan();
  ExperimentOptions o;
  o.pitch_step_deg = 2.5;
  const auto cand = CandidateConfigurations(plan, o);
  ASSERT_TRUE(cand.ok());
  Result<PredictedDesign> opt = SelectDOptimal(*cand, 8);
  ASSERT_TRUE(opt.ok());
  const std::string text = ExperimentPlanToml(plan, *cand, *opt, "d_opt", "eight \"configs\"");
  Result<campaign::Plan> back = campaign::ParsePlan(text, "d_opt.toml", "/nonexistent");
  ASSERT_TRUE(back.ok()) << back.status().ToString() << "\n" << text;
  ASSERT_EQ(back->runs.size(), 8u);
  EXPECT_EQ(back->description, "eight \"configs\"");
  EXPECT_NEAR(back->PlannedDurationS(), opt->duration_s, 1e-9);
  for (std::size_t i = 0; i < 8; ++i) {
    const CandidateConfiguration& c = (*cand)[opt->chosen[i]];
    EXPECT_EQ(back->runs[i].wing, c.wing);
    EXPECT_DOUBLE_EQ(back->runs[i].beta_deg, c.beta_deg);
    EXPECT_EQ(back->runs[i].steps.size(), plan.runs[c.schedule_run].steps.size());
    EXPECT_NE(back->Wing(c.wing), nullptr);
  }
  // Its own baseline configurations predict the same design.
  const auto again = BaselineConfigurations(*back, o);
  ASSERT_TRUE(again.ok());
  const PredictedDesign d = PredictDesign(*again, All(again->size()));
  for (int j = 0; j < 4; ++j) EXPECT_NEAR(d.se[j], opt->se[j], 1e-9 * opt->se[j]);
}

// The noise of a replay: medians over its configurations, the shared bias
// knots' share included; a sysid wing file has none; a bad entry is refused.
TEST(ExperimentDesignTest, NoiseFromReplayJson) {
  const auto entry = [](double t, double q, double scale) {
    return nlohmann::json{{"residual_sd", {{"thrust", t}, {"torque", q}}},
                          {"C_T_se", 2e-9 * scale}, {"C_T_se_fit", 2e-9},
                          {"C_Q_se", 3e-10 * scale}, {"C_Q_se_fit", 3e-10}};
  };
  nlohmann::json replay = {{"ctcq", {entry(1e-5, 1e-6, 3.0), entry(2e-5, 4e-6, 1.0),
                                     entry(9e-5, 2e-6, 2.0)}}};
  Result<std::optional<ExperimentNoise>> n = NoiseFromReplayJson(replay, "r.json");
  ASSERT_TRUE(n.ok() && n->has_value()) << n.status().ToString();
  EXPECT_NEAR((*n)->thrust_sd_N, 3e-5, 1e-18);     // median of 3e-5, 2e-5, 18e-5
  EXPECT_NEAR((*n)->torque_sd_N_m, 4e-6, 1e-18);   // median of 3e-6, 4e-6, 4e-6
  Result<std::optional<ExperimentNoise>> none =
      NoiseFromReplayJson(nlohmann::json{{"C_L0", 0.1}}, "w.json");
  ASSERT_TRUE(none.ok());
  EXPECT_FALSE(none->has_value());
  replay["ctcq"][1]["C_T_se_fit"] = 0.0;
  Result<std::optional<ExperimentNoise>> bad = NoiseFromReplayJson(replay, "r.json");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("r.json: ctcq[1]: C_T_se_fit"), std::string::npos);
}

TEST(ExperimentDesignTest, RefusesBadInput) {
  const campaign::Plan plan = PaperPlan();
  const auto cand = CandidateConfigurations(plan, {});
  ASSERT_TRUE(cand.ok());
  EXPECT_FALSE(SelectDOptimal(*cand, 2).ok());
  EXPECT_FALSE(SelectDOptimal(*cand, 67).ok());
  ExperimentOptions o;
  o.pitch_max_deg = 95.0;
  EXPECT_FALSE(CandidateConfigurations(plan, o).ok());
  o = ExperimentOptions{};
  o.noise.thrust_sd_N = 0.0;
  EXPECT_FALSE(CandidateConfigurations(plan, o).ok());
  o = ExperimentOptions{};
  o.prior.C_L1 = std::nan("");
  EXPECT_FALSE(BaselineConfigurations(plan, o).ok());
  // Two configurations (4 residuals for 4 parameters) identify nothing, as
  // the fit refuses them.
  const PredictedDesign two = PredictDesign(*cand, {0, 1});
  EXPECT_EQ(two.log_det_information, -std::numeric_limits<double>::infinity());
}

}  // namespace
}  // namespace samara::design
