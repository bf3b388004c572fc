#include "lib/inputs/bench_points.h"

#include <cmath>
#include <map>
#include <numbers>
#include <utility>

#include <fmt/format.h>

#include "lib/inputs/ranges.h"

// `lhs` = the value of the Result `expr`, or return its Status.
#define INPUTS_ASSIGN_OR_RETURN(lhs, expr)        \
  auto lhs##_result = (expr);                     \
  if (!lhs##_result.ok()) return lhs##_result.status(); \
  auto lhs = std::move(lhs##_result).value()

namespace samara::inputs {
namespace {

// Pitch must stay clear of ±90°, where the wing model has no meaning.
constexpr double kMaxPitchDeg = 90.0;

Status CheckPitch(const CsvTable& table, const std::vector<double>& beta_deg) {
  for (std::size_t row = 0; row < beta_deg.size(); ++row) {
    if (!(std::abs(beta_deg[row]) < kMaxPitchDeg)) {
      return table.CellError(StatusCode::kOutOfRange, row, "beta_deg",
                             fmt::format("pitch {} deg is outside (-90, 90) deg", beta_deg[row]));
    }
  }
  return Status::Ok();
}

std::vector<int> Lines(const CsvTable& table) {
  std::vector<int> lines(table.num_rows());
  for (std::size_t row = 0; row < table.num_rows(); ++row) lines[row] = table.line(row);
  return lines;
}

template <typename Point>
Result<BenchPoints<Point>> FromFile(const std::string& path,
                                    Result<BenchPoints<Point>> (*load)(const CsvTable&)) {
  Result<CsvTable> table = CsvTable::ReadFile(path);
  if (!table.ok()) return table.status();
  return load(*table);
}

double DegToRad(double degrees) { return degrees * std::numbers::pi / 180.0; }

}  // namespace

Status RequireRows(const CsvTable& table, std::size_t min_rows, const char* fit) {
  if (table.num_rows() >= min_rows) return Status::Ok();
  return InvalidArgumentError(fmt::format("{}: {} data row{}; {} needs at least {}",
                                          table.source(), table.num_rows(),
                                          table.num_rows() == 1 ? "" : "s", fit, min_rows));
}

// ---------------------------------------------------------------- ctcq

std::vector<double> CtcqPoints::Speeds() const {
  std::vector<double> omega;
  for (const CtcqConfiguration& c : configs) {
    for (const sysid::ThrustTorquePoint& p : c.points) omega.push_back(p.omega_rad_per_s);
  }
  return omega;
}

Result<CtcqPoints> LoadCtcqPoints(const CsvTable& table) {
  INPUTS_ASSIGN_OR_RETURN(config, table.RequireStringColumn("config"));
  INPUTS_ASSIGN_OR_RETURN(wing, table.RequireStringColumn("wing"));
  INPUTS_ASSIGN_OR_RETURN(beta_deg, table.RequireColumn("beta_deg", ColumnCheck::kFinite));
  INPUTS_ASSIGN_OR_RETURN(
      omega, RequireRangedColumn(table, "omega", ColumnCheck::kNonNegative, ranges::kOmega));
  INPUTS_ASSIGN_OR_RETURN(
      thrust, RequireRangedColumn(table, "thrust", ColumnCheck::kFinite, ranges::kThrust));
  INPUTS_ASSIGN_OR_RETURN(
      torque, RequireRangedColumn(table, "torque", ColumnCheck::kFinite, ranges::kTorque));
  SAMARA_RETURN_IF_ERROR(CheckPitch(table, beta_deg));

  // Rows grouped by config in order of first appearance; a config's rows
  // must agree on wing and pitch.
  CtcqPoints out;
  out.source = table.source();
  out.num_rows = table.num_rows();
  std::map<std::string, std::size_t> index;
  std::vector<std::size_t> first_row;
  for (std::size_t row = 0; row < table.num_rows(); ++row) {
    const auto found = index.find(config[row]);
    std::size_t group = 0;
    if (found == index.end()) {
      group = out.configs.size();
      index.emplace(config[row], group);
      first_row.push_back(row);
      out.configs.push_back({config[row], wing[row], beta_deg[row], {}, {}});
    } else {
      group = found->second;
      const std::size_t first = first_row[group];
      if (wing[row] != wing[first]) {
        return table.CellError(StatusCode::kInvalidArgument, row, "wing",
                               fmt::format("config '{}' is wing '{}' on line {}, not '{}'",
                                           config[row], wing[first], table.line(first),
                                           wing[row]));
      }
      if (beta_deg[row] != beta_deg[first]) {
        return table.CellError(StatusCode::kInvalidArgument, row, "beta_deg",
                               fmt::format("config '{}' has pitch {} deg on line {}, not {}",
                                           config[row], beta_deg[first], table.line(first),
                                           beta_deg[row]));
      }
    }
    out.configs[group].points.push_back({omega[row], thrust[row], torque[row]});
    out.configs[group].lines.push_back(table.line(row));
  }
  for (const CtcqConfiguration& c : out.configs) {
    if (c.points.size() < 2) {
      return InvalidArgumentError(fmt::format(
          "{}: config '{}' has 1 point (line {}); C_T and C_Q need at least 2 speeds",
          table.source(), c.config, c.lines.front()));
    }
  }
  return out;
}

Result<CtcqPoints> LoadCtcqPoints(const std::string& path) {
  Result<CsvTable> table = CsvTable::ReadFile(path);
  if (!table.ok()) return table.status();
  return LoadCtcqPoints(*table);
}

// ---------------------------------------------------------------- wing

std::vector<int> CoefficientTable::Lines() const {
  std::vector<int> lines;
  for (const CoefficientRow& row : rows) lines.push_back(row.line);
  return lines;
}

Result<CoefficientTable> LoadCoefficients(const CsvTable& table) {
  INPUTS_ASSIGN_OR_RETURN(config, table.RequireStringColumn("config"));
  INPUTS_ASSIGN_OR_RETURN(wing, table.RequireStringColumn("wing"));
  INPUTS_ASSIGN_OR_RETURN(beta_deg, table.RequireColumn("beta_deg", ColumnCheck::kFinite));
  INPUTS_ASSIGN_OR_RETURN(C_T, RequireRangedColumn(table, "C_T", ColumnCheck::kFinite,
                                                   ranges::kThrustCoefficient));
  INPUTS_ASSIGN_OR_RETURN(C_Q, RequireRangedColumn(table, "C_Q", ColumnCheck::kFinite,
                                                   ranges::kTorqueCoefficient));
  // The standard errors `sysid ctcq --out` writes shape the covariance.
  INPUTS_ASSIGN_OR_RETURN(C_T_se, OptionalRangedColumn(table, "C_T_se", ColumnCheck::kNonNegative,
                                                       ranges::kThrustCoefficientSe));
  INPUTS_ASSIGN_OR_RETURN(C_Q_se, OptionalRangedColumn(table, "C_Q_se", ColumnCheck::kNonNegative,
                                                       ranges::kTorqueCoefficientSe));
  if (C_T_se.has_value() != C_Q_se.has_value()) {
    return table.MissingColumnError(C_T_se ? "C_Q_se" : "C_T_se");
  }
  SAMARA_RETURN_IF_ERROR(CheckPitch(table, beta_deg));
  SAMARA_RETURN_IF_ERROR(
      RequireRows(table, 3, "the lift/drag fit (4 parameters, 2 residuals per configuration)"));

  CoefficientTable out;
  out.source = table.source();
  std::map<std::string, std::size_t> seen;
  for (std::size_t row = 0; row < table.num_rows(); ++row) {
    const auto first = seen.emplace(config[row], row);
    if (!first.second) {
      return table.CellError(StatusCode::kInvalidArgument, row, "config",
                             fmt::format("config '{}' appears twice (first on line {})",
                                         config[row], table.line(first.first->second)));
    }
    CoefficientRow r{config[row], wing[row], beta_deg[row], C_T[row], C_Q[row],
                     std::nullopt, std::nullopt, table.line(row)};
    if (C_T_se) {
      r.C_T_se = (*C_T_se)[row];
      r.C_Q_se = (*C_Q_se)[row];
    }
    out.rows.push_back(std::move(r));
  }
  return out;
}

Result<CoefficientTable> LoadCoefficients(const std::string& path) {
  Result<CsvTable> table = CsvTable::ReadFile(path);
  if (!table.ok()) return table.status();
  return LoadCoefficients(*table);
}

Result<std::vector<sysid::WingConfiguration>> WingConfigurations(
    const CoefficientTable& coefficients, const WingGeometryTable& geometry) {
  std::vector<sysid::WingConfiguration> configs;
  for (const CoefficientRow& row : coefficients.rows) {
    if (geometry.Find(row.wing) == nullptr) {
      // As CsvTable::CellError words it.
      return NotFoundError(fmt::format("{}:{}: column 'wing': no wing '{}' in {} (found: {})",
                                       coefficients.source, row.line, row.wing, geometry.source,
                                       geometry.Names()));
    }
    configs.emplace_back(row.config, row.wing, DegToRad(row.beta_deg), row.C_T, row.C_Q,
                         row.C_T_se, row.C_Q_se);
  }
  return configs;
}

// ---------------------------------------------------------------- motor, tare

Result<BenchPoints<sysid::MotorPoint>> LoadMotorPoints(const CsvTable& table) {
  INPUTS_ASSIGN_OR_RETURN(
      u_m, RequireRangedColumn(table, "u_m", ColumnCheck::kFinite, ranges::kVoltage));
  INPUTS_ASSIGN_OR_RETURN(
      current, RequireRangedColumn(table, "current", ColumnCheck::kFinite, ranges::kCurrent));
  INPUTS_ASSIGN_OR_RETURN(
      omega, RequireRangedColumn(table, "omega", ColumnCheck::kNonNegative, ranges::kOmega));
  SAMARA_RETURN_IF_ERROR(RequireRows(table, 3, "the motor fit (2 parameters)"));
  BenchPoints<sysid::MotorPoint> out{table.source(), {}, Lines(table)};
  for (std::size_t row = 0; row < table.num_rows(); ++row) {
    out.points.push_back({u_m[row], current[row], omega[row]});
  }
  return out;
}

Result<BenchPoints<sysid::MotorPoint>> LoadMotorPoints(const std::string& path) {
  return FromFile<sysid::MotorPoint>(path, LoadMotorPoints);
}

Result<BenchPoints<sysid::TarePoint>> LoadTarePoints(const CsvTable& table) {
  INPUTS_ASSIGN_OR_RETURN(
      omega, RequireRangedColumn(table, "omega", ColumnCheck::kNonNegative, ranges::kOmega));
  INPUTS_ASSIGN_OR_RETURN(
      torque, RequireRangedColumn(table, "torque", ColumnCheck::kFinite, ranges::kTorque));
  SAMARA_RETURN_IF_ERROR(RequireRows(table, 2, "the platform-drag fit (1 parameter)"));
  BenchPoints<sysid::TarePoint> out{table.source(), {}, Lines(table)};
  for (std::size_t row = 0; row < table.num_rows(); ++row) {
    out.points.push_back({omega[row], torque[row]});
  }
  return out;
}

Result<BenchPoints<sysid::TarePoint>> LoadTarePoints(const std::string& path) {
  return FromFile<sysid::TarePoint>(path, LoadTarePoints);
}

// ---------------------------------------------------------------- prop

Result<BenchPoints<sysid::PropellerPoint>> LoadPropellerPoints(const CsvTable& table) {
  INPUTS_ASSIGN_OR_RETURN(
      omega, RequireRangedColumn(table, "omega", ColumnCheck::kPositive, ranges::kOmega));
  INPUTS_ASSIGN_OR_RETURN(
      v_s, RequireRangedColumn(table, "v_s", ColumnCheck::kNonNegative, ranges::kFreeStream));
  INPUTS_ASSIGN_OR_RETURN(
      thrust, RequireRangedColumn(table, "thrust", ColumnCheck::kFinite, ranges::kThrust));
  INPUTS_ASSIGN_OR_RETURN(
      torque, OptionalRangedColumn(table, "torque", ColumnCheck::kFinite, ranges::kTorque));
  SAMARA_RETURN_IF_ERROR(RequireRows(table, 3,
                                     torque ? "the propeller fit (4 parameters, thrust and torque)"
                                            : "the propeller fit (2 parameters)"));
  BenchPoints<sysid::PropellerPoint> out{table.source(), {}, Lines(table)};
  for (std::size_t row = 0; row < table.num_rows(); ++row) {
    sysid::PropellerPoint p{omega[row], v_s[row], thrust[row], std::nullopt};
    if (torque) p.torque_N_m = (*torque)[row];
    out.points.push_back(p);
  }
  return out;
}

Result<BenchPoints<sysid::MotorPropellerPoint>> LoadMotorPropellerPoints(const CsvTable& table) {
  INPUTS_ASSIGN_OR_RETURN(
      u_m, RequireRangedColumn(table, "u_m", ColumnCheck::kPositive, ranges::kVoltage));
  INPUTS_ASSIGN_OR_RETURN(
      v_s, RequireRangedColumn(table, "v_s", ColumnCheck::kNonNegative, ranges::kFreeStream));
  INPUTS_ASSIGN_OR_RETURN(
      thrust, RequireRangedColumn(table, "thrust", ColumnCheck::kFinite, ranges::kThrust));
  INPUTS_ASSIGN_OR_RETURN(
      omega, OptionalRangedColumn(table, "omega", ColumnCheck::kPositive, ranges::kOmega));
  SAMARA_RETURN_IF_ERROR(RequireRows(table, 5, "the motor-driven propeller fit (4 parameters)"));
  BenchPoints<sysid::MotorPropellerPoint> out{table.source(), {}, Lines(table)};
  for (std::size_t row = 0; row < table.num_rows(); ++row) {
    sysid::MotorPropellerPoint p{u_m[row], v_s[row], thrust[row], std::nullopt};
    if (omega) p.omega_rad_per_s = (*omega)[row];
    out.points.push_back(p);
  }
  return out;
}

}  // namespace samara::inputs
