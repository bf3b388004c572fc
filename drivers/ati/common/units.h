// Unit names and codes used by ATI (.cal files, netftapi2.xml, READCALINFO)
// and their factors to SI.
#pragma once

#include <string_view>

#include "lib/common/status.h"

namespace samara::drivers::ati {

// Exact by definition (the international pound and inch, standard
// gravity). docs/devices.md rounds them to 4.44822 N and 0.112985 N·m, which is
// 4e-7 off: too coarse to reproduce ATIDAQ's matrices to 1e-9. ATIDAQ's
// ftconfig.c prints 4.44822161526 and 0.112984829028.
inline constexpr double kStandardGravity = 9.80665;  // m/s² per kgf
inline constexpr double kKilogramsPerPound = 0.45359237;
inline constexpr double kNewtonsPerLbf = kKilogramsPerPound * kStandardGravity;  // 4.4482216152605
inline constexpr double kMetresPerInch = 0.0254;
inline constexpr double kNewtonMetresPerLbfIn =
    kNewtonsPerLbf * kMetresPerInch;  // 0.11298482902762
inline constexpr double kRadiansPerDegree = 3.14159265358979323846 / 180.0;

// Every spelling ATIDAQ's ftconfig.c accepts (ForceConv, TorqueConv,
// DistConv, AngleConv) is accepted, and a few more: case and the
// separators '-', '·', '*', '_', '.' and ' ' between unit parts are ignored.

/// Newtons per unit: "N", "kN", "lb"/"lbf", "klb"/"klbf", "kg"/"kgf",
/// "g"/"gf" (kg and g are kilogram- and gram-force, as ATIDAQ takes them).
/// kInvalidArgument otherwise.
Result<double> ForceUnitToNewtons(std::string_view name);
/// Newton-metres per unit: "N-m"/"Nm", "N-mm"/"Nmm", "kN-m"/"kNm",
/// "lbf-in"/"lb-in"/"in-lb"/"in-lbf", "lbf-ft"/"lb-ft"/"ft-lb"/"ft-lbf",
/// "kg-cm"/"kgcm"/"kgf-cm".
Result<double> TorqueUnitToNewtonMetres(std::string_view name);
/// Metres per unit: "m", "cm", "mm", "in", "ft".
Result<double> DistanceUnitToMetres(std::string_view name);
/// Degrees per unit: "deg"/"degree"/"degrees", "rad"/"radian"/"radians".
Result<double> AngleUnitToDegrees(std::string_view name);

/// READCALINFO force unit codes: 1 lbf 2 N 3 klbf 4 kN 5 kg 6 g.
Result<double> NetFtForceCodeToNewtons(int code);
/// READCALINFO torque unit codes: 1 lbf·in 2 lbf·ft 3 N·m 4 N·mm 5 kg·cm 6 kN·m.
Result<double> NetFtTorqueCodeToNewtonMetres(int code);
/// The names of those codes ("lbf", "N-m", …), "?" for an unknown code.
const char* NetFtForceCodeName(int code);
const char* NetFtTorqueCodeName(int code);

}  // namespace samara::drivers::ati
