#include "drivers/power_module/protocol.h"

#include <cmath>
#include <limits>
#include <optional>
#include <random>
#include <string>

#include <gtest/gtest.h>

namespace samara::power_module {
namespace {

LineError ReasonOf(std::string_view line) {
  LineError reason = LineError::kNone;
  Result<PowerLine> r = ParsePowerLine(line, &reason);
  EXPECT_FALSE(r.ok()) << line;
  return reason;
}

// Checksums computed independently (Python: XOR of the bytes between '$'
// and '*'); these are the examples of PROTOCOL.md.
TEST(PowerProtocolTest, ParsesTheDocumentedEngineeringLine) {
  Result<PowerLine> r = ParsePowerLine("$PWR,42,1033333,12.3456,0.5000*53");
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->kind, PowerLine::Kind::kEngineering);
  EXPECT_EQ(r->sequence, 42u);
  EXPECT_EQ(r->module_time_us, 1033333u);
  EXPECT_DOUBLE_EQ(r->voltage_V, 12.3456);
  EXPECT_DOUBLE_EQ(r->current_A, 0.5);
}

TEST(PowerProtocolTest, ParsesTheDocumentedRawLineAndToleratesCr) {
  Result<PowerLine> r = ParsePowerLine("$PWRRAW,7,2000000,20000,13500*11\r");
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->kind, PowerLine::Kind::kRaw);
  EXPECT_EQ(r->sequence, 7u);
  EXPECT_EQ(r->voltage_code, 20000);
  EXPECT_EQ(r->current_code, 13500);
}

TEST(PowerProtocolTest, ChecksumIsCaseInsensitiveHex) {
  EXPECT_TRUE(ParsePowerLine("$PWRRAW,7,2000000,20000,13500*11").ok());
  const uint8_t sum = LineChecksum("PWR,0,0,1.0,2.0");
  const std::string mixed_case = {"0123456789ABCDEF"[sum >> 4], "0123456789abcdef"[sum & 15]};
  EXPECT_TRUE(ParsePowerLine("$PWR,0,0,1.0,2.0*" + mixed_case).ok());
}

TEST(PowerProtocolTest, FormatRoundTrips) {
  PowerLine line;
  line.sequence = 4294967295u;
  line.module_time_us = 123;
  line.voltage_V = 3.7;
  line.current_A = -1.25;
  const std::string text = FormatPowerLine(line);
  EXPECT_EQ(text, WithChecksum("$PWR,4294967295,123,3.7000,-1.2500"));
  Result<PowerLine> back = ParsePowerLine(text);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->sequence, line.sequence);
  EXPECT_DOUBLE_EQ(back->current_A, -1.25);
  EXPECT_EQ(FormatPowerLine([] {
              PowerLine raw;
              raw.kind = PowerLine::Kind::kRaw;
              raw.sequence = 7;
              raw.module_time_us = 2000000;
              raw.voltage_code = 20000;
              raw.current_code = 13500;
              return raw;
            }()),
            "$PWRRAW,7,2000000,20000,13500*11");
}

TEST(PowerProtocolTest, RejectsEachMalformationWithItsReason) {
  EXPECT_EQ(ReasonOf(""), LineError::kNoStart);
  EXPECT_EQ(ReasonOf("PWR,42,1033333,12.3456,0.5000*53"), LineError::kNoStart);
  EXPECT_EQ(ReasonOf("$PWR,42,1033333,12.3456,0.5000"), LineError::kNoChecksum);
  EXPECT_EQ(ReasonOf("$PWR,42,1033333,12.34"), LineError::kNoChecksum);   // partial
  EXPECT_EQ(ReasonOf("$PWR,42,1033333,12.3456,0.5000*5"), LineError::kNoChecksum);
  EXPECT_EQ(ReasonOf("$PWR,42,1033333,12.3456,0.5000*G3"), LineError::kNoChecksum);
  EXPECT_EQ(ReasonOf("$PWR,42,1033333,12.3456,0.5000*54"), LineError::kBadChecksum);
  EXPECT_EQ(ReasonOf("$PWR,43,1033333,12.3456,0.5000*53"), LineError::kBadChecksum);
  EXPECT_EQ(ReasonOf(WithChecksum("$PWX,1,2,3,4")), LineError::kUnknownTag);
  EXPECT_EQ(ReasonOf(WithChecksum("$PWR,1,2,3")), LineError::kFieldCount);
  EXPECT_EQ(ReasonOf(WithChecksum("$PWR,1,2,3,4,5")), LineError::kFieldCount);
  EXPECT_EQ(ReasonOf(WithChecksum("$PWR,1,2,3,4,5,6,7")), LineError::kFieldCount);
  EXPECT_EQ(ReasonOf(WithChecksum("$PWR,1,2,nan,0.1")), LineError::kBadNumber);
  EXPECT_EQ(ReasonOf(WithChecksum("$PWR,1,2,NaN,0.1")), LineError::kBadNumber);
  EXPECT_EQ(ReasonOf(WithChecksum("$PWR,1,2,inf,0.1")), LineError::kBadNumber);
  EXPECT_EQ(ReasonOf(WithChecksum("$PWR,1,2,1e3,0.1")), LineError::kBadNumber);
  EXPECT_EQ(ReasonOf(WithChecksum("$PWR,1,2,,0.1")), LineError::kBadNumber);
  EXPECT_EQ(ReasonOf(WithChecksum("$PWR,1,2,+4,0.1")), LineError::kBadNumber);
  EXPECT_EQ(ReasonOf(WithChecksum("$PWR,-1,2,4,0.1")), LineError::kBadNumber);
  EXPECT_EQ(ReasonOf(WithChecksum("$PWR,4294967296,2,4,0.1")), LineError::kBadNumber);
  EXPECT_EQ(ReasonOf(WithChecksum("$PWR,1,2,4 ,0.1")), LineError::kBadNumber);
  EXPECT_EQ(ReasonOf(WithChecksum("$PWRRAW,1,2,4.5,3")), LineError::kBadNumber);
  EXPECT_EQ(ReasonOf("$" + std::string(kMaxLineBytes, 'A')), LineError::kTooLong);
}

// Found by fuzz_power_line (issue 12; test/fuzz/corpus/power_line/
// regression_70_nines_voltage): a voltage of 70 nines and "4.2" fitted in
// 92 bytes, parsed as 1e70 V, and formatted back into a line longer than
// kMaxLineBytes that the parser refused.
TEST(PowerProtocolTest, ValuesWithMoreDigitsThanAReadingAreRejected) {
  const std::string fuzzed =
      "$PWR,0,1000,99999999999999999999999999999999999999999999999999999999999999999999994.2,0.1*63";
  ASSERT_EQ(fuzzed, WithChecksum("$PWR,0,1000," + std::string(70, '9') + "4.2,0.1"));
  ASSERT_LE(fuzzed.size(), kMaxLineBytes);
  LineError reason = LineError::kNone;
  std::optional<uint32_t> sequence;
  Result<PowerLine> r = ParsePowerLine(fuzzed, &reason, &sequence);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(reason, LineError::kTooManyDigits);
  EXPECT_STREQ(LineErrorName(reason), "too_many_digits");
  EXPECT_EQ(sequence, 0u);  // counted malformed, not a sequence gap
  EXPECT_NE(r.status().message().find("column 12"), std::string::npos) << r.status().message();
  EXPECT_NE(r.status().message().find("71 digits before the point"), std::string::npos)
      << r.status().message();

  // The bounds, on either value field, with and without a sign.
  EXPECT_TRUE(ParsePowerLine(WithChecksum("$PWR,1,2,999999.999999,-999999.999999")).ok());
  EXPECT_TRUE(ParsePowerLine(WithChecksum("$PWR,1,2,0.000001,-123456")).ok());
  EXPECT_EQ(ReasonOf(WithChecksum("$PWR,1,2,1000000,0.1")), LineError::kTooManyDigits);
  EXPECT_EQ(ReasonOf(WithChecksum("$PWR,1,2,4.2,0.0000001")), LineError::kTooManyDigits);
  EXPECT_EQ(ReasonOf(WithChecksum("$PWR,1,2,4.2,-1234567.5")), LineError::kTooManyDigits);
  EXPECT_EQ(ReasonOf(WithChecksum("$PWR,1,2,0000004.2,0.1")), LineError::kTooManyDigits);
  // Raw codes are bounded by the ADC's range, not by digits.
  EXPECT_TRUE(ParsePowerLine(WithChecksum("$PWRRAW,1,2,1234567890,-1234567890")).ok());
}

// Every value the parser accepts formats back, at the formatter's widest
// precision, into a line within kMaxLineBytes that parses to the same
// numbers: the fuzzer's invariant on the widest fields.
TEST(PowerProtocolTest, WidestAcceptedLineFormatsBackExactly) {
  for (const char* values : {"-999999.999999,-999999.999999", "999999.999999,0.000001",
                             "-0.000001,123456.5"}) {
    const std::string text =
        WithChecksum(std::string("$PWR,4294967295,4294967295,") + values);
    Result<PowerLine> first = ParsePowerLine(text);
    ASSERT_TRUE(first.ok()) << text << ": " << first.status().ToString();
    for (int precision : {6, 9, 100}) {
      const std::string again_text = FormatPowerLine(*first, precision);
      EXPECT_LE(again_text.size(), kMaxLineBytes);
      Result<PowerLine> again = ParsePowerLine(again_text);
      ASSERT_TRUE(again.ok()) << again_text << ": " << again.status().ToString();
      EXPECT_EQ(again->voltage_V, first->voltage_V) << again_text;
      EXPECT_EQ(again->current_A, first->current_A) << again_text;
    }
  }
}

TEST(PowerProtocolTest, ErrorsNameTheColumn) {
  Result<PowerLine> r = ParsePowerLine(WithChecksum("$PWR,1,2,abc,0.1"));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find("column 9"), std::string::npos) << r.status().message();
}

TEST(PowerProtocolTest, AdcScalingOfSignedAndUnsignedCodes) {
  AdcScaling adc;  // ADS1115 at ±6.144 V: 187.5 µV per code
  ASSERT_TRUE(adc.Validate().ok());
  EXPECT_DOUBLE_EQ(*adc.CodeToVolts(20000), 3.75);
  EXPECT_DOUBLE_EQ(*adc.CodeToVolts(-32768), -6.144);
  EXPECT_DOUBLE_EQ(*adc.CodeToVolts(32767), 32767 * 6.144 / 32768);
  EXPECT_EQ(adc.CodeToVolts(32768).status().code(), StatusCode::kOutOfRange);
  EXPECT_EQ(adc.CodeToVolts(-32769).status().code(), StatusCode::kOutOfRange);
  adc.is_signed = false;
  adc.bits = 12;
  adc.full_scale_V = 3.3;
  EXPECT_DOUBLE_EQ(*adc.CodeToVolts(2048), 1.65);
  EXPECT_EQ(adc.CodeToVolts(-1).status().code(), StatusCode::kOutOfRange);
  EXPECT_EQ(adc.CodeToVolts(4096).status().code(), StatusCode::kOutOfRange);
  adc.bits = 1;
  EXPECT_FALSE(adc.Validate().ok());
}

TEST(PowerProtocolTest, RawLineToReadingThroughDividerAndAcs712) {
  AdcScaling adc;
  adc.divider_ratio = 2.0;
  adc.current = Acs712_05B();
  PowerLine line = *ParsePowerLine("$PWRRAW,7,2000000,20000,13500*11");
  Result<PowerReading> r = ToReading(line, adc, 0.0, ReadingLimits{});
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_DOUBLE_EQ(r->voltage_V, 7.5);
  // 13500 codes = 2.53125 V; (2.53125 - 2.5) / 0.185 V/A.
  EXPECT_NEAR(r->current_A, 0.03125 / 0.185, 1e-12);
}

TEST(PowerProtocolTest, EngineeringLineSubtractsOffsetAndChecksLimits) {
  PowerLine line;
  line.voltage_V = 4.0;
  line.current_A = 1.5;
  Result<PowerReading> r = ToReading(line, AdcScaling{}, 0.25, ReadingLimits{});
  ASSERT_TRUE(r.ok());
  EXPECT_DOUBLE_EQ(r->current_A, 1.25);
  line.voltage_V = -5.0;
  EXPECT_EQ(ToReading(line, AdcScaling{}, 0.0, ReadingLimits{}).status().code(),
            StatusCode::kOutOfRange);
  line.voltage_V = 61.0;
  EXPECT_EQ(ToReading(line, AdcScaling{}, 0.0, ReadingLimits{}).status().code(),
            StatusCode::kOutOfRange);
  line.voltage_V = 4.0;
  line.current_A = -31.0;
  EXPECT_EQ(ToReading(line, AdcScaling{}, 0.0, ReadingLimits{}).status().code(),
            StatusCode::kOutOfRange);
}

TEST(CurrentTransducerTest, LemGhs10SmeFromItsDatasheet) {
  const CurrentTransducer lem = LemGhs10Sme();
  ASSERT_TRUE(lem.Validate().ok());
  // 800 mV at I_PN = 10 A around the 2.5 V reference.
  EXPECT_NEAR(*lem.CurrentFromVolts(3.3), 10.0, 1e-12);
  EXPECT_NEAR(*lem.CurrentFromVolts(1.7), -10.0, 1e-12);
  EXPECT_NEAR(*lem.CurrentFromVolts(2.5), 0.0, 1e-12);
  EXPECT_EQ(lem.CurrentFromVolts(4.6).status().code(), StatusCode::kOutOfRange);  // 26.25 A
  EXPECT_EQ(lem.CurrentFromVolts(std::nan("")).status().code(), StatusCode::kInvalidArgument);
  CurrentTransducer zero = lem;
  zero.sensitivity_V_per_A = 0.0;
  EXPECT_EQ(zero.Validate().code(), StatusCode::kInvalidArgument);
}

TEST(SequenceTrackerTest, CountsGapsAcrossTheWrap) {
  SequenceTracker t;
  EXPECT_EQ(t.Observe(4294967290u), SequenceTracker::Verdict::kAccept);
  EXPECT_EQ(t.Observe(4294967295u), SequenceTracker::Verdict::kAccept);  // 4 lost
  EXPECT_EQ(t.Observe(1u), SequenceTracker::Verdict::kAccept);           // 0 lost
  EXPECT_EQ(t.Observe(2u), SequenceTracker::Verdict::kAccept);
  EXPECT_EQ(t.dropped(), 5u);
}

TEST(SequenceTrackerTest, LateAndDuplicateLinesAreDiscarded) {
  SequenceTracker t;
  t.Observe(10);
  t.Observe(12);                                                   // 11 counted lost
  EXPECT_EQ(t.Observe(11), SequenceTracker::Verdict::kLate);       // it came late
  EXPECT_EQ(t.Observe(13), SequenceTracker::Verdict::kAccept);
  EXPECT_EQ(t.Observe(13), SequenceTracker::Verdict::kLate);       // duplicate
  EXPECT_EQ(t.dropped(), 1u);
  EXPECT_EQ(t.late(), 2u);
  EXPECT_EQ(t.restarts(), 0u);
}

TEST(SequenceTrackerTest, RestartIsNotCountedAsLoss) {
  SequenceTracker t(/*max_gap=*/100, /*reorder_window=*/8);
  t.Observe(500);
  EXPECT_EQ(t.Observe(0), SequenceTracker::Verdict::kRestart);       // far back
  EXPECT_EQ(t.Observe(1), SequenceTracker::Verdict::kAccept);
  EXPECT_EQ(t.Observe(1000), SequenceTracker::Verdict::kRestart);    // far ahead
  EXPECT_EQ(t.dropped(), 0u);
  EXPECT_EQ(t.restarts(), 2u);
  // A restart just below the old counter: three "late" lines in a row.
  SequenceTracker u;
  u.Observe(5);
  EXPECT_EQ(u.Observe(0), SequenceTracker::Verdict::kLate);
  EXPECT_EQ(u.Observe(1), SequenceTracker::Verdict::kLate);
  EXPECT_EQ(u.Observe(2), SequenceTracker::Verdict::kRestart);
  EXPECT_EQ(u.Observe(3), SequenceTracker::Verdict::kAccept);
  EXPECT_EQ(u.dropped(), 0u);
}

TEST(ModuleClockTest, FollowsTheLowerEnvelopeThroughJitterWrapAndDrift) {
  // Synthetic stream: module clock 50 ppm slow against the host, 30 Hz,
  // starting 2 s before the 32-bit wrap; receive = true time + 2 ms fixed
  // delay + exponential jitter (mean 8 ms), std::mt19937_64 seed 7.
  std::mt19937_64 rng(7);
  std::exponential_distribution<double> jitter(1.0 / 8000.0);
  ModuleClock clock(200.0);
  const int64_t host0 = 1'700'000'000'000'000;
  const uint32_t module0 = 4294967295u - 2'000'000u;
  double worst_error = 0.0;
  int64_t last = 0;
  for (int k = 0; k < 30 * 120; ++k) {
    const double true_us = k * 33333.0;
    const uint32_t module = module0 + static_cast<uint32_t>(std::llround(true_us * (1.0 - 50e-6)));
    const int64_t host_true = host0 + static_cast<int64_t>(true_us);
    const int64_t receive = host_true + 2000 + static_cast<int64_t>(jitter(rng));
    const int64_t mapped = clock.Map(module, receive);
    EXPECT_LE(mapped, receive);
    if (k > 0) {
      EXPECT_GT(mapped, last);
    }
    last = mapped;
    if (k > 30 * 10) {
      worst_error = std::max(worst_error, std::abs(double(mapped - (host_true + 2000))));
    }
  }
  // Receive jitter is up to tens of ms; the mapped time stays within 1 ms of
  // the true time plus the fixed delay once the envelope has settled.
  EXPECT_LT(worst_error, 1000.0);
}

}  // namespace
}  // namespace samara::power_module
