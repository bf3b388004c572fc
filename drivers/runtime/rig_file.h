// Rig files: one TOML file names the bench's devices (kind, backend URI,
// settings), its safety limits, the sim truth parameters when a backend is
// sim://, and optionally an experiment schedule `samara drive` runs itself.
// The format is documented in datasets/rigs/README.md.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <toml++/toml.h>

#include "drivers/runtime/guards.h"
#include "drivers/sim/sim_params.h"
#include "lib/common/status.h"

namespace samara::runtime {

enum class DeviceKind { kForceTorque, kTurntable, kSupply, kPower, kTachometer };
const char* DeviceKindName(DeviceKind kind);  // the rig-file spelling, e.g. "force_torque"

struct DeviceSpec {
  std::string name;    // the key of [devices.NAME]
  DeviceKind kind = DeviceKind::kForceTorque;
  std::string uri;     // e.g. "sim://" or "netft://192.0.2.10"
  std::string scheme;  // the part before "://"
  toml::table settings;  // the whole [devices.NAME] table
  // State polling/publishing rate for the turntable and supply (Hz).
  double publish_rate_Hz = 0.0;
  // A sensor that delivers nothing for this long (runtime clock) is faulted.
  double sensor_timeout_s = 1.0;
  std::string where;      // "rig.toml:12:1: " of the table, for messages
  std::string uri_where;  // "rig.toml:14:7: " of the uri value
};

// Longest phase (settle, measure, rest) and longest schedule, s.
inline constexpr double kMaxPhaseS = 1e6;
inline constexpr double kMaxScheduleS = 1e8;

struct ExperimentStep {
  double rate_rad_per_s = 0.0;
  std::optional<double> voltage_V;  // absent: supply output off during the step
  double settle_s = 5.0;
  double measure_s = 20.0;
  std::string where;
};

// When a step's SETTLE phase ends and its MEASURE window begins. A rig
// file's schedule settles for a fixed settle_s; a campaign plan may ask for
// settling from the data: the speed within tolerance of the setpoint and the
// load cell's moving mean no longer drifting, after at least settle_s and at
// most timeout_s (then the window begins marked unsettled).
struct SettleSettings {
  bool detect = false;
  double timeout_s = 30.0;
  double rate_tolerance_rad_per_s = 0.05;
  double rate_tolerance_fraction = 0.01;
  double load_window_s = 1.0;
  double load_drift_fraction = 0.01;
  double load_drift_sigmas = 3.0;
};

// What a run measures, which decides its reduction (docs/models.md §2, §4–§7):
// "wing", "tare", "motor", "prop" or "hil".
bool IsRunKind(std::string_view kind);

struct Experiment {
  std::string kind;  // a run kind; the [sim] payload's name when not given
  std::string config;
  std::string wing;
  double beta_deg = 0.0;  // NaN when absent
  double rest_s = 5.0;      // at rest before the first step; the load cell is biased here
  double end_rest_s = 5.0;  // at rest after the last step (bias drift check)
  int repeats = 1;          // the step list runs this many times
  int supply_channel = 1;
  std::string supply_channel_where;  // "rig.toml:L:C: " of the key (or of [experiment])
  double current_limit_A = 0.0;  // default: the rig's max_supply_current_A
  std::vector<ExperimentStep> steps;
  SettleSettings settle;

  // Total scheduled time, s (every settle at its settle_s).
  double DurationS() const;
};

// [control]: who may command the rig besides its own schedule. Without
// it (external = false) command messages on the bus change nothing.
struct ControlSettings {
  bool external = false;          // authenticated commands from the bus are applied
  std::string key_file;           // resolved against the rig file's folder
  std::string key_file_where;     // "rig.toml:L:C: " of the key
  double max_clock_skew_s = 0.1;  // how far ahead of the host clock a command's stamp may be
  std::string where;              // "rig.toml:L:C: " of [control], or "" when absent
};

// Trips on measured values ([trips], datasets/rigs/README.md): a reading
// beyond its trip is a safe stop that ends the run as a device fault. Unset
// trips are not checked.
struct Trips {
  std::optional<double> supply_current_A;                // a supply channel's measured current
  std::optional<double> supply_voltage_V;                // a supply channel's measured voltage
  std::optional<double> force_fraction;                  // |F| per axis over the cell's rated range
  std::optional<double> torque_fraction;                 // |T| per axis over the cell's rated range
  std::optional<double> turntable_rate_error_rad_per_s;  // |measured − ramped command|
  double turntable_rate_error_s = 0.5;                   // ... for longer than this
  std::optional<double> power_current_A;                 // the power sensor's current
  std::string where;                                     // "rig.toml:L:C: " of [trips]
};

struct RigFile {
  std::string source;  // file name for messages
  std::string text;    // the file's full text (for the log)
  std::string name;
  std::string description;
  SafetyLimits limits;
  std::vector<DeviceSpec> devices;
  std::optional<sim::SimParams> sim;
  std::optional<Experiment> experiment;
  ControlSettings control;
  Trips trips;

  const DeviceSpec* Find(DeviceKind kind) const;
};

// Every error names file:line:column and the key.
Result<RigFile> ParseRigFile(std::string_view text, const std::string& source);
Result<RigFile> LoadRigFile(const std::string& path);

}  // namespace samara::runtime
