// The bench CSV files of the identification commands, loaded into the
// points the lib/sysid fits take, each with the CSV line it came from (for
// residual and outlier reports). Columns are found by name; every value is
// checked (a number, finite, its sign, its plausible range: ranges.h) and
// a file with too few rows for its fit is refused. Errors name file:line
// and the column ("M.csv:3: column 'omega': 'abc' is not a number").
//
//   sysid ctcq   config,wing,beta_deg,omega,thrust,torque    LoadCtcqPoints
//   sysid wing   config,wing,beta_deg,C_T,C_Q[,C_T_se,C_Q_se] LoadCoefficients
//   sysid motor  u_m,current,omega                            LoadMotorPoints
//   sysid tare   omega,torque                                 LoadTarePoints
//   sysid prop   omega,v_s,thrust[,torque]                    LoadPropellerPoints
//   sysid prop --motor  u_m,v_s,thrust[,omega]                LoadMotorPropellerPoints
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "lib/common/csv_reader.h"
#include "lib/common/status.h"
#include "lib/inputs/wing_geometry.h"
#include "lib/sysid/lift_drag_fit.h"
#include "lib/sysid/motor_fit.h"
#include "lib/sysid/platform_drag_fit.h"
#include "lib/sysid/propeller_fit.h"
#include "lib/sysid/thrust_torque_fit.h"

namespace samara::inputs {

/// Rows of a bench CSV as a fit takes them: points[i] is from line lines[i]
/// of `source`.
template <typename Point>
struct BenchPoints {
  std::string source;
  std::vector<Point> points;
  std::vector<int> lines;
};

/// INVALID_ARGUMENT "M.csv: 2 data rows; FIT needs at least N" when
/// `table` has fewer than `min_rows` rows.
Status RequireRows(const CsvTable& table, std::size_t min_rows, const char* fit);

// ---------------------------------------------------------------- ctcq

/// The averaged points of one wing configuration (one config name).
struct CtcqConfiguration {
  std::string config;
  std::string wing;
  double beta_deg = 0.0;
  std::vector<sysid::ThrustTorquePoint> points;
  std::vector<int> lines;
};

struct CtcqPoints {
  std::string source;
  std::size_t num_rows = 0;
  /// By config, in order of first appearance.
  std::vector<CtcqConfiguration> configs;
  /// ω of every row, for the data range.
  std::vector<double> Speeds() const;
};

/// Pitch within (-90, 90) deg; a config's rows agree on wing and pitch and
/// number at least 2 (C_T and C_Q are slopes).
Result<CtcqPoints> LoadCtcqPoints(const CsvTable& table);
Result<CtcqPoints> LoadCtcqPoints(const std::string& path);

// ---------------------------------------------------------------- wing

/// One configuration of the coefficients table (`sysid ctcq --out`).
struct CoefficientRow {
  std::string config;
  std::string wing;
  double beta_deg = 0.0;
  double C_T = 0.0;  ///< N·s²
  double C_Q = 0.0;  ///< N·m·s²
  std::optional<double> C_T_se, C_Q_se;
  int line = 0;
};

struct CoefficientTable {
  std::string source;
  std::vector<CoefficientRow> rows;
  std::vector<int> Lines() const;
};

/// C_T_se and C_Q_se are optional but go together; config names are
/// unique; at least 3 rows (the lift/drag fit's 4 parameters).
Result<CoefficientTable> LoadCoefficients(const CsvTable& table);
Result<CoefficientTable> LoadCoefficients(const std::string& path);

/// The configurations of `coefficients` as the lift/drag fit takes them
/// (pitch in radians); NOT_FOUND naming the coefficients' file:line when a
/// row's wing is not in `geometry`.
Result<std::vector<sysid::WingConfiguration>> WingConfigurations(
    const CoefficientTable& coefficients, const WingGeometryTable& geometry);

// ---------------------------------------------------------------- motor, tare

/// u_m (V), current (A), omega (rad/s, ≥ 0); at least 3 rows.
Result<BenchPoints<sysid::MotorPoint>> LoadMotorPoints(const CsvTable& table);
Result<BenchPoints<sysid::MotorPoint>> LoadMotorPoints(const std::string& path);

/// omega (rad/s, ≥ 0), torque (N·m); at least 2 rows.
Result<BenchPoints<sysid::TarePoint>> LoadTarePoints(const CsvTable& table);
Result<BenchPoints<sysid::TarePoint>> LoadTarePoints(const std::string& path);

// ---------------------------------------------------------------- prop

/// Measured speed: omega (> 0), v_s (≥ 0), thrust and optional shaft
/// torque; at least 3 rows. A missing column is NOT_FOUND.
Result<BenchPoints<sysid::PropellerPoint>> LoadPropellerPoints(const CsvTable& table);

/// Motor-driven: u_m (> 0), v_s (≥ 0), thrust and optional measured omega
/// (> 0); at least 5 rows. A missing column is NOT_FOUND.
Result<BenchPoints<sysid::MotorPropellerPoint>> LoadMotorPropellerPoints(const CsvTable& table);

}  // namespace samara::inputs
