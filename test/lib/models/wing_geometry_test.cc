#include "lib/models/wing_geometry.h"

#include <cmath>

#include <gtest/gtest.h>

namespace samara::models {
namespace {

TEST(WingGeometryTest, StationTableInterpolatesAndGivesAspectRatio) {
  Result<WingGeometry> g = WingGeometry::FromStations("tapered", {0.02, 0.06, 0.12}, {0.04, 0.05, 0.01});
  ASSERT_TRUE(g.ok()) << g.status().ToString();
  EXPECT_DOUBLE_EQ(g->r_root_m(), 0.02);
  EXPECT_DOUBLE_EQ(g->r_tip_m(), 0.12);
  EXPECT_NEAR(g->ChordAt(0.04), 0.045, 1e-15);
  EXPECT_NEAR(g->ChordAt(0.09), 0.03, 1e-15);
  EXPECT_EQ(g->ChordAt(0.13), 0.0);
  const double area = 0.5 * (0.04 + 0.05) * 0.04 + 0.5 * (0.05 + 0.01) * 0.06;
  EXPECT_NEAR(g->AreaM2(), area, 1e-15);
  EXPECT_NEAR(g->AspectRatio(), 0.1 * 0.1 / area, 1e-12);
  EXPECT_DOUBLE_EQ(g->MaxChordM(), 0.05);
}

TEST(WingGeometryTest, PolynomialChordAreaIsExact) {
  // c(r) = 0.01 + 0.5 r − 2 r² on [0.02, 0.2].
  Result<WingGeometry> g = WingGeometry::FromPolynomial("poly", 0.02, 0.2, {0.01, 0.5, -2.0});
  ASSERT_TRUE(g.ok()) << g.status().ToString();
  auto prim = [](double r) { return 0.01 * r + 0.25 * r * r - 2.0 / 3.0 * r * r * r; };
  EXPECT_NEAR(g->AreaM2(), prim(0.2) - prim(0.02), 1e-15);
  EXPECT_NEAR(g->ChordAt(0.1), 0.01 + 0.05 - 0.02, 1e-15);
  EXPECT_TRUE(g->is_polynomial());
}

TEST(WingGeometryTest, RejectsBadTables) {
  EXPECT_EQ(WingGeometry::FromStations("one", {0.1}, {0.02}).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(WingGeometry::FromStations("size", {0.1, 0.2}, {0.02}).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(WingGeometry::FromStations("nan", {0.1, NAN}, {0.02, 0.02}).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(WingGeometry::FromStations("order", {0.1, 0.1}, {0.02, 0.02}).status().code(),
            StatusCode::kOutOfRange);
  EXPECT_EQ(WingGeometry::FromStations("root", {-0.01, 0.1}, {0.02, 0.02}).status().code(),
            StatusCode::kOutOfRange);
  EXPECT_EQ(WingGeometry::FromStations("neg", {0.0, 0.1}, {0.02, -0.01}).status().code(),
            StatusCode::kOutOfRange);
  EXPECT_EQ(WingGeometry::FromStations("zero", {0.0, 0.1}, {0.0, 0.0}).status().code(),
            StatusCode::kOutOfRange);
  EXPECT_EQ(WingGeometry::FromPolynomial("negpoly", 0.0, 0.1, {0.01, -1.0}).status().code(),
            StatusCode::kOutOfRange);
  EXPECT_EQ(WingGeometry::FromPolynomial("span", 0.1, 0.1, {0.01}).status().code(),
            StatusCode::kOutOfRange);
  EXPECT_EQ(WingGeometry::FromPolynomial("empty", 0.0, 0.1, {}).status().code(),
            StatusCode::kInvalidArgument);
  // The message names the wing.
  EXPECT_NE(WingGeometry::FromStations("w7", {0.1, 0.05}, {0.02, 0.02}).status().message().find("w7"),
            std::string::npos);
}

}  // namespace
}  // namespace samara::models
