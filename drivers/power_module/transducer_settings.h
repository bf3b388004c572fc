// A current transducer from a device's TOML settings, for analog channels
// on a DAQ (the LEM GHS 10-SME of the paper's motor identification).
#pragma once

#include <string_view>

#include <toml++/toml.h>

#include "drivers/power_module/protocol.h"
#include "lib/common/status.h"

namespace samara::power_module {

/// Keys, all optional: `preset` = "lem_ghs_10_sme" (default), "acs712_05b",
/// "acs712_20a" or "acs712_30a" gives the datasheet values, which
/// `sensitivity_V_per_A`, `offset_V` and `range_A` override (a measured
/// zero offset belongs in `offset_V`). Unknown keys are errors naming
/// `device`. Keys are read from `table` directly, so pass the sub-table of
/// the channel (e.g. `[daq.current]`).
Result<CurrentTransducer> CurrentTransducerFromToml(const toml::table& table,
                                                    std::string_view device);

}  // namespace samara::power_module
