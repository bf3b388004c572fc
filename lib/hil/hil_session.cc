#include "lib/hil/hil_session.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <utility>

namespace samara::hil {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Setpoints come from one plan through the markers' doubles: equal within
// rounding of the plan's decimal values.
bool Same(double a, double b) {
  if (std::isnan(a) || std::isnan(b)) return std::isnan(a) && std::isnan(b);
  return std::abs(a - b) <= 1e-9 * std::max({1.0, std::abs(a), std::abs(b)});
}

// Why a window cannot be a trial ("" when it can).
std::string WindowFailure(const reduction::MeasureWindow& w) {
  if (!w.unusable.empty()) return w.unusable;
  if (!w.cut_by.empty()) return "cut short: " + w.cut_by;
  if (!w.ended_by_marker && !w.limited_to_plan) return "the run ended inside the trial";
  if (!w.power_W.ok()) return "no power-sensor samples: a trial measures u·i";
  if (!w.wrench[reduction::kFz].ok())
    return "no load-cell samples: the flight condition needs F_z and τ_z";
  if (!w.complete) {
    return fmt::format("incomplete: {} of {} samples planned", w.samples, w.planned_samples);
  }
  return "";
}

reduction::MeanAndSd Scaled(reduction::MeanAndSd m, double k) {
  m.mean *= k;
  m.sd *= std::abs(k);
  return m;
}

double Mean(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return v.empty() ? kNaN : s / static_cast<double>(v.size());
}

double SampleSd(const std::vector<double>& v) {
  if (v.size() < 2) return kNaN;
  const double m = Mean(v);
  double s2 = 0.0;
  for (double x : v) s2 += (x - m) * (x - m);
  return std::sqrt(s2 / static_cast<double>(v.size() - 1));
}

nlohmann::json Num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }
nlohmann::json Mean(const reduction::MeanAndSd& m) {
  return m.ok() ? Num(m.mean) : nlohmann::json();
}

}  // namespace

bool HilSession::swept_rate() const {
  std::vector<double> rates;
  for (const SweepPoint& p : sweep) {
    if (Same(p.set_voltage_V, voltage_V) && std::none_of(rates.begin(), rates.end(), [&](double r) {
          return Same(r, p.set_rate_rad_per_s);
        }))
      rates.push_back(p.set_rate_rad_per_s);
  }
  return rates.size() >= 2;
}

bool HilSession::swept_voltage() const {
  std::vector<double> volts;
  for (const SweepPoint& p : sweep) {
    if (Same(p.set_rate_rad_per_s, revolving_rate_rad_per_s) &&
        std::none_of(volts.begin(), volts.end(),
                     [&](double u) { return Same(u, p.set_voltage_V); }))
      volts.push_back(p.set_voltage_V);
  }
  return volts.size() >= 2;
}

Result<HilSession> ReduceHilSession(const std::vector<HilRunInput>& runs,
                                    const campaign::HilSpec& spec) {
  if (runs.empty()) return InvalidArgumentError("a HIL session needs at least one hil run");
  if (!(spec.mass_kg > 0.0) || !(spec.gravity_m_per_s2 > 0.0))
    return InvalidArgumentError("a HIL session needs the robot's mass ([hil] mass_kg)");
  HilSession s;
  s.mass_kg = spec.mass_kg;
  s.weight_N = spec.weight_N();

  // Every window (and every planned step that never ran) is a trial.
  std::vector<Trial> all;
  for (size_t r = 0; r < runs.size(); ++r) {
    const HilRunInput& in = runs[r];
    if (in.windows == nullptr)
      return InvalidArgumentError(fmt::format("run {} ({}): no windows", r, in.config));
    for (const reduction::MeasureWindow& w : in.windows->windows) {
      Trial t;
      t.config = in.config;
      t.log = in.log;
      t.run = static_cast<int>(r);
      t.step = w.marker.step;
      t.set_rate_rad_per_s = w.marker.setpoint_rate_rad_per_s;
      t.set_voltage_V = w.marker.setpoint_voltage_V;
      t.planned_s = w.marker.planned_duration_s;
      t.failure = WindowFailure(w);
      t.ok = t.failure.empty();
      t.power_W = w.power_W;
      t.voltage_V = w.power_voltage_V;
      t.current_A = w.power_current_A;
      t.vertical_force_N = w.wrench[reduction::kFz];
      t.yaw_torque_Nm = Scaled(w.wrench[reduction::kTz], in.geometry.torque_sign);
      t.rate_rad_per_s = w.rate_rad_per_s;
      t.duration_s = w.duration_s();
      t.start_utime = w.start_utime;
      t.end_utime = w.end_utime;
      all.push_back(t);
    }
    if (in.planned != nullptr && !in.planned->steps.empty()) {
      for (int k : in.windows->missing_steps) {
        const campaign::PlanStep& ps = in.planned->steps[k % in.planned->steps.size()];
        Trial t;
        t.config = in.config;
        t.log = in.log;
        t.run = static_cast<int>(r);
        t.step = k;
        t.set_rate_rad_per_s = ps.rate_rad_per_s;
        t.set_voltage_V = ps.voltage_V.value_or(kNaN);
        t.planned_s = ps.measure_s;
        t.failure = "not run: the session ended before it";
        all.push_back(t);
      }
    }
  }
  std::stable_sort(all.begin(), all.end(), [](const Trial& a, const Trial& b) {
    return a.run != b.run ? a.run < b.run : a.step < b.step;
  });
  if (all.empty()) return NotFoundError("the hil runs hold no MEASURE window and no planned step");

  // The hover setpoint.
  s.revolving_rate_rad_per_s = spec.hover_rate_rad_per_s.value_or(all.front().set_rate_rad_per_s);
  s.voltage_V = spec.hover_voltage_V.value_or(all.front().set_voltage_V);
  for (Trial& t : all) {
    t.hover = Same(t.set_rate_rad_per_s, s.revolving_rate_rad_per_s) &&
              Same(t.set_voltage_V, s.voltage_V);
    (t.hover ? s.trials : s.sweep_trials).push_back(t);
  }
  if (s.trials.empty()) {
    return NotFoundError(fmt::format("no trial at the hover setpoint {} rad/s, {} V",
                                     s.revolving_rate_rad_per_s, s.voltage_V));
  }

  // Mean ± SD over the passed hover trials.
  std::vector<double> power, force, torque;
  for (const Trial& t : s.trials) {
    if (!t.ok) {
      ++s.failed_trials;
      s.notes.push_back(fmt::format("trial {} ({} step {}) failed, not averaged: {}",
                                    s.passed_trials + s.failed_trials, t.config, t.step,
                                    t.failure));
      continue;
    }
    ++s.passed_trials;
    power.push_back(t.power_W.mean);
    force.push_back(t.vertical_force_N.mean);
    torque.push_back(t.yaw_torque_Nm.mean);
  }
  s.power_W = Mean(power);
  s.power_sd_W = SampleSd(power);

  FlightCondition& f = s.flight;
  f.weight_N = s.weight_N;
  f.vertical_force_N = Mean(force);
  f.yaw_torque_Nm = Mean(torque);
  f.force_tolerance_fraction = spec.force_tolerance_fraction;
  f.force_tolerance_N = spec.force_tolerance_fraction * s.weight_N;
  f.yaw_torque_tolerance_Nm = spec.yaw_torque_tolerance_Nm;
  f.force_ok = std::abs(f.vertical_force_N - f.weight_N) <= f.force_tolerance_N;
  f.torque_ok = std::abs(f.yaw_torque_Nm) <= f.yaw_torque_tolerance_Nm;
  f.pass = s.passed_trials > 0 && f.force_ok && f.torque_ok;

  // One point per setpoint with a passed trial, hover included.
  std::vector<std::pair<std::pair<double, double>, std::vector<const Trial*>>> groups;
  for (const std::vector<Trial>* list : {&s.trials, &s.sweep_trials}) {
    for (const Trial& t : *list) {
      if (!t.ok) continue;
      auto it = std::find_if(groups.begin(), groups.end(), [&](const auto& g) {
        return Same(g.first.first, t.set_rate_rad_per_s) && Same(g.first.second, t.set_voltage_V);
      });
      if (it == groups.end()) {
        groups.push_back({{t.set_rate_rad_per_s, t.set_voltage_V}, {}});
        it = groups.end() - 1;
      }
      it->second.push_back(&t);
    }
  }
  for (const auto& [setpoint, trials] : groups) {
    SweepPoint p;
    p.set_rate_rad_per_s = setpoint.first;
    p.set_voltage_V = setpoint.second;
    p.hover = trials.front()->hover;
    p.trials = static_cast<int>(trials.size());
    std::vector<double> pw, fz, tz, rate;
    for (const Trial* t : trials) {
      pw.push_back(t->power_W.mean);
      fz.push_back(t->vertical_force_N.mean);
      tz.push_back(t->yaw_torque_Nm.mean);
      rate.push_back(t->rate_rad_per_s.ok() ? t->rate_rad_per_s.mean : t->set_rate_rad_per_s);
    }
    p.power_W = Mean(pw);
    p.power_sd_W = trials.size() >= 2 ? SampleSd(pw) : trials.front()->power_W.sd;
    p.vertical_force_N = Mean(fz);
    p.yaw_torque_Nm = Mean(tz);
    p.rate_rad_per_s = Mean(rate);
    s.sweep.push_back(p);
  }
  std::sort(s.sweep.begin(), s.sweep.end(), [](const SweepPoint& a, const SweepPoint& b) {
    if (!Same(a.set_voltage_V, b.set_voltage_V)) return a.set_voltage_V < b.set_voltage_V;
    return a.set_rate_rad_per_s < b.set_rate_rad_per_s;
  });
  return s;
}

nlohmann::json HilJson(const HilSession& s, const std::string& report) {
  auto trial = [](const Trial& t) {
    return nlohmann::json{{"power_W", Mean(t.power_W)},
                          {"power_sd_W", t.power_W.n >= 2 ? Num(t.power_W.sd) : nlohmann::json()},
                          {"voltage_V", Mean(t.voltage_V)},
                          {"current_A", Mean(t.current_A)},
                          {"duration_s", Num(t.duration_s)},
                          {"vertical_force_N", Mean(t.vertical_force_N)},
                          {"yaw_torque_Nm", Mean(t.yaw_torque_Nm)},
                          {"ok", t.ok},
                          {"failure", t.failure},
                          {"config", t.config},
                          {"step", t.step},
                          {"rate_rad_per_s", Mean(t.rate_rad_per_s)},
                          {"set_rate_rad_per_s", Num(t.set_rate_rad_per_s)},
                          {"set_voltage_V", Num(t.set_voltage_V)},
                          {"samples", t.power_W.n}};
  };
  nlohmann::json trials = nlohmann::json::array(), sweep = nlohmann::json::array(),
                 sweep_trials = nlohmann::json::array();
  for (const Trial& t : s.trials) trials.push_back(trial(t));
  for (const Trial& t : s.sweep_trials) sweep_trials.push_back(trial(t));
  for (const SweepPoint& p : s.sweep) {
    sweep.push_back({{"set_rate_rad_per_s", Num(p.set_rate_rad_per_s)},
                     {"set_voltage_V", Num(p.set_voltage_V)},
                     {"rate_rad_per_s", Num(p.rate_rad_per_s)},
                     {"hover", p.hover},
                     {"trials", p.trials},
                     {"power_W", Num(p.power_W)},
                     {"power_sd_W", Num(p.power_sd_W)},
                     {"vertical_force_N", Num(p.vertical_force_N)},
                     {"yaw_torque_Nm", Num(p.yaw_torque_Nm)}});
  }
  const FlightCondition& f = s.flight;
  nlohmann::json j{{"revolving_rate_rad_per_s", Num(s.revolving_rate_rad_per_s)},
                   {"voltage_V", Num(s.voltage_V)},
                   {"mass_kg", Num(s.mass_kg)},
                   {"weight_N", Num(s.weight_N)},
                   {"trials", trials},
                   {"trials_passed", s.passed_trials},
                   {"trials_failed", s.failed_trials},
                   {"power_W", Num(s.power_W)},
                   {"power_sd_W", Num(s.power_sd_W)},
                   {"flight_condition",
                    {{"pass", f.pass},
                     {"vertical_force_N", Num(f.vertical_force_N)},
                     {"weight_N", Num(f.weight_N)},
                     {"yaw_torque_Nm", Num(f.yaw_torque_Nm)},
                     {"force_tolerance_fraction", Num(f.force_tolerance_fraction)},
                     {"force_tolerance_N", Num(f.force_tolerance_N)},
                     {"yaw_torque_tolerance_Nm", Num(f.yaw_torque_tolerance_Nm)},
                     {"force_ok", f.force_ok},
                     {"torque_ok", f.torque_ok}}},
                   {"sweep", sweep},
                   {"sweep_trials", sweep_trials},
                   {"notes", s.notes}};
  if (!report.empty()) j["report"] = report;
  return j;
}

std::string TrialLines(const HilSession& s) {
  std::string out;
  for (size_t i = 0; i < s.trials.size(); ++i) {
    const Trial& t = s.trials[i];
    out += fmt::format("  trial {} ({} step {}): ", i + 1, t.config, t.step);
    if (!t.ok) {
      out += "FAILED, not averaged: " + t.failure + "\n";
      continue;
    }
    out += fmt::format(
        "{:.4f} ± {:.4f} W, {:.4f} V, {:.4f} A, {:.1f} s, F_z {:.4f} N, tau_z {:.5f} N m\n",
        t.power_W.mean, t.power_W.sd, t.voltage_V.mean, t.current_A.mean, t.duration_s,
        t.vertical_force_N.mean, t.yaw_torque_Nm.mean);
  }
  for (const SweepPoint& p : s.sweep) {
    if (p.hover) continue;
    out += fmt::format("  sweep {:g} rad/s, {:g} V: {:.4f} ± {:.4f} W ({} trial{})\n",
                       p.set_rate_rad_per_s, p.set_voltage_V, p.power_W, p.power_sd_W, p.trials,
                       p.trials == 1 ? "" : "s");
  }
  for (const Trial& t : s.sweep_trials) {
    if (!t.ok)
      out += fmt::format("  sweep {:g} rad/s, {:g} V ({} step {}): FAILED: {}\n",
                         t.set_rate_rad_per_s, t.set_voltage_V, t.config, t.step, t.failure);
  }
  return out;
}

std::string FlightConditionLine(const HilSession& s) {
  const FlightCondition& f = s.flight;
  std::string power;
  if (s.passed_trials == 0) {
    power = "no trial passed";
  } else if (s.passed_trials == 1) {
    power = fmt::format("power {:.3f} W from 1 trial (no SD)", s.power_W);
  } else {
    power = fmt::format("power {:.3f} ± {:.3f} W over {} trials", s.power_W, s.power_sd_W,
                        s.passed_trials);
  }
  if (s.failed_trials > 0) power += fmt::format(", {} failed", s.failed_trials);
  if (s.passed_trials == 0)
    return fmt::format("flight condition: FAIL — {} at {} rad/s, {} V", power,
                       s.revolving_rate_rad_per_s, s.voltage_V);
  return fmt::format(
      "flight condition: {} — F_z {:.4f} N vs weight {:.4f} N (±{:g} %: ±{:.4f} N){}, τ_z {:.5f} "
      "N·m (±{:.5f} N·m){}; {} at {:g} rad/s, {:g} V",
      f.pass ? "PASS" : "FAIL", f.vertical_force_N, f.weight_N, 100.0 * f.force_tolerance_fraction,
      f.force_tolerance_N, f.force_ok ? "" : " out of tolerance", f.yaw_torque_Nm,
      f.yaw_torque_tolerance_Nm, f.torque_ok ? "" : " out of tolerance", power,
      s.revolving_rate_rad_per_s, s.voltage_V);
}

}  // namespace samara::hil
