// The truth a simulated rig ran on, as its rig file keeps it (docs/cli.md,
// "Campaigns and replay": `[sim]` seed, rho, C_L0, C_L1, C_D0, C_D1;
// `[sim.motor]` k_m, R_m, count; `[sim.propeller]` c1, c2, c3, kappa_p,
// r_p, r_m, k_d). A replay of a simulated campaign prints every estimate
// beside it. A real rig's file has no [sim] table: no truth.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>

#include "lib/common/status.h"

namespace samara::replay {

struct SimTruth {
  std::optional<int64_t> seed;
  // Every number of the pinned keys that the file holds, by key ("C_L0",
  // "k_m", "c1", …; [sim.motor] count as "count").
  std::map<std::string, double> values;

  std::optional<double> Get(const std::string& key) const;
};

// nullopt for a rig file without [sim]; kInvalidArgument naming `source`
// and the position when the text does not parse.
Result<std::optional<SimTruth>> ParseSimTruth(std::string_view rig_toml, const std::string& source);

}  // namespace samara::replay
