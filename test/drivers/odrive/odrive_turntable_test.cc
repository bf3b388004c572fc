#include "drivers/odrive/odrive_turntable.h"

#include <cmath>
#include <numbers>
#include <thread>

#include <gtest/gtest.h>

#include "test/emulators/odrive/odrive_emulator.h"

namespace samara::drivers::odrive {
namespace {

using emulators::OdriveEmulator;
using emulators::OdriveEmulatorOptions;
using emulators::OdriveFault;
using std::chrono::milliseconds;
constexpr double kTwoPi = 2.0 * std::numbers::pi;

// The emulator handles a line some time after the driver wrote it.
template <typename Pred>
bool Eventually(Pred pred) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(1);
  while (!pred()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(milliseconds(1));
  }
  return true;
}

// Short timeouts keep every fault case well under a second.
toml::table FastSettings() {
  return toml::table{{"reply_timeout_s", 0.05},      {"watchdog_timeout_s", 1.0},
                     {"state_check_interval_s", 0.0001}, {"stop_settle_timeout_s", 0.5},
                     {"closed_loop_timeout_s", 0.5}};
}

class OdriveTurntableTest : public ::testing::Test {
 protected:
  void StartEmulator(OdriveEmulatorOptions options = {}) {
    auto e = OdriveEmulator::Start(options);
    ASSERT_TRUE(e.ok()) << e.status().ToString();
    emulator_ = std::move(*e);
  }
  void MakeDriver(const toml::table& settings, std::string query = "") {
    auto d = CreateOdriveTurntable("odrive://" + emulator_->path() + query, settings);
    ASSERT_TRUE(d.ok()) << d.status().ToString();
    driver_ = std::move(*d);
  }
  void ConfigureAndStart(toml::table settings = FastSettings(), OdriveEmulatorOptions options = {}) {
    StartEmulator(options);
    MakeDriver(settings);
    ASSERT_TRUE(driver_->Configure().ok()) << driver_->last_fault().ToString();
    Status s = driver_->Start();
    ASSERT_TRUE(s.ok()) << s.ToString();
  }
  OdriveTurntable& odrive() { return static_cast<OdriveTurntable&>(*driver_); }

  std::unique_ptr<OdriveEmulator> emulator_;
  std::unique_ptr<TurntableDriver> driver_;
};

TEST_F(OdriveTurntableTest, ConfigureArmsWatchdogAndStartEntersClosedLoop) {
  StartEmulator();
  MakeDriver(FastSettings());
  ASSERT_TRUE(driver_->Configure().ok()) << driver_->last_fault().ToString();
  EXPECT_EQ(odrive().firmware().ToString(), "0.5.6");
  EXPECT_TRUE(emulator_->watchdog_enabled(0));
  EXPECT_NEAR(emulator_->watchdog_timeout_s(0), 1.0, 1e-6);
  EXPECT_EQ(emulator_->axis_state(0), static_cast<int>(AxisState::kIdle));
  ASSERT_TRUE(driver_->Start().ok());
  EXPECT_EQ(emulator_->axis_state(0), static_cast<int>(AxisState::kClosedLoopControl));
  EXPECT_EQ(emulator_->checksummed_lines(), 0u);
}

TEST_F(OdriveTurntableTest, CommandRateSpinsThePlatformThroughTheGear) {
  toml::table settings = FastSettings();
  settings.insert_or_assign("gear_ratio", 0.5);  // two motor turns per platform turn
  ConfigureAndStart(settings);
  ASSERT_TRUE(driver_->CommandRate(kTwoPi).ok());  // one platform turn per second
  EXPECT_TRUE(Eventually([&] { return emulator_->velocity_setpoint_turns_per_s(0) == 2.0; }));
  std::this_thread::sleep_for(milliseconds(150));  // 7.5 time constants
  Result<TurntableState> s = driver_->ReadState();
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_EQ(s->fault_flags, kTurntableFaultNone);
  EXPECT_NEAR(s->rate_rad_per_s, kTwoPi, 0.01 * kTwoPi);
  EXPECT_DOUBLE_EQ(s->commanded_rate_rad_per_s, kTwoPi);
  // angle = motor turns · 2π · gear; the emulator moved on a little since.
  const double motor_turns = emulator_->position_turns(0);
  EXPECT_GT(s->angle_rad, 0.5);
  EXPECT_LE(s->angle_rad, motor_turns * kTwoPi * 0.5 + 1e-6);
  EXPECT_LE(s->time.sample_utime, s->time.receive_utime);
  EXPECT_EQ(driver_->counters().samples, 1u);
  EXPECT_EQ(driver_->counters().malformed, 0u);
}

TEST_F(OdriveTurntableTest, NegativeGearFlipsTheDirection) {
  toml::table settings = FastSettings();
  settings.insert_or_assign("gear_ratio", -1.0);
  ConfigureAndStart(settings);
  ASSERT_TRUE(driver_->CommandRate(1.0).ok());
  EXPECT_TRUE(Eventually([&] {
    return std::abs(emulator_->velocity_setpoint_turns_per_s(0) + 1.0 / kTwoPi) < 1e-6;
  }));
  std::this_thread::sleep_for(milliseconds(120));
  Result<TurntableState> s = driver_->ReadState();
  ASSERT_TRUE(s.ok());
  EXPECT_NEAR(s->rate_rad_per_s, 1.0, 0.01);
}

TEST_F(OdriveTurntableTest, ChecksummedTraffic) {
  toml::table settings = FastSettings();
  settings.insert_or_assign("use_checksum", true);
  ConfigureAndStart(settings);
  ASSERT_TRUE(driver_->CommandRate(3.0).ok());
  Result<TurntableState> s = driver_->ReadState();
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->fault_flags, kTurntableFaultNone);
  EXPECT_GT(emulator_->lines_received(), 10u);
  EXPECT_EQ(emulator_->checksummed_lines(), emulator_->lines_received());
  EXPECT_EQ(emulator_->checksum_failures(), 0u);
}

TEST_F(OdriveTurntableTest, DeviceWatchdogExpiresWhenCommandsStop) {
  toml::table settings = FastSettings();
  settings.insert_or_assign("watchdog_timeout_s", 0.2);
  ConfigureAndStart(settings);
  ASSERT_TRUE(driver_->CommandRate(2.0).ok());
  std::this_thread::sleep_for(milliseconds(100));
  EXPECT_EQ(emulator_->axis_state(0), static_cast<int>(AxisState::kClosedLoopControl));
  // No command for longer than watchdog_timeout_s = 0.2 s. ReadState's `f`
  // does not feed the watchdog.
  for (int i = 0; i < 6; ++i) {
    std::this_thread::sleep_for(milliseconds(50));
    ASSERT_TRUE(driver_->ReadState().ok());
  }
  EXPECT_EQ(emulator_->watchdog_expiries(), 1u);
  EXPECT_EQ(emulator_->axis_state(0), static_cast<int>(AxisState::kIdle));
  EXPECT_NE(emulator_->axis_error(0) & kAxisErrorWatchdogExpired, 0u);
  Result<TurntableState> s = driver_->ReadState();
  ASSERT_TRUE(s.ok());
  EXPECT_NE(s->fault_flags & kTurntableFaultDevice, 0u);
  EXPECT_NE(s->fault_flags & kTurntableFaultWatchdog, 0u);
  // An axis out of closed loop is a device fault, naming its error.
  EXPECT_EQ(driver_->state(), LifecycleState::kFault);
  EXPECT_NE(driver_->last_fault().message().find(
                "the axis left closed loop: state 1 (idle), axis.error = 0x800"),
            std::string::npos)
      << driver_->last_fault().message();
  // After the operator's reset, configure and start clear the error and
  // close the loop again.
  ASSERT_TRUE(driver_->Stop().ok());
  ASSERT_TRUE(driver_->Reset().ok());
  ASSERT_TRUE(driver_->Configure().ok());
  ASSERT_TRUE(driver_->Start().ok());
  EXPECT_EQ(emulator_->axis_state(0), static_cast<int>(AxisState::kClosedLoopControl));
  s = driver_->ReadState();
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->fault_flags, kTurntableFaultNone);
}

TEST_F(OdriveTurntableTest, RegularCommandsKeepTheWatchdogFed) {
  toml::table settings = FastSettings();
  settings.insert_or_assign("watchdog_timeout_s", 0.2);
  ConfigureAndStart(settings);
  for (int i = 0; i < 10; ++i) {
    ASSERT_TRUE(driver_->CommandRate(1.0).ok());
    std::this_thread::sleep_for(milliseconds(50));
  }
  EXPECT_EQ(emulator_->watchdog_expiries(), 0u);
  EXPECT_EQ(emulator_->axis_state(0), static_cast<int>(AxisState::kClosedLoopControl));
}

TEST_F(OdriveTurntableTest, StopBrakesToZeroThenIdlesAndIsIdempotent) {
  ConfigureAndStart();
  ASSERT_TRUE(driver_->CommandRate(5.0).ok());
  std::this_thread::sleep_for(milliseconds(100));
  ASSERT_TRUE(driver_->Stop().ok());
  EXPECT_EQ(driver_->state(), LifecycleState::kConfigured);
  EXPECT_TRUE(Eventually([&] { return emulator_->axis_state(0) == static_cast<int>(AxisState::kIdle); }));
  EXPECT_EQ(emulator_->velocity_setpoint_turns_per_s(0), 0.0);
  // It braked under the speed loop before going idle.
  EXPECT_LT(std::abs(emulator_->velocity_turns_per_s(0)) * kTwoPi, 0.05);
  ASSERT_TRUE(driver_->Stop().ok());
  EXPECT_TRUE(Eventually([&] { return emulator_->axis_state(0) == static_cast<int>(AxisState::kIdle); }));
  Result<TurntableState> s = driver_->ReadState();
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->commanded_rate_rad_per_s, 0.0);
  EXPECT_EQ(driver_->CommandRate(1.0).code(), StatusCode::kFailedPrecondition);
}

TEST_F(OdriveTurntableTest, RejectsNonFiniteAndOverMaximumBeforeTheWire) {
  ConfigureAndStart();
  const uint64_t before = emulator_->velocity_commands();
  EXPECT_EQ(driver_->CommandRate(std::nan("")).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(driver_->CommandRate(INFINITY).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(driver_->CommandRate(kTwoPi * (kOdriveV3.max_velocity_turns_per_s + 1)).code(),
            StatusCode::kOutOfRange);
  EXPECT_EQ(emulator_->velocity_commands(), before);
  EXPECT_TRUE(driver_->CommandRate(kTwoPi * kOdriveV3.max_velocity_turns_per_s).ok());
}

TEST_F(OdriveTurntableTest, CommandBeforeStartIsRefused) {
  StartEmulator();
  MakeDriver(FastSettings());
  EXPECT_EQ(driver_->CommandRate(1.0).code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(driver_->ReadState().status().code(), StatusCode::kFailedPrecondition);
  ASSERT_TRUE(driver_->Configure().ok());
  EXPECT_EQ(driver_->CommandRate(1.0).code(), StatusCode::kFailedPrecondition);
}

// --- Faults --------------------------------------------------------------

TEST_F(OdriveTurntableTest, OneGarbageReplyIsRetried) {
  ConfigureAndStart();
  for (OdriveFault fault : {OdriveFault::kGarbage, OdriveFault::kGarbagePrefix}) {
    const DeviceCounters before = driver_->counters();
    emulator_->InjectFault(fault, 1);
    Result<TurntableState> s = driver_->ReadState();
    ASSERT_TRUE(s.ok());
    EXPECT_EQ(s->fault_flags & kTurntableFaultNoFeedback, 0u);
    EXPECT_TRUE(std::isfinite(s->rate_rad_per_s));
    EXPECT_EQ(driver_->counters().malformed, before.malformed + 1);
    EXPECT_EQ(driver_->counters().samples, before.samples + 1);
  }
}

TEST_F(OdriveTurntableTest, PersistentFaultsFlagNoFeedbackAndNeverReadZero) {
  toml::table settings = FastSettings();
  settings.insert_or_assign("use_checksum", true);
  ConfigureAndStart(settings);
  for (OdriveFault fault : {OdriveFault::kGarbage, OdriveFault::kBadChecksum,
                            OdriveFault::kNanFeedback, OdriveFault::kHugeFeedback,
                            OdriveFault::kPartialLine, OdriveFault::kSilent}) {
    SCOPED_TRACE(static_cast<int>(fault));
    ASSERT_TRUE(driver_->CommandRate(0.5).ok());  // keeps the watchdog fed
    const DeviceCounters before = driver_->counters();
    emulator_->InjectFault(fault);
    Result<TurntableState> s = driver_->ReadState();
    ASSERT_TRUE(s.ok()) << s.status().ToString();
    EXPECT_NE(s->fault_flags & kTurntableFaultNoFeedback, 0u);
    EXPECT_TRUE(std::isnan(s->rate_rad_per_s));
    EXPECT_TRUE(std::isnan(s->angle_rad));
    const DeviceCounters after = driver_->counters();
    EXPECT_EQ(after.samples, before.samples);
    EXPECT_GE(after.malformed + after.timeouts, before.malformed + before.timeouts + 2);
    emulator_->ClearFaults();
    // Feedback returns once the fault clears: within a few reads, as a
    // reply may miss the tests' 50 ms timeout on a loaded host.
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(3);
    do {
      ASSERT_TRUE(driver_->CommandRate(0.5).ok());
      s = driver_->ReadState();
      ASSERT_TRUE(s.ok());
    } while (s->fault_flags != kTurntableFaultNone && std::chrono::steady_clock::now() < until);
    EXPECT_EQ(s->fault_flags, kTurntableFaultNone);
    EXPECT_TRUE(std::isfinite(s->rate_rad_per_s));
  }
}

TEST_F(OdriveTurntableTest, SilentDeviceCountsTimeouts) {
  ConfigureAndStart();
  emulator_->InjectFault(OdriveFault::kSilent);
  const uint64_t before = driver_->counters().timeouts;
  Result<TurntableState> s = driver_->ReadState();
  ASSERT_TRUE(s.ok());
  EXPECT_NE(s->fault_flags & kTurntableFaultNoFeedback, 0u);
  EXPECT_GE(driver_->counters().timeouts, before + 2);  // the query and its retry
  // Stop still returns (the commands go out; nobody answers the feedback).
  const auto t0 = std::chrono::steady_clock::now();
  (void)driver_->Stop();
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(2));
}

TEST_F(OdriveTurntableTest, LateReplyIsDrainedAndTheRetryGetsItsOwn) {
  ConfigureAndStart();
  ASSERT_TRUE(driver_->CommandRate(1.0).ok());
  // 80 ms late: past the 50 ms reply timeout, inside the drain that follows.
  emulator_->InjectFault(OdriveFault::kDelayed, 1, milliseconds(80));
  Result<TurntableState> s = driver_->ReadState();
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->fault_flags, kTurntableFaultNone);
  EXPECT_EQ(driver_->counters().timeouts, 1u);
  EXPECT_EQ(driver_->counters().malformed, 0u);
}

TEST_F(OdriveTurntableTest, VeryLateReplyFlagsOnceThenTheProtocolIsBackInStep) {
  ConfigureAndStart();
  ASSERT_TRUE(driver_->CommandRate(1.0).ok());
  emulator_->InjectFault(OdriveFault::kDelayed, 1, milliseconds(300));
  Result<TurntableState> s = driver_->ReadState();
  ASSERT_TRUE(s.ok());
  EXPECT_NE(s->fault_flags & kTurntableFaultNoFeedback, 0u);
  // The stale `pos vel` line never passes for an axis state or a later
  // feedback: the following reads are clean.
  for (int i = 0; i < 3; ++i) {
    s = driver_->ReadState();
    ASSERT_TRUE(s.ok());
    EXPECT_EQ(s->fault_flags, kTurntableFaultNone) << i;
    EXPECT_NEAR(s->rate_rad_per_s, 1.0, 0.02);
  }
}

TEST_F(OdriveTurntableTest, AxisTrippedOutOfClosedLoopIsADeviceFault) {
  ConfigureAndStart();
  emulator_->TripAxis(0, 0x1);  // not the watchdog
  Result<TurntableState> s = driver_->ReadState();
  ASSERT_TRUE(s.ok());
  EXPECT_NE(s->fault_flags & kTurntableFaultDevice, 0u);
  EXPECT_EQ(s->fault_flags & kTurntableFaultWatchdog, 0u);
}

TEST_F(OdriveTurntableTest, UnpluggedDeviceIsUnavailable) {
  ConfigureAndStart();
  emulator_.reset();  // closes the pty master
  Result<TurntableState> s = driver_->ReadState();
  EXPECT_EQ(s.status().code(), StatusCode::kUnavailable) << s.status().ToString();
  (void)driver_->Stop();
}

TEST_F(OdriveTurntableTest, ConfigureFailsCleanlyOnASilentDevice) {
  StartEmulator();
  emulator_->InjectFault(OdriveFault::kSilent);
  MakeDriver(FastSettings());
  Status s = driver_->Configure();
  EXPECT_EQ(s.code(), StatusCode::kDeadlineExceeded) << s.ToString();
  EXPECT_NE(s.message().find("fw_version_major"), std::string::npos) << s.message();
  EXPECT_EQ(driver_->state(), LifecycleState::kFault);
}

TEST_F(OdriveTurntableTest, MissingDeviceIsNotFound) {
  auto d = CreateOdriveTurntable("odrive:///dev/samara-no-such-odrive", FastSettings());
  ASSERT_TRUE(d.ok());
  EXPECT_EQ((*d)->Configure().code(), StatusCode::kNotFound);
}

// --- Firmware 0.4.x ------------------------------------------------------

TEST_F(OdriveTurntableTest, LegacyFirmwareNeedsCountsPerRev) {
  StartEmulator({.firmware = {0, 4, 12}});
  MakeDriver(FastSettings());
  Status s = driver_->Configure();
  EXPECT_EQ(s.code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(s.message().find("counts_per_rev"), std::string::npos) << s.message();
}

TEST_F(OdriveTurntableTest, LegacyFirmwareRefusesWithoutHostWatchdogConsent) {
  StartEmulator({.firmware = {0, 4, 12}});
  toml::table settings = FastSettings();
  settings.insert_or_assign("counts_per_rev", 8192.0);
  MakeDriver(settings);
  Status s = driver_->Configure();
  EXPECT_EQ(s.code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(s.message().find("allow_host_watchdog_only"), std::string::npos) << s.message();
}

TEST_F(OdriveTurntableTest, LegacyFirmwareSpeaksCounts) {
  toml::table settings = FastSettings();
  settings.insert_or_assign("counts_per_rev", 8192.0);
  settings.insert_or_assign("allow_host_watchdog_only", true);
  ConfigureAndStart(settings, {.firmware = {0, 4, 12}});
  EXPECT_TRUE(odrive().firmware().uses_encoder_counts());
  ASSERT_TRUE(driver_->CommandRate(kTwoPi).ok());  // 1 turn/s = 8192 counts/s on the wire
  EXPECT_TRUE(Eventually([&] { return std::abs(emulator_->velocity_setpoint_turns_per_s(0) - 1.0) < 1e-9; }));
  std::this_thread::sleep_for(milliseconds(120));
  Result<TurntableState> s = driver_->ReadState();
  ASSERT_TRUE(s.ok());
  EXPECT_NEAR(s->rate_rad_per_s, kTwoPi, 0.01 * kTwoPi);
  // No device watchdog: commands stop and the axis keeps spinning, which is
  // exactly why configure demanded the operator's consent.
  std::this_thread::sleep_for(milliseconds(300));
  EXPECT_EQ(emulator_->axis_state(0), static_cast<int>(AxisState::kClosedLoopControl));
  EXPECT_EQ(emulator_->watchdog_expiries(), 0u);
  ASSERT_TRUE(driver_->Stop().ok());
  EXPECT_TRUE(Eventually([&] { return emulator_->axis_state(0) == static_cast<int>(AxisState::kIdle); }));
  // 0.4.x has neither `f` nor `u`: not one was sent, so no "unknown
  // command" was ever in the way of a reply.
  EXPECT_EQ(emulator_->commands('f'), 0u);
  EXPECT_EQ(emulator_->commands('u'), 0u);
  EXPECT_GT(emulator_->commands('r'), 0u);
  EXPECT_EQ(odrive().late_replies(), 0u);
}

TEST_F(OdriveTurntableTest, LegacyUnprintableValueIsARefusalNotGarbage) {
  // The 0.4.x firmware prints a property into a 10-byte buffer and answers
  // "not implemented" when the value does not fit: 8192.000000 counts/s.
  toml::table settings = FastSettings();
  settings.insert_or_assign("counts_per_rev", 8192.0);
  settings.insert_or_assign("allow_host_watchdog_only", true);
  ConfigureAndStart(settings, {.firmware = {0, 4, 12}, .max_property_chars = 9});
  ASSERT_TRUE(driver_->CommandRate(kTwoPi).ok());
  std::this_thread::sleep_for(milliseconds(120));
  const uint64_t reads_before = emulator_->commands('r');
  Result<TurntableState> s = driver_->ReadState();
  ASSERT_TRUE(s.ok());
  EXPECT_NE(s->fault_flags & kTurntableFaultNoFeedback, 0u);
  EXPECT_TRUE(std::isnan(s->rate_rad_per_s));
  EXPECT_TRUE(std::isnan(s->angle_rad));
  // A refusal: counted as one, never retried, never taken for a bad number.
  EXPECT_GE(odrive().refusals(), 1u);
  EXPECT_EQ(driver_->counters().malformed, 0u);
  EXPECT_LE(emulator_->commands('r') - reads_before, 3u);  // pos, then vel refused, then state
}

TEST_F(OdriveTurntableTest, LateUnknownCommandIsNeverTheAnswerToTheNextQuery) {
  ConfigureAndStart();
  ASSERT_TRUE(driver_->CommandRate(1.0).ok());
  std::this_thread::sleep_for(milliseconds(100));
  // A late "unknown command" (an earlier line's answer) comes just before
  // the reply to the feedback query, then before an axis-state reply.
  emulator_->InjectFault(OdriveFault::kLateUnknownCommand, 2);
  for (int i = 0; i < 3; ++i) {
    Result<TurntableState> s = driver_->ReadState();
    ASSERT_TRUE(s.ok());
    EXPECT_EQ(s->fault_flags, kTurntableFaultNone) << i;
    EXPECT_NEAR(s->rate_rad_per_s, 1.0, 0.02) << i;
  }
  EXPECT_EQ(odrive().late_replies(), 2u);
  EXPECT_EQ(odrive().refusals(), 0u);
  EXPECT_EQ(driver_->counters().malformed, 0u);
}

// --- Position unwrapping ---------------------------------------------------

TEST_F(OdriveTurntableTest, UnwrapsACircularPosition) {
  toml::table settings = FastSettings();
  settings.insert_or_assign("position_wrap_turns", 1.0);
  settings.insert_or_assign("state_check_interval_s", 10.0);
  ConfigureAndStart(settings, {.position_wrap_turns = 1.0});
  emulator_->set_position_turns(0, 0.9);
  ASSERT_TRUE(driver_->ReadState().ok());
  // Backwards at 1 turn/s for 1.6 s: from 0.9 through 0 to about -0.7.
  // Unwrapping needs less than half a turn between two reads; at 1 turn/s
  // that is a 0.5 s stall of this thread, which a loaded CI machine's
  // scheduler does not reach (at 4 turns/s, 125 ms did, once).
  double angle = 0.0;
  for (int i = 0; i < 80; ++i) {
    ASSERT_TRUE(driver_->CommandRate(-kTwoPi * 1.0).ok());
    std::this_thread::sleep_for(milliseconds(20));
    Result<TurntableState> s = driver_->ReadState();
    ASSERT_TRUE(s.ok());
    angle = s->angle_rad;
  }
  // Continuous motor turns times 2π: well below 0 although the device only
  // ever reported [0, 1).
  const double truth = emulator_->position_turns(0) * kTwoPi;
  EXPECT_LT(angle, -kTwoPi * 0.2);
  EXPECT_NEAR(angle, truth, 0.5);
}

// --- Settings --------------------------------------------------------------

TEST(OdriveSettingsTest, UriQueryAndTable) {
  Result<OdriveSettings> s = ParseOdriveSettings(
      "odrive:///dev/ttyACM0?baud=57600&axis=1",
      toml::table{{"gear_ratio", 0.1}, {"use_checksum", true}, {"kind", "turntable"},
                  {"uri", "odrive:///dev/ttyACM0"}, {"publish_rate_Hz", 50.0}});
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_EQ(s->device_path, "/dev/ttyACM0");
  EXPECT_EQ(s->baud, 57600);
  EXPECT_EQ(s->axis, 1);
  EXPECT_DOUBLE_EQ(s->gear_ratio, 0.1);
  EXPECT_TRUE(s->use_checksum);
  EXPECT_DOUBLE_EQ(s->watchdog_timeout_s, 0.5);
  EXPECT_FALSE(s->counts_per_rev.has_value());
}

TEST(OdriveSettingsTest, Errors) {
  const toml::table none;
  EXPECT_EQ(ParseOdriveSettings("serial:///dev/ttyACM0", none).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(ParseOdriveSettings("odrive://", none).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(ParseOdriveSettings("odrive:///dev/ttyACM0?axis=2", none).status().code(),
            StatusCode::kOutOfRange);
  EXPECT_EQ(ParseOdriveSettings("odrive:///dev/ttyACM0?bogus=1", none).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(ParseOdriveSettings("odrive:///dev/ttyACM0?baud", none).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(ParseOdriveSettings("odrive:///dev/ttyACM0?baud=12345", none).status().code(),
            StatusCode::kInvalidArgument);
  // The URI and the table disagree.
  EXPECT_EQ(ParseOdriveSettings("odrive:///dev/ttyACM0?axis=1", toml::table{{"axis", 0}})
                .status().code(), StatusCode::kInvalidArgument);
  EXPECT_TRUE(ParseOdriveSettings("odrive:///dev/ttyACM0?axis=1", toml::table{{"axis", 1}}).ok());
  // A typo must not pass silently.
  Result<OdriveSettings> typo = ParseOdriveSettings("odrive:///dev/ttyACM0",
                                                    toml::table{{"gear_ratoi", 0.1}});
  EXPECT_EQ(typo.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(typo.status().message().find("gear_ratoi"), std::string::npos);
  EXPECT_EQ(ParseOdriveSettings("odrive:///dev/ttyACM0", toml::table{{"gear_ratio", 0.0}})
                .status().code(), StatusCode::kOutOfRange);
  EXPECT_EQ(ParseOdriveSettings("odrive:///dev/ttyACM0", toml::table{{"use_checksum", 1}})
                .status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(ParseOdriveSettings("odrive:///dev/ttyACM0", toml::table{{"counts_per_rev", -5}})
                .status().code(), StatusCode::kOutOfRange);
}

TEST(OdriveSettingsTest, ErrorsNameTheRigFilePosition) {
  toml::table rig = toml::parse(std::string_view("[devices.turntable]\nkind = \"turntable\"\naxis = \"zero\"\n"),
                                std::string_view("rig.toml"));
  Result<OdriveSettings> s =
      ParseOdriveSettings("odrive:///dev/ttyACM0", *rig["devices"]["turntable"].as_table());
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.status().message().find("rig.toml:3:"), std::string::npos) << s.status().ToString();
}

}  // namespace
}  // namespace samara::drivers::odrive
