#include "lib/design/design_report.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>

#include "lib/design/chord_polynomial.h"
#include "lib/report/html_page.h"

namespace samara::design {
namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;
using report::Figure;
using report::Series;
using report::SeriesStyle;

constexpr const char* kOurs = "#1f77b4";
constexpr const char* kPaper = "#d62728";
constexpr const char* kOther = "#7f7f7f";

Figure Planform(const DesignSettings& s, const DesignRun& run) {
  const VehicleDesign& d = run.point.design;
  Figure f;
  f.title =
      fmt::format("Planform of one wing: {} (leading edge on the spar, y = 0)", run.design_name);
  f.x = {"r: distance from the rotation axis (m)"};
  f.x.min = 0.0;
  f.x.max = std::max(0.31, d.r_tip_m + 0.01);
  f.y = {"chordwise position (m)"};
  f.height_px = 420;
  Series outline{"wing outline"};
  outline.color = kOurs;
  outline.x = {d.r_root_m, d.r_tip_m};
  outline.y = {0.0, 0.0};
  for (int k = 200; k >= 0; --k) {
    const double r = d.r_root_m + (d.r_tip_m - d.r_root_m) * k / 200.0;
    outline.x.push_back(r);
    outline.y.push_back(-std::max(0.0, EvaluatePolynomial(d.gamma, r)));
  }
  outline.x.push_back(d.r_root_m);
  outline.y.push_back(0.0);
  f.series.push_back(outline);
  Series cap{"chord limit (r_tip - r_root)/3",
             {d.r_root_m, d.r_tip_m},
             {-s.limits.max_chord_per_span * (d.r_tip_m - d.r_root_m),
              -s.limits.max_chord_per_span * (d.r_tip_m - d.r_root_m)}};
  cap.dashed = true;
  cap.color = kOther;
  cap.line_width = 1.0;
  f.series.push_back(cap);
  Series motor{fmt::format("motor at r_m = {:.3f} m", d.r_m), {d.r_m}, {0.0}};
  motor.style = SeriesStyle::kPoints;
  motor.color = kOurs;
  f.series.push_back(motor);
  if (s.paper.r_m) {
    Series pm{fmt::format("paper: motor at {:.3f} m", *s.paper.r_m), {*s.paper.r_m}, {0.004}};
    pm.style = SeriesStyle::kPoints;
    pm.color = kPaper;
    f.series.push_back(pm);
  }
  if (s.paper.r_tip) {
    Series pt{fmt::format("paper: r_tip {:.3f} m", *s.paper.r_tip),
              {*s.paper.r_tip, *s.paper.r_tip},
              {0.0, -s.limits.max_chord_per_span * (d.r_tip_m - d.r_root_m)}};
    pt.dashed = true;
    pt.color = kPaper;
    pt.line_width = 1.0;
    f.series.push_back(pt);
  }
  f.legend = "below";
  return f;
}

Figure Alpha(const DesignSettings& s, const DesignRun& run) {
  Figure f;
  f.title = fmt::format("Angle of attack along the span at hover (Omega = {:.2f} rad/s)",
                        run.point.hover.omega_rad_per_s);
  f.x = {"r (m)"};
  f.y = {"alpha (deg)"};
  Series a{"alpha(r), model"};
  a.color = kOurs;
  for (const SpanStation& st : run.profile) {
    a.x.push_back(st.r_m);
    a.y.push_back(st.loaded ? st.alpha_rad * kDeg : std::nan(""));
  }
  f.series.push_back(a);
  if (s.paper.alpha_deg) {
    const VehicleDesign& d = run.point.design;
    Series p{fmt::format("paper: alpha about {:.0f} deg", *s.paper.alpha_deg),
             {d.r_root_m, d.r_tip_m},
             {*s.paper.alpha_deg, *s.paper.alpha_deg}};
    p.dashed = true;
    p.color = kPaper;
    f.series.push_back(p);
  }
  f.legend = "bottom right";
  return f;
}

Figure Lift(const DesignRun& run) {
  Figure f;
  f.title = "Sectional lift of one wing at hover (fig. S5)";
  f.x = {"r (m)"};
  f.y = {"lift per unit span (N/m)"};
  Series l{"dT/dr, one wing"};
  l.color = kOurs;
  for (const SpanStation& st : run.profile) {
    l.x.push_back(st.r_m);
    l.y.push_back(st.lift_N_per_m);
  }
  f.series.push_back(l);
  f.legend = "top left";
  return f;
}

Figure Voltage(const DesignSettings& s, const DesignRun& run) {
  Figure f;
  f.title = "Least hover power of a design made for each motor voltage";
  f.x = {"u_m (V)"};
  f.y = {"electrical hover power P_i (W)"};
  Series sweep{"optimum at fixed u_m (SLSQP)"};
  sweep.style = SeriesStyle::kLinesPoints;
  sweep.color = kOurs;
  for (const VoltagePoint& v : run.sweep) {
    sweep.x.push_back(v.u_m_V);
    sweep.y.push_back(v.feasible ? v.power_W : std::nan(""));
  }
  if (!sweep.x.empty()) f.series.push_back(sweep);
  Series opt{fmt::format("this optimum: {:.3f} W at {:.3f} V", run.point.hover.propulsion.power_W,
                         run.point.hover.propulsion.u_m_V),
             {run.point.hover.propulsion.u_m_V},
             {run.point.hover.propulsion.power_W}};
  opt.style = SeriesStyle::kPoints;
  opt.color = "#000000";
  f.series.push_back(opt);
  if (run.optimum && run.optimum->reference.best) {
    const DesignPoint& nm = *run.optimum->reference.best;
    Series n{fmt::format("Nelder-Mead reference: {:.3f} W", nm.hover.propulsion.power_W),
             {nm.hover.propulsion.u_m_V},
             {nm.hover.propulsion.power_W}};
    n.style = SeriesStyle::kPoints;
    n.color = kOther;
    f.series.push_back(n);
  }
  if (s.paper.u_m_V && s.paper.power_W) {
    Series p{fmt::format("paper: {:.2f} W at {:.2f} V", *s.paper.power_W, *s.paper.u_m_V),
             {*s.paper.u_m_V},
             {*s.paper.power_W}};
    p.style = SeriesStyle::kPoints;
    p.color = kPaper;
    f.series.push_back(p);
  }
  f.legend = "top left";
  return f;
}

Figure Scans(const DesignRun& run) {
  Figure f;
  f.title = "Hover power near the design, one variable at a time (dashed: violates a constraint)";
  f.x = {"change of the variable (%)"};
  f.y = {"P_i (W)"};
  const char* colors[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd"};
  int k = 0;
  for (const DesignScan& scan : run.sensitivity.scans) {
    Series feasible{scan.name}, all{scan.name + " (infeasible too)"};
    feasible.color = all.color = colors[k++ % 5];
    all.dashed = true;
    all.line_width = 1.0;
    bool any_infeasible = false;
    for (std::size_t i = 0; i < scan.change_percent.size(); ++i) {
      feasible.x.push_back(scan.change_percent[i]);
      feasible.y.push_back(scan.feasible[i] ? scan.power_W[i] : std::nan(""));
      all.x.push_back(scan.change_percent[i]);
      all.y.push_back(scan.power_W[i]);
      any_infeasible |= !scan.feasible[i];
    }
    f.series.push_back(feasible);
    if (any_infeasible) f.series.push_back(all);
  }
  f.legend = "below";
  f.height_px = 600;
  return f;
}

Figure Stability(const StabilityResult& sr) {
  Figure f;
  f.title = sr.shift.battery_kg > 0.0
                ? "Eq. 13 margins against l_cp (I_d follows the battery's position)"
                : "Eq. 13 margins against l_cp (I_d fixed)";
  f.x = {"l_cp: centre of mass below the centre of pressure (m)"};
  f.y = {"margin l_cp - bound (m)"};
  Series m1{"condition (1)", sr.scan.l_cp_m, sr.scan.margin_1_m};
  m1.color = kOurs;
  Series m2{"condition (2)", sr.scan.l_cp_m, sr.scan.margin_2_m};
  m2.color = "#ff7f0e";
  f.series = {m1, m2};
  Series rm{"reduced model Eq. 12 (its roots; README)", sr.scan.l_cp_m, sr.scan.reduced_margin_m};
  rm.color = kOther;
  rm.dashed = true;
  f.series.push_back(rm);
  Series zero{"zero", {sr.scan.l_cp_m.front(), sr.scan.l_cp_m.back()}, {0.0, 0.0}};
  zero.color = "#000000";
  zero.line_width = 1.0;
  f.series.push_back(zero);
  const StabilityMargins& m = sr.margins;
  Series at{fmt::format("set l_cp = {:.3f} m", sr.inputs.l_cp_m),
            {sr.inputs.l_cp_m, sr.inputs.l_cp_m},
            {m.margin_1_m, m.margin_2_m}};
  at.style = SeriesStyle::kPoints;
  at.color = kPaper;
  f.series.push_back(at);
  for (const StableBand& b : sr.scan.bands) {
    if (b.upper_m > b.lower_m) f.spans.push_back({b.lower_m, b.upper_m, "stable"});
  }
  f.legend = "bottom right";
  return f;
}

std::string Num(double v, int digits = 4) { return fmt::format("{:.{}g}", v, digits); }

constexpr const char* kFigureStems[] = {
    "planform", "alpha", "lift", "power_vs_voltage", "power_near_design", "stability_margins"};

}  // namespace

std::vector<std::string> DesignReportTargets(const std::string& dir) {
  std::vector<std::string> targets = {(std::filesystem::path(dir) / "report.html").string()};
  for (const char* stem : kFigureStems) {
    const report::RenderedFigure f = report::FigureRenderer::FilesFor(stem);
    for (const std::string& name : {f.png, f.svg, f.data, f.script}) {
      targets.push_back((std::filesystem::path(dir) / name).string());
    }
  }
  return targets;
}

Status CheckDesignReportTargets(const std::string& dir, ExistingOutput existing,
                                const std::vector<FileIdentity>& inputs) {
  for (const std::string& t : DesignReportTargets(dir)) {
    const std::optional<FileIdentity> id = IdentifyFile(t);
    if (id && std::find(inputs.begin(), inputs.end(), *id) != inputs.end()) {
      return InvalidArgumentError(
          fmt::format("{}: is an input of this command; refusing to write the report over it", t));
    }
    if (existing == ExistingOutput::kRefuse && NameExists(t)) return ExistsError(t);
  }
  return Status::Ok();
}

Result<DesignReportFiles> WriteDesignReport(const DesignSettings& s, const DesignRun& run,
                                            const std::string& dir, ExistingOutput existing,
                                            const std::vector<FileIdentity>& inputs,
                                            const report::FigureRenderer& renderer) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec)
    return InvalidArgumentError(fmt::format("{}: cannot create the folder: {}", dir, ec.message()));
  const std::string page_path = (std::filesystem::path(dir) / "report.html").string();
  DesignReportFiles files;
  files.page = "report.html";
  std::vector<std::pair<std::string, Figure>> figures = {
      {"planform", Planform(s, run)}, {"alpha", Alpha(s, run)}, {"lift", Lift(run)}};
  if (!run.sweep.empty()) figures.push_back({"power_vs_voltage", Voltage(s, run)});
  figures.push_back({"power_near_design", Scans(run)});
  figures.push_back({"stability_margins", Stability(run.stability)});
  // Checked again here: files may have appeared while the design ran.
  SAMARA_RETURN_IF_ERROR(CheckDesignReportTargets(dir, existing, inputs));
  std::vector<Result<report::RenderedFigure>> rendered;
  if (renderer.available()) {
    rendered = renderer.RenderAll(figures, dir, existing);
    for (const auto& r : rendered) {
      if (!r.ok()) return r.status();
      files.figures.push_back(r->png);
    }
  } else {
    files.warning = renderer.warning();
  }

  const DesignPoint& p = run.point;
  const HoverState& h = p.hover;
  report::HtmlPage page(run.evaluated ? "samara design: evaluation of " + run.design_name
                                      : "samara design: optimum");
  std::vector<std::string> sources = {s.source};
  sources.insert(sources.end(), s.parameter_sources.begin(), s.parameter_sources.end());
  page.AddSources(sources);
  if (!files.warning.empty()) page.AddNote(files.warning);

  // Side by side with the paper.
  const PaperOptimum& po = s.paper;
  auto pv = [](const std::optional<double>& v, int digits) {
    return v ? fmt::format("{:.{}f}", *v, digits) : std::string("—");
  };
  double alpha_mean = 0.0, alpha_n = 0.0, alpha_lo = 1e9, alpha_hi = -1e9;
  for (const SpanStation& st : run.profile) {
    if (!st.loaded || st.lift_N_per_m <= 0.05 * h.mass.total_kg) continue;
    alpha_mean += st.alpha_rad * kDeg;
    alpha_n += 1.0;
    alpha_lo = std::min(alpha_lo, st.alpha_rad * kDeg);
    alpha_hi = std::max(alpha_hi, st.alpha_rad * kDeg);
  }
  const std::string alpha_text =
      alpha_n > 0 ? fmt::format("{:.1f} ({:.1f}–{:.1f})", alpha_mean / alpha_n, alpha_lo, alpha_hi)
                  : "—";
  report::Table side;
  side.caption = "The design against the paper's optimum";
  side.header = {"quantity", run.evaluated ? "this design" : "this optimum", "paper"};
  side.rows = {
      {"mass (g)", fmt::format("{:.2f}", h.mass.total_kg * 1e3), pv(po.mass_g, 1)},
      {"hover power P_i (W)", fmt::format("{:.3f}", h.propulsion.power_W), pv(po.power_W, 2)},
      {"motor voltage u_m (V)", fmt::format("{:.3f}", h.propulsion.u_m_V), pv(po.u_m_V, 2)},
      {"revolving speed Omega (rad/s)", fmt::format("{:.2f}", h.omega_rad_per_s),
       pv(po.omega_rad_per_s, 1)},
      {"motor radius r_m (m)", fmt::format("{:.4f}", p.design.r_m), pv(po.r_m, 3)},
      {"pitch beta (deg)", fmt::format("{:.2f}", p.design.beta_rad * kDeg), pv(po.beta_deg, 1)},
      {"root radius r_root (m)", fmt::format("{:.4f}", p.design.r_root_m), "—"},
      {"tip radius r_tip (m)", fmt::format("{:.4f}", p.design.r_tip_m), pv(po.r_tip, 3)},
      {"aspect ratio", fmt::format("{:.3f}", h.aspect_ratio), pv(po.aspect_ratio, 1)},
      {"alpha over the lifting span (deg): mean (range)", alpha_text, pv(po.alpha_deg, 0)}};
  page.AddTable(side);

  // Why they differ, in numbers.
  if (po.omega_rad_per_s && po.r_m && po.u_m_V && po.power_W) {
    const double weight = h.mass.total_kg * s.identified.models.g_m_per_s2;
    const double ct_needed = weight / (*po.omega_rad_per_s * *po.omega_rad_per_s);
    const HoverModel model(s.identified.models, s.mass, s.wing_nodes);
    Result<PropulsionState> at_paper =
        model.PropulsionAtVoltage(*po.u_m_V, *po.omega_rad_per_s * *po.r_m);
    std::string prop_text;
    if (at_paper.ok()) {
      prop_text = fmt::format(
          " With these motor and propeller parameters the paper's operating point (u_m = {:.2f} V "
          "at v_s = {:.2f} m/s) would draw {:.3f} A per motor, {:.2f} W in all, where the paper's "
          "{:.2f} W implies {:.3f} A: the propulsion set used here is less efficient at that "
          "voltage, so the optimizer moves to the lowest voltage that still balances the wing "
          "torque.",
          *po.u_m_V, *po.omega_rad_per_s * *po.r_m, at_paper->current_A, at_paper->power_W,
          *po.power_W, *po.power_W / (s.mass.motor_count * *po.u_m_V));
    }
    page.AddHeading("Why the numbers differ from the paper's");
    page.AddParagraph(fmt::format(
        "The optimum follows from the identified parameters in the sources above, not from the "
        "paper's own (which it does not print). This wing gives C_T = {:.4g} N·s²; hovering "
        "{:.1f} g at the paper's {:.1f} rad/s would need C_T = {:.4g} N·s², so it revolves "
        "faster ({:.1f} rad/s), and its propellers see a free stream of {:.2f} m/s instead of "
        "{:.2f} m/s.{}",
        h.C_T, h.mass.total_kg * 1e3, *po.omega_rad_per_s, ct_needed, h.omega_rad_per_s,
        h.v_s_m_per_s, *po.omega_rad_per_s * *po.r_m, prop_text));
  }

  // Constraints.
  report::Table cons;
  cons.caption = "Constraints (docs/models.md §8) and search bounds at this design";
  cons.header = {"constraint", "value", "limit", "margin", "relative margin"};
  for (const ConstraintMargin& c : p.margins) {
    cons.rows.push_back({c.text + (c.unit.empty() ? "" : " (" + c.unit + ")"), Num(c.value, 6),
                         Num(c.limit, 6), Num(c.margin, 3), fmt::format("{:.2e}", c.relative)});
  }
  page.AddTable(cons);

  // Mass.
  report::Table mass;
  mass.caption = fmt::format("Mass breakdown: {:.2f} g, I_z = {:.4g} kg·m²", h.mass.total_kg * 1e3,
                             h.mass.I_z_kg_m2);
  mass.header = {"part", "mass (g)"};
  for (const MassItem& item : h.mass.items)
    mass.rows.push_back({item.name, fmt::format("{:.3f}", item.mass_kg * 1e3)});
  page.AddTable(mass);

  // Parameters.
  std::vector<report::Estimate> estimates;
  for (int i = 0; i < kParameterCount; ++i) {
    estimates.push_back({std::string(kParameterNames[i]), GetParameter(s.identified.models, i),
                         s.identified.se(i), std::string(kParameterUnits[i])});
  }
  page.AddTable(report::EstimateTable("Identified parameters used (± standard error)", estimates));

  // Methods.
  if (run.optimum) {
    report::Table methods;
    methods.caption = "Solvers";
    methods.header = {"method", "power (W)", "largest violation", "evaluations", "time (s)"};
    for (const MethodResult* m : {&run.optimum->constrained, &run.optimum->reference}) {
      if (!m->best) continue;
      methods.rows.push_back({m->method, fmt::format("{:.5f}", m->best->hover.propulsion.power_W),
                              fmt::format("{:.1e}", m->best->max_violation),
                              fmt::format("{}", m->evaluations),
                              fmt::format("{:.2f}", m->seconds)});
    }
    page.AddTable(methods);
  }

  // Sensitivity.
  report::Table sens;
  sens.caption = fmt::format(
      "Power against the parameters: P_i sd {:.3f} W from their covariance ({:.3f} W without "
      "correlations)",
      run.sensitivity.power_sd_W, run.sensitivity.power_sd_diagonal_W);
  sens.header = {"parameter", "SE", "dP/dp × SE, design held (W)", "re-optimized at ±SE (W)",
                 "share of variance (%)"};
  for (const ParameterSensitivity& q : run.sensitivity.parameters) {
    if (!(q.se > 0.0)) continue;
    sens.rows.push_back(
        {q.name, Num(q.se, 2), fmt::format("{:+.4f}", q.dP_dp * q.se),
         q.reoptimized_plus_W > 0.0
             ? fmt::format("{:.4f} / {:.4f}", q.reoptimized_minus_W, q.reoptimized_plus_W)
             : "—",
         fmt::format("{:.1f}", 100.0 * q.variance_share)});
  }
  page.AddTable(sens);
  report::Table dv;
  dv.caption = "Power against the design variables (hover re-trimmed)";
  dv.header = {"variable",           "value",          "step",
               "dP/dx (W per unit)", "P at −step (W)", "P at +step (W)"};
  for (const DesignVariableSensitivity& q : run.sensitivity.design) {
    dv.rows.push_back(
        {q.name + (q.unit.empty() ? "" : " (" + q.unit + ")"), Num(q.value, 5), Num(q.step, 2),
         Num(q.dP_dx, 4),
         q.minus_W > 0.0
             ? fmt::format("{:.5f}{}", q.minus_W, q.minus_feasible ? "" : " (infeasible)")
             : "no hover",
         q.plus_W > 0.0 ? fmt::format("{:.5f}{}", q.plus_W, q.plus_feasible ? "" : " (infeasible)")
                        : "no hover"});
  }
  page.AddTable(dv);

  // Stability.
  const StabilityResult& sr = run.stability;
  report::Table st;
  st.caption = "Passive stability, Eq. 13";
  st.header = {"quantity", "value"};
  st.rows = {
      {"I_z (kg·m²)", Num(sr.inputs.I_z_kg_m2)},
      {"I_d (kg·m²)", Num(sr.inputs.I_d_kg_m2)},
      {"c (N·m·s)", Num(sr.inputs.c_N_m_s)},
      {"b (N·s/m)", Num(sr.inputs.b_N_s_per_m)},
      {"gamma (kg·m)", Num(sr.inputs.gamma_kg_m)},
      {"Omega* (rad/s)", Num(sr.inputs.omega_rad_per_s)},
      {"l_cp (m)", Num(sr.inputs.l_cp_m)},
      {"condition (1) bound (m)", Num(sr.margins.bound_1_m)},
      {"condition (2) bound (m)", Num(sr.margins.bound_2_m)},
      {"Eq. 13 verdict", sr.margins.stable ? "stable" : "not stable"},
      {"reduced model Eq. 12, largest real part (1/s)", Num(sr.reduced.max_real_part_per_s)}};
  for (const StableBand& b : sr.scan.bands) {
    st.rows.push_back(
        {"stable l_cp (m)", fmt::format("{:.4f} to {}", b.lower_m,
                                        b.upper_unbounded ? "beyond the range" : Num(b.upper_m))});
  }
  if (sr.scan.bands.empty()) {
    st.rows.push_back(
        {"stable l_cp (m)",
         fmt::format("none in [{:g}, {:g}]", s.stability.l_cp_min_m, s.stability.l_cp_max_m)});
  }
  page.AddTable(st);
  for (const std::string& d : sr.derived) page.AddNote("derived: " + d);

  // Figures.
  if (!rendered.empty()) {
    page.AddHeading("Figures");
    const std::vector<std::string> captions = {
        "Planform of the wing with the chord limit and the motor position",
        "Angle of attack along the span at hover",
        "Sectional lift along the span at hover (fig. S5)"};
    std::size_t k = 0;
    for (const auto& [stem, figure] : figures) {
      const std::string caption = k < captions.size() ? captions[k] : figure.title;
      page.AddFigure(*rendered[k], caption);
      ++k;
    }
  }
  SAMARA_RETURN_IF_ERROR(report::WritePage(page, page_path, existing));
  return files;
}

}  // namespace samara::design
