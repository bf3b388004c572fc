// Campaign plans (datasets/plans/README.md): one TOML file describes a whole
// campaign — configurations × steps × repeats, the rests before and after
// each run (the load cell is biased at the first), and the manual changes
// between runs as operator prompts — in the compact forms a lab writes (a
// block per wing with a list of pitches, lists of rates or voltages).
//
// A plan is validated whole before anything moves: unknown keys, missing
// values, impossible sequences (ParsePlan) and limits beyond the rig's
// (CheckPlanAgainstRig); every error names file:line:column and the key.
//
// The resolved plan (Plan::resolved_toml) is the same plan with the wing
// geometry table inlined: ParsePlan reads it back with no other file, so a
// log that carries it (session_info_t.plan_toml) replays by itself.
//
// Pure: toml++ and lib/common; no LCM, no drivers, no solvers.
#pragma once

#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "lib/common/status.h"

namespace samara::campaign {

// What a run measures, which decides its reduction (docs/models.md §2, §4–§7).
inline constexpr const char* kRunKinds[] = {"wing", "tare", "motor", "prop", "hil"};
bool IsRunKind(std::string_view kind);

struct PlanStep {
  double rate_rad_per_s = 0.0;
  std::optional<double> voltage_V;  // nullopt: supply output off
  double settle_s = 5.0;            // fixed settle time; with detection, the shortest settle
  double measure_s = 20.0;
  // "plan.toml:L:C: " of the value that set the rate / the voltage (the
  // list element), for limit errors.
  std::string rate_where;
  std::string voltage_where;
  std::string where;  // of the step's table (or list element)
};

// When a SETTLE phase ends and the MEASURE window begins.
struct SettleSpec {
  // true: from the data (speed within tolerance of the setpoint and the
  // load cell's moving mean no longer drifting), at least the step's
  // settle_s and at most timeout_s (then the step is marked unsettled);
  // false: after the step's settle_s, as a rig-file schedule does.
  bool detect = true;
  double timeout_s = 30.0;
  double rate_tolerance_rad_per_s = 0.05;
  double rate_tolerance_fraction = 0.01;
  double load_window_s = 1.0;
  double load_drift_fraction = 0.01;
  double load_drift_sigmas = 3.0;
  std::string where;  // of [settle] (or of the plan)
};

// Propeller coefficients of a load (docs/models.md §5) the simulated bench flies
// in a motor sweep; used only on a sim:// rig.
struct SimLoad {
  double c1 = 0.0, c2 = 0.0, c3 = 0.0, kappa_p = 0.0, r_p = 0.0;
  std::string where;
};

struct WingStations {
  std::string wing;
  std::vector<double> r_m;  // root → tip
  std::vector<double> chord_m;
};

struct PlannedRun {
  int index = 0;       // 0-based position in the campaign
  std::string kind;    // a run kind
  std::string config;  // unique in the plan; letters, digits, '_', '-', '.'
  std::string wing;    // wing name (wing, hil), propeller load (motor), propeller name (prop)
  double beta_deg = std::numeric_limits<double>::quiet_NaN();
  std::string load;         // motor sweep: the propeller load fitted
  double rest_s = 5.0;      // at rest first; the load cell is biased at its start
  double end_rest_s = 5.0;  // at rest at the end (bias drift check)
  int repeats = 1;          // the step list runs this many times
  int supply_channel = 1;
  double current_limit_A = 0.0;  // 0: the rig's max_supply_current_A
  std::vector<PlanStep> steps;
  SettleSpec settle;
  // The manual change before this run ("" when nothing changes), and the
  // whole set-up it needs (asked instead after a resume, when the bench's
  // state is unknown).
  std::string prompt;
  std::string setup;
  std::string where;  // "plan.toml:L:C: " of its [[configs]] table
  std::string what;   // "configs[3]" for messages

  bool moves() const;   // a step sets a turntable rate
  bool powers() const;  // a step sets a voltage
  // Scheduled time on the rig clock with every settle at its settle_s
  // (spin-down not included), s.
  double PlannedDurationS() const;
};

// A HIL power session's flight condition (docs/models.md §7, `[hil]`): the
// robot's weight the cell's vertical force must carry, the net yaw torque
// near zero, and which setpoint is the hover (the trials). Read only by
// `samara hil` and the replay of its logs; the rig's motions do not depend
// on it.
struct HilSpec {
  double mass_kg = 0.0;
  double gravity_m_per_s2 = 9.80665;
  // |F_z − m g| ≤ force_tolerance_fraction · m g
  double force_tolerance_fraction = 0.05;
  // |τ_z| ≤ yaw_torque_tolerance_Nm
  double yaw_torque_tolerance_Nm = 0.005;
  // The hover setpoint: the trials are the windows at it, every other
  // setpoint is a sweep point (fig. S8B). Unset: the first hil step's.
  std::optional<double> hover_rate_rad_per_s;
  std::optional<double> hover_voltage_V;
  std::string where;  // "plan.toml:L:C: " of [hil]
  double weight_N() const { return mass_kg * gravity_m_per_s2; }
};

struct Plan {
  std::string source;  // file name for messages
  std::string text;    // the file's text as read
  std::string name;
  std::string description;
  // Wing geometry (stations root → tip), by wing name, and the CSV it was
  // read from ("" when the plan held it inline).
  std::map<std::string, WingStations> geometry;
  std::string geometry_file;
  std::optional<double> r_m_m;  // propeller radius on the platform (free-stream speeds)
  std::map<std::string, SimLoad> sim_loads;
  std::optional<HilSpec> hil;  // [hil]: only with hil runs
  std::vector<PlannedRun> runs;
  // Self-contained text (geometry inlined); ParsePlan reads it back to the
  // same runs.
  std::string resolved_toml;

  const WingStations* Wing(const std::string& name) const;
  int CountPrompts() const;
  double PlannedDurationS() const;
};

// Parses and validates a plan. `base_dir` is where a relative geometry path
// is found (the plan file's folder). Every error names file:line:column.
Result<Plan> ParsePlan(std::string_view text, const std::string& source,
                       const std::string& base_dir);
Result<Plan> LoadPlan(const std::string& path);

// What the rig offers, from its rig file (drivers/runtime fills it).
struct RigCapabilities {
  std::string source;  // rig file name, for messages
  double max_turntable_rate_rad_per_s = 0.0;
  double max_turntable_accel_rad_per_s2 = 0.0;
  double max_supply_voltage_V = 0.0;
  double max_supply_current_A = 0.0;
  bool turntable = false, supply = false, power = false, tachometer = false;
  // A simulated rig's payload ("wing", "prop", "hil"); "" for a real rig.
  std::string sim_payload;
};

// Limits beyond the rig's, devices the rig lacks, a settle shorter than the
// ramp, a kind the simulated payload cannot fly. Errors name the plan's
// file:line:column and the rig's limit.
Status CheckPlanAgainstRig(const Plan& plan, const RigCapabilities& rig);

// A fingerprint of what the plan makes the rig do (its runs, steps,
// settling and simulated loads; not its comments, file name or layout):
// `samara run --resume` continues only the same plan. 16 hex digits.
std::string PlanFingerprint(const Plan& plan);

// Settle time the turntable needs to ramp from `from` to `to` rad/s.
double RampTimeS(double from_rad_per_s, double to_rad_per_s, double accel_rad_per_s2);

}  // namespace samara::campaign
