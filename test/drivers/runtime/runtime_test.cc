// The runtime end to end on the simulated bench, in-process over memq://
// and over host-only multicast: what it publishes, the schedule, the
// watchdog, stale and bad commands, and a sensor that stops answering.
#include <unistd.h>

#include <sys/stat.h>

#include <atomic>
#include <climits>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "drivers/runtime/backend_registry.h"
#include "drivers/runtime/experiment.h"
#include "drivers/runtime/rig_file.h"
#include "drivers/runtime/runtime.h"
#include "lcmtypes/channels.h"
#include "lib/bus/command_auth.h"
#include "lib/bus/lcm_bus.h"
#include "samara/device_status_t.hpp"
#include "samara/force_torque_t.hpp"
#include "samara/logger_status_t.hpp"
#include "samara/power_t.hpp"
#include "samara/run_marker_t.hpp"
#include "samara/session_info_t.hpp"
#include "samara/supply_command_t.hpp"
#include "samara/supply_state_t.hpp"
#include "samara/tachometer_t.hpp"
#include "samara/turntable_command_t.hpp"
#include "samara/turntable_state_t.hpp"

namespace samara::runtime {
namespace {

// A sim rig running as fast as possible; `extra` is appended (devices'
// extra keys go through `ft_extra`).
std::string RigText(const std::string& payload, const std::string& ft_extra, const std::string& extra) {
  std::string t = R"([rig]
name = "test"
[limits]
max_turntable_rate_rad_per_s = 40.0
max_turntable_accel_rad_per_s2 = 10.0
max_supply_voltage_V = 3.0
max_supply_current_A = 3.2
command_timeout_s = 0.5
[devices.load_cell]
kind = "force_torque"
uri = "sim://"
rate_Hz = 1000
sensor_timeout_s = 0.5
)" + ft_extra + R"(
[devices.turntable]
kind = "turntable"
uri = "sim://"
publish_rate_Hz = 50
[devices.supply]
kind = "supply"
uri = "sim://"
publish_rate_Hz = 10
[devices.power]
kind = "power"
uri = "sim://"
[devices.tach]
kind = "tachometer"
uri = "sim://"
[sim]
payload = ")" + payload + R"("
time_scale = 0
seed = 99
[sim.wing]
r_m = [0.03, 0.15, 0.30]
chord_m = [0.05, 0.085, 0.04]
beta_deg = 20
)" + extra;
  return t;
}

// Records every channel; `on_turntable` runs in the handler (on the
// runtime's thread) and may publish commands or request the stop.
template <typename T>
struct MsgOf;
template <typename C, typename M>
struct MsgOf<void (C::*)(const lcm::ReceiveBuffer*, const std::string&, const M*)> {
  using type = M;
};

struct Recorder {
  // Member handlers through subscribeFunction: LCM's member-method
  // subscribe() trips UBSan in lcm-cpp-impl.hpp under the sanitizer build.
  template <auto Method>
  static void Thunk(const lcm::ReceiveBuffer* rb, const std::string& ch,
                    const typename MsgOf<decltype(Method)>::type* m, Recorder* self) {
    (self->*Method)(rb, ch, m);
  }
  std::vector<samara::force_torque_t> ft;
  std::vector<samara::turntable_state_t> turntable;
  std::vector<samara::supply_state_t> supply;
  std::vector<samara::power_t> power;
  std::vector<samara::tachometer_t> tach;
  std::vector<samara::run_marker_t> markers;
  std::vector<samara::device_status_t> status;
  std::vector<samara::session_info_t> sessions;
  std::vector<std::string> order;  // SESSION / RUN_MARKER, as they arrived
  std::function<void(const samara::turntable_state_t&)> on_turntable;

  void Ft(const lcm::ReceiveBuffer*, const std::string&, const samara::force_torque_t* m) { ft.push_back(*m); }
  void Tt(const lcm::ReceiveBuffer*, const std::string&, const samara::turntable_state_t* m) {
    turntable.push_back(*m);
    if (on_turntable) on_turntable(*m);
  }
  void Sup(const lcm::ReceiveBuffer*, const std::string&, const samara::supply_state_t* m) { supply.push_back(*m); }
  void Pow(const lcm::ReceiveBuffer*, const std::string&, const samara::power_t* m) { power.push_back(*m); }
  void Tach(const lcm::ReceiveBuffer*, const std::string&, const samara::tachometer_t* m) { tach.push_back(*m); }
  void Mark(const lcm::ReceiveBuffer*, const std::string& ch, const samara::run_marker_t* m) {
    markers.push_back(*m);
    order.push_back(ch);
  }
  void Sess(const lcm::ReceiveBuffer*, const std::string& ch, const samara::session_info_t* m) {
    sessions.push_back(*m);
    order.push_back(ch);
  }
  void Stat(const lcm::ReceiveBuffer*, const std::string&, const samara::device_status_t* m) { status.push_back(*m); }

  void Attach(lcm::LCM& lcm) {
    lcm.subscribeFunction(channels::kForceTorque, &Thunk<&Recorder::Ft>, this)->setQueueCapacity(100000);
    lcm.subscribeFunction(channels::kTurntableState, &Thunk<&Recorder::Tt>, this)->setQueueCapacity(10000);
    lcm.subscribeFunction(channels::kSupplyState, &Thunk<&Recorder::Sup>, this)->setQueueCapacity(10000);
    lcm.subscribeFunction(channels::kPower, &Thunk<&Recorder::Pow>, this)->setQueueCapacity(10000);
    lcm.subscribeFunction(channels::kTachometer, &Thunk<&Recorder::Tach>, this)->setQueueCapacity(10000);
    lcm.subscribeFunction(channels::kRunMarker, &Thunk<&Recorder::Mark>, this)->setQueueCapacity(10000);
    lcm.subscribeFunction(channels::kDeviceStatus, &Thunk<&Recorder::Stat>, this)->setQueueCapacity(10000);
    lcm.subscribeFunction(channels::kSession, &Thunk<&Recorder::Sess>, this)->setQueueCapacity(10000);
  }
};

struct RunResult {
  RuntimeSummary summary;
  Status status;
};

RunResult RunRig(bus::LcmBus& bus, const std::string& text, RuntimeOptions options, const std::atomic<bool>* stop,
                 const std::atomic<int>* stop_signal = nullptr) {
  Result<RigFile> rig = ParseRigFile(text, "test.toml");
  EXPECT_TRUE(rig.ok()) << rig.status().ToString();
  if (!rig.ok()) return {{}, rig.status()};
  auto rt = Runtime::Create(std::move(*rig), BackendRegistry::Default(), &bus, options);
  EXPECT_TRUE(rt.ok()) << rt.status().ToString();
  if (!rt.ok()) return {{}, rt.status()};
  Status s = (*rt)->Run(stop, stop_signal);
  // Deliver what is still queued to the recorder.
  while (true) {
    auto n = bus.HandleFor(0);
    if (!n.ok() || *n == 0) break;
  }
  return {(*rt)->summary(), s};
}

// An external controller with the rig's key: a key file of its own, the
// rig-file [control] table naming it, and commands signed for the session
// the rig announced (the recorder's last session_info_t).
struct SignedCommander {
  explicit SignedCommander(const std::string& tag)
      : path((std::filesystem::temp_directory_path() /
              ("samara_runtime_key_" + std::to_string(::getpid()) + "_" + tag))
                 .string()),
        key(bus::CommandKey::Generate()) {
    std::ofstream(path) << key.Hex() << "\n";
    ::chmod(path.c_str(), 0600);
  }
  ~SignedCommander() { std::filesystem::remove(path); }
  std::string Control() const { return "\n[control]\nexternal = true\nkey_file = \"" + path + "\"\n"; }
  samara::turntable_command_t Turntable(int64_t session, double rate, int64_t utime) {
    samara::turntable_command_t c{};
    c.utime = utime;
    c.rate_rad_per_s = rate;
    c.session_id = session;
    c.sender_id = 42;
    c.sequence = ++sequence;
    bus::SignCommand(&c, key);
    return c;
  }
  samara::supply_command_t Supply(int64_t session, double volts, double amps, bool on) {
    samara::supply_command_t p{};
    p.utime = drivers::HostUtimeNow();
    p.channel = 1;
    p.voltage_V = volts;
    p.current_limit_A = amps;
    p.output_on = on;
    p.session_id = session;
    p.sender_id = 42;
    p.sequence = ++sequence;
    bus::SignCommand(&p, key);
    return p;
  }
  std::string path;
  bus::CommandKey key;
  int64_t sequence = 0;
};

RuntimeOptions External() {
  RuntimeOptions o;
  o.external_control = true;
  return o;
}

TEST(Runtime, PublishesEveryChannelOverMemq) {
  bus::LcmBus bus("memq://");
  ASSERT_TRUE(bus.ok());
  Recorder rec;
  rec.Attach(bus.raw());
  RuntimeOptions o;
  o.duration_s = 3.0;
  RunResult r = RunRig(bus, RigText("prop", "", ""), o, nullptr);
  ASSERT_TRUE(r.status.ok()) << r.status.ToString();
  EXPECT_NEAR(r.summary.runtime_s, 3.0, 0.05);
  // 1 kHz F/T for 3 s (the last tick's samples included), 30 Hz power, 2 Hz tach.
  EXPECT_NEAR(static_cast<double>(rec.ft.size()), 3000.0, 15.0);
  EXPECT_NEAR(static_cast<double>(rec.power.size()), 90.0, 2.0);
  EXPECT_NEAR(static_cast<double>(rec.tach.size()), 6.0, 1.0);
  EXPECT_NEAR(static_cast<double>(rec.turntable.size()), 150.0, 5.0);
  EXPECT_GE(rec.supply.size(), 2u * 29);  // both channels at 10 Hz
  for (size_t i = 1; i < rec.ft.size(); ++i) {
    ASSERT_EQ(rec.ft[i].sequence, rec.ft[i - 1].sequence + 1);
    ASSERT_EQ(rec.ft[i].utime - rec.ft[i - 1].utime, 1000);
    ASSERT_GE(rec.ft[i].receive_utime, rec.ft[i].utime);
    ASSERT_EQ(rec.ft[i].num_gauges, 0);
  }
  // Status: at 1 Hz per device, all five active during the run, then
  // configured after the stop.
  std::map<std::string, int> active;
  for (const auto& s : rec.status) active[s.device] += s.lifecycle_state == 2 ? 1 : 0;
  EXPECT_EQ(active.size(), 5u);
  for (const auto& [d, n] : active) EXPECT_GE(n, 3) << d;
  ASSERT_FALSE(rec.status.empty());
  EXPECT_EQ(rec.status.back().lifecycle_state, 1);
  EXPECT_EQ(rec.status.back().last_fault, "");
  EXPECT_TRUE(rec.markers.empty());
}

TEST(Runtime, ExperimentScheduleDrivesTheRigAndMarksPhases) {
  bus::LcmBus bus("memq://");
  Recorder rec;
  rec.Attach(bus.raw());
  const std::string exp = R"(
[experiment]
config = "c1"
wing = "w"
beta_deg = 20
rest_s = 1.0
end_rest_s = 1.0
[[experiment.steps]]
rate_rad_per_s = 5.0
settle_s = 2.0
measure_s = 1.0
[[experiment.steps]]
rate_rad_per_s = 10.0
voltage_V = 1.94
settle_s = 2.0
measure_s = 1.0
)";
  RunResult r = RunRig(bus, RigText("hil", "", exp), {}, nullptr);
  ASSERT_TRUE(r.status.ok()) << r.status.ToString();
  EXPECT_TRUE(r.summary.experiment_done);
  EXPECT_EQ(r.summary.end_reason, EndReason::kCompleted);
  EXPECT_EQ(r.summary.planned_steps, 2);
  EXPECT_EQ(r.summary.steps_complete, 2);
  std::vector<int> phases;
  for (const auto& m : rec.markers) phases.push_back(m.phase);
  // rest, (settle, measure) x 2, spin-down (a settle at rate 0), rest, done.
  EXPECT_EQ(phases, (std::vector<int>{0, 1, 2, 1, 2, 1, 0, 3}));
  ASSERT_EQ(rec.markers.size(), 8u);
  EXPECT_EQ(rec.markers[5].setpoint_rate_rad_per_s, 0.0);
  EXPECT_EQ(rec.markers[3].step, 1);
  EXPECT_EQ(rec.markers[3].setpoint_rate_rad_per_s, 10.0);
  EXPECT_EQ(rec.markers[3].setpoint_voltage_V, 1.94);
  EXPECT_TRUE(std::isnan(rec.markers[1].setpoint_voltage_V));
  EXPECT_EQ(rec.markers[0].config, "c1");
  // Every marker names its session, its phase's planned length and the
  // schedule's step count; the spin-down lasts the ramp from 10 rad/s at
  // 10 rad/s² plus the margin.
  const std::vector<double> planned = {1.0, 2.0, 1.0, 2.0, 1.0, 1.0 + kSpinDownMarginS, 1.0, 0.0};
  for (size_t i = 0; i < rec.markers.size(); ++i) {
    EXPECT_EQ(rec.markers[i].session_id, r.summary.session_id) << i;
    EXPECT_EQ(rec.markers[i].planned_steps, 2) << i;
    EXPECT_DOUBLE_EQ(rec.markers[i].planned_duration_s, planned[i]) << i;
  }
  // And travels with a session_info_t published just before it.
  for (size_t i = 0; i < rec.order.size(); ++i) {
    if (rec.order[i] == channels::kRunMarker) {
      ASSERT_GT(i, 0u);
      EXPECT_EQ(rec.order[i - 1], channels::kSession) << i;
    }
  }
  const int64_t t_measure2 = rec.markers[4].utime, t_rest2 = rec.markers[5].utime;
  bool saw_rate = false, saw_on = false;
  for (const auto& s : rec.turntable) {
    if (s.utime > t_measure2 && s.utime < t_rest2) {
      EXPECT_NEAR(s.rate_rad_per_s, 10.0, 0.05);
      saw_rate = true;
    }
  }
  for (const auto& s : rec.supply) {
    if (s.utime > t_measure2 && s.utime < t_rest2 && s.channel == 1) {
      EXPECT_TRUE(s.output_on);
      EXPECT_NEAR(s.measured_current_A, 2 * 1.0, 1.0);  // two motors drawing current
      saw_on = true;
    }
  }
  EXPECT_TRUE(saw_rate);
  EXPECT_TRUE(saw_on);
  // The load cell was biased at the first rest: readings there are ~0.
  double fz = 0.0;
  int n = 0;
  for (const auto& f : rec.ft) {
    if (f.utime > rec.markers[0].utime + 100000 && f.utime < rec.markers[1].utime) {
      fz += f.force[2];
      ++n;
    }
  }
  ASSERT_GT(n, 500);
  EXPECT_NEAR(fz / n, 0.0, 5e-3);
  ASSERT_FALSE(rec.turntable.empty());
  EXPECT_EQ(rec.turntable.back().commanded_rate_rad_per_s, 0.0);
  EXPECT_LT(std::abs(rec.turntable.back().rate_rad_per_s), 0.06);
  ASSERT_FALSE(rec.supply.empty());
  EXPECT_FALSE(rec.supply.back().output_on);
}

TEST(Runtime, WatchdogExpiryRampsToZeroAndSwitchesTheSupplyOff) {
  bus::LcmBus bus("memq://");
  Recorder rec;
  rec.Attach(bus.raw());
  std::atomic<bool> stop{false};
  int64_t t0 = 0;
  SignedCommander commander("watchdog");
  // The commander: fresh commands every turntable state for 2 s of rig time,
  // then silence; stop at 6 s.
  rec.on_turntable = [&](const samara::turntable_state_t& s) {
    if (t0 == 0) t0 = s.utime;
    const double t = (s.utime - t0) * 1e-6;
    if (t < 2.0) {
      const int64_t session = rec.sessions.back().session_id;
      samara::turntable_command_t c = commander.Turntable(session, 8.0, drivers::HostUtimeNow());
      bus.raw().publish(channels::kTurntableCommand, &c);
      samara::supply_command_t p = commander.Supply(session, 1.5, 3.0, true);
      bus.raw().publish(channels::kSupplyCommand, &p);
    }
    if (t > 6.0) stop = true;
  };
  std::atomic<int> stop_signal{SIGTERM};
  RunResult r = RunRig(bus, RigText("prop", "", commander.Control()), External(), &stop, &stop_signal);
  ASSERT_TRUE(r.status.ok()) << r.status.ToString();
  EXPECT_EQ(r.summary.end_reason, EndReason::kStopRequested);
  EXPECT_EQ(r.summary.stop_signal, SIGTERM);
  EXPECT_EQ(r.summary.planned_steps, 0);
  EXPECT_GT(r.summary.turntable_commands.accepted, 50u);
  EXPECT_EQ(r.summary.turntable_commands.refused_total(), 0u);
  EXPECT_EQ(r.summary.turntable_commands.foreign, 0u);
  double max_cmd = 0.0;
  int64_t t_expired = 0;
  for (const auto& s : rec.turntable) {
    max_cmd = std::max(max_cmd, s.commanded_rate_rad_per_s);
    if (t_expired == 0 && (s.fault_flags & drivers::kTurntableFaultWatchdog)) t_expired = s.utime;
  }
  EXPECT_EQ(max_cmd, 8.0);
  ASSERT_NE(t_expired, 0) << "the watchdog never fired";
  // Expiry 0.5 s after the last command (at ~2.0 s), within a tick or two.
  EXPECT_NEAR((t_expired - t0) * 1e-6, 2.5, 0.05);
  // After expiry the commanded rate ramps down at 10 rad/s² to zero, never up.
  double prev = 8.0;
  bool reached_zero = false;
  for (const auto& s : rec.turntable) {
    if (s.utime < t_expired) continue;
    EXPECT_LE(s.commanded_rate_rad_per_s, prev + 1e-12);
    EXPECT_GE(s.commanded_rate_rad_per_s, prev - 10.0 * 0.02 - 1e-9);  // 50 Hz states
    prev = s.commanded_rate_rad_per_s;
    if (prev == 0.0) {
      reached_zero = true;
      EXPECT_LT((s.utime - t_expired) * 1e-6, 8.0 / 10.0 + 0.05);
      break;
    }
  }
  EXPECT_TRUE(reached_zero);
  bool on_before = false, off_after = true;
  for (const auto& s : rec.supply) {
    if (s.channel != 1) continue;
    if (s.utime < t_expired - 200000 && (s.utime - t0) > 500000) on_before = on_before || s.output_on;
    if (s.utime > t_expired + 20000) off_after = off_after && !s.output_on;
  }
  EXPECT_TRUE(on_before);
  EXPECT_TRUE(off_after);
}

TEST(Runtime, StaleNaNAndOverLimitCommandsAreRejected) {
  bus::LcmBus bus("memq://");
  Recorder rec;
  rec.Attach(bus.raw());
  std::atomic<bool> stop{false};
  int sent = 0;
  SignedCommander commander("stale");
  rec.on_turntable = [&](const samara::turntable_state_t& s) {
    if (sent < 50) {
      const int64_t session = rec.sessions.back().session_id;
      // Issued before the driver started: too old for the authenticator.
      samara::turntable_command_t c = commander.Turntable(session, 5.0, drivers::HostUtimeNow() - 60'000'000);
      bus.raw().publish(channels::kTurntableCommand, &c);
      c = commander.Turntable(session, std::nan(""), drivers::HostUtimeNow());
      bus.raw().publish(channels::kTurntableCommand, &c);
      samara::supply_command_t p = commander.Supply(session, 3.5, 1.0, true);  // over max_supply_voltage_V
      bus.raw().publish(channels::kSupplyCommand, &p);
      ++sent;
    } else {
      stop = true;
    }
  };
  RunResult r = RunRig(bus, RigText("prop", "", commander.Control()), External(), &stop);
  ASSERT_TRUE(r.status.ok());
  EXPECT_EQ(r.summary.turntable_commands.refused[static_cast<size_t>(bus::CommandRefusal::kTooOld)], 50u);
  EXPECT_EQ(r.summary.commands_rejected, 100u);  // NaN and over the limit, though authentic
  for (const auto& s : rec.turntable) {
    EXPECT_EQ(s.commanded_rate_rad_per_s, 0.0);
    EXPECT_EQ(s.fault_flags, 0);  // never commanded, so no watchdog flag either
  }
  for (const auto& s : rec.supply) EXPECT_FALSE(s.output_on);
}

TEST(Runtime, OverRateCommandIsClampedAndFlagged) {
  bus::LcmBus bus("memq://");
  Recorder rec;
  rec.Attach(bus.raw());
  std::atomic<bool> stop{false};
  int64_t t0 = 0;
  SignedCommander commander("overrate");
  rec.on_turntable = [&](const samara::turntable_state_t& s) {
    if (t0 == 0) t0 = s.utime;
    samara::turntable_command_t c =
        commander.Turntable(rec.sessions.back().session_id, 100.0, drivers::HostUtimeNow());
    bus.raw().publish(channels::kTurntableCommand, &c);
    if (s.utime - t0 > 5'000'000) stop = true;
  };
  RunResult r = RunRig(bus, RigText("wing", "", commander.Control()), External(), &stop);
  ASSERT_TRUE(r.status.ok());
  double max_cmd = 0.0;
  bool flagged = false;
  for (const auto& s : rec.turntable) {
    max_cmd = std::max(max_cmd, s.commanded_rate_rad_per_s);
    flagged = flagged || (s.fault_flags & drivers::kTurntableFaultRateLimited);
  }
  EXPECT_EQ(max_cmd, 40.0);
  EXPECT_TRUE(flagged);
  EXPECT_EQ(rec.turntable.back().commanded_rate_rad_per_s, 0.0);  // ramped down at the stop
}

// Without external control, whatever arrives on the command channels is
// counted as foreign and changes nothing, however it is stamped.
TEST(Runtime, ForeignCommandsChangeNothingByDefault) {
  bus::LcmBus bus("memq://");
  Recorder rec;
  rec.Attach(bus.raw());
  std::atomic<bool> stop{false};
  int sent = 0;
  rec.on_turntable = [&](const samara::turntable_state_t& s) {
    if (sent < 200) {
      samara::turntable_command_t c{};
      c.utime = drivers::HostUtimeNow() + (sent % 2 == 0 ? 3'600'000'000 : 0);  // half of them an hour ahead
      c.rate_rad_per_s = -30.0;
      c.session_id = rec.sessions.back().session_id;  // it knows the session; it has no key
      bus.raw().publish(channels::kTurntableCommand, &c);
      samara::supply_command_t p{};
      p.utime = drivers::HostUtimeNow();
      p.channel = 1;
      p.voltage_V = 2.0;
      p.current_limit_A = 1.0;
      p.output_on = true;
      bus.raw().publish(channels::kSupplyCommand, &p);
      ++sent;
    } else {
      stop = true;
    }
  };
  RunResult r = RunRig(bus, RigText("prop", "", ""), {}, &stop);
  ASSERT_TRUE(r.status.ok()) << r.status.ToString();
  EXPECT_EQ(r.summary.turntable_commands.foreign, 200u);
  EXPECT_EQ(r.summary.supply_commands.foreign, 200u);
  EXPECT_EQ(r.summary.turntable_commands.accepted, 0u);
  ASSERT_FALSE(rec.turntable.empty());
  for (const auto& s : rec.turntable) {
    ASSERT_EQ(s.commanded_rate_rad_per_s, 0.0);
    ASSERT_GE(s.rate_rad_per_s, -0.05);
  }
  for (const auto& s : rec.supply) ASSERT_FALSE(s.output_on);
}

const char* kShortSchedule = R"(
[experiment]
config = "c1"
wing = "w"
rest_s = 0.5
end_rest_s = 0.5
[[experiment.steps]]
rate_rad_per_s = 6.0
settle_s = 1.0
measure_s = 1.0
)";

// A command stamped an hour ahead used to become "latest" and lock out
// every older-stamped one, the schedule's own included.
TEST(Runtime, ScheduleOwnsTheDevicesWhateverTheBusSends) {
  for (bool external : {false, true}) {
    SCOPED_TRACE(external ? "external control on" : "external control off");
    bus::LcmBus bus("memq://");
    Recorder rec;
    rec.Attach(bus.raw());
    SignedCommander commander(external ? "sched_on" : "sched_off");
    int sent = 0;
    rec.on_turntable = [&](const samara::turntable_state_t&) {
      const int64_t session = rec.sessions.back().session_id;
      const int64_t ahead = drivers::HostUtimeNow() + (sent++ % 2 == 0 ? 3'600'000'000 : 0);
      samara::turntable_command_t c = commander.Turntable(session, -30.0, ahead);
      bus.raw().publish(channels::kTurntableCommand, &c);
      c.sequence += 1'000'000;  // unsigned rewrite
      bus.raw().publish(channels::kTurntableCommand, &c);
    };
    RunResult r = RunRig(bus, RigText("wing", "", std::string(kShortSchedule) + (external ? commander.Control() : "")),
                         external ? External() : RuntimeOptions{}, nullptr);
    ASSERT_TRUE(r.status.ok()) << r.status.ToString();
    EXPECT_EQ(r.summary.end_reason, EndReason::kCompleted);
    ASSERT_GT(sent, 50);
    const CommandCounts& n = r.summary.turntable_commands;
    if (external) {
      EXPECT_EQ(n.foreign, 0u);
      EXPECT_GT(n.not_applied, 10u);  // the in-time half, signed: the schedule owns the devices
      EXPECT_EQ(n.accepted, 0u);
      EXPECT_GT(n.refused[static_cast<size_t>(bus::CommandRefusal::kAheadOfClock)], 10u);
      EXPECT_GT(n.refused[static_cast<size_t>(bus::CommandRefusal::kBadMac)], 10u);
    } else {
      // The last states' commands arrive after the runtime has unsubscribed.
      EXPECT_GT(n.foreign, 100u);
      EXPECT_LE(n.foreign, static_cast<uint64_t>(2 * sent));
    }
    double max_cmd = 0.0;
    for (const auto& s : rec.turntable) {
      ASSERT_GE(s.commanded_rate_rad_per_s, 0.0);
      ASSERT_GE(s.rate_rad_per_s, -0.05);
      max_cmd = std::max(max_cmd, s.commanded_rate_rad_per_s);
    }
    EXPECT_EQ(max_cmd, 6.0);
  }
}

// Anyone on the bus can send SAMARA_LOGGER_STATUS. A message whose string
// length lcm-gen's decode would trust (0: assign(p, -1)) is counted and
// dropped; it neither ends the process nor the run.
TEST(Runtime, AHostileLoggerStatusIsDroppedNotDecoded) {
  bus::LcmBus bus("memq://");
  Recorder rec;
  rec.Attach(bus.raw());
  int sent = 0;
  rec.on_turntable = [&](const samara::turntable_state_t&) {
    samara::logger_status_t m{};
    m.utime = drivers::HostUtimeNow();
    m.session_id = rec.sessions.back().session_id;
    m.file = "x.lcm";
    m.error = "disk full";
    m.hostname = "intruder";
    std::vector<uint8_t> bytes(static_cast<size_t>(m.getEncodedSize()));
    m.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
    // fingerprint, utime, session_id, then file's length (NUL included).
    const int32_t lengths[] = {0, -1, INT32_MIN};
    const uint32_t bad = static_cast<uint32_t>(lengths[sent % 3]);
    for (int i = 0; i < 4; ++i) bytes[24 + i] = static_cast<uint8_t>(bad >> (24 - 8 * i));
    bus.raw().publish(channels::kLoggerStatus, bytes.data(), static_cast<unsigned>(bytes.size()));
    ++sent;
  };
  RunResult r = RunRig(bus, RigText("wing", "", kShortSchedule), {}, nullptr);
  ASSERT_TRUE(r.status.ok()) << r.status.ToString();
  EXPECT_EQ(r.summary.end_reason, EndReason::kCompleted);
  EXPECT_TRUE(r.summary.faults.empty());
  EXPECT_GT(sent, 50);
}

// A refused command (another key, stamped ahead, replayed) never changes
// which later commands are accepted.
TEST(Runtime, OnlyCommandsSignedWithTheRigsKeyMoveIt) {
  bus::LcmBus bus("memq://");
  Recorder rec;
  rec.Attach(bus.raw());
  std::atomic<bool> stop{false};
  SignedCommander commander("only");
  SignedCommander intruder("intruder");  // a key of its own, not the rig's
  int64_t t0 = 0;
  samara::turntable_command_t last{};
  rec.on_turntable = [&](const samara::turntable_state_t& s) {
    if (t0 == 0) t0 = s.utime;
    const int64_t session = rec.sessions.back().session_id;
    const int64_t now = drivers::HostUtimeNow();
    samara::turntable_command_t bad = intruder.Turntable(session, -30.0, now);
    bus.raw().publish(channels::kTurntableCommand, &bad);
    samara::turntable_command_t ahead = commander.Turntable(session, -30.0, now + 3'600'000'000);
    ahead.sequence += 1'000'000;  // it must not raise the sequence the next one needs
    bus::SignCommand(&ahead, commander.key);
    bus.raw().publish(channels::kTurntableCommand, &ahead);
    if (last.sequence != 0) {
      bus.raw().publish(channels::kTurntableCommand, &last);  // a replay
    }
    last = commander.Turntable(session, 5.0, now);
    bus.raw().publish(channels::kTurntableCommand, &last);
    samara::supply_command_t sup = intruder.Supply(session, 2.0, 1.0, true);
    bus.raw().publish(channels::kSupplyCommand, &sup);
    if (s.utime - t0 > 3'000'000) stop = true;
  };
  RunResult r = RunRig(bus, RigText("wing", "", commander.Control()), External(), &stop);
  ASSERT_TRUE(r.status.ok()) << r.status.ToString();
  const CommandCounts& n = r.summary.turntable_commands;
  EXPECT_GT(n.accepted, 100u);
  EXPECT_EQ(n.refused[static_cast<size_t>(bus::CommandRefusal::kBadMac)], n.accepted);
  EXPECT_EQ(n.refused[static_cast<size_t>(bus::CommandRefusal::kAheadOfClock)], n.accepted);
  EXPECT_EQ(n.refused[static_cast<size_t>(bus::CommandRefusal::kOldSequence)], n.accepted - 1);
  EXPECT_EQ(r.summary.supply_commands.accepted, 0u);
  double max_cmd = 0.0;
  for (const auto& s : rec.turntable) {
    ASSERT_GE(s.commanded_rate_rad_per_s, 0.0);
    max_cmd = std::max(max_cmd, s.commanded_rate_rad_per_s);
  }
  EXPECT_EQ(max_cmd, 5.0);
  for (const auto& s : rec.supply) ASSERT_FALSE(s.output_on);
}

TEST(Runtime, ExternalControlTakesTheRigFileAndTheCallerAndAPrivateKey) {
  bus::LcmBus bus("memq://");
  SignedCommander commander("optin");
  auto create = [&](const std::string& extra, bool external) {
    Result<RigFile> rig = ParseRigFile(RigText("wing", "", extra), "test.toml");
    EXPECT_TRUE(rig.ok()) << rig.status().ToString();
    RuntimeOptions o;
    o.external_control = external;
    return Runtime::Create(std::move(*rig), BackendRegistry::Default(), &bus, o).status();
  };
  EXPECT_TRUE(create(commander.Control(), true).ok());
  Status s = create(commander.Control(), false);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("--external-control was not given"), std::string::npos) << s.message();
  s = create("", true);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("no [control] external = true"), std::string::npos) << s.message();
  ::chmod(commander.path.c_str(), 0644);
  s = create(commander.Control(), true);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("chmod 600 " + commander.path), std::string::npos) << s.message();
}

TEST(Runtime, SensorThatStopsAnsweringDuringAScheduleStopsItSafely) {
  bus::LcmBus bus("memq://");
  Recorder rec;
  rec.Attach(bus.raw());
  const std::string exp = R"(
[experiment]
rest_s = 0.5
end_rest_s = 0.5
[[experiment.steps]]
rate_rad_per_s = 5.0
voltage_V = 1.5
settle_s = 1.0
measure_s = 4.0
)";
  // One read per 10 ms tick: the cell goes silent after 1 s of rig time,
  // and is faulted 0.5 s later, in the measure window (1.5 s to 5.5 s).
  RunResult r = RunRig(bus, RigText("hil", "fault_stop_after_reads = 100", exp), {}, nullptr);
  ASSERT_TRUE(r.status.ok());
  // The schedule's data would be useless: stopped, not run on.
  EXPECT_EQ(r.summary.end_reason, EndReason::kDeviceFault);
  EXPECT_FALSE(r.summary.experiment_done);
  EXPECT_EQ(r.summary.planned_steps, 1);
  EXPECT_EQ(r.summary.steps_complete, 0);
  EXPECT_EQ(r.summary.step_reached, 0);
  EXPECT_EQ(r.summary.phase_reached, int8_t{samara::run_marker_t::PHASE_MEASURE});
  ASSERT_EQ(r.summary.faults.size(), 1u);
  EXPECT_NE(r.summary.faults[0].find("load_cell: load_cell: no sample for 0.5 s"), std::string::npos)
      << r.summary.faults[0];
  int64_t t_fault = 0;
  for (const auto& s : rec.status) {
    if (s.device == "load_cell" && s.lifecycle_state == 3) {
      t_fault = s.utime;
      EXPECT_NE(s.last_fault.find("stopped answering"), std::string::npos) << s.last_fault;
      EXPECT_GT(s.timeouts, 0);
      break;
    }
  }
  ASSERT_NE(t_fault, 0);
  EXPECT_NEAR(static_cast<double>(rec.ft.size()), 1000.0, 15.0);
  for (const auto& f : rec.ft) EXPECT_LT(f.utime, t_fault);
  // The safe stop followed at once: the supply off from the next state on,
  // the turntable ramped down (5 rad/s at 10 rad/s²: 0.5 s), never back up.
  for (const auto& s : rec.supply) {
    if (s.utime > t_fault + 20000) EXPECT_FALSE(s.output_on);
  }
  double prev = 5.0;
  for (const auto& s : rec.turntable) {
    if (s.utime <= t_fault + 20000) continue;
    EXPECT_LE(s.commanded_rate_rad_per_s, prev + 1e-12);
    prev = s.commanded_rate_rad_per_s;
  }
  EXPECT_EQ(rec.turntable.back().commanded_rate_rad_per_s, 0.0);
  EXPECT_LT((rec.turntable.back().utime - t_fault) * 1e-6, 0.5 + 2.0);
  // No DONE marker: the schedule did not end.
  for (const auto& m : rec.markers) EXPECT_NE(m.phase, int8_t{samara::run_marker_t::PHASE_DONE});
  for (const auto& s : rec.status) {
    if (s.device != "load_cell") {
      EXPECT_NE(s.lifecycle_state, 3) << s.device;
    }
  }
}

TEST(Runtime, WithoutAScheduleASensorFaultIsReportedAndTheRestContinue) {
  bus::LcmBus bus("memq://");
  Recorder rec;
  rec.Attach(bus.raw());
  RuntimeOptions o;
  o.duration_s = 3.0;
  RunResult r = RunRig(bus, RigText("wing", "fault_stop_after_reads = 100", ""), o, nullptr);
  ASSERT_TRUE(r.status.ok());
  EXPECT_EQ(r.summary.end_reason, EndReason::kDuration);
  EXPECT_NEAR(r.summary.runtime_s, 3.0, 0.05);
  ASSERT_EQ(r.summary.faults.size(), 1u);
  EXPECT_NE(r.summary.faults[0].find("load_cell"), std::string::npos);
  // The power sensor and the turntable went on publishing to the end.
  ASSERT_FALSE(rec.power.empty());
  EXPECT_GT(rec.power.back().utime - rec.power.front().utime, 2'800'000);
  EXPECT_GT(rec.turntable.back().utime - rec.turntable.front().utime, 2'900'000);
}

TEST(Runtime, NonFiniteSamplesAreCountedNotPublished) {
  bus::LcmBus bus("memq://");
  Recorder rec;
  rec.Attach(bus.raw());
  RuntimeOptions o;
  o.duration_s = 2.0;
  RunResult r = RunRig(bus, RigText("wing", "fault_nan_every = 10", ""), o, nullptr);
  ASSERT_TRUE(r.status.ok());
  EXPECT_NEAR(static_cast<double>(rec.ft.size()), 1800.0, 15.0);
  for (const auto& f : rec.ft) EXPECT_TRUE(std::isfinite(f.force[0]));
  ASSERT_FALSE(rec.status.empty());
  int64_t malformed = 0;
  for (const auto& s : rec.status) if (s.device == "load_cell") malformed = std::max(malformed, s.malformed);
  EXPECT_NEAR(static_cast<double>(malformed), 200.0, 2.0);
}

TEST(Runtime, GarbledTurntableFeedbackIsNotPublishedAndFaultsWhenPersistent) {
  bus::LcmBus bus("memq://");
  Recorder rec;
  rec.Attach(bus.raw());
  RuntimeOptions o;
  o.duration_s = 2.0;
  std::string text = RigText("wing", "", "");
  // Every 5th state NaN (isolated: tolerated), then silence after 60 reads.
  text.replace(text.find("publish_rate_Hz = 50"), 20, "publish_rate_Hz = 50\nfault_nan_every = 5\nfault_stop_after_reads = 60");
  RunResult r = RunRig(bus, text, o, nullptr);
  ASSERT_TRUE(r.status.ok());
  for (const auto& s : rec.turntable) ASSERT_TRUE(std::isfinite(s.rate_rad_per_s));
  EXPECT_EQ(rec.turntable.size(), 48u);  // 60 reads, every 5th dropped
  // A turntable that no longer answers ends the run, schedule or not.
  EXPECT_EQ(r.summary.end_reason, EndReason::kDeviceFault);
  EXPECT_LT(r.summary.runtime_s, 2.0);
  ASSERT_EQ(r.summary.faults.size(), 1u);
  EXPECT_NE(r.summary.faults[0].find("turntable: turntable: no feedback"), std::string::npos) << r.summary.faults[0];
}

TEST(Runtime, BackendSettingErrorIsRefusedAtCreate) {
  bus::LcmBus bus("memq://");
  // The sim supply refuses 3 channels: creation fails, naming the key.
  std::string text = RigText("wing", "", "");
  text.replace(text.find("publish_rate_Hz = 10"), 20, "publish_rate_Hz = 10\nchannels = 3");
  Result<RigFile> rig = ParseRigFile(text, "test.toml");
  ASSERT_TRUE(rig.ok());
  auto rt = Runtime::Create(std::move(*rig), BackendRegistry::Default(), &bus, {});
  ASSERT_FALSE(rt.ok());
  EXPECT_NE(rt.status().message().find("devices.supply.channels"), std::string::npos) << rt.status().message();
}

TEST(Runtime, PublishesOverHostOnlyMulticast) {
  bus::LcmBus bus("udpm://239.255.76.67:7661?ttl=0");
  ASSERT_TRUE(bus.ok()) << bus.status().ToString();
  // A separate LCM instance listens, as another process would.
  lcm::LCM listener("udpm://239.255.76.67:7661?ttl=0");
  ASSERT_TRUE(listener.good());
  Recorder rec;
  rec.Attach(listener);
  std::atomic<bool> done{false};
  std::thread t([&] {
    while (!done) listener.handleTimeout(20);
    while (listener.handleTimeout(50) > 0) {
    }
  });
  RuntimeOptions o;
  o.duration_s = 1.0;
  o.time_scale = 1.0;  // real time: multicast at 1 kHz without bursts
  RunResult r = RunRig(bus, RigText("wing", "", ""), o, nullptr);
  done = true;
  t.join();
  ASSERT_TRUE(r.status.ok());
  EXPECT_GT(rec.ft.size(), 950u);
  EXPECT_GT(rec.turntable.size(), 45u);
  EXPECT_FALSE(rec.status.empty());
  EXPECT_NEAR(r.summary.wall_s, 1.0, 0.3);
}

// A non-sim backend, so the runtime reads it on its own thread on the host
// clock: one sample per millisecond, then silence after `answer_reads`.
class FakeThreadedSensor final : public drivers::ForceTorqueSensor {
 public:
  FakeThreadedSensor(int answer_reads) : ForceTorqueSensor("fake"), answer_reads_(answer_reads) {}
  Status Read(std::chrono::microseconds timeout, std::vector<drivers::ForceTorqueSample>* out) override {
    if (++reads_ > answer_reads_) {
      std::this_thread::sleep_for(timeout);
      ++counters_.timeouts;
      return DeadlineExceededError("fake: nothing received");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
    drivers::ForceTorqueSample s;
    s.time.sample_utime = s.time.receive_utime = drivers::HostUtimeNow();
    s.sequence = static_cast<uint32_t>(reads_);
    s.force_N = {1.0, 2.0, 3.0};
    out->push_back(s);
    ++counters_.samples;
    return Status::Ok();
  }
  Status Bias() override { return Status::Ok(); }
  drivers::DeviceCounters counters() const override { return counters_; }

 protected:
  Status OnConfigure() override { return Status::Ok(); }
  Status OnStart() override { return Status::Ok(); }
  Status OnStop() override { return Status::Ok(); }

 private:
  int answer_reads_;
  int reads_ = 0;
  drivers::DeviceCounters counters_;
};

TEST(Runtime, RealBackendsAreReadOnTheirOwnThreadAndFaultWhenSilent) {
  bus::LcmBus bus("memq://");
  Recorder rec;
  rec.Attach(bus.raw());
  BackendRegistry registry = BackendRegistry::Default();
  registry.Register("fake", DeviceKind::kForceTorque,
                    [](const DeviceSpec&, BackendContext&) -> Result<std::unique_ptr<drivers::LifecycleDevice>> {
                      return std::unique_ptr<drivers::LifecycleDevice>(std::make_unique<FakeThreadedSensor>(300));
                    });
  const std::string text = R"([rig]
name = "fake"
[limits]
max_turntable_rate_rad_per_s = 1.0
max_turntable_accel_rad_per_s2 = 1.0
max_supply_voltage_V = 0.0
max_supply_current_A = 0.0
command_timeout_s = 0.5
[devices.cell]
kind = "force_torque"
uri = "fake://"
sensor_timeout_s = 0.3
)";
  Result<RigFile> rig = ParseRigFile(text, "fake.toml");
  ASSERT_TRUE(rig.ok()) << rig.status().ToString();
  RuntimeOptions o;
  o.duration_s = 1.5;
  auto rt = Runtime::Create(std::move(*rig), registry, &bus, o);
  ASSERT_TRUE(rt.ok()) << rt.status().ToString();
  ASSERT_TRUE((*rt)->Run(nullptr).ok());
  while (true) {
    auto n = bus.HandleFor(0);
    if (!n.ok() || *n == 0) break;
  }
  EXPECT_EQ(rec.ft.size(), 300u);  // every sample, none lost in the hand-over
  for (size_t i = 1; i < rec.ft.size(); ++i) ASSERT_EQ(rec.ft[i].sequence, rec.ft[i - 1].sequence + 1);
  EXPECT_NEAR((*rt)->summary().wall_s, 1.5, 0.3);
  ASSERT_EQ((*rt)->summary().faults.size(), 1u);
  EXPECT_NE((*rt)->summary().faults[0].find("no sample for 0.3 s"), std::string::npos) << (*rt)->summary().faults[0];
}

class NeverConfigures final : public drivers::TurntableDriver {
 public:
  NeverConfigures() : TurntableDriver("broken") {}
  Status CommandRate(double) override { return Status::Ok(); }
  Result<drivers::TurntableState> ReadState() override { return drivers::TurntableState{}; }

 protected:
  Status OnConfigure() override { return UnavailableError("no reply on /dev/ttyACM0"); }
  Status OnStart() override { return Status::Ok(); }
  Status OnStop() override { return Status::Ok(); }
};

TEST(Runtime, DeviceThatFailsToStartStopsEverythingBeforeAnythingMoves) {
  bus::LcmBus bus("memq://");
  Recorder rec;
  rec.Attach(bus.raw());
  BackendRegistry registry = BackendRegistry::Default();
  registry.Register("broken", DeviceKind::kTurntable,
                    [](const DeviceSpec&, BackendContext&) -> Result<std::unique_ptr<drivers::LifecycleDevice>> {
                      return std::unique_ptr<drivers::LifecycleDevice>(std::make_unique<NeverConfigures>());
                    });
  std::string text = RigText("prop", "", "");
  text.replace(text.find("uri = \"sim://\"\npublish_rate_Hz = 50"), 14, "uri = \"broken://\"");
  Result<RigFile> rig = ParseRigFile(text, "test.toml");
  ASSERT_TRUE(rig.ok()) << rig.status().ToString();
  auto rt = Runtime::Create(std::move(*rig), registry, &bus, {});
  ASSERT_TRUE(rt.ok()) << rt.status().ToString();
  const Status s = (*rt)->Run(nullptr);
  EXPECT_EQ(s.code(), StatusCode::kUnavailable);
  EXPECT_NE(s.message().find("device 'turntable' (broken://) did not start: no reply on /dev/ttyACM0"),
            std::string::npos)
      << s.message();
  while (true) {
    auto n = bus.HandleFor(0);
    if (!n.ok() || *n == 0) break;
  }
  EXPECT_TRUE(rec.turntable.empty());
  EXPECT_TRUE(rec.ft.empty());
}

TEST(Runtime, AnnouncesItsSessionAtStartEverySecondAndWithEveryMarker) {
  bus::LcmBus bus("memq://");
  Recorder rec;
  rec.Attach(bus.raw());
  RuntimeOptions o;
  o.duration_s = 2.5;
  o.time_scale = 1.0;  // the heartbeat is on the wall clock
  const std::string text = RigText("wing", "", "");
  RunResult r = RunRig(bus, text, o, nullptr);
  ASSERT_TRUE(r.status.ok());
  EXPECT_NE(r.summary.session_id, 0);
  // Before and after the devices start, then once a wall second: at 1 and
  // 2 s (one fewer if the loaded host stalled the loop across a due time).
  ASSERT_GE(rec.sessions.size(), 2u);
  const double heartbeats = static_cast<double>(rec.sessions.size() - 2);
  EXPECT_LE(heartbeats, std::floor(r.summary.wall_s / kSessionHeartbeatS)) << r.summary.wall_s;
  EXPECT_GE(heartbeats, std::floor(r.summary.wall_s / kSessionHeartbeatS) - 1) << r.summary.wall_s;
  EXPECT_GE(heartbeats, 1.0);
  for (size_t i = 0; i < rec.sessions.size(); ++i) {
    const samara::session_info_t& m = rec.sessions[i];
    EXPECT_EQ(m.session_id, r.summary.session_id);
    EXPECT_EQ(m.command, "drive");
    EXPECT_EQ(m.rig_name, "test");
    EXPECT_EQ(m.rig_file_name, "test.toml");
    EXPECT_EQ(m.rig_file_toml, text);
    EXPECT_EQ(m.pid, ::getpid());
    EXPECT_FALSE(m.hostname.empty());
    EXPECT_EQ(m.software_version.rfind("samara-bench ", 0), 0u) << m.software_version;
    EXPECT_NE(m.software_version.find(" (git "), std::string::npos) << m.software_version;
    EXPECT_EQ(m.plan_file_name, "");
    EXPECT_EQ(m.plan_toml, "");
  }
  // Two runs, two sessions.
  RuntimeOptions quick;
  quick.duration_s = 0.1;
  RunResult again = RunRig(bus, text, quick, nullptr);
  EXPECT_NE(again.summary.session_id, r.summary.session_id);
}

TEST(Runtime, InterruptedScheduleReportsTheStepItReached) {
  bus::LcmBus bus("memq://");
  Recorder rec;
  rec.Attach(bus.raw());
  const std::string exp = R"(
[experiment]
rest_s = 1.0
repeats = 2
[[experiment.steps]]
rate_rad_per_s = 5.0
settle_s = 1.0
measure_s = 2.0
[[experiment.steps]]
rate_rad_per_s = 10.0
settle_s = 1.0
measure_s = 2.0
)";
  std::atomic<bool> stop{false};
  // Stopped 8.5 s in: step 0 (1–4 s), step 1 (4–7 s), step 2's measure (8–10 s).
  rec.on_turntable = [&](const samara::turntable_state_t& s) {
    if (!rec.markers.empty() && s.utime - rec.markers[0].utime > 8'500'000) stop = true;
  };
  RunResult r = RunRig(bus, RigText("wing", "", exp), {}, &stop);
  ASSERT_TRUE(r.status.ok());
  EXPECT_EQ(r.summary.end_reason, EndReason::kStopRequested);
  EXPECT_EQ(r.summary.stop_signal, 0);  // not a signal
  EXPECT_EQ(r.summary.planned_steps, 4);
  EXPECT_EQ(r.summary.steps_complete, 2);
  EXPECT_EQ(r.summary.step_reached, 2);
  EXPECT_EQ(r.summary.phase_reached, int8_t{samara::run_marker_t::PHASE_MEASURE});
  EXPECT_FALSE(r.summary.experiment_done);
}

TEST(Runtime, StopRequestedBeforeTheDevicesStartStartsNothing) {
  bus::LcmBus bus("memq://");
  Recorder rec;
  rec.Attach(bus.raw());
  std::atomic<bool> stop{true};
  std::atomic<int> sig{SIGHUP};
  RunResult r = RunRig(bus, RigText("wing", "", ""), {}, &stop, &sig);
  ASSERT_TRUE(r.status.ok());
  EXPECT_EQ(r.summary.end_reason, EndReason::kStopRequested);
  EXPECT_EQ(r.summary.stop_signal, SIGHUP);
  EXPECT_TRUE(rec.turntable.empty());
  EXPECT_TRUE(rec.ft.empty());
  EXPECT_TRUE(rec.sessions.empty());
}

TEST(Runtime, ScheduleOnASupplyChannelTheSupplyLacksIsRefusedAtCreate) {
  bus::LcmBus bus("memq://");
  std::string text = RigText("hil", "", R"(
[experiment]
supply_channel = 2
[[experiment.steps]]
rate_rad_per_s = 5.0
voltage_V = 1.0
)");
  text.replace(text.find("publish_rate_Hz = 10"), 20, "publish_rate_Hz = 10\nchannels = 1");
  Result<RigFile> rig = ParseRigFile(text, "test.toml");
  ASSERT_TRUE(rig.ok()) << rig.status().ToString();
  auto rt = Runtime::Create(std::move(*rig), BackendRegistry::Default(), &bus, {});
  ASSERT_FALSE(rt.ok());
  EXPECT_EQ(rt.status().code(), StatusCode::kOutOfRange);
  EXPECT_NE(rt.status().message().find("test.toml:40:18: experiment.supply_channel: channel 2 but devices.supply has 1 channel"),
            std::string::npos)
      << rt.status().message();
}

}  // namespace
}  // namespace samara::runtime
