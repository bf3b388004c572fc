// A synthetic wing run as LCM messages, for the dashboard's tests: rest,
// then per step settle and measure at a turntable rate, the load cell
// reading T = C_T Ω², Q = C_Q Ω² through the sim_wing rig's geometry
// (thrust as Tx over a 0.150 m arm) with seeded noise.
#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "lib/dashboard/dashboard_state.h"
#include "lib/reduction/window_reduction.h"
#include "samara/force_torque_t.hpp"
#include "samara/run_marker_t.hpp"
#include "samara/turntable_state_t.hpp"

namespace samara::dashboard::testing {

inline constexpr int64_t kT0 = 1'700'000'000'000'000;  // µs
inline constexpr double kTrueCT = 2.0e-5, kTrueCQ = 1.0e-6, kArm = 0.150;

struct SyntheticRun {
  std::vector<double> omegas = {10.0, 20.0, 30.0};
  double rest_s = 2.0, settle_s = 1.0, measure_s = 2.0;
  double ft_hz = 1000, tt_hz = 100;
  double force_noise_N = 0.0025, torque_noise_Nm = 1e-4;
  uint64_t seed = 7;

  // One message of the run, in time order.
  struct Event {
    int64_t utime;
    enum Kind { kMarker, kFt, kTt } kind;
    samara::run_marker_t marker;
    samara::force_torque_t ft;
    samara::turntable_state_t tt;
  };

  int64_t EndUtime() const {
    return kT0 + static_cast<int64_t>((rest_s + omegas.size() * (settle_s + measure_s)) * 1e6);
  }

  std::vector<Event> Events() const {
    std::vector<Event> ev;
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> n01(0.0, 1.0);
    auto marker = [&](int64_t t, int step, int phase, double rate, double planned_s) {
      Event e{};
      e.utime = t;
      e.kind = Event::kMarker;
      e.marker.utime = e.marker.receive_utime = t;
      e.marker.step = step;
      e.marker.kind = "wing";
      e.marker.config = "w3_b20";
      e.marker.wing = "w3";
      e.marker.beta_deg = 20.0;
      e.marker.setpoint_rate_rad_per_s = rate;
      e.marker.setpoint_voltage_V = std::nan("");
      e.marker.phase = static_cast<int8_t>(phase);
      e.marker.session_id = 42;
      e.marker.planned_duration_s = planned_s;
      e.marker.planned_steps = static_cast<int32_t>(omegas.size());
      ev.push_back(e);
    };
    // The rate the turntable holds at time t (steps are instantaneous here:
    // the settle phase absorbs nothing, which the reduction does not mind).
    std::vector<std::pair<int64_t, double>> rate_from;
    int64_t t = kT0;
    marker(t, 0, samara::run_marker_t::PHASE_REST, 0.0, rest_s);
    rate_from.emplace_back(t, 0.0);
    t += static_cast<int64_t>(rest_s * 1e6);
    for (size_t k = 0; k < omegas.size(); ++k) {
      marker(t, static_cast<int>(k), samara::run_marker_t::PHASE_SETTLE, omegas[k], settle_s);
      rate_from.emplace_back(t, omegas[k]);
      t += static_cast<int64_t>(settle_s * 1e6);
      marker(t, static_cast<int>(k), samara::run_marker_t::PHASE_MEASURE, omegas[k], measure_s);
      t += static_cast<int64_t>(measure_s * 1e6);
    }
    marker(t, static_cast<int>(omegas.size()) - 1, samara::run_marker_t::PHASE_DONE, 0.0, 0.0);
    auto rate_at = [&](int64_t when) {
      double r = 0.0;
      for (const auto& [from, rate] : rate_from) {
        if (when >= from) r = rate;
      }
      return r;
    };
    int32_t seq = 0;
    for (int64_t u = kT0; u < t; u += static_cast<int64_t>(1e6 / ft_hz)) {
      const double w = rate_at(u);
      Event e{};
      e.utime = u;
      e.kind = Event::kFt;
      e.ft.utime = e.ft.receive_utime = u;
      e.ft.sequence = seq++;
      e.ft.num_gauges = 0;
      for (int a = 0; a < 3; ++a) e.ft.force[a] = force_noise_N * n01(rng);
      e.ft.torque[0] = kTrueCT * w * w * kArm + torque_noise_Nm * n01(rng);
      e.ft.torque[1] = torque_noise_Nm * n01(rng);
      e.ft.torque[2] = kTrueCQ * w * w + torque_noise_Nm * n01(rng);
      ev.push_back(e);
    }
    for (int64_t u = kT0; u < t; u += static_cast<int64_t>(1e6 / tt_hz)) {
      Event e{};
      e.utime = u;
      e.kind = Event::kTt;
      e.tt.utime = e.tt.receive_utime = u;
      e.tt.rate_rad_per_s = rate_at(u) + 0.002 * n01(rng);
      e.tt.commanded_rate_rad_per_s = rate_at(u);
      ev.push_back(e);
    }
    std::stable_sort(ev.begin(), ev.end(), [](const Event& a, const Event& b) {
      return a.utime < b.utime || (a.utime == b.utime && a.kind < b.kind);
    });
    return ev;
  }
};

// Feeds one event, received at its own time.
inline void Feed(DashboardState& s, const SyntheticRun::Event& e) {
  switch (e.kind) {
    case SyntheticRun::Event::kMarker:
      s.OnMessage("SAMARA_RUN_MARKER", e.marker, e.utime);
      break;
    case SyntheticRun::Event::kFt:
      s.OnMessage("SAMARA_FT", e.ft, e.utime);
      break;
    case SyntheticRun::Event::kTt:
      s.OnMessage("SAMARA_TURNTABLE_STATE", e.tt, e.utime);
      break;
  }
}

}  // namespace samara::dashboard::testing
