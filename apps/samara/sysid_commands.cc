// samara sysid ctcq|wing|motor|tare|prop — identification from bench CSV
// files (CLI.md, "Identification"). Each command reads and checks its
// columns (errors name file:line and column), runs the lib/sysid solver,
// prints an operator's summary and writes the JSON contract with --json.
#include <cmath>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "apps/samara/command_io.h"
#include "apps/samara/commands.h"
#include "apps/samara/exit_codes.h"
#include "apps/samara/fit_json.h"
#include "apps/samara/json_output.h"
#include "apps/samara/sysid_cli_support.h"
#include "apps/samara/sysid_inputs.h"
#include "lib/common/csv_reader.h"
#include "lib/common/csv_writer.h"
#include "lib/common/text.h"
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

// Pitch must stay clear of ±90°, where the wing model has no meaning.
constexpr double kMaxPitchDeg = 90.0;

// The CSV lines of rows [0, n) of `table`, for residual reports.
std::vector<int> AllLines(const CsvTable& table) {
  std::vector<int> lines(table.num_rows());
  for (std::size_t row = 0; row < table.num_rows(); ++row) lines[row] = table.line(row);
  return lines;
}

void CheckPitchOrThrow(const CsvTable& table, const std::vector<double>& beta_deg) {
  for (std::size_t row = 0; row < beta_deg.size(); ++row) {
    if (!(std::abs(beta_deg[row]) < kMaxPitchDeg)) {
      ThrowIfError(table.CellError(
          StatusCode::kOutOfRange, row, "beta_deg",
          fmt::format("pitch {} deg is outside (-90, 90) deg", beta_deg[row])));
    }
  }
}

// A checked numeric column whose every value is also plausible (README,
// "Input ranges"): 1e308 in one cell is refused naming file:line and column.
std::vector<double> RangedColumnOrThrow(const CsvTable& table, const char* name,
                                        ColumnCheck checks, const PlausibleRange& range) {
  std::vector<double> values = ColumnOrThrow(table, name, checks);
  ThrowIfError(CheckRange(table, name, values, range));
  return values;
}

std::optional<std::vector<double>> OptionalRangedColumnOrThrow(const CsvTable& table,
                                                               const char* name,
                                                               ColumnCheck checks,
                                                               const PlausibleRange& range) {
  std::optional<std::vector<double>> values = ValueOrThrow(table.OptionalColumn(name, checks));
  if (values) ThrowIfError(CheckRange(table, name, *values, range));
  return values;
}

// ---------------------------------------------------------------- ctcq

struct CtcqOptions {
  std::string points;
  std::string out;
  std::string json;
};

void RunCtcq(const CtcqOptions& options) {
  const CsvTable table = ReadCsvOrThrow(options.points);
  const auto config = ValueOrThrow(table.RequireStringColumn("config"));
  const auto wing = ValueOrThrow(table.RequireStringColumn("wing"));
  const auto beta_deg = ColumnOrThrow(table, "beta_deg", ColumnCheck::kFinite);
  const auto omega = RangedColumnOrThrow(table, "omega", ColumnCheck::kNonNegative, ranges::kOmega);
  const auto thrust = RangedColumnOrThrow(table, "thrust", ColumnCheck::kFinite, ranges::kThrust);
  const auto torque = RangedColumnOrThrow(table, "torque", ColumnCheck::kFinite, ranges::kTorque);
  CheckPitchOrThrow(table, beta_deg);

  // Group rows by config in order of first appearance; a config's rows must
  // agree on wing and pitch.
  struct Group {
    std::vector<std::size_t> rows;
  };
  std::vector<Group> groups;
  std::map<std::string, std::size_t> index;
  for (std::size_t row = 0; row < table.num_rows(); ++row) {
    auto [it, inserted] = index.try_emplace(config[row], groups.size());
    if (inserted) {
      groups.push_back({});
    } else {
      const std::size_t first = groups[it->second].rows.front();
      if (wing[row] != wing[first]) {
        ThrowIfError(table.CellError(
            StatusCode::kInvalidArgument, row, "wing",
            fmt::format("config '{}' is wing '{}' on line {}, not '{}'", config[row], wing[first],
                        table.line(first), wing[row])));
      }
      if (beta_deg[row] != beta_deg[first]) {
        ThrowIfError(table.CellError(
            StatusCode::kInvalidArgument, row, "beta_deg",
            fmt::format("config '{}' has pitch {} deg on line {}, not {}", config[row],
                        beta_deg[first], table.line(first), beta_deg[row])));
      }
    }
    groups[it->second].rows.push_back(row);
  }

  json out;
  out["command"] = "sysid ctcq";
  out["input"] = options.points;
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
  for (const Group& group : groups) {
    const std::size_t first = group.rows.front();
    const std::string& name = config[first];
    if (group.rows.size() < 2) {
      throw CommandError{fmt::format(
          "{}: config '{}' has 1 point (line {}); C_T and C_Q need at least 2 speeds",
          table.source(), name, table.line(first))};
    }
    std::vector<sysid::ThrustTorquePoint> points;
    std::vector<int> lines;
    for (std::size_t row : group.rows) {
      points.push_back({omega[row], thrust[row], torque[row]});
      lines.push_back(table.line(row));
    }
    Result<sysid::ThrustTorqueFit> result = sysid::FitThrustTorqueCoefficients(points);
    ThrowIfFitError(
        WithSource(result.status(), fmt::format("{}: config '{}'", table.source(), name)));
    const sysid::ThrustTorqueFit& fit = *result;
    method = fit.method;
    all.covariance = fit.identification.covariance;
    if (!fit.identification.identified()) {
      failures.push_back(fmt::format("config '{}': {}", name, fit.identification.reason));
    }

    json entry = CtcqConfigJson(name, wing[first], beta_deg[first], fit, lines, table.source());
    ResidualReport report(table.source());
    report.Add({"thrust", "N", &fit.thrust, lines});
    report.Add({"torque", "N·m", &fit.torque, lines});
    for (json outlier : entry["outliers"]) {
      outlier["config"] = name;
      all_outliers.push_back(std::move(outlier));
    }
    if (report.num_outliers() > 0) {
      outlier_text += fmt::format("  config {}:\n{}", name, report.Summary());
    }
    configs.push_back(std::move(entry));

    rows.push_back({name, wing[first], FormatValue(beta_deg[first]), std::to_string(fit.n),
                    FormatValue(fit.C_T.value), FormatSe(fit.C_T.se), FormatValue(fit.C_Q.value),
                    FormatSe(fit.C_Q.se), FormatSe(fit.thrust.rmse), FormatSe(fit.torque.rmse)});
    csv.Add(name).Add(wing[first]).Add(beta_deg[first]).Add(fit.C_T.value).Add(fit.C_T.se);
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
  DataRangeToJson({sysid::RangeOf("omega", "rad/s", omega)}, &out);

  fmt::print("samara sysid ctcq: {} ({}, {})\n", options.points, Counted(table.num_rows(), "point"),
             Counted(groups.size(), "configuration"));
  fmt::print("method: {} (T = C_T Omega^2, Q = C_Q Omega^2)\n", method);
  fmt::print("{}", FormatTextTable({"config", "wing", "beta_deg", "n", "C_T (N·s²)", "SE",
                                    "C_Q (N·m·s²)", "SE", "RMSE T (N)", "RMSE Q (N·m)"},
                                   rows,
                                   {false, false, true, true, true, true, true, true, true, true}));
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
  auto options = std::make_shared<CtcqOptions>();
  CLI::App* cmd = sysid.add_subcommand(
      "ctcq", "thrust and torque coefficients C_T, C_Q of each wing configuration");
  cmd->add_option("--points", options->points,
                  "CSV of averaged points: config,wing,beta_deg,omega,thrust,torque "
                  "(rad/s, N, N·m)")
      ->required();
  cmd->add_option("--out", options->out,
                  "write config,wing,beta_deg,C_T,C_T_se,C_Q,C_Q_se,n as CSV (the input of "
                  "`sysid wing --coeffs`)");
  cmd->add_option("--json", options->json, "write the results as JSON");
  DeclareFiles(cmd, {"--points"}, {"--out", "--json"}).Run([options] { RunCtcq(*options); });
}

// ---------------------------------------------------------------- wing

const std::map<std::string, sysid::LiftDragMethod> kLiftDragMethods = {
    {"ceres", sysid::LiftDragMethod::kCeres},
    {"nelder-mead", sysid::LiftDragMethod::kNelderMead},
};

struct WingOptions {
  std::string coeffs;
  std::string geometry;
  std::string json;
  double rho = models::kAirDensity20C;
  sysid::LiftDragMethod method = sysid::LiftDragMethod::kCeres;
  bool cross_check = false;
};

void RunWing(const WingOptions& options) {
  const CsvTable table = ReadCsvOrThrow(options.coeffs);
  const auto config = ValueOrThrow(table.RequireStringColumn("config"));
  const auto wing = ValueOrThrow(table.RequireStringColumn("wing"));
  const auto beta_deg = ColumnOrThrow(table, "beta_deg", ColumnCheck::kFinite);
  const auto C_T = RangedColumnOrThrow(table, "C_T", ColumnCheck::kFinite, ranges::kThrustCoefficient);
  const auto C_Q = RangedColumnOrThrow(table, "C_Q", ColumnCheck::kFinite, ranges::kTorqueCoefficient);
  // The standard errors `sysid ctcq --out` writes shape the covariance.
  const auto C_T_se = OptionalRangedColumnOrThrow(table, "C_T_se", ColumnCheck::kNonNegative,
                                                  ranges::kThrustCoefficientSe);
  const auto C_Q_se = OptionalRangedColumnOrThrow(table, "C_Q_se", ColumnCheck::kNonNegative,
                                                  ranges::kTorqueCoefficientSe);
  if (C_T_se.has_value() != C_Q_se.has_value()) {
    ThrowIfError(table.MissingColumnError(C_T_se ? "C_Q_se" : "C_T_se"));
  }
  CheckPitchOrThrow(table, beta_deg);
  RequireRowsOrThrow(table, 3, "the lift/drag fit (4 parameters, 2 residuals per configuration)");

  const CsvTable geometry_table = ReadCsvOrThrow(options.geometry);
  const std::vector<LoadedWing> wings = ValueOrThrow(LoadWingGeometries(geometry_table));
  std::vector<models::WingGeometry> geometries;
  for (const LoadedWing& w : wings) geometries.push_back(w.geometry);

  std::vector<sysid::WingConfiguration> configs;
  std::map<std::string, std::size_t> seen;
  for (std::size_t row = 0; row < table.num_rows(); ++row) {
    bool known = false;
    for (const LoadedWing& w : wings) known |= w.geometry.name() == wing[row];
    if (!known) {
      ThrowIfError(table.CellError(StatusCode::kNotFound, row, "wing",
                                   fmt::format("no wing '{}' in {} (found: {})", wing[row],
                                               options.geometry, WingNames(wings))));
    }
    if (auto [it, inserted] = seen.try_emplace(config[row], row); !inserted) {
      ThrowIfError(table.CellError(StatusCode::kInvalidArgument, row, "config",
                                   fmt::format("config '{}' appears twice (first on line {})",
                                               config[row], table.line(it->second))));
    }
    configs.push_back({config[row], wing[row], DegToRad(beta_deg[row]), C_T[row], C_Q[row]});
    if (C_T_se) {
      configs.back().C_T_se = (*C_T_se)[row];
      configs.back().C_Q_se = (*C_Q_se)[row];
    }
  }

  sysid::LiftDragFitOptions fit_options;
  fit_options.rho_kg_per_m3 = options.rho;
  fit_options.method = options.method;
  // The paper's Nelder–Mead is reported against the Ceres optimum so the
  // operator sees both objectives.
  fit_options.cross_check =
      options.cross_check || options.method == sysid::LiftDragMethod::kNelderMead;
  Result<sysid::LiftDragFit> result =
      sysid::FitLiftDragCoefficients(configs, geometries, fit_options);
  ThrowIfFitError(WithSource(result.status(), options.coeffs));
  const sysid::LiftDragFit& fit = *result;

  json out;
  out["command"] = "sysid wing";
  out["coeffs"] = options.coeffs;
  out["geometry"] = options.geometry;
  out.update(LiftDragFitJson(fit, AllLines(table), LiftDragMethodName(options.method)));
  const models::LiftDragSummary peaks = models::SummarizeLiftDrag(fit.coefficients());

  fmt::print("samara sysid wing: {} ({}, {} in {}), rho = {} kg/m³\n", options.coeffs,
             Counted(fit.n, "configuration"), Counted(wings.size(), "wing"), options.geometry,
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
    fmt::print("  objective (Eq. 21): {} ({}, cross-check: C_L0 {}, C_L1 {}, C_D0 {}, C_D1 {})\n",
               FormatValue(fit.cross_check->objective),
               LiftDragMethodName(fit.cross_check->method),
               FormatValue(fit.cross_check->coefficients.C_L0),
               FormatValue(fit.cross_check->coefficients.C_L1),
               FormatValue(fit.cross_check->coefficients.C_D0),
               FormatValue(fit.cross_check->coefficients.C_D1));
  }
  auto peak = [](double value, double alpha_rad) {
    return std::isfinite(value) ? fmt::format("{} at {:.1f} deg", FormatValue(value), RadToDeg(alpha_rad))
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
                 options.coeffs, table.line(i), p.config, p.C_T_residual, p.C_Q_residual);
    }
  }
  fmt::print("{}", IdentificationSummary(fit.identification));
  FinishFit(std::move(out), fit.identification, options.json, options.coeffs);
}

void SetupWing(CLI::App& sysid) {
  auto options = std::make_shared<WingOptions>();
  CLI::App* cmd = sysid.add_subcommand(
      "wing", "lift/drag coefficients C_L0, C_L1, C_D0, C_D1 from the C_T, C_Q of many "
              "configurations (Eq. 21)");
  cmd->add_option("--coeffs", options->coeffs,
                  "CSV with config,wing,beta_deg,C_T,C_Q and optionally C_T_se,C_Q_se (what "
                  "`sysid ctcq --out` writes; the SEs shape the reported covariance)")
      ->required();
  cmd->add_option("--geometry", options->geometry,
                  "CSV with wing,r,chord (m): stations of each wing, root to tip")
      ->required();
  cmd->add_option("--rho", options->rho, "air density, kg/m³")
      ->check(PositiveFiniteNumber())
      ->check(PlausibleNumber(ranges::kAirDensity))
      ->capture_default_str();
  cmd->add_option("--method", options->method,
                  "solver: ceres (Levenberg–Marquardt) or nelder-mead (the paper's; also "
                  "reports the Ceres objective)")
      ->transform(CLI::CheckedTransformer(kLiftDragMethods, CLI::ignore_case)
                      .description("{ceres, nelder-mead}"))
      ->default_str("ceres");
  cmd->add_flag("--cross-check", options->cross_check,
                "also solve with the other method and report its objective");
  cmd->add_option("--json", options->json, "write the results as JSON");
  DeclareFiles(cmd, {"--coeffs", "--geometry"}, {"--json"}).Run([options] { RunWing(*options); });
}

// ---------------------------------------------------------------- motor

struct MotorOptions {
  std::string input;
  std::string json;
};

void RunMotor(const MotorOptions& options) {
  const CsvTable table = ReadCsvOrThrow(options.input);
  const auto u_m = RangedColumnOrThrow(table, "u_m", ColumnCheck::kFinite, ranges::kVoltage);
  const auto current = RangedColumnOrThrow(table, "current", ColumnCheck::kFinite, ranges::kCurrent);
  const auto omega = RangedColumnOrThrow(table, "omega", ColumnCheck::kNonNegative, ranges::kOmega);
  RequireRowsOrThrow(table, 3, "the motor fit (2 parameters)");
  std::vector<sysid::MotorPoint> points;
  for (std::size_t row = 0; row < table.num_rows(); ++row) {
    points.push_back({u_m[row], current[row], omega[row]});
  }
  Result<sysid::MotorFit> result = sysid::FitMotorConstants(points);
  ThrowIfFitError(WithSource(result.status(), options.input));
  const sysid::MotorFit& fit = *result;

  json out;
  out["command"] = "sysid motor";
  out["input"] = options.input;
  out.update(MotorFitJson(fit, AllLines(table), options.input));
  ResidualReport report(options.input);
  report.Add({"omega", "rad/s", &fit.omega, AllLines(table)});

  fmt::print("samara sysid motor: {} ({} points)\n", options.input, fit.n);
  fmt::print("method: {}\n", fit.method);
  fmt::print("{}", FormatParameterTable({{"k_m", fit.k_m.value, fit.k_m.se, "V·s/rad"},
                                         {"R_m", fit.R_m.value, fit.R_m.se, "Ω"}}));
  fmt::print("{}", report.Summary());
  fmt::print("{}", IdentificationSummary(fit.identification));
  FinishFit(std::move(out), fit.identification, options.json, options.input);
}

void SetupMotor(CLI::App& sysid) {
  auto options = std::make_shared<MotorOptions>();
  CLI::App* cmd = sysid.add_subcommand(
      "motor", "DC motor constants k_m, R_m from steady states u_m = i R_m + k_m omega");
  cmd->add_option("--input", options->input, "CSV with u_m,current,omega (V, A, rad/s)")
      ->required();
  cmd->add_option("--json", options->json,
                  "write the results as JSON (the --motor input of `sysid prop`)");
  DeclareFiles(cmd, {"--input"}, {"--json"}).Run([options] { RunMotor(*options); });
}

// ---------------------------------------------------------------- tare

struct TareOptions {
  std::string input;
  std::string json;
};

void RunTare(const TareOptions& options) {
  const CsvTable table = ReadCsvOrThrow(options.input);
  const auto omega = RangedColumnOrThrow(table, "omega", ColumnCheck::kNonNegative, ranges::kOmega);
  const auto torque = RangedColumnOrThrow(table, "torque", ColumnCheck::kFinite, ranges::kTorque);
  RequireRowsOrThrow(table, 2, "the platform-drag fit (1 parameter)");
  std::vector<sysid::TarePoint> points;
  for (std::size_t row = 0; row < table.num_rows(); ++row) {
    points.push_back({omega[row], torque[row]});
  }
  Result<sysid::PlatformDragFit> result = sysid::FitPlatformDrag(points);
  ThrowIfFitError(WithSource(result.status(), options.input));
  const sysid::PlatformDragFit& fit = *result;

  json out;
  out["command"] = "sysid tare";
  out["input"] = options.input;
  out.update(TareFitJson(fit, AllLines(table), options.input));
  ResidualReport report(options.input);
  report.Add({"torque", "N·m", &fit.torque, AllLines(table)});

  fmt::print("samara sysid tare: {} ({} points)\n", options.input, fit.n);
  fmt::print("method: {}\n", fit.method);
  fmt::print("{}", FormatParameterTable({{"k_d", fit.k_d.value, fit.k_d.se, "N·m·s²"}}));
  fmt::print("{}", report.Summary());
  fmt::print("{}", IdentificationSummary(fit.identification));
  FinishFit(std::move(out), fit.identification, options.json, options.input);
}

void SetupTare(CLI::App& sysid) {
  auto options = std::make_shared<TareOptions>();
  CLI::App* cmd = sysid.add_subcommand(
      "tare", "platform drag k_d of the propeller turntable spun without propellers");
  cmd->add_option("--input", options->input,
                  "CSV with omega,torque (rad/s, N·m; the cell's vertical torque)")
      ->required();
  cmd->add_option("--json", options->json, "write the results as JSON");
  DeclareFiles(cmd, {"--input"}, {"--json"}).Run([options] { RunTare(*options); });
}

// ---------------------------------------------------------------- prop

const std::map<std::string, sysid::PropellerMethod> kPropellerMethods = {
    {"ceres", sysid::PropellerMethod::kCeres},
    {"nelder-mead", sysid::PropellerMethod::kNelderMead},
};

struct PropOptions {
  std::string input;
  std::string motor;
  std::string json;
  double radius = 0.0;
  double rho = models::kAirDensity20C;
  sysid::PropellerMethod method = sysid::PropellerMethod::kCeres;
};

// The column a form needs, with a hint when the file looks like the other
// form (a common mix-up: omega measured but --motor given, or the reverse).
std::vector<double> PropColumnOrThrow(const CsvTable& table, const char* name, ColumnCheck checks,
                                      const PlausibleRange& range, bool with_motor) {
  Result<std::vector<double>> column = table.RequireColumn(name, checks);
  if (column.ok()) ThrowIfError(CheckRange(table, name, *column, range));
  if (column.status().code() == StatusCode::kNotFound) {
    const char* hint =
        with_motor ? " (with --motor the columns are u_m,v_s,thrust[,omega])"
                   : " (without --motor the columns are omega,v_s,thrust[,torque]; pass "
                     "--motor motor.json to fit against the supply voltage u_m)";
    throw CommandError{column.status().message() + hint};
  }
  return ValueOrThrow(std::move(column));
}

void PrintPropHeader(const PropOptions& options, int n, const std::string& method) {
  fmt::print("samara sysid prop: {} ({} points), r_p = {} m, rho = {} kg/m³\n", options.input, n,
             options.radius, options.rho);
  fmt::print("method: {}\n", method);
  fmt::print("model: t_p = c1 w² (c2 - X - S), tau_p = c3 w² + r_p t_p (kappa_p X + S), "
             "a = c1/(4 pi rho r_p^4) (MODELS.md §5; r_p not absorbed into c1)\n");
}

void RunPropWithMotor(const PropOptions& options, const CsvTable& table) {
  const models::MotorConstants motor =
      ValueOrThrow(MotorFromJson(ValueOrThrow(ReadJsonObject(options.motor)), options.motor));
  const auto u_m = PropColumnOrThrow(table, "u_m", ColumnCheck::kPositive, ranges::kVoltage, true);
  const auto v_s = PropColumnOrThrow(table, "v_s", ColumnCheck::kNonNegative, ranges::kFreeStream, true);
  const auto thrust = PropColumnOrThrow(table, "thrust", ColumnCheck::kFinite, ranges::kThrust, true);
  const auto omega =
      OptionalRangedColumnOrThrow(table, "omega", ColumnCheck::kPositive, ranges::kOmega);
  RequireRowsOrThrow(table, 5, "the motor-driven propeller fit (4 parameters)");
  std::vector<sysid::MotorPropellerPoint> points;
  for (std::size_t row = 0; row < table.num_rows(); ++row) {
    sysid::MotorPropellerPoint p{u_m[row], v_s[row], thrust[row], std::nullopt};
    if (omega) p.omega_rad_per_s = (*omega)[row];
    points.push_back(p);
  }
  sysid::PropellerFitOptions fit_options;
  fit_options.spec = {options.radius, options.rho};
  fit_options.method = options.method;
  Result<sysid::MotorPropellerFit> result =
      sysid::FitMotorPropeller(points, motor, fit_options);
  ThrowIfFitError(WithSource(result.status(), options.input));
  const sysid::MotorPropellerFit& fit = *result;

  json out;
  out["command"] = "sysid prop";
  out["input"] = options.input;
  out["motor_file"] = options.motor;
  const std::vector<int> lines = AllLines(table);
  out.update(MotorPropellerFitJson(fit, lines, options.input));
  ResidualReport report(options.input);
  report.Add({"thrust", "N", &fit.thrust, lines});
  if (fit.omega) report.Add({"omega", "rad/s", &*fit.omega, lines});

  PrintPropHeader(options, fit.n, fit.method);
  fmt::print("motor: k_m = {} V·s/rad, R_m = {} Ω (from {})\n",
             FormatValue(fit.motor.k_m_V_s_per_rad), FormatValue(fit.motor.R_m_ohm),
             options.motor);
  fmt::print("{}", FormatParameterTable({{"c1", fit.c1.value, fit.c1.se, "N·s²"},
                                         {"c2", fit.c2.value, fit.c2.se, "-"},
                                         {"c3", fit.c3.value, fit.c3.se, "N·m·s²"},
                                         {"kappa_p", fit.kappa_p.value, fit.kappa_p.se, "-"}}));
  fmt::print("{}", report.Summary());
  fmt::print("{}", IdentificationSummary(fit.identification));
  FinishFit(std::move(out), fit.identification, options.json, options.input);
}

void RunPropWithoutMotor(const PropOptions& options, const CsvTable& table) {
  const auto omega = PropColumnOrThrow(table, "omega", ColumnCheck::kPositive, ranges::kOmega, false);
  const auto v_s = PropColumnOrThrow(table, "v_s", ColumnCheck::kNonNegative, ranges::kFreeStream, false);
  const auto thrust = PropColumnOrThrow(table, "thrust", ColumnCheck::kFinite, ranges::kThrust, false);
  const auto torque =
      OptionalRangedColumnOrThrow(table, "torque", ColumnCheck::kFinite, ranges::kTorque);
  RequireRowsOrThrow(table, 3,
                     torque ? "the propeller fit (4 parameters, thrust and torque)"
                            : "the propeller fit (2 parameters)");
  std::vector<sysid::PropellerPoint> points;
  for (std::size_t row = 0; row < table.num_rows(); ++row) {
    sysid::PropellerPoint p{omega[row], v_s[row], thrust[row], std::nullopt};
    if (torque) p.torque_N_m = (*torque)[row];
    points.push_back(p);
  }
  sysid::PropellerFitOptions fit_options;
  fit_options.spec = {options.radius, options.rho};
  fit_options.method = options.method;
  Result<sysid::PropellerFit> result = sysid::FitPropeller(points, fit_options);
  ThrowIfFitError(WithSource(result.status(), options.input));
  const sysid::PropellerFit& fit = *result;

  json out;
  out["command"] = "sysid prop";
  out["input"] = options.input;
  std::vector<ParameterLine> parameters = {{"c1", fit.c1.value, fit.c1.se, "N·s²"},
                                           {"c2", fit.c2.value, fit.c2.se, "-"}};
  if (fit.c3) parameters.push_back({"c3", fit.c3->value, fit.c3->se, "N·m·s²"});
  if (fit.kappa_p) parameters.push_back({"kappa_p", fit.kappa_p->value, fit.kappa_p->se, "-"});
  const std::vector<int> lines = AllLines(table);
  out.update(PropellerFitJson(fit, lines, options.input));
  ResidualReport report(options.input);
  report.Add({"thrust", "N", &fit.thrust, lines});
  if (fit.torque) report.Add({"torque", "N·m", &*fit.torque, lines});

  PrintPropHeader(options, fit.n, fit.method);
  fmt::print("{}", FormatParameterTable(parameters));
  if (!fit.c3) fmt::print("  (no torque column: c3 and kappa_p are not identifiable)\n");
  fmt::print("{}", report.Summary());
  fmt::print("{}", IdentificationSummary(fit.identification));
  FinishFit(std::move(out), fit.identification, options.json, options.input);
}

void RunProp(const PropOptions& options) {
  const CsvTable table = ReadCsvOrThrow(options.input);
  if (options.motor.empty()) {
    RunPropWithoutMotor(options, table);
  } else {
    RunPropWithMotor(options, table);
  }
}

void SetupProp(CLI::App& sysid) {
  auto options = std::make_shared<PropOptions>();
  CLI::App* cmd = sysid.add_subcommand(
      "prop", "propeller coefficients c1, c2, c3, kappa_p (Eqs. 22–25), motor-driven with "
              "--motor, else from measured speed");
  cmd->add_option("--input", options->input,
                  "CSV: with --motor u_m,v_s,thrust[,omega] (V, m/s, N, rad/s); without it "
                  "omega,v_s,thrust[,torque] (rad/s, m/s, N, N·m)")
      ->required();
  cmd->add_option("--motor", options->motor, "motor JSON written by `samara sysid motor --json`");
  cmd->add_option("--radius", options->radius, "propeller radius r_p, m")
      ->required()
      ->check(PositiveFiniteNumber())
      ->check(PlausibleNumber(ranges::kRadius));
  cmd->add_option("--rho", options->rho, "air density, kg/m³")
      ->check(PositiveFiniteNumber())
      ->check(PlausibleNumber(ranges::kAirDensity))
      ->capture_default_str();
  cmd->add_option("--method", options->method, "solver: ceres or nelder-mead")
      ->transform(CLI::CheckedTransformer(kPropellerMethods, CLI::ignore_case)
                      .description("{ceres, nelder-mead}"))
      ->default_str("ceres");
  cmd->add_option("--json", options->json,
                  "write the results as JSON (the --prop input of `samara model prop`)");
  DeclareFiles(cmd, {"--input", "--motor"}, {"--json"}).Run([options] { RunProp(*options); });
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
