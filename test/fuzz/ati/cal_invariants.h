// What every accepted ATI .cal file promises (drivers/ati/daq/calibration.h),
// checked by both .cal harnesses: finite SI values throughout, a matrix
// that turns any voltage the DAQ can read (±10 V) into finite forces and
// torques, plausible magnitudes (at most 1e6 N or N·m per volt, rated
// loads within 1e7), and the structure the header documents.
#pragma once

#include <cmath>

#include "drivers/ati/daq/calibration.h"
#include "test/fuzz/fuzz_check.h"

namespace samara::fuzz {

inline void CheckCalibration(const drivers::ati::Calibration& cal) {
  FUZZ_CHECK(cal.num_gages == 6);
  FUZZ_CHECK(cal.matrix.allFinite() && cal.matrix_file_units.allFinite());
  for (double f : {cal.newtons_per_force_unit, cal.newton_metres_per_torque_unit,
                   cal.metres_per_dist_unit, cal.degrees_per_angle_unit}) {
    FUZZ_CHECK(std::isfinite(f) && f > 0.0);
  }
  // Plausible (calibration.cc): per volt and rated load.
  FUZZ_CHECK(cal.matrix.cwiseAbs().maxCoeff() <= 1e6);
  for (double m : cal.max_si) FUZZ_CHECK(std::isfinite(m) && std::abs(m) <= 1e7);
  for (int i = 0; i < 3; ++i) {
    FUZZ_CHECK(std::isfinite(cal.basic_transform.displacement_m[i]));
    FUZZ_CHECK(std::isfinite(cal.basic_transform.rotation_deg[i]));
  }
  if (cal.bias_slope) {
    for (double v : *cal.bias_slope) FUZZ_CHECK(std::isfinite(v));
  }
  if (cal.gain_slope) {
    for (double v : *cal.gain_slope) FUZZ_CHECK(std::isfinite(v));
  }
  if (cal.thermistor) FUZZ_CHECK(std::isfinite(*cal.thermistor));
  FUZZ_CHECK(cal.channel_count() == (cal.thermistor ? 7 : 6));
  // Axis rows make ATIDAQ's matrix; UserAxis rows alone are the matrix.
  FUZZ_CHECK(cal.matrix_source == (cal.basic_matrix ? "Axis" : "UserAxis"));
  FUZZ_CHECK(cal.basic_matrix || cal.user_axis);
  if (cal.basic_matrix) FUZZ_CHECK(cal.basic_matrix->allFinite());
  if (cal.user_axis) FUZZ_CHECK(cal.user_axis->allFinite());
  FUZZ_CHECK(cal.user_axis_check.has_value() == (cal.basic_matrix && cal.user_axis));
  if (cal.user_axis_check) {
    FUZZ_CHECK(std::isfinite(cal.user_axis_check->max_abs_diff));
    FUZZ_CHECK(cal.user_axis_check->agrees == (cal.user_axis_check->worst_ratio <= 1.0));
  }
  // Any reading of the DAQ's ±10 V range gives finite forces and torques.
  for (double v : {10.0, -10.0}) {
    drivers::ati::Vector6d gauges = drivers::ati::Vector6d::Constant(v);
    FUZZ_CHECK(cal.Apply(gauges).allFinite());
    for (int j = 0; j < 6; ++j) {
      gauges[j] = -gauges[j];
      FUZZ_CHECK(cal.Apply(gauges).allFinite());
    }
  }
  // At the calibration temperature the compensation changes nothing.
  const drivers::ati::Vector6d g(0.25, -1.5, 3.0, -4.5, 6.0, -7.5);
  FUZZ_CHECK(cal.Compensate(g, cal.thermistor.value_or(0.0)) == g);
}

}  // namespace samara::fuzz
