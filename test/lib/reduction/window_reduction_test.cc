// The first API of lib/reduction, kept for lib/dashboard over the windows
// and kinds of `samara reduce`: its contract (raw window means, the drift
// reported) still holds.
#include "lib/reduction/window_reduction.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace samara::reduction {
namespace {

constexpr int64_t kSecond = 1'000'000;

PhaseMarker Marker(int64_t utime, int step, Phase phase, double rate = 0.0) {
  PhaseMarker m;
  m.utime = utime;
  m.step = step;
  m.config = "w1_b30";
  m.wing = "w1";
  m.beta_deg = 30.0;
  m.setpoint_rate_rad_per_s = rate;
  m.setpoint_voltage_V = std::numeric_limits<double>::quiet_NaN();
  m.phase = phase;
  return m;
}

// A synthetic wing run: rest 1 s, then two speeds (settle 1 s, measure 2 s),
// then rest 1 s. The cell reads thrust T as Ty = T·arm and the drag torque
// on Tz; samples at 200 Hz with Gaussian noise (seed 7), and a bias drift of
// +0.01 N·m on Ty spread linearly over the run.
struct SyntheticRun {
  std::vector<PhaseMarker> markers;
  std::vector<WrenchSample> wrench;
  std::vector<RateSample> rate;
  double c_t = 2.0e-4, c_q = 3.0e-5, arm = 0.150;
  double drift_Nm = 0.01;
  double omega[2] = {4 * M_PI, 10 * M_PI};

  SyntheticRun() {
    std::mt19937_64 rng(7);
    std::normal_distribution<double> noise(0.0, 1e-4);
    markers = {Marker(0, 0, Phase::kRest),
               Marker(1 * kSecond, 1, Phase::kSettle, omega[0]),
               Marker(2 * kSecond, 1, Phase::kMeasure, omega[0]),
               Marker(4 * kSecond, 2, Phase::kSettle, omega[1]),
               Marker(5 * kSecond, 2, Phase::kMeasure, omega[1]),
               Marker(7 * kSecond, 3, Phase::kRest),
               Marker(8 * kSecond, 4, Phase::kDone)};
    for (int64_t t = 0; t < 8 * kSecond; t += 5000) {
      double w = 0.0;
      if (t >= 1 * kSecond && t < 4 * kSecond) w = omega[0];
      if (t >= 4 * kSecond && t < 7 * kSecond) w = omega[1];
      double drift = drift_Nm * static_cast<double>(t) / (8.0 * kSecond);
      WrenchSample s;
      s.utime = t;
      s.wrench = {noise(rng),
                  noise(rng),
                  noise(rng),
                  noise(rng),
                  c_t * w * w * arm + drift + noise(rng),
                  c_q * w * w + noise(rng)};
      wrench.push_back(s);
      if (t % 10000 == 0) rate.push_back({t, w + noise(rng)});
    }
  }
};

// The run reads thrust on Ty (the default geometry follows the simulated
// bench: Tx).
LoadCellGeometry TyGeometry() {
  LoadCellGeometry g;
  g.thrust_axis = kTy;
  return g;
}

TEST(WindowReductionTest, RecoversThrustAndTorquePerSpeed) {
  SyntheticRun run;
  auto r = ReduceMeasureWindows(run.markers, run.wrench, run.rate, {}, {}, TyGeometry());
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_EQ(r->points.size(), 2u);
  for (int k = 0; k < 2; ++k) {
    const ReducedPoint& p = r->points[k];
    const double w = run.omega[k];
    EXPECT_NEAR(p.omega_rad_per_s.mean, w, 1e-4);
    // The drift adds at most drift/arm to the thrust inside a window.
    EXPECT_NEAR(p.thrust_N.mean, run.c_t * w * w, run.drift_Nm / run.arm);
    EXPECT_NEAR(p.torque_Nm.mean, run.c_q * w * w, 1e-4);
    EXPECT_EQ(p.thrust_N.n, 400);  // 2 s at 200 Hz
    EXPECT_EQ(p.step, k + 1);
    EXPECT_EQ(p.config, "w1_b30");
  }
  EXPECT_EQ(r->points[0].voltage_V.n, 0);
}

TEST(WindowReductionTest, ReportsBiasDriftBetweenRestPeriods) {
  SyntheticRun run;
  auto r = ReduceMeasureWindows(run.markers, run.wrench, run.rate, {}, {}, TyGeometry());
  ASSERT_TRUE(r.ok());
  ASSERT_TRUE(r->bias_drift.available);
  // First rest is centred at 0.5 s, last at 7.5 s: 7/8 of the total drift.
  EXPECT_NEAR(r->bias_drift.drift[kTy], run.drift_Nm * 7.0 / 8.0, 1e-4);
  EXPECT_NEAR(r->bias_drift.drift[kTz], 0.0, 1e-4);
}

TEST(WindowReductionTest, GeometrySignAndAxisApply) {
  SyntheticRun run;
  for (auto& s : run.wrench) {
    s.wrench[kTx] = -s.wrench[kTy];
    s.wrench[kTz] = -s.wrench[kTz];
  }
  LoadCellGeometry g;
  g.thrust_axis = kTx;
  g.thrust_sign = -1.0;
  g.torque_sign = -1.0;
  auto r = ReduceMeasureWindows(run.markers, run.wrench, run.rate, {}, {}, g);
  ASSERT_TRUE(r.ok());
  const double w = run.omega[1];
  EXPECT_NEAR(r->points[1].thrust_N.mean, run.c_t * w * w, run.drift_Nm / run.arm);
  EXPECT_NEAR(r->points[1].torque_Nm.mean, run.c_q * w * w, 1e-4);
}

TEST(WindowReductionTest, NonFiniteSampleInWindowNamesTheStep) {
  SyntheticRun run;
  run.wrench[500].wrench[kTz] = std::nan("");  // t = 2.5 s, inside step 1's window
  auto r = ReduceMeasureWindows(run.markers, run.wrench, run.rate, {}, {}, TyGeometry());
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find("step 1"), std::string::npos) << r.status().message();
}

TEST(WindowReductionTest, EmptyWindowIsAnError) {
  SyntheticRun run;
  run.wrench.erase(run.wrench.begin() + 400, run.wrench.begin() + 800);  // 2 s..4 s gone
  auto r = ReduceMeasureWindows(run.markers, run.wrench, run.rate, {}, {}, TyGeometry());
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("0 load-cell samples"), std::string::npos)
      << r.status().message();
}

TEST(WindowReductionTest, RejectsBadArmAndUnorderedMarkers) {
  SyntheticRun run;
  LoadCellGeometry g;
  g.arm_m = 0.0;
  EXPECT_EQ(ReduceMeasureWindows(run.markers, run.wrench, run.rate, {}, {}, g).status().code(),
            StatusCode::kOutOfRange);
  std::swap(run.markers[1], run.markers[2]);
  EXPECT_EQ(
      ReduceMeasureWindows(run.markers, run.wrench, run.rate, {}, {}, TyGeometry()).status().code(),
      StatusCode::kInvalidArgument);
}

TEST(WindowReductionTest, AveragesPowerSamplesInWindow) {
  SyntheticRun run;
  std::vector<ScalarSample> v, i;
  for (int64_t t = 0; t < 8 * kSecond; t += 33333) {
    v.push_back({t, 2.5});
    i.push_back({t, t < 4 * kSecond ? 0.5 : 0.9});
  }
  auto r = ReduceMeasureWindows(run.markers, run.wrench, run.rate, v, i, TyGeometry());
  ASSERT_TRUE(r.ok());
  EXPECT_DOUBLE_EQ(r->points[0].voltage_V.mean, 2.5);
  EXPECT_DOUBLE_EQ(r->points[0].current_A.mean, 0.5);
  EXPECT_DOUBLE_EQ(r->points[1].current_A.mean, 0.9);
  EXPECT_EQ(r->points[1].current_A.n, 60);  // 2 s at 30 Hz
}

TEST(WindowReductionTest, ParsesAxisNames) {
  EXPECT_EQ(*ParseWrenchAxis("Ty"), kTy);
  EXPECT_EQ(*ParseWrenchAxis("fz"), kFz);
  EXPECT_EQ(ParseWrenchAxis("Tq").status().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace samara::reduction
