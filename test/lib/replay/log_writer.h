// Writes plain series (test/lib/reduction/synthetic_run.h) into an LCM
// event log with lcm-gen's own encoders, as `samara log` records a drive:
// session_info_t at the start, with every marker and once a second; the
// samples stamped on arrival a little after they were taken; channels
// interleaved by arrival. Two sources are written by merging their events.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include "lcmtypes/channels.h"
#include "lib/logio/event_log.h"
#include "lib/reduction/samples.h"
#include "samara/force_torque_t.hpp"
#include "samara/log_info_t.hpp"
#include "samara/power_t.hpp"
#include "samara/run_marker_t.hpp"
#include "samara/session_info_t.hpp"
#include "samara/supply_state_t.hpp"
#include "samara/tachometer_t.hpp"
#include "samara/turntable_state_t.hpp"

namespace samara::replay::testing {

struct Event {
  int64_t t = 0;  // log timestamp (arrival), µs
  std::string channel;
  std::vector<uint8_t> data;
};

template <typename Msg>
Event Encoded(int64_t t, const char* channel, const Msg& m) {
  Event e{t, channel, std::vector<uint8_t>(static_cast<size_t>(m.getEncodedSize()))};
  m.encode(e.data.data(), 0, static_cast<int>(e.data.size()));
  return e;
}

inline samara::session_info_t Session(int64_t id, const std::string& rig_name,
                                      const std::string& rig_toml,
                                      const std::string& host = "bench1", int32_t pid = 4242) {
  samara::session_info_t s;
  s.utime = 0;
  s.session_id = id;
  s.software_version = "samara-bench test";
  s.hostname = host;
  s.pid = pid;
  s.command = "drive";
  s.rig_name = rig_name;
  s.rig_file_name = rig_name + ".toml";
  s.rig_file_toml = rig_toml;
  s.plan_file_name = "";
  s.plan_toml = "";
  return s;
}

inline samara::run_marker_t MarkerMsg(const reduction::PhaseMarker& p) {
  samara::run_marker_t m;
  m.utime = p.utime;
  m.receive_utime = p.utime;
  m.step = p.step;
  m.kind = p.kind;
  m.config = p.config;
  m.wing = p.wing;
  m.beta_deg = p.beta_deg;
  m.setpoint_rate_rad_per_s = p.setpoint_rate_rad_per_s;
  m.setpoint_voltage_V = p.setpoint_voltage_V;
  m.phase = static_cast<int8_t>(p.phase);
  m.session_id = p.session_id;
  m.planned_duration_s = p.planned_duration_s;
  m.planned_steps = p.planned_steps;
  return m;
}

struct Options {
  const samara::session_info_t* session =
      nullptr;  // announced at the start, with markers, each second
  int64_t arrival_delay_us = 300;
};

// The events of one source, in arrival order.
inline std::vector<Event> EventsOf(const reduction::RunSeries& s, const Options& o = {}) {
  std::vector<Event> ev;
  const int64_t d = o.arrival_delay_us;
  int64_t first = s.markers.empty() ? 0 : s.markers.front().utime;
  int64_t last = first;
  for (const auto& m : s.markers) {
    ev.push_back(Encoded(m.utime, channels::kRunMarker, MarkerMsg(m)));
    last = std::max(last, m.utime);
  }
  for (const auto& w : s.wrench) {
    samara::force_torque_t m{};
    m.utime = w.utime;
    m.receive_utime = w.utime + d;
    m.sequence = static_cast<int32_t>(static_cast<uint32_t>(w.sequence));
    m.ft_sequence = m.sequence;
    m.status = 0;
    for (int a = 0; a < 3; ++a) {
      m.force[a] = w.wrench[a];
      m.torque[a] = w.wrench[3 + a];
    }
    m.num_gauges = 0;
    ev.push_back(Encoded(w.utime + d, channels::kForceTorque, m));
    last = std::max(last, w.utime);
  }
  for (const auto& r : s.rate) {
    samara::turntable_state_t m{};
    m.utime = r.utime;
    m.receive_utime = r.utime + d;
    m.angle_rad = 0.0;
    m.rate_rad_per_s = r.rate_rad_per_s;
    m.commanded_rate_rad_per_s = r.commanded_rad_per_s;
    m.fault_flags = 0;
    ev.push_back(Encoded(r.utime + d, channels::kTurntableState, m));
  }
  for (const auto& p : s.power) {
    samara::power_t m{};
    m.utime = p.utime;
    m.receive_utime = p.utime + d;
    m.sequence = static_cast<int32_t>(p.sequence);
    m.voltage_V = p.voltage_V;
    m.current_A = p.current_A;
    ev.push_back(Encoded(p.utime + d, channels::kPower, m));
  }
  for (const auto& p : s.supply) {
    samara::supply_state_t m{};
    m.utime = p.utime;
    m.receive_utime = p.utime + d;
    m.channel = static_cast<int8_t>(p.channel);
    m.set_voltage_V = p.voltage_V;
    m.set_current_A = 3.0;
    m.measured_voltage_V = p.voltage_V;
    m.measured_current_A = p.current_A;
    m.output_on = p.output_on;
    ev.push_back(Encoded(p.utime + d, channels::kSupplyState, m));
  }
  for (const auto& p : s.tach) {
    samara::tachometer_t m{};
    m.utime = p.utime;
    m.receive_utime = p.utime + d;
    m.omega_rad_per_s = p.value;
    ev.push_back(Encoded(p.utime + d, channels::kTachometer, m));
  }
  if (o.session != nullptr) {
    samara::session_info_t info = *o.session;
    auto announce = [&](int64_t t) {
      info.utime = t;
      ev.push_back(Encoded(t, channels::kSession, info));
    };
    announce(first - 1);
    for (const auto& m : s.markers) announce(m.utime);
    for (int64_t t = first + 1'000'000; t < last; t += 1'000'000) announce(t);
  }
  std::stable_sort(ev.begin(), ev.end(), [](const Event& a, const Event& b) { return a.t < b.t; });
  return ev;
}

inline std::vector<Event> Merge(std::vector<Event> a, const std::vector<Event>& b) {
  a.insert(a.end(), b.begin(), b.end());
  std::stable_sort(a.begin(), a.end(), [](const Event& x, const Event& y) { return x.t < y.t; });
  return a;
}

inline void WriteLog(const std::string& path, const std::vector<Event>& events,
                     const samara::log_info_t* log_info = nullptr) {
  auto w = logio::EventLogWriter::Create(path, true);
  ASSERT_TRUE(w.ok()) << w.status().ToString();
  if (log_info != nullptr) {
    Event e = Encoded(events.empty() ? 0 : events.front().t, channels::kLogInfo, *log_info);
    ASSERT_TRUE((*w)->Write(e.channel, e.t, e.data.data(), e.data.size()).ok());
  }
  for (const Event& e : events)
    ASSERT_TRUE((*w)->Write(e.channel, e.t, e.data.data(), e.data.size()).ok());
  ASSERT_TRUE((*w)->Close().ok());
}

inline samara::log_info_t LogInfo(const std::string& rig_name, const std::string& rig_toml) {
  samara::log_info_t i;
  i.utime = 0;
  i.software_version = "samara-bench test";
  i.hostname = "logger1";
  i.lcm_url = "udpm://239.255.76.67:7667?ttl=0";
  i.channel_regex = ".*";
  i.rig_file_name = rig_name;
  i.rig_file_toml = rig_toml;
  return i;
}

// A rig file as the simulated bench's: geometry and rates a reduction reads.
inline std::string SimRig(const std::string& name, const std::string& payload = "wing",
                          double ft_Hz = 200.0) {
  return "[rig]\nname = \"" + name +
         "\"\n[devices.load_cell]\nkind = \"force_torque\"\nuri = \"sim://\"\nrate_Hz = " +
         std::to_string(ft_Hz) +
         "\n[devices.turntable]\nkind = \"turntable\"\nuri = \"sim://\"\npublish_rate_Hz = "
         "50\n[sim]\npayload = \"" +
         payload +
         "\"\n[sim.load_cell]\narm_m = 0.150\nthrust_axis = \"Tx\"\n[sim.propeller]\nr_m = 0.247\n";
}

}  // namespace samara::replay::testing
