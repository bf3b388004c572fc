// What the models predict for a HIL session (docs/models.md §1, §4, §5, §7):
// the electrical power of `count` motors in parallel at u_m driving their
// propellers in the free stream v_s = Ω r_m, P = count · u_m · i, and the
// wing pair's vertical force C_T Ω² — from a simulated rig's truth (its
// [sim] table, the keys docs/cli.md pins), so a report of a simulated session
// shows the measurement against the truth it came from.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "lib/common/status.h"
#include "lib/models/dc_motor.h"
#include "lib/models/propeller.h"

namespace samara::hil {

struct HilTruth {
  models::MotorConstants motor;
  int motor_count = 2;
  models::PropellerCoefficients<double> prop;
  models::PropellerSpec prop_spec;  // r_p, rho
  double r_m = 0.0;                 // the propellers' radius on the turntable
  std::optional<double> C_T;        // the wing pair's, N·s² (when [sim.wing] is given)
  std::optional<double> C_Q;
};

// From a rig file's text: nullopt (OK) without a [sim] table or with a
// payload other than "hil"; kInvalidArgument when its keys do not read.
// Missing keys take the simulator's defaults (docs/models.md §10), as the bench does.
Result<std::optional<HilTruth>> ParseHilTruth(std::string_view rig_toml, const std::string& source);

// P = count · u · i(u, ω) with ω the motor–propeller balance at v_s = Ω r_m.
Result<double> PredictPowerW(const HilTruth& truth, double u_m_V, double rate_rad_per_s);

}  // namespace samara::hil
