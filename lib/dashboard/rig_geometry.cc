#include "lib/dashboard/rig_geometry.h"

#include <cmath>

#include <fmt/format.h>
#include <toml++/toml.h>

namespace samara::dashboard {

Result<std::optional<reduction::LoadCellGeometry>> GeometryFromRigText(const std::string& text,
                                                                       const std::string& name) {
  const std::string source = name.empty() ? "rig file" : name;
  toml::table rig;
  try {
    rig = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    return InvalidArgumentError(fmt::format("{}:{}:{}: {}", source, e.source().begin.line,
                                            e.source().begin.column, e.description()));
  }
  const toml::table* table = rig["load_cell_geometry"].as_table();
  std::string where = "load_cell_geometry";
  if (table == nullptr) {
    table = rig["sim"]["load_cell"].as_table();
    where = "sim.load_cell";
  }
  if (table == nullptr) return std::optional<reduction::LoadCellGeometry>();
  reduction::LoadCellGeometry g;
  auto number = [&](const char* key, double* out) -> Status {
    const toml::node* n = table->get(key);
    if (n == nullptr) return Status::Ok();
    std::optional<double> v = n->value<double>();
    if (!v || !std::isfinite(*v)) {
      return InvalidArgumentError(fmt::format("{}:{}:{}: {}.{}: not a finite number", source,
                                              n->source().begin.line, n->source().begin.column,
                                              where, key));
    }
    *out = *v;
    return Status::Ok();
  };
  SAMARA_RETURN_IF_ERROR(number("arm_m", &g.arm_m));
  SAMARA_RETURN_IF_ERROR(number("thrust_sign", &g.thrust_sign));
  SAMARA_RETURN_IF_ERROR(number("torque_sign", &g.torque_sign));
  if (!(g.arm_m > 0.0)) {
    return OutOfRangeError(
        fmt::format("{}: {}.arm_m must be positive, got {}", source, where, g.arm_m));
  }
  if (const toml::node* n = table->get("thrust_axis")) {
    std::optional<std::string> axis = n->value<std::string>();
    Result<reduction::WrenchAxis> parsed =
        axis ? reduction::ParseWrenchAxis(*axis)
             : Result<reduction::WrenchAxis>(InvalidArgumentError("not a string"));
    if (!parsed.ok()) {
      return InvalidArgumentError(fmt::format("{}:{}:{}: {}.thrust_axis: {}", source,
                                              n->source().begin.line, n->source().begin.column,
                                              where, parsed.status().message()));
    }
    g.thrust_axis = *parsed;
  }
  return std::optional<reduction::LoadCellGeometry>(g);
}

}  // namespace samara::dashboard
