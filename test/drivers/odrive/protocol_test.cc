#include "drivers/odrive/protocol.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

namespace samara::drivers::odrive {
namespace {

constexpr LineOptions kChecksum{.checksum = true, .comment = {}};

TEST(OdriveChecksum, XorOfEveryByte) {
  // 'v' 0x76 ^ ' ' 0x20 = 0x56; ^ '0' 0x30 = 0x66; ^ ' ' = 0x46; ^ '1' 0x31
  // = 0x77; ^ '.' 0x2e = 0x59; ^ '5' 0x35 = 0x6c; ^ ' ' = 0x4c = 76.
  EXPECT_EQ(Checksum("v 0 1.5 "), 76);
  // 'f' 0x66 ^ 0x20 = 0x46; ^ 0x30 = 0x76; ^ 0x20 = 0x56 = 86.
  EXPECT_EQ(Checksum("f 0 "), 86);
  EXPECT_EQ(Checksum(""), 0);
}

TEST(OdriveFormat, VelocityPlainAndChecksummed) {
  EXPECT_EQ(*FormatVelocity(0, 1.5, std::nullopt), "v 0 1.5\n");
  EXPECT_EQ(*FormatVelocity(0, 1.5, std::nullopt, kChecksum), "v 0 1.5 *76\n");
  EXPECT_EQ(*FormatVelocity(1, -0.25, 0.1), "v 1 -0.25 0.1\n");
  EXPECT_EQ(*FormatVelocity(0, 0.0, std::nullopt), "v 0 0\n");
  EXPECT_EQ(*FormatVelocity(0, -0.0, std::nullopt), "v 0 0\n");
}

TEST(OdriveFormat, CommentGoesAfterChecksum) {
  LineOptions options{.checksum = true, .comment = "spin"};
  EXPECT_EQ(*FormatFeedbackQuery(0, options), "f 0 *86 ; spin\n");
  EXPECT_EQ(*FormatWatchdogFeed(1, {.checksum = false, .comment = "feed"}), "u 1 ; feed\n");
}

TEST(OdriveFormat, ReadAndWrite) {
  EXPECT_EQ(*FormatRead("axis0.current_state"), "r axis0.current_state\n");
  // Checksum over "r axis0.current_state " (22 bytes) is 46.
  EXPECT_EQ(*FormatRead("axis0.current_state", kChecksum), "r axis0.current_state *46\n");
  EXPECT_EQ(*FormatWrite("axis0.requested_state", int64_t{8}), "w axis0.requested_state 8\n");
  EXPECT_EQ(*FormatWrite("axis0.config.watchdog_timeout", 0.25),
            "w axis0.config.watchdog_timeout 0.25\n");
  EXPECT_EQ(AxisProperty(1, "requested_state"), "axis1.requested_state");
}

TEST(OdriveFormat, RejectsBadSetpointsBeforeTheWire) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(FormatVelocity(0, nan, std::nullopt).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(FormatVelocity(0, -inf, std::nullopt).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(FormatVelocity(0, 1.0, nan).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(FormatVelocity(0, kOdriveV3.max_velocity_turns_per_s * 1.01, std::nullopt)
                .status().code(), StatusCode::kOutOfRange);
  EXPECT_TRUE(FormatVelocity(0, -kOdriveV3.max_velocity_turns_per_s, std::nullopt).ok());
  EXPECT_EQ(FormatVelocity(2, 1.0, std::nullopt).status().code(), StatusCode::kOutOfRange);
  EXPECT_EQ(FormatVelocity(-1, 1.0, std::nullopt).status().code(), StatusCode::kOutOfRange);
  EXPECT_EQ(FormatWrite("axis0.x", nan).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(FormatRead("axis0 x").status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(FormatRead("").status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(FrameCommand("v 0 1\n").status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(FrameCommand("v 0 1", {.checksum = false, .comment = "a;b"}).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(FrameCommand(std::string(300, 'r')).status().code(), StatusCode::kOutOfRange);
}

TEST(OdriveFormat, NumbersHaveNoExponent) {
  EXPECT_EQ(FormatNumber(1e-7), "0");
  EXPECT_EQ(FormatNumber(123456.5), "123456.5");
  EXPECT_EQ(FormatNumber(-2.0), "-2");
  EXPECT_EQ(FormatNumber(0.1234567), "0.123457");
}

TEST(OdriveReply, FeedbackPlainAndChecksummed) {
  Result<Feedback> plain = ParseFeedbackReply("0.250000 -0.500000\r\n", false);
  ASSERT_TRUE(plain.ok()) << plain.status().ToString();
  EXPECT_DOUBLE_EQ(plain->position, 0.25);
  EXPECT_DOUBLE_EQ(plain->velocity, -0.5);
  // '1' 0x31 ^ '.' 0x2e = 0x1f; ^ '5' 0x35 = 0x2a; ^ ' ' 0x20 = 0x0a;
  // ^ '2' 0x32 = 0x38 = 56.
  Result<Feedback> summed = ParseFeedbackReply("1.5 2*56\r\n", true);
  ASSERT_TRUE(summed.ok()) << summed.status().ToString();
  EXPECT_DOUBLE_EQ(summed->position, 1.5);
  EXPECT_DOUBLE_EQ(summed->velocity, 2.0);
  // Bare LF and bare CR both end a line.
  EXPECT_TRUE(ParseFeedbackReply("1.5 2*56\n", true).ok());
  EXPECT_TRUE(ParseFeedbackReply("1.5 2*56\r", true).ok());
}

TEST(OdriveReply, ChecksumMismatchAndAbsenceAreDataLoss) {
  EXPECT_EQ(ParseFeedbackReply("1.5 2*57", true).status().code(), StatusCode::kDataLoss);
  EXPECT_EQ(ParseFeedbackReply("1.5 2", true).status().code(), StatusCode::kDataLoss);
  EXPECT_EQ(ParseFeedbackReply("1.5 2*", true).status().code(), StatusCode::kDataLoss);
  EXPECT_EQ(ParseFeedbackReply("1.5 2*300", true).status().code(), StatusCode::kDataLoss);
  EXPECT_EQ(ParseFeedbackReply("1.5 2*5x", true).status().code(), StatusCode::kDataLoss);
  // A checksum nobody asked for is a framing error too.
  EXPECT_EQ(ParseFeedbackReply("1.5 2*56", false).status().code(), StatusCode::kInvalidArgument);
}

// The bug of atof-based clients: every one of these would read as 0.0.
TEST(OdriveReply, MalformedNeverParsesAsZero) {
  for (const char* line : {"", "\r\n", "abc def", "0.5", "0.5 1 2", "0.5 x", "x 0.5",
                           "0.5 1.0garbage", "1,5 2", "0x10 1", "\x01\x02 3"}) {
    Result<Feedback> r = ParseFeedbackReply(line, false);
    EXPECT_FALSE(r.ok()) << "'" << line << "' parsed";
    EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument) << line;
  }
  for (const char* line : {"", "nope", "1.0.0", "5 5", "+"}) {
    EXPECT_FALSE(ParseFloatReply(line, false).ok()) << line;
    EXPECT_FALSE(ParseIntegerReply(line, false).ok()) << line;
  }
  EXPECT_FALSE(ParseIntegerReply("8.5", false).ok());
  EXPECT_FALSE(ParseBoolReply("2", false).ok());
}

TEST(OdriveReply, NonFiniteIsOutOfRange) {
  EXPECT_EQ(ParseFeedbackReply("nan 0", false).status().code(), StatusCode::kOutOfRange);
  EXPECT_EQ(ParseFeedbackReply("0 inf", false).status().code(), StatusCode::kOutOfRange);
  EXPECT_EQ(ParseFeedbackReply("0 -inf", false).status().code(), StatusCode::kOutOfRange);
  EXPECT_EQ(ParseFloatReply("1e999", false).status().code(), StatusCode::kOutOfRange);
  EXPECT_EQ(ParseIntegerReply("99999999999999999999", false).status().code(),
            StatusCode::kOutOfRange);
}

TEST(OdriveReply, FirmwareComplaintsAreErrors) {
  // ascii_protocol.cpp answers a `w` its endpoint refuses (set_string
  // fails) and an `r` it cannot print (get_string fails) with "not
  // implemented": a refusal, not a malformed number to retry.
  for (const char* line : {"invalid property", "unknown command", "invalid motor 3",
                           "invalid command format", "not implemented", "not implemented\r\n"}) {
    EXPECT_EQ(ParseFloatReply(line, false).status().code(), StatusCode::kFailedPrecondition)
        << line;
    EXPECT_EQ(ParseIntegerReply(line, false).status().code(), StatusCode::kFailedPrecondition)
        << line;
    EXPECT_EQ(ParseBoolReply(line, false).status().code(), StatusCode::kFailedPrecondition) << line;
    EXPECT_EQ(ParseFeedbackReply(line, false).status().code(), StatusCode::kFailedPrecondition)
        << line;
  }
  EXPECT_EQ(ParseFloatReply("not implemented*59", true).status().code(),
            StatusCode::kFailedPrecondition);
  EXPECT_TRUE(IsErrorReply("invalid property"));
  EXPECT_TRUE(IsErrorReply("not implemented"));
  EXPECT_FALSE(IsErrorReply("0.5 1.0"));
  EXPECT_TRUE(IsUnknownCommandReply("unknown command"));
  EXPECT_FALSE(IsUnknownCommandReply("not implemented"));
  EXPECT_FALSE(IsUnknownCommandReply("invalid property"));
}

TEST(OdriveFormat, ExclamationMarkNeverGoesOnTheWire) {
  // The firmware's reader ends a line at '!', so "w x 1 ; done!" would be
  // a command and then a stray line.
  EXPECT_EQ(FrameCommand("r vbus_voltage!").status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(
      FrameCommand("r vbus_voltage", {.checksum = false, .comment = "careful!"}).status().code(),
      StatusCode::kInvalidArgument);
  EXPECT_EQ(FormatRead("vbus!voltage").status().code(), StatusCode::kInvalidArgument);
  EXPECT_TRUE(FrameCommand("r vbus_voltage", {.checksum = true, .comment = "careful"}).ok());
}

TEST(OdriveReply, ScalarProperties) {
  EXPECT_EQ(*ParseIntegerReply("8\r\n", false), 8);
  EXPECT_EQ(*ParseIntegerReply("8*56", true), 8);  // '8' = 0x38 = 56
  EXPECT_EQ(*ParseIntegerReply("5*53", true), 5);  // '5' = 0x35 = 53
  EXPECT_DOUBLE_EQ(*ParseFloatReply("24.125000", false), 24.125);
  EXPECT_TRUE(*ParseBoolReply("1", false));
  EXPECT_TRUE(*ParseBoolReply("True", false));
  EXPECT_FALSE(*ParseBoolReply("0", false));
}

TEST(OdriveFirmware, VersionDifferences) {
  FirmwareVersion legacy = *MakeFirmwareVersion(0, 4, 12);
  EXPECT_TRUE(legacy.uses_encoder_counts());
  EXPECT_FALSE(legacy.arms_watchdog_over_ascii());
  EXPECT_FALSE(legacy.has_feedback_command());
  EXPECT_FALSE(legacy.has_watchdog_feed_command());
  EXPECT_EQ(legacy.ToString(), "0.4.12");
  FirmwareVersion current = *MakeFirmwareVersion(0, 5, 6);
  EXPECT_FALSE(current.uses_encoder_counts());
  EXPECT_TRUE(current.arms_watchdog_over_ascii());
  EXPECT_TRUE(current.has_feedback_command());
  EXPECT_TRUE(current.has_watchdog_feed_command());
  EXPECT_FALSE(MakeFirmwareVersion(0, -1, 0).ok());
  EXPECT_FALSE(MakeFirmwareVersion(256, 0, 0).ok());
}

TEST(OdriveDeviceSide, ParsesWhatTheHostFormats) {
  Result<Command> c = ParseCommandLine(*FormatVelocity(1, -2.5, 0.5, kChecksum));
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_EQ(c->op, 'v');
  EXPECT_TRUE(c->had_checksum);
  ASSERT_EQ(c->args.size(), 3u);
  EXPECT_EQ(c->args[0], "1");
  EXPECT_EQ(c->args[1], "-2.5");
  EXPECT_EQ(c->args[2], "0.5");

  c = ParseCommandLine("r axis0.error ; why\n");
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c->op, 'r');
  EXPECT_FALSE(c->had_checksum);
  ASSERT_EQ(c->args.size(), 1u);

  // The firmware drops a line whose checksum does not match.
  EXPECT_EQ(ParseCommandLine("v 0 1.5 *77\n").status().code(), StatusCode::kDataLoss);
  EXPECT_EQ(ParseCommandLine("  \n").status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(ParseCommandLine("vv 0\n").status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(ParseCommandLine(std::string_view("\0 0\n", 4)).status().code(),
            StatusCode::kInvalidArgument);
}

TEST(OdriveDeviceSide, FrameReplyRoundTrips) {
  EXPECT_EQ(FrameReply("1.5 2", true), "1.5 2*56\r\n");
  EXPECT_EQ(FrameReply("8", false), "8\r\n");
  EXPECT_EQ(*ParseIntegerReply(FrameReply("8", true), true), 8);
}

}  // namespace
}  // namespace samara::drivers::odrive
