// A schedule run on paper: the markers a drive publishes (REST −1, SETTLE
// and MEASURE per step, spin-down, REST N, DONE N) and every stream the
// bench records, made from formulas with seeded Gaussian noise, a load-cell
// bias that drifts linearly and optional faults (a cut, gaps, spikes), so a
// test knows every mean, count and drift the reductions must recover.
#pragma once

#include <cmath>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "lib/reduction/samples.h"

namespace samara::reduction::testing {

inline constexpr int64_t kSecond = 1'000'000;
inline constexpr int64_t kT0 = 1'700'000'000'000'000;  // µs, an arbitrary epoch
inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct Step {
  double rate_rad_per_s = 0.0;
  double voltage_V = kNaN;  // NaN: supply off
};

// What the instruments read at steady state for a step.
struct Truth {
  Wrench wrench{};         // bias-free load-cell reading
  double voltage_V = 0.0;  // power sensor / supply
  double current_A = 0.0;
  double rotor_rad_per_s = 0.0;  // tachometer
};

struct Spec {
  std::string kind = "wing";
  std::string config = "w1_b30";
  std::string wing = "w1";
  double beta_deg = 30.0;
  std::vector<Step> steps;
  int repeats = 1;
  double rest_s = 1.0, end_rest_s = 1.0, settle_s = 1.0, measure_s = 2.0;
  double ft_Hz = 200.0, rate_Hz = 50.0, power_Hz = 30.0, supply_Hz = 5.0, tach_Hz = 2.0;
  bool with_power = false, with_supply = false, with_tach = false;
  // Load-cell bias: its value at the start of the run and drift per s.
  Wrench bias0{}, bias_drift_per_s{};
  double force_noise_N = 0.0, torque_noise_Nm = 0.0, rate_noise = 0.0, power_noise = 0.0,
         tach_noise = 0.0;
  // Turntable first-order time constant after a setpoint change (0: a step).
  double rate_tau_s = 0.0;
  std::function<Truth(const Step&)> truth;
  uint64_t seed = 7;
  double cut_at_s = std::numeric_limits<double>::infinity();  // nothing after this (a logger cut)
  // A stop (Ctrl-C of the drive): no marker after it, the turntable
  // commanded to 0 and the supply off, the streams going on for stop_tail_s.
  double stop_at_s = std::numeric_limits<double>::infinity();
  double stop_tail_s = 3.0;
  int64_t session_id = 0;
  bool planned = true;  // markers carry planned durations and the step count
};

struct Made {
  RunSeries series;
  // Markers' times, seconds from the start: where each step's MEASURE is.
  std::vector<double> measure_start_s;
};

inline Made MakeRun(const Spec& spec) {
  Made out;
  RunSeries& run = out.series;
  std::mt19937_64 rng(spec.seed);
  std::normal_distribution<double> unit(0.0, 1.0);
  const int n_steps = static_cast<int>(spec.steps.size()) * spec.repeats;

  struct Phase_ {
    Phase phase;
    int step;
    Step setpoint;
    double start_s, duration_s;
  };
  std::vector<Phase_> phases;
  double t = 0.0;
  phases.push_back({Phase::kRest, -1, {}, t, spec.rest_s});
  t += spec.rest_s;
  for (int k = 0; k < n_steps; ++k) {
    const Step& s = spec.steps[k % spec.steps.size()];
    phases.push_back({Phase::kSettle, k, s, t, spec.settle_s});
    t += spec.settle_s;
    phases.push_back({Phase::kMeasure, k, s, t, spec.measure_s});
    out.measure_start_s.push_back(t);
    t += spec.measure_s;
  }
  phases.push_back({Phase::kRest, n_steps, {}, t, spec.end_rest_s});
  t += spec.end_rest_s;
  phases.push_back({Phase::kDone, n_steps, {}, t, 0.0});
  const double end_s = std::min({t, spec.cut_at_s, spec.stop_at_s + spec.stop_tail_s});

  for (const Phase_& p : phases) {
    if (p.start_s > spec.cut_at_s || p.start_s > spec.stop_at_s) break;
    PhaseMarker m;
    m.utime = kT0 + static_cast<int64_t>(std::llround(p.start_s * kSecond));
    m.step = p.step;
    m.kind = spec.kind;
    m.config = spec.config;
    m.wing = spec.wing;
    m.beta_deg = spec.beta_deg;
    m.setpoint_rate_rad_per_s = p.setpoint.rate_rad_per_s;
    m.setpoint_voltage_V = p.setpoint.voltage_V;
    m.phase = p.phase;
    m.session_id = spec.session_id;
    if (spec.planned) {
      m.planned_duration_s = p.duration_s;
      m.planned_steps = n_steps;
    }
    run.markers.push_back(m);
  }

  // The setpoint in force at time t, and when it began.
  auto at = [&](double ts, double* since) -> Step {
    Step s{};
    *since = 0.0;
    if (ts >= spec.stop_at_s) {
      *since = spec.stop_at_s;
      return s;
    }
    for (const Phase_& p : phases) {
      if (p.start_s > ts) break;
      if (p.phase == Phase::kSettle || p.phase == Phase::kMeasure) {
        if (p.phase == Phase::kSettle) *since = p.start_s;
        s = p.setpoint;
      } else {
        if (s.rate_rad_per_s != 0.0 || std::isfinite(s.voltage_V)) *since = p.start_s;
        s = Step{};
      }
    }
    return s;
  };
  double last_rate_target = 0.0, rate_from = 0.0, rate_change_s = 0.0;
  auto rate_at = [&](double ts) {
    double since;
    const Step s = at(ts, &since);
    if (s.rate_rad_per_s != last_rate_target) {
      rate_from = last_rate_target;
      last_rate_target = s.rate_rad_per_s;
      rate_change_s = since;
    }
    if (spec.rate_tau_s <= 0.0) return s.rate_rad_per_s;
    return s.rate_rad_per_s +
           (rate_from - s.rate_rad_per_s) * std::exp(-(ts - rate_change_s) / spec.rate_tau_s);
  };
  auto steady = [&](double ts) {
    double since;
    const Step s = at(ts, &since);
    if (s.rate_rad_per_s == 0.0 && !std::isfinite(s.voltage_V)) return Truth{};
    return spec.truth ? spec.truth(s) : Truth{};
  };

  // F/T: the load follows the speed through the truth at the speed's
  // current fraction (a rate transient carries into the load).
  for (int64_t i = 0;; ++i) {
    const double ts = i / spec.ft_Hz;
    if (ts >= end_s) break;
    Truth tr = steady(ts);
    double since;
    const Step s = at(ts, &since);
    const double w = rate_at(ts);
    const double fraction =
        s.rate_rad_per_s != 0.0 ? (w * w) / (s.rate_rad_per_s * s.rate_rad_per_s) : 1.0;
    WrenchSample ws;
    ws.utime = kT0 + static_cast<int64_t>(std::llround(ts * kSecond));
    ws.sequence = i;
    for (int a = 0; a < 6; ++a) {
      const double noise = a < 3 ? spec.force_noise_N : spec.torque_noise_Nm;
      ws.wrench[a] = tr.wrench[a] * fraction + spec.bias0[a] + spec.bias_drift_per_s[a] * ts +
                     noise * unit(rng);
    }
    run.wrench.push_back(ws);
  }
  last_rate_target = 0.0;
  for (int64_t i = 0;; ++i) {
    const double ts = i / spec.rate_Hz;
    if (ts >= end_s) break;
    double since;
    const double commanded = at(ts, &since).rate_rad_per_s;
    run.rate.push_back({kT0 + static_cast<int64_t>(std::llround(ts * kSecond)),
                        rate_at(ts) + spec.rate_noise * unit(rng), commanded});
  }
  auto stream = [&](double hz, auto emit) {
    for (int64_t i = 0;; ++i) {
      const double ts = i / hz;
      if (ts >= end_s) break;
      emit(i, kT0 + static_cast<int64_t>(std::llround(ts * kSecond)), steady(ts));
    }
  };
  if (spec.with_power) {
    stream(spec.power_Hz, [&](int64_t i, int64_t u, const Truth& tr) {
      run.power.push_back({u, tr.voltage_V + spec.power_noise * unit(rng),
                           tr.current_A + spec.power_noise * unit(rng), i});
    });
  }
  if (spec.with_supply) {
    stream(spec.supply_Hz, [&](int64_t, int64_t u, const Truth& tr) {
      run.supply.push_back({u, 1, tr.voltage_V, tr.current_A, tr.voltage_V > 0.0});
      run.supply.push_back({u, 2, 0.0, 0.0, false});
    });
  }
  if (spec.with_tach) {
    stream(spec.tach_Hz, [&](int64_t, int64_t u, const Truth& tr) {
      run.tach.push_back({u, tr.rotor_rad_per_s + spec.tach_noise * unit(rng)});
    });
  }
  return out;
}

}  // namespace samara::reduction::testing
