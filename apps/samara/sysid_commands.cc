// samara sysid ctcq|wing|motor|tare|prop — identification from bench CSV
// files (docs/cli.md, "Identification"). Each command loads its typed inputs
// (lib/inputs: checked columns, errors naming file:line and column), runs
// the lib/sysid solver, prints an operator's summary and writes the JSON
// contract with --json.
#include <cmath>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "apps/samara/command_io.h"
#include "apps/samara/command_spec.h"
#include "apps/samara/commands.h"
#include "apps/samara/fit_json.h"
#include "apps/samara/sysid_cli_support.h"
#include "lib/common/csv_reader.h"
#include "lib/common/csv_writer.h"
#include "lib/common/text.h"
#include "lib/inputs/bench_points.h"
#include "lib/inputs/model_files.h"
#include "lib/inputs/wing_geometry.h"
#include "lib/models/lift_drag.h"
#include "lib/models/revolving_wing.h"
#include "lib/sysid/lift_drag_fit.h"
#include "lib/sysid/motor_fit.h"
#include "lib/sysid/platform_drag_fit.h"
#include "lib/sysid/propeller_fit.h"
#include "lib/sysid/thrust_torque_fit.h"

namespace samara::cli {
namespace {

using nlohmann::json;
namespace ranges = inputs::ranges;

const std::map<std::string, sysid::LiftDragMethod> kLiftDragMethods = {
    {"ceres", sysid::LiftDragMethod::kCeres},
    {"nelder-mead", sysid::LiftDragMethod::kNelderMead},
};
const std::map<std::string, sysid::PropellerMethod> kPropellerMethods = {
    {"ceres", sysid::PropellerMethod::kCeres},
    {"nelder-mead", sysid::PropellerMethod::kNelderMead},
};

// The JSON of a command: its name, its input and what its fit wrote.
json CommandJson(const char* command, const std::string& input, const json& fit = json::object()) {
  json out = {{"command", command}, {"input", input}};
  out.update(fit);
  return out;
}

// The fit of a lib/sysid call, or the CommandError its failure is
// (kExitNotIdentified when there is no usable estimate), naming `source`.
template <typename Fit>
Fit FitOrThrow(Result<Fit> result, const std::string& source) {
  ThrowIfFitError(WithSource(result.status(), source));
  return std::move(result).value();
}

// The end of a one-table fit, after its header lines: the parameter table
// (`note` under it), the RMSE and outliers of each series, the
// identifiability; then the JSON and the exit status (FinishFit).
void FinishTableFit(json out, const std::string& source,
                    const std::vector<ParameterLine>& parameters,
                    const std::vector<ResidualSeries>& series, const sysid::Identification& id,
                    const std::string& json_path, const std::string& note = "") {
  ResidualReport report(source);
  for (const ResidualSeries& s : series) report.Add(s);
  fmt::print("{}{}", FormatParameterTable(parameters), note);
  fmt::print("{}", report.Summary());
  fmt::print("{}", IdentificationSummary(id));
  FinishFit(std::move(out), id, json_path, source);
}

// ---------------------------------------------------------------- ctcq

struct CtcqOptions {
  std::string points;
  std::string out;
  std::string json;
};

void RunCtcq(const CtcqOptions& options) {
  const inputs::CtcqPoints data = ValueOrThrow(inputs::LoadCtcqPoints(options.points));

  json out = CommandJson("sysid ctcq", options.points);
  json configs = json::array();
  json all_outliers = json::array();
  std::vector<std::vector<std::string>> rows;
  std::string outlier_text;
  std::string method;
  // One identification for the command: each configuration's C_T, C_Q are
  // linear slopes, identified unless a configuration's fit says otherwise.
  sysid::Identification all;
  std::vector<std::string> failures;
  CsvWriter csv({"config", "wing", "beta_deg", "C_T", "C_T_se", "C_Q", "C_Q_se", "n"});
  for (const inputs::CtcqConfiguration& c : data.configs) {
    const sysid::ThrustTorqueFit fit =
        FitOrThrow(sysid::FitThrustTorqueCoefficients(c.points),
                   fmt::format("{}: config '{}'", data.source, c.config));
    method = fit.method;
    all.covariance = fit.identification.covariance;
    if (!fit.identification.identified()) {
      failures.push_back(fmt::format("config '{}': {}", c.config, fit.identification.reason));
    }

    json entry = CtcqConfigJson(c.config, c.wing, c.beta_deg, fit, c.lines, data.source);
    ResidualReport report(data.source);
    report.Add({"thrust", "N", &fit.thrust, c.lines});
    report.Add({"torque", "N·m", &fit.torque, c.lines});
    for (json outlier : entry["outliers"]) {
      outlier["config"] = c.config;
      all_outliers.push_back(std::move(outlier));
    }
    if (report.num_outliers() > 0) {
      outlier_text += fmt::format("  config {}:\n{}", c.config, report.Summary());
    }
    configs.push_back(std::move(entry));

    rows.push_back({c.config, c.wing, FormatValue(c.beta_deg), std::to_string(fit.n),
                    FormatValue(fit.C_T.value), FormatSe(fit.C_T.se), FormatValue(fit.C_Q.value),
                    FormatSe(fit.C_Q.se), FormatSe(fit.thrust.rmse), FormatSe(fit.torque.rmse)});
    csv.Add(c.config).Add(c.wing).Add(c.beta_deg).Add(fit.C_T.value).Add(fit.C_T.se);
    csv.Add(fit.C_Q.value).Add(fit.C_Q.se).Add(fit.n);
    csv.EndRow();
  }
  out["method"] = method;
  out["configs"] = std::move(configs);
  out["outliers"] = std::move(all_outliers);
  all.reason = fmt::format("{}", fmt::join(failures, "; "));
  out["converged"] = all.identified();
  out["reason"] = all.identified() ? json(nullptr) : json(all.reason);
  out["covariance_method"] = all.covariance;
  DataRangeToJson({sysid::RangeOf("omega", "rad/s", data.Speeds())}, &out);

  fmt::print("samara sysid ctcq: {} ({}, {})\n", options.points, Counted(data.num_rows, "point"),
             Counted(data.configs.size(), "configuration"));
  fmt::print("method: {} (T = C_T Omega^2, Q = C_Q Omega^2)\n", method);
  fmt::print("{}",
             FormatTextTable({"config", "wing", "beta_deg", "n", "C_T (N·s²)", "SE", "C_Q (N·m·s²)",
                              "SE", "RMSE T (N)", "RMSE Q (N·m)"},
                             rows, {false, false, true, true, true, true, true, true, true, true}));
  if (out["outliers"].empty()) {
    fmt::print("  outliers (|residual| > 3 SD): none\n");
  } else {
    fmt::print("{}", outlier_text);
  }
  fmt::print("  covariance: {}\n", all.covariance);
  if (!all.identified()) fmt::print("  NOT IDENTIFIED: {}\n", all.reason);
  // The CSV carries the same numbers as the JSON: written only when every
  // one of them is finite and the fits identified.
  if (!options.out.empty() && all.identified() && !FirstNonFinite(out)) {
    WriteOutputOrThrow(options.out, csv.text());
    fmt::print("wrote {}\n", options.out);
  }
  FinishFit(std::move(out), all, options.json, options.points);
}

void SetupCtcq(CLI::App& sysid) {
  auto o = std::make_shared<CtcqOptions>();
  CommandSpec cmd(sysid, "ctcq",
                  "thrust and torque coefficients C_T, C_Q of each wing configuration");
  cmd.Input("--points", &o->points,
            "CSV of averaged points: config,wing,beta_deg,omega,thrust,torque (rad/s, N, N·m)");
  cmd.Output("--out", &o->out,
             "write config,wing,beta_deg,C_T,C_T_se,C_Q,C_Q_se,n as CSV (the input of "
             "`sysid wing --coeffs`)");
  cmd.Json(&o->json);
  cmd.Run([o] { RunCtcq(*o); });
}

// ---------------------------------------------------------------- wing

struct WingOptions {
  std::string coeffs;
  std::string geometry;
  std::string json;
  double rho = models::kAirDensity20C;
  sysid::LiftDragMethod method = sysid::LiftDragMethod::kCeres;
  bool cross_check = false;
};

void RunWing(const WingOptions& options) {
  const inputs::CoefficientTable coeffs = ValueOrThrow(inputs::LoadCoefficients(options.coeffs));
  const inputs::WingGeometryTable wings = ValueOrThrow(inputs::LoadWingGeometry(options.geometry));
  const std::vector<sysid::WingConfiguration> configs =
      ValueOrThrow(inputs::WingConfigurations(coeffs, wings));

  sysid::LiftDragFitOptions fit_options;
  fit_options.rho_kg_per_m3 = options.rho;
  fit_options.method = options.method;
  // The paper's Nelder–Mead is reported against the Ceres optimum so the
  // operator sees both objectives.
  fit_options.cross_check =
      options.cross_check || options.method == sysid::LiftDragMethod::kNelderMead;
  const sysid::LiftDragFit fit = FitOrThrow(
      sysid::FitLiftDragCoefficients(configs, wings.Geometries(), fit_options), options.coeffs);

  json out;
  out["command"] = "sysid wing";
  out["coeffs"] = options.coeffs;
  out["geometry"] = options.geometry;
  out.update(LiftDragFitJson(fit, coeffs.Lines(), LiftDragMethodName(options.method)));
  const models::LiftDragSummary peaks = models::SummarizeLiftDrag(fit.coefficients());

  fmt::print("samara sysid wing: {} ({}, {} in {}), rho = {} kg/m³\n", options.coeffs,
             Counted(fit.n, "configuration"), Counted(wings.wings.size(), "wing"), options.geometry,
             fit.rho_kg_per_m3);
  fmt::print("method: {}\n", fit.method);
  fmt::print("{}", FormatParameterTable({{"C_L0", fit.C_L0.value, fit.C_L0.se, "-"},
                                         {"C_L1", fit.C_L1.value, fit.C_L1.se, "-"},
                                         {"C_D0", fit.C_D0.value, fit.C_D0.se, "-"},
                                         {"C_D1", fit.C_D1.value, fit.C_D1.se, "-"}}));
  fmt::print("  RMSE C_T: {} N·s², RMSE C_Q: {} N·m·s²\n", FormatSe(fit.rmse_C_T),
             FormatSe(fit.rmse_C_Q));
  fmt::print("  objective (Eq. 21): {} ({})\n", FormatValue(fit.objective),
             LiftDragMethodName(options.method));
  if (fit.cross_check) {
    const sysid::LiftDragCrossCheck& check = *fit.cross_check;
    fmt::print("  objective (Eq. 21): {} ({}, cross-check: C_L0 {}, C_L1 {}, C_D0 {}, C_D1 {})\n",
               FormatValue(check.objective), LiftDragMethodName(check.method),
               FormatValue(check.coefficients.C_L0), FormatValue(check.coefficients.C_L1),
               FormatValue(check.coefficients.C_D0), FormatValue(check.coefficients.C_D1));
  }
  auto peak = [](double value, double alpha_rad) {
    return std::isfinite(value)
               ? fmt::format("{} at {:.1f} deg", FormatValue(value), RadToDeg(alpha_rad))
               : std::string("unbounded (C_D reaches 0)");
  };
  fmt::print("  peak C_L {}; max C_L/C_D {}; max C_L^1.5/C_D {}\n",
             peak(peaks.peak_C_L, peaks.alpha_peak_C_L_rad),
             peak(peaks.max_glide_ratio, peaks.alpha_max_glide_ratio_rad),
             peak(peaks.max_power_factor, peaks.alpha_max_power_factor_rad));
  for (const sysid::QuantityRange& r : fit.data_range) {
    fmt::print("  data range {}: {} to {} {}\n", r.quantity, FormatValue(r.min), FormatValue(r.max),
               r.unit);
  }
  if (fit.outlier_configs.empty()) {
    fmt::print("  outliers (normalized residual > 3 SD): none\n");
  } else {
    fmt::print("  outliers (normalized residual > 3 SD), check these configurations:\n");
    for (int i : fit.outlier_configs) {
      const sysid::ConfigurationPrediction& p = fit.configs.at(i);
      fmt::print("    {}:{}  config {}  C_T residual {:+.3g} N·s², C_Q residual {:+.3g} N·m·s²\n",
                 options.coeffs, coeffs.rows.at(i).line, p.config, p.C_T_residual, p.C_Q_residual);
    }
  }
  fmt::print("{}", IdentificationSummary(fit.identification));
  FinishFit(std::move(out), fit.identification, options.json, options.coeffs);
}

void SetupWing(CLI::App& sysid) {
  auto o = std::make_shared<WingOptions>();
  CommandSpec cmd(sysid, "wing",
                  "lift/drag coefficients C_L0, C_L1, C_D0, C_D1 from the C_T, C_Q of many "
                  "configurations (Eq. 21)");
  cmd.Input("--coeffs", &o->coeffs,
            "CSV with config,wing,beta_deg,C_T,C_Q and optionally C_T_se,C_Q_se (what "
            "`sysid ctcq --out` writes; the SEs shape the reported covariance)");
  cmd.Input("--geometry", &o->geometry,
            "CSV with wing,r,chord (m): stations of each wing, root to tip");
  cmd.AirDensity(&o->rho);
  cmd.Method(&o->method,
             "solver: ceres (Levenberg–Marquardt) or nelder-mead (the paper's; also reports the "
             "Ceres objective)",
             kLiftDragMethods, "ceres");
  cmd.app()->add_flag("--cross-check", o->cross_check,
                      "also solve with the other method and report its objective");
  cmd.Json(&o->json);
  cmd.Run([o] { RunWing(*o); });
}

// ---------------------------------------------------------------- motor

// The options of a command that fits one table: motor, tare.
struct TableFitOptions {
  std::string input;
  std::string json;
};

void RunMotor(const TableFitOptions& options) {
  const auto data = ValueOrThrow(inputs::LoadMotorPoints(options.input));
  const sysid::MotorFit fit = FitOrThrow(sysid::FitMotorConstants(data.points), options.input);
  fmt::print("samara sysid motor: {} ({} points)\nmethod: {}\n", options.input, fit.n, fit.method);
  FinishTableFit(
      CommandJson("sysid motor", options.input, MotorFitJson(fit, data.lines, options.input)),
      options.input,
      {{"k_m", fit.k_m.value, fit.k_m.se, "V·s/rad"}, {"R_m", fit.R_m.value, fit.R_m.se, "Ω"}},
      {{"omega", "rad/s", &fit.omega, data.lines}}, fit.identification, options.json);
}

void SetupMotor(CLI::App& sysid) {
  auto o = std::make_shared<TableFitOptions>();
  CommandSpec cmd(sysid, "motor",
                  "DC motor constants k_m, R_m from steady states u_m = i R_m + k_m omega");
  cmd.Input("--input", &o->input, "CSV with u_m,current,omega (V, A, rad/s)");
  cmd.Json(&o->json, "write the results as JSON (the --motor input of `sysid prop`)");
  cmd.Run([o] { RunMotor(*o); });
}

// ---------------------------------------------------------------- tare


void RunTare(const TableFitOptions& options) {
  const auto data = ValueOrThrow(inputs::LoadTarePoints(options.input));
  const sysid::PlatformDragFit fit = FitOrThrow(sysid::FitPlatformDrag(data.points), options.input);
  fmt::print("samara sysid tare: {} ({} points)\nmethod: {}\n", options.input, fit.n, fit.method);
  FinishTableFit(
      CommandJson("sysid tare", options.input, TareFitJson(fit, data.lines, options.input)),
      options.input, {{"k_d", fit.k_d.value, fit.k_d.se, "N·m·s²"}},
      {{"torque", "N·m", &fit.torque, data.lines}}, fit.identification, options.json);
}

void SetupTare(CLI::App& sysid) {
  auto o = std::make_shared<TableFitOptions>();
  CommandSpec cmd(sysid, "tare",
                  "platform drag k_d of the propeller turntable spun without propellers");
  cmd.Input("--input", &o->input, "CSV with omega,torque (rad/s, N·m; the cell's vertical torque)");
  cmd.Json(&o->json);
  cmd.Run([o] { RunTare(*o); });
}

// ---------------------------------------------------------------- prop

struct PropOptions {
  std::string input;
  std::string motor;
  std::string json;
  double radius = 0.0;
  double rho = models::kAirDensity20C;
  sysid::PropellerMethod method = sysid::PropellerMethod::kCeres;
};

// The points of one form, with a hint when a column is missing because the
// file is of the other form (a common mix-up: omega measured but --motor
// given, or the reverse).
template <typename Points>
Points PropPointsOrThrow(Result<Points> points, bool with_motor) {
  if (points.status().code() == StatusCode::kNotFound) {
    const char* hint = with_motor
                           ? " (with --motor the columns are u_m,v_s,thrust[,omega])"
                           : " (without --motor the columns are omega,v_s,thrust[,torque]; pass "
                             "--motor motor.json to fit against the supply voltage u_m)";
    throw CommandError{points.status().message() + hint};
  }
  return ValueOrThrow(std::move(points));
}

sysid::PropellerFitOptions PropFitOptions(const PropOptions& options) {
  sysid::PropellerFitOptions fit_options;
  fit_options.spec = {options.radius, options.rho};
  fit_options.method = options.method;
  return fit_options;
}

void PrintPropHeader(const PropOptions& options, int n, const std::string& method) {
  fmt::print("samara sysid prop: {} ({} points), r_p = {} m, rho = {} kg/m³\n", options.input, n,
             options.radius, options.rho);
  fmt::print("method: {}\n", method);
  fmt::print(
      "model: t_p = c1 w² (c2 - X - S), tau_p = c3 w² + r_p t_p (kappa_p X + S), "
      "a = c1/(4 pi rho r_p^4) (docs/models.md §5; r_p not absorbed into c1)\n");
}

void RunPropWithMotor(const PropOptions& options, const CsvTable& table) {
  const models::MotorConstants motor = ValueOrThrow(inputs::LoadMotorModel(options.motor));
  const auto data = PropPointsOrThrow(inputs::LoadMotorPropellerPoints(table), true);
  const sysid::MotorPropellerFit fit = FitOrThrow(
      sysid::FitMotorPropeller(data.points, motor, PropFitOptions(options)), options.input);

  json out = CommandJson("sysid prop", options.input,
                         MotorPropellerFitJson(fit, data.lines, options.input));
  out["motor_file"] = options.motor;
  std::vector<ResidualSeries> series = {{"thrust", "N", &fit.thrust, data.lines}};
  if (fit.omega) series.push_back({"omega", "rad/s", &*fit.omega, data.lines});

  PrintPropHeader(options, fit.n, fit.method);
  fmt::print("motor: k_m = {} V·s/rad, R_m = {} Ω (from {})\n",
             FormatValue(fit.motor.k_m_V_s_per_rad), FormatValue(fit.motor.R_m_ohm), options.motor);
  FinishTableFit(std::move(out), options.input,
                 {{"c1", fit.c1.value, fit.c1.se, "N·s²"},
                  {"c2", fit.c2.value, fit.c2.se, "-"},
                  {"c3", fit.c3.value, fit.c3.se, "N·m·s²"},
                  {"kappa_p", fit.kappa_p.value, fit.kappa_p.se, "-"}},
                 series, fit.identification, options.json);
}

void RunPropWithoutMotor(const PropOptions& options, const CsvTable& table) {
  const auto data = PropPointsOrThrow(inputs::LoadPropellerPoints(table), false);
  const sysid::PropellerFit fit =
      FitOrThrow(sysid::FitPropeller(data.points, PropFitOptions(options)), options.input);

  std::vector<ParameterLine> parameters = {{"c1", fit.c1.value, fit.c1.se, "N·s²"},
                                           {"c2", fit.c2.value, fit.c2.se, "-"}};
  if (fit.c3) parameters.push_back({"c3", fit.c3->value, fit.c3->se, "N·m·s²"});
  if (fit.kappa_p) parameters.push_back({"kappa_p", fit.kappa_p->value, fit.kappa_p->se, "-"});
  std::vector<ResidualSeries> series = {{"thrust", "N", &fit.thrust, data.lines}};
  if (fit.torque) series.push_back({"torque", "N·m", &*fit.torque, data.lines});

  PrintPropHeader(options, fit.n, fit.method);
  FinishTableFit(
      CommandJson("sysid prop", options.input, PropellerFitJson(fit, data.lines, options.input)),
      options.input, parameters, series, fit.identification, options.json,
      fit.c3 ? "" : "  (no torque column: c3 and kappa_p are not identifiable)\n");
}

void RunProp(const PropOptions& options) {
  // The table first, then (with --motor) the motor file: a missing input is
  // reported in that order.
  const CsvTable table = ValueOrThrow(CsvTable::ReadFile(options.input));
  if (options.motor.empty()) {
    RunPropWithoutMotor(options, table);
  } else {
    RunPropWithMotor(options, table);
  }
}

void SetupProp(CLI::App& sysid) {
  auto o = std::make_shared<PropOptions>();
  CommandSpec cmd(sysid, "prop",
                  "propeller coefficients c1, c2, c3, kappa_p (Eqs. 22–25), motor-driven with "
                  "--motor, else from measured speed");
  cmd.Input("--input", &o->input,
            "CSV: with --motor u_m,v_s,thrust[,omega] (V, m/s, N, rad/s); without it "
            "omega,v_s,thrust[,torque] (rad/s, m/s, N, N·m)");
  cmd.OptionalInput("--motor", &o->motor, "motor JSON written by `samara sysid motor --json`");
  cmd.Quantity("--radius", &o->radius, "propeller radius r_p, m", Sign::kPositive, ranges::kRadius)
      ->required();
  cmd.AirDensity(&o->rho);
  cmd.Method(&o->method, "solver: ceres or nelder-mead", kPropellerMethods, "ceres");
  cmd.Json(&o->json, "write the results as JSON (the --prop input of `samara model prop`)");
  cmd.Run([o] { RunProp(*o); });
}

}  // namespace

void AddSysidCommands(CLI::App& app) {
  CLI::App* sysid = app.add_subcommand(
      "sysid", "identify model parameters from bench data (CSV in; summary out, --json FILE)");
  sysid->require_subcommand(1);
  SetupCtcq(*sysid);
  SetupWing(*sysid);
  SetupMotor(*sysid);
  SetupTare(*sysid);
  SetupProp(*sysid);
}

}  // namespace samara::cli
