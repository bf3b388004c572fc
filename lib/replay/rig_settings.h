// What a reduction needs from the rig file a log carries (session_info_t or
// log_info_t): the load cell's geometry, the devices' nominal rates, the
// propellers' radius on the turntable and the motors' supply channel. Read
// leniently with toml++ — the rig file was validated when it ran; a key
// this build does not know is no reason to refuse an old log.
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "lib/common/status.h"
#include "lib/reduction/samples.h"
#include "lib/reduction/windows.h"

namespace samara::replay {

struct RigSettings {
  std::string name;        // [rig] name
  bool simulated = false;  // a [sim] table (the truth keys of docs/cli.md live there)
  // [load_cell_geometry] (a real rig), else [sim.load_cell] with the
  // simulated bench's defaults (arm 0.150 m, Tx, +1, +1).
  std::optional<reduction::LoadCellGeometry> geometry;
  std::string geometry_source;  // "[sim.load_cell]", …
  // Rates the devices were set to: sim:// rate_Hz (with the simulator's
  // defaults), the turntable's and supply's publish_rate_Hz; NaN where the
  // backend decides (a Net F/T streams at its own rate).
  reduction::StreamRates rates;
  std::optional<double> propeller_arm_m;  // [sim.propeller] r_m or [propeller] r_m
  std::optional<double> propeller_radius_m;  // r_p of the same table
  int supply_channel = 1;                 // [experiment] supply_channel
  std::string experiment_kind;            // [experiment] kind, else the [sim] payload
};

// kInvalidArgument naming `source` and the position when the text does
// not parse or a key this reads has the wrong type.
Result<RigSettings> ParseRigSettings(std::string_view toml_text, const std::string& source);

}  // namespace samara::replay
