// The command-safety layer on its own: rate clamp, acceleration ramp, NaN,
// supply limits, watchdog expiry, the start-up guard and "only the latest
// counts".
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "drivers/runtime/guards.h"

namespace samara::runtime {
namespace {

SafetyLimits Limits() {
  SafetyLimits l;
  l.max_turntable_rate_rad_per_s = 40.0;
  l.max_turntable_accel_rad_per_s2 = 10.0;
  l.max_supply_voltage_V = 3.0;
  l.max_supply_current_A = 2.0;
  l.command_timeout_s = 0.5;
  return l;
}

TEST(TurntableGuard, ClampsToTheRateLimitAndFlagsIt) {
  TurntableGuard g(Limits());
  ASSERT_TRUE(g.SetTarget(100.0).ok());
  EXPECT_EQ(g.target_rad_per_s(), 40.0);
  EXPECT_TRUE(g.fault_flags() & drivers::kTurntableFaultRateLimited);
  ASSERT_TRUE(g.SetTarget(-100.0).ok());
  EXPECT_EQ(g.target_rad_per_s(), -40.0);
  ASSERT_TRUE(g.SetTarget(20.0).ok());
  EXPECT_EQ(g.fault_flags(), 0u);  // cleared by a command within the limit
}

TEST(TurntableGuard, RampsAtTheAccelerationLimit) {
  TurntableGuard g(Limits());
  ASSERT_TRUE(g.SetTarget(5.0).ok());
  EXPECT_DOUBLE_EQ(g.Step(0.1), 1.0);
  EXPECT_DOUBLE_EQ(g.Step(0.1), 2.0);
  EXPECT_DOUBLE_EQ(g.Step(1.0), 5.0);  // never past the target
  EXPECT_TRUE(g.at_target());
  ASSERT_TRUE(g.SetTarget(0.0).ok());
  EXPECT_DOUBLE_EQ(g.Step(0.2), 3.0);
  EXPECT_DOUBLE_EQ(g.Step(-1.0), 3.0);  // a clock hiccup does not jump
}

TEST(TurntableGuard, RejectsNaNAndKeepsTheTarget) {
  TurntableGuard g(Limits());
  ASSERT_TRUE(g.SetTarget(7.0).ok());
  EXPECT_EQ(g.SetTarget(std::nan("")).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(g.SetTarget(std::numeric_limits<double>::infinity()).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(g.target_rad_per_s(), 7.0);
}

TEST(SupplyGuard, ChecksLimitsBeforeTheWire) {
  const SafetyLimits l = Limits();
  EXPECT_TRUE(CheckSupplySetpoint({1, 2.5, 1.5, true}, l, 2).ok());
  EXPECT_TRUE(CheckSupplySetpoint({2, 3.0, 2.0, true}, l, 2).ok());  // at the limit
  EXPECT_EQ(CheckSupplySetpoint({1, 3.01, 1.0, true}, l, 2).code(), StatusCode::kOutOfRange);
  EXPECT_EQ(CheckSupplySetpoint({1, 1.0, 2.5, true}, l, 2).code(), StatusCode::kOutOfRange);
  EXPECT_EQ(CheckSupplySetpoint({1, -0.1, 1.0, true}, l, 2).code(), StatusCode::kOutOfRange);
  EXPECT_EQ(CheckSupplySetpoint({3, 1.0, 1.0, true}, l, 2).code(), StatusCode::kOutOfRange);
  EXPECT_EQ(CheckSupplySetpoint({1, std::nan(""), 1.0, true}, l, 2).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(CheckSupplySetpoint({1, 1.0, std::nan(""), true}, l, 2).code(), StatusCode::kInvalidArgument);
  const Status s = CheckSupplySetpoint({1, 5.0, 1.0, true}, l, 2);
  EXPECT_NE(s.message().find("max_supply_voltage_V"), std::string::npos) << s.message();
}

constexpr int64_t kStart = 1'000'000'000;  // host µs at start

TEST(CommandWatchdog, NoCommandYetIsNullopt) {
  CommandWatchdog<double> w(0.5, true, kStart);
  EXPECT_FALSE(w.Current(0).has_value());
  EXPECT_FALSE(w.expired());
  EXPECT_FALSE(w.ever_commanded());
}

TEST(CommandWatchdog, CommandExpiresAfterTheTimeout) {
  CommandWatchdog<double> w(0.5, true, kStart);
  ASSERT_TRUE(w.Offer(3.0, kStart + 10, kStart + 20, /*now=*/1000).ok());
  EXPECT_EQ(w.Current(1000 + 500'000).value(), 3.0);  // exactly at the timeout: still valid
  EXPECT_FALSE(w.Current(1000 + 500'001).has_value());
  EXPECT_TRUE(w.expired());
  ASSERT_TRUE(w.Offer(4.0, kStart + 30, kStart + 40, 600'000).ok());  // a new one revives it
  EXPECT_FALSE(w.expired());
  EXPECT_EQ(w.Current(700'000).value(), 4.0);
}

TEST(CommandWatchdog, StartGuardRejectsCommandsFromBeforeTheStart) {
  CommandWatchdog<double> w(0.5, true, kStart);
  EXPECT_EQ(w.Offer(5.0, kStart - 1, kStart + 5, 0).code(), StatusCode::kDeadlineExceeded);
  EXPECT_FALSE(w.Current(0).has_value());
  EXPECT_EQ(w.rejected(), 1u);
  CommandWatchdog<double> unguarded(0.5, false, kStart);
  EXPECT_TRUE(unguarded.Offer(5.0, kStart - 1, kStart + 5, 0).ok());
}

TEST(CommandWatchdog, RejectsCommandsStaleOnArrivalAndOutOfOrder) {
  CommandWatchdog<double> w(0.5, false, kStart);
  EXPECT_EQ(w.Offer(1.0, kStart, kStart + 600'000, 0).code(), StatusCode::kDeadlineExceeded);
  ASSERT_TRUE(w.Offer(2.0, kStart + 100, kStart + 200, 0).ok());
  EXPECT_EQ(w.Offer(9.0, kStart + 50, kStart + 210, 10).code(), StatusCode::kDeadlineExceeded);
  EXPECT_EQ(w.Current(20).value(), 2.0);  // only the latest counts
  ASSERT_TRUE(w.Offer(3.0, kStart + 300, kStart + 310, 30).ok());
  EXPECT_EQ(w.Current(40).value(), 3.0);
  w.Clear();
  EXPECT_FALSE(w.Current(50).has_value());
}

// One command stamped far ahead used to become the latest, after which
// every honest (older-stamped) command was refused.
TEST(CommandWatchdog, RefusesCommandsStampedAheadOfTheHostClock) {
  CommandWatchdog<double> w(0.5, false, kStart, /*max_clock_skew_s=*/0.1);
  EXPECT_EQ(w.Offer(-30.0, kStart + 3'600'000'000, kStart, 0).code(), StatusCode::kOutOfRange);
  EXPECT_FALSE(w.Current(0).has_value());
  EXPECT_FALSE(w.ever_commanded());
  ASSERT_TRUE(w.Offer(2.0, kStart + 10, kStart + 20, 10).ok());
  EXPECT_EQ(w.Current(20).value(), 2.0);
  EXPECT_EQ(w.Offer(-30.0, kStart + 200'000, kStart + 30, 30).code(), StatusCode::kOutOfRange);
  ASSERT_TRUE(w.Offer(3.0, kStart + 40, kStart + 50, 50).ok());
  EXPECT_EQ(w.Current(60).value(), 3.0);
  ASSERT_TRUE(w.Offer(4.0, kStart + 90'000, kStart + 60, 60).ok());  // within the skew
  EXPECT_EQ(w.rejected(), 2u);
}

}  // namespace
}  // namespace samara::runtime
