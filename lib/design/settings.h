// `samara design` settings (datasets/design/paper.toml is the reference
// file and documents every key) and the design files `--evaluate` reads.
// Errors name file:line:column and the key; unknown keys are errors.
//
// The identified parameters come from the settings' own [identified.*]
// tables or from the JSON files `samara sysid wing|motor|prop` write (keys
// of docs/cli.md), or the `wing`, `motor` and `prop` objects of a `samara
// replay` JSON.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "lib/common/status.h"
#include "lib/design/design_problem.h"
#include "lib/design/identified.h"
#include "lib/design/mass_model.h"
#include "lib/design/optimizer.h"
#include "lib/design/sensitivity.h"

namespace samara::design {

/// Eq. 13 inputs as set; absent ones are derived at the design (see
/// datasets/design/README.md): I_z from the mass model, I_d = I_z/2 plus
/// the battery's offset, b, c and γ by blade element.
struct StabilitySettings {
  std::optional<double> I_z_kg_m2;
  std::optional<double> I_d_kg_m2;
  std::optional<double> b_N_s_per_m;
  std::optional<double> c_N_m_s;
  std::optional<double> gamma_kg_m;
  double l_cp_m = 0.02;
  double battery_offset_m = 0.015;  ///< battery below the rest's centre of mass
  bool inertia_follows_battery = true;
  double l_cp_min_m = -0.05;
  double l_cp_max_m = 0.15;
};

/// The paper's reported optimum, for the side-by-side (all optional).
struct PaperOptimum {
  std::optional<double> mass_g, power_W, u_m_V, r_m, beta_deg, aspect_ratio, r_tip, alpha_deg,
      omega_rad_per_s;
};

struct DesignSettings {
  std::string source;  ///< the settings file
  IdentifiedParameters identified;
  /// Where each group of parameters came from ("paper.toml [identified.wing]",
  /// "wing.json").
  std::vector<std::string> parameter_sources;
  MassModel mass;
  DesignLimits limits;
  SolverSettings solver;
  int wing_nodes = 16;
  SensitivityOptions sensitivity;
  double sweep_u_m_min_V = 0.0;  ///< 0: from the optimum (u* − 0.2 V)
  double sweep_u_m_max_V = 0.0;  ///< 0: u* + 1.0 V
  int sweep_points = 13;
  StabilitySettings stability;
  PaperOptimum paper;
};

Result<DesignSettings> LoadDesignSettings(const std::string& path);
/// The same from text (`source` names it in errors; relative JSON paths are
/// resolved against `base_dir`).
Result<DesignSettings> ParseDesignSettings(const std::string& text, const std::string& source,
                                           const std::string& base_dir);

/// Replaces a group of parameters with those of a JSON file: kind "wing"
/// (C_L0..C_D1, their _se, and `covariance` with `covariance_order`),
/// "motor" (k_m, R_m, _se), "prop" (c1, c2, c3, kappa_p, _se, radius) or
/// "replay" (its wing, motor and prop objects, whichever it holds).
Status ApplyIdentifiedJson(DesignSettings* settings, const std::string& kind,
                           const std::string& path);

/// A design to evaluate: a TOML file with a [design] table (r_m, beta_deg,
/// r_root, r_tip and either gamma = [γ0..γ6] or stations r = [...],
/// chord = [...], fitted by least squares with a degree-6 polynomial, or
/// interpolated by one of lower degree when there are fewer than 7), or the JSON `samara
/// design --json` wrote (its gamma, else its wing stations).
struct DesignFile {
  std::string name;
  VehicleDesign design;
  /// For stations: the largest |polynomial − station chord|, m.
  double fit_error_m = 0.0;
};
Result<DesignFile> LoadDesignFile(const std::string& path);

}  // namespace samara::design
