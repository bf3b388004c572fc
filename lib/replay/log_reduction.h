// A recorded log reduced: every run through the windows of lib/reduction
// and the reduction of its kind, with the rig settings the log carries.
// `samara reduce` prints and writes this; the replay pipeline builds its
// identifications on it; the campaign runner calls it after each run.
//
// The kind of a run comes from its markers (`run_marker_t.kind`); markers
// that predate `kind` reduce as a wing run, as they always did; `kind`
// in the options overrides both. A prop run's k_d comes from the options,
// else from the tare windows of the same log (a tare run, or the prop
// run's own spins with the supply off), fitted by sysid::FitPlatformDrag.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "lib/common/status.h"
#include "lib/reduction/kinds.h"
#include "lib/reduction/windows.h"
#include "lib/replay/recorded_run.h"

namespace samara::replay {

struct ReduceOptions {
  std::optional<std::string> kind;  // wing, tare, motor, prop or hil for every run
  // Load-cell geometry over the rig file's (needed for a wing run whose
  // log has none).
  std::optional<double> arm_m;
  std::optional<reduction::WrenchAxis> thrust_axis;
  std::optional<double> thrust_sign;
  std::optional<double> torque_sign;
  std::optional<double> propeller_arm_m;  // r_m over the rig file's
  std::optional<double> k_d_N_m_s2;       // over the tare's
  reduction::WindowOptions windows;       // geometry and supply channel are set per run
  reduction::KindOptions kinds;
};

struct RunReduction {
  size_t run = 0;           // index into RecordedLog::runs
  std::string kind;         // the reduction applied
  std::string kind_source;  // "markers", "--kind", "markers predate kind: wing"
  reduction::LoadCellGeometry geometry;
  std::string geometry_source;
  std::optional<double> propeller_arm_m;
  reduction::RunWindows windows;
  reduction::KindReduction<reduction::WingPoint> wing;
  reduction::KindReduction<reduction::TarePoint>
      tare;  // tare runs, and a prop run's supply-off spins
  reduction::KindReduction<reduction::MotorPoint> motor;
  reduction::KindReduction<reduction::PropPoint> prop;
  reduction::KindReduction<reduction::HilTrial> hil;
};

struct PlatformDrag {
  double k_d_N_m_s2 = 0.0;
  double k_d_se = 0.0;  // 0 when given
  int n = 0;            // tare points fitted
  std::string source;   // "--k-d", "tare windows of this log"
};

struct LogReduction {
  std::string kind;  // what the points file holds: the log's one kind (prop for tare + prop)
  std::vector<RunReduction> runs;
  std::optional<PlatformDrag> k_d;  // for prop runs
  int windows = 0;                  // MEASURE windows in all
  int complete = 0;                 // usable and complete
  int incomplete = 0;               // usable, shorter than planned
  int unusable = 0;                 // gave no point
  std::vector<std::string> notes;

  // Points of `kind` over every run (incomplete ones included).
  size_t PointCount(const std::string& kind) const;
};

// kInvalidArgument for what the user must fix: a rig file in the log that
// does not parse, a wing run with no geometry (and no flags), runs of two
// kinds that cannot share one points file (and no `kind`), a prop run
// without k_d or r_m. A log with no usable window is no error here: the
// counts say so, and DescribeNoData() says what was found.
Result<LogReduction> ReduceRecordedLog(const RecordedLog& log, const ReduceOptions& options = {});

// One paragraph for a log that gave no complete window: its channels and
// sample counts, its markers, each window's samples against planned, the
// steps that never ran.
std::string DescribeNoData(const RecordedLog& log, const LogReduction& reduction);

}  // namespace samara::replay
