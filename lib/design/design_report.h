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

/// Every file WriteDesignReport may write into `dir` (the page and each
/// figure's PNG, SVG, data and script), for checks before any work: none
/// may be an input, and none may exist unless replaced.
std::vector<std::string> DesignReportTargets(const std::string& dir);
/// Those checks: INVALID_ARGUMENT when a target is one of `inputs`,
/// FAILED_PRECONDITION (exists; pass --force) when one exists and kRefuse.
Status CheckDesignReportTargets(const std::string& dir, ExistingOutput existing,
                                const std::vector<FileIdentity>& inputs);

/// Writes DIR/report.html and the figures (DIR is created if needed).
/// Existing files are kept (kRefuse: nothing is written when one exists) or
/// replaced atomically (kReplace); a file that is one of `inputs` is never
/// written. Without gnuplot the page is written without figures and
/// `warning` says why.
Result<DesignReportFiles> WriteDesignReport(const DesignSettings& settings, const DesignRun& run,
                                            const std::string& dir, ExistingOutput existing,
                                            const std::vector<FileIdentity>& inputs,
                                            const report::FigureRenderer& renderer);

}  // namespace samara::design
