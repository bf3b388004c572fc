// The tool transform shared by the ATI backends: expresses a sensor-frame
// wrench in a tool frame whose origin is displaced by d and whose axes are
// rotated by Rx, Ry, Rz — the convention of ATI's ATIDAQ ftconfig library:
//
//   R = Rx(rx) · Ry(ry) · Rz(rz)           (tool axes in sensor coordinates)
//   F_tool = Rᵀ F
//   T_tool = Rᵀ (T − d × F)               (moment about the tool origin)
//
// d is given in sensor coordinates. No axis is ever flipped implicitly.
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <string_view>

#include "drivers/common/backend_settings.h"
#include "lib/common/status.h"

namespace samara::drivers::ati {

struct ToolTransform {
  std::array<double, 3> displacement_m{};  ///< dx, dy, dz of the tool origin
  std::array<double, 3> rotation_deg{};    ///< rx, ry, rz
};

using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

/// The 6×6 map from the sensor wrench (Fx Fy Fz Tx Ty Tz) to the tool wrench.
Matrix6d ToolTransformMatrix(const ToolTransform& transform);

/// Reads `tool_transform = { dx = m, dy = m, dz = m, rx = deg, ry = deg,
/// rz = deg }` from a backend's settings (missing keys are 0). nullopt when
/// the key is absent; kInvalidArgument naming file:line:column for unknown
/// keys or non-numbers.
Result<std::optional<ToolTransform>> ParseToolTransform(const BackendSettings& settings);

}  // namespace samara::drivers::ati
