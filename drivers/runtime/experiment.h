// Runs a rig file's [experiment] schedule on the runtime clock: a list of
// phases (rest, then settle/measure per setpoint, then rest) whose
// setpoints the runtime offers to the same guarded command path as LCM
// commands, and whose starts it publishes as samara.run_marker_t.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "drivers/runtime/rig_file.h"

namespace samara::runtime {

struct ExperimentPhase {
  int8_t phase = 0;  // run_marker_t::PHASE_*
  int32_t step = -1; // setpoint index (repeats continue the count); -1 for the first rest, N for the last
  double rate_rad_per_s = 0.0;
  std::optional<double> voltage_V;  // nullopt: supply output off
  double duration_s = 0.0;
  bool bias_at_start = false;
};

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
  explicit ExperimentRunner(const Experiment& experiment, double max_accel_rad_per_s2 = 0.0)
      : experiment_(experiment), phases_(BuildPhases(experiment, max_accel_rad_per_s2)) {}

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

 private:
  Experiment experiment_;
  std::vector<ExperimentPhase> phases_;
  size_t index_ = 0;
  bool started_ = false;
  bool done_ = false;
  int64_t phase_start_us_ = 0;
};

}  // namespace samara::runtime
