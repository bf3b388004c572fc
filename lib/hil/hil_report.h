// The `samara hil` report (and the HIL part of `samara replay`'s):
// DIR/report.html with the session's trials, mean ± SD power and the flight
// condition, the model's prediction where the rig's truth gives one, the
// sources and each run's bias drift, and its figures beside it as PNG + SVG
// (lib/report): power per trial with the mean ± SD band, power against the
// revolving rate and against the voltage when swept (fig. S8B), and each
// run's time series with its phases shaded.
#pragma once

#include <string>
#include <vector>

#include "lib/common/file_io.h"
#include "lib/common/status.h"
#include "lib/hil/hil_model.h"
#include "lib/hil/hil_session.h"
#include "lib/report/figure.h"

namespace samara::hil {

struct HilReportRun {
  std::string title;  // "run 1 hover (001_hover.lcm)"
  const reduction::RunSeries* series = nullptr;
  const reduction::RunWindows* windows = nullptr;  // for the bias drift; may be nullptr
};

struct HilReportInput {
  const HilSession* session = nullptr;
  std::vector<HilReportRun> runs;
  std::vector<std::string> sources;  // logs, plan, rig, software version
  std::optional<HilTruth> truth;     // a simulated rig's: the model's lines
};

struct HilReportFiles {
  std::string page;                  // "report.html"
  std::vector<std::string> figures;  // PNG names, relative to DIR
  std::string warning;               // figures skipped (no gnuplot), else ""
};

// The figures WriteHilReport renders for `input`, in order: power per
// trial, power against rate / voltage when swept, and (time_series) each
// run's time series. `samara replay` adds the first ones to its report.
struct HilFigure {
  std::string stem;
  report::Figure figure;
  std::string caption;
};
std::vector<HilFigure> HilReportFigures(const HilReportInput& input, bool time_series = true);

// Writes DIR/report.html and the figures (DIR must exist). Existing files
// are kept (kRefuse: FAILED_PRECONDITION) or replaced atomically (kReplace).
// Without gnuplot the page is written without figures and `warning` says so.
Result<HilReportFiles> WriteHilReport(const HilReportInput& input, const std::string& dir,
                                      ExistingOutput existing,
                                      const report::FigureRenderer& renderer);

}  // namespace samara::hil
