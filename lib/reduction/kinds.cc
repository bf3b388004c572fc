#include "lib/reduction/kinds.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>

namespace samara::reduction {
namespace {

constexpr double kAtRest_rad_per_s = 0.05;

// A window's derived mean and SD, for a quantity linear in one axis.
MeanAndSd Scaled(const MeanAndSd& x, double factor) {
  MeanAndSd r = x;
  r.mean = x.mean * factor;
  r.sd = x.sd * std::abs(factor);
  return r;
}

std::string GroupOf(const MeasureWindow& w) {
  return fmt::format("{} at {:.6g} rad/s, {:.6g} V", w.marker.config,
                     w.marker.setpoint_rate_rad_per_s, w.marker.setpoint_voltage_V);
}

double Median(std::vector<double> v) {
  auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  if (v.size() % 2 == 1) return *mid;
  const double upper = *mid;
  const double lower = *std::max_element(v.begin(), mid);
  return 0.5 * (lower + upper);
}

template <typename Point, typename Value>
void FlagOutliers(const RunWindows& run, std::vector<Point>* points, double sigmas, Value value) {
  std::vector<RepeatValue> values;
  for (const Point& p : *points) {
    const MeanAndSd v = value(p);
    values.push_back({GroupOf(run.windows[p.window]), v.mean, v.se()});
  }
  std::vector<OutlierFlag> flags = FlagRepeatOutliers(values, sigmas);
  for (size_t i = 0; i < points->size(); ++i) {
    (*points)[i].outlier = flags[i].outlier;
    (*points)[i].outlier_note = flags[i].note;
  }
}

// The electrical operating point of a window: the power sensor where it
// logged, else the supply's own readings, else (u_m only) the setpoint.
struct Electrical {
  MeanAndSd u, i;
  ElectricalSource source = ElectricalSource::kSetpoint;
};
Electrical ElectricalOf(const MeasureWindow& w) {
  Electrical e;
  if (w.power_voltage_V.ok()) {
    e = {w.power_voltage_V, w.power_current_A, ElectricalSource::kPowerSensor};
  } else if (w.supply_voltage_V.ok()) {
    e = {w.supply_voltage_V, w.supply_current_A, ElectricalSource::kSupply};
  } else {
    e.u.mean = w.marker.setpoint_voltage_V;
    e.u.n = std::isfinite(w.marker.setpoint_voltage_V) ? 1 : 0;
    e.source = ElectricalSource::kSetpoint;
  }
  return e;
}

// Common checks of a window that reads the load cell and the turntable.
std::string NeedsCellAndRate(const MeasureWindow& w, const KindOptions& opt) {
  if (!w.unusable.empty()) return w.unusable;
  if (!w.wrench[0].ok()) return "no load-cell samples in the window";
  if (w.rate_count.n < opt.min_rate_samples) {
    return fmt::format("{} turntable samples in the window (need {})", w.rate_count.n,
                       opt.min_rate_samples);
  }
  return "";
}

}  // namespace

const char* ElectricalSourceName(ElectricalSource s) {
  switch (s) {
    case ElectricalSource::kPowerSensor:
      return "power sensor";
    case ElectricalSource::kSupply:
      return "supply";
    case ElectricalSource::kSetpoint:
      return "setpoint";
  }
  return "?";
}

bool IsTareWindow(const MeasureWindow& w) {
  if (w.marker.kind == "tare") return true;
  return w.marker.kind == "prop" && !std::isfinite(w.marker.setpoint_voltage_V) &&
         w.marker.setpoint_rate_rad_per_s != 0.0;
}

std::vector<OutlierFlag> FlagRepeatOutliers(const std::vector<RepeatValue>& values, double sigmas) {
  std::vector<OutlierFlag> flags(values.size());
  std::map<std::string, std::vector<size_t>> groups;
  for (size_t i = 0; i < values.size(); ++i) {
    if (std::isfinite(values[i].value)) groups[values[i].group].push_back(i);
  }
  for (const auto& [group, members] : groups) {
    if (members.size() < 3) continue;
    std::vector<double> v;
    for (size_t i : members) v.push_back(values[i].value);
    const double median = Median(v);
    std::vector<double> dev;
    for (double x : v) dev.push_back(std::abs(x - median));
    const double s = 1.4826 * Median(dev);
    for (size_t i : members) {
      const double limit = sigmas * std::hypot(s, values[i].se);
      const double d = std::abs(values[i].value - median);
      if (d > limit) {
        flags[i].outlier = true;
        flags[i].note =
            fmt::format("{:.4g} is {:.3g} from the median {:.4g} of {} repeats ({}; limit {:.3g})",
                        values[i].value, d, median, members.size(), group, limit);
      }
    }
  }
  return flags;
}

KindReduction<WingPoint> ReduceWing(const RunWindows& run, const LoadCellGeometry& g,
                                    const KindOptions& opt) {
  KindReduction<WingPoint> out;
  for (size_t k = 0; k < run.windows.size(); ++k) {
    const MeasureWindow& w = run.windows[k];
    if (std::string why = NeedsCellAndRate(w, opt); !why.empty()) {
      out.skipped.push_back({k, why});
      continue;
    }
    WingPoint p;
    p.window = k;
    p.omega_rad_per_s = w.rate_rad_per_s;
    p.thrust_N = Scaled(w.wrench[g.thrust_axis], g.thrust_sign / g.arm_m);
    p.torque_Nm = Scaled(w.wrench[kTz], g.torque_sign);
    out.points.push_back(p);
  }
  FlagOutliers(run, &out.points, opt.outlier_sigmas, [](const WingPoint& p) { return p.thrust_N; });
  return out;
}

KindReduction<TarePoint> ReduceTare(const RunWindows& run, const LoadCellGeometry& g,
                                    const KindOptions& opt) {
  KindReduction<TarePoint> out;
  for (size_t k = 0; k < run.windows.size(); ++k) {
    const MeasureWindow& w = run.windows[k];
    if (!IsTareWindow(w)) continue;
    if (std::string why = NeedsCellAndRate(w, opt); !why.empty()) {
      out.skipped.push_back({k, why});
      continue;
    }
    TarePoint p;
    p.window = k;
    p.omega_rad_per_s = w.rate_rad_per_s;
    p.torque_Nm = Scaled(w.wrench[kTz], g.torque_sign);
    out.points.push_back(p);
  }
  FlagOutliers(run, &out.points, opt.outlier_sigmas,
               [](const TarePoint& p) { return p.torque_Nm; });
  return out;
}

KindReduction<MotorPoint> ReduceMotor(const RunWindows& run, const KindOptions& opt) {
  KindReduction<MotorPoint> out;
  for (size_t k = 0; k < run.windows.size(); ++k) {
    const MeasureWindow& w = run.windows[k];
    if (!w.unusable.empty()) {
      out.skipped.push_back({k, w.unusable});
      continue;
    }
    if (!w.tach_rad_per_s.ok()) {
      out.skipped.push_back({k, "no tachometer samples in the window: the motor sweep needs ω"});
      continue;
    }
    Electrical e = ElectricalOf(w);
    if (e.source == ElectricalSource::kSetpoint) {
      out.skipped.push_back(
          {k,
           "no power-sensor or supply readings in the window: the motor sweep needs the current"});
      continue;
    }
    MotorPoint p;
    p.window = k;
    p.u_m_V = e.u;
    p.current_A = e.i;
    p.omega_rad_per_s = w.tach_rad_per_s;
    p.source = e.source;
    out.points.push_back(p);
  }
  FlagOutliers(run, &out.points, opt.outlier_sigmas,
               [](const MotorPoint& p) { return p.omega_rad_per_s; });
  return out;
}

Result<KindReduction<PropPoint>> ReduceProp(const RunWindows& run, const LoadCellGeometry& g,
                                            const PropSettings& prop, const KindOptions& opt) {
  if (!(prop.arm_m > 0.0) || !std::isfinite(prop.arm_m)) {
    return OutOfRangeError(
        fmt::format("propeller radius on the turntable r_m must be positive, got {}", prop.arm_m));
  }
  if (!std::isfinite(prop.k_d_N_m_s2)) {
    return OutOfRangeError(
        fmt::format("platform drag k_d must be finite, got {}", prop.k_d_N_m_s2));
  }
  KindReduction<PropPoint> out;
  for (size_t k = 0; k < run.windows.size(); ++k) {
    const MeasureWindow& w = run.windows[k];
    if (IsTareWindow(w)) continue;
    if (std::string why = NeedsCellAndRate(w, opt); !why.empty()) {
      out.skipped.push_back({k, why});
      continue;
    }
    Electrical e = ElectricalOf(w);
    if (!e.u.ok() || !std::isfinite(e.u.mean)) {
      out.skipped.push_back({k, "supply off and no voltage measured: not a propeller point"});
      continue;
    }
    PropPoint p;
    p.window = k;
    p.u_m_V = e.u;
    p.source = e.source;
    p.turntable_rad_per_s = w.rate_rad_per_s;
    const double omega = w.rate_rad_per_s.mean;
    // At rest (setpoint 0, the encoder's mean within kAtRest of it) the
    // free stream is 0, not the sign of the encoder's noise: sysid prop
    // rightly refuses a negative v_s.
    const bool at_rest =
        w.marker.setpoint_rate_rad_per_s == 0.0 && std::abs(omega) <= kAtRest_rad_per_s;
    p.v_s_m_per_s = at_rest ? 0.0 : omega * prop.arm_m;
    p.torque_Nm = Scaled(w.wrench[kTz], g.torque_sign);
    // τ_z = 2 r_m t_p − k_d Ω²; Ω² of the window ≈ mean² + var (the
    // turntable's jitter is tiny; kept for exactness of the mean).
    const double omega2 = omega * omega + w.rate_rad_per_s.sd * w.rate_rad_per_s.sd;
    p.thrust_N = p.torque_Nm;
    p.thrust_N.mean = (p.torque_Nm.mean + prop.k_d_N_m_s2 * omega2) / (2.0 * prop.arm_m);
    p.thrust_N.sd = p.torque_Nm.sd / (2.0 * prop.arm_m);
    p.omega_rad_per_s = w.tach_rad_per_s;
    out.points.push_back(p);
  }
  FlagOutliers(run, &out.points, opt.outlier_sigmas, [](const PropPoint& p) { return p.thrust_N; });
  return out;
}

KindReduction<HilTrial> ReduceHil(const RunWindows& run, const LoadCellGeometry& g,
                                  const KindOptions& opt) {
  KindReduction<HilTrial> out;
  for (size_t k = 0; k < run.windows.size(); ++k) {
    const MeasureWindow& w = run.windows[k];
    if (!w.unusable.empty()) {
      out.skipped.push_back({k, w.unusable});
      continue;
    }
    if (!w.power_W.ok()) {
      out.skipped.push_back({k, "no power-sensor samples in the window: a HIL trial measures u·i"});
      continue;
    }
    if (!w.wrench[0].ok()) {
      out.skipped.push_back(
          {k, "no load-cell samples in the window: the flight condition needs Fz and Tz"});
      continue;
    }
    HilTrial t;
    t.window = k;
    t.power_W = w.power_W;
    t.voltage_V = w.power_voltage_V;
    t.current_A = w.power_current_A;
    t.vertical_force_N = w.wrench[kFz];
    t.yaw_torque_Nm = Scaled(w.wrench[kTz], g.torque_sign);
    t.rate_rad_per_s = w.rate_rad_per_s;
    t.duration_s = w.duration_s();
    out.points.push_back(t);
  }
  FlagOutliers(run, &out.points, opt.outlier_sigmas, [](const HilTrial& p) { return p.power_W; });
  return out;
}

}  // namespace samara::reduction
