// The load-cell geometry of a rig file's text, as it arrives on LCM in
// session_info_t (samara drive/run/hil) or log_info_t (a replayed samara log).
#pragma once

#include <optional>
#include <string>

#include "lib/common/status.h"
#include "lib/reduction/window_reduction.h"

namespace samara::dashboard {

// A real rig's [load_cell_geometry] table, else the simulated bench's
// [sim.load_cell] (the tables `samara reduce` reads); nullopt when the rig
// has neither. An error names the rig file and the key when the text does
// not parse or a value is wrong.
Result<std::optional<reduction::LoadCellGeometry>> GeometryFromRigText(const std::string& text,
                                                                       const std::string& name);

}  // namespace samara::dashboard
