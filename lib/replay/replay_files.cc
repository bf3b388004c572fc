#include "lib/replay/replay_files.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <numbers>
#include <set>

#include "lib/common/csv_writer.h"
#include "lib/hil/hil_report.h"
#include "lib/hil/hil_session.h"
#include "lib/models/propeller.h"
#include "lib/models/revolving_wing.h"
#include "lib/report/fit_figures.h"
#include "lib/report/html_page.h"
#include "lib/report/time_series_figure.h"
#include "lib/replay/recorded_run.h"

namespace samara::replay {
namespace fs = std::filesystem;
namespace {

constexpr double kDegPerRad = 180.0 / std::numbers::pi;

// A number cell; a value that is not finite is an empty cell, never "nan".
void Num(CsvWriter& csv, double v) {
  if (std::isfinite(v)) {
    csv.Add(v);
  } else {
    csv.Add(std::string_view());
  }
}

std::string LogName(const ReplayResult& r, size_t log) {
  return log < r.logs.size() ? fs::path(r.logs[log].log).filename().string() : "";
}

void Common(CsvWriter& csv, const ReplayResult& r, size_t log, int step, bool complete,
            bool outlier) {
  csv.Add(LogName(r, log)).Add(step).Add(complete ? 1 : 0).Add(outlier ? 1 : 0);
}

// What each fit's page section shows: its residuals in measurement order.
struct ResidualSet {
  std::string stem, title, fitted_label, residual_label;
  std::vector<double> fitted, residuals;
  double sigma = 0.0;
};

std::string Sci(double v) { return std::isfinite(v) ? fmt::format("{:.4g}", v) : "—"; }

}  // namespace

std::string PointsFileName(const std::string& kind) {
  if (kind == "coeffs") return "coeffs.csv";
  return "points_" + kind + ".csv";
}

std::string WingPointsCsv(const ReplayResult& r) {
  CsvWriter csv({"config", "wing", "beta_deg", "omega", "thrust", "torque", "omega_sd", "thrust_sd",
                 "torque_sd", "n_ft", "log", "step", "complete", "outlier"});
  for (const WingRow& w : r.wing_points) {
    csv.Add(w.config).Add(w.wing);
    Num(csv, w.beta_deg);
    Num(csv, w.point.omega_rad_per_s.mean);
    Num(csv, w.point.thrust_N.mean);
    Num(csv, w.point.torque_Nm.mean);
    Num(csv, w.point.omega_rad_per_s.sd);
    Num(csv, w.point.thrust_N.sd);
    Num(csv, w.point.torque_Nm.sd);
    csv.Add(w.point.thrust_N.n);
    Common(csv, r, w.log, w.step, w.complete, w.point.outlier);
    csv.EndRow();
  }
  return csv.text();
}

std::string CoefficientsCsv(const ReplayResult& r) {
  CsvWriter csv({"config", "wing", "beta_deg", "C_T", "C_T_se", "C_Q", "C_Q_se", "n", "C_T_truth",
                 "C_Q_truth"});
  for (const CtcqResult& c : r.ctcq) {
    csv.Add(c.config).Add(c.wing);
    Num(csv, c.beta_deg);
    Num(csv, c.fit.C_T.value);
    Num(csv, c.fit.C_T.se);
    Num(csv, c.fit.C_Q.value);
    Num(csv, c.fit.C_Q.se);
    csv.Add(c.fit.n);
    Num(csv, c.C_T_truth.value_or(NAN));
    Num(csv, c.C_Q_truth.value_or(NAN));
    csv.EndRow();
  }
  return csv.text();
}

std::string TarePointsCsv(const ReplayResult& r) {
  CsvWriter csv({"config", "omega", "torque", "omega_sd", "torque_sd", "n_ft", "log", "step",
                 "complete", "outlier"});
  for (const TareRow& t : r.tare_points) {
    csv.Add(t.config);
    Num(csv, t.point.omega_rad_per_s.mean);
    Num(csv, t.point.torque_Nm.mean);
    Num(csv, t.point.omega_rad_per_s.sd);
    Num(csv, t.point.torque_Nm.sd);
    csv.Add(t.point.torque_Nm.n);
    Common(csv, r, t.log, t.step, t.complete, t.point.outlier);
    csv.EndRow();
  }
  return csv.text();
}

std::string MotorPointsCsv(const ReplayResult& r) {
  CsvWriter csv({"config", "load", "u_m", "current", "omega", "u_m_sd", "current_sd", "omega_sd",
                 "n_tach", "source", "log", "step", "complete", "outlier"});
  for (const MotorRow& m : r.motor_points) {
    csv.Add(m.config).Add(m.load);
    Num(csv, m.point.u_m_V.mean);
    Num(csv, m.point.current_A.mean);
    Num(csv, m.point.omega_rad_per_s.mean);
    Num(csv, m.point.u_m_V.sd);
    Num(csv, m.point.current_A.sd);
    Num(csv, m.point.omega_rad_per_s.sd);
    csv.Add(m.point.omega_rad_per_s.n);
    csv.Add(reduction::ElectricalSourceName(m.point.source));
    Common(csv, r, m.log, m.step, m.complete, m.point.outlier);
    csv.EndRow();
  }
  return csv.text();
}

std::string PropPointsCsv(const ReplayResult& r) {
  bool omega = !r.prop_points.empty();
  for (const PropRow& p : r.prop_points) omega = omega && p.point.omega_rad_per_s.ok();
  std::vector<std::string> head = {"config", "u_m", "v_s", "thrust"};
  if (omega) head.push_back("omega");
  head.insert(head.end(), {"turntable_omega", "cell_torque", "thrust_sd", "u_m_sd", "log", "step",
                           "complete", "outlier"});
  CsvWriter csv(head);
  for (const PropRow& p : r.prop_points) {
    csv.Add(p.config);
    Num(csv, p.point.u_m_V.mean);
    Num(csv, p.point.v_s_m_per_s);
    Num(csv, p.point.thrust_N.mean);
    if (omega) Num(csv, p.point.omega_rad_per_s.mean);
    Num(csv, p.point.turntable_rad_per_s.mean);
    Num(csv, p.point.torque_Nm.mean);
    Num(csv, p.point.thrust_N.sd);
    Num(csv, p.point.u_m_V.sd);
    Common(csv, r, p.log, p.step, p.complete, p.point.outlier);
    csv.EndRow();
  }
  return csv.text();
}

std::string EstimatesCsv(const ReplayResult& r) {
  CsvWriter csv({"parameter", "unit", "value", "se", "truth", "error_in_se"});
  for (const Compared& c : r.Comparisons()) {
    csv.Add(c.name).Add(c.unit);
    Num(csv, c.value);
    Num(csv, c.se);
    Num(csv, c.truth.value_or(NAN));
    Num(csv, c.error_in_se().value_or(NAN));
    csv.EndRow();
  }
  return csv.text();
}

namespace {

std::string GeometryCsv(const ReplayResult& r) {
  CsvWriter csv({"wing", "r", "chord"});
  for (const models::WingGeometry& g : r.wing->geometries) {
    for (size_t i = 0; i < g.r_m().size(); ++i) {
      csv.Add(g.name());
      csv.Add(g.r_m()[i]);
      csv.Add(g.chord_m()[i]);
      csv.EndRow();
    }
  }
  return csv.text();
}

struct Figures {
  std::vector<std::pair<std::string, report::Figure>> list;
  std::map<std::string, std::string> captions;
  void Add(std::string stem, report::Figure f, std::string caption) {
    if (!ValidateFigure(f).ok()) return;
    captions[stem] = std::move(caption);
    list.emplace_back(std::move(stem), std::move(f));
  }
};

// The wing figures (fig. 2C): C_T and C_Q against pitch per wing.
void WingFigures(const ReplayResult& r, Figures* figs) {
  if (r.ctcq.empty()) return;
  std::vector<std::string> wings;
  for (const CtcqResult& c : r.ctcq)
    if (std::find(wings.begin(), wings.end(), c.wing) == wings.end()) wings.push_back(c.wing);
  for (int which = 0; which < 2; ++which) {
    const bool thrust = which == 0;
    std::vector<report::MeasuredSeries> data;
    std::vector<report::ModelLine> lines;
    for (const std::string& wing : wings) {
      report::MeasuredSeries s{wing + " measured", {}, {}, {}};
      double lo = 90.0, hi = -90.0;
      for (const CtcqResult& c : r.ctcq) {
        if (c.wing != wing) continue;
        const sysid::Estimate& e = thrust ? c.fit.C_T : c.fit.C_Q;
        s.x.push_back(c.beta_deg);
        s.y.push_back(e.value);
        s.y_error.push_back(std::isfinite(e.se) ? e.se : 0.0);
        lo = std::min(lo, c.beta_deg);
        hi = std::max(hi, c.beta_deg);
      }
      data.push_back(std::move(s));
      if (!r.wing) continue;
      const models::WingGeometry* g = nullptr;
      for (const auto& geo : r.wing->geometries)
        if (geo.name() == wing) g = &geo;
      if (g == nullptr) continue;
      report::ModelLine line{wing + " model (fitted C_L, C_D)", {}, {}};
      const double from = std::max(0.0, lo - 5.0), to = std::min(60.0, hi + 5.0);
      for (int k = 0; k <= 24; ++k) {
        const double beta = from + (to - from) * k / 24.0;
        auto p = models::PredictWingCoefficients(*g, r.wing->fit.coefficients(), beta / kDegPerRad,
                                                 r.wing->fit.rho_kg_per_m3);
        if (!p.ok()) continue;
        line.x.push_back(beta);
        line.y.push_back(thrust ? p->C_T : p->C_Q);
      }
      lines.push_back(std::move(line));
    }
    figs->Add(thrust ? "wing_C_T_vs_pitch" : "wing_C_Q_vs_pitch",
              report::DataAndModelFigure(thrust ? "Thrust coefficient against pitch (fig. 2C)"
                                                : "Torque coefficient against pitch (fig. 2C)",
                                         report::Axis("pitch beta (deg)"),
                                         report::Axis(thrust ? "C_T (N s^2)" : "C_Q (N m s^2)"),
                                         data, lines),
              thrust ? "C_T per configuration (± SE) and the blade-element model with the "
                       "identified lift/drag coefficients, per wing"
                     : "C_Q per configuration (± SE) and the model, per wing");
  }
}

void PropFigures(const ReplayResult& r, Figures* figs) {
  if (!r.prop) return;
  const PropResult& p = *r.prop;
  // Static thrust (v_s = 0) against voltage (or ω without the motor).
  report::MeasuredSeries stat{"v_s = 0 measured", {}, {}, {}};
  std::map<std::string, report::MeasuredSeries> streams;
  std::map<std::string, double> stream_u;
  std::map<std::string, int> stream_n;
  for (const PropRow& row : r.prop_points) {
    const double x = p.motor_driven ? row.point.u_m_V.mean : row.point.omega_rad_per_s.mean;
    if (row.point.v_s_m_per_s == 0.0) {
      stat.x.push_back(x);
      stat.y.push_back(row.point.thrust_N.mean);
      stat.y_error.push_back(row.point.thrust_N.se());
    } else {
      auto& s = streams[row.config];
      s.label = row.config + " measured";
      s.x.push_back(row.point.v_s_m_per_s);
      s.y.push_back(row.point.thrust_N.mean);
      s.y_error.push_back(row.point.thrust_N.se());
      stream_u[row.config] += row.point.u_m_V.mean;
      stream_n[row.config] += 1;
    }
  }
  std::vector<report::ModelLine> stat_line;
  if (!stat.x.empty()) {
    const auto [lo_it, hi_it] = std::minmax_element(stat.x.begin(), stat.x.end());
    report::ModelLine line{"model", {}, {}};
    for (int k = 0; k <= 40; ++k) {
      const double x = *lo_it * 0.8 + (*hi_it * 1.05 - *lo_it * 0.8) * k / 40.0;
      double t = NAN;
      if (p.motor_driven) {
        auto s = models::SolveMotorPropeller(p.with_motor->motor, p.with_motor->coefficients(),
                                             p.spec, x, 0.0);
        if (s.ok()) t = s->thrust_N;
      } else {
        const models::PropellerCoefficients<double> c{p.alone->c1.value, p.alone->c2.value, 0.0,
                                                      0.0};
        t = models::PropellerThrustN(c, x, 0.0, p.spec);
      }
      if (std::isfinite(t) && x > 0.0) {
        line.x.push_back(x);
        line.y.push_back(t);
      }
    }
    stat_line.push_back(std::move(line));
    figs->Add(
        "prop_thrust_vs_voltage",
        report::DataAndModelFigure(p.motor_driven ? "Static thrust against supply voltage (fig. 2E)"
                                                  : "Static thrust against rotor speed",
                                   report::Axis(p.motor_driven ? "u_m (V)" : "omega (rad/s)"),
                                   report::Axis("thrust per propeller (N)"), {stat}, stat_line),
        "one propeller's thrust at v_s = 0 (± SE of the window mean) and the identified "
        "model");
  }
  if (!streams.empty()) {
    std::vector<report::MeasuredSeries> data;
    std::vector<report::ModelLine> lines;
    for (auto& [config, s] : streams) {
      const double u = stream_u[config] / stream_n[config];
      const double vmax = *std::max_element(s.x.begin(), s.x.end());
      report::ModelLine line{fmt::format("{} model at {:.2f} V", config, u), {}, {}};
      if (p.motor_driven) {
        for (int k = 0; k <= 40; ++k) {
          const double v = vmax * 1.05 * k / 40.0;
          auto st = models::SolveMotorPropeller(p.with_motor->motor, p.with_motor->coefficients(),
                                                p.spec, u, v);
          if (!st.ok()) continue;
          line.x.push_back(v);
          line.y.push_back(st->thrust_N);
        }
      } else {
        // Without the motor the model needs ω: at each point's measured ω.
        const models::PropellerCoefficients<double> c{p.alone->c1.value, p.alone->c2.value, 0.0,
                                                      0.0};
        std::vector<std::pair<double, double>> pts;
        for (const PropRow& row : r.prop_points) {
          if (row.config != config || row.point.v_s_m_per_s == 0.0) continue;
          pts.emplace_back(row.point.v_s_m_per_s,
                           models::PropellerThrustN(c, row.point.omega_rad_per_s.mean,
                                                    row.point.v_s_m_per_s, p.spec));
        }
        std::sort(pts.begin(), pts.end());
        line.label = config + " model at the measured omega";
        for (auto [v, t] : pts) {
          line.x.push_back(v);
          line.y.push_back(t);
        }
      }
      data.push_back(s);
      lines.push_back(std::move(line));
    }
    figs->Add("prop_thrust_vs_free_stream",
              report::DataAndModelFigure("Thrust against free-stream speed (fig. 2F)",
                                         report::Axis("free stream v_s = Omega r_m (m/s)"),
                                         report::Axis("thrust per propeller (N)"), data, lines),
              "one propeller's thrust against the free stream made by the turntable, at each "
              "sweep's voltage, with the identified model");
  }
}

void TareFigures(const ReplayResult& r, Figures* figs) {
  if (!r.tare) return;
  report::MeasuredSeries s{"measured", {}, {}, {}};
  double hi = 0.0;
  for (const TareRow& t : r.tare_points) {
    s.x.push_back(t.point.omega_rad_per_s.mean);
    s.y.push_back(t.point.torque_Nm.mean);
    s.y_error.push_back(t.point.torque_Nm.se());
    hi = std::max(hi, t.point.omega_rad_per_s.mean);
  }
  report::ModelLine line{"-k_d Omega^2", {}, {}};
  for (int k = 0; k <= 30; ++k) {
    const double w = hi * 1.05 * k / 30.0;
    line.x.push_back(w);
    line.y.push_back(-r.tare->k_d.value * w * w);
  }
  figs->Add("tare_torque_vs_rate",
            report::DataAndModelFigure("Platform drag (tare)", report::Axis("Omega (rad/s)"),
                                       report::Axis("cell torque tau_z (N m)"), {s}, {line}),
            "the cell's vertical torque with the propellers not driven, and -k_d Omega^2");
}

void MotorFigures(const ReplayResult& r, Figures* figs) {
  if (!r.motor) return;
  std::vector<double> predicted, measured;
  for (size_t i = 0; i < r.motor_points.size(); ++i) {
    const double w = r.motor_points[i].point.omega_rad_per_s.mean;
    const double res = i < r.motor->omega.residuals.size() ? r.motor->omega.residuals[i] : NAN;
    predicted.push_back(w - res);
    measured.push_back(w);
  }
  figs->Add("motor_omega_measured_vs_predicted",
            report::MeasuredVsPredictedFigure("Motor speed: measured against predicted",
                                              "omega (rad/s)", predicted, measured),
            "tachometer speed against omega = (u_m - R_m i) / k_m with the identified constants");
}

std::vector<ResidualSet> Residuals(const ReplayResult& r) {
  std::vector<ResidualSet> out;
  if (!r.ctcq.empty()) {
    ResidualSet t{"ctcq_thrust", "C_T fits: thrust residuals", "thrust (N)", "(N)", {}, {}, 0.0};
    ResidualSet q{
        "ctcq_torque", "C_Q fits: torque residuals", "torque (N m)", "(N m)", {}, {}, 0.0};
    double sst = 0.0, ssq = 0.0;
    for (const CtcqResult& c : r.ctcq) {
      for (size_t k = 0; k < c.rows.size(); ++k) {
        const auto& p = r.wing_points[c.rows[k]].point;
        const double w2 = p.omega_rad_per_s.mean * p.omega_rad_per_s.mean;
        t.fitted.push_back(c.fit.C_T.value * w2);
        q.fitted.push_back(c.fit.C_Q.value * w2);
        t.residuals.push_back(c.fit.thrust.residuals.at(k));
        q.residuals.push_back(c.fit.torque.residuals.at(k));
      }
      sst += c.fit.thrust.sd * c.fit.thrust.sd;
      ssq += c.fit.torque.sd * c.fit.torque.sd;
    }
    t.sigma = std::sqrt(sst / r.ctcq.size());
    q.sigma = std::sqrt(ssq / r.ctcq.size());
    out.push_back(std::move(t));
    out.push_back(std::move(q));
  }
  if (r.wing) {
    ResidualSet t{"wing_C_T", "Lift/drag fit: C_T residuals", "C_T (N s^2)", "(N s^2)", {}, {}, 0};
    ResidualSet q{"wing_C_Q", "Lift/drag fit: C_Q residuals", "C_Q (N m s^2)", "(N m s^2)", {}, {},
                  0};
    for (const auto& c : r.wing->fit.configs) {
      t.fitted.push_back(c.C_T_pred);
      t.residuals.push_back(c.C_T_residual);
      q.fitted.push_back(c.C_Q_pred);
      q.residuals.push_back(c.C_Q_residual);
    }
    auto sd = [](const std::vector<double>& e, int p) {
      double ss = 0.0;
      for (double v : e) ss += v * v;
      const int dof = static_cast<int>(e.size()) - p;
      return dof > 0 ? std::sqrt(ss / dof) : 0.0;
    };
    // Eq. 21 fits both series with 4 parameters: two each.
    t.sigma = sd(t.residuals, 2);
    q.sigma = sd(q.residuals, 2);
    out.push_back(std::move(t));
    out.push_back(std::move(q));
  }
  if (r.tare) {
    ResidualSet s{"tare",           "Tare fit: torque residuals", "torque (N m)", "(N m)", {}, {},
                  r.tare->torque.sd};
    for (size_t i = 0; i < r.tare_points.size() && i < r.tare->torque.residuals.size(); ++i) {
      const double w = r.tare_points[i].point.omega_rad_per_s.mean;
      s.fitted.push_back(-r.tare->k_d.value * w * w);
      s.residuals.push_back(r.tare->torque.residuals[i]);
    }
    out.push_back(std::move(s));
  }
  if (r.motor) {
    ResidualSet s{
        "motor",          "Motor fit: omega residuals", "omega (rad/s)", "(rad/s)", {}, {},
        r.motor->omega.sd};
    for (size_t i = 0; i < r.motor_points.size() && i < r.motor->omega.residuals.size(); ++i) {
      const double res = r.motor->omega.residuals[i];
      s.fitted.push_back(r.motor_points[i].point.omega_rad_per_s.mean - res);
      s.residuals.push_back(res);
    }
    out.push_back(std::move(s));
  }
  if (r.prop) {
    const sysid::ResidualSummary& th =
        r.prop->with_motor ? r.prop->with_motor->thrust : r.prop->alone->thrust;
    ResidualSet s{"prop_thrust", "Propeller fit: thrust residuals", "thrust (N)", "(N)", {}, {},
                  th.sd};
    for (size_t i = 0; i < r.prop_points.size() && i < th.residuals.size(); ++i) {
      s.fitted.push_back(r.prop_points[i].point.thrust_N.mean - th.residuals[i]);
      s.residuals.push_back(th.residuals[i]);
    }
    out.push_back(std::move(s));
    if (r.prop->with_motor && r.prop->with_motor->omega) {
      const sysid::ResidualSummary& om = *r.prop->with_motor->omega;
      ResidualSet o{
          "prop_omega", "Propeller fit: omega residuals", "omega (rad/s)", "(rad/s)", {}, {},
          om.sd};
      for (size_t i = 0; i < r.prop_points.size() && i < om.residuals.size(); ++i) {
        o.fitted.push_back(r.prop_points[i].point.omega_rad_per_s.mean - om.residuals[i]);
        o.residuals.push_back(om.residuals[i]);
      }
      out.push_back(std::move(o));
    }
  }
  return out;
}

// Each kind's first log, read again for its first run's time series
// (speed, force, torque, power, phases shaded): what the rig did, beside
// the points it gave. Only the first of each kind, so a 29-configuration
// campaign adds one read of one log, not 29.
void TimeSeriesFigures(const ReplayResult& r, Figures* figs) {
  std::set<std::string> done;
  for (const LogSummary& l : r.logs) {
    if (l.kind.empty() || !l.error.empty() || !done.insert(l.kind).second) continue;
    Result<RecordedLog> log = ReadRecordedLog(l.log);
    if (!log.ok() || log->runs.empty()) continue;
    const RecordedRun& run = log->runs.front();
    const std::string name = std::filesystem::path(l.log).filename().string();
    const std::string title =
        run.config.empty() ? name : fmt::format("{} ({})", run.config, name);
    std::string prefix = "series_" + l.kind;
    std::replace(prefix.begin(), prefix.end(), '+', '_');
    for (auto& [stem, fig] : report::RunTimeSeriesFigures(run.series, prefix, title))
      figs->Add(stem, std::move(fig),
                title + ": as recorded, phases shaded (REST grey, SETTLE amber, MEASURE green, "
                        "numbered).");
  }
}

struct Planned {
  std::vector<std::pair<std::string, std::string>> csvs;  // name, text
  Figures figures;
  std::vector<ResidualSet> residuals;
  std::vector<report::Whiteness> whiteness;
};

Planned Plan(const ReplayResult& r, const ReplayFilesOptions& o) {
  Planned p;
  if (!r.wing_points.empty()) p.csvs.emplace_back(PointsFileName("wing"), WingPointsCsv(r));
  if (!r.ctcq.empty()) p.csvs.emplace_back(PointsFileName("coeffs"), CoefficientsCsv(r));
  if (r.wing) p.csvs.emplace_back("geometry.csv", GeometryCsv(r));
  if (!r.tare_points.empty()) p.csvs.emplace_back(PointsFileName("tare"), TarePointsCsv(r));
  if (!r.motor_points.empty()) p.csvs.emplace_back(PointsFileName("motor"), MotorPointsCsv(r));
  if (!r.prop_points.empty()) p.csvs.emplace_back(PointsFileName("prop"), PropPointsCsv(r));
  p.csvs.emplace_back("estimates.csv", EstimatesCsv(r));
  p.residuals = Residuals(r);
  for (const ResidualSet& s : p.residuals)
    p.whiteness.push_back(report::TestWhiteness(s.residuals));
  if (o.figures) {
    WingFigures(r, &p.figures);
    TareFigures(r, &p.figures);
    MotorFigures(r, &p.figures);
    PropFigures(r, &p.figures);
    TimeSeriesFigures(r, &p.figures);
    if (r.hil) {
      // The HIL session's own figures (as `samara hil` draws them), without
      // the runs' time series.
      const hil::HilReportInput in{&r.hil->hil.session, {}, {}, r.hil->hil.truth};
      for (hil::HilFigure& f : hil::HilReportFigures(in, false))
        p.figures.Add(f.stem, std::move(f.figure), f.caption);
    }
    for (size_t i = 0; i < p.residuals.size(); ++i) {
      const ResidualSet& s = p.residuals[i];
      p.figures.Add("residuals_" + s.stem,
                    report::ResidualsFigure(s.title, s.fitted_label, s.residual_label, s.fitted,
                                            s.residuals, s.sigma),
                    s.title + " against the fitted values, with ±3σ (σ the residual SD)");
      p.figures.Add("acf_" + s.stem,
                    report::AutocorrelationFigure(s.title + ": autocorrelation", p.whiteness[i]),
                    s.title +
                        ", autocorrelation in measurement order with the 99 % bounds of "
                        "white noise: " +
                        p.whiteness[i].verdict);
    }
  }
  return p;
}

report::Table ComparisonTable(const ReplayResult& r) {
  report::Table t;
  t.caption = "Identified parameters, with their standard errors, beside the simulated rig's truth";
  t.header = {"parameter", "estimate ± SE", "truth", "(estimate − truth)/SE", "unit"};
  for (const Compared& c : r.Comparisons()) {
    const auto e = c.error_in_se();
    t.rows.push_back({c.name,
                      std::isfinite(c.se) ? report::FormatEstimate(c.value, c.se) : Sci(c.value),
                      c.truth ? Sci(*c.truth) : "—", e ? fmt::format("{:+.2f}", *e) : "—", c.unit});
  }
  return t;
}

std::string RenderPage(const ReplayResult& r, const ReplayFilesOptions& o, const Planned& p,
                       const std::map<std::string, report::RenderedFigure>& rendered,
                       const std::vector<std::string>& warnings) {
  report::HtmlPage page(o.title);
  page.AddSources(o.sources);
  for (const NotIdentified& n : r.not_identified)
    page.AddNote(fmt::format("NOT IDENTIFIED: {}: {}", n.fit, n.reason));
  page.AddHeading("Estimates");
  page.AddTable(ComparisonTable(r));
  page.AddParagraph(fmt::format("Air density rho = {} kg/m³ ({}).", r.rho_kg_per_m3, r.rho_source));
  if (r.prop) {
    page.AddParagraph(fmt::format(
        "Propeller: r_p = {} m ({}); {}; k_d = {} N·m·s² ({}). Coefficients in the dimensionally "
        "consistent form of docs/models.md §5 (r_p not absorbed into c1).",
        r.prop->spec.radius_m, r.prop->spec_source,
        r.prop->motor_driven ? "motor-driven fit with " + r.prop->motor_source
                             : "fit from the measured omega alone (no motor fit in this replay)",
        Sci(r.prop->k_d), r.prop->k_d_source.empty() ? "—" : r.prop->k_d_source));
  }
  if (r.hil) {
    const hil::HilSession& h = r.hil->hil.session;
    page.AddHeading("HIL power session");
    page.AddParagraph(hil::FlightConditionLine(h));
    report::Table t;
    t.caption = "HIL trials at the hover setpoint (power: mean ± SD of the u·i samples)";
    t.header = {"trial",        "run",     "power (W)", "u (V)", "i (A)",
                "duration (s)", "F_z (N)", "τ_z (N·m)", "status"};
    for (size_t i = 0; i < h.trials.size(); ++i) {
      const hil::Trial& x = h.trials[i];
      auto num = [](const reduction::MeanAndSd& m, const char* f) {
        return m.ok() ? fmt::format(fmt::runtime(f), m.mean) : std::string("—");
      };
      t.rows.push_back(
          {std::to_string(i + 1), x.config,
           x.power_W.ok() ? fmt::format("{:.4f} ± {:.4f}", x.power_W.mean, x.power_W.sd) : "—",
           num(x.voltage_V, "{:.4f}"), num(x.current_A, "{:.4f}"),
           fmt::format("{:.2f}", x.duration_s), num(x.vertical_force_N, "{:.4f}"),
           num(x.yaw_torque_Nm, "{:.5f}"), x.ok ? "ok" : "FAILED: " + x.failure});
    }
    page.AddTable(t);
  }
  page.AddHeading("Logs");
  report::Table logs;
  logs.caption = "Every log replayed: events read, messages lost, operating points";
  logs.header = {"log", "kind", "config", "messages", "lost", "points", "windows complete/all"};
  for (const LogSummary& s : r.logs) {
    logs.rows.push_back({s.log, s.kind, s.config, std::to_string(s.messages),
                         std::to_string(s.lost), std::to_string(s.points),
                         fmt::format("{}/{}", s.complete, s.windows)});
  }
  page.AddTable(logs);
  for (const std::string& n : r.notes) page.AddNote(n);
  for (const std::string& w : warnings) page.AddNote(w);
  page.AddHeading("Data and models");
  for (const auto& [stem, fig] : p.figures.list) {
    if (stem.rfind("residuals_", 0) == 0 || stem.rfind("acf_", 0) == 0) continue;
    auto it = rendered.find(stem);
    if (it != rendered.end()) page.AddFigure(it->second, p.figures.captions.at(stem));
  }
  page.AddHeading("Residuals");
  for (size_t i = 0; i < p.residuals.size(); ++i) {
    const ResidualSet& s = p.residuals[i];
    page.AddParagraph(fmt::format("{} ({} points, residual SD {} {}): {}", s.title,
                                  s.residuals.size(), Sci(s.sigma), s.residual_label,
                                  p.whiteness[i].verdict));
    for (const std::string& stem : {"residuals_" + s.stem, "acf_" + s.stem}) {
      auto it = rendered.find(stem);
      if (it != rendered.end()) page.AddFigure(it->second, p.figures.captions.at(stem));
    }
  }
  return page.Render();
}

}  // namespace

std::string ReplaySummaryText(const ReplayResult& r) {
  std::string s;
  uint64_t messages = 0, lost = 0;
  size_t points = 0, used = 0;
  for (const LogSummary& l : r.logs) {
    messages += l.messages;
    lost += l.lost;
    points += l.points;
    used += l.error.empty() ? 1 : 0;
  }
  s += fmt::format("replayed {} of {} logs: {} messages, {} lost, {} points\n", used, r.logs.size(),
                   messages, lost, points);
  if (r.logs.size() <= 12) {
    for (const LogSummary& l : r.logs) {
      s += fmt::format("  {}: {} {}, {} messages, {} lost, {} points{}\n", l.log, l.kind, l.config,
                       l.messages, l.lost, l.points, l.error.empty() ? "" : " — NOT USED");
    }
  }
  if (r.hil) {
    s += hil::TrialLines(r.hil->hil.session);
    s += hil::FlightConditionLine(r.hil->hil.session) + "\n";
  }
  const std::vector<Compared> all = r.Comparisons();
  if (!all.empty()) {
    size_t width = 9;
    for (const Compared& c : all) width = std::max(width, c.name.size());
    s += fmt::format("  {:<{}}  {:>12}  {:>10}  {:>12}  {:>8}  {}\n", "parameter", width,
                     "estimate", "SE", "truth", "err/SE", "unit");
    for (const Compared& c : all) {
      const auto e = c.error_in_se();
      s += fmt::format("  {:<{}}  {:>12}  {:>10}  {:>12}  {:>8}  {}\n", c.name, width, Sci(c.value),
                       Sci(c.se), c.truth ? Sci(*c.truth) : "-",
                       e ? fmt::format("{:+.2f}", *e) : "-", c.unit);
    }
  }
  for (const std::string& n : r.notes) s += "  note: " + n + "\n";
  for (const NotIdentified& n : r.not_identified)
    s += fmt::format("  NOT IDENTIFIED: {}: {}\n", n.fit, n.reason);
  return s;
}

std::vector<std::string> ReplayFileNames(const ReplayResult& r, const ReplayFilesOptions& o) {
  const Planned p = Plan(r, o);
  std::vector<std::string> names;
  for (const auto& [name, text] : p.csvs) names.push_back(name);
  for (const auto& [stem, fig] : p.figures.list) {
    const report::RenderedFigure f = report::FigureRenderer::FilesFor(stem);
    names.insert(names.end(), {f.png, f.svg, f.data, f.script});
  }
  names.push_back(kReportFile);
  return names;
}

Result<ReplayFiles> WriteReplayFiles(const ReplayResult& r, const std::string& dir,
                                     const ReplayFilesOptions& o) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (!fs::is_directory(dir, ec)) return InvalidArgumentError(dir + ": cannot create the folder");
  const Planned p = Plan(r, o);
  if (o.existing == ExistingOutput::kRefuse) {
    for (const std::string& name : ReplayFileNames(r, o)) {
      const std::string path = (fs::path(dir) / name).string();
      if (NameExists(path)) return ExistsError(path);
    }
  }
  ReplayFiles out;
  for (const auto& [name, text] : p.csvs) {
    SAMARA_RETURN_IF_ERROR(WriteOutputFile((fs::path(dir) / name).string(), text, o.existing));
    out.written.push_back(name);
  }
  std::map<std::string, report::RenderedFigure> rendered;
  if (o.figures && !p.figures.list.empty()) {
    report::FigureRenderer renderer;
    if (!renderer.available()) {
      out.warnings.push_back(renderer.warning());
    } else {
      auto results = renderer.RenderAll(p.figures.list, dir, o.existing, std::max(1, o.jobs));
      for (size_t i = 0; i < results.size(); ++i) {
        if (results[i].ok()) {
          rendered[p.figures.list[i].first] = *results[i];
          const auto& f = *results[i];
          out.written.insert(out.written.end(), {f.png, f.svg, f.data, f.script});
        } else {
          out.warnings.push_back("figure " + p.figures.list[i].first +
                                 " skipped: " + results[i].status().message());
        }
      }
    }
  }
  const std::string html = RenderPage(r, o, p, rendered, out.warnings);
  SAMARA_RETURN_IF_ERROR(WriteOutputFile((fs::path(dir) / kReportFile).string(), html, o.existing));
  out.written.push_back(kReportFile);
  return out;
}

}  // namespace samara::replay
