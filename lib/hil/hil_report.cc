#include "lib/hil/hil_report.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>

#include "lib/report/hil_figures.h"
#include "lib/report/html_page.h"
#include "lib/report/time_series_figure.h"

namespace samara::hil {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// The paper's HIL result (docs/models.md §9): 4.39 ± 0.12 W at 18.8 rad/s, 2.53 V.
constexpr double kPaperPowerW = 4.39, kPaperPowerSdW = 0.12;

std::string F(double v, const char* fmt_spec = "{:.4f}") {
  return std::isfinite(v) ? fmt::format(fmt::runtime(fmt_spec), v) : std::string("—");
}
std::string F(const reduction::MeanAndSd& m, const char* fmt_spec = "{:.4f}") {
  return m.ok() ? F(m.mean, fmt_spec) : std::string("—");
}

struct Planned {
  std::vector<std::pair<std::string, report::Figure>> figures;
  std::vector<std::string> captions;
};

double Predict(const HilTruth& t, double u, double rate) {
  Result<double> p = PredictPowerW(t, u, rate);
  return p.ok() ? *p : kNaN;
}

Planned PlanFigures(const HilReportInput& in, bool time_series = true) {
  const HilSession& s = *in.session;
  Planned out;
  std::vector<report::TrialPower> trials;
  for (size_t i = 0; i < s.trials.size(); ++i) {
    const Trial& t = s.trials[i];
    trials.push_back(
        {fmt::format("{}", i + 1), t.power_W.ok() ? t.power_W.mean : kNaN, t.power_W.sd, t.ok});
  }
  double hover_rate = s.revolving_rate_rad_per_s;
  for (const SweepPoint& p : s.sweep)
    if (p.hover) hover_rate = p.rate_rad_per_s;
  const double model_W = in.truth ? Predict(*in.truth, s.voltage_V, hover_rate) : kNaN;
  out.figures.emplace_back(
      "hil_power_trials",
      report::PowerPerTrialFigure(
          trials, s.power_W, s.power_sd_W, model_W, kPaperPowerW, kPaperPowerSdW,
          fmt::format("{:g} rad/s, {:g} V", s.revolving_rate_rad_per_s, s.voltage_V)));
  out.captions.push_back(
      "Mean electrical power u·i of each trial (error bars: SD of its 30 Hz samples), the mean ± "
      "SD over the passed trials" +
      std::string(in.truth ? ", the model's prediction at the simulated rig's truth" : "") +
      " and the paper's 4.39 ± 0.12 W. Failed trials are drawn apart and not averaged.");

  auto sweep = [&](bool by_rate) {
    std::vector<report::PowerPoint> pts;
    double lo = 1e300, hi = -1e300;
    for (const SweepPoint& p : s.sweep) {
      const bool on_line = by_rate
                               ? std::abs(p.set_voltage_V - s.voltage_V) < 1e-9
                               : std::abs(p.set_rate_rad_per_s - s.revolving_rate_rad_per_s) < 1e-9;
      if (!on_line) continue;
      const double x = by_rate ? p.rate_rad_per_s : p.set_voltage_V;
      pts.push_back({x, p.power_W, p.power_sd_W, p.hover});
      lo = std::min(lo, x);
      hi = std::max(hi, x);
    }
    std::vector<double> mx, my;
    if (in.truth && hi > lo) {
      const double a = by_rate ? std::max(0.0, lo - 0.1 * (hi - lo)) : std::max(0.05, lo * 0.9);
      const double b = hi + 0.1 * (hi - lo);
      for (int k = 0; k <= 60; ++k) {
        const double x = a + (b - a) * k / 60.0;
        const double y = by_rate ? Predict(*in.truth, s.voltage_V, x)
                                 : Predict(*in.truth, x, s.revolving_rate_rad_per_s);
        if (!std::isfinite(y)) continue;
        mx.push_back(x);
        my.push_back(y);
      }
    }
    if (by_rate) {
      out.figures.emplace_back(
          "hil_power_vs_rate",
          report::PowerSweepFigure(pts, mx, my, "revolving rate Omega (rad/s)",
                                   fmt::format("HIL power against revolving rate at {:g} V "
                                               "(fig. S8B)",
                                               s.voltage_V)));
      out.captions.push_back(
          "Power against the revolving rate at the hover voltage, each point a trial's mean ± SD "
          "(the hover point: over its trials): the free stream v_s = Ω r_m the propellers meet "
          "changes their load (fig. S8B).");
    } else {
      out.figures.emplace_back(
          "hil_power_vs_voltage",
          report::PowerSweepFigure(
              pts, mx, my, "motor voltage u_m (V)",
              fmt::format("HIL power against voltage at {:g} rad/s", s.revolving_rate_rad_per_s)));
      out.captions.push_back("Power against the motor voltage at the hover revolving rate.");
    }
  };
  if (s.swept_rate()) sweep(true);
  if (s.swept_voltage()) sweep(false);

  for (size_t r = 0; time_series && r < in.runs.size(); ++r) {
    if (in.runs[r].series == nullptr) continue;
    for (auto& [stem, fig] : report::RunTimeSeriesFigures(
             *in.runs[r].series, fmt::format("run{}", r + 1), in.runs[r].title)) {
      out.figures.emplace_back(stem, std::move(fig));
      out.captions.push_back(in.runs[r].title +
                             ": as recorded, phases shaded (REST grey, SETTLE amber, MEASURE "
                             "green, numbered).");
    }
  }
  return out;
}

}  // namespace

std::vector<HilFigure> HilReportFigures(const HilReportInput& input, bool time_series) {
  Planned p = PlanFigures(input, time_series);
  std::vector<HilFigure> out;
  for (size_t i = 0; i < p.figures.size(); ++i)
    out.push_back({p.figures[i].first, std::move(p.figures[i].second), p.captions[i]});
  return out;
}

Result<HilReportFiles> WriteHilReport(const HilReportInput& in, const std::string& dir,
                                      ExistingOutput existing,
                                      const report::FigureRenderer& renderer) {
  if (in.session == nullptr) return InvalidArgumentError("no HIL session to report");
  const HilSession& s = *in.session;
  HilReportFiles files;
  files.page = "report.html";
  const std::string page_path = (std::filesystem::path(dir) / files.page).string();
  if (existing == ExistingOutput::kRefuse && std::filesystem::exists(page_path))
    return FailedPreconditionError(page_path + ": exists; pass --force to replace it");

  report::HtmlPage page("HIL power session");
  page.AddParagraph(FlightConditionLine(s));
  if (!s.flight.pass) page.AddNote(FlightConditionLine(s));

  // The result.
  {
    report::Table t;
    t.caption =
        "The session (docs/models.md §7): mean ± SD over the passed trials at the hover setpoint";
    t.header = {"quantity", "value", "unit"};
    t.rows.push_back(
        {"hover revolving rate (setpoint)", F(s.revolving_rate_rad_per_s, "{:g}"), "rad/s"});
    t.rows.push_back({"motor voltage (setpoint)", F(s.voltage_V, "{:g}"), "V"});
    t.rows.push_back(
        {"trials passed / failed", fmt::format("{} / {}", s.passed_trials, s.failed_trials), ""});
    t.rows.push_back({"power, mean ± SD over trials",
                      std::isfinite(s.power_sd_W)
                          ? fmt::format("{:.3f} ± {:.3f}", s.power_W, s.power_sd_W)
                          : F(s.power_W, "{:.3f}") + " (one trial: no SD)",
                      "W"});
    t.rows.push_back({"paper (18.8 rad/s, 2.53 V)", "4.39 ± 0.12", "W"});
    const FlightCondition& f = s.flight;
    t.rows.push_back({"vertical force F_z", F(f.vertical_force_N), "N"});
    t.rows.push_back({fmt::format("robot weight m g ({:g} kg), tolerance ±{:g} %", s.mass_kg,
                                  100 * f.force_tolerance_fraction),
                      fmt::format("{:.4f} ± {:.4f}", f.weight_N, f.force_tolerance_N), "N"});
    t.rows.push_back(
        {"net yaw torque τ_z (tolerance)",
         fmt::format("{} (±{:.4f})", F(f.yaw_torque_Nm, "{:.5f}"), f.yaw_torque_tolerance_Nm),
         "N·m"});
    t.rows.push_back({"flight condition", f.pass ? "PASS" : "FAIL", ""});
    if (in.truth) {
      double rate = s.revolving_rate_rad_per_s;
      for (const SweepPoint& p : s.sweep)
        if (p.hover) rate = p.rate_rad_per_s;
      t.rows.push_back({"model power at the rig's truth, v_s = Ω r_m",
                        F(Predict(*in.truth, s.voltage_V, rate), "{:.3f}"), "W"});
      if (in.truth->C_T)
        t.rows.push_back({"model vertical force C_T Ω²", F(*in.truth->C_T * rate * rate), "N"});
    }
    page.AddTable(t);
  }
  {
    report::Table t;
    t.caption = "Trials at the hover setpoint (power: mean ± SD of the 30 Hz u·i samples)";
    t.header = {"trial",     "run",          "step",    "Ω (rad/s)", "u (V)", "i (A)",
                "power (W)", "duration (s)", "F_z (N)", "τ_z (N·m)", "status"};
    for (size_t i = 0; i < s.trials.size(); ++i) {
      const Trial& tr = s.trials[i];
      t.rows.push_back(
          {fmt::format("{}", i + 1), tr.config, fmt::format("{}", tr.step),
           F(tr.rate_rad_per_s, "{:.3f}"), F(tr.voltage_V, "{:.4f}"), F(tr.current_A, "{:.4f}"),
           tr.power_W.ok() ? fmt::format("{:.4f} ± {:.4f}", tr.power_W.mean, tr.power_W.sd) : "—",
           F(tr.duration_s, "{:.2f}"), F(tr.vertical_force_N), F(tr.yaw_torque_Nm, "{:.5f}"),
           tr.ok ? "ok" : "FAILED: " + tr.failure});
    }
    page.AddTable(t);
  }
  if (s.sweep.size() > 1) {
    report::Table t;
    t.caption = "Every setpoint (passed trials)";
    t.header = {"Ω set (rad/s)", "Ω (rad/s)", "u set (V)", "trials",
                "power (W)",     "F_z (N)",   "τ_z (N·m)"};
    for (const SweepPoint& p : s.sweep) {
      t.rows.push_back({F(p.set_rate_rad_per_s, "{:g}"), F(p.rate_rad_per_s, "{:.3f}"),
                        F(p.set_voltage_V, "{:g}"),
                        fmt::format("{}{}", p.trials, p.hover ? " (hover)" : ""),
                        fmt::format("{:.4f} ± {:.4f}", p.power_W, p.power_sd_W),
                        F(p.vertical_force_N), F(p.yaw_torque_Nm, "{:.5f}")});
    }
    page.AddTable(t);
  }
  {
    report::Table t;
    t.caption = "Load-cell bias drift of each run (last REST − first REST, removed linearly)";
    t.header = {"run", "F_z drift (N)", "τ_z drift (N·m)", "rests"};
    for (const HilReportRun& r : in.runs) {
      if (r.windows == nullptr) continue;
      if (!r.windows->bias.drift_available()) {
        t.rows.push_back({r.title, "—", "—", fmt::format("{}", r.windows->bias.knots.size())});
        continue;
      }
      const reduction::Wrench d = r.windows->bias.Drift();
      t.rows.push_back({r.title, fmt::format("{:.5f}", d[reduction::kFz]),
                        fmt::format("{:.6f}", d[reduction::kTz]),
                        fmt::format("{}", r.windows->bias.knots.size())});
    }
    page.AddTable(t);
  }
  for (const std::string& n : s.notes) page.AddNote(n);

  Planned planned = PlanFigures(in);
  if (!renderer.available()) {
    files.warning = renderer.warning();
    page.AddNote(files.warning);
  } else {
    std::vector<Result<report::RenderedFigure>> rendered =
        renderer.RenderAll(planned.figures, dir, existing, 2);
    for (size_t i = 0; i < rendered.size(); ++i) {
      if (!rendered[i].ok()) return rendered[i].status();
      page.AddFigure(*rendered[i], planned.captions[i]);
      files.figures.push_back(rendered[i]->png);
    }
  }
  page.AddSources(in.sources);
  SAMARA_RETURN_IF_ERROR(report::WritePage(page, page_path, existing));
  return files;
}

}  // namespace samara::hil
