// What a replay writes into its output folder (docs/cli.md "Campaigns and
// replay", "Reports"), the same files whether `samara replay` or `samara
// run` (at the end of a complete campaign) asks:
//
//   points_wing.csv   config,wing,beta_deg,omega,thrust,torque,…  (sysid ctcq --points)
//   coeffs.csv        config,wing,beta_deg,C_T,C_T_se,C_Q,C_Q_se,n,… (sysid wing --coeffs)
//   geometry.csv      wing,r,chord of the fitted wings              (sysid wing --geometry)
//   points_tare.csv   omega,torque,…                                (sysid tare --input)
//   points_motor.csv  u_m,current,omega,…                           (sysid motor --input)
//   points_prop.csv   u_m,v_s,thrust,omega,…                        (sysid prop --input)
//   estimates.csv     parameter,unit,value,se,truth,error_in_se
//   report.html       estimates ± SE beside the truth, the data with the
//                     model through it, residuals and their whiteness,
//                     with its figures (PNG + SVG, data and gnuplot script)
//
// Each file only when the replay has that kind. The CSVs hold the
// identification inputs row for row, so `samara sysid` on them gives the
// replay's numbers, and a fit's residual lines name rows of these files.
#pragma once

#include <string>
#include <vector>

#include "lib/common/file_io.h"
#include "lib/common/status.h"
#include "lib/replay/pipeline.h"

namespace samara::replay {

inline constexpr char kReportFile[] = "report.html";

// The CSV a fit's inputs were written to, by kind ("wing", "coeffs", "tare",
// "motor", "prop"), as a file name in the output folder.
std::string PointsFileName(const std::string& kind);

struct ReplayFilesOptions {
  ExistingOutput existing = ExistingOutput::kRefuse;
  bool figures = true;  // false: tables only (no gnuplot runs)
  int jobs = 2;         // gnuplot processes at a time
  std::string title = "samara replay";
  std::vector<std::string> sources;  // shown under "Sources" (the arguments)
};

struct ReplayFiles {
  std::vector<std::string> written;   // file names in the folder, in order
  std::vector<std::string> warnings;  // figures skipped and why
};

// The CSV texts (exposed for tests).
std::string WingPointsCsv(const ReplayResult& r);
std::string CoefficientsCsv(const ReplayResult& r);
std::string TarePointsCsv(const ReplayResult& r);
std::string MotorPointsCsv(const ReplayResult& r);
std::string PropPointsCsv(const ReplayResult& r);
std::string EstimatesCsv(const ReplayResult& r);

// The operator's summary: every log with its messages, losses and points;
// every identified parameter with its SE beside the truth, (est − truth)/SE;
// the notes and what did not identify.
std::string ReplaySummaryText(const ReplayResult& r);

// Every file (and figure file) WriteReplayFiles would write into the folder.
std::vector<std::string> ReplayFileNames(const ReplayResult& r, const ReplayFilesOptions& options);

// Creates `dir` when missing. With kRefuse nothing is written when any of
// ReplayFileNames exists already (FAILED_PRECONDITION naming it, "pass
// --force"); each file is written under a temporary name and renamed.
Result<ReplayFiles> WriteReplayFiles(const ReplayResult& r, const std::string& dir,
                                     const ReplayFilesOptions& options = {});

}  // namespace samara::replay
