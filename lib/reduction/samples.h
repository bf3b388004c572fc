// The plain series a recorded or live run is reduced from (docs/models.md §6):
// load-cell wrenches, turntable rates, power-sensor and supply readings,
// tachometer speeds and the phase markers of the schedule. No LCM types:
// lib/replay fills these from a log, the live runner from its drivers, a
// test from a formula, and the same reductions run on all three.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "lib/common/status.h"

namespace samara::reduction {

// Fx, Fy, Fz [N], Tx, Ty, Tz [N·m] in the load-cell frame.
using Wrench = std::array<double, 6>;
enum WrenchAxis { kFx = 0, kFy, kFz, kTx, kTy, kTz };
inline constexpr const char* kWrenchAxisNames[6] = {"Fx", "Fy", "Fz", "Tx", "Ty", "Tz"};

// A device counter, 0..2^32−1 (force_torque_t.sequence, power_t.sequence
// read as unsigned), or kNoSequence where the source has none.
inline constexpr int64_t kNoSequence = -1;

// The widest clock a run may have, µs either side of zero (±73,000 years):
// any two such times differ by less than 2^62, so no difference, midpoint
// or time-plus-duration of a reduction can overflow. A log whose times lie
// beyond is refused as corrupt, not reduced.
inline constexpr int64_t kMaxAbsUtime = int64_t{1} << 61;
inline constexpr bool IsPlausibleUtime(int64_t utime) {
  return utime >= -kMaxAbsUtime && utime <= kMaxAbsUtime;
}

struct WrenchSample {
  int64_t utime = 0;  // sample time, µs
  Wrench wrench{};
  int64_t sequence = kNoSequence;
};

struct RateSample {  // turntable
  int64_t utime = 0;
  double rate_rad_per_s = 0.0;
  // The setpoint on the wire (after limits and ramp); NaN where unknown.
  double commanded_rad_per_s = std::numeric_limits<double>::quiet_NaN();
};

// A scalar series with a time stamp (the tachometer's rotor speed).
struct ScalarSample {
  int64_t utime = 0;
  double value = 0.0;
};

struct PowerSample {  // power sensor on the motor line
  int64_t utime = 0;
  double voltage_V = 0.0;
  double current_A = 0.0;
  int64_t sequence = kNoSequence;
};

struct SupplySample {  // one channel of the bench supply, as it reports itself
  int64_t utime = 0;
  int channel = 1;
  double voltage_V = 0.0;  // measured
  double current_A = 0.0;  // measured
  bool output_on = false;
};

enum class Phase { kRest = 0, kSettle = 1, kMeasure = 2, kDone = 3 };
const char* PhaseName(Phase phase);

// The start of a phase; the phase lasts until the next marker.
struct PhaseMarker {
  int64_t utime = 0;
  int step = 0;
  std::string kind;  // "wing", "tare", "motor", "prop", "hil"; "" when the log predates it
  std::string config;
  std::string wing;
  double beta_deg = std::numeric_limits<double>::quiet_NaN();
  double setpoint_rate_rad_per_s = 0.0;
  double setpoint_voltage_V = std::numeric_limits<double>::quiet_NaN();  // NaN: supply off
  Phase phase = Phase::kRest;
  int64_t session_id = 0;                                                // 0: unknown
  double planned_duration_s = std::numeric_limits<double>::quiet_NaN();  // NaN: unknown
  int planned_steps = 0;                                                 // 0: unknown
};

// One run's series, each in sample-time order.
struct RunSeries {
  std::vector<PhaseMarker> markers;
  std::vector<WrenchSample> wrench;
  std::vector<RateSample> rate;
  std::vector<PowerSample> power;
  std::vector<SupplySample> supply;
  std::vector<ScalarSample> tach;
};

// How the cell sees the rig (fig. 2B): thrust is read as the torque about one
// horizontal axis divided by the arm; the drag torque is the vertical torque.
struct LoadCellGeometry {
  WrenchAxis thrust_axis = kTx;
  double thrust_sign = 1.0;
  double arm_m = 0.150;
  double torque_sign = 1.0;  // multiplies Tz
};

// "Tx" → kTx etc. (case-insensitive); kInvalidArgument otherwise.
Result<WrenchAxis> ParseWrenchAxis(const std::string& name);

// The run kinds of run_marker_t.kind, each with its own reduction.
bool IsRunKind(const std::string& kind);

struct MeanAndSd {
  double mean = std::numeric_limits<double>::quiet_NaN();
  double sd = 0.0;  // sample standard deviation
  int n = 0;
  bool ok() const { return n > 0; }
  double se() const { return n > 0 ? sd / std::sqrt(static_cast<double>(n)) : 0.0; }
};

// Running mean and variance by sums of the values less the first one: one
// pass, no division per sample (windows hold tens of thousands), and no
// catastrophic cancellation for a long window of a large mean (a biased
// cell at speed), since the sums hold deviations of the size of the noise.
class RunningStats {
 public:
  void Add(double x) {
    if (n_ == 0) shift_ = x;
    const double d = x - shift_;
    s_ += d;
    s2_ += d * d;
    ++n_;
  }
  int n() const { return n_; }
  MeanAndSd Get() const {
    MeanAndSd r;
    r.n = n_;
    if (n_ > 0) r.mean = shift_ + s_ / n_;
    r.sd = n_ > 1 ? std::sqrt(std::max(0.0, (s2_ - s_ * s_ / n_) / (n_ - 1))) : 0.0;
    return r;
  }

 private:
  int n_ = 0;
  double shift_ = 0.0;
  double s_ = 0.0;
  double s2_ = 0.0;
};

}  // namespace samara::reduction
