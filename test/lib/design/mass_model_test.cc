#include "lib/design/mass_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace samara::design {
namespace {

double Item(const MassBreakdown& b, const std::string& name) {
  for (const MassItem& i : b.items) {
    if (i.name == name) return i.mass_kg;
  }
  ADD_FAILURE() << "no item " << name;
  return 0.0;
}

// A rectangular 0.05 m chord on [0.05, 0.25] m with motors at 0.2 m, by
// hand: carbon rod 1.8 mm at 1550 kg/m³ is π/4·(1.8e-3)²·1550 =
// 3.9443e-3 kg/m; 1.2 mm is 1.7530e-3 kg/m; 75 µm Kapton is 0.1065 kg/m².
TEST(MassModelTest, RectangularWingByHand) {
  MassModel m;  // the paper's parts, no connectors or glue
  m.hub_radius_m = 0.015;
  m.rib_span_fractions = {0.0, 0.5};
  const MassGeometry g{0.2, 0.05, 0.25, {0.05, 0, 0, 0, 0, 0, 0}};
  const MassBreakdown b = ComputeMass(m, g);
  EXPECT_NEAR(RodMassPerMetre(1.8e-3, 1550), 3.9443e-3, 1e-7);
  EXPECT_NEAR(Item(b, "propellers"), 1.66e-3, 1e-12);
  EXPECT_NEAR(Item(b, "motors"), 7.44e-3, 1e-12);
  EXPECT_NEAR(Item(b, "flight_board"), 6.36e-3, 1e-12);
  EXPECT_NEAR(Item(b, "battery"), 8.00e-3, 1e-12);
  EXPECT_NEAR(Item(b, "airframe_rods"), 2 * 3.9443e-3 * 0.185, 2e-7);
  EXPECT_NEAR(Item(b, "wing_film"), 2 * 0.1065 * 0.05 * 0.20, 1e-12);
  EXPECT_NEAR(Item(b, "wing_spars"), 2 * 3.9443e-3 * 0.20, 2e-7);
  EXPECT_NEAR(Item(b, "wing_ribs"), 2 * 2 * 1.7530e-3 * 0.05, 1e-8);
  EXPECT_EQ(Item(b, "connectors"), 0.0);
  double sum = 0.0;
  for (const MassItem& i : b.items) sum += i.mass_kg;
  EXPECT_NEAR(b.total_kg, sum, 1e-15);
  // Yaw inertia: motors and propellers at 0.2 m dominate.
  const double lambda = RodMassPerMetre(1.8e-3, 1550);
  const double expected_I = 9.1e-3 * 0.04 + 2 * lambda * (0.008 - 0.015 * 0.015 * 0.015) / 3 +
                            2 * 0.1065 * 0.05 * (0.25 * 0.25 * 0.25 - 0.05 * 0.05 * 0.05) / 3 +
                            2 * lambda * (0.25 * 0.25 * 0.25 - 0.05 * 0.05 * 0.05) / 3 +
                            2 * RodMassPerMetre(1.2e-3, 1550) * 0.05 * (0.05 * 0.05 + 0.15 * 0.15);
  EXPECT_NEAR(b.I_z_kg_m2, expected_I, 1e-12);
}

TEST(MassModelTest, ConnectorsGlueAndPayloadAddUp) {
  MassModel m;
  m.hub_connector_kg = 1.2e-3;
  m.wing_connector_kg = 0.5e-3;
  m.motor_mount_kg = 0.25e-3;
  m.glue_kg = 0.4e-3;
  m.payload_kg = 2.1e-3;
  const MassGeometry g{0.2, 0.05, 0.25, {0.05}};
  const MassBreakdown b = ComputeMass(m, g);
  EXPECT_NEAR(Item(b, "connectors"), 1.2e-3 + 2 * 0.5e-3 + 2 * 0.25e-3, 1e-15);
  EXPECT_NEAR(Item(b, "glue"), 0.4e-3, 1e-15);
  EXPECT_NEAR(Item(b, "payload"), 2.1e-3, 1e-15);
  MassModel bare;
  EXPECT_NEAR(b.total_kg - ComputeMass(bare, g).total_kg, 2.7e-3 + 0.4e-3 + 2.1e-3, 1e-12);
}

TEST(MassModelTest, ValidationNamesTheSetting) {
  MassModel m;
  EXPECT_TRUE(ValidateMassModel(m).ok());
  m.glue_kg = -1e-3;
  EXPECT_NE(ValidateMassModel(m).message().find("glue_kg"), std::string::npos);
  m = MassModel();
  m.film_thickness_m = 0.0;
  EXPECT_NE(ValidateMassModel(m).message().find("film_thickness_m"), std::string::npos);
  m = MassModel();
  m.rib_span_fractions = {0.5, 1.5};
  EXPECT_EQ(ValidateMassModel(m).code(), StatusCode::kOutOfRange);
  m = MassModel();
  m.battery_kg = NAN;
  EXPECT_FALSE(ValidateMassModel(m).ok());
}

}  // namespace
}  // namespace samara::design
