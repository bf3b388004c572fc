#include "lib/design/design_run.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>

#include "lib/design/chord_polynomial.h"

namespace samara::design {
namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;
using nlohmann::json;

Result<StabilityResult> Stability(const DesignSettings& s, const HoverModel& model,
                                  const DesignPoint& p) {
  const StabilitySettings& st = s.stability;
  StabilityResult out;
  StabilityInputs& in = out.inputs;
  in.mass_kg = p.hover.mass.total_kg;
  in.g_m_per_s2 = s.identified.models.g_m_per_s2;
  in.omega_rad_per_s = p.hover.omega_rad_per_s;
  in.l_cp_m = st.l_cp_m;
  const double mb = s.mass.battery_kg, m = in.mass_kg;
  const double mu = mb > 0.0 && mb < m ? mb * (m - mb) / m : 0.0;
  if (st.I_z_kg_m2) {
    in.I_z_kg_m2 = *st.I_z_kg_m2;
  } else {
    in.I_z_kg_m2 = p.hover.mass.I_z_kg_m2;
    out.derived.push_back("I_z from the mass model (parts in the rotation plane)");
  }
  if (st.I_d_kg_m2) {
    in.I_d_kg_m2 = *st.I_d_kg_m2;
  } else {
    in.I_d_kg_m2 = 0.5 * in.I_z_kg_m2 + mu * st.battery_offset_m * st.battery_offset_m;
    out.derived.push_back(fmt::format(
        "I_d = I_z/2 (planar parts) + m_b (m - m_b)/m d^2 (battery {:g} m below the rest)",
        st.battery_offset_m));
  }
  if (!st.b_N_s_per_m || !st.c_N_m_s || !st.gamma_kg_m) {
    Result<AerodynamicDerivatives> ad = EstimateAerodynamicDerivatives(model, p.design);
    if (!ad.ok()) return ad.status();
    in.b_N_s_per_m = st.b_N_s_per_m.value_or(ad->b_N_s_per_m);
    in.c_N_m_s = st.c_N_m_s.value_or(ad->c_N_m_s);
    in.gamma_kg_m = st.gamma_kg_m.value_or(ad->gamma_kg_m);
    for (const auto& [set, name] :
         {std::pair{st.b_N_s_per_m.has_value(), "b"}, std::pair{st.c_N_m_s.has_value(), "c"},
          std::pair{st.gamma_kg_m.has_value(), "gamma"}}) {
      if (!set)
        out.derived.push_back(std::string(name) + " by quasi-steady blade element at the hover");
    }
  } else {
    in.b_N_s_per_m = *st.b_N_s_per_m;
    in.c_N_m_s = *st.c_N_m_s;
    in.gamma_kg_m = *st.gamma_kg_m;
  }
  SAMARA_RETURN_IF_ERROR(ValidateStabilityInputs(in));
  out.shift = {st.inertia_follows_battery ? mb : 0.0, st.battery_offset_m};
  out.margins = Eq13Margins(in);
  out.reduced = ReducedModelRoots(in);
  out.scan = ScanLcp(in, out.shift, st.l_cp_min_m, st.l_cp_max_m, 401);
  return out;
}

std::vector<double> SweepGrid(const DesignSettings& s, double u_star) {
  std::vector<double> grid;
  if (s.sweep_points < 2) return grid;
  double lo = s.sweep_u_m_min_V > 0.0 ? s.sweep_u_m_min_V : u_star - 0.2;
  double hi = s.sweep_u_m_max_V > 0.0 ? s.sweep_u_m_max_V : u_star + 1.0;
  lo = std::max(lo, s.limits.u_m_min_V);
  hi = std::min(hi, s.limits.u_m_max_V);
  if (!(lo < hi)) return grid;
  for (int k = 0; k < s.sweep_points; ++k)
    grid.push_back(lo + (hi - lo) * k / (s.sweep_points - 1));
  return grid;
}

json DesignJson(const VehicleDesign& d) {
  return {{"r_m", d.r_m},
          {"beta_deg", d.beta_rad * kDeg},
          {"r_root", d.r_root_m},
          {"r_tip", d.r_tip_m},
          {"gamma", d.gamma}};
}

json PointSummaryJson(const DesignPoint& p) {
  json j = DesignJson(p.design);
  j["power_W"] = p.hover.propulsion.power_W;
  j["u_m"] = p.hover.propulsion.u_m_V;
  j["omega"] = p.hover.omega_rad_per_s;
  j["mass_kg"] = p.hover.mass.total_kg;
  j["aspect_ratio"] = p.hover.aspect_ratio;
  j["feasible"] = p.feasible;
  j["max_violation"] = p.max_violation;
  return j;
}

json MethodJson(const MethodResult& m) {
  json runs = json::array();
  for (const LocalRun& r : m.runs) {
    runs.push_back({{"start", r.start},
                    {"result", r.result},
                    {"evaluations", r.evaluations},
                    {"feasible", r.feasible},
                    {"power_W", r.power_W},
                    {"max_violation", r.max_violation}});
  }
  json j = {{"method", m.method},
            {"feasible", m.feasible},
            {"evaluations", m.evaluations},
            {"seconds", m.seconds},
            {"runs", std::move(runs)}};
  if (m.best) j["best"] = PointSummaryJson(*m.best);
  return j;
}

std::string PlainTable(const std::vector<std::string>& header,
                       const std::vector<std::vector<std::string>>& rows) {
  // Columns by UTF-8 code points (the units hold a few).
  auto width = [](const std::string& s) {
    std::size_t n = 0;
    for (unsigned char c : s) n += (c & 0xC0) != 0x80;
    return n;
  };
  std::vector<std::size_t> w(header.size(), 0);
  for (std::size_t i = 0; i < header.size(); ++i) w[i] = width(header[i]);
  for (const auto& r : rows) {
    for (std::size_t i = 0; i < r.size() && i < w.size(); ++i) w[i] = std::max(w[i], width(r[i]));
  }
  auto line = [&](const std::vector<std::string>& r) {
    std::string out = " ";
    for (std::size_t i = 0; i < r.size() && i < w.size(); ++i) {
      const std::string pad(w[i] - width(r[i]), ' ');
      out += ' ';
      if (i == 0) {
        out.append(r[i]).append(pad);
      } else {
        out.append(pad).append(r[i]);
      }
    }
    return out + "\n";
  };
  std::string out = line(header);
  for (const auto& r : rows) out += line(r);
  return out;
}

}  // namespace

Result<DesignRun> RunDesign(const DesignSettings& s, const RunOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  const HoverModel model(s.identified.models, s.mass, s.wing_nodes);
  SAMARA_RETURN_IF_ERROR(ValidateDesignModels(model.models()));
  const DesignOptimizer optimizer(model, s.limits, s.solver);
  DesignRun run;
  if (options.evaluate) {
    run.evaluated = true;
    run.design_name = options.evaluate->name;
    run.fit_error_m = options.evaluate->fit_error_m;
    Result<DesignPoint> p =
        AssessDesign(model, s.limits, options.evaluate->design, s.solver.feasibility_tol);
    if (!p.ok()) {
      return Status(p.status().code(), fmt::format("design '{}' has no hover: {}", run.design_name,
                                                   p.status().message()));
    }
    run.point = *p;
  } else {
    Result<DesignOptimum> opt = OptimizeDesign(model, s.limits, s.solver, options.progress);
    if (!opt.ok()) return opt.status();
    run.design_name = "optimum";
    run.point = *opt->constrained.best;
    run.optimum = std::move(*opt);
  }
  Result<std::vector<SpanStation>> profile =
      model.Profile(run.point.design, options.profile_stations);
  if (!profile.ok()) return profile.status();
  run.profile = std::move(*profile);

  SensitivityOptions so = s.sensitivity;
  if (run.evaluated) so.reoptimize = false;  // not an optimum: nothing to re-solve
  Result<SensitivityReport> sens = AnalyzeSensitivity(optimizer, s.identified, run.point, so);
  if (!sens.ok()) return sens.status();
  run.sensitivity = std::move(*sens);
  if (!run.evaluated) {
    if (options.progress) options.progress("voltage sweep", 0, 1);
    run.sweep = SweepVoltage(optimizer, run.point, SweepGrid(s, run.point.hover.propulsion.u_m_V));
  }
  Result<StabilityResult> stability = Stability(s, model, run.point);
  if (!stability.ok()) return stability.status();
  run.stability = std::move(*stability);
  run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return run;
}

json DesignRunToJson(const DesignSettings& s, const DesignRun& run) {
  const DesignPoint& p = run.point;
  const HoverState& h = p.hover;
  const DesignModels& m = s.identified.models;
  json out;
  out["command"] = "design";
  out["settings"] = s.source;
  out["mode"] = run.evaluated ? "evaluate" : "optimize";
  out["name"] = run.design_name;
  out["parameter_sources"] = s.parameter_sources;
  // docs/cli.md's keys.
  out["mass_kg"] = h.mass.total_kg;
  json breakdown = json::object();
  for (const MassItem& item : h.mass.items) breakdown[item.name] = item.mass_kg;
  out["mass_breakdown"] = std::move(breakdown);
  out["power_W"] = h.propulsion.power_W;
  out["u_m"] = h.propulsion.u_m_V;
  out["omega"] = h.omega_rad_per_s;
  out["r_m"] = p.design.r_m;
  out["beta_deg"] = p.design.beta_rad * kDeg;
  out["r_root"] = p.design.r_root_m;
  out["r_tip"] = p.design.r_tip_m;
  out["aspect_ratio"] = h.aspect_ratio;
  json r = json::array(), chord = json::array(), alpha = json::array(), lift = json::array(),
       loaded = json::array();
  for (const SpanStation& st : run.profile) {
    r.push_back(st.r_m);
    chord.push_back(st.chord_m);
    alpha.push_back(st.loaded ? json(st.alpha_rad * kDeg) : json(nullptr));
    lift.push_back(st.lift_N_per_m);
    loaded.push_back(st.loaded);
  }
  out["wing"] = {{"r", r}, {"chord", chord}};
  out["alpha_deg"] = alpha;
  out["C_L0"] = m.lift_drag.C_L0;
  out["C_L1"] = m.lift_drag.C_L1;
  out["C_D0"] = m.lift_drag.C_D0;
  out["C_D1"] = m.lift_drag.C_D1;
  out["rho"] = m.rho_kg_per_m3;
  out["motor"] = {
      {"k_m", m.motor.k_m_V_s_per_rad}, {"R_m", m.motor.R_m_ohm}, {"count", s.mass.motor_count}};
  out["prop"] = {{"c1", m.propeller.c1},
                 {"c2", m.propeller.c2},
                 {"c3", m.propeller.c3},
                 {"kappa_p", m.propeller.kappa_p},
                 {"r_p", m.propeller_radius_m}};
  const StabilityResult& sr = run.stability;
  json bands = json::array();
  for (const StableBand& b : sr.scan.bands) {
    bands.push_back(
        {{"lower_m", b.lower_m}, {"upper_m", b.upper_m}, {"upper_unbounded", b.upper_unbounded}});
  }
  out["stability"] = {{"stable", sr.margins.stable},
                      {"margin_1_m", sr.margins.margin_1_m},
                      {"margin_2_m", sr.margins.margin_2_m},
                      {"bound_1_m", sr.margins.bound_1_m},
                      {"bound_2_m", sr.margins.bound_2_m},
                      {"l_cp_m", sr.inputs.l_cp_m},
                      {"I_z_kg_m2", sr.inputs.I_z_kg_m2},
                      {"I_d_kg_m2", sr.inputs.I_d_kg_m2},
                      {"b_N_s_per_m", sr.inputs.b_N_s_per_m},
                      {"c_N_m_s", sr.inputs.c_N_m_s},
                      {"gamma_kg_m", sr.inputs.gamma_kg_m},
                      {"omega", sr.inputs.omega_rad_per_s},
                      {"derived", sr.derived},
                      {"inertia_follows_battery", sr.shift.battery_kg > 0.0},
                      {"stable_bands", std::move(bands)},
                      {"l_cp_range_m", {s.stability.l_cp_min_m, s.stability.l_cp_max_m}},
                      {"reduced_model",
                       {{"max_real_part_per_s", sr.reduced.max_real_part_per_s},
                        {"stable", sr.reduced.stable},
                        {"bound_m", sr.reduced.bound_m},
                        {"margin_m", sr.reduced.margin_m}}}};
  // Detail beyond the contract.
  out["gamma"] = p.design.gamma;
  out["alpha_loaded"] = std::move(loaded);
  out["lift_N_per_m"] = std::move(lift);
  out["C_T"] = h.C_T;
  out["C_Q"] = h.C_Q;
  out["v_s"] = h.v_s_m_per_s;
  out["thrust_per_propeller_N"] = h.propulsion.thrust_N;
  out["current_A"] = h.propulsion.current_A;
  out["propeller_omega"] = h.propulsion.omega_rad_per_s;
  out["area_m2"] = h.area_m2;
  out["max_chord"] = h.max_chord_m;
  out["I_z_kg_m2"] = h.mass.I_z_kg_m2;
  out["wing_nodes"] = s.wing_nodes;
  out["g"] = m.g_m_per_s2;
  out["feasible"] = p.feasible;
  out["max_violation"] = p.max_violation;
  if (run.evaluated) out["fit_error_m"] = run.fit_error_m;
  json constraints = json::array();
  for (const ConstraintMargin& c : p.margins) {
    constraints.push_back({{"name", c.name},
                           {"text", c.text},
                           {"unit", c.unit},
                           {"value", c.value},
                           {"limit", c.limit},
                           {"margin", c.margin},
                           {"relative", c.relative},
                           {"equality", c.equality}});
  }
  out["constraints"] = std::move(constraints);
  if (run.optimum) {
    out["methods"] = {{"constrained", MethodJson(run.optimum->constrained)},
                      {"nelder_mead", MethodJson(run.optimum->reference)}};
  }
  json params = json::array();
  for (const ParameterSensitivity& q : run.sensitivity.parameters) {
    params.push_back({{"name", q.name},
                      {"unit", q.unit},
                      {"value", q.value},
                      {"se", q.se},
                      {"dP_dp", q.dP_dp},
                      {"held_minus_W", q.held_minus_W},
                      {"held_plus_W", q.held_plus_W},
                      {"reoptimized_minus_W", q.reoptimized_minus_W},
                      {"reoptimized_plus_W", q.reoptimized_plus_W},
                      {"variance_share", q.variance_share}});
  }
  json design = json::array();
  for (const DesignVariableSensitivity& q : run.sensitivity.design) {
    design.push_back({{"name", q.name},
                      {"unit", q.unit},
                      {"value", q.value},
                      {"step", q.step},
                      {"dP_dx", q.dP_dx},
                      {"minus_W", q.minus_W},
                      {"plus_W", q.plus_W},
                      {"minus_feasible", q.minus_feasible},
                      {"plus_feasible", q.plus_feasible}});
  }
  out["sensitivity"] = {{"power_sd_W", run.sensitivity.power_sd_W},
                        {"power_sd_diagonal_W", run.sensitivity.power_sd_diagonal_W},
                        {"parameters", std::move(params)},
                        {"design", std::move(design)}};
  json sweep = json::array();
  for (const VoltagePoint& v : run.sweep) {
    sweep.push_back({{"u_m", v.u_m_V},
                     {"feasible", v.feasible},
                     {"power_W", v.power_W},
                     {"omega", v.omega_rad_per_s},
                     {"r_m", v.r_m},
                     {"beta_deg", v.beta_rad * kDeg}});
  }
  out["voltage_sweep"] = std::move(sweep);
  json paper = json::object();
  const PaperOptimum& po = s.paper;
  const std::pair<const char*, const std::optional<double>*> pk[] = {
      {"mass_kg", &po.mass_g}, {"power_W", &po.power_W},     {"u_m", &po.u_m_V},
      {"r_m", &po.r_m},        {"beta_deg", &po.beta_deg},   {"aspect_ratio", &po.aspect_ratio},
      {"r_tip", &po.r_tip},    {"alpha_deg", &po.alpha_deg}, {"omega", &po.omega_rad_per_s}};
  for (const auto& [key, v] : pk) {
    if (*v) paper[key] = std::string(key) == "mass_kg" ? **v * 1e-3 : **v;
  }
  out["paper"] = std::move(paper);
  out["seconds"] = run.seconds;
  return out;
}

std::string DesignRunSummary(const DesignSettings& s, const DesignRun& run,
                             const TableFormatter& table) {
  const TableFormatter Table = table ? table : TableFormatter(PlainTable);
  const DesignPoint& p = run.point;
  const HoverState& h = p.hover;
  std::string out;
  out += run.evaluated
             ? fmt::format("samara design: evaluated '{}' ({})\n", run.design_name, s.source)
             : fmt::format("samara design: optimum for {}\n", s.source);
  for (const std::string& src : s.parameter_sources) out += "  parameters " + src + "\n";
  if (run.evaluated && run.fit_error_m > 0.0) {
    out +=
        fmt::format("  chord stations fitted by a degree-6 polynomial (largest error {:.2g} mm)\n",
                    run.fit_error_m * 1e3);
  }
  // Against the paper.
  const PaperOptimum& po = s.paper;
  auto paper = [](const std::optional<double>& v, const char* f) {
    return v ? fmt::format(fmt::runtime(f), *v) : std::string("-");
  };
  double alpha_mean = 0.0, n = 0.0;
  for (const SpanStation& st : run.profile) {
    if (st.loaded) {
      alpha_mean += st.alpha_rad * kDeg;
      n += 1.0;
    }
  }
  alpha_mean = n > 0 ? alpha_mean / n : 0.0;
  // One quantity per column, so each column has one unit and one format.
  const std::string ours = run.evaluated ? "this design" : "this optimum";
  out += Table(
      {"", "mass (g)", "power (W)", "u_m (V)", "Omega (rad/s)", "mean alpha (deg)"},
      {{ours, fmt::format("{:.2f}", h.mass.total_kg * 1e3),
        fmt::format("{:.3f}", h.propulsion.power_W), fmt::format("{:.3f}", h.propulsion.u_m_V),
        fmt::format("{:.2f}", h.omega_rad_per_s), fmt::format("{:.2f}", alpha_mean)},
       {"paper", paper(po.mass_g, "{:.2f}"), paper(po.power_W, "{:.3f}"), paper(po.u_m_V, "{:.3f}"),
        paper(po.omega_rad_per_s, "{:.2f}"), paper(po.alpha_deg, "{:.2f}")}});
  out += Table(
      {"", "r_m (m)", "r_root (m)", "r_tip (m)", "beta (deg)", "aspect ratio"},
      {{ours, fmt::format("{:.4f}", p.design.r_m), fmt::format("{:.4f}", p.design.r_root_m),
        fmt::format("{:.4f}", p.design.r_tip_m), fmt::format("{:.2f}", p.design.beta_rad * kDeg),
        fmt::format("{:.3f}", h.aspect_ratio)},
       {"paper", paper(po.r_m, "{:.4f}"), "-", paper(po.r_tip, "{:.4f}"),
        paper(po.beta_deg, "{:.2f}"), paper(po.aspect_ratio, "{:.3f}")}});
  out += fmt::format(
      "  C_T = {:.5g} N·s², C_Q = {:.5g} N·m·s², per propeller {:.2f} mN at v_s = {:.2f} m/s, "
      "{:.3f} A\n",
      h.C_T, h.C_Q, h.propulsion.thrust_N * 1e3, h.v_s_m_per_s, h.propulsion.current_A);
  if (run.optimum) {
    const MethodResult& c = run.optimum->constrained;
    const MethodResult& r = run.optimum->reference;
    out += fmt::format("  {}: {:.5f} W, {} evaluations, {:.2f} s\n", c.method,
                       c.best->hover.propulsion.power_W, c.evaluations, c.seconds);
    if (r.best) {
      out += fmt::format(
          "  {}: {:.5f} W ({:+.3f} % against SLSQP), largest violation {:.1e}, {} evaluations, "
          "{:.2f} s\n",
          r.method, r.best->hover.propulsion.power_W,
          100.0 * (r.best->hover.propulsion.power_W / c.best->hover.propulsion.power_W - 1.0),
          r.best->max_violation, r.evaluations, r.seconds);
    }
  }
  std::vector<std::vector<std::string>> rows;
  for (const ConstraintMargin& c : p.margins) {
    rows.push_back({c.text, fmt::format("{:.6g}", c.value + 0.0),
                    fmt::format("{:.3g}", c.margin + 0.0), c.unit.empty() ? "-" : c.unit,
                    std::abs(c.relative) < 1e-6 ? (c.equality ? "holds" : "active")
                                                : (c.relative < 0 ? "VIOLATED" : "")});
  }
  out += "constraints:\n" + Table({"constraint", "value", "margin", "unit", "state"}, rows);
  rows.clear();
  for (const MassItem& item : h.mass.items) {
    if (item.mass_kg > 0.0) rows.push_back({item.name, fmt::format("{:.3f}", item.mass_kg * 1e3)});
  }
  out += "mass:\n" + Table({"part", "mass (g)"}, rows);
  rows.clear();
  for (const ParameterSensitivity& q : run.sensitivity.parameters) {
    if (!(q.se > 0.0)) continue;
    rows.push_back(
        {q.name + (q.unit.empty() ? "" : " (" + q.unit + ")"), fmt::format("{:.4g}", q.value),
         fmt::format("{:.2g}", q.se), fmt::format("{:+.4f}", q.dP_dp * q.se),
         q.reoptimized_plus_W > 0.0
             ? fmt::format("{:+.4f}", 0.5 * (q.reoptimized_plus_W - q.reoptimized_minus_W))
             : "-",
         fmt::format("{:.0f}", 100.0 * q.variance_share)});
  }
  if (!rows.empty()) {
    out += fmt::format(
        "power against the parameters (P sd {:.3f} W from the covariance, {:.3f} W without "
        "correlations):\n",
        run.sensitivity.power_sd_W, run.sensitivity.power_sd_diagonal_W);
    out +=
        Table({"parameter", "value", "SE", "dP per SE (W)", "re-optimized (W)", "share (%)"}, rows);
  }
  const StabilityResult& sr = run.stability;
  out += fmt::format(
      "stability (Eq. 13) at l_cp = {:.4f} m: margin 1 = {:.4g} m, margin 2 = {:.4g} m: {}; "
      "reduced "
      "model Eq. 12: largest real part {:.3g} 1/s ({})\n",
      sr.inputs.l_cp_m, sr.margins.margin_1_m, sr.margins.margin_2_m,
      sr.margins.stable ? "stable" : "NOT stable", sr.reduced.max_real_part_per_s,
      sr.reduced.stable ? "stable" : "not stable");
  if (sr.scan.bands.empty()) {
    out += fmt::format("  no stable l_cp in [{:g}, {:g}] m\n", s.stability.l_cp_min_m,
                       s.stability.l_cp_max_m);
  }
  for (const StableBand& b : sr.scan.bands) {
    out += fmt::format("  stable for l_cp in [{:.4f}, {}] m\n", b.lower_m,
                       b.upper_unbounded ? std::string("inf") : fmt::format("{:.4f}", b.upper_m));
  }
  out += fmt::format("  ({:.2f} s)\n", run.seconds);
  return out;
}

}  // namespace samara::design
