// The live estimator's parts: the decimating buffer keeps an even, bounded
// subset; windows of other kinds are reduced but not fitted as C_T/C_Q.
#include "lib/dashboard/live_estimates.h"

#include <gtest/gtest.h>

namespace samara::dashboard {
namespace {

TEST(DecimatingBuffer, KeepsEveryKthSampleWithinCapacity) {
  for (size_t capacity : {2u, 3u, 8u, 100u}) {
    DecimatingBuffer<int> b(capacity);
    for (int k = 0; k < 10000; ++k) {
      b.Add(k);
      ASSERT_LE(b.samples().size(), capacity);
    }
    EXPECT_EQ(b.offered(), 10000u);
    const int stride = static_cast<int>(b.stride());
    EXPECT_EQ(stride & (stride - 1), 0);  // a power of two
    for (size_t i = 0; i < b.samples().size(); ++i)
      EXPECT_EQ(b.samples()[i], static_cast<int>(i) * stride);
    // Evenly covering the whole stream, not just its start.
    EXPECT_GT(b.samples().back(), 10000 - 2 * stride);
  }
}

PhaseWindow Window(int step, double omega, double thrust_N, const std::string& kind) {
  PhaseWindow w(4096);
  w.marker.utime = 1'000'000 * (10 * step + 1);
  w.marker.step = step;
  w.marker.config = "c1";
  w.marker.phase = reduction::Phase::kMeasure;
  w.kind = kind;
  w.end_utime = w.marker.utime + 1'000'000;
  for (int k = 0; k < 100; ++k) {
    const int64_t t = w.marker.utime + k * 10000;
    reduction::Wrench f{};
    f[reduction::kTx] = thrust_N * 0.15 * (1 + 1e-3 * ((k % 7) - 3));
    f[reduction::kTz] = 0.05 * thrust_N * (1 + 1e-3 * ((k % 5) - 2));
    w.wrench.Add({t, f});
    w.rate.Add({t, omega});
  }
  return w;
}

TEST(LiveEstimator, FitsWingWindowsAndExplainsTheRest) {
  LiveEstimator e;
  reduction::LoadCellGeometry g;
  g.thrust_axis = reduction::kTx;
  e.SetGeometry(g);
  e.AddWindow(nullptr, Window(0, 10.0, 2e-5 * 100, "wing"));
  ASSERT_NE(e.current(), nullptr);
  EXPECT_FALSE(e.current()->fit.has_value());
  EXPECT_NE(e.current()->message.find("second"), std::string::npos);
  e.AddWindow(nullptr, Window(1, 20.0, 2e-5 * 400, "wing"));
  ASSERT_TRUE(e.current()->fit.has_value()) << e.current()->message;
  EXPECT_NEAR(e.current()->fit->C_T.value, 2e-5, 1e-7);

  // A motor run's windows are points, not a C_T/C_Q fit; a new kind or
  // configuration starts a new entry.
  e.AddWindow(nullptr, Window(0, 10.0, 0.001, "motor"));
  e.AddWindow(nullptr, Window(1, 20.0, 0.004, "motor"));
  EXPECT_EQ(e.configs().size(), 2u);
  EXPECT_EQ(e.current()->points.size(), 2u);
  EXPECT_FALSE(e.current()->fit.has_value());
  EXPECT_NE(e.current()->message.find("'motor'"), std::string::npos);

  // A window with no turntable samples is counted, not a point.
  PhaseWindow empty = Window(2, 30.0, 0.1, "motor");
  empty.rate = DecimatingBuffer<reduction::RateSample>(16);
  e.AddWindow(nullptr, std::move(empty));
  EXPECT_EQ(e.current()->windows_failed, 1);
  EXPECT_EQ(e.current()->points.size(), 2u);
  EXPECT_EQ(e.windows(), 5u);
}

TEST(LiveEstimator, ConfigurationsAreCapped) {
  LiveEstimator e(/*max_points_per_config=*/3, /*max_configs=*/2);
  for (int c = 0; c < 5; ++c) {
    for (int k = 0; k < 6; ++k) {
      PhaseWindow w = Window(k, 10.0 + k, 0.01, "wing");
      w.marker.config = "c" + std::to_string(c);
      e.AddWindow(nullptr, std::move(w));
    }
  }
  EXPECT_EQ(e.configs().size(), 2u);
  EXPECT_EQ(e.configs().back().config, "c4");
  EXPECT_EQ(e.current()->points.size(), 3u);
  EXPECT_EQ(e.current()->points.front().step, 3);
}

}  // namespace
}  // namespace samara::dashboard
