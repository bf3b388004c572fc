// `samara doctor` FAILs an ODrive whose settings leave its device watchdog
// off, naming the key and the opt-in flag, from the rig file alone (no
// board needed); an armed one passes.
#include <string>

#include <gtest/gtest.h>

#include "drivers/doctor/doctor.h"
#include "drivers/runtime/rig_file.h"

namespace samara::doctor {
namespace {

std::vector<Check> Doctor(const std::string& turntable_keys) {
  const std::string text = R"([rig]
name = "odrive"
[limits]
max_turntable_rate_rad_per_s = 10.0
max_turntable_accel_rad_per_s2 = 5.0
max_supply_voltage_V = 3.0
max_supply_current_A = 3.0
command_timeout_s = 0.5
[devices.turntable]
kind = "turntable"
uri = "odrive:///dev/samara-no-such-odrive"
)" + turntable_keys + "\n";
  Result<runtime::RigFile> rig = runtime::ParseRigFile(text, "odrive.toml");
  EXPECT_TRUE(rig.ok()) << rig.status().ToString();
  if (!rig.ok()) return {};
  DoctorOptions o;
  o.lcm_url = "memq://";
  o.read_clock = [] { return Result<ClockState>(ClockState{true, 0.0, 0.0, 0.0}); };
  return RunDoctor(*rig, o);
}

const Check* Find(const std::vector<Check>& checks, const std::string& check) {
  for (const Check& c : checks) {
    if (c.device == "turntable" && c.check == check) return &c;
  }
  return nullptr;
}

TEST(DoctorOdriveWatchdog, DeviceWatchdogOffFails) {
  for (const char* keys : {"watchdog_timeout_s = 0", "allow_host_watchdog_only = true"}) {
    const std::vector<Check> checks = Doctor(keys);
    const Check* c = Find(checks, "watchdog");
    ASSERT_NE(c, nullptr) << keys;
    EXPECT_EQ(c->status, Verdict::kFail) << c->message;
    EXPECT_NE(c->message.find(std::string(keys).substr(0, std::string(keys).find(' '))), std::string::npos)
        << c->message;
    EXPECT_NE(c->message.find("--allow-odrive-watchdog-off"), std::string::npos) << c->message;
  }
}

TEST(DoctorOdriveWatchdog, ArmedDeviceWatchdogPasses) {
  const std::vector<Check> checks = Doctor("watchdog_timeout_s = 0.5");
  const Check* c = Find(checks, "watchdog");
  ASSERT_NE(c, nullptr);
  EXPECT_EQ(c->status, Verdict::kPass) << c->message;
}

}  // namespace
}  // namespace samara::doctor
