// The HIL figures: power per trial with the mean ± SD band and failed
// trials apart, and power against the swept rate with the model's curve;
// each renders at its size and is not blank.
#include "lib/report/hil_figures.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "test/apps/sysid/cli_runner.h"
#include "test/support/png_check.h"

namespace samara::report {
namespace {

using samara::testing::PngLooksDrawn;
using samara::testing::TempDir;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

const Series* Find(const Figure& f, const std::string& prefix) {
  for (const Series& s : f.series)
    if (s.label.rfind(prefix, 0) == 0) return &s;
  return nullptr;
}

TEST(HilFigures, PowerPerTrialDrawsTheBandAndKeepsFailedTrialsApart) {
  const Figure f = PowerPerTrialFigure({{"1", 4.30, 0.05, true},
                                        {"2", 4.40, 0.05, true},
                                        {"3", 2.0, 0.3, false},
                                        {"4", 4.50, 0.05, true}},
                                       4.40, 0.10, 4.41, 4.39, 0.12, "18.8 rad/s, 2.53 V");
  ASSERT_TRUE(ValidateFigure(f).ok()) << ValidateFigure(f).message();
  const Series* passed = Find(f, "trials");
  const Series* failed = Find(f, "failed");
  ASSERT_NE(passed, nullptr);
  ASSERT_NE(failed, nullptr);
  EXPECT_EQ(passed->x, (std::vector<double>{1, 2, 4}));
  EXPECT_EQ(failed->x, (std::vector<double>{3}));
  EXPECT_EQ(passed->y_error, (std::vector<double>{0.05, 0.05, 0.05}));
  const Series* band = Find(f, "mean ± SD");
  ASSERT_NE(band, nullptr);
  EXPECT_DOUBLE_EQ(band->y[0], 4.50);
  ASSERT_NE(Find(f, "model 4.410 W"), nullptr);
  ASSERT_NE(Find(f, "paper 4.39 ± 0.12 W"), nullptr);
  // One trial: a mean without a band.
  const Figure one = PowerPerTrialFigure({{"1", 4.3, 0.05, true}}, 4.3, kNaN, kNaN, kNaN, 0, "");
  EXPECT_EQ(Find(one, "mean ± SD"), nullptr);
  EXPECT_NE(Find(one, "mean 4.300 W (one trial)"), nullptr);

  const FigureRenderer renderer;
  ASSERT_TRUE(renderer.available());
  TempDir dir;
  auto r = renderer.Render(f, dir.path(), "trials");
  ASSERT_TRUE(r.ok()) << r.status().message();
  std::string why;
  EXPECT_TRUE(PngLooksDrawn(dir.File("trials.png"), 800, 500, 0.02, &why)) << why;
}

TEST(HilFigures, PowerAgainstRateWithTheModelCurve) {
  const Figure f = PowerSweepFigure(
      {{10, 7.77, 0.04, false}, {18.8, 7.84, 0.001, true}, {25, 7.87, 0.04, false}}, {8, 16, 27},
      {7.76, 7.82, 7.88}, "revolving rate Omega (rad/s)", "fig. S8B");
  ASSERT_TRUE(ValidateFigure(f).ok());
  ASSERT_NE(Find(f, "model"), nullptr);
  EXPECT_EQ(Find(f, "measured")->x, (std::vector<double>{10, 25}));
  EXPECT_EQ(Find(f, "hover")->x, (std::vector<double>{18.8}));
  EXPECT_EQ(PowerSweepFigure({{10, 7.77, 0.04, false}}, {}, {}, "x", "t").series.size(), 1u);
  const FigureRenderer renderer;
  TempDir dir;
  auto r = renderer.Render(f, dir.path(), "rate");
  ASSERT_TRUE(r.ok()) << r.status().message();
  std::string why;
  EXPECT_TRUE(PngLooksDrawn(dir.File("rate.png"), 800, 500, 0.02, &why)) << why;
}

}  // namespace
}  // namespace samara::report
