// The `samara design` report: figures (planform, α(r), sectional lift,
// power against u_m, power near the optimum, Eq. 13 margins against l_cp)
// and report.html with the paper's optimum side by side, written into one
// folder through lib/report.
#pragma once

#include <string>
#include <vector>

#include "lib/common/status.h"
#include "lib/design/design_run.h"
#include "lib/report/figure.h"

namespace samara::design {

struct DesignReportFiles {
  std::string page;                  ///< report.html
  std::vector<std::string> figures;  ///< PNG names, relative to the folder
  std::string warning;               ///< set when figures were skipped
};

/// Writes DIR/report.html and the figures (created DIR if needed). Existing
/// files are kept unless overwrite (then replaced atomically). Without
/// gnuplot the page is written without figures and `warning` says why.
Result<DesignReportFiles> WriteDesignReport(const DesignSettings& settings, const DesignRun& run,
                                            const std::string& dir, bool overwrite,
                                            const report::FigureRenderer& renderer);

}  // namespace samara::design
