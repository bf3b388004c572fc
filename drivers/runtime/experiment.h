// Runs a rig file's [experiment] schedule on the runtime clock: a list of
// phases (rest, then settle/measure per setpoint, then rest) whose
// setpoints the runtime offers to the same guarded command path as LCM
// commands, and whose starts it publishes as samara.run_marker_t.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <limits>

#include "drivers/runtime/rig_file.h"

namespace samara::runtime {

struct ExperimentPhase {
  int8_t phase = 0;  // run_marker_t::PHASE_*
  int32_t step = -1; // setpoint index (repeats continue the count); -1 for the first rest, N for the last
  double rate_rad_per_s = 0.0;
  std::optional<double> voltage_V;  // nullopt: supply output off
  double duration_s = 0.0;  // a step's SETTLE with a judge: its shortest length
  bool bias_at_start = false;
  // MEASURE phases: how the SETTLE before it ended (run_marker_t::SETTLED_*)
  // and how long it lasted (NaN until it has).
  int8_t settled = 0;
  double settle_time_s = std::numeric_limits<double>::quiet_NaN();
};

// How a step's SETTLE phase stands.
enum class SettleVerdict {
  kSettling,  // not yet: the phase goes on
  kElapsed,   // its fixed settle time is over (nothing checked)
  kSettled,   // settled, from the data
  kTimedOut,  // not settled within the timeout: MEASURE begins, marked unsettled
};
int8_t SettledCode(SettleVerdict verdict);  // run_marker_t::SETTLED_*

// Decides when a step's SETTLE phase ends and its MEASURE window begins:
// the seam between the schedule and settling from the data. The runtime
// feeds it every sample it publishes (times on the runtime clock, µs) and
// asks on every tick.
class SettleJudge {
 public:
  virtual ~SettleJudge() = default;
  // A step's SETTLE phase began at t_us (runtime clock).
  virtual void Begin(const ExperimentPhase& settle, int64_t t_us) = 0;
  virtual void AddRate(int64_t t_us, double rate_rad_per_s) {}
  virtual void AddWrench(int64_t t_us, const std::array<double, 6>& wrench) {}
  virtual void AddCurrent(int64_t t_us, double current_A) {}
  virtual SettleVerdict Update(int64_t t_us) = 0;
  // How the phase stands or ended, in words (progress lines, logs).
  virtual std::string Describe() const { return ""; }
};

// The rig-file behaviour: every SETTLE lasts its settle_s.
std::unique_ptr<SettleJudge> MakeFixedSettleJudge();

// Time allowed after the ramp for the speed loop to come to rest before the
// final rest period: the bias-drift check compares the two rest periods, and
// a platform still coasting would read as drift.
inline constexpr double kSpinDownMarginS = 2.0;

// The phase list of a schedule. With a positive acceleration limit, a
// SETTLE phase at rate 0 (the spin-down: ramp time plus kSpinDownMarginS)
// precedes the final rest.
std::vector<ExperimentPhase> BuildPhases(const Experiment& experiment,
                                         double max_accel_rad_per_s2 = 0.0);

// OK when each settle phase is long enough for the turntable to ramp to
// its rate at the rig's acceleration limit (else the measure window would
// start during the ramp); the message names the step.
Status CheckRampTimes(const Experiment& experiment, const SafetyLimits& limits);

class ExperimentRunner {
 public:
  // Without a judge every phase lasts its duration_s; with one, a step's
  // SETTLE phase ends when the judge says so (the spin-down keeps its time).
  explicit ExperimentRunner(const Experiment& experiment, double max_accel_rad_per_s2 = 0.0,
                            std::unique_ptr<SettleJudge> judge = nullptr)
      : experiment_(experiment), phases_(BuildPhases(experiment, max_accel_rad_per_s2)), judge_(std::move(judge)) {}

  // Advances to runtime time t_us; returns the phase that began, if one did
  // (the first call begins phase 0). After the last phase, done() is true
  // and the DONE phase is returned once.
  std::optional<ExperimentPhase> Update(int64_t t_us);
  const ExperimentPhase* current() const {
    return index_ < phases_.size() ? &phases_[index_] : nullptr;
  }
  bool done() const { return done_; }
  const Experiment& experiment() const { return experiment_; }
  const std::vector<ExperimentPhase>& phases() const { return phases_; }
  // Setpoints in the schedule (repeats included), and those whose MEASURE
  // phase ran to its end.
  int32_t planned_steps() const;
  int32_t steps_complete() const;
  // MEASURE windows that began unsettled (the judge timed out).
  int32_t steps_unsettled() const { return unsettled_; }
  SettleJudge* judge() { return judge_.get(); }
  // True while a judged SETTLE phase is running (it feeds on samples).
  bool judging() const;
  // Runtime time the current phase began, µs.
  int64_t phase_start_us() const { return phase_start_us_; }

 private:
  bool Judged(const ExperimentPhase& p) const;

  Experiment experiment_;
  std::vector<ExperimentPhase> phases_;
  std::unique_ptr<SettleJudge> judge_;
  int32_t unsettled_ = 0;
  size_t index_ = 0;
  bool started_ = false;
  bool done_ = false;
  int64_t phase_start_us_ = 0;
};

}  // namespace samara::runtime
