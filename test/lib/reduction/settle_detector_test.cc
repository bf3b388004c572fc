#include "lib/reduction/settle_detector.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace samara::reduction {
namespace {

constexpr int64_t kSecond = 1'000'000;
constexpr int64_t kStart = 1'700'000'000'000'000;

// A setpoint step from 0 to `setpoint` at kStart: the speed follows a first
// order lag τ, the load is proportional to the speed squared, both fed at
// 1 kHz (load) and 50 Hz (speed) with seeded noise, as the live runner
// would feed them. Returns when the detector decided and its state.
struct Feed {
  double setpoint = 20.0;
  double tau_s = 0.3;
  double load_per_rate2 = 1e-4;  // N·m per (rad/s)²
  double load_noise = 1e-4;
  double rate_noise = 2e-3;
  double load_ramp_per_s = 0.0;  // a drift that never stops
  double run_s = 60.0;
  uint64_t seed = 11;

  std::pair<SettleState, SettleDetector> Run(const SettleCriteria& c) const {
    SettleDetector d(c, setpoint, kStart);
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> unit(0.0, 1.0);
    for (int64_t us = 0; us <= static_cast<int64_t>(run_s * kSecond); us += 1000) {
      const double t = us * 1e-6;
      const double rate = setpoint * (1.0 - std::exp(-t / tau_s));
      if (us % 20000 == 0) d.AddRate(kStart + us, rate + rate_noise * unit(rng));
      d.AddLoad(kStart + us,
                load_per_rate2 * rate * rate + load_ramp_per_s * t + load_noise * unit(rng));
      if (d.Update(kStart + us) != SettleState::kSettling) break;
    }
    return {d.state(), d};
  }
};

TEST(SettleDetectorTest, SettlesOnceSpeedAndLoadMeanHaveStopped) {
  SettleCriteria c;  // 1 s windows, 1 % load drift, speed within 1 % (0.2 rad/s)
  Feed f;
  auto [state, d] = f.Run(c);
  ASSERT_EQ(state, SettleState::kSettled) << d.Describe();
  // The speed is within 1 % after τ ln 100 = 1.4 s. The load L∞ (1 − e^{−t/τ})²
  // has adjacent 1 s means that differ by ≈ 2 L∞ τ (1 − e^{−1/τ})² e^{−(t−2)/τ},
  // below 1 % of L∞ once t ≳ 2 + τ ln(186) = 3.2 s.
  EXPECT_GT(d.settle_time_s(), 2.9);
  EXPECT_LT(d.settle_time_s(), 3.6);
  EXPECT_TRUE(d.diagnostics().rate_ok);
  EXPECT_TRUE(d.diagnostics().load_ok);
  EXPECT_EQ(d.decided_utime(),
            kStart + static_cast<int64_t>(std::llround(d.settle_time_s() * kSecond)));
}

TEST(SettleDetectorTest, ASlowerTurntableSettlesLater) {
  SettleCriteria c;
  Feed fast, slow;
  slow.tau_s = 1.0;
  auto [s1, d1] = fast.Run(c);
  auto [s2, d2] = slow.Run(c);
  ASSERT_EQ(s1, SettleState::kSettled);
  ASSERT_EQ(s2, SettleState::kSettled);
  EXPECT_GT(d2.settle_time_s(), d1.settle_time_s() + 2.0);  // roughly τ-proportional
}

TEST(SettleDetectorTest, NoiseAloneNeverHoldsAStepBack) {
  // Already at speed and load: settled as soon as both windows are full,
  // however small the fraction tolerance (the SE term covers the noise).
  SettleCriteria c;
  c.load_drift_fraction = 0.0;
  Feed f;
  f.tau_s = 1e-6;
  f.load_noise = 5e-3;  // noisy cell
  auto [state, d] = f.Run(c);
  ASSERT_EQ(state, SettleState::kSettled) << d.Describe();
  EXPECT_NEAR(d.settle_time_s(), 2.0, 0.05);
}

TEST(SettleDetectorTest, ALoadThatKeepsDriftingTimesOut) {
  SettleCriteria c;
  c.timeout_s = 8.0;
  c.load_drift_fraction = 0.001;
  Feed f;
  f.load_ramp_per_s = 0.01;  // 0.01 between adjacent 1 s windows, ≫ 0.1 % of the ≈ 0.1 mean
  auto [state, d] = f.Run(c);
  EXPECT_EQ(state, SettleState::kTimedOut);
  EXPECT_EQ(d.decided_utime(), kStart + 8 * kSecond);
  EXPECT_NE(d.Describe().find("not settled within 8.0 s"), std::string::npos) << d.Describe();
  EXPECT_NE(d.Describe().find("drifts"), std::string::npos) << d.Describe();
}

TEST(SettleDetectorTest, ASpeedThatNeverArrivesTimesOut) {
  SettleCriteria c;
  c.timeout_s = 5.0;
  SettleDetector d(c, 20.0, kStart);
  for (int64_t us = 0; us <= 6 * kSecond; us += 1000) {
    if (us % 20000 == 0) d.AddRate(kStart + us, 18.0);  // rate-limited 10 % short
    d.AddLoad(kStart + us, 0.04);
    if (d.Update(kStart + us) != SettleState::kSettling) break;
  }
  EXPECT_EQ(d.state(), SettleState::kTimedOut);
  EXPECT_EQ(d.decided_utime(), kStart + 5 * kSecond);
  EXPECT_FALSE(d.diagnostics().rate_ok);
  EXPECT_TRUE(d.diagnostics().load_ok);
  EXPECT_NE(d.Describe().find("from the setpoint"), std::string::npos) << d.Describe();
}

TEST(SettleDetectorTest, MinimumSettleTimeAndTheStateSticks) {
  SettleCriteria c;
  c.min_settle_s = 4.0;
  Feed f;
  f.tau_s = 1e-6;
  auto [state, d] = f.Run(c);
  ASSERT_EQ(state, SettleState::kSettled);
  EXPECT_NEAR(d.settle_time_s(), 4.0, 1e-3);
  // Later samples far off change nothing.
  d.AddRate(kStart + 100 * kSecond, 0.0);
  EXPECT_EQ(d.Update(kStart + 100 * kSecond), SettleState::kSettled);
}

TEST(SettleDetectorTest, NonFiniteSamplesAreCountedNotUsed) {
  SettleCriteria c;
  SettleDetector d(c, 0.0, kStart);
  d.AddLoad(kStart, NAN);
  d.AddRate(kStart, INFINITY);
  d.AddLoad(kStart - 5, 1.0);  // before the start: ignored
  EXPECT_EQ(d.diagnostics().invalid_samples, 2);
  EXPECT_EQ(d.Update(kStart + 1), SettleState::kSettling);
  EXPECT_NE(d.Describe().find("not enough load-cell samples"), std::string::npos) << d.Describe();
}

TEST(SettleDetectorTest, DisabledLoadCheckSettlesOnTheSpeedAlone) {
  SettleCriteria c;
  c.load_window_s = 0.0;
  SettleDetector d(c, 10.0, kStart);
  d.AddRate(kStart + 100, 10.01);
  EXPECT_EQ(d.Update(kStart + 200), SettleState::kSettled);
}

TEST(SettleDetectorTest, CriteriaAreValidated) {
  SettleCriteria c;
  EXPECT_TRUE(ValidateSettleCriteria(c).ok());
  c.timeout_s = 0.0;
  EXPECT_NE(ValidateSettleCriteria(c).message().find("timeout_s"), std::string::npos);
  c = {};
  c.load_drift_fraction = -0.1;
  EXPECT_NE(ValidateSettleCriteria(c).message().find("load_drift_fraction"), std::string::npos);
  c = {};
  c.rate_window_s = NAN;
  EXPECT_FALSE(ValidateSettleCriteria(c).ok());
}

TEST(SettleDetectorTest, SignalPerKind) {
  Wrench w = {1, 2, 3, 4, 5, 6};
  LoadCellGeometry g;
  g.thrust_axis = kTy;
  g.thrust_sign = -1;
  g.torque_sign = -1;
  EXPECT_EQ(SettleSignal("wing", w, g), -5.0);
  EXPECT_EQ(SettleSignal("", w, g), -5.0);
  EXPECT_EQ(SettleSignal("prop", w, g), -6.0);
  EXPECT_EQ(SettleSignal("tare", w, g), -6.0);
  EXPECT_EQ(SettleSignal("hil", w, g), 3.0);
  EXPECT_TRUE(std::isnan(SettleSignal("motor", w, g)));
}

}  // namespace
}  // namespace samara::reduction
