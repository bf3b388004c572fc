#include "lib/replay/sim_truth.h"

#include <fmt/format.h>
#include <toml++/toml.h>

namespace samara::replay {

std::optional<double> SimTruth::Get(const std::string& key) const {
  auto it = values.find(key);
  if (it == values.end()) return std::nullopt;
  return it->second;
}

Result<std::optional<SimTruth>> ParseSimTruth(std::string_view rig_toml,
                                              const std::string& source) {
  toml::table rig;
  try {
    rig = toml::parse(rig_toml, source);
  } catch (const toml::parse_error& e) {
    const auto& b = e.source().begin;
    return InvalidArgumentError(
        fmt::format("{}:{}:{}: {}", source, b.line, b.column, std::string(e.description())));
  }
  const toml::table* sim = rig["sim"].as_table();
  if (sim == nullptr) return std::optional<SimTruth>();
  SimTruth t;
  if (auto seed = (*sim)["seed"].value<int64_t>()) t.seed = *seed;
  auto take = [&](const toml::table* table, std::initializer_list<const char*> keys) {
    if (table == nullptr) return;
    for (const char* key : keys) {
      if (auto v = (*table)[key].value<double>()) t.values[key] = *v;
    }
  };
  take(sim, {"rho", "C_L0", "C_L1", "C_D0", "C_D1"});
  take((*sim)["motor"].as_table(), {"k_m", "R_m", "count"});
  take((*sim)["propeller"].as_table(), {"c1", "c2", "c3", "kappa_p", "r_p", "r_m", "k_d"});
  return std::optional<SimTruth>(std::move(t));
}

}  // namespace samara::replay
