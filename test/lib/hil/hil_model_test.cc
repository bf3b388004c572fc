// lib/hil's prediction from a simulated rig's truth: the power of the
// motors in parallel against docs/models.md §10's static operating points, the
// free stream lowering it (fig. S8B), and C_T from the rig's wing.
#include "lib/hil/hil_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

namespace samara::hil {
namespace {

std::string Read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(HilModel, PowerOfTheShippedRigMatchesThePaperlikeOperatingPoints) {
  Result<std::optional<HilTruth>> t =
      ParseHilTruth(Read(std::string(SAMARA_DATASETS_DIR) + "/rigs/sim_hil.toml"), "sim_hil.toml");
  ASSERT_TRUE(t.ok()) << t.status().message();
  ASSERT_TRUE(t->has_value());
  const HilTruth& truth = **t;
  EXPECT_EQ(truth.motor_count, 2);
  EXPECT_DOUBLE_EQ(truth.r_m, 0.247);
  // docs/models.md §10: 1.700 A per motor at 2.75 V, 1.070 A at 1.94 V, no free stream.
  EXPECT_NEAR(*PredictPowerW(truth, 2.75, 0.0), 2 * 2.75 * 1.700, 2 * 2.75 * 0.001);
  EXPECT_NEAR(*PredictPowerW(truth, 1.94, 0.0), 2 * 1.94 * 1.070, 2 * 1.94 * 0.001);
  // In the free stream v_s = Ω r_m of the revolving platform.
  Result<models::MotorPropellerState<double>> at =
      models::SolveMotorPropeller(truth.motor, truth.prop, truth.prop_spec, 2.53, 18.8 * 0.247);
  ASSERT_TRUE(at.ok());
  EXPECT_NEAR(*PredictPowerW(truth, 2.53, 18.8), 2 * at->power_W, 1e-12);
  EXPECT_GT(std::abs(*PredictPowerW(truth, 2.53, 25.0) - *PredictPowerW(truth, 2.53, 10.0)), 0.01);
  EXPECT_DOUBLE_EQ(*PredictPowerW(truth, 0.0, 18.8), 0.0);
  ASSERT_TRUE(truth.C_T.has_value());
  EXPECT_GT(*truth.C_T, 0.0);
}

TEST(HilModel, OtherRigsHaveNoHilTruth) {
  Result<std::optional<HilTruth>> t = ParseHilTruth(
      Read(std::string(SAMARA_DATASETS_DIR) + "/rigs/sim_prop.toml"), "sim_prop.toml");
  ASSERT_TRUE(t.ok());
  EXPECT_FALSE(t->has_value());
  EXPECT_FALSE(ParseHilTruth("[sim\n", "bad.toml").ok());
  Result<std::optional<HilTruth>> bad =
      ParseHilTruth("[sim]\npayload = \"hil\"\n[sim.motor]\nk_m = \"x\"\n", "bad.toml");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("bad.toml:4:7"), std::string::npos)
      << bad.status().message();
}

}  // namespace
}  // namespace samara::hil
