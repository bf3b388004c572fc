// The `samara replay` JSON (docs/cli.md "Campaigns and replay"): `ctcq` (a
// list, as `sysid ctcq`'s `configs`), `wing`, `motor`, `tare`, `prop` (each
// as the matching `sysid` command writes it, through fit_json.h, plus the
// simulated rig's `truth` where there is one), `logs` [{log, messages,
// lost, points, …}], `report`, and `not_identified` [{fit, reason}].
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "lib/replay/pipeline.h"

namespace samara::cli {

/// `out_dir` names the CSVs the residual lines refer to. A fit with a
/// non-finite number is marked `converged: false` and added to
/// `result->not_identified` (no NaN is ever reported as identified).
nlohmann::json ReplayJson(replay::ReplayResult* result, const std::string& out_dir);

}  // namespace samara::cli
