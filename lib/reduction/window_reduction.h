// Reduction of a recorded run to averaged operating points (MODELS.md §6):
// every point is the mean of a window taken after the speed has settled,
// the load cell is biased at rest before the run, and the bias drift between
// the first and last rest periods is reported.
//
// Pure computation on plain samples: it knows nothing of LCM or of the
// drivers, so the same code reduces a live run, a replayed log or a test's
// synthetic series.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "lib/common/status.h"

namespace samara::reduction {

// Fx, Fy, Fz [N], Tx, Ty, Tz [N·m] in the load-cell frame.
using Wrench = std::array<double, 6>;
enum WrenchAxis { kFx = 0, kFy, kFz, kTx, kTy, kTz };

struct WrenchSample {
  int64_t utime = 0;  // sample time, µs
  Wrench wrench{};
};

struct RateSample {
  int64_t utime = 0;  // sample time, µs
  double rate_rad_per_s = 0.0;
};

// A scalar series with a time stamp: supply voltage, current, rotor speed.
struct ScalarSample {
  int64_t utime = 0;
  double value = 0.0;
};

enum class Phase { kRest = 0, kSettle = 1, kMeasure = 2, kDone = 3 };

// The start of a phase; the phase lasts until the next marker.
struct PhaseMarker {
  int64_t utime = 0;
  int step = 0;
  std::string config;
  std::string wing;
  double beta_deg = 0.0;            // NaN where it does not apply
  double setpoint_rate_rad_per_s = 0.0;
  double setpoint_voltage_V = 0.0;  // NaN if unused
  Phase phase = Phase::kRest;
};

// How the cell sees the rig (fig. 2B): thrust is read as the torque about one
// horizontal axis divided by the arm; the drag torque is the vertical torque.
struct LoadCellGeometry {
  WrenchAxis thrust_axis = kTy;
  double thrust_sign = 1.0;
  double arm_m = 0.150;
  double torque_sign = 1.0;  // multiplies Tz
};

struct ReductionOptions {
  // Samples within this time after a MEASURE marker are discarded (the
  // schedule's settle phase should make this unnecessary; it guards
  // against a marker published slightly early).
  double discard_s = 0.0;
  int min_wrench_samples = 10;
  int min_rate_samples = 3;
};

struct MeanAndSd {
  double mean = 0.0;
  double sd = 0.0;  // sample standard deviation
  int n = 0;
};

struct ReducedPoint {
  int step = 0;
  std::string config;
  std::string wing;
  double beta_deg = 0.0;
  double setpoint_rate_rad_per_s = 0.0;
  double setpoint_voltage_V = 0.0;
  int64_t start_utime = 0;
  int64_t end_utime = 0;
  MeanAndSd omega_rad_per_s;
  MeanAndSd thrust_N;       // from the horizontal torque / arm
  MeanAndSd torque_Nm;      // vertical torque, sign applied
  Wrench mean_wrench{};     // raw window means, for other reductions
  MeanAndSd voltage_V;      // n = 0 when no power samples were given
  MeanAndSd current_A;
};

struct BiasDrift {
  bool available = false;  // needs two rest periods with samples
  Wrench first_rest_mean{};
  Wrench last_rest_mean{};
  Wrench drift{};  // last − first
};

struct Reduction {
  std::vector<ReducedPoint> points;
  BiasDrift bias_drift;
};

// Markers must be in time order. Every MEASURE phase becomes one point; a
// window without enough samples, or a non-finite sample inside a window, is
// an error naming the step (never a silently wrong mean).
Result<Reduction> ReduceMeasureWindows(const std::vector<PhaseMarker>& markers,
                                       const std::vector<WrenchSample>& wrench,
                                       const std::vector<RateSample>& rate,
                                       const std::vector<ScalarSample>& voltage,
                                       const std::vector<ScalarSample>& current,
                                       const LoadCellGeometry& geometry,
                                       const ReductionOptions& options = {});

// "Tx" → kTx etc. (case-insensitive); kInvalidArgument otherwise.
Result<WrenchAxis> ParseWrenchAxis(const std::string& name);

}  // namespace samara::reduction
