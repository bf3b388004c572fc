// The runtime's safe stop reads every actuator back before the rig may be
// called safe (RuntimeSummary::safe_state_confirmed / unconfirmed), and an
// ODrive whose device watchdog is off is refused before anything moves
// unless the run opted in (--allow-odrive-watchdog-off).
#include <atomic>
#include <string>

#include <gtest/gtest.h>

#include "drivers/odrive/odrive_turntable.h"
#include "drivers/runtime/backend_registry.h"
#include "drivers/runtime/rig_file.h"
#include "drivers/runtime/runtime.h"
#include "lib/bus/lcm_bus.h"

namespace samara::runtime {
namespace {

// A sim rig as fast as possible with one powered step; `turntable_extra`
// and `supply_extra` go into those devices' tables.
std::string RigText(const std::string& turntable_extra, const std::string& supply_extra) {
  return R"([rig]
name = "test"
[limits]
max_turntable_rate_rad_per_s = 40.0
max_turntable_accel_rad_per_s2 = 10.0
max_supply_voltage_V = 3.0
max_supply_current_A = 3.2
command_timeout_s = 0.5
[devices.turntable]
kind = "turntable"
uri = "sim://"
publish_rate_Hz = 50
)" + turntable_extra + R"(
[devices.supply]
kind = "supply"
uri = "sim://"
publish_rate_Hz = 10
)" + supply_extra + R"(
[sim]
payload = "hil"
time_scale = 0
seed = 99
[sim.wing]
r_m = [0.03, 0.15, 0.30]
chord_m = [0.05, 0.085, 0.04]
beta_deg = 20
[experiment]
rest_s = 0.5
end_rest_s = 0.5
[[experiment.steps]]
rate_rad_per_s = 5.0
voltage_V = 1.5
settle_s = 1.0
measure_s = 4.0
)";
}

RuntimeSummary RunRig(const std::string& text) {
  bus::LcmBus bus("memq://");
  Result<RigFile> rig = ParseRigFile(text, "test.toml");
  EXPECT_TRUE(rig.ok()) << rig.status().ToString();
  if (!rig.ok()) return {};
  auto rt = Runtime::Create(std::move(*rig), BackendRegistry::Default(), &bus, {});
  EXPECT_TRUE(rt.ok()) << rt.status().ToString();
  if (!rt.ok()) return {};
  Status s = (*rt)->Run(nullptr);
  EXPECT_TRUE(s.ok()) << s.ToString();
  return (*rt)->summary();
}

TEST(SafeState, EveryActuatorReadBackSafeIsConfirmed) {
  const RuntimeSummary s = RunRig(RigText("", ""));
  EXPECT_EQ(s.end_reason, EndReason::kCompleted);
  EXPECT_TRUE(s.safe_state_confirmed);
  EXPECT_TRUE(s.unconfirmed.empty()) << s.unconfirmed.front();
}

TEST(SafeState, SupplyThatStopsAnsweringIsNotCalledSafe) {
  // Silent after 2 s of readings at 10 Hz: mid-step, with the output on.
  const RuntimeSummary s = RunRig(RigText("", "fault_stop_after_reads = 20"));
  EXPECT_EQ(s.end_reason, EndReason::kDeviceFault);
  EXPECT_FALSE(s.safe_state_confirmed);
  ASSERT_EQ(s.unconfirmed.size(), 1u);
  EXPECT_EQ(s.unconfirmed[0],
            "could not confirm 'supply' (sim://) is off: supply: no reply (device stopped answering). "
            "Switch it off by hand.");
}

TEST(SafeState, TurntableThatStopsAnsweringIsNotCalledStopped) {
  // Silent after 2 s of feedback at 50 Hz.
  const RuntimeSummary s = RunRig(RigText("fault_stop_after_reads = 100", ""));
  EXPECT_EQ(s.end_reason, EndReason::kDeviceFault);
  EXPECT_FALSE(s.safe_state_confirmed);
  ASSERT_EQ(s.unconfirmed.size(), 1u);
  EXPECT_NE(s.unconfirmed[0].find("could not confirm 'turntable' (sim://) has stopped: "), std::string::npos)
      << s.unconfirmed[0];
  EXPECT_NE(s.unconfirmed[0].find("Stop it by hand."), std::string::npos) << s.unconfirmed[0];
}

TEST(SafeState, StopBeforeTheDevicesStartConfirmsNothingAndListsNothing) {
  bus::LcmBus bus("memq://");
  Result<RigFile> rig = ParseRigFile(RigText("", ""), "test.toml");
  ASSERT_TRUE(rig.ok());
  auto rt = Runtime::Create(std::move(*rig), BackendRegistry::Default(), &bus, {});
  ASSERT_TRUE(rt.ok());
  std::atomic<bool> stop{true};
  ASSERT_TRUE((*rt)->Run(&stop).ok());
  EXPECT_FALSE((*rt)->summary().safe_state_confirmed);
  EXPECT_TRUE((*rt)->summary().unconfirmed.empty());
}

// An ODrive rig (nothing is opened at Create).
std::string OdriveRig(const std::string& turntable_keys) {
  return R"([rig]
name = "odrive"
[limits]
max_turntable_rate_rad_per_s = 10.0
max_turntable_accel_rad_per_s2 = 5.0
max_supply_voltage_V = 3.0
max_supply_current_A = 3.0
command_timeout_s = 0.5
[devices.turntable]
kind = "turntable"
uri = "odrive:///dev/ttyACM0"
)" + turntable_keys + "\n";
}

Result<std::unique_ptr<Runtime>> Create(const std::string& text, bool allow) {
  static bus::LcmBus bus("memq://");
  Result<RigFile> rig = ParseRigFile(text, "odrive.toml");
  EXPECT_TRUE(rig.ok()) << rig.status().ToString();
  if (!rig.ok()) return rig.status();
  RuntimeOptions o;
  o.allow_odrive_watchdog_off = allow;
  return Runtime::Create(std::move(*rig), BackendRegistry::Default(), &bus, o);
}

TEST(OdriveWatchdogOptIn, DeviceWatchdogOffIsRefusedNamingTheDeviceAndTheFlag) {
  for (const char* keys : {"watchdog_timeout_s = 0", "allow_host_watchdog_only = true"}) {
    auto rt = Create(OdriveRig(keys), false);
    ASSERT_FALSE(rt.ok()) << keys;
    EXPECT_EQ(rt.status().code(), StatusCode::kFailedPrecondition);
    const std::string& m = rt.status().message();
    EXPECT_NE(m.find("device 'turntable' (odrive:///dev/ttyACM0)"), std::string::npos) << m;
    EXPECT_NE(m.find("--allow-odrive-watchdog-off"), std::string::npos) << m;
    EXPECT_NE(m.find(std::string(keys).substr(0, std::string(keys).find(' '))), std::string::npos) << m;
    EXPECT_NE(m.find("nothing was moved"), std::string::npos) << m;
    EXPECT_TRUE(Create(OdriveRig(keys), true).ok()) << keys;
  }
}

TEST(OdriveWatchdogOptIn, AnArmedDeviceWatchdogNeedsNoOptIn) {
  EXPECT_TRUE(Create(OdriveRig(""), false).ok());
  EXPECT_TRUE(Create(OdriveRig("watchdog_timeout_s = 0.3"), false).ok());
}

TEST(OdriveWatchdogOptIn, DeviceWatchdogOffReasonFromTheSettingsTable) {
  using drivers::odrive::DeviceWatchdogOffReason;
  Result<std::string> off = DeviceWatchdogOffReason("odrive:///dev/ttyACM0", toml::table{{"watchdog_timeout_s", 0.0}});
  ASSERT_TRUE(off.ok());
  EXPECT_NE(off->find("watchdog_timeout_s = 0"), std::string::npos);
  Result<std::string> on = DeviceWatchdogOffReason("odrive:///dev/ttyACM0", toml::table{});
  ASSERT_TRUE(on.ok());
  EXPECT_TRUE(on->empty());
  EXPECT_FALSE(DeviceWatchdogOffReason("odrive:///dev/ttyACM0", toml::table{{"no_such_key", 1}}).ok());
}

}  // namespace
}  // namespace samara::runtime
