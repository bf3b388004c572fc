#include "lib/dashboard/live_estimates.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include <fmt/format.h>

namespace samara::dashboard {
namespace {

template <typename Sample>
void SortByTime(std::vector<Sample>* s) {
  std::stable_sort(s->begin(), s->end(),
                   [](const Sample& a, const Sample& b) { return a.utime < b.utime; });
}

// Kinds whose points are thrust and torque against the turntable rate, so
// T = C_T Ω², Q = C_Q Ω² is their model (for a tare, C_Q is the platform
// drag k_d and C_T ≈ 0). Motor and propeller runs are identified by
// `samara sysid motor|prop` from the whole run.
bool FitsThrustTorque(const std::string& kind) {
  return kind.empty() || kind == "wing" || kind == "tare";
}

}  // namespace

size_t PhaseWindow::ApproxBytes() const {
  return wrench.capacity() * sizeof(reduction::WrenchSample) +
         (rate.capacity() + voltage.capacity() + current.capacity()) *
             sizeof(reduction::ScalarSample);
}

double ThrustOf(const reduction::Wrench& w, const reduction::LoadCellGeometry& g) {
  return g.thrust_sign * w[g.thrust_axis] / g.arm_m;
}

double TorqueOf(const reduction::Wrench& w, const reduction::LoadCellGeometry& g) {
  return g.torque_sign * w[reduction::kTz];
}

void LiveEstimator::AddWindow(std::shared_ptr<const PhaseWindow> rest, PhaseWindow measure) {
  const std::optional<reduction::LoadCellGeometry>& geometry = geometry_;
  ++windows_;
  if (configs_.empty() || configs_.back().config != measure.marker.config ||
      configs_.back().kind != measure.kind) {
    ConfigEstimate c;
    c.config = measure.marker.config;
    c.wing = measure.marker.wing;
    c.kind = measure.kind;
    c.beta_deg = measure.marker.beta_deg;
    configs_.push_back(std::move(c));
    while (configs_.size() > max_configs_) configs_.pop_front();
  }
  ConfigEstimate& c = configs_.back();

  // The markers and samples of the rest (if any) and of the window, in the
  // form lib/reduction takes for a recorded run.
  std::vector<reduction::PhaseMarker> markers;
  std::vector<reduction::WrenchSample> wrench;
  std::vector<reduction::RateSample> rate;
  std::vector<reduction::ScalarSample> voltage, current;
  if (rest != nullptr && rest->end_utime > rest->marker.utime &&
      rest->end_utime <= measure.marker.utime) {
    markers.push_back(rest->marker);
    reduction::PhaseMarker after_rest = rest->marker;
    after_rest.utime = rest->end_utime;
    after_rest.phase = reduction::Phase::kSettle;
    markers.push_back(after_rest);
    auto in_rest = [&](int64_t t) { return t >= rest->marker.utime && t < rest->end_utime; };
    for (const auto& s : rest->wrench.samples())
      if (in_rest(s.utime)) wrench.push_back(s);
    for (const auto& s : rest->rate.samples())
      if (in_rest(s.utime)) rate.push_back(s);
    for (const auto& s : rest->voltage.samples())
      if (in_rest(s.utime)) voltage.push_back(s);
    for (const auto& s : rest->current.samples())
      if (in_rest(s.utime)) current.push_back(s);
  }
  markers.push_back(measure.marker);
  reduction::PhaseMarker end = measure.marker;
  end.utime = measure.end_utime;
  end.phase = reduction::Phase::kDone;
  markers.push_back(end);
  // A sample that arrived after the window closed but belongs before its
  // start (a late sensor) is left to the reduction's time selection.
  auto append = [](auto* to, auto& from) {
    to->insert(to->end(), from.mutable_samples().begin(), from.mutable_samples().end());
  };
  append(&wrench, measure.wrench);
  append(&rate, measure.rate);
  append(&voltage, measure.voltage);
  append(&current, measure.current);
  SortByTime(&wrench);
  SortByTime(&rate);
  SortByTime(&voltage);
  SortByTime(&current);

  // Without a geometry the window is still reduced (with the default one)
  // for its speed and mean wrench; thrust and torque follow when it is known.
  const reduction::LoadCellGeometry g = geometry.value_or(reduction::LoadCellGeometry{});
  Result<reduction::Reduction> r =
      reduction::ReduceMeasureWindows(markers, wrench, rate, voltage, current, g);
  if (!r.ok() || r->points.empty()) {
    ++c.windows_failed;
    c.message = fmt::format("step {}: window not reduced: {}", measure.marker.step,
                            r.ok() ? "no point" : r.status().message());
    return;
  }
  const reduction::ReducedPoint& rp = r->points.back();
  if (!(rp.omega_rad_per_s.n > 0 && std::isfinite(rp.omega_rad_per_s.mean))) {
    ++c.windows_failed;
    c.message = fmt::format("step {}: no turntable samples in the window", measure.marker.step);
    return;
  }
  LivePoint p;
  p.step = rp.step;
  p.setpoint_rate_rad_per_s = rp.setpoint_rate_rad_per_s;
  p.start_utime = rp.start_utime;
  p.end_utime = rp.end_utime;
  p.omega_rad_per_s = rp.omega_rad_per_s;
  p.mean_wrench = rp.mean_wrench;
  if (geometry) {
    p.thrust_N = rp.thrust_N;
    p.torque_Nm = rp.torque_Nm;
    p.reduced_with = geometry;
  }
  if (c.points.size() >= max_points_) c.points.erase(c.points.begin());
  c.points.push_back(p);
  c.message.clear();
  Refit(&c);
}

void LiveEstimator::SetGeometry(const std::optional<reduction::LoadCellGeometry>& geometry) {
  auto same = [](const reduction::LoadCellGeometry& a, const reduction::LoadCellGeometry& b) {
    return a.thrust_axis == b.thrust_axis && a.thrust_sign == b.thrust_sign && a.arm_m == b.arm_m &&
           a.torque_sign == b.torque_sign;
  };
  if (geometry.has_value() == geometry_.has_value() && (!geometry || same(*geometry, *geometry_))) {
    return;
  }
  geometry_ = geometry;
  for (ConfigEstimate& c : configs_) {
    for (LivePoint& p : c.points) {
      if (geometry && p.reduced_with && same(*geometry, *p.reduced_with)) continue;
      // The means follow from the mean wrench; the SDs of another axis do not.
      p.thrust_N = {};
      p.torque_Nm = {};
      p.reduced_with.reset();
      if (geometry) {
        p.thrust_N.mean = ThrustOf(p.mean_wrench, *geometry);
        p.torque_Nm.mean = TorqueOf(p.mean_wrench, *geometry);
        p.thrust_N.n = p.torque_Nm.n = 1;
        p.thrust_N.sd = p.torque_Nm.sd = std::numeric_limits<double>::quiet_NaN();
      }
    }
    Refit(&c);
  }
}

void LiveEstimator::Refit(ConfigEstimate* c) const {
  c->fit.reset();
  if (!FitsThrustTorque(c->kind)) {
    c->message = fmt::format(
        "live C_T/C_Q is for wing and tare runs; a '{}' run is identified "
        "from its recording (samara reduce, samara sysid)",
        c->kind);
    return;
  }
  std::vector<sysid::ThrustTorquePoint> pts;
  for (const LivePoint& p : c->points) {
    if (p.thrust_N.n == 0) continue;
    pts.push_back({p.omega_rad_per_s.mean, p.thrust_N.mean, p.torque_Nm.mean});
  }
  if (pts.empty() && !c->points.empty()) {
    c->message = "rig geometry unknown: no rig file seen on SAMARA_SESSION or SAMARA_LOG_INFO";
    return;
  }
  if (pts.size() < 2) {
    c->message = "C_T and C_Q after the second completed window";
    return;
  }
  Result<sysid::ThrustTorqueFit> fit = sysid::FitThrustTorqueCoefficients(pts);
  if (!fit.ok()) {
    c->message = "not identified: " + fit.status().message();
    return;
  }
  const sysid::ThrustTorqueFit& f = *fit;
  if (!(std::isfinite(f.C_T.value) && std::isfinite(f.C_T.se) && std::isfinite(f.C_Q.value) &&
        std::isfinite(f.C_Q.se))) {
    c->message = "not identified: non-finite estimate";
    return;
  }
  c->fit = f;
  c->message.clear();
}

}  // namespace samara::dashboard
