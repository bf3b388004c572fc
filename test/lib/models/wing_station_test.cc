#include "lib/models/wing_station.h"

#include <gtest/gtest.h>

#include <cmath>

namespace samara::models {
namespace {

// At the quadrature stations the element solved alone is the one Predict
// solved, per unit span.
TEST(WingStationTest, MatchesPredictAtItsStations) {
  const LiftDragCoefficients<double> k{0.10, 1.70, 0.0437, 1.106};
  const WingGeometry g = *WingGeometry::FromStations("t", {0.03, 0.1, 0.2}, {0.05, 0.06, 0.03});
  const RevolvingWingModel model = *RevolvingWingModel::Create(g, 8);
  const WingPrediction p = model.Predict(k, 0.4, 1.1);
  for (const WingStation& s : p.stations) {
    const WingStation one = SolveWingStation(g, k, 0.4, s.r_m, 1.1);
    ASSERT_EQ(one.loaded, s.loaded);
    EXPECT_DOUBLE_EQ(one.phi_rad, s.phi_rad);
    EXPECT_DOUBLE_EQ(one.alpha_rad, s.alpha_rad);
    EXPECT_DOUBLE_EQ(one.chord_m, s.chord_m);
    EXPECT_NEAR(one.dC_T * s.weight_m, s.dC_T, 1e-15 * std::abs(s.dC_T));
    EXPECT_NEAR(one.dC_Q * s.weight_m, s.dC_Q, 1e-15 * std::abs(s.dC_Q));
    EXPECT_EQ(one.weight_m, 1.0);
  }
}

TEST(WingStationTest, OutsideTheWingNothingIsLoaded) {
  const LiftDragCoefficients<double> k{0.10, 1.70, 0.0437, 1.106};
  const WingGeometry g = *WingGeometry::FromStations("t", {0.03, 0.2}, {0.05, 0.05});
  EXPECT_FALSE(SolveWingStation(g, k, 0.4, 0.02).loaded);
  EXPECT_FALSE(SolveWingStation(g, k, 0.4, 0.2).loaded);  // F = 0 at the tip
  EXPECT_FALSE(SolveWingStation(g, k, 0.4, 0.25).loaded);
  EXPECT_EQ(SolveWingStation(g, k, 0.4, 0.25).dC_T, 0.0);
  EXPECT_TRUE(SolveWingStation(g, k, 0.4, 0.1).loaded);
}

}  // namespace
}  // namespace samara::models
