// ATI .cal calibration files (the DAQ path), CalFileVersion 1.0 and 1.1:
// <FTSensor> → <Calibration> → six <Axis Name values max scale>,
// <BasicTransform Dx Dy Dz Rx Ry Rz>, in 1.1 six <UserAxis Name values max>,
// optional <BiasSlope>, <GainSlope>, <Thermistor>.
//
// The matrix is built from every file as ATI's ATIDAQ library builds it
// (ftconfig.c: createCalibration, ResetDefaults → GetMatrix, TTM): each
// Axis row's values divided by its scale, multiplied on the left by the
// tool-transform matrix of BasicTransform, then converted to N and N·m. A
// 1.1 file's UserAxis rows are that same matrix printed to a few decimals;
// they are checked against the construction (user_axis_check) and used only
// by a file without Axis rows. ATIDAQ computes in float; this in double.
//
// Temperature compensation (ftrt.c: TempComp, RTConvertToFT, RTBias): with
// T the thermistor channel's voltage (the seventh channel) and T0 the
// file's Thermistor value, each gauge reads
//   G' = (G + BiasSlope_i · (T − T0)) / (1 − GainSlope_i · (T − T0))
// and the bias is taken the same way. ATIDAQ turns it on by default when the
// file has BiasSlope or GainSlope.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>

#include "drivers/ati/common/tool_transform.h"
#include "lib/common/status.h"

namespace samara::drivers::ati {

inline constexpr const char* kAxisNames[6] = {"Fx", "Fy", "Fz", "Tx", "Ty", "Tz"};

/// How a file's UserAxis rows compare with ATIDAQ's construction.
struct UserAxisCheck {
  bool agrees = true;
  /// Largest |UserAxis − construction| in the file's units, where it is,
  /// and the tolerance there: half a unit of the printed last digit plus
  /// ATIDAQ's float rounding (1e-6 of the matrix's largest element).
  double max_abs_diff = 0.0;
  int row = 0;
  int gauge = 0;
  double tolerance = 0.0;
  /// max over elements of |difference| / tolerance (≤ 1 when it agrees).
  double worst_ratio = 0.0;
};

struct Calibration {
  // <FTSensor>
  std::string serial;
  std::string body_style;
  std::string family;
  std::string cal_file_version;  ///< "1.0", "1.1", or "" when the file does not say
  int num_gages = 6;
  // <Calibration>
  std::string part_number;
  std::string cal_date;
  std::string force_units;   ///< as written: "lbf", "N", …
  std::string torque_units;  ///< "lbf-in", "N-m", …
  std::string dist_units;    ///< "in", "m", "mm", …
  std::string angle_units = "degrees";
  std::string output_mode;
  double output_range_V = 0.0;
  bool hw_temp_comp = false;
  double gain_multiplier = 1.0;
  bool cable_loss_detection = false;
  bool output_bipolar = true;

  double newtons_per_force_unit = 1.0;
  double newton_metres_per_torque_unit = 1.0;
  double metres_per_dist_unit = 1.0;
  double degrees_per_angle_unit = 1.0;

  /// The working matrix in SI: rows Fx Fy Fz Tx Ty Tz (whatever order the
  /// file lists them in), columns gauges 0..5; N per V for force rows, N·m
  /// per V for torque rows.
  Matrix6d matrix;
  /// The same in the file's units.
  Matrix6d matrix_file_units;
  /// "Axis" (ATIDAQ's construction) or "UserAxis" (a file without Axis rows).
  std::string matrix_source = "Axis";
  /// ATIDAQ's BasicMatrix: Axis values ÷ scale, file units, rows Fx..Tz.
  std::optional<Matrix6d> basic_matrix;
  /// The UserAxis rows as printed, file units, rows Fx..Tz.
  std::optional<Matrix6d> user_axis;
  /// Present when the file has both Axis and UserAxis rows.
  std::optional<UserAxisCheck> user_axis_check;
  /// Rated load of each row (Axis max, else UserAxis max), in SI (N, N·m).
  std::array<double, 6> max_si{};
  /// <BasicTransform>, displacement in m, rotation in degrees; part of the
  /// working matrix.
  ToolTransform basic_transform;
  std::optional<std::array<double, 6>> bias_slope;
  std::optional<std::array<double, 6>> gain_slope;
  std::optional<double> thermistor;  ///< T0, volts

  /// Gauge channels on the DAQ plus the thermistor channel when present.
  int channel_count() const { return num_gages + (thermistor ? 1 : 0); }
  /// ATIDAQ's TempCompAvailable: the file has BiasSlope or GainSlope.
  bool temperature_compensation_available() const { return bias_slope || gain_slope; }

  /// M · v for bias-free gauge voltages (no tool transform): Fx..Tz in SI.
  Vector6d Apply(const Vector6d& gauge_V) const { return matrix * gauge_V; }
  /// ATIDAQ's TempComp of every gauge for thermistor voltage `thermistor_V`.
  Vector6d Compensate(const Vector6d& gauge_V, double thermistor_V) const;
};

/// Parses the text of a .cal file. Errors: kInvalidArgument with
/// "SOURCE:LINE:COL: …" for malformed XML, a missing element or attribute,
/// a bad number, unknown units, a missing or repeated axis.
Result<Calibration> ParseCalibration(std::string_view text, std::string_view source);

/// Reads and parses a file (kNotFound when it cannot be opened).
Result<Calibration> LoadCalibrationFile(const std::string& path);

}  // namespace samara::drivers::ati
