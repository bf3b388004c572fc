// The JSON object of each identification, one function per fit: the
// `samara sysid` commands write them, and `samara replay` writes its
// `ctcq`, `wing`, `motor`, `tare` and `prop` objects with the same
// functions (docs/cli.md: "each as the matching sysid command writes it").
// `lines` are the input CSV's line of each point (residual reports name
// them), `source` that CSV's name. The command adds its own keys
// (`command`, its input file names) around these.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "lib/sysid/lift_drag_fit.h"
#include "lib/sysid/motor_fit.h"
#include "lib/sysid/platform_drag_fit.h"
#include "lib/sysid/propeller_fit.h"
#include "lib/sysid/thrust_torque_fit.h"

namespace samara::cli {

std::string LiftDragMethodName(sysid::LiftDragMethod method);

/// One entry of `sysid ctcq`'s `configs`.
nlohmann::json CtcqConfigJson(const std::string& config, const std::string& wing, double beta_deg,
                              const sysid::ThrustTorqueFit& fit, const std::vector<int>& lines,
                              const std::string& source);
/// `sysid wing` (lines: of each configuration in the coefficients CSV).
nlohmann::json LiftDragFitJson(const sysid::LiftDragFit& fit, const std::vector<int>& lines,
                               const std::string& method_name);
nlohmann::json MotorFitJson(const sysid::MotorFit& fit, const std::vector<int>& lines,
                            const std::string& source);
nlohmann::json TareFitJson(const sysid::PlatformDragFit& fit, const std::vector<int>& lines,
                           const std::string& source);
/// `sysid prop --motor`.
nlohmann::json MotorPropellerFitJson(const sysid::MotorPropellerFit& fit,
                                     const std::vector<int>& lines, const std::string& source);
/// `sysid prop` without --motor.
nlohmann::json PropellerFitJson(const sysid::PropellerFit& fit, const std::vector<int>& lines,
                                const std::string& source);

}  // namespace samara::cli
