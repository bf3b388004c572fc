#include "drivers/power_module/power_module_sensor.h"

#include <chrono>
#include <cmath>
#include <memory>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <atomic>
#include <functional>

#include "drivers/io/net/udp_socket.h"

#include "test/emulators/power_module/power_module_emulator.h"

namespace samara::power_module {
namespace {

using emulators::PowerFaultRates;
using emulators::PowerModuleEmulator;
using std::chrono::microseconds;
using std::chrono::milliseconds;

struct Rig {
  std::unique_ptr<PowerModuleEmulator> emulator;
  std::unique_ptr<PowerModuleSensor> sensor;
};

Rig SerialRig(const toml::table& settings = {}) {
  Rig rig;
  auto emulator = PowerModuleEmulator::OpenPty();
  EXPECT_TRUE(emulator.ok()) << emulator.status().ToString();
  rig.emulator = std::move(emulator).value();
  auto sensor = OpenPowerModuleSensor("powermod://" + rig.emulator->slave_path() + "?baud=115200",
                                      settings);
  EXPECT_TRUE(sensor.ok()) << sensor.status().ToString();
  rig.sensor = std::move(sensor).value();
  EXPECT_TRUE(rig.sensor->Configure().ok());
  EXPECT_TRUE(rig.sensor->Start().ok());
  return rig;
}

toml::table WithPeer(toml::table settings, uint16_t peer_port) {
  settings.insert_or_assign("peer", "127.0.0.1:" + std::to_string(peer_port));
  return settings;
}

Rig UdpRig(const toml::table& settings = {}) {
  Rig rig;
  auto emulator = PowerModuleEmulator::OpenUdp(0);
  EXPECT_TRUE(emulator.ok()) << emulator.status().ToString();
  rig.emulator = std::move(emulator).value();
  auto sensor = OpenPowerModuleSensor("powermod+udp://127.0.0.1:0",
                                      WithPeer(settings, rig.emulator->udp_source_port()));
  EXPECT_TRUE(sensor.ok()) << sensor.status().ToString();
  rig.sensor = std::move(sensor).value();
  EXPECT_TRUE(rig.sensor->Configure().ok());
  EXPECT_TRUE(rig.sensor->Start().ok());
  EXPECT_NE(rig.sensor->local_port(), 0);
  rig.emulator->set_udp_destination(rig.sensor->local_port());
  return rig;
}

// Reads until the driver has seen as many samples and malformed lines as
// the emulator's ledger says it sent, or 3 s pass.
std::vector<drivers::PowerSample> ReadLedger(Rig& rig) {
  std::vector<drivers::PowerSample> out;
  const auto& ledger = rig.emulator->ledger();
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(3);
  for (;;) {
    const auto c = rig.sensor->counters();
    if (c.samples >= ledger.valid && c.malformed >= ledger.malformed &&
        rig.sensor->stats().late >= ledger.late) {
      break;
    }
    if (std::chrono::steady_clock::now() > give_up) {
      ADD_FAILURE() << "the driver never saw what the emulator sent";
      break;
    }
    Status s = rig.sensor->Read(milliseconds(50), &out);
    EXPECT_TRUE(s.ok() || s.code() == StatusCode::kDeadlineExceeded) << s.ToString();
  }
  return out;
}

void ExpectCountersMatchLedger(const Rig& rig) {
  const auto c = rig.sensor->counters();
  const auto& l = rig.emulator->ledger();
  EXPECT_EQ(c.samples, l.valid);
  EXPECT_EQ(c.dropped, l.dropped);
  EXPECT_EQ(c.malformed, l.malformed);
  EXPECT_EQ(rig.sensor->stats().late, l.late);
}

TEST(PowerModuleSensorTest, SerialStreamDeliversValuesInOrder) {
  Rig rig = SerialRig();
  // Module clock 1 s before its 32-bit wrap: the mapping must unwrap it.
  rig.emulator->set_module_time_us(4294967295u - 1'000'000u);
  rig.emulator->set_sequence(4294967280u);
  for (int k = 0; k < 60; ++k) {
    ASSERT_TRUE(rig.emulator->Emit(4.0 + 0.01 * k, 0.5 - 0.02 * k).ok());
  }
  std::vector<drivers::PowerSample> out = ReadLedger(rig);
  ASSERT_EQ(out.size(), 60u);
  for (size_t k = 0; k < out.size(); ++k) {
    EXPECT_EQ(out[k].sequence, static_cast<uint32_t>(4294967280u + k));
    EXPECT_NEAR(out[k].voltage_V, 4.0 + 0.01 * k, 1e-9);
    EXPECT_NEAR(out[k].current_A, 0.5 - 0.02 * k, 1e-9);
    EXPECT_LE(out[k].time.sample_utime, out[k].time.receive_utime);
    // A burst read at once: the causal clock mapping can only say "no
    // later than received", never out of order.
    if (k > 0) {
      EXPECT_GE(out[k].time.sample_utime, out[k - 1].time.sample_utime);
    }
  }
  ExpectCountersMatchLedger(rig);
  EXPECT_EQ(rig.sensor->counters().dropped, 0u);
}

TEST(PowerModuleSensorTest, ModuleClockRemovesReceiveJitter) {
  Rig rig = SerialRig();
  rig.emulator->set_period_us(20'000);
  // The module samples every 20 ms but its lines leave 10 ms, 30 ms, 10 ms…
  // apart (a bursty link); the host must space the samples by 20 ms.
  // Deadlines from the start, not sleeps: on a loaded machine a late line
  // is only late (the lower envelope ignores it) and the next is on time;
  // sleeps would carry every stretch into the whole schedule.
  constexpr int kLines = 20;
  std::thread writer([&] {
    const auto t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < kLines; ++k) {
      std::this_thread::sleep_until(t0 + milliseconds(20 * k - (k % 2 == 1 ? 10 : 0)));
      EXPECT_TRUE(rig.emulator->Emit(4.0, 0.1).ok());
    }
  });
  std::vector<drivers::PowerSample> out;
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (out.size() < kLines && std::chrono::steady_clock::now() < give_up) {
    (void)rig.sensor->Read(milliseconds(100), &out);
  }
  writer.join();
  ASSERT_EQ(out.size(), static_cast<size_t>(kLines));
  double receive_irregularity = 0.0;
  // From the sixth line: the early lines (odd k) 1 and 3 have set the
  // envelope, so only a line that beats both by 5 ms could still move it.
  for (size_t k = 5; k < out.size(); ++k) {
    const double ds = out[k].time.sample_utime - out[k - 1].time.sample_utime;
    const double dr = out[k].time.receive_utime - out[k - 1].time.receive_utime;
    // Scheduler noise on a loaded 2-core CI machine stays well below the
    // ±10 ms the link adds.
    EXPECT_NEAR(ds, 20'000.0, 5'000.0) << "sample " << k;
    receive_irregularity = std::max(receive_irregularity, std::abs(dr - 20'000.0));
    EXPECT_LE(out[k].time.sample_utime, out[k].time.receive_utime);
  }
  EXPECT_GT(receive_irregularity, 6'000.0);
}

TEST(PowerModuleSensorTest, ReceiveTimeBaseUsesTheReceiveTime) {
  toml::table settings{{"time_base", "receive"}};
  Rig rig = SerialRig(settings);
  for (int k = 0; k < 5; ++k) ASSERT_TRUE(rig.emulator->Emit(4.0, 0.1).ok());
  for (const auto& s : ReadLedger(rig)) EXPECT_EQ(s.time.sample_utime, s.time.receive_utime);
}

void RunRandomFaults(Rig& rig, uint64_t seed) {
  // Seeded fault schedule (std::mt19937_64 inside the emulator); the first
  // line is clean so the start-of-stream rule does not apply to garbage.
  ASSERT_TRUE(rig.emulator->Emit(4.0, 0.1).ok());
  PowerFaultRates rates;
  rates.drop = 0.05;
  rates.reorder = 0.05;
  rates.garbage = 0.05;
  rates.bad_checksum = 0.05;
  rates.partial = 0.05;
  rig.emulator->set_faults(rates, seed);
  // In chunks, read in between: a burst of 400 datagrams would overflow the
  // kernel's UDP receive buffer, a real loss the ledger cannot know about.
  std::vector<drivers::PowerSample> out;
  for (int chunk = 0; chunk < 8; ++chunk) {
    for (int k = 0; k < 50; ++k) {
      ASSERT_TRUE(rig.emulator->Emit(4.0 + 0.001 * k, 0.2).ok());
    }
    if (chunk == 7) {
      // A trailing loss is only visible once a later line arrives.
      rig.emulator->set_faults(PowerFaultRates{}, 0);
      ASSERT_TRUE(rig.emulator->Emit(4.0, 0.2).ok());
    }
    // Sends a held-back line and a partly filled datagram.
    ASSERT_TRUE(rig.emulator->Flush().ok());
    for (const auto& s : ReadLedger(rig)) out.push_back(s);
  }
  ExpectCountersMatchLedger(rig);
  const auto& l = rig.emulator->ledger();
  // Every kind of fault was exercised.
  EXPECT_GT(l.dropped, 20u);
  EXPECT_GT(l.late, 5u);
  EXPECT_GT(l.malformed, 30u);
  const auto& reasons = rig.sensor->stats().malformed_by_reason;
  EXPECT_GT(reasons[static_cast<int>(LineError::kNoStart)], 0u);
  EXPECT_GT(reasons[static_cast<int>(LineError::kBadChecksum)], 0u);
  EXPECT_GT(reasons[static_cast<int>(LineError::kNoChecksum)], 0u);
  for (size_t k = 1; k < out.size(); ++k) {
    EXPECT_GT(static_cast<int32_t>(out[k].sequence - out[k - 1].sequence), 0);
  }
}

TEST(PowerModuleSensorTest, SerialCountsEveryInjectedFault) {
  Rig rig = SerialRig();
  RunRandomFaults(rig, 11);
}

TEST(PowerModuleSensorTest, UdpCountsEveryInjectedFault) {
  Rig rig = UdpRig();
  RunRandomFaults(rig, 12);
}

TEST(PowerModuleSensorTest, UdpWithSeveralLinesPerDatagram) {
  Rig rig = UdpRig();
  rig.emulator->set_lines_per_datagram(4);
  RunRandomFaults(rig, 13);
}

TEST(PowerModuleSensorTest, OutOfRangeAndNanAreMalformedNotDropped) {
  Rig rig = SerialRig();
  ASSERT_TRUE(rig.emulator->Emit(4.0, 0.1).ok());
  ASSERT_TRUE(rig.emulator->SendCrafted("PWR", "-5.0000,0.1000").ok());   // negative voltage
  ASSERT_TRUE(rig.emulator->SendCrafted("PWR", "NaN,0.1000").ok());       // NaN text
  ASSERT_TRUE(rig.emulator->SendCrafted("PWR", "4.0000,45.0000").ok());   // current too large
  ASSERT_TRUE(rig.emulator->SendCrafted("PWRRAW", "40000,100").ok());     // code beyond 16 bits
  // Beyond the ACS712's ±5 A.
  ASSERT_TRUE(rig.emulator->SendCrafted("PWRRAW", "20000,32767").ok());
  ASSERT_TRUE(rig.emulator->Emit(4.1, 0.1).ok());
  std::vector<drivers::PowerSample> out = ReadLedger(rig);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[1].sequence, 6u);
  ExpectCountersMatchLedger(rig);
  const auto& reasons = rig.sensor->stats().malformed_by_reason;
  EXPECT_EQ(reasons[static_cast<int>(LineError::kOutOfRange)], 4u);
  EXPECT_EQ(reasons[static_cast<int>(LineError::kBadNumber)], 1u);
  EXPECT_EQ(rig.sensor->counters().dropped, 0u);
  EXPECT_NE(rig.sensor->stats().last_malformed.find("seq 5"), std::string::npos)
      << rig.sensor->stats().last_malformed;
}

TEST(PowerModuleSensorTest, DeviceThatStopsSendingTimesOut) {
  Rig rig = SerialRig();
  for (int k = 0; k < 3; ++k) ASSERT_TRUE(rig.emulator->Emit(4.0, 0.1).ok());
  ASSERT_EQ(ReadLedger(rig).size(), 3u);
  const uint64_t before = rig.sensor->counters().timeouts;
  std::vector<drivers::PowerSample> out;
  const auto t0 = std::chrono::steady_clock::now();
  Status s = rig.sensor->Read(milliseconds(100), &out);
  const auto waited = std::chrono::steady_clock::now() - t0;
  EXPECT_EQ(s.code(), StatusCode::kDeadlineExceeded);
  EXPECT_NE(s.message().find("last sample"), std::string::npos) << s.message();
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(rig.sensor->counters().timeouts, before + 1);
  EXPECT_GE(waited, milliseconds(95));
  EXPECT_LT(waited, milliseconds(1000));
  // It recovers when the module speaks again.
  ASSERT_TRUE(rig.emulator->Emit(4.0, 0.1).ok());
  EXPECT_TRUE(rig.sensor->Read(milliseconds(500), &out).ok());
  EXPECT_EQ(out.size(), 1u);
}

TEST(PowerModuleSensorTest, UnpluggedPortIsUnavailable) {
  Rig rig = SerialRig();
  ASSERT_TRUE(rig.emulator->Emit(4.0, 0.1).ok());
  ASSERT_EQ(ReadLedger(rig).size(), 1u);
  rig.emulator.reset();  // closes the pty master, as an unplugged adapter
  std::vector<drivers::PowerSample> out;
  Status s = rig.sensor->Read(milliseconds(200), &out);
  EXPECT_EQ(s.code(), StatusCode::kUnavailable) << s.ToString();
  EXPECT_NE(s.message().find("powermod://"), std::string::npos) << s.message();
}

TEST(PowerModuleSensorTest, UdpReconfigureAfterFaultRebindsThePort) {
  Rig rig = UdpRig();
  const uint16_t port = rig.sensor->local_port();
  auto again = OpenPowerModuleSensor("powermod+udp://127.0.0.1:" + std::to_string(port),
                                     WithPeer({}, rig.emulator->udp_source_port()));
  ASSERT_TRUE(again.ok());
  // The port is taken by the first sensor: configure fails and faults.
  EXPECT_FALSE((*again)->Configure().ok());
  EXPECT_EQ((*again)->state(), drivers::LifecycleState::kFault);
  rig.sensor.reset();
  ASSERT_TRUE((*again)->Reset().ok());
  ASSERT_TRUE((*again)->Configure().ok());
  ASSERT_TRUE((*again)->Start().ok());
  ASSERT_TRUE(rig.emulator->Emit(4.0, 0.1).ok());
  std::vector<drivers::PowerSample> out;
  EXPECT_TRUE((*again)->Read(milliseconds(500), &out).ok());
  EXPECT_EQ(out.size(), 1u);
}

TEST(PowerModuleSensorTest, OnlyGarbageIsATimeoutToo) {
  Rig rig = SerialRig();
  ASSERT_TRUE(rig.emulator->Emit(4.0, 0.1).ok());
  ASSERT_TRUE(rig.emulator->SendGarbageLine("%%%%").ok());
  std::vector<drivers::PowerSample> out;
  ASSERT_TRUE(rig.sensor->Read(milliseconds(200), &out).ok());
  ASSERT_TRUE(rig.emulator->SendGarbageLine("not a line").ok());
  EXPECT_EQ(rig.sensor->Read(milliseconds(100), &out).code(), StatusCode::kDeadlineExceeded);
  EXPECT_EQ(rig.sensor->counters().malformed, 2u);
}

TEST(PowerModuleSensorTest, PartialFirstLineAfterStartIsSkippedNotCounted) {
  Rig rig = SerialRig();
  ASSERT_TRUE(rig.emulator->SendBytes("5000,0.1000*3A\r\n").ok());
  ASSERT_TRUE(rig.emulator->Emit(4.0, 0.1).ok());
  EXPECT_EQ(ReadLedger(rig).size(), 1u);
  EXPECT_EQ(rig.sensor->counters().malformed, 0u);
  EXPECT_EQ(rig.sensor->stats().skipped_partial, 1u);
}

TEST(PowerModuleSensorTest, OverlongLineIsMalformedAndTheStreamResyncs) {
  Rig rig = SerialRig();
  ASSERT_TRUE(rig.emulator->Emit(4.0, 0.1).ok());
  ASSERT_TRUE(rig.emulator->SendBytes(std::string(500, '7') + "\n").ok());
  ASSERT_TRUE(rig.emulator->Emit(4.0, 0.1).ok());
  std::vector<drivers::PowerSample> out;
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(2);
  while (out.size() < 2 && std::chrono::steady_clock::now() < give_up) {
    (void)rig.sensor->Read(milliseconds(50), &out);
  }
  EXPECT_EQ(out.size(), 2u);
  EXPECT_GE(rig.sensor->stats().malformed_by_reason[static_cast<int>(LineError::kTooLong)], 1u);
  EXPECT_EQ(rig.sensor->counters().dropped, 0u);
}

TEST(PowerModuleSensorTest, ModuleRestartIsNotALoss) {
  Rig rig = SerialRig();
  rig.emulator->set_sequence(5000);
  for (int k = 0; k < 5; ++k) ASSERT_TRUE(rig.emulator->Emit(4.0, 0.1).ok());
  rig.emulator->set_sequence(0);
  rig.emulator->set_module_time_us(1'500'000);
  for (int k = 0; k < 5; ++k) ASSERT_TRUE(rig.emulator->Emit(4.0, 0.1).ok());
  std::vector<drivers::PowerSample> out = ReadLedger(rig);
  ASSERT_EQ(out.size(), 10u);
  EXPECT_EQ(rig.sensor->counters().dropped, 0u);
  EXPECT_EQ(rig.sensor->stats().restarts, 1u);
  EXPECT_EQ(out[5].sequence, 0u);
  EXPECT_LE(out[5].time.sample_utime, out[5].time.receive_utime);
}

TEST(PowerModuleSensorTest, LostLinesAreCountedAsDrops) {
  Rig rig = SerialRig();
  ASSERT_TRUE(rig.emulator->Emit(4.0, 0.1).ok());
  ASSERT_TRUE(rig.emulator->SkipSequence(7).ok());
  ASSERT_TRUE(rig.emulator->Emit(4.0, 0.1).ok());
  std::vector<drivers::PowerSample> out = ReadLedger(rig);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[1].sequence, 8u);
  EXPECT_EQ(rig.sensor->counters().dropped, 7u);
}

TEST(PowerModuleSensorTest, RawLinesAndZeroCurrentMeasurement) {
  toml::table settings{{"adc_full_scale_V", 6.144}, {"adc_bits", 16},        {"divider_ratio", 2.0},
                       {"current_sensitivity_V_per_A", 0.185}, {"current_zero_V", 2.5},
                       {"current_range_A", 5.0}};
  Rig rig = SerialRig(settings);
  // At rest the ACS712 sits at 2.52 V, not the nominal 2.5 V: codes around
  // 13440 with ±3 codes of noise (std::mt19937_64 seed 3).
  std::mt19937_64 rng(3);
  std::uniform_int_distribution<int> noise(-3, 3);
  for (int k = 0; k < 40; ++k) ASSERT_TRUE(rig.emulator->EmitRaw(20000, 13440 + noise(rng)).ok());
  Result<ZeroCurrentCalibration> cal = rig.sensor->MeasureZeroCurrent(30, std::chrono::seconds(2));
  ASSERT_TRUE(cal.ok()) << cal.status().ToString();
  EXPECT_TRUE(cal->raw);
  // All 40 pending lines are used, none is lost.
  EXPECT_EQ(cal->samples, 40);
  EXPECT_NEAR(cal->offset, 2.52, 4 * 0.0001875);
  EXPECT_GT(cal->stddev, 0.0);
  EXPECT_DOUBLE_EQ(rig.sensor->settings().adc.current.offset_V, cal->offset);
  // 1 A later: 0.185 V above the measured zero.
  const int64_t one_amp = std::llround((cal->offset + 0.185) / 0.0001875);
  ASSERT_TRUE(rig.emulator->EmitRaw(20000, one_amp).ok());
  std::vector<drivers::PowerSample> out;
  ASSERT_TRUE(rig.sensor->Read(milliseconds(500), &out).ok());
  ASSERT_EQ(out.size(), 1u);
  EXPECT_NEAR(out[0].voltage_V, 7.5, 1e-12);
  EXPECT_NEAR(out[0].current_A, 1.0, 0.0001875 / 0.185);
}

TEST(PowerModuleSensorTest, ZeroCurrentOnEngineeringLinesSetsTheOffset) {
  Rig rig = UdpRig();
  for (int k = 0; k < 10; ++k) {
    ASSERT_TRUE(rig.emulator->Emit(4.0, 0.03 + (k % 2 ? 0.001 : -0.001)).ok());
  }
  Result<ZeroCurrentCalibration> cal = rig.sensor->MeasureZeroCurrent(10, std::chrono::seconds(2));
  ASSERT_TRUE(cal.ok()) << cal.status().ToString();
  EXPECT_FALSE(cal->raw);
  EXPECT_NEAR(cal->offset, 0.03, 1e-9);
  ASSERT_TRUE(rig.emulator->Emit(4.0, 1.03).ok());
  std::vector<drivers::PowerSample> out;
  ASSERT_TRUE(rig.sensor->Read(milliseconds(500), &out).ok());
  ASSERT_EQ(out.size(), 1u);
  EXPECT_NEAR(out[0].current_A, 1.0, 1e-9);
}

TEST(PowerModuleSensorTest, ZeroCurrentTimesOutWithoutData) {
  Rig rig = SerialRig();
  Result<ZeroCurrentCalibration> cal = rig.sensor->MeasureZeroCurrent(5, milliseconds(100));
  EXPECT_EQ(cal.status().code(), StatusCode::kDeadlineExceeded);
}

TEST(PowerModuleSensorTest, ReadNeedsAnActiveDevice) {
  auto emulator = PowerModuleEmulator::OpenPty();
  ASSERT_TRUE(emulator.ok());
  auto sensor = OpenPowerModuleSensor("powermod://" + (*emulator)->slave_path(), {});
  ASSERT_TRUE(sensor.ok());
  std::vector<drivers::PowerSample> out;
  EXPECT_EQ((*sensor)->Read(milliseconds(10), &out).code(), StatusCode::kFailedPrecondition);
  ASSERT_TRUE((*sensor)->Configure().ok());
  ASSERT_TRUE((*sensor)->Start().ok());
  ASSERT_TRUE((*sensor)->Stop().ok());
  EXPECT_EQ((*sensor)->Read(milliseconds(10), &out).code(), StatusCode::kFailedPrecondition);
  // Restartable after a stop.
  ASSERT_TRUE((*sensor)->Start().ok());
  ASSERT_TRUE((*emulator)->Emit(4.0, 0.1).ok());
  EXPECT_TRUE((*sensor)->Read(milliseconds(500), &out).ok());
}

TEST(PowerModuleFactoryTest, RejectsBadUrisAndSettings) {
  const toml::table none;
  auto code = [](const Result<std::unique_ptr<drivers::PowerSensor>>& r) {
    return r.status().code();
  };
  EXPECT_EQ(code(drivers::CreatePowerModuleSensor("/dev/ttyACM1", none)),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(code(drivers::CreatePowerModuleSensor("power:///dev/ttyACM1", none)),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(code(drivers::CreatePowerModuleSensor("powermod:///dev/ttyACM1?baud=12345", none)),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(code(drivers::CreatePowerModuleSensor("powermod:///dev/ttyACM1?baud=fast", none)),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(code(drivers::CreatePowerModuleSensor("powermod:///dev/ttyACM1?parity=odd", none)),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(code(drivers::CreatePowerModuleSensor("powermod:///dev/ttyACM1",
                                                  toml::table{{"max_volts", 5.0}})),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(code(drivers::CreatePowerModuleSensor("powermod:///dev/ttyACM1",
                                                  toml::table{{"time_base", "gps"}})),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(code(drivers::CreatePowerModuleSensor("powermod:///dev/ttyACM1",
                                                  toml::table{{"adc_bits", 1}})),
            StatusCode::kOutOfRange);
  const toml::table zero_sensitivity{{"current_sensitivity_V_per_A", 0.0}};
  EXPECT_EQ(code(drivers::CreatePowerModuleSensor("powermod:///dev/ttyACM1", zero_sensitivity)),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(code(drivers::CreatePowerModuleSensor("powermod:///dev/ttyACM1",
                                                  toml::table{{"max_voltage_V", "high"}})),
            StatusCode::kInvalidArgument);
  // The runtime's keys of the rig file are not settings errors.
  EXPECT_TRUE(drivers::CreatePowerModuleSensor(
                  "powermod:///dev/ttyACM1",
                  toml::table{{"uri", "x"}, {"kind", "power"}, {"sensor_timeout_s", 1.0}})
                  .ok());
  // The baud rate may come from the table too, and a serial key on UDP is an error.
  EXPECT_TRUE(
      drivers::CreatePowerModuleSensor("powermod:///dev/ttyACM1", toml::table{{"baud", 9600}})
          .ok());
  EXPECT_EQ(code(drivers::CreatePowerModuleSensor(
                "powermod+udp://127.0.0.1:0", toml::table{{"baud", 9600}, {"peer", "127.0.0.1:9"}})),
            StatusCode::kInvalidArgument);
  auto missing = drivers::CreatePowerModuleSensor("powermod:///dev/samara-no-such-tty", none);
  ASSERT_TRUE(missing.ok());
  Status s = (*missing)->Configure();
  EXPECT_EQ(s.code(), StatusCode::kNotFound) << s.ToString();
  EXPECT_EQ((*missing)->state(), drivers::LifecycleState::kFault);
}

// Another sender on the host (or the LAN) sends well-formed lines to the
// module's port: they are counted as foreign and never become samples.
TEST(PowerModuleSensorTest, UdpTakesDatagramsOnlyFromTheConfiguredPeer) {
  Rig rig = UdpRig();
  auto intruder = PowerModuleEmulator::OpenUdp(rig.sensor->local_port());
  ASSERT_TRUE(intruder.ok()) << intruder.status().ToString();
  ASSERT_NE((*intruder)->udp_source_port(), rig.emulator->udp_source_port());
  (*intruder)->set_sequence(5000);
  for (int i = 0; i < 5; ++i) ASSERT_TRUE((*intruder)->Emit(48.0, 25.0).ok());
  ASSERT_TRUE(rig.emulator->Emit(4.0, 0.1).ok());
  ASSERT_TRUE(rig.emulator->Emit(4.0, 0.1).ok());
  std::vector<drivers::PowerSample> out;
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (out.size() < 2 && std::chrono::steady_clock::now() < give_up) {
    Status s = rig.sensor->Read(milliseconds(200), &out);
    ASSERT_TRUE(s.ok() || s.code() == StatusCode::kDeadlineExceeded) << s.ToString();
  }
  ASSERT_EQ(out.size(), 2u);
  for (const auto& sample : out) {
    EXPECT_DOUBLE_EQ(sample.voltage_V, 4.0);
    EXPECT_LT(sample.sequence, 5000u);
  }
  // Whatever else is still queued is read out: nothing of the intruder's.
  (void)rig.sensor->Read(milliseconds(100), &out);
  EXPECT_EQ(out.size(), 2u);
  EXPECT_EQ(rig.sensor->stats().foreign, 5u);
  EXPECT_EQ(rig.sensor->counters().malformed, 0u);
}

TEST(PowerModuleSensorTest, UdpNeedsAPeerWithItsPort) {
  auto code = [](const toml::table& t) {
    return drivers::CreatePowerModuleSensor("powermod+udp://0.0.0.0:5005", t).status();
  };
  Status s = code({});
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("setting 'peer'"), std::string::npos) << s.message();
  s = code(toml::table{{"peer", "192.168.1.50"}});
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("the port is required"), std::string::npos) << s.message();
  EXPECT_EQ(code(toml::table{{"peer", "192.168.1.50:x"}}).code(), StatusCode::kInvalidArgument);
  EXPECT_TRUE(code(toml::table{{"peer", "192.168.1.50:5006"}}).ok());
  EXPECT_EQ(drivers::CreatePowerModuleSensor("powermod:///dev/ttyACM1",
                                             toml::table{{"peer", "192.168.1.50:5006"}})
                .status()
                .code(),
            StatusCode::kInvalidArgument);
}

// Sends one datagram after another from `threads` threads, as fast as the
// kernel takes them, until stopped (or 30 s, so that a reader stuck in the
// flood still ends).
class Flooder {
 public:
  Flooder(io::UdpSocket socket, uint16_t to_port, std::string payload, int threads = 2)
      : socket_(std::move(socket)), to_{"127.0.0.1", to_port}, payload_(std::move(payload)) {
    for (int i = 0; i < threads; ++i) {
      threads_.emplace_back([this] {
        const auto cap = std::chrono::steady_clock::now() + std::chrono::seconds(30);
        const auto* data = reinterpret_cast<const uint8_t*>(payload_.data());
        while (!stop_ && std::chrono::steady_clock::now() < cap) {
          if (socket_.SendTo(std::span<const uint8_t>(data, payload_.size()), to_).ok()) ++sent_;
        }
      });
    }
  }
  ~Flooder() { Stop(); }
  void Stop() {
    stop_ = true;
    for (std::thread& t : threads_) {
      if (t.joinable()) t.join();
    }
  }
  uint64_t sent() const { return sent_; }

 private:
  io::UdpSocket socket_;
  io::Endpoint to_;
  std::string payload_;
  std::atomic<bool> stop_{false};
  std::atomic<uint64_t> sent_{0};
  std::vector<std::thread> threads_;
};

// A line source that never runs dry: garbage lines as fast as they are
// asked for, for 20 s (so that a reader stuck in it still ends). Whatever
// the scheduling, only the sensor's own deadline can end a read here.
class EndlessGarbage final : public LineTransport {
 public:
  Status Open() override { return Status::Ok(); }
  void Close() override {}
  Status Flush() override { return Status::Ok(); }
  Result<std::string> ReadLine(microseconds) override {
    if (std::chrono::steady_clock::now() > until_) return DeadlineExceededError("dry");
    ++lines_;
    return std::string("%%%% not a line %%%%");
  }
  uint64_t lines() const { return lines_; }

 private:
  const std::chrono::steady_clock::time_point until_ =
      std::chrono::steady_clock::now() + std::chrono::seconds(20);
  uint64_t lines_ = 0;
};

TEST(PowerModuleSensorTest, ALineSourceThatNeverRunsDryCannotHoldARead) {
  auto transport = std::make_unique<EndlessGarbage>();
  EndlessGarbage* garbage = transport.get();
  PowerModuleSensor sensor("endless", std::move(transport), {});
  ASSERT_TRUE(sensor.Configure().ok());
  ASSERT_TRUE(sensor.Start().ok());
  for (int i = 0; i < 3; ++i) {
    std::vector<drivers::PowerSample> out;
    const auto t0 = std::chrono::steady_clock::now();
    Status s = sensor.Read(milliseconds(200), &out);
    const auto took = std::chrono::steady_clock::now() - t0;
    EXPECT_EQ(s.code(), StatusCode::kDeadlineExceeded) << s.ToString();
    EXPECT_LT(took, std::chrono::seconds(5)) << "read " << i << " was held by the garbage";
  }
  EXPECT_GT(garbage->lines(), 0u);
  EXPECT_EQ(sensor.counters().timeouts, 3u);
}

// Runs `reads` on a thread of its own at the lowest priority (nice 19), as
// on a host loaded by the flood itself: the flood then arrives faster than
// the reader drains it, so the socket's queue never runs dry and only the
// reader's own deadline can end a read.
void OnAStarvedThread(const std::function<void()>& reads) {
  std::thread t([&] {
    (void)::setpriority(PRIO_PROCESS, static_cast<id_t>(::syscall(SYS_gettid)), 19);
    reads();
  });
  t.join();
}

// Garbage at full speed, from the peer's own address and port and from a
// stranger, while the module sends nothing valid: each read still ends at
// its timeout with kDeadlineExceeded.
TEST(PowerModuleSensorTest, AFloodOfInvalidDatagramsCannotHoldARead) {
  auto module = io::UdpSocket::Bind("127.0.0.1", 0);
  ASSERT_TRUE(module.ok()) << module.status().ToString();
  auto stranger = io::UdpSocket::Bind("127.0.0.1", 0);
  ASSERT_TRUE(stranger.ok());
  auto sensor = OpenPowerModuleSensor("powermod+udp://127.0.0.1:0",
                                      WithPeer({}, module->local_port()));
  ASSERT_TRUE(sensor.ok()) << sensor.status().ToString();
  ASSERT_TRUE((*sensor)->Configure().ok());
  const uint16_t port = (*sensor)->local_port();
  Flooder garbage(std::move(*module), port, "%%%% not a line %%%%\n");
  Flooder foreign(std::move(*stranger), port, "$PWR,1,1000,4.000,0.100*00\n");
  constexpr auto kTimeout = milliseconds(300);
  double worst_s = 0, start_s = 0;
  OnAStarvedThread([&] {
    const auto t_start = std::chrono::steady_clock::now();
    Status started = (*sensor)->Start();
    start_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
    EXPECT_TRUE(started.ok()) << started.ToString();
    EXPECT_LT(start_s, 5.0) << "the start was held by the flood";
    if (!started.ok()) return;
    for (int i = 0; i < 5; ++i) {
      std::vector<drivers::PowerSample> out;
      const auto t0 = std::chrono::steady_clock::now();
      Status s = (*sensor)->Read(kTimeout, &out);
      const double took =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      worst_s = std::max(worst_s, took);
      EXPECT_EQ(s.code(), StatusCode::kDeadlineExceeded) << s.ToString();
      EXPECT_TRUE(out.empty());
      // Generous for a loaded, sanitized machine; the flood itself runs 30 s.
      EXPECT_LT(took, 0.3 + 5.0) << "read " << i << " was held by the flood";
    }
  });
  garbage.Stop();
  foreign.Stop();
  EXPECT_GT(garbage.sent(), 0u);
  EXPECT_GT((*sensor)->stats().foreign, 0u);
  EXPECT_GT((*sensor)->counters().malformed, 0u);
  std::printf(
      "flood: %llu + %llu datagrams sent; start %.3f s, worst read %.3f s for a %lld ms timeout\n",
      static_cast<unsigned long long>(garbage.sent()),
      static_cast<unsigned long long>(foreign.sent()), start_s, worst_s,
      static_cast<long long>(kTimeout.count()));
}

}  // namespace
}  // namespace samara::power_module
