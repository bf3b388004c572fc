#include "drivers/tachometer/ut372_protocol.h"

#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace samara::tachometer {
namespace {

std::span<const uint8_t> Bytes(const std::string& s) {
  return {reinterpret_cast<const uint8_t*>(s.data()), s.size()};
}

// Packets written by hand from the spec: byte 0, five digit pairs (least
// significant first), ten time characters, flags 1, flags 2, CR LF.
std::string Packet(const std::string& digits, const std::string& flags1 = "00",
                   const std::string& flags2 = "01") {
  return "0" + digits + "0000000000" + flags1 + flags2 + "\r\n";
}

Ut372Error ParseReason(const std::string& packet) {
  Ut372Error reason = Ut372Error::kNone;
  EXPECT_FALSE(ParseUt372Packet(Bytes(packet), &reason).ok());
  return reason;
}

TEST(Ch9325Test, BaudFeatureReportFor2400) {
  // Report number 0, 0x0960 = 2400 little-endian, two zero bytes, 8 data bits.
  const std::array<uint8_t, 6> expected = {0x00, 0x60, 0x09, 0x00, 0x00, 0x03};
  EXPECT_EQ(Ch9325SetBaudReport(2400), expected);
  const std::array<uint8_t, 6> b9600 = {0x00, 0x80, 0x25, 0x00, 0x00, 0x02};
  EXPECT_EQ(Ch9325SetBaudReport(9600, 7), b9600);
}

TEST(Ch9325Test, PayloadOfInputReports) {
  const uint8_t one[8] = {0xF1, '7', 0, 0, 0, 0, 0, 0};
  auto p = Ch9325Payload(one);
  ASSERT_TRUE(p.ok());
  ASSERT_EQ(p->size(), 1u);
  EXPECT_EQ((*p)[0], '7');
  const uint8_t none[8] = {0xF0, 'x', 'x', 'x', 'x', 'x', 'x', 'x'};
  EXPECT_EQ(Ch9325Payload(none)->size(), 0u);
  const uint8_t seven[8] = {0xF7, '1', '2', '3', '4', '5', '6', '7'};
  EXPECT_EQ(Ch9325Payload(seven)->size(), 7u);
  const uint8_t eight[8] = {0xF8, '1', '2', '3', '4', '5', '6', '7'};
  EXPECT_EQ(Ch9325Payload(eight).status().code(), StatusCode::kInvalidArgument);
  const uint8_t no_marker[8] = {0x01, '1', 0, 0, 0, 0, 0, 0};
  EXPECT_EQ(Ch9325Payload(no_marker).status().code(), StatusCode::kInvalidArgument);
  const uint8_t short_report[2] = {0xF3, '1'};
  EXPECT_FALSE(Ch9325Payload(short_report).ok());
  EXPECT_FALSE(Ch9325Payload({}).ok());
}

TEST(Ch9325Test, ReportsRoundTripThroughTheFramer) {
  const std::string stream = Packet("3=657<5>60") + Packet("7;000000000000");
  for (size_t per : {1u, 3u, 7u}) {
    std::vector<uint8_t> back;
    for (const auto& report : Ch9325Reports(Bytes(stream), per)) {
      auto payload = Ch9325Payload(report);
      ASSERT_TRUE(payload.ok());
      back.insert(back.end(), payload->begin(), payload->end());
    }
    EXPECT_EQ(std::string(back.begin(), back.end()), stream) << per;
  }
}

TEST(Ut372PacketTest, HandMadeReadingOf12345Rpm) {
  // 5 = 0x3D "3=", 4 = 0x65, 3 = 0x7C "7<", 2 = 0x5E "5>", 1 = 0x60.
  auto r = ParseUt372Packet(Bytes(Packet("3=657<5>60")));
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->value, 12345.0);
  EXPECT_EQ(r->decimals, 0);
  EXPECT_TRUE(r->flags.rpm);
  EXPECT_FALSE(r->flags.count);
  EXPECT_EQ(*Ut372SpeedRpm(*r, Ut372Policy{}), 12345.0);
}

TEST(Ut372PacketTest, EveryDigitOfTheSegmentTable) {
  // The pairs as the meter sends them (0x3A..0x3F for A..F).
  const char* pairs[10] = {"7;", "60", "5>", "7<", "65", "3=", "3?", "70", "7?", "7="};
  for (int d = 0; d < 10; ++d) {
    auto r = ParseUt372Packet(Bytes(Packet(std::string(pairs[d]) + "00000000")));
    ASSERT_TRUE(r.ok()) << d << ": " << r.status().ToString();
    EXPECT_EQ(r->value, d);
    // Same digit in the ten-thousands place, zeros below.
    auto high = ParseUt372Packet(Bytes(Packet(std::string("7;7;7;7;") + pairs[d])));
    ASSERT_TRUE(high.ok()) << d;
    EXPECT_EQ(high->value, d * 10000.0);
    const auto encoded = EncodeUt372Pair(kUt372Segments[d]);
    EXPECT_EQ(std::string(encoded.begin(), encoded.end()), pairs[d]);
  }
}

TEST(Ut372PacketTest, DecimalPointDividesByTheDigitPosition) {
  // "0.5": digit 0 = 5, digit 1 = 0 with the point (0xFB = "?;"), blanks.
  auto half = ParseUt372Packet(Bytes(Packet("3=?;000000")));
  ASSERT_TRUE(half.ok()) << half.status().ToString();
  EXPECT_DOUBLE_EQ(half->value, 0.5);
  EXPECT_EQ(half->decimals, 1);
  // "1234.5": the point on digit 1 (4 | 0x80 = 0xE5 = ">5").
  auto r = ParseUt372Packet(Bytes(Packet("3=>57<5>60")));
  ASSERT_TRUE(r.ok());
  EXPECT_DOUBLE_EQ(r->value, 1234.5);
  // "12.345": the point on digit 3 (2 | 0x80 = 0xDE = "=>").
  auto s = ParseUt372Packet(Bytes(Packet("3=657<=>60")));
  ASSERT_TRUE(s.ok());
  EXPECT_DOUBLE_EQ(s->value, 12.345);
  // A point on digit 0 changes nothing (divisor 10^0), as in sigrok.
  auto t = ParseUt372Packet(Bytes(Packet("?=00000000")));
  ASSERT_TRUE(t.ok());
  EXPECT_EQ(t->value, 9.0);
  EXPECT_EQ(ParseReason(Packet("3=>5>5607;")), Ut372Error::kBadDigit);  // two points
}

TEST(Ut372PacketTest, EncodeParseRoundTrip) {
  for (double rpm : {0.0, 7.0, 60.0, 999.0, 1234.0, 18000.0, 99998.0}) {
    const auto p = EncodeUt372Packet(rpm);
    auto r = ParseUt372Packet(p);
    ASSERT_TRUE(r.ok()) << rpm << ": " << r.status().ToString();
    EXPECT_EQ(r->value, rpm);
  }
  for (int decimals = 1; decimals <= 4; ++decimals) {
    const auto p = EncodeUt372Packet(1.5, decimals);
    auto r = ParseUt372Packet(p);
    ASSERT_TRUE(r.ok()) << decimals << ": " << r.status().ToString();
    EXPECT_DOUBLE_EQ(r->value, 1.5);
    EXPECT_EQ(r->decimals, decimals);
  }
}

TEST(Ut372PacketTest, FlagsDecideValidity) {
  EXPECT_EQ(ParseReason(Packet("3=657<5>60", "00", "00")), Ut372Error::kNotMeasuring);
  EXPECT_EQ(ParseReason(Packet("3=657<5>60", "00", "10")), Ut372Error::kNotMeasuring);  // MAX only
  // COUNT mode parses but is no speed.
  auto count = ParseUt372Packet(Bytes(Packet("3=657<5>60", "00", "02")));
  ASSERT_TRUE(count.ok());
  EXPECT_TRUE(count->flags.count);
  Ut372Error reason;
  EXPECT_FALSE(Ut372SpeedRpm(*count, Ut372Policy{}, &reason).ok());
  EXPECT_EQ(reason, Ut372Error::kCountMode);
  // MAX / MIN / AVE and HOLD show stored values.
  for (const char* f2 : {"11", "21", "41"}) {
    auto held = ParseUt372Packet(Bytes(Packet("3=657<5>60", "00", f2)));
    ASSERT_TRUE(held.ok());
    EXPECT_FALSE(Ut372SpeedRpm(*held, Ut372Policy{}, &reason).ok());
    EXPECT_EQ(reason, Ut372Error::kHeldValue) << f2;
    EXPECT_TRUE(Ut372SpeedRpm(*held, Ut372Policy{true, 99999.0}).ok()) << f2;
  }
  auto hold = ParseUt372Packet(Bytes(Packet("3=657<5>60", "04", "01")));
  ASSERT_TRUE(hold.ok());
  EXPECT_TRUE(hold->flags.hold);
  EXPECT_FALSE(Ut372SpeedRpm(*hold, Ut372Policy{}).ok());
  // Battery and LED flags do not invalidate a reading.
  auto battery = ParseUt372Packet(Bytes(Packet("3=657<5>60", "12", "01")));
  ASSERT_TRUE(battery.ok());
  EXPECT_TRUE(battery->flags.battery);
  EXPECT_TRUE(battery->flags.led);
  EXPECT_TRUE(Ut372SpeedRpm(*battery, Ut372Policy{}).ok());
}

TEST(Ut372PacketTest, OverflowDisplayIsRejected) {
  auto full = ParseUt372Packet(Bytes(Packet("7=7=7=7=7=")));
  ASSERT_TRUE(full.ok());
  EXPECT_EQ(full->value, 99999.0);
  Ut372Error reason;
  Result<double> rpm = Ut372SpeedRpm(*full, Ut372Policy{}, &reason);
  EXPECT_EQ(rpm.status().code(), StatusCode::kOutOfRange);
  EXPECT_EQ(reason, Ut372Error::kOverflow);
  auto below = ParseUt372Packet(Bytes(Packet("7?7=7=7=7=")));
  EXPECT_EQ(*Ut372SpeedRpm(*below, Ut372Policy{}), 99998.0);
}

TEST(Ut372PacketTest, ZeroLOverloadIsAnOverflowNotABadDigit) {
  // "0L": digit 0 (least significant) is the L glyph, segments d e f =
  // 0x0B, sent as "0;"; digit 1 is the 0 glyph 0x7B, sent as "7;".
  const std::string zero_l = Packet("0;7;000000");
  Ut372Error reason = Ut372Error::kNone;
  auto r = ParseUt372Packet(Bytes(zero_l), &reason);
  EXPECT_EQ(r.status().code(), StatusCode::kOutOfRange);
  EXPECT_EQ(reason, Ut372Error::kOverflow);
  EXPECT_NE(r.status().message().find("0L"), std::string::npos) << r.status().message();
  const auto built = EncodeUt372OverloadPacket();
  EXPECT_EQ(std::string(built.begin(), built.end()), zero_l);
  // The L glyph beside real digits is no overload: a bad digit.
  EXPECT_EQ(ParseReason(Packet("0;60000000")), Ut372Error::kBadDigit);
  // The 0 glyph alone is a reading of zero.
  auto zero = ParseUt372Packet(Bytes(Packet("7;00000000")));
  ASSERT_TRUE(zero.ok());
  EXPECT_EQ(zero->value, 0.0);
}

TEST(Ut372PacketTest, MalformedPackets) {
  std::string good = Packet("3=657<5>60");
  EXPECT_EQ(ParseReason(good.substr(0, 26)), Ut372Error::kBadLength);
  EXPECT_EQ(ParseReason(good + "x"), Ut372Error::kBadLength);
  std::string no_cr = good;
  no_cr[25] = 'x';
  EXPECT_EQ(ParseReason(no_cr), Ut372Error::kBadLength);
  std::string letter = good;
  letter[3] = 'A';  // already-shifted hex is not what the meter sends
  Ut372Error reason;
  auto r = ParseUt372Packet(Bytes(letter), &reason);
  EXPECT_EQ(reason, Ut372Error::kBadPair);
  EXPECT_NE(r.status().message().find("byte 3"), std::string::npos) << r.status().message();
  std::string in_flags = good;
  in_flags[24] = '/';
  EXPECT_EQ(ParseReason(in_flags), Ut372Error::kBadPair);
  EXPECT_EQ(ParseReason(Packet("78000000000")), Ut372Error::kBadLength);
  EXPECT_EQ(ParseReason(Packet("7800000000")), Ut372Error::kBadDigit);   // "conf" screen
  EXPECT_EQ(ParseReason(Packet("3=0060000000")), Ut372Error::kBadLength);
  EXPECT_EQ(ParseReason(Packet("3=00600000")), Ut372Error::kBadDigit);   // hole in the digits
  EXPECT_EQ(ParseReason(Packet("0000000000")), Ut372Error::kBadDigit);   // blank display
  EXPECT_EQ(ParseReason(Packet("3=80000000")), Ut372Error::kBadDigit);   // blank with a point
}

TEST(LineFramerTest, SkipsTheTailBeforeTheFirstLineEnd) {
  LineFramer framer;
  std::vector<std::string> lines;
  const std::string packet = Packet("3=657<5>60");
  const std::string stream = packet.substr(10) + packet + packet.substr(0, 5);
  framer.Push(Bytes(stream), &lines);
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0], packet);
  EXPECT_EQ(framer.skipped_bytes(), packet.size() - 10);
  EXPECT_EQ(framer.pending_bytes(), 5u);
  framer.Push(Bytes(packet.substr(5)), &lines);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[1], packet);
}

TEST(LineFramerTest, HandsOverRunsWithoutLineEnd) {
  LineFramer framer(54, /*sync_first=*/false);
  std::vector<std::string> lines;
  framer.Push(Bytes(std::string(200, '7')), &lines);
  EXPECT_EQ(lines.size(), 3u);
  for (const auto& l : lines) EXPECT_FALSE(ParseUt372Packet(Bytes(l)).ok());
}

TEST(Ut372Test, RpmToRadPerS) {
  EXPECT_DOUBLE_EQ(RpmToRadPerS(60.0), 2.0 * M_PI);
  EXPECT_DOUBLE_EQ(RpmToRadPerS(0.0), 0.0);
}

}  // namespace
}  // namespace samara::tachometer
