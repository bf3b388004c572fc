#include "lib/reduction/window_reduction.h"

#include <fmt/format.h>

#include <cmath>

#include "lib/reduction/kinds.h"
#include "lib/reduction/windows.h"

namespace samara::reduction {

Result<Reduction> ReduceMeasureWindows(const std::vector<PhaseMarker>& markers,
                                       const std::vector<WrenchSample>& wrench,
                                       const std::vector<RateSample>& rate,
                                       const std::vector<ScalarSample>& voltage,
                                       const std::vector<ScalarSample>& current,
                                       const LoadCellGeometry& geometry,
                                       const ReductionOptions& options) {
  if (!(geometry.arm_m > 0.0) || !std::isfinite(geometry.arm_m)) {
    return OutOfRangeError(fmt::format("load-cell arm must be positive, got {}", geometry.arm_m));
  }
  RunSeries run;
  run.markers = markers;
  run.wrench = wrench;
  run.rate = rate;
  // One voltage and one current per power_t sample.
  for (size_t k = 0; k < voltage.size() && k < current.size(); ++k) {
    run.power.push_back({voltage[k].utime, voltage[k].value, current[k].value});
  }
  WindowOptions wopt;
  wopt.kind = "wing";
  wopt.discard_s = options.discard_s;
  wopt.min_wrench_samples = options.min_wrench_samples;
  wopt.geometry = geometry;
  wopt.check_settle = false;
  // Raw window means, as this API always gave: the live dashboard reduces a
  // window with only what it has seen of the rest before it, and compares
  // with an offline reduction through this same API.
  wopt.remove_bias = false;
  Result<RunWindows> reduced = ReduceWindows(run, EstimateStreamRates(run), wopt);
  if (!reduced.ok()) return reduced.status();
  const RunWindows& w = *reduced;

  Reduction out;
  for (const MeasureWindow& m : w.windows) {
    const std::string at = fmt::format("step {} ({})", m.marker.step, m.marker.config);
    if (m.wrench_count.invalid > 0 || m.rate_count.invalid > 0 || m.power_count.invalid > 0) {
      return InvalidArgumentError(at + ": non-finite sample in the measurement window");
    }
    if (m.wrench_count.n < options.min_wrench_samples) {
      return InvalidArgumentError(
          fmt::format("{}: {} load-cell samples in the measurement window, need {}", at,
                      m.wrench_count.n, options.min_wrench_samples));
    }
    if (m.rate_count.n < options.min_rate_samples) {
      return InvalidArgumentError(
          fmt::format("{}: {} turntable samples in the measurement window, need {}", at,
                      m.rate_count.n, options.min_rate_samples));
    }
  }
  KindOptions kopt;
  kopt.min_rate_samples = options.min_rate_samples;
  const KindReduction<WingPoint> wing = ReduceWing(w, geometry, kopt);
  for (const WingPoint& p : wing.points) {
    const MeasureWindow& m = w.windows[p.window];
    ReducedPoint r;
    r.step = m.marker.step;
    r.config = m.marker.config;
    r.wing = m.marker.wing;
    r.beta_deg = m.marker.beta_deg;
    r.setpoint_rate_rad_per_s = m.marker.setpoint_rate_rad_per_s;
    r.setpoint_voltage_V = m.marker.setpoint_voltage_V;
    r.start_utime = m.start_utime;
    r.end_utime = m.end_utime;
    r.omega_rad_per_s = p.omega_rad_per_s;
    r.thrust_N = p.thrust_N;
    r.torque_Nm = p.torque_Nm;
    for (int a = 0; a < 6; ++a) r.mean_wrench[a] = m.wrench[a].mean;
    r.voltage_V = m.power_voltage_V;
    r.current_A = m.power_current_A;
    out.points.push_back(std::move(r));
  }
  if (out.points.empty()) return InvalidArgumentError("no MEASURE phase in the run markers");
  if (!w.bias.knots.empty()) {
    out.bias_drift.first_rest_mean = w.bias.knots.front().mean;
    out.bias_drift.last_rest_mean = w.bias.knots.back().mean;
    out.bias_drift.available = w.bias.drift_available();
    out.bias_drift.drift = w.bias.Drift();
  }
  return out;
}

}  // namespace samara::reduction
