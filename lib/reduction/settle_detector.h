// Settling from the data (issue 6, item 2): a MEASURE window may begin only
// when the turntable speed is within a tolerance of its setpoint and the
// load cell's moving mean has stopped drifting; a step that does not get
// there within the timeout is marked unsettled.
//
// Pure and incremental: the live runner feeds it every sample as it
// arrives (O(1) amortized per sample, no allocation once its windows are
// full) and asks for the state on every tick; replay feeds it the recorded
// SETTLE phase to say whether each recorded window began settled.
//
//   SettleDetector d(criteria, setpoint_rad_per_s, settle_start_utime);
//   d.AddRate(t, rate);                  // each turntable state
//   d.AddLoad(t, SettleSignal(kind, w, geometry));  // each load-cell sample
//   switch (d.Update(now)) { kSettling: keep waiting; kSettled: begin MEASURE;
//                            kTimedOut: begin MEASURE (or skip) and mark it unsettled }
//
// The load signal's moving mean over the last `load_window_s` is compared
// with its mean over the `load_window_s` before that; it has stopped
// drifting when the difference is within the largest of an absolute
// tolerance, a fraction of the mean, and `load_drift_sigmas` standard
// errors of the difference (so pure noise never holds a step back).
#pragma once

#include <cstdint>
#include <deque>
#include <string>
#include <utility>

#include "lib/reduction/samples.h"

namespace samara::reduction {

inline constexpr double kMaxSettleDurationS = 86400.0;

struct SettleCriteria {
  // |moving mean of the rate − setpoint| ≤ max(abs, fraction·|setpoint|).
  double rate_tolerance_rad_per_s = 0.05;
  double rate_tolerance_fraction = 0.01;
  double rate_window_s = 0.2;
  // Two adjacent windows of the load signal, each this long.
  double load_window_s = 1.0;
  double load_drift_tolerance = 0.0;  // absolute, in the load signal's unit
  double load_drift_fraction = 0.01;  // of |mean of the last window|
  double load_drift_sigmas = 3.0;     // standard errors of the difference
  int min_load_samples = 5;           // per window
  // Never settled before this (e.g. the ramp); given up after this.
  double min_settle_s = 0.0;
  double timeout_s = 30.0;
};

// kInvalidArgument naming the field when a criterion is negative, NaN, or
// the windows/timeout are not positive.
Status ValidateSettleCriteria(const SettleCriteria& c);

enum class SettleState { kSettling, kSettled, kTimedOut };
const char* SettleStateName(SettleState s);

class SettleDetector {
 public:
  // start_utime: when the SETTLE phase began (µs, the samples' clock).
  SettleDetector(const SettleCriteria& criteria, double setpoint_rad_per_s, int64_t start_utime);

  // Samples in time order per stream; older than start_utime are ignored,
  // non-finite values too (they are counted).
  void AddRate(int64_t utime, double rate_rad_per_s);
  void AddLoad(int64_t utime, double value);

  // Evaluates at `now_utime` (the latest sample time or the runner's
  // clock). Once kSettled or kTimedOut, the state stays.
  SettleState Update(int64_t now_utime);

  SettleState state() const { return state_; }
  // When both conditions first held (kSettled), or the timeout instant.
  int64_t decided_utime() const { return decided_utime_; }
  double settle_time_s() const { return (decided_utime_ - start_utime_) * 1e-6; }

  // The last evaluation, for progress lines and reports.
  struct Diagnostics {
    double rate_mean_rad_per_s = 0.0;
    double rate_error_rad_per_s = 0.0;
    double rate_tolerance_rad_per_s = 0.0;
    double load_drift = 0.0;  // |mean(last) − mean(previous)|
    double load_tolerance = 0.0;
    bool rate_ok = false;
    bool load_ok = false;
    bool load_evaluated = false;  // both windows full
    int rate_samples = 0;         // in the rate window
    int invalid_samples = 0;
  };
  const Diagnostics& diagnostics() const { return diag_; }
  // One line: why the step is not settled yet (or how it settled).
  std::string Describe() const;

 private:
  struct Sums {
    double s = 0.0, s2 = 0.0;
    int n = 0;
    void Add(double x) {
      s += x;
      s2 += x * x;
      ++n;
    }
    void Remove(double x) {
      s -= x;
      s2 -= x * x;
      --n;
    }
    double Mean() const { return s / n; }
    double Var() const;  // sample variance
  };
  void Slide(int64_t now_utime);

  SettleCriteria c_;
  int64_t load_window_us_, rate_window_us_, min_settle_us_, timeout_us_;
  double setpoint_;
  int64_t start_utime_;
  SettleState state_ = SettleState::kSettling;
  int64_t decided_utime_ = 0;

  // Values are stored minus the first load value seen (offset_) so the
  // running sums keep their precision on a biased cell.
  bool have_offset_ = false;
  double offset_ = 0.0;
  int64_t first_load_utime_ = 0;
  std::deque<std::pair<int64_t, double>> recent_, older_;
  Sums recent_sums_, older_sums_;
  std::deque<std::pair<int64_t, double>> rates_;
  double rate_sum_ = 0.0;
  Diagnostics diag_;
};

// The load signal to watch for a run kind: the thrust axis for a wing
// (its torque about the horizontal axis), the vertical force for HIL, the
// vertical torque for tare and prop; NaN for a motor sweep (feed the
// tachometer speed or the current instead: the turntable does not move).
double SettleSignal(const std::string& kind, const Wrench& wrench,
                    const LoadCellGeometry& geometry);

}  // namespace samara::reduction
