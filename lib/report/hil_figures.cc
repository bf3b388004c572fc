#include "lib/report/hil_figures.h"

#include <fmt/format.h>

#include <cmath>

namespace samara::report {
namespace {
constexpr const char* kMeasured = "#1f77b4";
constexpr const char* kFailed = "#d62728";
constexpr const char* kModel = "#2ca02c";
constexpr const char* kPaper = "#7f7f7f";
}  // namespace

Figure PowerPerTrialFigure(const std::vector<TrialPower>& trials, double mean_W, double sd_W,
                           double model_W, double paper_W, double paper_sd_W,
                           const std::string& condition) {
  Figure f;
  f.title = "HIL power per trial" + (condition.empty() ? "" : " (" + condition + ")");
  f.x = {"trial"};
  f.y = {"electrical power u i (W)"};
  f.x.min = 0.5;
  f.x.max = trials.size() + 0.5;
  f.legend = "below";
  const double x0 = 0.5, x1 = trials.size() + 0.5;
  Series passed("trials: mean ± sample SD");
  passed.style = SeriesStyle::kPoints;
  passed.color = kMeasured;
  Series failed("failed trials (not averaged)");
  failed.style = SeriesStyle::kPoints;
  failed.color = kFailed;
  for (size_t i = 0; i < trials.size(); ++i) {
    const TrialPower& t = trials[i];
    if (!std::isfinite(t.power_W)) continue;
    Series& s = t.ok ? passed : failed;
    s.x.push_back(i + 1.0);
    s.y.push_back(t.power_W);
    s.y_error.push_back(std::isfinite(t.power_sd_W) ? t.power_sd_W : 0.0);
  }
  if (std::isfinite(mean_W)) {
    Series mean(std::isfinite(sd_W) ? fmt::format("mean {:.3f} W", mean_W)
                                    : fmt::format("mean {:.3f} W (one trial)", mean_W),
                {x0, x1}, {mean_W, mean_W});
    mean.color = kMeasured;
    f.series.push_back(mean);
    if (std::isfinite(sd_W)) {
      for (double sign : {1.0, -1.0}) {
        Series band(sign > 0 ? fmt::format("mean ± SD over trials ({:.3f} W)", sd_W) : "", {x0, x1},
                    {mean_W + sign * sd_W, mean_W + sign * sd_W});
        band.color = kMeasured;
        band.dashed = true;
        band.line_width = 1.0;
        f.series.push_back(band);
      }
    }
  }
  if (!passed.x.empty()) f.series.push_back(passed);
  if (!failed.x.empty()) f.series.push_back(failed);
  if (std::isfinite(model_W)) {
    Series model(fmt::format("model {:.3f} W", model_W), {x0, x1}, {model_W, model_W});
    model.color = kModel;
    model.dashed = true;
    f.series.push_back(model);
  }
  if (std::isfinite(paper_W)) {
    Series paper(fmt::format("paper {:.2f} ± {:.2f} W", paper_W, paper_sd_W), {x0, x1},
                 {paper_W, paper_W});
    paper.color = kPaper;
    paper.dashed = true;
    paper.line_width = 1.0;
    f.series.push_back(paper);
  }
  return f;
}

Figure PowerSweepFigure(const std::vector<PowerPoint>& points, const std::vector<double>& model_x,
                        const std::vector<double>& model_W, const std::string& x_label,
                        const std::string& title) {
  Figure f;
  f.title = title;
  f.x = {x_label};
  f.y = {"electrical power u i (W)"};
  f.legend = "top right";
  Series measured("measured: mean ± SD");
  measured.style = SeriesStyle::kPoints;
  measured.color = kMeasured;
  Series hover("hover setpoint");
  hover.style = SeriesStyle::kPoints;
  hover.color = kFailed;
  for (const PowerPoint& p : points) {
    Series& s = p.hover ? hover : measured;
    s.x.push_back(p.x);
    s.y.push_back(p.power_W);
    s.y_error.push_back(std::isfinite(p.power_sd_W) ? p.power_sd_W : 0.0);
  }
  if (!model_x.empty()) {
    Series model("model (docs/models.md §4-§5, v_s = Omega r_m)", model_x, model_W);
    model.color = kModel;
    f.series.push_back(model);
  }
  if (!measured.x.empty()) f.series.push_back(measured);
  if (!hover.x.empty()) f.series.push_back(hover);
  return f;
}

}  // namespace samara::report
