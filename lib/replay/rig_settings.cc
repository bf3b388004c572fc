#include "lib/replay/rig_settings.h"

#include <fmt/format.h>
#include <toml++/toml.h>

// lhs = *expr, or return expr's error.
#define RIG_ASSIGN(lhs, expr)                           \
  do {                                                  \
    auto rig_result_ = (expr);                          \
    if (!rig_result_.ok()) return rig_result_.status(); \
    lhs = *rig_result_;                                 \
  } while (0)

namespace samara::replay {
namespace {

std::string Where(const toml::node& n, const std::string& source) {
  const auto& b = n.source().begin;
  return fmt::format("{}:{}:{}", source, b.line, b.column);
}

// A number (integer or float) at `key` of `t`, if present.
Result<std::optional<double>> Number(const toml::table& t, const char* key,
                                     const std::string& source, const char* table_name) {
  const toml::node* n = t.get(key);
  if (n == nullptr) return std::optional<double>{};
  if (auto v = n->value<double>()) return std::optional<double>{*v};
  return InvalidArgumentError(
      fmt::format("{}: {}.{}: expected a number", Where(*n, source), table_name, key));
}

Status ReadGeometry(const toml::table& t, const std::string& source, const char* table_name,
                    reduction::LoadCellGeometry* g) {
  std::optional<double> v;
  RIG_ASSIGN(v, Number(t, "arm_m", source, table_name));
  if (v) g->arm_m = *v;
  RIG_ASSIGN(v, Number(t, "thrust_sign", source, table_name));
  if (v) g->thrust_sign = *v;
  RIG_ASSIGN(v, Number(t, "torque_sign", source, table_name));
  if (v) g->torque_sign = *v;
  if (const toml::node* n = t.get("thrust_axis")) {
    auto s = n->value<std::string>();
    if (!s)
      return InvalidArgumentError(
          fmt::format("{}: {}.thrust_axis: expected a string", Where(*n, source), table_name));
    auto axis = reduction::ParseWrenchAxis(*s);
    if (!axis.ok())
      return InvalidArgumentError(fmt::format("{}: {}.thrust_axis: {}", Where(*n, source),
                                              table_name, axis.status().message()));
    g->thrust_axis = *axis;
  }
  return Status::Ok();
}

}  // namespace

Result<RigSettings> ParseRigSettings(std::string_view text, const std::string& source) {
  toml::table rig;
  try {
    rig = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    const auto& b = e.source().begin;
    return InvalidArgumentError(fmt::format("{}:{}:{}: the rig file does not parse: {}", source,
                                            b.line, b.column, e.description()));
  }
  RigSettings out;
  if (auto v = rig["rig"]["name"].value<std::string>()) out.name = *v;
  const toml::table* sim = rig["sim"].as_table();
  out.simulated = sim != nullptr;

  if (const toml::table* t = rig["load_cell_geometry"].as_table()) {
    reduction::LoadCellGeometry g;
    SAMARA_RETURN_IF_ERROR(ReadGeometry(*t, source, "load_cell_geometry", &g));
    out.geometry = g;
    out.geometry_source = "[load_cell_geometry]";
  } else if (sim != nullptr) {
    // The simulated bench's own defaults (datasets/rigs/README.md) apply to
    // keys the table leaves out, exactly as the simulator applies them.
    reduction::LoadCellGeometry g;
    if (const toml::table* t = rig["sim"]["load_cell"].as_table()) {
      SAMARA_RETURN_IF_ERROR(ReadGeometry(*t, source, "sim.load_cell", &g));
    }
    out.geometry = g;
    out.geometry_source = "[sim.load_cell]";
  }

  if (const toml::table* devices = rig["devices"].as_table()) {
    for (const auto& [name, node] : *devices) {
      const toml::table* d = node.as_table();
      if (d == nullptr) continue;
      const std::string kind = (*d)["kind"].value_or(std::string());
      const bool is_sim = (*d)["uri"].value_or(std::string()).rfind("sim://", 0) == 0;
      const std::string table = "devices." + std::string(name.str());
      std::optional<double> rate, publish;
      RIG_ASSIGN(rate, Number(*d, "rate_Hz", source, table.c_str()));
      RIG_ASSIGN(publish, Number(*d, "publish_rate_Hz", source, table.c_str()));
      // The simulator's defaults where the file leaves the rate out; a real
      // sensor streams at its own rate (estimated from the data instead).
      if (kind == "force_torque")
        out.rates.wrench_Hz = rate ? *rate : is_sim ? 1000.0 : reduction::kUnknownRate;
      if (kind == "power")
        out.rates.power_Hz = rate ? *rate : is_sim ? 30.0 : reduction::kUnknownRate;
      if (kind == "tachometer")
        out.rates.tach_Hz = rate ? *rate : is_sim ? 2.0 : reduction::kUnknownRate;
      if (kind == "turntable") out.rates.rate_Hz = publish ? *publish : 50.0;
      if (kind == "supply") out.rates.supply_Hz = publish ? *publish : 5.0;
    }
  }

  // A real rig's [propeller] table, else the simulated one (whose default
  // radius applies to any simulated propeller payload).
  for (const char* table : {"propeller", "sim.propeller"}) {
    const toml::table* p = std::string_view(table) == "propeller"
                               ? rig["propeller"].as_table()
                               : rig["sim"]["propeller"].as_table();
    if (p == nullptr) continue;
    RIG_ASSIGN(out.propeller_arm_m, Number(*p, "r_m", source, table));
    if (!out.propeller_radius_m) RIG_ASSIGN(out.propeller_radius_m, Number(*p, "r_p", source, table));
    if (out.propeller_arm_m) break;
  }
  if (!out.propeller_arm_m && sim != nullptr &&
      (*sim)["payload"].value_or(std::string("wing")) != "wing") {
    out.propeller_arm_m = 0.247;
  }

  if (const toml::table* e = rig["experiment"].as_table()) {
    if (auto v = (*e)["supply_channel"].value<int64_t>()) out.supply_channel = static_cast<int>(*v);
    if (auto v = (*e)["kind"].value<std::string>()) out.experiment_kind = *v;
  }
  if (out.experiment_kind.empty() && sim != nullptr) {
    out.experiment_kind = (*sim)["payload"].value_or(std::string("wing"));
  }
  return out;
}

}  // namespace samara::replay

#undef RIG_ASSIGN
