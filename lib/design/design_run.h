// One `samara design` run: optimize (or evaluate a given design), then the
// span profile, sensitivity, the voltage sweep and the stability check —
// everything the command prints, writes as JSON and draws.
#pragma once

#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "lib/common/status.h"
#include "lib/design/optimizer.h"
#include "lib/design/sensitivity.h"
#include "lib/design/settings.h"
#include "lib/design/stability.h"

namespace samara::design {

struct RunOptions {
  std::optional<DesignFile> evaluate;  ///< evaluate this design instead of optimizing
  int profile_stations = 41;           ///< α(r) and lift along the span
  ProgressFn progress;
};

struct StabilityResult {
  StabilityInputs inputs;
  std::vector<std::string> derived;  ///< inputs not set, and how they were found
  BatteryShift shift;
  StabilityMargins margins;
  ReducedModelCheck reduced;
  StabilityScan scan;
};

struct DesignRun {
  bool evaluated = false;
  std::string design_name;   ///< "optimum" or the evaluated file's name
  DesignPoint point;         ///< the optimum (constrained solver) or the evaluated design
  double fit_error_m = 0.0;  ///< evaluated stations: polynomial fit error
  std::vector<SpanStation> profile;
  std::optional<DesignOptimum> optimum;
  SensitivityReport sensitivity;
  std::vector<VoltagePoint> sweep;
  StabilityResult stability;
  double seconds = 0.0;
};

/// Runs the settings. OUT_OF_RANGE with one clear message when no design
/// within the limits hovers (or the evaluated design has no hover).
Result<DesignRun> RunDesign(const DesignSettings& settings, const RunOptions& options = {});

/// The JSON of docs/cli.md's "Design" contract plus the detail of every part.
nlohmann::json DesignRunToJson(const DesignSettings& settings, const DesignRun& run);

/// Lays out one table of the summary (header with units, rows of cells);
/// the CLI passes its own, which gives each numeric column one format.
using TableFormatter = std::function<std::string(
    const std::vector<std::string>& header, const std::vector<std::vector<std::string>>& rows)>;

/// The operator's summary (a few tables), laid out by `table` (a plain
/// aligned layout when empty).
std::string DesignRunSummary(const DesignSettings& settings, const DesignRun& run,
                             const TableFormatter& table = {});

}  // namespace samara::design
