// Faults end runs when they happen: the checks before anything moves
// (instrument ranges read back from the GPD-3303S and ODrive emulators, the
// simulated instruments' ranges), device faults that end a run at once
// (a refused setpoint, an ODrive axis error), the ODrive's own ramp on a
// fault stop, and the [trips] on measured values with the simulator's fault
// injection.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <functional>
#include <mutex>
#include <numbers>
#include <string>
#include <thread>
#include <vector>

#include "drivers/runtime/backend_registry.h"
#include "drivers/runtime/rig_file.h"
#include "drivers/runtime/runtime.h"
#include "lib/bus/lcm_bus.h"
#include "test/emulators/gpd3303/gpd3303_emulator.h"
#include "test/emulators/odrive/odrive_emulator.h"

namespace samara::runtime {
namespace {

using emulators::Gpd3303Emulator;
using emulators::Gpd3303EmulatorOptions;
using emulators::Gpd3303Fault;
using emulators::OdriveEmulator;
using emulators::OdriveEmulatorOptions;

// A propeller rig on the simulated bench; `devices` replaces or extends the
// device tables, `extra` is appended ([trips], [experiment]).
std::string Rig(const std::string& limits, const std::string& devices, const std::string& extra,
                double time_scale = 0.0) {
  return R"([rig]
name = "faults"
[limits]
)" + limits +
         R"(
command_timeout_s = 0.5
)" + devices +
         R"(
[sim]
payload = "prop"
seed = 5
time_scale = )" +
         std::to_string(time_scale) + R"(
)" + extra;
}

const std::string kLimits = R"(max_turntable_rate_rad_per_s = 40.0
max_turntable_accel_rad_per_s2 = 10.0
max_supply_voltage_V = 3.0
max_supply_current_A = 3.2)";

std::string SimDevices(const std::string& cell = "", const std::string& turntable = "",
                       const std::string& supply = "", const std::string& power = "") {
  return R"([devices.load_cell]
kind = "force_torque"
uri = "sim://"
rate_Hz = 500
)" + cell +
         R"(
[devices.turntable]
kind = "turntable"
uri = "sim://"
)" + turntable +
         R"(
[devices.supply]
kind = "supply"
uri = "sim://"
publish_rate_Hz = 10
)" + supply +
         R"(
[devices.power]
kind = "power"
uri = "sim://"
)" + power +
         "\n";
}

// rest 1 s, then one step (rate, volts) of 2 s settle + 6 s measure.
std::string Schedule(double rate, double volts, double current_limit = 3.0) {
  return "[experiment]\nconfig = \"c\"\nrest_s = 1.0\nend_rest_s = 1.0\ncurrent_limit_A = " +
         std::to_string(current_limit) +
         "\n[[experiment.steps]]\nrate_rad_per_s = " + std::to_string(rate) +
         "\nvoltage_V = " + std::to_string(volts) + "\nsettle_s = 2.0\nmeasure_s = 6.0\n";
}

// Watches the control loop: the tick count, and when the safe stop began.
struct TickCounter final : RuntimeObserver {
  std::function<void(const LiveReadings&)> on_tick;
  int ticks = 0;
  int first_stopping_tick = -1;
  double stop_s = -1.0;  // runtime clock when the safe stop began
  void OnTick(const LiveReadings& live) override {
    ++ticks;
    if (live.stopping && first_stopping_tick < 0) {
      first_stopping_tick = ticks;
      stop_s = live.t_us * 1e-6;
    }
    if (on_tick) on_tick(live);
  }
};

struct Outcome {
  Status status;
  RuntimeSummary summary;
  Status create = Status::Ok();
};

Outcome RunText(const std::string& text, RuntimeOptions o = {},
                const BackendRegistry& registry = BackendRegistry::Default()) {
  bus::LcmBus bus("memq://");
  Outcome out;
  Result<RigFile> rig = ParseRigFile(text, "faults.toml");
  if (!rig.ok()) {
    out.create = rig.status();
    return out;
  }
  o.presence_window_s = 0.0;
  o.log = stderr;
  o.log_phases = false;
  auto rt = Runtime::Create(std::move(*rig), registry, &bus, o);
  if (!rt.ok()) {
    out.create = rt.status();
    return out;
  }
  out.status = (*rt)->Run(nullptr);
  out.summary = (*rt)->summary();
  return out;
}

bool Contains(const std::string& haystack, const std::string& needle) {
  return haystack.find(needle) != std::string::npos;
}

std::string GpdDevice(const std::string& path) {
  return "kind = \"supply\"\nuri = \"gpd3303://" + path +
         "\"\npublish_rate_Hz = 5\nreply_timeout_s = 0.5\n";
}

std::string WithGpd(const std::string& path) {
  std::string d = SimDevices();
  const std::string sim_supply =
      "[devices.supply]\nkind = \"supply\"\nuri = \"sim://\"\npublish_rate_Hz = 10\n";
  d.replace(d.find(sim_supply), sim_supply.size(), "[devices.supply]\n" + GpdDevice(path));
  return d;
}

// --- Before anything moves ---------------------------------------------------

TEST(RuntimePreflight, GpdCurrentLimitBeyondTheInstrumentIsRefusedBeforeAnythingMoves) {
  auto emu = Gpd3303Emulator::Start();
  ASSERT_TRUE(emu.ok()) << emu.status().ToString();
  std::string limits = kLimits;
  limits.replace(limits.find("max_supply_current_A = 3.2"), 26, "max_supply_current_A = 4.5");
  Outcome r = RunText(Rig(limits, WithGpd((*emu)->path()), Schedule(0.0, 2.0, 4.5), 1.0));
  ASSERT_TRUE(r.create.ok()) << r.create.ToString();
  ASSERT_FALSE(r.status.ok());
  EXPECT_TRUE(r.summary.preflight_refused);
  EXPECT_TRUE(Contains(
      r.status.message(),
      "supply 'supply' (GPD-3303S, independent): max_supply_current_A = 4.5 A is beyond the "
      "instrument's 0–3.2 A range on channel 1"))
      << r.status.message();
  // Nothing was set or switched on.
  EXPECT_FALSE((*emu)->output_on());
  EXPECT_NE((*emu)->set_current_A(1), 4.5);
  EXPECT_EQ(r.summary.start_utime, 0);
}

TEST(RuntimePreflight, GpdInParallelTrackingCarriesTwiceTheCurrentOnChannel1) {
  Gpd3303EmulatorOptions eo;
  eo.tracking = 2;
  auto emu = Gpd3303Emulator::Start(eo);
  ASSERT_TRUE(emu.ok()) << emu.status().ToString();
  std::string limits = kLimits;
  limits.replace(limits.find("max_supply_current_A = 3.2"), 26, "max_supply_current_A = 4.5");
  RuntimeOptions o;
  o.duration_s = 0.5;
  Outcome r = RunText(Rig(limits, WithGpd((*emu)->path()), "", 1.0), o);
  ASSERT_TRUE(r.create.ok()) << r.create.ToString();
  EXPECT_TRUE(r.status.ok()) << r.status.ToString();
  EXPECT_FALSE(r.summary.preflight_refused);
  EXPECT_EQ(r.summary.end_reason, EndReason::kDuration);
}

TEST(RuntimePreflight, SimSupplyRangeIsCheckedFromTheRigFileAlone) {
  std::string limits = kLimits;
  limits.replace(limits.find("max_supply_current_A = 3.2"), 26, "max_supply_current_A = 4.5");
  Outcome r = RunText(Rig(limits, SimDevices(), ""));
  ASSERT_FALSE(r.create.ok());
  EXPECT_TRUE(Contains(r.create.message(),
                       "max_supply_current_A = 4.5 A is beyond the instrument's 0–3.2 A range "
                       "on channel 1"))
      << r.create.message();
  // The same limit on a supply whose channels run in parallel is possible.
  RuntimeOptions o;
  o.duration_s = 0.2;
  Outcome p = RunText(Rig(limits, SimDevices("", "", "max_current_A = 6.4\n"), ""), o);
  EXPECT_TRUE(p.create.ok()) << p.create.ToString();
  EXPECT_TRUE(p.status.ok()) << p.status.ToString();
}

std::string WithOdrive(const std::string& path, const std::string& extra = "") {
  std::string d = SimDevices();
  const std::string sim_tt = "[devices.turntable]\nkind = \"turntable\"\nuri = \"sim://\"\n";
  d.replace(
      d.find(sim_tt), sim_tt.size(),
      "[devices.turntable]\nkind = \"turntable\"\nuri = \"odrive://" + path +
          "\"\nreply_timeout_s = 0.2\nwatchdog_timeout_s = 1.0\nstate_check_interval_s = 0.02\n"
          "stop_settle_timeout_s = 1.0\n" +
          extra);
  return d;
}

TEST(RuntimePreflight, OdriveVelocityLimitReadBackBoundsTheRigsRateLimit) {
  OdriveEmulatorOptions eo;
  eo.vel_limit_turns_per_s = 2.0;  // 12.566 rad/s at gear ratio 1
  auto emu = OdriveEmulator::Start(eo);
  ASSERT_TRUE(emu.ok()) << emu.status().ToString();
  Outcome r = RunText(Rig(kLimits, WithOdrive((*emu)->path()), Schedule(5.0, 1.0), 1.0));
  ASSERT_TRUE(r.create.ok()) << r.create.ToString();
  ASSERT_FALSE(r.status.ok());
  EXPECT_TRUE(r.summary.preflight_refused);
  EXPECT_TRUE(
      Contains(r.status.message(), "turntable 'turntable' (odrive://" + (*emu)->path() +
                                       "): max_turntable_rate_rad_per_s = 40 rad/s is beyond the "
                                       "instrument's velocity limit of 12.566 rad/s"))
      << r.status.message();
  EXPECT_EQ((*emu)->velocity_setpoint_turns_per_s(0), 0.0);  // only `v 0` was sent
  EXPECT_NE((*emu)->axis_state(0), 8);                       // never in closed loop
}

TEST(RuntimePreflight, ForceTripNeedsTheCellsRatedRangeAndAFractionOfIt) {
  Result<RigFile> over = ParseRigFile(
      Rig(kLimits, SimDevices(), "[trips]\nload_cell_force_fraction = 1.5\n"), "r.toml");
  ASSERT_FALSE(over.ok());
  EXPECT_TRUE(Contains(over.status().message(), "r.toml:")) << over.status().message();
  EXPECT_TRUE(Contains(over.status().message(),
                       "load_cell_force_fraction: 1.5 is beyond the cell's rated range"))
      << over.status().message();
  Result<RigFile> typo =
      ParseRigFile(Rig(kLimits, SimDevices(), "[trips]\nsupply_curent_A = 1.0\n"), "r.toml");
  ASSERT_FALSE(typo.ok());
  EXPECT_TRUE(Contains(typo.status().message(), "supply_curent_A")) << typo.status().message();
  Result<RigFile> lone =
      ParseRigFile(Rig(kLimits, SimDevices(), "[trips]\nturntable_rate_error_s = 1.0\n"), "r.toml");
  ASSERT_FALSE(lone.ok());
  EXPECT_TRUE(Contains(lone.status().message(), "needs turntable_rate_error_rad_per_s"))
      << lone.status().message();
}

// --- A device fault ends the run at once ----------------------------------------

TEST(RuntimeDeviceFault, RefusedSetpointOnTheGpdEndsTheRunAtOnce) {
  auto emu = Gpd3303Emulator::Start();
  ASSERT_TRUE(emu.ok()) << emu.status().ToString();
  (*emu)->InjectFault(Gpd3303Fault::kRefuseSetpoints);
  TickCounter ticks;
  RuntimeOptions o;
  o.observer = &ticks;
  // The step switches the supply on at 1 s; the schedule would last 10 s.
  Outcome r = RunText(Rig(kLimits, WithGpd((*emu)->path()), Schedule(0.0, 2.0), 1.0), o);
  ASSERT_TRUE(r.create.ok()) << r.create.ToString();
  ASSERT_TRUE(r.status.ok()) << r.status.ToString();
  EXPECT_EQ(r.summary.end_reason, EndReason::kDeviceFault);
  ASSERT_FALSE(r.summary.faults.empty());
  EXPECT_TRUE(Contains(r.summary.faults.front(), "supply: ")) << r.summary.faults.front();
  EXPECT_TRUE(Contains(r.summary.faults.front(), "the instrument ignored 'ISET1:3.000'"))
      << r.summary.faults.front();
  EXPECT_TRUE(Contains(r.summary.faults.front(), "Data out of range")) << r.summary.faults.front();
  // Found while the step was on, not at the end of the schedule.
  EXPECT_LT(r.summary.runtime_s, 4.0);
  EXPECT_LT(r.summary.steps_complete, 1);
  EXPECT_FALSE((*emu)->output_on());
}

// A real supply (driven by the runtime's worker thread) that refuses a
// current beyond its range before the wire, as the GPD-3303S driver does,
// and cannot tell its range beforehand.
class RangelessSupply final : public drivers::BenchSupply {
 public:
  RangelessSupply() : BenchSupply("rangeless") {}
  Result<std::string> Identify() override { return std::string("rangeless"); }
  Status SetVoltage(int, double) override { return Status::Ok(); }
  Status SetCurrentLimit(int channel, double current_A) override {
    if (current_A > 3.2) {
      return OutOfRangeError(
          fmt::format("rangeless: ISET{} setpoint {} A outside 0..3.2 A", channel, current_A));
    }
    return Status::Ok();
  }
  Status SetOutput(bool) override { return Status::Ok(); }
  Result<drivers::SupplyChannelState> ReadChannel(int channel) override {
    drivers::SupplyChannelState s;
    s.channel = channel;
    s.time.sample_utime = s.time.receive_utime = drivers::HostUtimeNow();
    return s;
  }
  int channel_count() const override { return 2; }

 protected:
  Status OnConfigure() override { return Status::Ok(); }
  Status OnStart() override { return Status::Ok(); }
  Status OnStop() override { return Status::Ok(); }
};

TEST(RuntimeDeviceFault, SetpointRefusedAsOutOfRangeEndsTheRunNotSilently) {
  BackendRegistry registry = BackendRegistry::Default();
  registry.Register(
      "rangeless", DeviceKind::kSupply,
      [](const DeviceSpec&, BackendContext&) -> Result<std::unique_ptr<drivers::LifecycleDevice>> {
        return std::unique_ptr<drivers::LifecycleDevice>(std::make_unique<RangelessSupply>());
      });
  std::string limits = kLimits;
  limits.replace(limits.find("max_supply_current_A = 3.2"), 26, "max_supply_current_A = 4.5");
  std::string devices = SimDevices();
  devices.replace(devices.find("uri = \"sim://\"\npublish_rate_Hz = 10"), 35,
                  "uri = \"rangeless://\"\npublish_rate_Hz = 5");
  TickCounter ticks;
  RuntimeOptions o;
  o.observer = &ticks;
  // In real time: the worker that applies the setpoint runs on the host's clock.
  Outcome r = RunText(Rig(limits, devices, Schedule(0.0, 2.0, 4.5), 1.0), o, registry);
  ASSERT_TRUE(r.create.ok()) << r.create.ToString();
  ASSERT_TRUE(r.status.ok()) << r.status.ToString();
  EXPECT_EQ(r.summary.end_reason, EndReason::kDeviceFault)
      << EndReasonName(r.summary.end_reason) << " after " << r.summary.runtime_s << " s";
  ASSERT_FALSE(r.summary.faults.empty());
  EXPECT_TRUE(Contains(r.summary.faults.front(),
                       "supply: rangeless: ISET1 setpoint 4.5 A outside 0..3.2 A"))
      << r.summary.faults.front();
  // The step began at 1 s; the schedule would have run on to 10 s.
  EXPECT_LT(ticks.stop_s, 3.0);
  EXPECT_EQ(r.summary.steps_complete, 0);
}

TEST(RuntimeDeviceFault, OdriveAxisErrorMidRunEndsTheRunWithinATickOfItsDetection) {
  auto emu = OdriveEmulator::Start();
  ASSERT_TRUE(emu.ok()) << emu.status().ToString();
  TickCounter ticks;
  std::atomic<int> tripped_at_tick{-1};
  ticks.on_tick = [&](const LiveReadings& live) {
    if (live.t_us > 2'000'000 && tripped_at_tick < 0) {
      (*emu)->TripAxis(0, 0x40);  // AXIS_ERROR_MOTOR_FAILED
      tripped_at_tick = ticks.ticks;
    }
  };
  RuntimeOptions o;
  o.observer = &ticks;
  Outcome r = RunText(Rig(kLimits, WithOdrive((*emu)->path()), Schedule(3.0, 1.0), 1.0), o);
  ASSERT_TRUE(r.create.ok()) << r.create.ToString();
  ASSERT_TRUE(r.status.ok()) << r.status.ToString();
  EXPECT_EQ(r.summary.end_reason, EndReason::kDeviceFault);
  ASSERT_FALSE(r.summary.faults.empty());
  EXPECT_TRUE(Contains(r.summary.faults.front(), "the axis left closed loop: state 1 ("))
      << r.summary.faults.front();
  EXPECT_TRUE(Contains(r.summary.faults.front(), "axis.error = 0x40")) << r.summary.faults.front();
  ASSERT_GT(tripped_at_tick, 0);
  ASSERT_GT(ticks.first_stopping_tick, 0);
  // The axis state is read every state_check_interval_s (0.02 s) with the
  // state at 50 Hz: a few ticks to see it, then the run ends at once. On a
  // loaded host ticks are skipped, never added, so this bound holds.
  std::fprintf(stderr, "ticks from the axis error to the safe stop: %d\n",
               ticks.first_stopping_tick - tripped_at_tick);
  EXPECT_LE(ticks.first_stopping_tick - tripped_at_tick, 10);
  EXPECT_LT(r.summary.runtime_s, 5.0);
}

// --- A fault stop ramps ----------------------------------------------------------

TEST(RuntimeFaultStop, OdriveRampsTheFaultStopItselfAtTheDecelerationLimit) {
  OdriveEmulatorOptions eo;
  eo.velocity_time_constant_s = 0.02;
  auto emu = OdriveEmulator::Start(eo);
  ASSERT_TRUE(emu.ok()) << emu.status().ToString();
  // 20 rad/s on a 10 rad/s² limit: a 2 s ramp down.
  const double limit_turns = 10.0 / (2.0 * std::numbers::pi);
  std::atomic<bool> done{false};
  std::mutex mu;
  std::vector<std::pair<double, double>> trace;  // (s, turns/s), after the fault
  std::atomic<bool> faulted{false};
  std::thread sampler([&] {
    const auto t0 = std::chrono::steady_clock::now();
    while (!done) {
      if (faulted) {
        // The model's own time: a sample taken while the emulator's thread
        // waited for the CPU is still exact for its time stamp.
        const auto [at, v] = (*emu)->velocity_sample(0);
        std::lock_guard lock(mu);
        const double t = std::chrono::duration<double>(at - t0).count();
        if (trace.empty() || t > trace.back().first) trace.emplace_back(t, v);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  });
  TickCounter ticks;
  ticks.on_tick = [&](const LiveReadings& live) {
    // At speed: feedback garbled three reads running (each read retried
    // once) faults the turntable.
    if (live.t_us > 4'500'000 && !faulted) {
      faulted = true;
      (*emu)->InjectFault(emulators::OdriveFault::kNanFeedback, 8);
    }
  };
  RuntimeOptions o;
  o.observer = &ticks;
  Outcome r = RunText(Rig(kLimits, WithOdrive((*emu)->path()), Schedule(20.0, 1.0), 1.0), o);
  done = true;
  sampler.join();
  ASSERT_TRUE(r.create.ok()) << r.create.ToString();
  ASSERT_TRUE(r.status.ok()) << r.status.ToString();
  EXPECT_EQ(r.summary.end_reason, EndReason::kDeviceFault);
  EXPECT_EQ((*emu)->input_mode(0), 2);  // INPUT_MODE_VEL_RAMP
  EXPECT_NEAR((*emu)->vel_ramp_rate_turns_per_s2(0), limit_turns, 1e-5);
  std::lock_guard lock(mu);
  ASSERT_GT(trace.size(), 20u);
  const double start = trace.front().second;
  EXPECT_GT(start, 0.8 * 20.0 / (2.0 * std::numbers::pi)) << "not at speed when the fault came";
  // Over every 50 ms window the speed falls no faster than the limit (1 %
  // for the float32 ramp rate), and it took the ramp's
  // time: a one-step `v 0` would stop it within 0.1 s.
  double worst = 0.0, stopped_at = -1.0, falling_at = -1.0;
  for (size_t i = 0; i < trace.size(); ++i) {
    for (size_t j = i + 1; j < trace.size(); ++j) {
      const double dt = trace[j].first - trace[i].first;
      if (dt < 0.05) continue;
      worst = std::max(worst, (trace[i].second - trace[j].second) / dt);
      break;
    }
    if (falling_at < 0.0 && trace[i].second < 0.99 * start)
      falling_at = trace[i].first - trace.front().first;
    if (stopped_at < 0.0 && std::abs(trace[i].second) < 0.01)
      stopped_at = trace[i].first - trace.front().first;
  }
  std::fprintf(stderr,
               "fault stop from %.3f turns/s: fastest deceleration %.3f turns/s² (limit %.3f), "
               "falling after %.2f s, "
               "stopped after %.2f s\n",
               start, worst, limit_turns, falling_at, stopped_at);
  // Stopped within the ramp's time of starting to fall (and some lag).
  EXPECT_LT(stopped_at - falling_at, start / limit_turns + 0.5);
  EXPECT_LE(worst, limit_turns * 1.01);
  EXPECT_GT(stopped_at < 0.0 ? 10.0 : stopped_at, 0.8 * start / limit_turns);
  // Idle at the end: the last request has no reply, so it is waited for.
  for (int i = 0; i < 400 && (*emu)->axis_state(0) != 1; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  EXPECT_EQ((*emu)->axis_state(0), 1);
}

// --- Trips on measured values ------------------------------------------------------

TEST(RuntimeTrips, SupplyOvercurrentStopsTheRun) {
  const std::string devices = SimDevices("", "", "fault_at_s = 2.0\nfault_current_A = 3.5\n");
  Outcome r =
      RunText(Rig(kLimits, devices, Schedule(0.0, 2.0) + "[trips]\nsupply_current_A = 3.0\n"));
  ASSERT_TRUE(r.create.ok()) << r.create.ToString();
  ASSERT_TRUE(r.status.ok()) << r.status.ToString();
  EXPECT_EQ(r.summary.end_reason, EndReason::kDeviceFault);
  ASSERT_FALSE(r.summary.faults.empty());
  EXPECT_EQ(r.summary.faults.front(),
            "supply: trip: channel 1 current 3.500 A is beyond trips.supply_current_A = 3 A");
  EXPECT_NEAR(r.summary.runtime_s, 2.0, 0.25);
}

TEST(RuntimeTrips, SupplyVoltageReadBackBeyondTheTripStopsTheRun) {
  Outcome r =
      RunText(Rig(kLimits, SimDevices(), Schedule(0.0, 2.0) + "[trips]\nsupply_voltage_V = 1.5\n"));
  ASSERT_TRUE(r.create.ok()) << r.create.ToString();
  EXPECT_EQ(r.summary.end_reason, EndReason::kDeviceFault);
  ASSERT_FALSE(r.summary.faults.empty());
  EXPECT_TRUE(Contains(r.summary.faults.front(),
                       "supply: trip: channel 1 voltage 2.000 V is beyond "
                       "trips.supply_voltage_V = 1.5 V"))
      << r.summary.faults.front();
  EXPECT_LT(r.summary.runtime_s, 1.5);
}

TEST(RuntimeTrips, LoadCellForceSpikeAsAFractionOfTheRatedRangeStopsTheRun) {
  const std::string devices = SimDevices("fault_at_s = 2.0\nfault_force_N = 300\n");
  TickCounter ticks;
  RuntimeOptions o;
  o.observer = &ticks;
  Outcome r = RunText(
      Rig(kLimits, devices, Schedule(5.0, 1.0) + "[trips]\nload_cell_force_fraction = 0.5\n"), o);
  ASSERT_TRUE(r.create.ok()) << r.create.ToString();
  EXPECT_EQ(r.summary.end_reason, EndReason::kDeviceFault);
  ASSERT_FALSE(r.summary.faults.empty());
  EXPECT_TRUE(Contains(r.summary.faults.front(), "load_cell: trip: Fz = 30"))
      << r.summary.faults.front();
  EXPECT_TRUE(Contains(r.summary.faults.front(),
                       "is beyond trips.load_cell_force_fraction = 0.5 of the rated 500 N"))
      << r.summary.faults.front();
  EXPECT_NEAR(ticks.stop_s, 2.0, 0.03);  // the tick after the spike's first sample
}

TEST(RuntimeTrips, LoadCellTorqueTripUsesTheConfiguredRatedRange) {
  const std::string devices =
      SimDevices("rated_torque_Nm = 1.0\nfault_at_s = 1.5\nfault_torque_Nm = 0.6\n");
  Outcome r = RunText(
      Rig(kLimits, devices, Schedule(5.0, 1.0) + "[trips]\nload_cell_torque_fraction = 0.5\n"));
  ASSERT_TRUE(r.create.ok()) << r.create.ToString();
  EXPECT_EQ(r.summary.end_reason, EndReason::kDeviceFault);
  ASSERT_FALSE(r.summary.faults.empty());
  EXPECT_TRUE(Contains(r.summary.faults.front(), "load_cell: trip: Tz = 0.6"))
      << r.summary.faults.front();
  EXPECT_TRUE(Contains(r.summary.faults.front(), "of the rated 1 N·m")) << r.summary.faults.front();
}

TEST(RuntimeTrips, StalledTurntableDepartingFromTheCommandStopsTheRun) {
  const std::string devices = SimDevices("", "fault_at_s = 4.0\nfault_stall = true\n");
  TickCounter ticks;
  RuntimeOptions o;
  o.observer = &ticks;
  Outcome r = RunText(
      Rig(kLimits, devices,
          Schedule(10.0, 1.0) +
              "[trips]\nturntable_rate_error_rad_per_s = 4.0\nturntable_rate_error_s = 0.5\n"),
      o);
  ASSERT_TRUE(r.create.ok()) << r.create.ToString();
  EXPECT_EQ(r.summary.end_reason, EndReason::kDeviceFault);
  ASSERT_FALSE(r.summary.faults.empty());
  EXPECT_TRUE(Contains(r.summary.faults.front(), "turntable: trip: speed "))
      << r.summary.faults.front();
  EXPECT_TRUE(Contains(r.summary.faults.front(), "departs from the command 10.000 rad/s"))
      << r.summary.faults.front();
  EXPECT_TRUE(Contains(r.summary.faults.front(),
                       "beyond trips.turntable_rate_error_rad_per_s = 4 rad/s for 0.5 s"))
      << r.summary.faults.front();
  // The stall begins at 4 s; the speed falls past the 4 rad/s band within
  // about 0.15 s and must stay out for 0.5 s.
  EXPECT_GT(ticks.stop_s, 4.5);
  EXPECT_LT(ticks.stop_s, 5.0);
}

TEST(RuntimeTrips, PowerModuleOvercurrentStopsTheRun) {
  const std::string devices = SimDevices("", "", "", "fault_at_s = 2.5\nfault_current_A = 5.0\n");
  Outcome r =
      RunText(Rig(kLimits, devices, Schedule(0.0, 2.0) + "[trips]\npower_current_A = 4.0\n"));
  ASSERT_TRUE(r.create.ok()) << r.create.ToString();
  EXPECT_EQ(r.summary.end_reason, EndReason::kDeviceFault);
  ASSERT_FALSE(r.summary.faults.empty());
  EXPECT_EQ(r.summary.faults.front(),
            "power: trip: current 5.000 A is beyond trips.power_current_A = 4 A");
  EXPECT_NEAR(r.summary.runtime_s, 2.5, 0.1);
}

TEST(RuntimeTrips, EveryTripSetOnAHealthyRunLetsItComplete) {
  const std::string trips = R"([trips]
supply_current_A = 3.1
supply_voltage_V = 2.5
load_cell_force_fraction = 0.5
load_cell_torque_fraction = 0.5
turntable_rate_error_rad_per_s = 4.0
turntable_rate_error_s = 0.5
power_current_A = 3.1
)";
  Outcome r = RunText(Rig(kLimits, SimDevices(), Schedule(10.0, 2.0) + trips));
  ASSERT_TRUE(r.create.ok()) << r.create.ToString();
  ASSERT_TRUE(r.status.ok()) << r.status.ToString();
  EXPECT_EQ(r.summary.end_reason, EndReason::kCompleted);
  EXPECT_TRUE(r.summary.faults.empty()) << r.summary.faults.front();
}

}  // namespace
}  // namespace samara::runtime
