// ATI .cal calibration files (the DAQ path): <FTSensor> → <Calibration> →
// six <Axis>, <BasicTransform>, six <UserAxis>, optional <BiasSlope>,
// <GainSlope>, <Thermistor>. The UserAxis rows are the calibration matrix
// (the file's own comment says so); this converts them to SI.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>

#include "drivers/ati_daq/tool_transform.h"
#include "lib/common/status.h"

namespace samara::drivers::ati {

inline constexpr const char* kAxisNames[6] = {"Fx", "Fy", "Fz", "Tx", "Ty", "Tz"};

struct Calibration {
  // <FTSensor>
  std::string serial;
  std::string body_style;
  std::string family;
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

  /// Rows Fx Fy Fz Tx Ty Tz (whatever order the file lists them in), columns
  /// gauges 0..5. In SI: N per V for force rows, N·m per V for torque rows.
  Matrix6d matrix;
  /// The same rows in the file's own units.
  Matrix6d matrix_file_units;
  /// UserAxis max of each row, in SI (N, N·m).
  std::array<double, 6> max_si{};
  /// <BasicTransform>, displacement in m, rotation in degrees. Informational:
  /// the UserAxis matrix already includes it.
  ToolTransform basic_transform;
  std::optional<std::array<double, 6>> bias_slope;
  std::optional<std::array<double, 6>> gain_slope;
  std::optional<double> thermistor;

  /// Gauge channels on the DAQ plus the thermistor channel when present.
  int channel_count() const { return num_gages + (thermistor ? 1 : 0); }

  /// M · v for bias-free gauge voltages (no tool transform): Fx..Tz in SI.
  Vector6d Apply(const Vector6d& gauge_V) const { return matrix * gauge_V; }
};

/// Parses the text of a .cal file. Errors: kInvalidArgument with
/// "SOURCE:LINE:COL: …" for malformed XML, a missing element or attribute,
/// a bad number, unknown units or a missing or repeated axis.
Result<Calibration> ParseCalibration(std::string_view text, std::string_view source);

/// Reads and parses a file (kNotFound when it cannot be opened).
Result<Calibration> LoadCalibrationFile(const std::string& path);

}  // namespace samara::drivers::ati
