#include "drivers/gpd3303/gpd3303_supply.h"

#include <cmath>
#include <thread>

#include <gtest/gtest.h>

#include "test/emulators/gpd3303/gpd3303_emulator.h"

namespace samara::drivers::gpd3303 {
namespace {

using emulators::Gpd3303Emulator;
using emulators::Gpd3303EmulatorOptions;
using emulators::Gpd3303Fault;
using std::chrono::milliseconds;

// The emulator and the driver both run the instrument's real response
// times (70/80/400 ms). At a tenth of them the emulator's busy windows were
// a few ms, within the scheduling delay of a loaded host, which faked
// dropped commands and late replies (seen under load).
constexpr double kScale = 1.0;

// The reply timeout is generous: a reply that always comes costs no time
// however long the driver is prepared to wait; tests that inject silence
// wait it out.
toml::table TestSettings() {
  return toml::table{{"reply_timeout_s", 0.5}, {"response_time_scale", kScale}};
}

Gpd3303EmulatorOptions TestEmulator() {
  Gpd3303EmulatorOptions o;
  o.time_scale = kScale;
  return o;
}

class Gpd3303SupplyTest : public ::testing::Test {
 protected:
  void StartEmulator(Gpd3303EmulatorOptions options = TestEmulator()) {
    auto e = Gpd3303Emulator::Start(options);
    ASSERT_TRUE(e.ok()) << e.status().ToString();
    emulator_ = std::move(*e);
  }
  void MakeDriver(const toml::table& settings = TestSettings()) {
    auto d = CreateGpd3303Supply("gpd3303://" + emulator_->path(), settings);
    ASSERT_TRUE(d.ok()) << d.status().ToString();
    driver_ = std::move(*d);
  }
  void ConfigureAndStart(toml::table settings = TestSettings(),
                         Gpd3303EmulatorOptions options = TestEmulator()) {
    StartEmulator(options);
    MakeDriver(settings);
    Status s = driver_->Configure();
    ASSERT_TRUE(s.ok()) << s.ToString();
    ASSERT_TRUE(driver_->Start().ok());
  }
  Gpd3303Supply& supply() { return static_cast<Gpd3303Supply&>(*driver_); }

  std::unique_ptr<Gpd3303Emulator> emulator_;
  std::unique_ptr<BenchSupply> driver_;
};

TEST_F(Gpd3303SupplyTest, ConfigureIdentifiesTheInstrument) {
  ConfigureAndStart();
  EXPECT_EQ(supply().identity().model, "GPD-3303S");
  EXPECT_EQ(supply().identity().serial, "EM000001");
  EXPECT_EQ(driver_->channel_count(), 2);
  Result<std::string> id = driver_->Identify();
  ASSERT_TRUE(id.ok());
  EXPECT_EQ(*id, "GW INSTEK,GPD-3303S,SN:EM000001,V1.00");
  EXPECT_EQ(emulator_->dropped_commands(), 0u);
  EXPECT_EQ(emulator_->rejected_commands(), 0u);
}

TEST_F(Gpd3303SupplyTest, RefusesAnotherInstrument) {
  for (const char* identity : {"GW INSTEK,GPD-4303S,SN:EM000002,V1.00",
                               "KORAD KA3005P V5.8 SN:03379314"}) {
    Gpd3303EmulatorOptions options = TestEmulator();
    options.identity = identity;
    StartEmulator(options);
    MakeDriver();
    Status s = driver_->Configure();
    EXPECT_FALSE(s.ok()) << identity;
    EXPECT_TRUE(s.code() == StatusCode::kFailedPrecondition ||
                s.code() == StatusCode::kInvalidArgument) << s.ToString();
    EXPECT_EQ(driver_->state(), LifecycleState::kFault);
  }
}

TEST_F(Gpd3303SupplyTest, SetpointsAreRoundedVerifiedAndReadBack) {
  ConfigureAndStart();
  ASSERT_TRUE(driver_->SetVoltage(1, 5.0004).ok());
  ASSERT_TRUE(driver_->SetCurrentLimit(1, 1.0).ok());
  EXPECT_DOUBLE_EQ(emulator_->set_voltage_V(1), 5.0);
  EXPECT_DOUBLE_EQ(emulator_->set_current_A(1), 1.0);
  // Channel 2 into current limit: 12 V on 10 Ω would need 1.2 A.
  ASSERT_TRUE(driver_->SetVoltage(2, 12.0).ok());
  ASSERT_TRUE(driver_->SetCurrentLimit(2, 0.5).ok());
  ASSERT_TRUE(driver_->SetOutput(true).ok());
  EXPECT_TRUE(emulator_->output_on());

  Result<SupplyChannelState> c1 = driver_->ReadChannel(1);
  ASSERT_TRUE(c1.ok()) << c1.status().ToString();
  EXPECT_EQ(c1->channel, 1);
  EXPECT_DOUBLE_EQ(c1->set_voltage_V, 5.0);
  EXPECT_DOUBLE_EQ(c1->set_current_A, 1.0);
  EXPECT_DOUBLE_EQ(c1->measured_voltage_V, 5.0);
  EXPECT_DOUBLE_EQ(c1->measured_current_A, 0.5);
  EXPECT_TRUE(c1->output_on);
  EXPECT_LE(c1->time.sample_utime, c1->time.receive_utime);

  Result<SupplyChannelState> c2 = driver_->ReadChannel(2);
  ASSERT_TRUE(c2.ok());
  EXPECT_DOUBLE_EQ(c2->measured_voltage_V, 5.0);  // CC: 0.5 A · 10 Ω
  EXPECT_DOUBLE_EQ(c2->measured_current_A, 0.5);
  EXPECT_EQ(driver_->counters().samples, 2u);
  // The pacing kept the instrument from dropping a single command.
  EXPECT_EQ(emulator_->dropped_commands(), 0u);
}

TEST_F(Gpd3303SupplyTest, RejectsBadSetpointsBeforeTheWire) {
  ConfigureAndStart();
  const uint64_t before = emulator_->commands();
  EXPECT_EQ(driver_->SetVoltage(1, 32.5).code(), StatusCode::kOutOfRange);
  EXPECT_EQ(driver_->SetVoltage(1, -1.0).code(), StatusCode::kOutOfRange);
  EXPECT_EQ(driver_->SetCurrentLimit(2, 3.3).code(), StatusCode::kOutOfRange);
  EXPECT_EQ(driver_->SetVoltage(1, std::nan("")).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(driver_->SetCurrentLimit(1, INFINITY).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(driver_->SetVoltage(3, 1.0).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(driver_->ReadChannel(0).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(emulator_->commands(), before);
  EXPECT_TRUE(driver_->SetVoltage(1, 32.0).ok());
  EXPECT_TRUE(driver_->SetCurrentLimit(1, 3.2).ok());
}

TEST_F(Gpd3303SupplyTest, OutputNeedsActiveAndStopTurnsItOff) {
  StartEmulator();
  MakeDriver();
  EXPECT_EQ(driver_->SetVoltage(1, 1.0).code(), StatusCode::kFailedPrecondition);
  ASSERT_TRUE(driver_->Configure().ok());
  EXPECT_EQ(driver_->SetOutput(true).code(), StatusCode::kFailedPrecondition);
  EXPECT_FALSE(emulator_->output_on());
  ASSERT_TRUE(driver_->Start().ok());
  ASSERT_TRUE(driver_->SetOutput(true).ok());
  EXPECT_TRUE(emulator_->output_on());
  ASSERT_TRUE(driver_->Stop().ok());
  EXPECT_FALSE(emulator_->output_on());
  EXPECT_FALSE(supply().status().output_on);
  // Idempotent, and also from the configured state.
  ASSERT_TRUE(driver_->Stop().ok());
  EXPECT_FALSE(emulator_->output_on());
}

TEST_F(Gpd3303SupplyTest, FaultTurnsTheOutputsOff) {
  ConfigureAndStart();
  ASSERT_TRUE(driver_->SetOutput(true).ok());
  driver_->Fault(UnavailableError("test: the runtime gave up"));
  EXPECT_FALSE(emulator_->output_on());
}

TEST_F(Gpd3303SupplyTest, StopRetriesWhenTheFirstOut0IsLost) {
  ConfigureAndStart();
  ASSERT_TRUE(driver_->SetOutput(true).ok());
  emulator_->InjectFault(Gpd3303Fault::kSilent, 1);  // swallows the first OUT0
  ASSERT_TRUE(driver_->Stop().ok());
  EXPECT_FALSE(emulator_->output_on());
}

struct Variant {
  ReplyTerminator terminator;
  StatusBitOrder order;
  bool unit_suffix;
  int baud;
};

class Gpd3303VariantTest : public Gpd3303SupplyTest,
                           public ::testing::WithParamInterface<Variant> {};

TEST_P(Gpd3303VariantTest, WorksWithEveryFirmwareVariant) {
  const Variant v = GetParam();
  Gpd3303EmulatorOptions options = TestEmulator();
  options.terminator = v.terminator;
  options.status_bit_order = v.order;
  options.unit_suffix = v.unit_suffix;
  options.baud = v.baud;
  toml::table settings = TestSettings();
  settings.insert_or_assign("status_bit_order", StatusBitOrderName(v.order));
  settings.insert_or_assign("baud", v.baud);
  ConfigureAndStart(settings, options);
  EXPECT_EQ(supply().status().baud, v.baud);
  ASSERT_TRUE(driver_->SetVoltage(1, 3.3).ok());
  ASSERT_TRUE(driver_->SetCurrentLimit(1, 2.0).ok());
  ASSERT_TRUE(driver_->SetOutput(true).ok());
  EXPECT_TRUE(supply().status().output_on);
  EXPECT_EQ(supply().status().tracking, TrackingMode::kIndependent);
  Result<SupplyChannelState> c = driver_->ReadChannel(1);
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_DOUBLE_EQ(c->measured_voltage_V, 3.3);
  EXPECT_DOUBLE_EQ(c->measured_current_A, 0.33);
  ASSERT_TRUE(driver_->Stop().ok());
  EXPECT_FALSE(supply().status().output_on);
  EXPECT_EQ(driver_->counters().malformed, 0u);
}

INSTANTIATE_TEST_SUITE_P(
    Variants, Gpd3303VariantTest,
    ::testing::Values(Variant{ReplyTerminator::kCr, StatusBitOrder::kManual, true, 9600},
                      Variant{ReplyTerminator::kCrLf, StatusBitOrder::kManual, false, 57600},
                      Variant{ReplyTerminator::kCr, StatusBitOrder::kReversed, false, 115200},
                      Variant{ReplyTerminator::kCrLf, StatusBitOrder::kReversed, true, 9600}));

TEST_F(Gpd3303SupplyTest, WrongBitOrderSettingIsCaughtAtConfigure) {
  for (StatusBitOrder device : {StatusBitOrder::kManual, StatusBitOrder::kReversed}) {
    Gpd3303EmulatorOptions options = TestEmulator();
    options.status_bit_order = device;
    StartEmulator(options);
    toml::table settings = TestSettings();
    settings.insert_or_assign(
        "status_bit_order",
        StatusBitOrderName(device == StatusBitOrder::kManual ? StatusBitOrder::kReversed
                                                             : StatusBitOrder::kManual));
    MakeDriver(settings);
    Status s = driver_->Configure();
    EXPECT_FALSE(s.ok());
    EXPECT_NE(s.message().find("status_bit_order"), std::string::npos) << s.ToString();
  }
}

TEST_F(Gpd3303SupplyTest, OldFirmwareStatusFormAndItsTwoLinesAreHandled) {
  // Firmware below about 2.00 (libsigrok): "%1u %1u %1u %1u %1u X %1u X"
  // and two more lines. Neither may pass for a later reply.
  for (ReplyTerminator term : {ReplyTerminator::kCr, ReplyTerminator::kCrLf}) {
    Gpd3303EmulatorOptions options = TestEmulator();
    options.legacy_status = true;
    options.terminator = term;
    options.identity = "GW INSTEK,GPD-3303S,SN:EM000002,V1.10";
    ConfigureAndStart(TestSettings(), options);
    EXPECT_TRUE(supply().status().legacy_form);
    EXPECT_FALSE(supply().status().baud.has_value());
    ASSERT_TRUE(driver_->SetVoltage(1, 2.5).ok());
    ASSERT_TRUE(driver_->SetCurrentLimit(1, 1.0).ok());
    ASSERT_TRUE(driver_->SetOutput(true).ok());  // verified through the old form
    EXPECT_TRUE(supply().status().output_on);
    EXPECT_TRUE(emulator_->output_on());
    Result<SupplyChannelState> c = driver_->ReadChannel(1);
    ASSERT_TRUE(c.ok()) << c.status().ToString();
    EXPECT_DOUBLE_EQ(c->measured_voltage_V, 2.5);
    ASSERT_TRUE(driver_->Stop().ok());
    EXPECT_FALSE(emulator_->output_on());
    EXPECT_EQ(driver_->counters().malformed, 0u);
    EXPECT_EQ(driver_->counters().timeouts, 0u);
  }
}

// Sets in a row without read-back: paced, all land and none is dropped;
// with the driver told the instrument is 100 times faster than it is, some
// are dropped. The unpaced case sends sixteen, so that a loaded host cannot
// hide the drops by delaying the emulator's thread until every one of them
// is already waiting (waiting lines count as arrived in time).
TEST_F(Gpd3303SupplyTest, PacingIsWhatKeepsCommandsFromBeingDropped) {
  for (double driver_scale : {kScale, 0.01}) {
    SCOPED_TRACE(driver_scale);
    StartEmulator();  // the instrument's real busy times
    toml::table settings = TestSettings();
    settings.insert_or_assign("response_time_scale", driver_scale);
    settings.insert_or_assign("verify_setpoints", false);
    MakeDriver(settings);
    ASSERT_TRUE(driver_->Configure().ok());
    ASSERT_TRUE(driver_->SetVoltage(1, 5.0).ok());
    ASSERT_TRUE(driver_->SetCurrentLimit(1, 1.5).ok());
    ASSERT_TRUE(driver_->SetVoltage(2, 6.0).ok());
    ASSERT_TRUE(driver_->SetCurrentLimit(2, 2.5).ok());
    const bool paced = driver_scale == kScale;
    // Unpaced: 200 sets ≈ 0.15 s, many times the unit's busy window, so
    // some land inside one even when the emulator's thread starts late.
    for (int i = 0; !paced && i < 200; ++i) ASSERT_TRUE(driver_->SetVoltage(2, 6.0).ok());
    // The last command is still being worked off for one response time;
    // on a loaded host the emulator's thread may need longer still, so
    // wait for the outcome instead of a fixed time. Dropped commands never
    // land, however long one waits.
    auto landed = [&] {
      return emulator_->set_voltage_V(1) == 5.0 && emulator_->set_current_A(1) == 1.5 &&
             emulator_->set_voltage_V(2) == 6.0 && emulator_->set_current_A(2) == 2.5;
    };
    const auto give_up = std::chrono::steady_clock::now() + milliseconds(2000);
    std::this_thread::sleep_for(milliseconds(100));
    while (!landed() && std::chrono::steady_clock::now() < give_up) {
      std::this_thread::sleep_for(milliseconds(10));
    }
    if (paced) {
      EXPECT_TRUE(landed());
      EXPECT_EQ(emulator_->dropped_commands(), 0u);
    } else {
      EXPECT_GT(emulator_->dropped_commands(), 0u);
    }
  }
}

TEST_F(Gpd3303SupplyTest, ReadingsArePolledAtMostAt10Hz) {
  ConfigureAndStart();
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < 5; ++i) ASSERT_TRUE(driver_->ReadChannel(1).ok());
  // Four intervals of 100 ms, scaled like the emulator's timing.
  EXPECT_GE(std::chrono::steady_clock::now() - t0, milliseconds(static_cast<int>(400 * kScale)));
}

TEST_F(Gpd3303SupplyTest, FrontPanelOutputKeyIsSeenWithinTheStatusInterval) {
  toml::table settings = TestSettings();
  settings.insert_or_assign("status_interval_s", 0.05);
  ConfigureAndStart(settings);
  Result<SupplyChannelState> c = driver_->ReadChannel(1);
  ASSERT_TRUE(c.ok());
  EXPECT_FALSE(c->output_on);
  emulator_->PressOutputKey();
  std::this_thread::sleep_for(milliseconds(60));
  c = driver_->ReadChannel(1);
  ASSERT_TRUE(c.ok());
  EXPECT_TRUE(c->output_on);
}

// --- Faults --------------------------------------------------------------

TEST_F(Gpd3303SupplyTest, StaleBytesAreFlushedBeforeAQuery) {
  ConfigureAndStart();
  ASSERT_TRUE(driver_->SetVoltage(1, 7.0).ok());
  ASSERT_TRUE(driver_->SetCurrentLimit(1, 1.0).ok());
  ASSERT_TRUE(driver_->SetOutput(true).ok());
  emulator_->SendUnsolicited("31.999V\r\n0.001A\r\n");
  std::this_thread::sleep_for(milliseconds(20));
  Result<SupplyChannelState> c = driver_->ReadChannel(1);
  ASSERT_TRUE(c.ok());
  EXPECT_DOUBLE_EQ(c->measured_voltage_V, 7.0);
  EXPECT_DOUBLE_EQ(c->measured_current_A, 0.7);
  EXPECT_EQ(driver_->counters().malformed, 0u);
}

TEST_F(Gpd3303SupplyTest, OneBadReplyIsRetriedOnce) {
  ConfigureAndStart();
  for (Gpd3303Fault fault : {Gpd3303Fault::kGarbage, Gpd3303Fault::kNanReading,
                             Gpd3303Fault::kOutOfRange, Gpd3303Fault::kPartialLine,
                             Gpd3303Fault::kSilent}) {
    SCOPED_TRACE(static_cast<int>(fault));
    const DeviceCounters before = driver_->counters();
    emulator_->InjectFault(fault, 1);
    Result<SupplyChannelState> c = driver_->ReadChannel(1);
    ASSERT_TRUE(c.ok()) << c.status().ToString();
    EXPECT_DOUBLE_EQ(c->measured_voltage_V, 0.0);  // outputs off: a real 0, read twice
    const DeviceCounters after = driver_->counters();
    EXPECT_EQ(after.malformed + after.timeouts, before.malformed + before.timeouts + 1);
  }
}

TEST_F(Gpd3303SupplyTest, PersistentFaultsAreSpecificErrors) {
  ConfigureAndStart();
  struct Case {
    Gpd3303Fault fault;
    StatusCode code;
  };
  for (Case k : {Case{Gpd3303Fault::kGarbage, StatusCode::kInvalidArgument},
                 Case{Gpd3303Fault::kNanReading, StatusCode::kOutOfRange},
                 Case{Gpd3303Fault::kOutOfRange, StatusCode::kOutOfRange},
                 Case{Gpd3303Fault::kPartialLine, StatusCode::kDeadlineExceeded},
                 Case{Gpd3303Fault::kSilent, StatusCode::kDeadlineExceeded}}) {
    SCOPED_TRACE(static_cast<int>(k.fault));
    const uint64_t samples = driver_->counters().samples;
    emulator_->InjectFault(k.fault);
    Result<SupplyChannelState> c = driver_->ReadChannel(1);
    EXPECT_EQ(c.status().code(), k.code) << c.status().ToString();
    EXPECT_EQ(driver_->counters().samples, samples);
    emulator_->ClearFaults();
    ASSERT_TRUE(driver_->ReadChannel(1).ok());
  }
}

TEST_F(Gpd3303SupplyTest, LateReplyIsAnsweredByTheRetry) {
  ConfigureAndStart();
  ASSERT_TRUE(driver_->SetVoltage(1, 2.5).ok());
  ASSERT_TRUE(driver_->SetCurrentLimit(1, 1.0).ok());
  ASSERT_TRUE(driver_->SetOutput(true).ok());
  // Past the reply timeout T (80 ms response + 500 ms), so the first attempt
  // times out whatever the load; well within the retry's window (to 2T),
  // so the late reply answers it even when the emulator's thread runs late.
  emulator_->InjectFault(Gpd3303Fault::kDelayed, 1, milliseconds(750));
  Result<SupplyChannelState> c = driver_->ReadChannel(1);
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_DOUBLE_EQ(c->measured_voltage_V, 2.5);
  EXPECT_DOUBLE_EQ(c->measured_current_A, 0.25);
  EXPECT_GE(driver_->counters().timeouts, 1u);
  // The extra reply left behind is flushed before the next query.
  c = driver_->ReadChannel(1);
  ASSERT_TRUE(c.ok());
  EXPECT_DOUBLE_EQ(c->measured_voltage_V, 2.5);
  EXPECT_DOUBLE_EQ(c->measured_current_A, 0.25);
}

TEST_F(Gpd3303SupplyTest, IgnoredSetpointIsReportedWithTheInstrumentsError) {
  ConfigureAndStart();
  emulator_->InjectFault(Gpd3303Fault::kSilent, 1);  // the VSET is lost
  Status s = driver_->SetVoltage(1, 9.0);
  EXPECT_EQ(s.code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(s.message().find("VSET1:9.000"), std::string::npos) << s.message();
  EXPECT_TRUE(driver_->SetVoltage(1, 9.0).ok());
}

TEST_F(Gpd3303SupplyTest, SilentInstrumentFailsConfigure) {
  StartEmulator();
  emulator_->InjectFault(Gpd3303Fault::kSilent);
  MakeDriver();
  Status s = driver_->Configure();
  EXPECT_EQ(s.code(), StatusCode::kDeadlineExceeded) << s.ToString();
  EXPECT_NE(s.message().find("*IDN?"), std::string::npos);
  EXPECT_EQ(driver_->state(), LifecycleState::kFault);
}

TEST_F(Gpd3303SupplyTest, UnpluggedInstrumentIsUnavailable) {
  ConfigureAndStart();
  emulator_.reset();
  EXPECT_EQ(driver_->ReadChannel(1).status().code(), StatusCode::kUnavailable);
  (void)driver_->Stop();
}

TEST_F(Gpd3303SupplyTest, MissingPortIsNotFound) {
  auto d = CreateGpd3303Supply("gpd3303:///dev/samara-no-such-gpd", TestSettings());
  ASSERT_TRUE(d.ok());
  EXPECT_EQ((*d)->Configure().code(), StatusCode::kNotFound);
}

// --- Settings --------------------------------------------------------------

TEST(Gpd3303SettingsTest, DefaultsUriAndErrors) {
  Result<Gpd3303Settings> s = ParseGpd3303Settings("gpd3303:///dev/ttyUSB0", toml::table{});
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->device_path, "/dev/ttyUSB0");
  EXPECT_EQ(s->baud, 9600);
  // The manual's order (libsigrok, PyGPD3303S) by default.
  EXPECT_EQ(s->status_bit_order, StatusBitOrder::kManual);
  EXPECT_TRUE(s->verify_setpoints);
  EXPECT_DOUBLE_EQ(s->response_time_scale, 1.0);

  s = ParseGpd3303Settings("gpd3303:///dev/ttyUSB1?baud=115200",
                           toml::table{{"status_bit_order", "manual"}, {"kind", "supply"}});
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_EQ(s->baud, 115200);
  EXPECT_EQ(s->status_bit_order, StatusBitOrder::kManual);

  EXPECT_EQ(ParseGpd3303Settings("gpd3303:///dev/ttyUSB0?baud=38400", {}).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(
      ParseGpd3303Settings("gpd3303:///dev/ttyUSB0", toml::table{{"status_bit_order", "reversed"}})
          ->status_bit_order,
      StatusBitOrder::kReversed);
  EXPECT_EQ(ParseGpd3303Settings("gpd3303:///dev/ttyUSB0", toml::table{{"status_bit_order", "lsb"}})
                .status()
                .code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(ParseGpd3303Settings("gpd3303:///dev/ttyUSB0",
                                 toml::table{{"response_time_scale", 2.0}}).status().code(),
            StatusCode::kOutOfRange);
  EXPECT_EQ(ParseGpd3303Settings("gpd3303:///dev/ttyUSB0", toml::table{{"volts", 5}})
                .status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(ParseGpd3303Settings("odrive:///dev/ttyUSB0", {}).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(ParseGpd3303Settings("gpd3303:///dev/ttyUSB0?baud=9600", toml::table{{"baud", 57600}})
                .status().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace samara::drivers::gpd3303
