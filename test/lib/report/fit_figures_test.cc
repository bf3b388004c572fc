// lib/report/fit_figures: the whiteness test tells white residuals from
// correlated ones, and the figures hold what the report says they show.
#include "lib/report/fit_figures.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace samara::report {
namespace {

std::vector<double> Noise(int n, double phi, unsigned seed) {
  std::mt19937 gen(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<double> e(n);
  double prev = 0.0;
  for (int i = 0; i < n; ++i) e[i] = prev = phi * prev + normal(gen);
  return e;
}

TEST(TestWhiteness, WhiteNoiseIsWhite) {
  int white = 0;
  for (unsigned seed = 1; seed <= 20; ++seed) white += TestWhiteness(Noise(300, 0.0, seed)).white;
  // A 99 % test: at most one or two of 20 white series rejected.
  EXPECT_GE(white, 18);
  const Whiteness w = TestWhiteness(Noise(300, 0.0, 7));
  EXPECT_EQ(w.n, 300);
  EXPECT_EQ(w.lags.size(), 20u);
  EXPECT_NEAR(w.bound, 2.5758 / std::sqrt(300.0), 1e-4);
  EXPECT_NE(w.verdict.find("white"), std::string::npos);
}

TEST(TestWhiteness, CorrelatedResidualsAreNot) {
  for (unsigned seed = 1; seed <= 10; ++seed) {
    const Whiteness w = TestWhiteness(Noise(300, 0.6, seed));
    EXPECT_FALSE(w.white) << w.verdict;
    EXPECT_GT(w.acf[0], 0.4);
    EXPECT_NE(w.verdict.find("NOT white"), std::string::npos);
  }
  // A slow drift (a model that misses structure) is not white either.
  std::vector<double> drift;
  for (int i = 0; i < 60; ++i) drift.push_back(std::sin(i / 10.0));
  EXPECT_FALSE(TestWhiteness(drift).white);
}

TEST(TestWhiteness, TooFewPointsSaySo) {
  const Whiteness w = TestWhiteness({1.0, -1.0, 0.5});
  EXPECT_TRUE(w.lags.empty());
  EXPECT_NE(w.verdict.find("too few"), std::string::npos);
}

TEST(FitFigures, ResidualsHaveThreeSigmaBandsAndValidate) {
  const std::vector<double> fitted = {1, 2, 3, 4}, res = {0.1, -0.2, 0.05, 0.0};
  const Figure f = ResidualsFigure("r", "thrust (N)", "(N)", fitted, res, 0.1);
  ASSERT_TRUE(ValidateFigure(f).ok());
  bool band = false;
  for (const Series& s : f.series) {
    if (s.label != "±3σ") continue;
    band = true;
    EXPECT_DOUBLE_EQ(s.y.front(), 0.3);
    EXPECT_DOUBLE_EQ(s.y.back(), -0.3);
  }
  EXPECT_TRUE(band);
  EXPECT_TRUE(ValidateFigure(AutocorrelationFigure("a", TestWhiteness(Noise(50, 0, 3)))).ok());
  EXPECT_TRUE(
      ValidateFigure(MeasuredVsPredictedFigure("m", "omega (rad/s)", {1, 2}, {1.1, 1.9})).ok());
}

TEST(FitFigures, EachModelLineHasItsSeriesColour) {
  const Figure f =
      DataAndModelFigure("t", Axis("x (m)"), Axis("y (N)"),
                         {{"a", {1, 2}, {1, 2}, {0.1, 0.1}}, {"b", {1, 2}, {2, 3}, {}}},
                         {{"a model", {0, 3}, {0, 3}}, {"b model", {0, 3}, {1, 4}}});
  ASSERT_EQ(f.series.size(), 4u);
  EXPECT_EQ(f.series[0].color, f.series[2].color);
  EXPECT_EQ(f.series[1].color, f.series[3].color);
  EXPECT_NE(f.series[0].color, f.series[1].color);
  EXPECT_EQ(f.series[0].y_error.size(), 2u);
  EXPECT_TRUE(f.series[1].y_error.empty());
  EXPECT_TRUE(f.series[2].dashed);
  EXPECT_TRUE(ValidateFigure(f).ok());
}

}  // namespace
}  // namespace samara::report
