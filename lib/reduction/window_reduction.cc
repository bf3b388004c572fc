#include "lib/reduction/window_reduction.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>

#include <fmt/format.h>

namespace samara::reduction {
namespace {

// Welford's running mean and variance: one pass, no catastrophic
// cancellation for long windows of a large mean (a biased cell at speed).
class RunningStats {
 public:
  void Add(double x) {
    ++n_;
    double delta = x - mean_;
    mean_ += delta / n_;
    m2_ += delta * (x - mean_);
  }
  MeanAndSd Get() const {
    MeanAndSd r;
    r.n = n_;
    r.mean = n_ > 0 ? mean_ : std::numeric_limits<double>::quiet_NaN();
    r.sd = n_ > 1 ? std::sqrt(m2_ / (n_ - 1)) : 0.0;
    return r;
  }

 private:
  int n_ = 0;
  double mean_ = 0.0;
  double m2_ = 0.0;
};

// Index range [first, last) of samples with utime in [t0, t1).
template <typename Sample>
std::pair<size_t, size_t> WindowRange(const std::vector<Sample>& s, int64_t t0, int64_t t1) {
  auto by_time = [](const Sample& a, int64_t t) { return a.utime < t; };
  auto first = std::lower_bound(s.begin(), s.end(), t0, by_time);
  auto last = std::lower_bound(first, s.end(), t1, by_time);
  return {static_cast<size_t>(first - s.begin()), static_cast<size_t>(last - s.begin())};
}

template <typename Sample>
bool IsTimeOrdered(const std::vector<Sample>& s) {
  return std::is_sorted(s.begin(), s.end(),
                        [](const Sample& a, const Sample& b) { return a.utime < b.utime; });
}

Result<MeanAndSd> ScalarWindow(const std::vector<ScalarSample>& s, int64_t t0, int64_t t1,
                               const char* what, int step) {
  auto [first, last] = WindowRange(s, t0, t1);
  RunningStats stats;
  for (size_t k = first; k < last; ++k) {
    if (!std::isfinite(s[k].value)) {
      return InvalidArgumentError(fmt::format("step {}: non-finite {} sample at utime {}", step,
                                              what, s[k].utime));
    }
    stats.Add(s[k].value);
  }
  return stats.Get();
}

}  // namespace

Result<WrenchAxis> ParseWrenchAxis(const std::string& name) {
  static const char* kNames[] = {"fx", "fy", "fz", "tx", "ty", "tz"};
  std::string lower;
  for (char c : name) lower.push_back(static_cast<char>(std::tolower(static_cast<unsigned char>(c))));
  for (int i = 0; i < 6; ++i) {
    if (lower == kNames[i]) return static_cast<WrenchAxis>(i);
  }
  return InvalidArgumentError("unknown load-cell axis '" + name + "' (use Fx, Fy, Fz, Tx, Ty or Tz)");
}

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
  if (markers.empty()) return InvalidArgumentError("no run markers: nothing says where a point starts");
  if (!IsTimeOrdered(markers)) return InvalidArgumentError("run markers are not in time order");
  if (!IsTimeOrdered(wrench) || !IsTimeOrdered(rate) || !IsTimeOrdered(voltage) ||
      !IsTimeOrdered(current)) {
    return InvalidArgumentError("samples are not in time order");
  }

  Reduction out;
  const int64_t discard_us = static_cast<int64_t>(std::llround(options.discard_s * 1e6));
  const int64_t end_of_data = std::max(wrench.empty() ? 0 : wrench.back().utime + 1,
                                       rate.empty() ? 0 : rate.back().utime + 1);
  bool have_first_rest = false;

  for (size_t m = 0; m < markers.size(); ++m) {
    const PhaseMarker& marker = markers[m];
    const int64_t t0 = marker.utime;
    const int64_t t1 = m + 1 < markers.size() ? markers[m + 1].utime : end_of_data;

    if (marker.phase == Phase::kRest) {
      auto [first, last] = WindowRange(wrench, t0, t1);
      if (last == first) continue;
      std::array<RunningStats, 6> axis;
      for (size_t k = first; k < last; ++k) {
        for (int a = 0; a < 6; ++a) axis[a].Add(wrench[k].wrench[a]);
      }
      Wrench mean;
      for (int a = 0; a < 6; ++a) mean[a] = axis[a].Get().mean;
      if (!have_first_rest) {
        out.bias_drift.first_rest_mean = mean;
        have_first_rest = true;
      } else {
        out.bias_drift.available = true;
      }
      out.bias_drift.last_rest_mean = mean;
      continue;
    }
    if (marker.phase != Phase::kMeasure) continue;

    ReducedPoint p;
    p.step = marker.step;
    p.config = marker.config;
    p.wing = marker.wing;
    p.beta_deg = marker.beta_deg;
    p.setpoint_rate_rad_per_s = marker.setpoint_rate_rad_per_s;
    p.setpoint_voltage_V = marker.setpoint_voltage_V;
    p.start_utime = t0 + discard_us;
    p.end_utime = t1;

    auto [wf, wl] = WindowRange(wrench, p.start_utime, p.end_utime);
    std::array<RunningStats, 6> axis;
    RunningStats thrust, torque;
    for (size_t k = wf; k < wl; ++k) {
      const Wrench& w = wrench[k].wrench;
      for (int a = 0; a < 6; ++a) {
        if (!std::isfinite(w[a])) {
          return InvalidArgumentError(fmt::format(
              "step {} ({}): non-finite load-cell sample at utime {}", p.step, p.config, wrench[k].utime));
        }
        axis[a].Add(w[a]);
      }
      thrust.Add(geometry.thrust_sign * w[geometry.thrust_axis] / geometry.arm_m);
      torque.Add(geometry.torque_sign * w[kTz]);
    }
    if (static_cast<int>(wl - wf) < options.min_wrench_samples) {
      return InvalidArgumentError(fmt::format(
          "step {} ({}): {} load-cell samples in the measurement window, need {}", p.step, p.config,
          wl - wf, options.min_wrench_samples));
    }
    auto [rf, rl] = WindowRange(rate, p.start_utime, p.end_utime);
    RunningStats omega;
    for (size_t k = rf; k < rl; ++k) {
      if (!std::isfinite(rate[k].rate_rad_per_s)) {
        return InvalidArgumentError(fmt::format("step {} ({}): non-finite turntable rate at utime {}",
                                                p.step, p.config, rate[k].utime));
      }
      omega.Add(rate[k].rate_rad_per_s);
    }
    if (static_cast<int>(rl - rf) < options.min_rate_samples) {
      return InvalidArgumentError(fmt::format(
          "step {} ({}): {} turntable samples in the measurement window, need {}", p.step, p.config,
          rl - rf, options.min_rate_samples));
    }
    p.omega_rad_per_s = omega.Get();
    p.thrust_N = thrust.Get();
    p.torque_Nm = torque.Get();
    for (int a = 0; a < 6; ++a) p.mean_wrench[a] = axis[a].Get().mean;

    auto v = ScalarWindow(voltage, p.start_utime, p.end_utime, "voltage", p.step);
    if (!v.ok()) return v.status();
    p.voltage_V = *v;
    auto i = ScalarWindow(current, p.start_utime, p.end_utime, "current", p.step);
    if (!i.ok()) return i.status();
    p.current_A = *i;
    out.points.push_back(std::move(p));
  }
  if (out.points.empty()) return InvalidArgumentError("no MEASURE phase in the run markers");
  if (out.bias_drift.available) {
    for (int a = 0; a < 6; ++a) {
      out.bias_drift.drift[a] = out.bias_drift.last_rest_mean[a] - out.bias_drift.first_rest_mean[a];
    }
  }
  return out;
}

}  // namespace samara::reduction
