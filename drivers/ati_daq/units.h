// Unit names and codes used by ATI (.cal files, netftapi2.xml, READCALINFO)
// and their factors to SI.
#pragma once

#include <string_view>

#include "lib/common/status.h"

namespace samara::drivers::ati {

inline constexpr double kNewtonsPerLbf = 4.44822;       // DEVICES.md factor
inline constexpr double kNewtonMetresPerLbfIn = 0.112985;
inline constexpr double kMetresPerInch = 0.0254;
inline constexpr double kStandardGravity = 9.80665;

/// Newtons per unit for "N", "lbf", "klbf", "kN", "kg"/"kgf", "g"/"gf"
/// (case-insensitive). kInvalidArgument otherwise.
Result<double> ForceUnitToNewtons(std::string_view name);
/// Newton-metres per unit for "N-m"/"Nm"/"N·m", "N-mm", "lbf-in"/"in-lb",
/// "lbf-ft"/"ft-lb", "kg-cm"/"kgf-cm", "kN-m" (separators '-', '·', '*',
/// ' ' and '.' ignored; case-insensitive).
Result<double> TorqueUnitToNewtonMetres(std::string_view name);
/// Metres per unit for "m", "mm", "cm", "in", "ft".
Result<double> DistanceUnitToMetres(std::string_view name);

/// READCALINFO force unit codes: 1 lbf 2 N 3 klbf 4 kN 5 kg 6 g.
Result<double> NetFtForceCodeToNewtons(int code);
/// READCALINFO torque unit codes: 1 lbf·in 2 lbf·ft 3 N·m 4 N·mm 5 kg·cm 6 kN·m.
Result<double> NetFtTorqueCodeToNewtonMetres(int code);
/// The names of those codes ("lbf", "N-m", …), "?" for an unknown code.
const char* NetFtForceCodeName(int code);
const char* NetFtTorqueCodeName(int code);

}  // namespace samara::drivers::ati
