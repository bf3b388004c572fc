#include "lib/report/figure.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "test/apps/sysid/cli_runner.h"
#include "test/support/png_check.h"

namespace samara::report {
namespace {

using samara::testing::PngLooksDrawn;
using samara::testing::TempDir;

Figure Example() {
  Figure f;
  f.title = "Thrust against speed, it's 'quoted'";
  f.x = {"omega (rad/s)"};
  f.y = {"thrust (N)"};
  Series data("measured", {1, 2, 3, 4}, {0.1, 0.42, 0.88, 1.61}, SeriesStyle::kPoints, "#1f77b4");
  data.y_error = {0.02, 0.03, 0.02, 0.05};
  Series model("model C_T omega^2", {0, 1, 2, 3, 4}, {0, 0.1, 0.4, 0.9, 1.6});
  f.series = {data, model};
  f.spans = {Span(1.5, 2.5, "window")};
  f.width_px = 640;
  f.height_px = 400;
  return f;
}

TEST(FigureTest, ValidateRejectsWhatCannotBeDrawn) {
  EXPECT_TRUE(ValidateFigure(Example()).ok());
  Figure f = Example();
  f.series[0].y.pop_back();
  EXPECT_EQ(ValidateFigure(f).code(), StatusCode::kInvalidArgument);
  f = Example();
  f.series[1].y[2] = INFINITY;
  EXPECT_NE(ValidateFigure(f).message().find("point 3 is not finite"), std::string::npos);
  f = Example();
  f.y.log = true;  // model has y = 0
  EXPECT_EQ(ValidateFigure(f).code(), StatusCode::kOutOfRange);
  f = Example();
  f.series.clear();
  EXPECT_NE(ValidateFigure(f).message().find("no data"), std::string::npos);
  f = Example();
  f.series[0].color = "blue";
  EXPECT_EQ(ValidateFigure(f).code(), StatusCode::kInvalidArgument);
  f = Example();
  f.spans[0].x_max = 1.0;  // below x_min
  EXPECT_EQ(ValidateFigure(f).code(), StatusCode::kInvalidArgument);
  // NaN in y is a gap, not an error.
  f = Example();
  f.series[1].y[2] = std::nan("");
  EXPECT_TRUE(ValidateFigure(f).ok());
}

TEST(FigureTest, DataHasOneBlockPerSeriesAndBlankLinesForGaps) {
  Figure f = Example();
  f.series[1].y[2] = std::nan("");
  const std::string data = GnuplotData(f);
  // Block 0 with error bars, two blank lines, block 1 with a gap.
  EXPECT_NE(data.find("1 0.10000000000000001 0.02\n"), std::string::npos) << data;
  EXPECT_NE(data.find("0.88 0.02\n4 1.6100000000000001 0.050000000000000003\n\n\n# series 1"),
            std::string::npos)
      << data;
  EXPECT_NE(data.find("1 0.10000000000000001\n\n3 0.90000000000000002\n"), std::string::npos)
      << data;
  EXPECT_EQ(data.find("nan"), std::string::npos);
}

TEST(FigureTest, ScriptQuotesLabelsAndDrawsBothOutputs) {
  const std::string s = GnuplotScript(Example(), "f.dat", "f.png", "f.svg");
  EXPECT_NE(s.find("set title 'Thrust against speed, it''s ''quoted''' noenhanced"),
            std::string::npos)
      << s;
  EXPECT_NE(s.find("set terminal pngcairo size 640,400"), std::string::npos);
  EXPECT_NE(s.find("set output 'f.png'"), std::string::npos);
  EXPECT_NE(s.find("set terminal svg size 640,400"), std::string::npos);
  EXPECT_NE(s.find("'f.dat' index 0 using 1:2:3 with yerrorbars"), std::string::npos) << s;
  EXPECT_NE(s.find("'f.dat' index 1 using 1:2 with lines"), std::string::npos) << s;
  EXPECT_NE(s.find("set object 1 rect from 1.5, graph 0 to 2.5, graph 1"), std::string::npos) << s;
}

TEST(FigureTest, RendersPngAndSvgThatAreNotBlank) {
  const FigureRenderer renderer;
  ASSERT_TRUE(renderer.available()) << "gnuplot was found at configure time on this machine";
  EXPECT_TRUE(renderer.warning().empty());
  TempDir dir;
  Result<RenderedFigure> r = renderer.Render(Example(), dir.path(), "thrust");
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_EQ(r->png, "thrust.png");
  std::string why;
  EXPECT_TRUE(PngLooksDrawn(dir.File("thrust.png"), 640, 400, 0.02, &why)) << why;
  const std::string svg = samara::testing::ReadWholeFile(dir.File("thrust.svg"));
  EXPECT_NE(svg.find("<svg"), std::string::npos);
  EXPECT_NE(svg.find("measured"), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(dir.File("thrust.dat")));
  EXPECT_TRUE(std::filesystem::exists(dir.File("thrust.gp")));
  // No temporary files are left behind.
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir.path())) {
    EXPECT_NE(e.path().filename().string()[0], '.') << e.path();
    ++files;
  }
  EXPECT_EQ(files, 4);
  // The written script redraws the figure by itself.
  EXPECT_NE(samara::testing::ReadWholeFile(dir.File("thrust.gp")).find("set output 'thrust.png'"),
            std::string::npos);
}

TEST(FigureTest, LogAxesAndGapsRender) {
  Figure f;
  f.title = "log-log";
  f.x = {"f (Hz)", true};
  f.y = {"PSD (N^2/Hz)", true};
  Series s("psd", {1, 10, 100, 1000}, {1e-3, 1e-5, std::nan(""), 1e-9});
  f.series = {s};
  TempDir dir;
  Result<RenderedFigure> r = FigureRenderer().Render(f, dir.path(), "psd");
  ASSERT_TRUE(r.ok()) << r.status().message();
  std::string why;
  EXPECT_TRUE(PngLooksDrawn(dir.File("psd.png"), 800, 500, 0.02, &why)) << why;
  EXPECT_NE(samara::testing::ReadWholeFile(dir.File("psd.gp")).find("set logscale x"),
            std::string::npos);
}

TEST(FigureTest, KeepsExistingFilesUnlessTold) {
  TempDir dir;
  const FigureRenderer renderer;
  ASSERT_TRUE(renderer.Render(Example(), dir.path(), "f").ok());
  const std::string before = samara::testing::ReadWholeFile(dir.File("f.png"));
  Figure other = Example();
  other.width_px = 300;
  other.height_px = 200;
  Result<RenderedFigure> again = renderer.Render(other, dir.path(), "f");
  ASSERT_FALSE(again.ok());
  EXPECT_EQ(again.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(again.status().message().find("f.png: exists; pass --force"), std::string::npos)
      << again.status().message();
  EXPECT_EQ(samara::testing::ReadWholeFile(dir.File("f.png")), before);
  ASSERT_TRUE(renderer.Render(other, dir.path(), "f", ExistingOutput::kReplace).ok());
  std::string why;
  EXPECT_TRUE(PngLooksDrawn(dir.File("f.png"), 300, 200, 0.02, &why)) << why;
}

TEST(FigureTest, WithoutGnuplotNothingIsWrittenAndOneWarningSaysWhy) {
  const FigureRenderer none(std::nullopt);
  EXPECT_FALSE(none.available());
  EXPECT_NE(none.warning().find("gnuplot"), std::string::npos);
  EXPECT_NE(none.warning().find("figures are skipped"), std::string::npos);
  const FigureRenderer missing(GnuplotInfo{"/nonexistent/gnuplot", "?"});
  EXPECT_FALSE(missing.available());
  TempDir dir;
  Result<RenderedFigure> r = none.Render(Example(), dir.path(), "f");
  EXPECT_EQ(r.status().code(), StatusCode::kUnavailable);
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
}

TEST(FigureTest, AFailingGnuplotIsReportedAndLeavesNothing) {
  // /bin/false stands for a gnuplot that exits with an error.
  const FigureRenderer failing(GnuplotInfo{"/bin/false", "false"});
  ASSERT_TRUE(failing.available());
  TempDir dir;
  Result<RenderedFigure> r = failing.Render(Example(), dir.path(), "f");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("gnuplot failed"), std::string::npos) << r.status().message();
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
}

TEST(FigureTest, RenderAllRunsSeveralAndKeepsTheirOrder) {
  TempDir dir;
  std::vector<std::pair<std::string, Figure>> figures;
  for (int k = 0; k < 4; ++k) {
    Figure f = Example();
    f.width_px = 400 + 20 * k;
    figures.push_back({"fig" + std::to_string(k), f});
  }
  Figure bad = Example();
  bad.series.clear();
  figures.push_back({"bad", bad});
  const std::vector<Result<RenderedFigure>> r = FigureRenderer().RenderAll(figures, dir.path());
  ASSERT_EQ(r.size(), 5u);
  for (int k = 0; k < 4; ++k) {
    ASSERT_TRUE(r[k].ok()) << r[k].status().message();
    std::string why;
    EXPECT_TRUE(PngLooksDrawn(dir.File(r[k]->png), 400 + 20 * k, 400, 0.02, &why)) << why;
  }
  EXPECT_EQ(r[4].status().code(), StatusCode::kInvalidArgument);
  EXPECT_FALSE(std::filesystem::exists(dir.File("bad.png")));
}

TEST(FigureTest, ConfiguredGnuplotHasAVersion) {
  const std::optional<GnuplotInfo> g = ConfiguredGnuplot();
  ASSERT_TRUE(g.has_value());
  EXPECT_NE(g->version.find("gnuplot"), std::string::npos) << g->version;
}

}  // namespace
}  // namespace samara::report
