#include "drivers/gpd3303/protocol.h"

#include <limits>

#include <gtest/gtest.h>

namespace samara::drivers::gpd3303 {
namespace {

const ModelInfo& kModel = kGpd3303s;

TEST(GpdFormat, SetpointsRoundToTheStep) {
  EXPECT_EQ(*FormatSetVoltage(kModel, 1, 5.0), "VSET1:5.000\n");
  EXPECT_EQ(*FormatSetVoltage(kModel, 2, 12.3456), "VSET2:12.346\n");
  EXPECT_EQ(*FormatSetVoltage(kModel, 1, 32.0), "VSET1:32.000\n");
  // 32.0004 rounds to the step 32.000, which the instrument accepts.
  EXPECT_EQ(*FormatSetVoltage(kModel, 1, 32.0004), "VSET1:32.000\n");
  EXPECT_EQ(*FormatSetCurrent(kModel, 1, 1.2344), "ISET1:1.234\n");
  EXPECT_EQ(*FormatSetCurrent(kModel, 2, 0.0), "ISET2:0.000\n");
  EXPECT_EQ(*FormatSetCurrent(kModel, 2, -0.0004), "ISET2:0.000\n");
  EXPECT_DOUBLE_EQ(RoundToStep(1.0006, 0.001), 1.001);
}

TEST(GpdFormat, RejectsOutOfRangeBeforeTheWire) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(FormatSetVoltage(kModel, 1, 32.001).status().code(), StatusCode::kOutOfRange);
  EXPECT_EQ(FormatSetVoltage(kModel, 1, -0.01).status().code(), StatusCode::kOutOfRange);
  EXPECT_EQ(FormatSetCurrent(kModel, 1, 3.201).status().code(), StatusCode::kOutOfRange);
  EXPECT_EQ(FormatSetVoltage(kModel, 1, nan).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(FormatSetCurrent(kModel, 1, std::numeric_limits<double>::infinity()).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(FormatSetVoltage(kModel, 0, 1.0).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(FormatSetVoltage(kModel, 3, 1.0).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(FormatQuery(kModel, Reading::kOutputVoltage, 3).status().code(),
            StatusCode::kInvalidArgument);
}

TEST(GpdFormat, FifteenCharacterLimit) {
  EXPECT_TRUE(FrameCommand(kModel, std::string(15, 'A')).ok());
  EXPECT_EQ(FrameCommand(kModel, std::string(16, 'A')).status().code(), StatusCode::kOutOfRange);
  EXPECT_EQ(FrameCommand(kModel, "").status().code(), StatusCode::kOutOfRange);
  // The longest setpoint the driver can produce fits.
  EXPECT_LE(FormatSetVoltage(kModel, 2, 31.999)->size(), 16u);
}

TEST(GpdFormat, Queries) {
  EXPECT_EQ(*FormatQuery(kModel, Reading::kSetVoltage, 1), "VSET1?\n");
  EXPECT_EQ(*FormatQuery(kModel, Reading::kSetCurrent, 2), "ISET2?\n");
  EXPECT_EQ(*FormatQuery(kModel, Reading::kOutputVoltage, 1), "VOUT1?\n");
  EXPECT_EQ(*FormatQuery(kModel, Reading::kOutputCurrent, 2), "IOUT2?\n");
  EXPECT_EQ(FormatOutput(true), "OUT1\n");
  EXPECT_EQ(FormatOutput(false), "OUT0\n");
  EXPECT_EQ(FormatTracking(TrackingMode::kParallel), "TRACK2\n");
  EXPECT_EQ(*FormatBaud(57600), "BAUD1\n");
  EXPECT_FALSE(FormatBaud(38400).ok());
}

TEST(GpdReply, ReadingsWithAndWithoutUnit) {
  EXPECT_DOUBLE_EQ(*ParseReadingReply(kModel, Reading::kOutputVoltage, "5.000V\r"), 5.0);
  EXPECT_DOUBLE_EQ(*ParseReadingReply(kModel, Reading::kOutputVoltage, "5.000V\r\n"), 5.0);
  EXPECT_DOUBLE_EQ(*ParseReadingReply(kModel, Reading::kOutputVoltage, "5.000"), 5.0);
  EXPECT_DOUBLE_EQ(*ParseReadingReply(kModel, Reading::kOutputCurrent, "1.234A"), 1.234);
  EXPECT_DOUBLE_EQ(*ParseReadingReply(kModel, Reading::kSetCurrent, "0.500a"), 0.5);
  EXPECT_DOUBLE_EQ(*ParseReadingReply(kModel, Reading::kOutputCurrent, "-0.001A"), -0.001);
}

TEST(GpdReply, MalformedNeverParsesAsZero) {
  for (const char* line : {"", "\r", "V", "5.000A", "abc", "5.000VV", "5,000V", "0x5V",
                           "5.0 V 1", "\x7f" "5.000V", "5.0\x01V", "OK"}) {
    Result<double> r = ParseReadingReply(kModel, Reading::kOutputVoltage, line);
    EXPECT_FALSE(r.ok()) << "'" << line << "' parsed as " << (r.ok() ? *r : 0.0);
    EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument) << line;
  }
}

TEST(GpdReply, OutOfRangeAndNanReadings) {
  EXPECT_EQ(ParseReadingReply(kModel, Reading::kOutputVoltage, "99.000V").status().code(),
            StatusCode::kOutOfRange);
  EXPECT_EQ(ParseReadingReply(kModel, Reading::kOutputCurrent, "-1.000A").status().code(),
            StatusCode::kOutOfRange);
  EXPECT_EQ(ParseReadingReply(kModel, Reading::kOutputVoltage, "nanV").status().code(),
            StatusCode::kOutOfRange);
  EXPECT_EQ(ParseReadingReply(kModel, Reading::kOutputVoltage, "inf").status().code(),
            StatusCode::kOutOfRange);
  // Just above the settable range is a plausible reading.
  EXPECT_TRUE(ParseReadingReply(kModel, Reading::kOutputVoltage, "32.010V").ok());
}

// Output on, beep on, CH1 CV, CH2 CC, independent, 115200 baud. Manual order
// (bit 0 first, as libsigrok and PyGPD3303S read it): bits 0..7 =
// 1 0 0 1 1 1 0 0 -> "10011100"; the reversed order is "00111001".
TEST(GpdStatus, BothBitOrders) {
  for (auto [text, order] : {std::pair{"10011100", StatusBitOrder::kManual},
                             std::pair{"00111001", StatusBitOrder::kReversed}}) {
    Result<SupplyStatus> s = ParseStatusReply(text, order);
    ASSERT_TRUE(s.ok()) << s.status().ToString();
    EXPECT_TRUE(s->ch1_constant_voltage);
    EXPECT_FALSE(s->ch2_constant_voltage);
    EXPECT_EQ(s->tracking, TrackingMode::kIndependent);
    EXPECT_TRUE(s->beep);
    EXPECT_TRUE(s->output_on);
    EXPECT_EQ(s->baud, 115200);
    EXPECT_EQ(FormatStatus(*s, order), text);
  }
  // Decoded in the wrong order the same string means something else: here
  // "10011100" read bit 7 first has output off, series tracking (bits 2,3
  // are characters 5,4 = 1,1) and 57600 baud (bit 7 is character 0).
  Result<SupplyStatus> wrong = ParseStatusReply("10011100", StatusBitOrder::kReversed);
  ASSERT_TRUE(wrong.ok());
  EXPECT_FALSE(wrong->output_on);
  EXPECT_EQ(wrong->tracking, TrackingMode::kSeries);
  EXPECT_EQ(wrong->baud, 57600);
}

TEST(GpdStatus, EveryFieldRoundTripsInBothOrders) {
  for (StatusBitOrder order : {StatusBitOrder::kManual, StatusBitOrder::kReversed}) {
    for (TrackingMode tracking :
         {TrackingMode::kIndependent, TrackingMode::kSeries, TrackingMode::kParallel}) {
      for (int baud : kBaudRates) {
        for (int flags = 0; flags < 16; ++flags) {
          SupplyStatus s;
          s.ch1_constant_voltage = flags & 1;
          s.ch2_constant_voltage = flags & 2;
          s.beep = flags & 4;
          s.output_on = flags & 8;
          s.tracking = tracking;
          s.baud = baud;
          Result<SupplyStatus> back = ParseStatusReply(FormatStatus(s, order) + "\r\n", order);
          ASSERT_TRUE(back.ok());
          EXPECT_EQ(back->ch1_constant_voltage, s.ch1_constant_voltage);
          EXPECT_EQ(back->ch2_constant_voltage, s.ch2_constant_voltage);
          EXPECT_EQ(back->beep, s.beep);
          EXPECT_EQ(back->output_on, s.output_on);
          EXPECT_EQ(back->tracking, s.tracking);
          EXPECT_EQ(back->baud, s.baud);
        }
      }
    }
  }
}

TEST(GpdStatus, RejectsMalformedAndUnusedCodes) {
  for (const char* line : {"", "1001110", "100111000", "1001110x", "10011102", "1 1 0 1 0 1 X"}) {
    EXPECT_EQ(ParseStatusReply(line, StatusBitOrder::kManual).status().code(),
              StatusCode::kInvalidArgument) << line;
  }
  // Tracking bits 2,3 = 00.
  EXPECT_FALSE(ParseStatusReply("00000000", StatusBitOrder::kManual).ok());
  // Baud bits 6,7 = 11.
  EXPECT_FALSE(ParseStatusReply("00010011", StatusBitOrder::kManual).ok());
  EXPECT_EQ(*ParseStatusBitOrder("reversed"), StatusBitOrder::kReversed);
  EXPECT_EQ(*ParseStatusBitOrder("firmware"), StatusBitOrder::kReversed);  // its old name
  EXPECT_EQ(*ParseStatusBitOrder("manual"), StatusBitOrder::kManual);
  EXPECT_FALSE(ParseStatusBitOrder("msb").ok());
}

TEST(GpdStatus, ManualOrderIsWhatLibsigrokReads) {
  // libsigrok's sscanf("%1u%1u%1u%1u%1u%1u%1u%1u", &cc_cv_ch1, &cc_cv_ch2,
  // &track1, &track2, &beep, &output_enabled, &baud1, &baud2): the first
  // character is CH1 CC/CV, the sixth the output; %1u skips blanks.
  Result<SupplyStatus> s = ParseStatusReply("0101 0100\r", StatusBitOrder::kManual);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_FALSE(s->ch1_constant_voltage);  // CH1 in CC
  EXPECT_TRUE(s->ch2_constant_voltage);
  EXPECT_EQ(s->tracking, TrackingMode::kIndependent);
  EXPECT_FALSE(s->beep);
  EXPECT_TRUE(s->output_on);
  EXPECT_EQ(s->baud, 115200);
  EXPECT_FALSE(s->legacy_form);
}

TEST(GpdStatus, OldFirmwareFormIsParsedAsLibsigrokDoes) {
  // Firmware below about 2.00: "%1u %1u %1u %1u %1u X %1u X", then two
  // more lines. CH1 CV, CH2 CC, series tracking, beep off, output on.
  for (const char* line :
       {"1 0 1 1 0 X 1 X\r\n", "10110X1X", "1 0 1 1 0 X 1", " 1 0 1 1 0 X 1 X"}) {
    Result<SupplyStatus> s = ParseStatusReply(line, StatusBitOrder::kManual);
    ASSERT_TRUE(s.ok()) << line << ": " << s.status().ToString();
    EXPECT_TRUE(s->legacy_form);
    EXPECT_TRUE(s->ch1_constant_voltage);
    EXPECT_FALSE(s->ch2_constant_voltage);
    EXPECT_EQ(s->tracking, TrackingMode::kSeries);
    EXPECT_FALSE(s->beep);
    EXPECT_TRUE(s->output_on);
    EXPECT_FALSE(s->baud.has_value());  // the old form does not say
    // The old form is in the manual's order whatever the setting.
    EXPECT_TRUE(ParseStatusReply(line, StatusBitOrder::kReversed)->output_on);
  }
  SupplyStatus off;
  off.output_on = false;
  EXPECT_EQ(FormatLegacyStatus(off), "1 1 0 1 0 X 0 X");
  EXPECT_FALSE(ParseStatusReply(FormatLegacyStatus(off), StatusBitOrder::kManual)->output_on);
  for (const char* bad : {"1 0 1 1 0 Y 1 X", "1 0 1 1 0 X X", "1 0 1 1 X 1 X", "1 0 0 0 0 X 1 X"}) {
    EXPECT_EQ(ParseStatusReply(bad, StatusBitOrder::kManual).status().code(),
              StatusCode::kInvalidArgument)
        << bad;
  }
}

TEST(GpdIdentity, ParsesTheFourFields) {
  Result<Identity> id = ParseIdentityReply("GW INSTEK,GPD-3303S,SN:EM812345,V1.00\r\n");
  ASSERT_TRUE(id.ok()) << id.status().ToString();
  EXPECT_EQ(id->manufacturer, "GW INSTEK");
  EXPECT_EQ(id->model, "GPD-3303S");
  EXPECT_EQ(id->serial, "EM812345");
  EXPECT_EQ(id->firmware, "1.00");
  EXPECT_EQ(FindModel(id->model), &kGpd3303s);
  EXPECT_EQ(FindModel("gpd-3303s"), &kGpd3303s);
  EXPECT_EQ(FindModel("GPD-4303S"), nullptr);
  EXPECT_FALSE(ParseIdentityReply("GW INSTEK,GPD-3303S").ok());
  EXPECT_FALSE(ParseIdentityReply("a,b,c,d,e").ok());
  EXPECT_FALSE(ParseIdentityReply(",,,").ok());
}

TEST(GpdError, NoErrorAndErrors) {
  EXPECT_TRUE(ParseErrorReply("No Error.\r").ok());
  EXPECT_EQ(ParseErrorReply("Command Error").code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(ParseErrorReply("").code(), StatusCode::kInvalidArgument);
}

TEST(GpdDeviceSide, ParsesWhatTheHostFormats) {
  Result<Command> c = ParseCommandLine(kModel, *FormatSetVoltage(kModel, 2, 12.5));
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_EQ(c->kind, Command::Kind::kSetVoltage);
  EXPECT_EQ(c->channel, 2);
  EXPECT_DOUBLE_EQ(c->value, 12.5);

  c = ParseCommandLine(kModel, *FormatQuery(kModel, Reading::kOutputCurrent, 1));
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c->kind, Command::Kind::kQuery);
  EXPECT_EQ(c->reading, Reading::kOutputCurrent);
  EXPECT_EQ(c->channel, 1);

  c = ParseCommandLine(kModel, "out1\n");
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c->kind, Command::Kind::kOutput);
  EXPECT_EQ(c->mode, 1);
  EXPECT_EQ(ParseCommandLine(kModel, "TRACK2")->kind, Command::Kind::kTracking);
  EXPECT_EQ(ParseCommandLine(kModel, kStatusQuery)->kind, Command::Kind::kStatus);
  EXPECT_EQ(ParseCommandLine(kModel, kIdentifyQuery)->kind, Command::Kind::kIdentify);
  EXPECT_EQ(ParseCommandLine(kModel, kErrorQuery)->kind, Command::Kind::kError);

  for (const char* bad : {"", "OUT2", "VSET3:1.0", "VOUT1:5", "VSET1:", "VSET1:abc",
                          "TRACK3", "VSET1:33.000", "HELLO", "VSET1:1.000000000000"}) {
    EXPECT_FALSE(ParseCommandLine(kModel, bad).ok()) << bad;
  }
}

TEST(GpdDeviceSide, RepliesAndReadings) {
  EXPECT_EQ(FrameReply("5.000V", ReplyTerminator::kCr), "5.000V\r");
  EXPECT_EQ(FrameReply("5.000V", ReplyTerminator::kCrLf), "5.000V\r\n");
  EXPECT_EQ(FormatReading(Reading::kOutputVoltage, 5.0), "5.000V");
  EXPECT_EQ(FormatReading(Reading::kSetCurrent, 1.2344), "1.234A");
}

}  // namespace
}  // namespace samara::drivers::gpd3303
