#include "drivers/tachometer/tachometer.h"

#include <chrono>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "test/emulators/tachometer/tachometer_emulator.h"

namespace samara::tachometer {
namespace {

using emulators::LineTachEmulator;
using emulators::Ut372Emulator;
using std::chrono::milliseconds;

std::span<const uint8_t> Bytes(std::string_view s) {
  return {reinterpret_cast<const uint8_t*>(s.data()), s.size()};
}

std::unique_ptr<drivers::Tachometer> Create(const std::string& uri,
                                            const toml::table& settings = {}) {
  auto t = drivers::CreateTachometer(uri, settings);
  EXPECT_TRUE(t.ok()) << t.status().ToString();
  if (!t.ok()) return nullptr;
  EXPECT_TRUE((*t)->Configure().ok());
  EXPECT_TRUE((*t)->Start().ok());
  return std::move(t).value();
}

// Reads until `samples` samples and `malformed` rejects are counted, or 3 s.
std::vector<drivers::TachometerSample> ReadUntil(drivers::Tachometer& t, uint64_t samples,
                                                 uint64_t malformed) {
  std::vector<drivers::TachometerSample> out;
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(3);
  while (std::chrono::steady_clock::now() < give_up &&
         (t.counters().samples < samples || t.counters().malformed < malformed)) {
    Status s = t.Read(milliseconds(50), &out);
    EXPECT_TRUE(s.ok() || s.code() == StatusCode::kDeadlineExceeded) << s.ToString();
  }
  return out;
}

TEST(Ut372TachometerTest, SerialStreamGivesRadPerS) {
  auto emulator = Ut372Emulator::OpenPty();
  ASSERT_TRUE(emulator.ok());
  auto tach = Create("ut372+serial://" + emulator->slave_path());
  // The tail of a packet whose start the driver never saw: skipped silently.
  const auto packet = EncodeUt372Packet(1000.0);
  ASSERT_TRUE(emulator->SendBytes(std::span<const uint8_t>(packet).subspan(9)).ok());
  const double rpms[] = {120.0, 1800.0, 2400.5, 18000.0};
  ASSERT_TRUE(emulator->SendReading(rpms[0]).ok());
  ASSERT_TRUE(emulator->SendReading(rpms[1]).ok());
  ASSERT_TRUE(emulator->SendReading(rpms[2], 1).ok());
  ASSERT_TRUE(emulator->SendReading(rpms[3]).ok());
  auto out = ReadUntil(*tach, 4, 0);
  ASSERT_EQ(out.size(), 4u);
  for (size_t k = 0; k < 4; ++k) {
    EXPECT_NEAR(out[k].omega_rad_per_s, rpms[k] * 2 * M_PI / 60, 1e-9);
    // Default latency: 27 bytes × 10 bits at 2400 baud.
    EXPECT_EQ(out[k].time.receive_utime - out[k].time.sample_utime, 112500);
  }
  EXPECT_EQ(tach->counters().malformed, 0u);
  auto* ut = dynamic_cast<Ut372Tachometer*>(tach.get());
  ASSERT_NE(ut, nullptr);
  EXPECT_EQ(ut->stats().skipped_bytes, packet.size() - 9);
}

void SendFaults(Ut372Emulator& e) {
  ASSERT_TRUE(e.SendBytes(Bytes("\r\n")).ok());  // line sync
  ASSERT_TRUE(e.SendReading(600.0).ok());
  ASSERT_TRUE(e.SendGarbageLine("\x01\x02garbage\xff").ok());
  ASSERT_TRUE(e.SendRejected(EncodeUt372Packet(600.0, 0, 0x04)).ok());        // HOLD
  ASSERT_TRUE(e.SendRejected(EncodeUt372Packet(600.0, 0, 0x00, 0x11)).ok());  // MAX
  ASSERT_TRUE(e.SendRejected(EncodeUt372Packet(600.0, 0, 0x00, 0x02)).ok());  // COUNT
  ASSERT_TRUE(e.SendRejected(EncodeUt372Packet(600.0, 0, 0x00, 0x00)).ok());  // setup menu
  ASSERT_TRUE(e.SendRejected(EncodeUt372Packet(99999.0)).ok());               // overflow
  auto partial = EncodeUt372Packet(700.0);
  std::string cut(partial.begin(), partial.begin() + 12);
  ASSERT_TRUE(e.SendGarbageLine(cut).ok());                                   // partial packet
  auto bad_pair = EncodeUt372Packet(700.0);
  bad_pair[4] = 'Z';
  ASSERT_TRUE(e.SendRejected(bad_pair).ok());
  ASSERT_TRUE(e.SendReading(900.0).ok());
}

void ExpectFaultsCounted(drivers::Tachometer& tach, const Ut372Emulator& e) {
  auto out = ReadUntil(tach, e.ledger().valid, e.ledger().malformed);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_NEAR(out[0].omega_rad_per_s, 20 * M_PI, 1e-9);
  EXPECT_NEAR(out[1].omega_rad_per_s, 30 * M_PI, 1e-9);
  EXPECT_EQ(tach.counters().samples, e.ledger().valid);
  EXPECT_EQ(tach.counters().malformed, e.ledger().malformed);
  const auto& reasons = dynamic_cast<Ut372Tachometer&>(tach).stats().malformed_by_reason;
  EXPECT_EQ(reasons[static_cast<int>(Ut372Error::kHeldValue)], 2u);
  EXPECT_EQ(reasons[static_cast<int>(Ut372Error::kCountMode)], 1u);
  EXPECT_EQ(reasons[static_cast<int>(Ut372Error::kNotMeasuring)], 1u);
  EXPECT_EQ(reasons[static_cast<int>(Ut372Error::kOverflow)], 1u);
  EXPECT_EQ(reasons[static_cast<int>(Ut372Error::kBadLength)], 2u);
  EXPECT_EQ(reasons[static_cast<int>(Ut372Error::kBadPair)], 1u);
}

TEST(Ut372TachometerTest, SerialCountsEveryFault) {
  auto emulator = Ut372Emulator::OpenPty();
  ASSERT_TRUE(emulator.ok());
  auto tach = Create("ut372+serial://" + emulator->slave_path() + "?baud=2400");
  SendFaults(*emulator);
  ExpectFaultsCounted(*tach, *emulator);
}

TEST(Ut372TachometerTest, ZeroLOverloadIsCountedAsAnOverflow) {
  auto emulator = Ut372Emulator::OpenPty();
  ASSERT_TRUE(emulator.ok());
  auto tach = Create("ut372+serial://" + emulator->slave_path());
  ASSERT_TRUE(emulator->SendBytes(Bytes("\r\n")).ok());  // line sync
  ASSERT_TRUE(emulator->SendReading(600.0).ok());
  ASSERT_TRUE(emulator->SendRejected(EncodeUt372OverloadPacket()).ok());  // the meter shows "0L"
  ASSERT_TRUE(emulator->SendReading(900.0).ok());
  auto out = ReadUntil(*tach, 2, 1);
  ASSERT_EQ(out.size(), 2u);
  const auto& reasons = dynamic_cast<Ut372Tachometer&>(*tach).stats().malformed_by_reason;
  EXPECT_EQ(reasons[static_cast<int>(Ut372Error::kOverflow)], 1u);
  EXPECT_EQ(reasons[static_cast<int>(Ut372Error::kBadDigit)], 0u);
}

TEST(Ut372TachometerTest, HidReportsOneAndSevenBytesAtATime) {
  for (size_t per_report : {1u, 7u}) {
    auto emulator = Ut372Emulator::OpenHidSocket(per_report);
    ASSERT_TRUE(emulator.ok());
    Ut372Tachometer tach("ut372-hid-test",
                         MakeHidReportTransport(emulator->TakeDriverFd(), "hid-socket"),
                         Ut372Policy{}, 0);
    ASSERT_TRUE(tach.Configure().ok());
    ASSERT_TRUE(tach.Start().ok());
    SendFaults(*emulator);
    ASSERT_TRUE(emulator->SendBadReport().ok());
    ASSERT_TRUE(emulator->SendReading(1200.0).ok());
    auto out = ReadUntil(tach, emulator->ledger().valid, emulator->ledger().malformed);
    ASSERT_EQ(out.size(), 3u) << per_report;
    EXPECT_NEAR(out[2].omega_rad_per_s, 40 * M_PI, 1e-9);
    EXPECT_EQ(out[2].time.sample_utime, out[2].time.receive_utime);  // latency_us = 0
    EXPECT_EQ(tach.counters().malformed, emulator->ledger().malformed);
    EXPECT_EQ(tach.stats().malformed_by_reason[static_cast<int>(Ut372Error::kBadReport)], 1u);
  }
}

TEST(Ut372TachometerTest, HidPayloadsFromConcatenatedReports) {
  const auto packet = EncodeUt372Packet(1500.0);
  std::vector<uint8_t> buffer;
  for (const auto& r : Ch9325Reports(packet, 3)) buffer.insert(buffer.end(), r.begin(), r.end());
  buffer.push_back(0xF9);  // a report with a bad length byte...
  buffer.insert(buffer.end(), 7, '0');
  buffer.push_back(0xF1);  // ...and a trailing partial one
  std::vector<uint8_t> out;
  EXPECT_EQ(AppendHidPayloads(buffer, &out), 2u);
  EXPECT_EQ(std::string(out.begin(), out.end()), std::string(packet.begin(), packet.end()));
}

TEST(Ut372TachometerTest, MeterThatStopsSendingTimesOut) {
  auto emulator = Ut372Emulator::OpenPty();
  ASSERT_TRUE(emulator.ok());
  auto tach = Create("ut372+serial://" + emulator->slave_path());
  ASSERT_TRUE(emulator->SendBytes(Bytes("\n")).ok());
  ASSERT_TRUE(emulator->SendReading(600.0).ok());
  ASSERT_EQ(ReadUntil(*tach, 1, 0).size(), 1u);
  std::vector<drivers::TachometerSample> out;
  Status s = tach->Read(milliseconds(100), &out);
  EXPECT_EQ(s.code(), StatusCode::kDeadlineExceeded);
  EXPECT_NE(s.message().find("ut372+serial://"), std::string::npos) << s.message();
  EXPECT_EQ(tach->counters().timeouts, 1u);
  // Only rejected packets: still no reading, still a timeout.
  ASSERT_TRUE(emulator->SendRejected(EncodeUt372Packet(600.0, 0, 0x04)).ok());
  EXPECT_EQ(tach->Read(milliseconds(100), &out).code(), StatusCode::kDeadlineExceeded);
  EXPECT_EQ(tach->counters().timeouts, 2u);
  EXPECT_EQ(tach->counters().malformed, 1u);
}

TEST(Ut372TachometerTest, AcceptHeldAndOverflowSettings) {
  auto emulator = Ut372Emulator::OpenPty();
  ASSERT_TRUE(emulator.ok());
  auto tach = Create("ut372+serial://" + emulator->slave_path(),
                     toml::table{{"accept_held", true}, {"overflow_rpm", 5000.0},
                                 {"latency_us", 0}});
  ASSERT_TRUE(emulator->SendBytes(Bytes("\n")).ok());
  ASSERT_TRUE(emulator->SendReading(600.0).ok());
  ASSERT_TRUE(emulator->SendBytes(EncodeUt372Packet(700.0, 0, 0x04)).ok());   // held: accepted now
  ASSERT_TRUE(emulator->SendBytes(EncodeUt372Packet(6000.0)).ok());           // above 5000
  auto out = ReadUntil(*tach, 2, 1);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(tach->counters().malformed, 1u);
  EXPECT_EQ(out[0].time.sample_utime, out[0].time.receive_utime);
}

TEST(LineTachometerTest, UnitsTerminatorsAndFaults) {
  struct Case {
    const char* unit;
    const char* text;
    double omega;
  };
  for (const Case& c : {Case{"rpm", "600", 20 * M_PI}, Case{"hz", "10", 20 * M_PI},
                        Case{"rad/s", "62.8", 62.8}}) {
    auto emulator = LineTachEmulator::OpenPty();
    ASSERT_TRUE(emulator.ok());
    auto tach = Create("tachline://" + emulator->slave_path() + "?unit=" + c.unit);
    // The first line after start is dropped on purpose (it may be cut).
    ASSERT_TRUE(emulator->SendBytes("3.5\n").ok());
    ASSERT_TRUE(emulator->SendLine(c.text, true, "\n").ok());
    ASSERT_TRUE(emulator->SendLine(c.text, true, "\r\n").ok());
    ASSERT_TRUE(emulator->SendLine(c.text, true, "\r").ok());
    ASSERT_TRUE(emulator->SendLine("nan", false).ok());
    ASSERT_TRUE(emulator->SendLine("-5", false).ok());
    ASSERT_TRUE(emulator->SendLine("1e9", false).ok());
    ASSERT_TRUE(emulator->SendLine("speed=12", false).ok());
    ASSERT_TRUE(emulator->SendLine(std::string(300, '9'), false).ok());       // over-long
    ASSERT_TRUE(emulator->SendLine(std::string(" ") + c.text + " ", true).ok());
    auto out = ReadUntil(*tach, emulator->ledger().valid, emulator->ledger().malformed);
    ASSERT_EQ(out.size(), 4u) << c.unit;
    for (const auto& s : out) EXPECT_NEAR(s.omega_rad_per_s, c.omega, 1e-9) << c.unit;
    EXPECT_EQ(tach->counters().malformed, emulator->ledger().malformed) << c.unit;
    std::vector<drivers::TachometerSample> more;
    EXPECT_EQ(tach->Read(milliseconds(60), &more).code(), StatusCode::kDeadlineExceeded);
    EXPECT_GE(tach->counters().timeouts, 1u);
  }
}

TEST(TachometerFactoryTest, RejectsBadUrisAndSettings) {
  const toml::table none;
  auto code = [](const Result<std::unique_ptr<drivers::Tachometer>>& r) {
    return r.status().code();
  };
  EXPECT_TRUE(drivers::CreateTachometer("ut372:///dev/hidraw0", none).ok());
  EXPECT_TRUE(drivers::CreateTachometer("ut372+serial:///dev/ttyUSB0", none).ok());
  EXPECT_TRUE(drivers::CreateTachometer("tachline:///dev/ttyUSB1?unit=rpm&baud=9600", none).ok());
  EXPECT_EQ(code(drivers::CreateTachometer("tach:///dev/ttyUSB1", none)),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(code(drivers::CreateTachometer("tachline:///dev/ttyUSB1", none)),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(code(drivers::CreateTachometer("tachline:///dev/ttyUSB1?unit=rps", none)),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(code(drivers::CreateTachometer("ut372:///dev/hidraw0?baud=2400", none)),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(code(drivers::CreateTachometer("ut372+serial:///dev/ttyUSB0?baud=123", none)),
            StatusCode::kInvalidArgument);
  const toml::table misspelt{{"accept_hold", true}};
  EXPECT_EQ(code(drivers::CreateTachometer("ut372:///dev/hidraw0", misspelt)),
            StatusCode::kInvalidArgument);
  const toml::table negative_latency{{"latency_us", -1}};
  EXPECT_EQ(code(drivers::CreateTachometer("ut372:///dev/hidraw0", negative_latency)),
            StatusCode::kOutOfRange);
  EXPECT_EQ(code(drivers::CreateTachometer("tachline:///dev/ttyUSB1?unit=hz",
                                           toml::table{{"max_rad_per_s", 0.0}})),
            StatusCode::kOutOfRange);
  // A setting of another scheme is an error, not ignored.
  EXPECT_EQ(code(drivers::CreateTachometer("ut372:///dev/hidraw0", toml::table{{"unit", "rpm"}})),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(code(drivers::CreateTachometer("ut372:///dev/hidraw0?latency_us=x", none)),
            StatusCode::kInvalidArgument);
  auto missing = drivers::CreateTachometer("ut372:///dev/samara-no-such-hidraw", none);
  ASSERT_TRUE(missing.ok());
  EXPECT_EQ((*missing)->Configure().code(), StatusCode::kNotFound);
  auto missing_tty = drivers::CreateTachometer("tachline:///dev/samara-no-such-tty?unit=rpm", none);
  ASSERT_TRUE(missing_tty.ok());
  EXPECT_EQ((*missing_tty)->Configure().code(), StatusCode::kNotFound);
}

}  // namespace
}  // namespace samara::tachometer
