#include "lib/dashboard/rig_geometry.h"

#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

namespace samara::dashboard {
namespace {

std::string Read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(RigGeometry, TheShippedSimulatedRigs) {
  auto g = GeometryFromRigText(Read(std::string(SAMARA_DATASETS_DIR) + "/rigs/sim_wing.toml"),
                               "sim_wing.toml");
  ASSERT_TRUE(g.ok()) << g.status().ToString();
  ASSERT_TRUE(g->has_value());
  EXPECT_EQ((*g)->thrust_axis, reduction::kTx);
  EXPECT_EQ((*g)->arm_m, 0.150);
  EXPECT_EQ((*g)->thrust_sign, 1.0);
  EXPECT_EQ((*g)->torque_sign, 1.0);
}

TEST(RigGeometry, ARealRigTableWinsOverTheSimulator) {
  auto g = GeometryFromRigText(
      "[load_cell_geometry]\narm_m = 0.2\nthrust_axis = \"Ty\"\nthrust_sign = -1\n"
      "[sim.load_cell]\narm_m = 0.15\n",
      "rig.toml");
  ASSERT_TRUE(g.ok());
  EXPECT_EQ((*g)->thrust_axis, reduction::kTy);
  EXPECT_EQ((*g)->arm_m, 0.2);
  EXPECT_EQ((*g)->thrust_sign, -1.0);
}

TEST(RigGeometry, NoTableIsNoGeometry) {
  auto g = GeometryFromRigText("[rig]\nname = \"x\"\n", "rig.toml");
  ASSERT_TRUE(g.ok());
  EXPECT_FALSE(g->has_value());
}

TEST(RigGeometry, ErrorsNameTheFileLineAndKey) {
  auto bad_axis = GeometryFromRigText("[sim.load_cell]\nthrust_axis = \"Qx\"\n", "rig.toml");
  ASSERT_FALSE(bad_axis.ok());
  EXPECT_NE(bad_axis.status().message().find("rig.toml:2:"), std::string::npos)
      << bad_axis.status().message();
  EXPECT_NE(bad_axis.status().message().find("sim.load_cell.thrust_axis"), std::string::npos);
  auto bad_arm = GeometryFromRigText("[sim.load_cell]\narm_m = \"far\"\n", "rig.toml");
  ASSERT_FALSE(bad_arm.ok());
  EXPECT_NE(bad_arm.status().message().find("rig.toml:2:9: sim.load_cell.arm_m"), std::string::npos)
      << bad_arm.status().message();
  auto nan_arm = GeometryFromRigText("[sim.load_cell]\narm_m = nan\n", "rig.toml");
  EXPECT_FALSE(nan_arm.ok());
  auto syntax = GeometryFromRigText("[sim.load_cell\n", "rig.toml");
  ASSERT_FALSE(syntax.ok());
  EXPECT_NE(syntax.status().message().find("rig.toml:1:"), std::string::npos)
      << syntax.status().message();
}

}  // namespace
}  // namespace samara::dashboard
