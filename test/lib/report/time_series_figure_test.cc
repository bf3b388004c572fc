// The generic time-series figure: thinning keeps extremes, phases from the
// markers become shaded bands (MEASURE numbered), a recorded run gives its
// speed, force, torque and power panels, and each renders (size, not blank).
#include "lib/report/time_series_figure.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "test/apps/sysid/cli_runner.h"
#include "test/support/png_check.h"

namespace samara::report {
namespace {

using reduction::Phase;
using reduction::PhaseMarker;
using samara::testing::PngLooksDrawn;
using samara::testing::TempDir;

TEST(TimeSeriesFigure, ThinningKeepsEveryBucketsExtremesAndTheEnds) {
  std::vector<double> t, y;
  for (int i = 0; i < 100000; ++i) {
    t.push_back(i * 1e-3);
    y.push_back(std::sin(i * 1e-3));
  }
  y[54321] = 50.0;  // a spike
  y[77777] = -40.0;
  std::vector<double> to, yo;
  Thin(t, y, 1000, &to, &yo);
  EXPECT_LE(to.size(), 1000u);
  EXPECT_GE(to.size(), 900u);
  EXPECT_DOUBLE_EQ(*std::max_element(yo.begin(), yo.end()), 50.0);
  EXPECT_DOUBLE_EQ(*std::min_element(yo.begin(), yo.end()), -40.0);
  EXPECT_TRUE(std::is_sorted(to.begin(), to.end()));
  EXPECT_DOUBLE_EQ(to.front(), 0.0);
  // Short series pass through.
  Thin({0, 1, 2}, {3, 4, 5}, 1000, &to, &yo);
  EXPECT_EQ(yo, (std::vector<double>{3, 4, 5}));
}

std::vector<PhaseMarker> Markers() {
  std::vector<PhaseMarker> m;
  auto add = [&](double t_s, Phase p, int step) {
    PhaseMarker x;
    x.utime = 1'000'000 + static_cast<int64_t>(t_s * 1e6);
    x.phase = p;
    x.step = step;
    m.push_back(x);
  };
  add(0, Phase::kRest, -1);
  add(5, Phase::kSettle, 0);
  add(8, Phase::kMeasure, 0);
  add(18, Phase::kSettle, 1);
  add(21, Phase::kMeasure, 1);
  add(31, Phase::kRest, 2);
  add(36, Phase::kDone, 2);
  return m;
}

TEST(TimeSeriesFigure, PhasesFromMarkersAreBandsWithMeasureWindowsNumbered) {
  const std::vector<PhaseSpan> p = PhasesFromMarkers(Markers(), 1'000'000, 40.0);
  ASSERT_EQ(p.size(), 6u);  // DONE draws no band
  EXPECT_EQ(p[0].phase, Phase::kRest);
  EXPECT_DOUBLE_EQ(p[0].t1_s, 5.0);
  EXPECT_EQ(p[2].phase, Phase::kMeasure);
  EXPECT_EQ(p[2].label, "1");
  EXPECT_EQ(p[4].label, "2");
  EXPECT_DOUBLE_EQ(p[4].t0_s, 21.0);
  EXPECT_DOUBLE_EQ(p[5].t1_s, 36.0);
  EXPECT_NE(PhaseColor(Phase::kMeasure), PhaseColor(Phase::kSettle));
  const Figure f =
      TimeSeriesFigure({"speed", "Omega (rad/s)", {{"Omega", {0, 40}, {0, 1}, ""}}}, p);
  EXPECT_EQ(f.spans.size(), 6u);
  EXPECT_EQ(f.series.size(), 1u);
  EXPECT_TRUE(ValidateFigure(f).ok());
}

reduction::RunSeries SyntheticRun() {
  reduction::RunSeries run;
  run.markers = Markers();
  for (int i = 0; i < 36000; ++i) {  // 1 kHz load cell
    const int64_t u = 1'000'000 + i * 1000LL;
    const double t = i * 1e-3;
    const double on = (t > 5.0 && t < 31.0) ? 1.0 : 0.0;
    reduction::WrenchSample w;
    w.utime = u;
    w.wrench = {0.001 * std::sin(t), -0.002, 0.33 * on, 0.0, 0.0, 0.0004 * on};
    run.wrench.push_back(w);
    if (i % 20 == 0) run.rate.push_back({u, 18.8 * on, 18.8 * on});
    if (i % 33 == 0) run.power.push_back({u, 2.53 * on, 3.1 * on, i / 33});
  }
  return run;
}

TEST(TimeSeriesFigure, ARecordedRunGivesItsSpeedForceTorqueAndPowerPanels) {
  const reduction::RunSeries run = SyntheticRun();
  const auto figs = RunTimeSeriesFigures(run, "run1", "run 1 hover", 2000);
  ASSERT_EQ(figs.size(), 4u);  // no tachometer: no rotor panel
  EXPECT_EQ(figs[0].first, "run1_speed");
  EXPECT_EQ(figs[1].first, "run1_force");
  EXPECT_EQ(figs[2].first, "run1_torque");
  EXPECT_EQ(figs[3].first, "run1_power");
  EXPECT_EQ(figs[1].second.series.size(), 3u);  // Fx, Fy, Fz
  for (const auto& s : figs[1].second.series) EXPECT_LE(s.x.size(), 2000u);
  EXPECT_EQ(figs[1].second.spans.size(), 6u);
  // Power is u·i of the power sensor.
  const Series& p = figs[3].second.series[0];
  EXPECT_NEAR(*std::max_element(p.y.begin(), p.y.end()), 2.53 * 3.1, 1e-12);

  const FigureRenderer renderer;
  ASSERT_TRUE(renderer.available());
  TempDir dir;
  const auto rendered = renderer.RenderAll(figs, dir.path());
  ASSERT_EQ(rendered.size(), 4u);
  for (size_t i = 0; i < rendered.size(); ++i) {
    ASSERT_TRUE(rendered[i].ok()) << rendered[i].status().message();
    std::string why;
    EXPECT_TRUE(PngLooksDrawn(dir.File(rendered[i]->png), 900, 380, 0.02, &why)) << why;
    EXPECT_TRUE(std::filesystem::exists(dir.File(rendered[i]->svg)));
  }
}

TEST(TimeSeriesFigure, AnEmptyRunGivesNoFigure) {
  EXPECT_TRUE(RunTimeSeriesFigures(reduction::RunSeries{}, "run1", "empty").empty());
}

}  // namespace
}  // namespace samara::report
