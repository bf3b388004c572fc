// The ATI DAQ path as a ForceTorqueSensor: strain-gauge voltages from a
// DaqSource, converted with the .cal file's working matrix as ATIDAQ's
// RTConvertToFT does:
//   wrench = T_tool · M · (v − v_bias)                    without compensation
//   wrench = T_tool · M · (TC(v, T) − TC(v_bias, T_bias)) with it
// with M in SI (calibration.h), TC ATIDAQ's temperature compensation of
// each gauge for the thermistor voltage T, and T_tool the optional tool
// transform.
//
// Rig-file URIs:
//   atidaq+file://PATH.csv   replay a recording (columns time,v0..v5[,thermistor])
//   atidaq+sim://            simulated gauges for a constant wrench
// Settings (unknown keys are errors):
//   cal_file        the .cal file (required)
//   temperature_compensation  default: true when the file has BiasSlope or
//                   GainSlope (as ATIDAQ); needs the thermistor channel.
//                   false turns it off; true without slopes is an error
//   tool_transform  { dx, dy, dz (m), rx, ry, rz (deg) }
//   bias_samples    frames averaged by Bias() (default 100)
//   replay          file only: "realtime" (default, paced by the time column) | "fast"
//   gauge_limit_V   |v| at or above it is saturation and faults the device
//                   (default: half the .cal OutputRange; 0 disables)
//   wrench          sim only: [Fx, Fy, Fz, Tx, Ty, Tz] in N and N·m
//   bias_V          sim only: six unloaded gauge offsets
//   noise_V         sim only: gauge noise standard deviation
//   rate_hz         sim only: scan rate (default 1000)
//   seed            sim only: noise seed (default 1)
//   thermistor_V    sim only: the thermistor channel's constant voltage
//                   (default: the file's Thermistor value, when it has one)
#pragma once

#include <toml++/toml.h>

#include <chrono>
#include <deque>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "drivers/ati/common/tool_transform.h"
#include "drivers/ati/daq/calibration.h"
#include "drivers/ati/daq/daq_source.h"
#include "drivers/interfaces/devices.h"

namespace samara::drivers::ati {

struct DaqSensorOptions {
  std::optional<ToolTransform> tool_transform;
  int bias_samples = 100;
  double gauge_limit_V = 0.0;  ///< 0 = no saturation check
  bool temperature_compensation = false;
  std::chrono::microseconds bias_timeout{std::chrono::seconds(5)};
};

class DaqForceTorqueSensor : public ForceTorqueSensor {
 public:
  DaqForceTorqueSensor(std::string name, Calibration calibration, std::unique_ptr<DaqSource> source,
                       DaqSensorOptions options);

  Status Read(std::chrono::microseconds timeout, std::vector<ForceTorqueSample>* out) override;
  /// Averages bias_samples frames taken at rest as v_bias. The frames are
  /// not lost: the next Read returns them, zeroed with the new bias.
  Status Bias() override;
  DeviceCounters counters() const override { return counters_; }
  /// The .cal file's rated load per axis (Axis max, else UserAxis max), SI.
  std::optional<std::array<double, 6>> RatedRange() const override { return calibration_.max_si; }

  const Calibration& calibration() const { return calibration_; }
  const Vector6d& bias_V() const { return bias_V_; }
  bool temperature_compensation() const { return options_.temperature_compensation; }
  /// The full map from bias-free gauge volts to the reported wrench.
  const Matrix6d& volts_to_wrench() const { return volts_to_wrench_; }

 protected:
  Status OnConfigure() override;
  Status OnStart() override;
  Status OnStop() override;

 private:
  Status Convert(const DaqFrame& frame, ForceTorqueSample* sample);

  Calibration calibration_;
  std::unique_ptr<DaqSource> source_;
  DaqSensorOptions options_;
  Matrix6d volts_to_wrench_;
  Vector6d bias_V_ = Vector6d::Zero();
  // ATIDAQ's TCbias_vector: the compensated bias (zero until Bias()).
  Vector6d compensated_bias_V_ = Vector6d::Zero();
  std::deque<DaqFrame> held_;  // frames read by Bias(), returned by Read()
  std::vector<DaqFrame> frames_;
  DeviceCounters counters_;
  int64_t host_origin_utime_ = 0;
  double source_origin_s_ = 0.0;
  bool have_origin_ = false;
  uint32_t sequence_ = 0;
};

/// The rig-file factory for the URIs and settings above.
Result<std::unique_ptr<ForceTorqueSensor>> CreateDaqForceTorqueSensor(std::string_view uri,
                                                                      const toml::table& settings);

}  // namespace samara::drivers::ati
