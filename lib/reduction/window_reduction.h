// The first API of lib/reduction (wing points of every MEASURE window), kept
// for its callers (lib/dashboard's live estimates) as a thin layer over
// windows.h and kinds.h: the same windows and wing reduction as `samara
// reduce`, with its first contract's raw window means (the bias drift is
// reported, not removed; `samara reduce` removes it). New code uses
// ReduceWindows() and the kinds.
//
// What it keeps of the first contract: every MEASURE phase becomes one
// point, and a window without enough samples or with a non-finite sample
// is an error naming the step (the live path never sees such data; a log
// with them goes through lib/replay, which skips and reports them).
#pragma once

#include <vector>

#include "lib/common/status.h"
#include "lib/reduction/samples.h"

namespace samara::reduction {

struct ReductionOptions {
  double discard_s = 0.0;  // dropped at the start of each MEASURE window
  int min_wrench_samples = 10;
  int min_rate_samples = 3;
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
  MeanAndSd thrust_N;    // from the horizontal torque / arm
  MeanAndSd torque_Nm;   // vertical torque, sign applied
  Wrench mean_wrench{};  // raw window means
  MeanAndSd voltage_V;   // n = 0 when no power samples were given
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

// Markers and samples in time order; `voltage` and `current` are the power
// sensor's, one of each per sample (as power_t carries them).
Result<Reduction> ReduceMeasureWindows(const std::vector<PhaseMarker>& markers,
                                       const std::vector<WrenchSample>& wrench,
                                       const std::vector<RateSample>& rate,
                                       const std::vector<ScalarSample>& voltage,
                                       const std::vector<ScalarSample>& current,
                                       const LoadCellGeometry& geometry,
                                       const ReductionOptions& options = {});

}  // namespace samara::reduction
