#include "drivers/tachometer/line_protocol.h"

#include <cmath>

#include <gtest/gtest.h>

namespace samara::tachometer {
namespace {

TEST(SpeedLineTest, UnitsConvertToRadPerS) {
  EXPECT_DOUBLE_EQ(*ParseSpeedLine("60", SpeedUnit::kRpm, 1e4), 2 * M_PI);
  EXPECT_DOUBLE_EQ(*ParseSpeedLine("1.5", SpeedUnit::kHz, 1e4), 3 * M_PI);
  EXPECT_DOUBLE_EQ(*ParseSpeedLine("18.8", SpeedUnit::kRadPerS, 1e4), 18.8);
  EXPECT_DOUBLE_EQ(*ParseSpeedLine("  1.2e3 \r", SpeedUnit::kRpm, 1e4), 1200 * 2 * M_PI / 60);
  EXPECT_DOUBLE_EQ(*ParseSpeedLine("0", SpeedUnit::kRpm, 1e4), 0.0);
}

TEST(SpeedLineTest, ParsesUnitNames) {
  EXPECT_EQ(*ParseSpeedUnit("rpm"), SpeedUnit::kRpm);
  EXPECT_EQ(*ParseSpeedUnit("rad/s"), SpeedUnit::kRadPerS);
  EXPECT_EQ(*ParseSpeedUnit("rad_per_s"), SpeedUnit::kRadPerS);
  EXPECT_EQ(*ParseSpeedUnit("hz"), SpeedUnit::kHz);
  EXPECT_EQ(ParseSpeedUnit("rps").status().code(), StatusCode::kInvalidArgument);
}

TEST(SpeedLineTest, RejectsBadLinesWithCodesAndColumns) {
  EXPECT_EQ(ParseSpeedLine("", SpeedUnit::kRpm, 1e4).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(ParseSpeedLine("  ", SpeedUnit::kRpm, 1e4).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(ParseSpeedLine("nan", SpeedUnit::kRpm, 1e4).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(ParseSpeedLine("inf", SpeedUnit::kRpm, 1e4).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(ParseSpeedLine("-3", SpeedUnit::kRpm, 1e4).status().code(), StatusCode::kOutOfRange);
  EXPECT_EQ(ParseSpeedLine("1e400", SpeedUnit::kRpm, 1e4).status().code(), StatusCode::kOutOfRange);
  EXPECT_EQ(ParseSpeedLine("99999", SpeedUnit::kRadPerS, 1e4).status().code(),
            StatusCode::kOutOfRange);
  Result<double> r = ParseSpeedLine("12.5 rpm", SpeedUnit::kRpm, 1e4);
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find("column 4"), std::string::npos) << r.status().message();
  EXPECT_EQ(ParseSpeedLine("1,5", SpeedUnit::kRpm, 1e4).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(ParseSpeedLine("0x10", SpeedUnit::kRpm, 1e4).status().code(),
            StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace samara::tachometer
