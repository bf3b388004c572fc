// The replay pipeline (issue 6, item 6; docs/cli.md "Campaigns and replay"):
// campaign folders (their campaign.json) or single event logs → every run
// reduced by the same code `samara reduce` and the campaign runner use
// (ReadRecordedLog, ReduceRecordedLog) → per-kind points → every
// identification the data allow (lib/sysid):
//
//   wing   C_T, C_Q per configuration (§2); with the wing geometry the
//          logs' plan carries, {C_L0, C_L1, C_D0, C_D1} (§3, Eq. 21)
//   tare   the platform drag k_d (§6); per campaign it is also the k_d
//          that the same campaign's propeller runs are reduced with
//   motor  k_m, R_m (§4)
//   prop   {c1, c2, c3, κ_p} (§5): with the motor fit of the same replay
//          (motor-driven, ω residuals too when the tachometer was logged),
//          else from the measured ω alone (c1, c2)
//   hil    the HIL power session (hil_replay.h → lib/hil): the same `hil`
//          object `samara hil` wrote for these logs
//
// and, for a simulated rig (its rig file in the log has a [sim] table),
// the truth beside every estimate (sim_truth.h; C_T and C_Q through
// lib/models). Knows logs through lib/replay's reader and the solvers
// through lib/sysid; no LCM, no drivers. `samara replay` and `samara run`
// (at the end of a complete campaign) both call Replay().
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "lib/common/status.h"
#include "lib/models/wing_geometry.h"
#include "lib/reduction/kinds.h"
#include "lib/replay/hil_replay.h"
#include "lib/replay/sim_truth.h"
#include "lib/sysid/lift_drag_fit.h"
#include "lib/sysid/motor_fit.h"
#include "lib/sysid/platform_drag_fit.h"
#include "lib/sysid/propeller_fit.h"
#include "lib/sysid/thrust_torque_fit.h"

namespace samara::replay {

struct ReplayProgress {
  size_t logs_done = 0, logs_total = 0;
  uint64_t bytes_done = 0, bytes_total = 0;
  std::string stage;  // "reading logs", "fitting lift/drag", …
};

// The progress line's text, e.g. "replay: reading logs, 2/4 logs, 120 of
// 416 MB, 3.1 s, ETA 0:07" (the ETA from the bytes read, while reading).
std::string FormatReplayProgress(const ReplayProgress& p, double elapsed_s);

struct ReplayOptions {
  int jobs = 0;  // logs read at once; ≤ 0: the number of cores
  // Called from the calling thread between stages and as logs finish.
  std::function<void(const ReplayProgress&)> progress;
};

// One log of the replay (the JSON `logs` entry and the report's table).
struct LogSummary {
  std::string log;   // the path as given (a campaign's: DIR/NAME)
  std::string kind;  // of its runs ("wing", "tare+prop", …), "" when unread
  std::string config;
  int64_t session_id = 0;
  uint64_t messages = 0;  // events read
  uint64_t bytes = 0;
  // Messages lost: the recorder's drops (campaign.json) plus the sequence
  // gaps of the load cell and power sensor inside the measurement windows.
  uint64_t lost = 0;
  size_t points = 0;  // operating points it gave
  int windows = 0, complete = 0, incomplete = 0, unusable = 0;
  std::vector<std::string> warnings;  // what was skipped and why
  std::string error;                  // why it gave nothing ("" when used)
  // Used, but damaged: cut mid-event (a crash mid-write) or corrupt
  // stretches skipped; what was read is reduced ("" when intact).
  std::string damage;
};

// Points of each kind, in the order of the logs, then runs, then windows;
// `line` is the row's line in the matching CSV that WriteReplayFiles writes
// (header on line 2 after one comment line).
// How a point's load-cell bias was removed: the bias line between two rest
// knots (docs/models.md §6), weight w_a on knot a and w_b on b at the window's
// time. A knot's error is common to every point of its run, so it does not
// average out with the points (see CtcqResult).
struct BiasShare {
  int64_t knot_a = -1, knot_b = -1;  // replay-wide knot ids; −1: none
  double w_a = 0.0, w_b = 0.0;
  int n_a = 0, n_b = 0;  // load-cell samples of each knot's mean
};

struct WingRow {
  size_t log = 0;
  std::string config, wing;
  double beta_deg = 0.0;
  int step = 0;
  bool complete = true;
  reduction::WingPoint point;
  BiasShare bias;
};
struct TareRow {
  size_t log = 0;
  std::string config;
  int64_t session_id = 0;
  int step = 0;
  bool complete = true;
  reduction::TarePoint point;
  BiasShare bias;
};
struct MotorRow {
  size_t log = 0;
  std::string config, load;
  int step = 0;
  bool complete = true;
  reduction::MotorPoint point;
};
struct PropRow {
  size_t log = 0;
  std::string config;
  int step = 0;
  bool complete = true;
  reduction::PropPoint point;
};

// An estimate beside the truth of a simulated rig.
struct Compared {
  std::string name;  // "C_L0", "k_m", "C_T w3_b20", …
  std::string unit;
  double value = 0.0, se = 0.0;
  std::optional<double> truth;
  // (value − truth) / se; nullopt without truth or a finite positive SE.
  std::optional<double> error_in_se() const;
};

// fit.C_T.se and fit.C_Q.se combine the fit's own SE (the residual scatter,
// what `sysid ctcq` reports for the points CSV, kept in C_T_se_fit) with
// the error of the bias knots that every point of the run shares:
// var = Σ_knots σ_knot² (Σ_k Ω_k² w_k,knot / Σ Ω⁴)², σ_knot the load cell's
// per-sample SD (the windows' own) over √(the knot's samples).
struct CtcqResult {
  std::string config, wing;
  double beta_deg = 0.0;
  sysid::ThrustTorqueFit fit;
  double C_T_se_fit = 0.0, C_Q_se_fit = 0.0;
  std::vector<size_t> rows;  // into ReplayResult::wing_points
  std::optional<double> C_T_truth, C_Q_truth;
};

struct WingResult {
  sysid::LiftDragFit fit;
  std::vector<models::WingGeometry> geometries;   // of the configurations fitted
  std::vector<sysid::WingConfiguration> configs;  // the fit's input (ctcq, with SEs)
};

struct PropResult {
  bool motor_driven = false;  // true: `motor` used
  std::optional<sysid::MotorPropellerFit> with_motor;
  std::optional<sysid::PropellerFit> alone;
  models::PropellerSpec spec;
  std::string spec_source;
  std::string motor_source;  // "the motor fit of this replay", "" when alone
  // Motor-driven: the SEs (and covariance) include the motor constants'
  // uncertainty (delta method); se_given_motor holds c1, c2, c3, κ_p's SEs
  // with k_m, R_m taken as exact (what `sysid prop --motor` reports).
  bool motor_uncertainty_included = false;
  std::vector<double> se_given_motor;
  double k_d = 0.0, k_d_se = 0.0;
  std::string k_d_source;
  const sysid::Identification& identification() const {
    return with_motor ? with_motor->identification : alone->identification;
  }
};

// A fit that ran and did not identify (the CLI exits 3 naming it).
struct NotIdentified {
  std::string fit;  // "ctcq w3_b20", "wing", "motor", "tare", "prop"
  std::string reason;
};

struct ReplayResult {
  std::vector<LogSummary> logs;
  std::vector<std::string> notes;  // what could not be identified and why, and input problems
  bool input_problems = false;     // some log or campaign entry could not be used
  std::vector<WingRow> wing_points;
  std::vector<TareRow> tare_points;
  std::vector<MotorRow> motor_points;
  std::vector<PropRow> prop_points;
  int hil_trials = 0;  // HIL windows seen
  // The HIL session of the logs' hil runs (hil_replay.h), when they hold one.
  std::shared_ptr<const HilRecording> hil;

  std::vector<CtcqResult> ctcq;
  std::optional<WingResult> wing;
  std::optional<sysid::PlatformDragFit> tare;  // k_d.se with the shared bias knots' error
  double tare_k_d_se_fit = 0.0;                // the fit's own (`sysid tare` on the CSV)
  std::optional<sysid::MotorFit> motor;
  std::optional<PropResult> prop;
  std::vector<NotIdentified> not_identified;

  // The simulated rigs' truth (the first one seen of each kind's rig), and
  // whether the logs came from a simulated rig at all.
  std::optional<SimTruth> wing_truth, tare_truth, motor_truth, prop_truth;
  double rho_kg_per_m3 = 0.0;
  std::string rho_source;

  // Every estimate with its truth, in report order.
  std::vector<Compared> Comparisons() const;
  size_t PointCount() const {
    return wing_points.size() + tare_points.size() + motor_points.size() + prop_points.size();
  }
};

// The logs a command-line argument names: a campaign folder's logs (from
// its campaign.json, in run order) or the file itself. kNotFound for a
// path that does not exist; kInvalidArgument for a folder without
// campaign.json or a campaign.json that does not parse.
struct ReplayInput {
  std::string path;
  uint64_t recorder_lost = 0;   // campaign.json "lost"
  std::string campaign_status;  // "complete", … ("" for a single log)
  std::string listed_by;        // "DIR/campaign.json" ("" for a single log)
  std::string kind;             // campaign.json "kind" ("" for a single log)
};
Result<std::vector<ReplayInput>> ListReplayInputs(const std::vector<std::string>& args);

// Reads, reduces and identifies. Errors only for what leaves nothing to
// replay (no input; every log unusable: kInvalidArgument with each log's
// reason, or kNotFound when the logs hold no measurement); a log that
// cannot be used is a LogSummary::error and input_problems; a fit that
// cannot run for want of data is a note; one that ran and did not
// identify is in not_identified.
Result<ReplayResult> Replay(const std::vector<ReplayInput>& inputs,
                            const ReplayOptions& options = {});

// The replay of a campaign while it is recorded (`samara run --until-se`):
// each log is read and reduced once, when added, and its points kept, so
// that identifying after every run costs one reduction and one fit.
// Identify() gives what Replay() of the logs added so far gives. A
// propeller log is reduced with the k_d of the tare its campaign has
// recorded so far; a tare added after it reduces it again with the new k_d.
class IncrementalReplay {
 public:
  IncrementalReplay();
  ~IncrementalReplay();
  IncrementalReplay(const IncrementalReplay&) = delete;
  IncrementalReplay& operator=(const IncrementalReplay&) = delete;

  // Reads and reduces one more log (a campaign's: in run order). Returns
  // its summary: `error` set when it gave nothing (kept, as Replay keeps it).
  const LogSummary& Add(const ReplayInput& input);
  size_t logs() const;
  // Replay()'s result for the logs added so far, and its errors.
  Result<ReplayResult> Identify() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace samara::replay
