// From a run's plain series to its measurement windows (docs/models.md §6), the
// part every campaign kind shares:
//
//  - bias: the load cell's mean over each REST period (its last
//    `rest_use_fraction`, after the bias command and the spin-down) is a
//    knot; the bias at any time is linear between knots, so the drift
//    between the rest before and the rest after is removed linearly from
//    every window, and reported;
//  - per MEASURE window: bias-free wrench means and SDs, turntable rate,
//    tachometer, power sensor (u, i and u·i per sample) and supply readings,
//    each with its sample count, sequence losses (gaps of force_torque_t /
//    power_t counters inside the window) and skipped non-finite samples;
//  - a window ends early where the rig left its setpoint (the turntable's
//    commanded rate changes, the supply's output goes off: a stop or a
//    fault, which publishes no marker), so a Ctrl-C never averages the
//    spin-down into a point;
//  - completeness: samples against the planned count (planned_duration_s ×
//    the stream's rate); the steps of `planned_steps` with no window in
//    the log; a window whose next marker is missing ends at its plan;
//  - spikes: samples further than `spike_sigmas` SDs from the window mean on
//    an axis the kind reads (6 SDs: a Gaussian 20 000-sample window has
//    none by chance, so one means a knock or a glitch);
//  - settling: whether the recorded data were settled when the window began
//    (the SettleDetector run over the SETTLE phase, as the live runner will).
//
// Nothing here fails a whole run for one bad window: a window that cannot
// give a point says why (`unusable`), and the caller reports it.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "lib/common/status.h"
#include "lib/reduction/samples.h"
#include "lib/reduction/settle_detector.h"

namespace samara::reduction {

inline constexpr double kUnknownRate = std::numeric_limits<double>::quiet_NaN();

// Nominal sample rates [Hz] of a run's streams; NaN where unknown.
struct StreamRates {
  double wrench_Hz = kUnknownRate;
  double rate_Hz = kUnknownRate;
  double power_Hz = kUnknownRate;
  double supply_Hz = kUnknownRate;
  double tach_Hz = kUnknownRate;
};

// 1 / the median interval between samples of each series (on up to 4096
// intervals spread over it, so it costs nothing on long runs and a lossy
// recorder's gaps do not bias it); NaN for fewer than 3 samples.
StreamRates EstimateStreamRates(const RunSeries& run);
// `given`'s known rates, the estimates for the rest.
StreamRates MergeStreamRates(const StreamRates& given, const StreamRates& estimated);

struct WindowOptions {
  // The run kind of every window; "" takes each marker's own (and the
  // first one's for markers without it).
  std::string kind;
  double discard_s = 0.0;          // dropped at the start of each MEASURE window
  double rest_use_fraction = 0.5;  // of each REST period, its end
  // Complete: received + lost ≥ complete_fraction × planned − 1 sample.
  double complete_fraction = 0.98;
  int min_wrench_samples = 10;  // fewer in a window: no load-cell means from it
  int min_rate_samples = 3;
  double spike_sigmas = 6.0;
  int supply_channel = 1;  // the motors' supply channel
  // Subtract the bias line from the load cell (the rests' knots are
  // computed and reported either way). false: raw means, as the first API
  // (window_reduction.h) gave them.
  bool remove_bias = true;
  LoadCellGeometry geometry;  // which axis is the settle signal and is checked for spikes
  bool check_settle = true;
  SettleCriteria settle;
};

// One stream inside one window.
struct StreamCount {
  int n = 0;         // samples used
  int64_t lost = 0;  // missing from the sequence counter inside the window
  int invalid = 0;   // non-finite samples skipped
  int resets = 0;    // counter jumps that are no loss (a device restart)
};

// A load-cell mean over a REST period: one knot of the bias line.
struct BiasKnot {
  int64_t utime = 0;  // mean time of the samples used
  Wrench mean{};
  int n = 0;
  int step = 0;
};

struct BiasModel {
  std::vector<BiasKnot> knots;  // in time order
  // Linear between knots, constant beyond the first and last; zero without knots.
  Wrench At(int64_t utime) const;
  // The linear piece that holds `utime`: bias = at + slope·(t − from) for
  // t in [from, until), so a window's samples cost no search each.
  struct Piece {
    int64_t from = 0;
    int64_t until = 0;
    Wrench at{};
    Wrench slope_per_us{};
    Wrench At(int64_t t) const {
      Wrench b;
      for (int a = 0; a < 6; ++a) b[a] = At(t, a);
      return b;
    }
    double At(int64_t t, int axis) const {
      return at[axis] + slope_per_us[axis] * static_cast<double>(t - from);
    }
  };
  Piece PieceAt(int64_t utime) const;
  bool drift_available() const { return knots.size() >= 2; }
  Wrench Drift() const;      // last knot − first knot
  Wrench DriftPerS() const;  // Drift() / their time apart
};

enum class PrimaryStream { kWrench, kPower, kSupply, kTach };
const char* PrimaryStreamName(PrimaryStream s);

struct MeasureWindow {
  PhaseMarker marker;       // the MEASURE marker (step, kind, config, setpoints, plan)
  int64_t start_utime = 0;  // after discard_s
  int64_t end_utime = 0;
  bool ended_by_marker = false;  // false: the log ends inside the window
  bool limited_to_plan = false;  // the next marker is missing: ended at the planned duration
  // Ended where the rig left the window's setpoint (a stop or a fault: the
  // turntable commanded off its rate, the supply switched off).
  std::string cut_by;
  // Completeness, on the kind's primary stream.
  PrimaryStream primary = PrimaryStream::kWrench;
  double primary_rate_Hz = kUnknownRate;
  int64_t planned_samples = -1;  // −1: no planned duration or rate
  int64_t samples = 0;           // of the primary stream
  bool complete = false;
  // Why no point can come from it ("" when usable).
  std::string unusable;

  StreamCount wrench_count, rate_count, power_count, supply_count, tach_count;
  std::array<MeanAndSd, 6> wrench;  // bias removed
  Wrench bias{};                    // the bias removed, at the window's mean time
  MeanAndSd rate_rad_per_s;         // turntable
  MeanAndSd tach_rad_per_s;         // rotor
  MeanAndSd power_voltage_V, power_current_A, power_W;  // power sensor, u·i per sample
  MeanAndSd supply_voltage_V, supply_current_A;         // supply channel's own readings
  int spikes = 0;

  bool settle_checked = false;
  SettleState settle = SettleState::kSettling;  // at the window's start
  double settle_time_s =
      std::numeric_limits<double>::quiet_NaN();  // from SETTLE start, when it settled
  std::string settle_note;

  double duration_s() const { return (end_utime - start_utime) * 1e-6; }
};

struct RunWindows {
  std::vector<MeasureWindow> windows;  // one per MEASURE marker, in order
  BiasModel bias;
  int planned_steps = 0;           // 0: unknown
  std::vector<int> missing_steps;  // planned steps with no MEASURE window
  bool finished = false;           // a DONE marker was seen
  std::string kind;                // of the markers ("" when they predate it)
  StreamRates rates;               // used for the planned counts
  std::vector<std::string> notes;  // what was skipped and why
};

// Markers must be in time order; samples in time order per series. Errors
// only for what makes the whole run meaningless (no markers, markers out of
// order, a bad geometry); a window that cannot be used says why.
Result<RunWindows> ReduceWindows(const RunSeries& run, const StreamRates& rates,
                                 const WindowOptions& options = {});

// "3, 5–9" for the report.
std::string FormatSteps(const std::vector<int>& steps);

}  // namespace samara::reduction
