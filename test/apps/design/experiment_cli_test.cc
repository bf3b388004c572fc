// End-to-end tests of `samara experiment`: the built CLI on the shipped
// wing campaign (datasets/plans/wing_campaign.toml) with the prior from
// `samara sysid wing --json` on the shipped wing dataset.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "lib/campaign/plan.h"
#include "test/apps/sysid/cli_runner.h"

namespace samara::testing {
namespace {

const std::string kDatasets = SAMARA_DATASETS_DIR;
const std::string kWingPlan = kDatasets + "/plans/wing_campaign.toml";

TEST(ExperimentCliTest, WritesAPlanThatReachesTheBaselineInLessTime) {
  TempDir dir;
  const CliRun fit = RunCli({"sysid", "wing", "--coeffs", kDatasets + "/sysid/wing/coeffs.csv",
                             "--geometry", kDatasets + "/sysid/wing/geometry.csv", "--json",
                             dir.File("wing.json")},
                            dir);
  ASSERT_EQ(fit.exit_code, 0) << fit.err;
  const CliRun run = RunCli({"experiment", kWingPlan, "--prior", dir.File("wing.json"), "--out",
                             dir.File("d_opt.toml"), "--json", dir.File("d.json")},
                            dir);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.out.find("predicted SE"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("bench time: baseline 29 configurations"), std::string::npos) << run.out;
  const nlohmann::json j = ReadJson(dir.File("d.json"));
  EXPECT_EQ(j["baseline"]["configurations"], 29);
  EXPECT_EQ(j["selection"], "reach_baseline");
  EXPECT_LT(j["design"]["configurations"].get<int>(), 29);
  EXPECT_LT(j["design"]["bench_time_s"].get<double>(), j["baseline"]["bench_time_s"].get<double>());
  for (const char* p : {"C_L0_se", "C_L1_se", "C_D0_se", "C_D1_se"}) {
    EXPECT_LE(j["design"][p].get<double>(), j["baseline"][p].get<double>()) << p;
  }
  // The plan is one `samara run` accepts, with the runs the JSON lists.
  Result<campaign::Plan> plan = campaign::LoadPlan(dir.File("d_opt.toml"));
  ASSERT_TRUE(plan.ok()) << plan.status().ToString();
  ASSERT_EQ(plan->runs.size(), j["design"]["runs"].size());
  EXPECT_NEAR(plan->PlannedDurationS(), j["design"]["bench_time_s"].get<double>(), 1e-6);
  for (std::size_t i = 0; i < plan->runs.size(); ++i) {
    EXPECT_EQ(plan->runs[i].wing, j["design"]["runs"][i]["wing"]);
    EXPECT_DOUBLE_EQ(plan->runs[i].beta_deg, j["design"]["runs"][i]["beta_deg"].get<double>());
  }
  // The prior is the fit's, not the paper-like default.
  EXPECT_EQ(j["prior"]["source"], dir.File("wing.json"));
  EXPECT_DOUBLE_EQ(j["prior"]["C_L1"].get<double>(), ReadJson(dir.File("wing.json"))["C_L1"].get<double>());
}

TEST(ExperimentCliTest, FixedCountAndNoOverwrite) {
  TempDir dir;
  const std::string out = dir.File("p.toml");
  const CliRun run = RunCli({"experiment", kWingPlan, "--configs", "6", "--out", out}, dir);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  Result<campaign::Plan> plan = campaign::LoadPlan(out);
  ASSERT_TRUE(plan.ok()) << plan.status().ToString();
  EXPECT_EQ(plan->runs.size(), 6u);
  EXPECT_EQ(plan->name, "p");
  // An existing plan is not replaced without --force, and is with it.
  const CliRun again = RunCli({"experiment", kWingPlan, "--configs", "5", "--out", out}, dir);
  EXPECT_EQ(again.exit_code, 1) << again.err;
  EXPECT_EQ(campaign::LoadPlan(out)->runs.size(), 6u);
  const CliRun forced =
      RunCli({"experiment", kWingPlan, "--configs", "5", "--out", out, "--force"}, dir);
  ASSERT_EQ(forced.exit_code, 0) << forced.err;
  EXPECT_EQ(campaign::LoadPlan(out)->runs.size(), 5u);
}

// A `samara replay --json` prior brings the bench's measured noise (unless
// --thrust-sd / --torque-sd say otherwise).
TEST(ExperimentCliTest, ReplayPriorSetsTheNoise) {
  TempDir dir;
  const std::string entry =
      R"({"residual_sd": {"thrust": 1e-5, "torque": 2e-6}, "C_T_se": 3e-9, "C_T_se_fit": 1e-9,)"
      R"( "C_Q_se": 2e-10, "C_Q_se_fit": 1e-10})";
  const std::string replay = dir.Write(
      "replay.json", R"({"wing": {"C_L0": 0.1, "C_L1": 1.7, "C_D0": 0.0437, "C_D1": 1.106},)"
                     R"( "ctcq": [)" + entry + ", " + entry + ", " + entry + "]}");
  const CliRun run = RunCli({"experiment", kWingPlan, "--prior", replay, "--configs", "8",
                             "--out", dir.File("p.toml"), "--json", dir.File("p.json")},
                            dir);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json j = ReadJson(dir.File("p.json"));
  EXPECT_NEAR(j["noise"]["thrust_sd_N"].get<double>(), 3e-5, 1e-15);
  EXPECT_NEAR(j["noise"]["torque_sd_N_m"].get<double>(), 4e-6, 1e-16);
  const CliRun given = RunCli({"experiment", kWingPlan, "--prior", replay, "--configs", "8",
                               "--torque-sd", "1e-5", "--out", dir.File("q.toml"), "--json",
                               dir.File("q.json")},
                              dir);
  ASSERT_EQ(given.exit_code, 0) << given.err;
  const nlohmann::json q = ReadJson(dir.File("q.json"));
  EXPECT_NEAR(q["noise"]["thrust_sd_N"].get<double>(), 3e-5, 1e-15);
  EXPECT_DOUBLE_EQ(q["noise"]["torque_sd_N_m"].get<double>(), 1e-5);
}

TEST(ExperimentCliTest, RefusesBadInput) {
  TempDir dir;
  const std::string bad_prior = dir.Write("bad.json", "{\"C_L0\": 0.1}");
  const CliRun r1 = RunCli({"experiment", kWingPlan, "--prior", bad_prior, "--out", dir.File("a.toml")}, dir);
  EXPECT_EQ(r1.exit_code, 1);
  EXPECT_NE(r1.err.find("bad.json"), std::string::npos) << r1.err;
  const CliRun r2 = RunCli({"experiment", kWingPlan, "--pitch-max", "95", "--out", dir.File("b.toml")}, dir);
  EXPECT_EQ(r2.exit_code, 1) << r2.err;
  EXPECT_NE(r2.err.find("pitch grid"), std::string::npos) << r2.err;
  const CliRun r3 = RunCli({"experiment", kWingPlan, "--configs", "2", "--out", dir.File("c.toml")}, dir);
  EXPECT_EQ(r3.exit_code, 2) << r3.err;
  EXPECT_FALSE(std::filesystem::exists(dir.File("a.toml")));
  EXPECT_FALSE(std::filesystem::exists(dir.File("b.toml")));
}

}  // namespace
}  // namespace samara::testing
