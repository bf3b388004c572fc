// Shared inputs of the lib/design tests: the paper's settings file and a
// paper-like model set built in code.
#pragma once

#include <gtest/gtest.h>

#include <string>

#include "lib/design/hover.h"
#include "lib/design/mass_model.h"
#include "lib/design/settings.h"

namespace samara::design::testing {

inline std::string PaperSettingsPath() {
  return std::string(SAMARA_DATASETS_DIR) + "/design/paper.toml";
}

inline DesignSettings PaperSettings() {
  Result<DesignSettings> s = LoadDesignSettings(PaperSettingsPath());
  EXPECT_TRUE(s.ok()) << s.status().message();
  return s.ok() ? *s : DesignSettings{};
}

// docs/models.md §10's models.
inline DesignModels PaperLikeModels() {
  DesignModels m;
  m.lift_drag = {0.10, 1.70, 0.0437, 1.106};
  m.motor = {6.58e-4, 0.87};
  m.propeller = {6.23e-8, 0.535, 2.32e-10, 1.2};
  m.propeller_radius_m = 0.02;
  return m;
}

// A tapered wing of AR ≈ 3.7 on [0.08, 0.30] m, pitch 18°, motors at 0.25 m.
inline VehicleDesign TaperedDesign() {
  VehicleDesign d;
  d.r_m = 0.25;
  d.beta_rad = 18.0 * M_PI / 180.0;
  d.r_root_m = 0.08;
  d.r_tip_m = 0.30;
  // c(r) = 0.06 + 0.2 (r − 0.08) − 1.5 (r − 0.08)², expanded.
  const double a = 0.08;
  d.gamma = {0.06 - 0.2 * a - 1.5 * a * a, 0.2 + 3.0 * a, -1.5, 0, 0, 0, 0};
  return d;
}

}  // namespace samara::design::testing
