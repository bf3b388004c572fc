#include "lib/reduction/windows.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "test/lib/reduction/synthetic_run.h"

namespace samara::reduction {
namespace {

using testing::kNaN;
using testing::kSecond;
using testing::kT0;
using testing::MakeRun;
using testing::Spec;
using testing::Step;
using testing::Truth;

constexpr double kCt = 2.0e-4, kCq = 3.0e-5, kArm = 0.150;

// A wing run: thrust on Tx (the default geometry), drag torque on Tz; a
// bias that starts offset and drifts on every axis.
Spec WingSpec() {
  Spec s;
  s.steps = {{4 * M_PI}, {10 * M_PI}};
  s.bias0 = {0.05, -0.02, 0.03, 0.002, -0.001, 0.0015};
  s.bias_drift_per_s = {1e-3, -2e-3, 5e-4, 4e-4, 1e-4, -3e-4};
  s.force_noise_N = 2e-3;
  s.torque_noise_Nm = 1e-4;
  s.rate_noise = 1e-3;
  s.truth = [](const Step& st) {
    Truth t;
    const double w2 = st.rate_rad_per_s * st.rate_rad_per_s;
    t.wrench[kTx] = kCt * w2 * kArm;
    t.wrench[kTz] = kCq * w2;
    return t;
  };
  return s;
}

TEST(WindowsTest, DriftBetweenRestsIsRemovedLinearlyAndReported) {
  Spec spec = WingSpec();
  auto made = MakeRun(spec);
  auto r = ReduceWindows(made.series, EstimateStreamRates(made.series));
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_EQ(r->windows.size(), 2u);
  ASSERT_EQ(r->bias.knots.size(), 2u);
  // Rests 0–1 s and 7–8 s; their last halves are centred at 0.75 s and 7.75 s.
  const double apart_s = (r->bias.knots[1].utime - r->bias.knots[0].utime) * 1e-6;
  EXPECT_NEAR(apart_s, 7.0, 0.01);
  for (int a = 0; a < 6; ++a) {
    const double noise_se = (a < 3 ? spec.force_noise_N : spec.torque_noise_Nm) / std::sqrt(100.0);
    EXPECT_NEAR(r->bias.Drift()[a], spec.bias_drift_per_s[a] * apart_s,
                5 * noise_se * std::sqrt(2.0))
        << a;
    EXPECT_NEAR(r->bias.DriftPerS()[a], spec.bias_drift_per_s[a],
                5 * noise_se * std::sqrt(2.0) / apart_s)
        << a;
  }
  for (size_t k = 0; k < 2; ++k) {
    const MeasureWindow& w = r->windows[k];
    const double w2 = spec.steps[k].rate_rad_per_s * spec.steps[k].rate_rad_per_s;
    // Bias and drift gone: the means are the truth within the noise (a
    // drift of 4e-4 N·m/s left in would be 1e-3 N·m here, 30 SEs).
    EXPECT_NEAR(w.wrench[kTx].mean, kCt * w2 * kArm,
                5 * spec.torque_noise_Nm / std::sqrt(400.0) + 2e-5);
    EXPECT_NEAR(w.wrench[kTz].mean, kCq * w2, 5 * spec.torque_noise_Nm / std::sqrt(400.0) + 2e-5);
    EXPECT_NEAR(w.wrench[kFx].mean, 0.0, 5 * spec.force_noise_N / std::sqrt(400.0) + 2e-4);
    EXPECT_EQ(w.wrench_count.n, 400);  // 2 s at 200 Hz
    EXPECT_NEAR(w.rate_rad_per_s.mean, spec.steps[k].rate_rad_per_s, 1e-3);
  }
}

TEST(WindowsTest, RawMeansWhenAskedKeepTheBiasButStillReportTheDrift) {
  Spec spec = WingSpec();
  auto made = MakeRun(spec);
  WindowOptions raw;
  raw.remove_bias = false;
  auto r = ReduceWindows(made.series, EstimateStreamRates(made.series), raw);
  ASSERT_TRUE(r.ok());
  ASSERT_TRUE(r->bias.drift_available());
  // Step 0's window, 2–4 s: the bias there is bias0 + drift · 3 s on average.
  const double w2 = spec.steps[0].rate_rad_per_s * spec.steps[0].rate_rad_per_s;
  EXPECT_NEAR(r->windows[0].wrench[kTz].mean,
              kCq * w2 + spec.bias0[kTz] + spec.bias_drift_per_s[kTz] * 3.0, 3e-5);
  EXPECT_EQ(r->windows[0].bias, Wrench{});
}

TEST(WindowsTest, WithoutAnEndRestTheFirstRestsBiasIsRemoved) {
  Spec spec = WingSpec();
  spec.bias_drift_per_s = {};
  spec.cut_at_s = 6.5;  // Ctrl-C inside step 1's window: no end rest
  auto made = MakeRun(spec);
  auto r = ReduceWindows(made.series, EstimateStreamRates(made.series));
  ASSERT_TRUE(r.ok());
  EXPECT_FALSE(r->bias.drift_available());
  ASSERT_EQ(r->bias.knots.size(), 1u);
  EXPECT_NEAR(r->windows[0].wrench[kTz].mean, kCq * 16 * M_PI * M_PI, 3e-5);
}

TEST(WindowsTest, CutWindowIsIncompleteAndCountsItsSamplesAgainstPlanned) {
  Spec spec = WingSpec();
  spec.steps = {{4 * M_PI}, {6 * M_PI}, {8 * M_PI}, {10 * M_PI}};
  // Step 1's window starts at 1 + 3 + 1 = 5 s; cut 0.555 s into it.
  spec.cut_at_s = 5.555;
  auto made = MakeRun(spec);
  auto r = ReduceWindows(made.series, EstimateStreamRates(made.series));
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_EQ(r->windows.size(), 2u);
  EXPECT_TRUE(r->windows[0].complete);
  EXPECT_EQ(r->windows[0].planned_samples, 400);
  EXPECT_EQ(r->windows[0].samples, 400);
  const MeasureWindow& cut = r->windows[1];
  EXPECT_FALSE(cut.complete);
  EXPECT_FALSE(cut.ended_by_marker);
  EXPECT_EQ(cut.planned_samples, 400);
  EXPECT_EQ(cut.samples, 111);  // 0.555 s at 200 Hz
  EXPECT_EQ(r->planned_steps, 4);
  EXPECT_EQ(r->missing_steps, (std::vector<int>{2, 3}));
  EXPECT_FALSE(r->finished);
  EXPECT_EQ(FormatSteps(r->missing_steps), "2, 3");
  EXPECT_EQ(FormatSteps({0, 2, 3, 4, 7}), "0, 2–4, 7");
}

TEST(WindowsTest, SequenceGapsAreLossesAndAWindowWithThemIsStillComplete) {
  Spec spec = WingSpec();
  auto made = MakeRun(spec);
  RunSeries& s = made.series;
  // Step 0's window is 2–4 s: drop every 10th sample there (40 of 400),
  // and 25 samples in a row straddling its start (1.95 s .. 2.07 s).
  std::vector<WrenchSample> kept;
  int dropped_inside = 0;
  for (const WrenchSample& w : s.wrench) {
    const double t = (w.utime - kT0) * 1e-6;
    const bool straddle = t >= 1.95 && t < 2.075;
    const bool tenth = t >= 2.1 && t < 4.0 && w.sequence % 10 == 0;
    if (straddle || tenth) {
      if (t >= 2.0) ++dropped_inside;
      continue;
    }
    kept.push_back(w);
  }
  s.wrench = kept;
  auto r = ReduceWindows(s, {200.0, 50.0});
  ASSERT_TRUE(r.ok());
  const MeasureWindow& w = r->windows[0];
  EXPECT_EQ(w.wrench_count.n, 400 - dropped_inside);
  EXPECT_EQ(w.wrench_count.lost, dropped_inside);  // 15 of the straddling 25 were inside
  EXPECT_EQ(w.wrench_count.resets, 0);
  EXPECT_TRUE(w.complete);
  EXPECT_EQ(r->windows[1].wrench_count.lost, 0);
}

TEST(WindowsTest, ACounterResetIsNoLoss) {
  Spec spec = WingSpec();
  auto made = MakeRun(spec);
  for (WrenchSample& w : made.series.wrench) {
    if (w.utime >= kT0 + 3 * kSecond) w.sequence += 1'000'000;  // a restarted device
  }
  auto r = ReduceWindows(made.series, {200.0, 50.0});
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->windows[0].wrench_count.lost, 0);
  EXPECT_EQ(r->windows[0].wrench_count.resets, 1);
}

TEST(WindowsTest, NonFiniteSamplesAreSkippedAndCounted) {
  Spec spec = WingSpec();
  auto made = MakeRun(spec);
  made.series.wrench[500].wrench[kTz] = std::nan("");  // 2.5 s, in step 0's window
  made.series.rate[130].rate_rad_per_s = INFINITY;     // 2.6 s
  auto r = ReduceWindows(made.series, EstimateStreamRates(made.series));
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->windows[0].wrench_count.invalid, 1);
  EXPECT_EQ(r->windows[0].wrench_count.n, 399);
  EXPECT_EQ(r->windows[0].rate_count.invalid, 1);
  EXPECT_TRUE(std::isfinite(r->windows[0].wrench[kTz].mean));
  EXPECT_TRUE(r->windows[0].complete);  // the sample arrived: it is counted, just unusable
}

TEST(WindowsTest, SpikesBeyondSixSdsAreCounted) {
  Spec spec = WingSpec();
  auto made = MakeRun(spec);
  auto clean = ReduceWindows(made.series, EstimateStreamRates(made.series));
  ASSERT_TRUE(clean.ok());
  EXPECT_EQ(clean->windows[0].spikes, 0);
  EXPECT_EQ(clean->windows[1].spikes, 0);
  made.series.wrench[1200].wrench[kTz] += 0.05;  // 6.0 s, step 1's window: a knock
  auto r = ReduceWindows(made.series, EstimateStreamRates(made.series));
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->windows[1].spikes, 1);
}

TEST(WindowsTest, LogsWithoutPlannedDurationsAreCompleteWhenTheNextMarkerEndsThem) {
  Spec spec = WingSpec();
  spec.planned = false;
  spec.cut_at_s = 6.0;
  auto made = MakeRun(spec);
  auto r = ReduceWindows(made.series, EstimateStreamRates(made.series));
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->windows[0].planned_samples, -1);
  EXPECT_TRUE(r->windows[0].complete);
  EXPECT_FALSE(r->windows[1].complete);
  EXPECT_EQ(r->planned_steps, 0);
  EXPECT_TRUE(r->missing_steps.empty());
}

TEST(WindowsTest, AWindowWithTooFewSamplesIsUnusableNotAnError) {
  Spec spec = WingSpec();
  auto made = MakeRun(spec);
  auto& w = made.series.wrench;
  w.erase(std::remove_if(w.begin(), w.end(),
                         [](const WrenchSample& s) {
                           return s.utime >= kT0 + 2 * kSecond && s.utime < kT0 + 4 * kSecond;
                         }),
          w.end());
  auto r = ReduceWindows(made.series, {200.0, 50.0});
  ASSERT_TRUE(r.ok());
  EXPECT_NE(r->windows[0].unusable.find("0 load-cell samples"), std::string::npos)
      << r->windows[0].unusable;
  EXPECT_FALSE(r->windows[0].complete);
  EXPECT_TRUE(r->windows[1].unusable.empty());
}

TEST(WindowsTest, RatesAreEstimatedFromTheData) {
  Spec spec = WingSpec();
  spec.with_power = spec.with_tach = spec.with_supply = true;
  auto made = MakeRun(spec);
  StreamRates r = EstimateStreamRates(made.series);
  EXPECT_NEAR(r.wrench_Hz, 200.0, 0.1);
  EXPECT_NEAR(r.rate_Hz, 50.0, 0.1);
  EXPECT_NEAR(r.power_Hz, 30.0, 0.1);
  EXPECT_NEAR(r.supply_Hz, 5.0, 0.1);
  EXPECT_NEAR(r.tach_Hz, 2.0, 0.01);
  StreamRates given;
  given.wrench_Hz = 1000.0;
  EXPECT_EQ(MergeStreamRates(given, r).wrench_Hz, 1000.0);
  EXPECT_NEAR(MergeStreamRates(given, r).tach_Hz, 2.0, 0.01);
}

TEST(WindowsTest, SettleCheckSaysWhetherTheRecordedWindowBeganSettled) {
  Spec spec = WingSpec();
  spec.settle_s = 3.0;
  spec.rate_tau_s = 0.2;  // settled well within 3 s
  auto made = MakeRun(spec);
  auto r = ReduceWindows(made.series, EstimateStreamRates(made.series));
  ASSERT_TRUE(r.ok());
  for (const MeasureWindow& w : r->windows) {
    EXPECT_TRUE(w.settle_checked);
    EXPECT_EQ(w.settle, SettleState::kSettled) << w.settle_note;
    EXPECT_LT(w.settle_time_s, 3.0);
  }
  // A slower turntable (τ = 0.6 s) is still short of the setpoint when a
  // 1 s settle phase ends: the window began unsettled, settled inside it,
  // and its start moves the mean by far more than the tolerance.
  spec.settle_s = 1.0;
  spec.measure_s = 5.0;
  spec.rate_tau_s = 0.6;
  auto slow = MakeRun(spec);
  auto u = ReduceWindows(slow.series, EstimateStreamRates(slow.series));
  ASSERT_TRUE(u.ok());
  EXPECT_EQ(u->windows[0].settle, SettleState::kSettling);
  EXPECT_NE(u->windows[0].settle_note.find("unsettled start moves the mean"), std::string::npos)
      << u->windows[0].settle_note;
  EXPECT_GT(u->windows[0].settle_time_s, 2.0);
  // τ = 1.5 s: not even by the end of a 2 s window.
  spec.measure_s = 2.0;
  spec.rate_tau_s = 1.5;
  auto slower = MakeRun(spec);
  auto v = ReduceWindows(slower.series, EstimateStreamRates(slower.series));
  ASSERT_TRUE(v.ok());
  EXPECT_EQ(v->windows[0].settle, SettleState::kSettling);
  EXPECT_TRUE(std::isnan(v->windows[0].settle_time_s));
  EXPECT_NE(v->windows[0].settle_note.find("not settled by the end of the window"),
            std::string::npos)
      << v->windows[0].settle_note;
}

// Ctrl-C of the drive 0.555 s into step 1's window: no marker follows, the
// turntable is commanded to 0 and spins down while the log goes on. The
// window ends at the command, never averaging the spin-down.
TEST(WindowsTest, AStopEndsTheWindowWhereTheTurntableWasCommandedOff) {
  Spec spec = WingSpec();
  spec.steps = {{4 * M_PI}, {10 * M_PI}, {6 * M_PI}};
  spec.bias_drift_per_s = {};  // no end rest: a drift could not be removed
  spec.rate_tau_s = 0.3;
  spec.settle_s = 3.0;
  spec.stop_at_s = 1 + 3 + 2 + 3 + 0.555;
  auto made = MakeRun(spec);
  auto r = ReduceWindows(made.series, EstimateStreamRates(made.series));
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r->windows.size(), 2u);
  const MeasureWindow& w = r->windows[1];
  EXPECT_NE(w.cut_by.find("commanded from 31.42 to 0 rad/s"), std::string::npos) << w.cut_by;
  // 111 samples before the stop; the window ends at the last turntable
  // state (50 Hz) known to be at the setpoint, never after the stop.
  EXPECT_LE(w.samples, 111);
  EXPECT_GE(w.samples, 107);
  EXPECT_FALSE(w.complete);
  EXPECT_NEAR(w.rate_rad_per_s.mean, 10 * M_PI, 0.01);  // the spin-down would pull it far below
  EXPECT_NEAR(w.wrench[kTz].mean, kCq * 100 * M_PI * M_PI, 1e-4);
  EXPECT_TRUE(r->windows[0].cut_by.empty());
  EXPECT_TRUE(r->windows[0].complete);
}

// A lossy recorder lost the markers of step 1: step 0's window must end at
// its planned 2 s, not run on through step 1's speed.
TEST(WindowsTest, AMissingMarkerLimitsTheWindowToItsPlan) {
  Spec spec = WingSpec();
  spec.steps = {{4 * M_PI}, {10 * M_PI}, {6 * M_PI}};
  auto made = MakeRun(spec);
  auto& m = made.series.markers;
  m.erase(std::remove_if(m.begin(), m.end(), [](const PhaseMarker& x) { return x.step == 1; }),
          m.end());
  auto r = ReduceWindows(made.series, EstimateStreamRates(made.series));
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r->windows.size(), 2u);
  const MeasureWindow& w = r->windows[0];
  EXPECT_TRUE(w.limited_to_plan);
  EXPECT_EQ(w.samples, 400);
  EXPECT_TRUE(w.complete);
  const double w2 = spec.steps[0].rate_rad_per_s * spec.steps[0].rate_rad_per_s;
  EXPECT_NEAR(w.wrench[kTz].mean, kCq * w2, 5e-5);  // step 1 would put it at 6× that
  EXPECT_FALSE(r->windows[1].limited_to_plan);
  EXPECT_EQ(r->missing_steps, (std::vector<int>{1}));
}

// On a fixed-time schedule the detector (two adjacent windows past the
// transient) often confirms settling a little into the window; a start
// that barely moves the mean is still a settled window.
TEST(WindowsTest, ASettleConfirmedInsideTheWindowCountsWhenItsStartBarelyMovesTheMean) {
  Spec spec = WingSpec();
  spec.settle_s = 1.5;
  spec.measure_s = 20.0;
  spec.rate_tau_s = 0.15;  // settled physically after ~1 s; confirmed only ~1 s into the window
  auto made = MakeRun(spec);
  auto r = ReduceWindows(made.series, EstimateStreamRates(made.series));
  ASSERT_TRUE(r.ok());
  for (const MeasureWindow& w : r->windows) {
    EXPECT_EQ(w.settle, SettleState::kSettled) << w.settle_note;
    EXPECT_GT(w.settle_time_s, 1.5);  // confirmed inside the window
    EXPECT_NE(w.settle_note.find("moves the mean by only"), std::string::npos) << w.settle_note;
  }
}

TEST(WindowsTest, RefusesWhatMakesTheRunMeaningless) {
  Spec spec = WingSpec();
  auto made = MakeRun(spec);
  RunSeries none = made.series;
  none.markers.clear();
  EXPECT_EQ(ReduceWindows(none, {}).status().code(), StatusCode::kInvalidArgument);
  RunSeries swapped = made.series;
  std::swap(swapped.markers[1], swapped.markers[2]);
  EXPECT_EQ(ReduceWindows(swapped, {}).status().code(), StatusCode::kInvalidArgument);
  WindowOptions bad;
  bad.rest_use_fraction = 0.0;
  EXPECT_EQ(ReduceWindows(made.series, {}, bad).status().code(), StatusCode::kOutOfRange);
}

void ShiftClock(RunSeries* run, int64_t delta_us) {
  auto shift = [&](auto& series) {
    for (auto& s : series) s.utime += delta_us;
  };
  shift(run->markers);
  shift(run->wrench);
  shift(run->rate);
  shift(run->power);
  shift(run->supply);
  shift(run->tach);
}

// Found by test/fuzz/dashboard/fuzz_dashboard_state.cc: a log another tool
// wrote may hold any times. Within ±kMaxAbsUtime a run reduces as it would
// at any epoch; beyond, it is refused, and no difference overflows on the way.
TEST(WindowsTest, TheWidestPlausibleClockReducesAsAnyOtherAndBeyondItIsRefused) {
  auto made = MakeRun(WingSpec());
  auto reference = ReduceWindows(made.series, EstimateStreamRates(made.series));
  ASSERT_TRUE(reference.ok()) << reference.status().ToString();

  for (bool at_the_top : {true, false}) {
    RunSeries run = made.series;
    const int64_t first = run.markers.front().utime;
    int64_t last = run.markers.back().utime;
    for (int64_t t : {run.wrench.back().utime, run.rate.back().utime})
      last = std::max(last, t);
    ShiftClock(&run, at_the_top ? kMaxAbsUtime - last : -kMaxAbsUtime - first);
    // A plan duration no clock holds bounds nothing.
    run.markers.back().planned_duration_s = 1e300;
    auto r = ReduceWindows(run, EstimateStreamRates(run));
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    ASSERT_EQ(r->windows.size(), reference->windows.size());
    for (size_t k = 0; k < r->windows.size(); ++k) {
      EXPECT_NEAR(r->windows[k].wrench[kTx].mean, reference->windows[k].wrench[kTx].mean, 1e-12);
      EXPECT_EQ(r->windows[k].wrench_count.n, reference->windows[k].wrench_count.n);
      EXPECT_EQ(r->windows[k].spikes, reference->windows[k].spikes);
    }
  }

  RunSeries beyond = made.series;
  beyond.wrench.back().utime = std::numeric_limits<int64_t>::max();
  auto r = ReduceWindows(beyond, {});
  ASSERT_EQ(r.status().code(), StatusCode::kOutOfRange);
  EXPECT_NE(r.status().message().find("clock is corrupt"), std::string::npos);
  RunSeries before = made.series;
  before.markers.front().utime = std::numeric_limits<int64_t>::min();
  EXPECT_EQ(ReduceWindows(before, {}).status().code(), StatusCode::kOutOfRange);
}

TEST(WindowsTest, TheBiasBeforeTheFirstRestIsItsMeanAtAnyTime) {
  BiasModel bias;
  bias.knots.push_back({.utime = 1'000'000, .mean = {1, 2, 3, 4, 5, 6}});
  bias.knots.push_back({.utime = 2'000'000, .mean = {3, 2, 3, 4, 5, 6}});
  for (int64_t t : {int64_t{0}, int64_t{999'999}, -kMaxAbsUtime}) {
    const BiasModel::Piece p = bias.PieceAt(t);
    EXPECT_EQ(p.At(t, kFx), 1.0);
    EXPECT_EQ(p.At(999'999, kFx), 1.0);
    EXPECT_EQ(p.until, 1'000'000);
  }
  EXPECT_DOUBLE_EQ(bias.PieceAt(1'500'000).At(1'500'000, kFx), 2.0);
}

TEST(WindowsTest, ParsesAxisNames) {
  EXPECT_EQ(*ParseWrenchAxis("Ty"), kTy);
  EXPECT_EQ(*ParseWrenchAxis("fz"), kFz);
  EXPECT_EQ(ParseWrenchAxis("Tq").status().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace samara::reduction
