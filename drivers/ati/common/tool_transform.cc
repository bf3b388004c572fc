#include "drivers/ati/common/tool_transform.h"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <string>

namespace samara::drivers::ati {

Matrix6d ToolTransformMatrix(const ToolTransform& t) {
  const double k = std::numbers::pi / 180.0;
  const Eigen::Matrix3d r = (Eigen::AngleAxisd(t.rotation_deg[0] * k, Eigen::Vector3d::UnitX()) *
                             Eigen::AngleAxisd(t.rotation_deg[1] * k, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(t.rotation_deg[2] * k, Eigen::Vector3d::UnitZ()))
                                .toRotationMatrix();
  const Eigen::Vector3d d(t.displacement_m[0], t.displacement_m[1], t.displacement_m[2]);
  Eigen::Matrix3d d_cross;  // d_cross · F = d × F
  d_cross << 0, -d.z(), d.y(), d.z(), 0, -d.x(), -d.y(), d.x(), 0;
  Matrix6d m = Matrix6d::Zero();
  m.block<3, 3>(0, 0) = r.transpose();
  m.block<3, 3>(3, 3) = r.transpose();
  m.block<3, 3>(3, 0) = -r.transpose() * d_cross;
  return m;
}

Result<std::optional<ToolTransform>> ParseToolTransform(const BackendSettings& settings) {
  if (!settings.Has("tool_transform")) return std::optional<ToolTransform>();
  const toml::table* table = settings.Table("tool_transform");
  if (table == nullptr) {
    return InvalidArgumentError(settings.Where("tool_transform") +
                                ": must be a table { dx, dy, dz, rx, ry, rz }");
  }
  const std::string prefix = settings.backend() + ".tool_transform";
  SAMARA_RETURN_IF_ERROR(
      CheckKeys(*table, settings.source(), prefix, {"dx", "dy", "dz", "rx", "ry", "rz"}));
  const SettingsReader r(*table, settings.source(), prefix);
  ToolTransform t;
  const char* keys[6] = {"dx", "dy", "dz", "rx", "ry", "rz"};
  for (int i = 0; i < 6; ++i) {
    auto v = r.Double(keys[i], 0.0);
    if (!v.ok()) return v.status();
    (i < 3 ? t.displacement_m[i] : t.rotation_deg[i - 3]) = *v;
  }
  return std::optional<ToolTransform>(t);
}

}  // namespace samara::drivers::ati
