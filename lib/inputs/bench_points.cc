#include "lib/inputs/bench_points.h"

#include <cmath>
#include <map>
#include <numbers>
#include <utility>

#include <fmt/format.h>

#include "lib/inputs/ranges.h"

// `lhs` = the value of the Result `expr`, or return its Status.
#define INPUTS_ASSIGN_OR_RETURN(lhs, expr)              \
  auto lhs##_result = (expr);                           \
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

template <typename Loaded>
Result<Loaded> FromFile(const std::string& path, Result<Loaded> (*load)(const CsvTable&)) {
  Result<CsvTable> table = CsvTable::ReadFile(path);
  if (!table.ok()) return table.status();
  return load(*table);
}

// A numeric column of a bench CSV: what its values must satisfy and, when
// given, their plausible range; an optional column may be absent.
struct NumericColumn {
  const char* name;
  ColumnCheck check;
  const PlausibleRange* range = nullptr;
  bool optional = false;
};
// The values of each NumericColumn, nullopt for an absent optional one.
using Columns = std::vector<std::optional<std::vector<double>>>;

// Every column checked whole, its range too, before the next is read: the
// first error of a file is the one reported, whatever else is wrong.
Result<Columns> ReadColumns(const CsvTable& table, const std::vector<NumericColumn>& spec) {
  Columns columns;
  for (const NumericColumn& column : spec) {
    std::optional<std::vector<double>> values;
    if (column.optional) {
      Result<std::optional<std::vector<double>>> found =
          table.OptionalColumn(column.name, column.check);
      if (!found.ok()) return found.status();
      values = std::move(found).value();
    } else {
      Result<std::vector<double>> found = table.RequireColumn(column.name, column.check);
      if (!found.ok()) return found.status();
      values = std::move(found).value();
    }
    if (column.range != nullptr && values) {
      SAMARA_RETURN_IF_ERROR(CheckRange(table, column.name, *values, *column.range));
    }
    columns.push_back(std::move(values));
  }
  return columns;
}

double At(const Columns& columns, std::size_t column, std::size_t row) {
  return (*columns[column])[row];
}
std::optional<double> OptionalAt(const Columns& columns, std::size_t column, std::size_t row) {
  if (!columns[column]) return std::nullopt;
  return (*columns[column])[row];
}

// The points of a one-point-per-row table: `spec`'s columns, at least
// `min_rows` rows (`fit(columns)` names the fit that needs them), each row
// made a point by `make(columns, row)`.
template <typename Point, typename Fit, typename MakePoint>
Result<BenchPoints<Point>> LoadPoints(const CsvTable& table, const std::vector<NumericColumn>& spec,
                                      std::size_t min_rows, Fit fit, MakePoint make) {
  Result<Columns> columns = ReadColumns(table, spec);
  if (!columns.ok()) return columns.status();
  SAMARA_RETURN_IF_ERROR(RequireRows(table, min_rows, fit(*columns)));
  BenchPoints<Point> out{table.source(), {}, Lines(table)};
  for (std::size_t row = 0; row < table.num_rows(); ++row) {
    out.points.push_back(make(*columns, row));
  }
  return out;
}

// A fit whose row count does not depend on the columns present.
auto Needs(const char* fit) {
  return [fit](const Columns&) { return fit; };
}

double DegToRad(double degrees) { return degrees * std::numbers::pi / 180.0; }

}  // namespace

Status RequireRows(const CsvTable& table, std::size_t min_rows, const char* fit) {
  if (table.num_rows() >= min_rows) return Status::Ok();
  return InvalidArgumentError(fmt::format("{}: {} data row{}; {} needs at least {}", table.source(),
                                          table.num_rows(), table.num_rows() == 1 ? "" : "s", fit,
                                          min_rows));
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
  INPUTS_ASSIGN_OR_RETURN(columns,
                          ReadColumns(table, {{"beta_deg", ColumnCheck::kFinite},
                                              {"omega", ColumnCheck::kNonNegative, &ranges::kOmega},
                                              {"thrust", ColumnCheck::kFinite, &ranges::kThrust},
                                              {"torque", ColumnCheck::kFinite, &ranges::kTorque}}));
  const std::vector<double>& beta_deg = *columns[0];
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
                                           config[row], wing[first], table.line(first), wing[row]));
      }
      if (beta_deg[row] != beta_deg[first]) {
        return table.CellError(
            StatusCode::kInvalidArgument, row, "beta_deg",
            fmt::format("config '{}' has pitch {} deg on line {}, not {}", config[row],
                        beta_deg[first], table.line(first), beta_deg[row]));
      }
    }
    out.configs[group].points.push_back(
        {At(columns, 1, row), At(columns, 2, row), At(columns, 3, row)});
    out.configs[group].lines.push_back(table.line(row));
  }
  for (const CtcqConfiguration& c : out.configs) {
    if (c.points.size() < 2) {
      return InvalidArgumentError(
          fmt::format("{}: config '{}' has 1 point (line {}); C_T and C_Q need at least 2 speeds",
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
  // The standard errors `sysid ctcq --out` writes shape the covariance.
  INPUTS_ASSIGN_OR_RETURN(
      columns,
      ReadColumns(table,
                  {{"beta_deg", ColumnCheck::kFinite},
                   {"C_T", ColumnCheck::kFinite, &ranges::kThrustCoefficient},
                   {"C_Q", ColumnCheck::kFinite, &ranges::kTorqueCoefficient},
                   {"C_T_se", ColumnCheck::kNonNegative, &ranges::kThrustCoefficientSe, true},
                   {"C_Q_se", ColumnCheck::kNonNegative, &ranges::kTorqueCoefficientSe, true}}));
  if (columns[3].has_value() != columns[4].has_value()) {
    return table.MissingColumnError(columns[3] ? "C_Q_se" : "C_T_se");
  }
  SAMARA_RETURN_IF_ERROR(CheckPitch(table, *columns[0]));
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
    out.rows.push_back({config[row], wing[row], At(columns, 0, row), At(columns, 1, row),
                        At(columns, 2, row), OptionalAt(columns, 3, row),
                        OptionalAt(columns, 4, row), table.line(row)});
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
    configs.emplace_back(row.config, row.wing, DegToRad(row.beta_deg), row.C_T, row.C_Q, row.C_T_se,
                         row.C_Q_se);
  }
  return configs;
}

// ---------------------------------------------------------------- motor, tare

Result<BenchPoints<sysid::MotorPoint>> LoadMotorPoints(const CsvTable& table) {
  return LoadPoints<sysid::MotorPoint>(
      table,
      {{"u_m", ColumnCheck::kFinite, &ranges::kVoltage},
       {"current", ColumnCheck::kFinite, &ranges::kCurrent},
       {"omega", ColumnCheck::kNonNegative, &ranges::kOmega}},
      3, Needs("the motor fit (2 parameters)"), [](const Columns& c, std::size_t row) {
        return sysid::MotorPoint{At(c, 0, row), At(c, 1, row), At(c, 2, row)};
      });
}

Result<BenchPoints<sysid::MotorPoint>> LoadMotorPoints(const std::string& path) {
  return FromFile<BenchPoints<sysid::MotorPoint>>(path, LoadMotorPoints);
}

Result<BenchPoints<sysid::TarePoint>> LoadTarePoints(const CsvTable& table) {
  return LoadPoints<sysid::TarePoint>(table,
                                      {{"omega", ColumnCheck::kNonNegative, &ranges::kOmega},
                                       {"torque", ColumnCheck::kFinite, &ranges::kTorque}},
                                      2, Needs("the platform-drag fit (1 parameter)"),
                                      [](const Columns& c, std::size_t row) {
                                        return sysid::TarePoint{At(c, 0, row), At(c, 1, row)};
                                      });
}

Result<BenchPoints<sysid::TarePoint>> LoadTarePoints(const std::string& path) {
  return FromFile<BenchPoints<sysid::TarePoint>>(path, LoadTarePoints);
}

// ---------------------------------------------------------------- prop

Result<BenchPoints<sysid::PropellerPoint>> LoadPropellerPoints(const CsvTable& table) {
  return LoadPoints<sysid::PropellerPoint>(
      table,
      {{"omega", ColumnCheck::kPositive, &ranges::kOmega},
       {"v_s", ColumnCheck::kNonNegative, &ranges::kFreeStream},
       {"thrust", ColumnCheck::kFinite, &ranges::kThrust},
       {"torque", ColumnCheck::kFinite, &ranges::kTorque, true}},
      3,
      [](const Columns& c) {
        return c[3] ? "the propeller fit (4 parameters, thrust and torque)"
                    : "the propeller fit (2 parameters)";
      },
      [](const Columns& c, std::size_t row) {
        return sysid::PropellerPoint{At(c, 0, row), At(c, 1, row), At(c, 2, row),
                                     OptionalAt(c, 3, row)};
      });
}

Result<BenchPoints<sysid::MotorPropellerPoint>> LoadMotorPropellerPoints(const CsvTable& table) {
  return LoadPoints<sysid::MotorPropellerPoint>(
      table,
      {{"u_m", ColumnCheck::kPositive, &ranges::kVoltage},
       {"v_s", ColumnCheck::kNonNegative, &ranges::kFreeStream},
       {"thrust", ColumnCheck::kFinite, &ranges::kThrust},
       {"omega", ColumnCheck::kPositive, &ranges::kOmega, true}},
      5, Needs("the motor-driven propeller fit (4 parameters)"),
      [](const Columns& c, std::size_t row) {
        return sysid::MotorPropellerPoint{At(c, 0, row), At(c, 1, row), At(c, 2, row),
                                          OptionalAt(c, 3, row)};
      });
}

}  // namespace samara::inputs
