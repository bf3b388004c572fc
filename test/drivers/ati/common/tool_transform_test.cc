#include "drivers/ati/common/tool_transform.h"

#include <gtest/gtest.h>

#include <cmath>

namespace samara::drivers::ati {
namespace {

Vector6d Wrench(double fx, double fy, double fz, double tx, double ty, double tz) {
  Vector6d w;
  w << fx, fy, fz, tx, ty, tz;
  return w;
}

TEST(ToolTransformTest, IdentityWhenZero) {
  EXPECT_TRUE(ToolTransformMatrix({}).isApprox(Matrix6d::Identity()));
}

TEST(ToolTransformTest, DisplacementMovesTheMomentCentre) {
  // A 2 N force along x applied at the tool origin 0.05 m up the z axis
  // produces 0.1 N·m about +y at the sensor; at the tool origin it is zero.
  ToolTransform t;
  t.displacement_m = {0, 0, 0.05};
  const Vector6d at_sensor = Wrench(2, 0, 0, 0, 0.1, 0);
  const Vector6d at_tool = ToolTransformMatrix(t) * at_sensor;
  EXPECT_TRUE(at_tool.isApprox(Wrench(2, 0, 0, 0, 0, 0), 1e-12)) << at_tool.transpose();
}

TEST(ToolTransformTest, RotationsFollowAtiConvention) {
  ToolTransform rz;
  rz.rotation_deg = {0, 0, 90};
  // Tool x = sensor y, tool y = −sensor x.
  EXPECT_TRUE((ToolTransformMatrix(rz) * Wrench(1, 0, 0, 0, 0, 5))
                  .isApprox(Wrench(0, -1, 0, 0, 0, 5), 1e-12));
  ToolTransform rx;
  rx.rotation_deg = {180, 0, 0};
  // A flip about x negates y and z of force and torque: an explicit,
  // configured flip, never an implicit one.
  EXPECT_TRUE((ToolTransformMatrix(rx) * Wrench(1, 2, 3, 4, 5, 6))
                  .isApprox(Wrench(1, -2, -3, 4, -5, -6), 1e-12));
  // Composition order: R = Rx · Ry · Rz.
  ToolTransform both;
  both.rotation_deg = {90, 0, 90};
  const Matrix6d m = ToolTransformMatrix(both);
  // Rx(90)·Rz(90) maps tool x to sensor z... its transpose maps sensor z to tool x.
  EXPECT_TRUE((m * Wrench(0, 0, 1, 0, 0, 0)).isApprox(Wrench(1, 0, 0, 0, 0, 0), 1e-12))
      << (m * Wrench(0, 0, 1, 0, 0, 0)).transpose();
}

Result<std::optional<ToolTransform>> Parse(const toml::table& table) {
  auto settings = BackendSettings::Parse("atidaq+sim://", table, {"tool_transform"});
  if (!settings.ok()) return settings.status();
  return ParseToolTransform(*settings);
}

TEST(ToolTransformTest, ParsesSettings) {
  toml::table t{{"tool_transform", toml::table{{"dx", 0.01}, {"rz", 45}}}};
  auto tt = Parse(t);
  ASSERT_TRUE(tt.ok()) << tt.status().ToString();
  ASSERT_TRUE(tt->has_value());
  EXPECT_DOUBLE_EQ((*tt)->displacement_m[0], 0.01);
  EXPECT_DOUBLE_EQ((*tt)->rotation_deg[2], 45);
  auto none = Parse(toml::table{});
  ASSERT_TRUE(none.ok());
  EXPECT_FALSE(none->has_value());
  EXPECT_FALSE(Parse(toml::table{{"tool_transform", 3}}).ok());
  EXPECT_FALSE(Parse(toml::table{{"tool_transform", toml::table{{"dx", "a"}}}}).ok());
  auto typo = Parse(toml::table{{"tool_transform", toml::table{{"x", 1}}}});
  ASSERT_FALSE(typo.ok());
  EXPECT_NE(typo.status().message().find("tool_transform.x: unknown key"), std::string::npos)
      << typo.status().message();
}

}  // namespace
}  // namespace samara::drivers::ati
