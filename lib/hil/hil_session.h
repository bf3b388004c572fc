// A hardware-in-the-loop power session (docs/models.md §7) from its recorded
// runs: the robot on the turntable at the hover revolving rate, the motors
// at the flight voltage, battery voltage and current at 30 Hz over N trials.
//
//  - a trial is one MEASURE window: its mean electrical power (u·i per
//    power-sensor sample), the SD of those samples, the mean voltage,
//    current and duration, the cell's vertical force F_z and yaw torque τ_z
//    (bias drift removed, lib/reduction);
//  - the hover trials are the windows at the hover setpoint (the plan's
//    [hil] hover_rate_rad_per_s / hover_voltage_V, else the first hil
//    step's); every other setpoint is a sweep point (fig. S8B: power
//    against revolving rate, or against voltage);
//  - a trial fails when its window did not run as planned: cut short (the
//    supply switched off, the turntable commanded off its rate: a fault or
//    a stop), the log ends inside it, fewer samples than planned, no power
//    or load-cell samples, or it never ran (the session ended first). A
//    failed trial is reported, never averaged in;
//  - the session's power is the mean ± sample SD of the passed hover
//    trials' means (the SD needs two);
//  - the flight condition: |F_z − m g| ≤ force_tolerance_fraction · m g
//    and |τ_z| ≤ yaw_torque_tolerance_Nm, on the passed hover trials'
//    mean F_z and τ_z → PASS/FAIL (FAIL without a passed trial).
//
// `samara hil` and `samara replay` both call ReduceHilSession and HilJson,
// so a replayed HIL log gives the same `hil` object. Pure: lib/reduction
// and lib/campaign; no LCM, no drivers.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "lib/campaign/plan.h"
#include "lib/common/status.h"
#include "lib/reduction/samples.h"
#include "lib/reduction/windows.h"

namespace samara::hil {

// One recorded hil run, through lib/reduction's windows (kind "hil"; the
// replay's ReduceRecordedLog gives them, bias drift removed).
struct HilRunInput {
  std::string config;
  std::string log;  // where it was read from, for the report and messages
  const reduction::RunWindows* windows = nullptr;
  reduction::LoadCellGeometry geometry;  // torque_sign for τ_z
  // The planned run (from the plan in the log), for the steps that never
  // ran; nullptr when unknown.
  const campaign::PlannedRun* planned = nullptr;
};

struct Trial {
  std::string config;
  std::string log;
  int run = 0;   // index into the inputs
  int step = 0;  // schedule step of the run
  double set_rate_rad_per_s = 0.0;
  double set_voltage_V = 0.0;  // NaN: supply off
  bool hover = false;
  bool ok = false;
  std::string failure;  // why it failed ("" when ok)
  reduction::MeanAndSd power_W, voltage_V, current_A, vertical_force_N, yaw_torque_Nm,
      rate_rad_per_s;
  double duration_s = 0.0;
  double planned_s = 0.0;  // NaN: unknown
  int64_t start_utime = 0, end_utime = 0;
};

// The passed trials at one setpoint.
struct SweepPoint {
  double set_rate_rad_per_s = 0.0;
  double set_voltage_V = 0.0;
  bool hover = false;
  int trials = 0;
  double rate_rad_per_s = 0.0;  // measured, mean over trials
  double power_W = 0.0;
  // SD over trials; with one trial, that trial's sample SD.
  double power_sd_W = 0.0;
  double vertical_force_N = 0.0;
  double yaw_torque_Nm = 0.0;
};

struct FlightCondition {
  bool pass = false;
  double vertical_force_N = 0.0;  // NaN without a passed trial
  double weight_N = 0.0;
  double yaw_torque_Nm = 0.0;
  double force_tolerance_fraction = 0.0;
  double force_tolerance_N = 0.0;
  double yaw_torque_tolerance_Nm = 0.0;
  bool force_ok = false;
  bool torque_ok = false;
};

struct HilSession {
  double revolving_rate_rad_per_s = 0.0;  // hover setpoint
  double voltage_V = 0.0;
  double mass_kg = 0.0;
  double weight_N = 0.0;
  std::vector<Trial> trials;        // at the hover setpoint, in order; failed ones too
  std::vector<Trial> sweep_trials;  // every other setpoint
  std::vector<SweepPoint> sweep;    // every setpoint with a passed trial, hover included
  int passed_trials = 0;            // hover
  int failed_trials = 0;            // hover
  double power_W = 0.0;             // NaN without a passed trial
  double power_sd_W = 0.0;          // NaN with fewer than two
  FlightCondition flight;
  std::vector<std::string> notes;

  bool swept_rate() const;     // sweep points at two or more rates (one voltage)
  bool swept_voltage() const;  // at two or more voltages
};

// kInvalidArgument for no input run or a run without windows; kNotFound
// when no window or planned step is at the hover setpoint. Failed trials are no error (see the file
// comment).
Result<HilSession> ReduceHilSession(const std::vector<HilRunInput>& runs,
                                    const campaign::HilSpec& spec);

// The `hil` object of docs/cli.md ("HIL power sessions"); numbers that do not
// exist (the SD of one trial, a mean without samples) are null, never NaN.
// `report`: the report's file name, "" to leave the key out.
nlohmann::json HilJson(const HilSession& session, const std::string& report = "");

// One line per hover trial ("  trial 2 (hover step 1): 7.8408 ± 0.0474 W,
// …" or "FAILED, not averaged: why") and per sweep point, each ending "\n".
std::string TrialLines(const HilSession& session);

// "flight condition: PASS — F_z 0.334 N vs weight 0.333 N (±5 %: ±0.017 N),
// τ_z 0.0004 N·m (±0.0050 N·m); power 7.81 ± 0.01 W over 3 trials".
std::string FlightConditionLine(const HilSession& session);

}  // namespace samara::hil
