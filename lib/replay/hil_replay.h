// The HIL power session of recorded logs: every hil run (run_marker_t.kind
// "hil") through lib/hil, with the robot's mass and tolerances from the
// plan the logs carry (session_info_t.plan_toml, its [hil] table) and the
// model's truth from the rig they carry when it is simulated. `samara hil`
// calls this on the logs it has just recorded and `samara replay` on any
// HIL log, so both give the same `hil` object (hil::HilJson).
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "lib/campaign/plan.h"
#include "lib/common/status.h"
#include "lib/hil/hil_model.h"
#include "lib/hil/hil_report.h"
#include "lib/hil/hil_session.h"
#include "lib/replay/log_reduction.h"
#include "lib/replay/recorded_run.h"

namespace samara::replay {

struct HilLogs {
  hil::HilSession session;
  std::optional<hil::HilTruth> truth;   // the first hil run's simulated rig
  std::vector<hil::HilReportRun> runs;  // for the report (pointers into the inputs)
  std::vector<std::string> sources;     // logs, plan, rig, software version
  campaign::Plan plan;                  // the plan of the first hil run
};

// `logs[i]` reduced as `reductions[i]` (ReduceRecordedLog); both must
// outlive the result. kNotFound: no hil run; kFailedPrecondition: the
// logs carry no plan with a [hil] table (the robot's mass); the errors of
// hil::ReduceHilSession.
Result<HilLogs> ReduceHilLogs(const std::vector<const RecordedLog*>& logs,
                              const std::vector<const LogReduction*>& reductions);

// The logs at `paths` read, reduced and through ReduceHilLogs, owning
// what the result points into. Errors name the log.
struct HilRecording {
  std::vector<RecordedLog> logs;
  std::vector<LogReduction> reductions;
  HilLogs hil;
};
Result<std::unique_ptr<HilRecording>> ReadHilLogs(const std::vector<std::string>& paths);

}  // namespace samara::replay
