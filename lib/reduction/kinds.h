// One reduction per campaign kind (issue 6, item 5), on the windows of
// windows.h — bias removed, counted, flagged — to the points the matching
// identification reads (docs/cli.md):
//
//   wing   thrust = thrust_sign·T_axis / arm, torque = torque_sign·Tz,
//          against the turntable Ω                → sysid ctcq
//          (config,wing,beta_deg,omega,thrust,torque)
//   tare   τ_z = torque_sign·Tz against Ω, spun without propellers
//                                                 → sysid tare (omega,torque)
//   motor  u_m and current from the power sensor (else the supply's own
//          readings), ω from the tachometer      → sysid motor (u_m,current,omega)
//   prop   t_p = (τ_z + k_d Ω²) / (2 r_m) per propeller (docs/models.md §6), v_s = Ω r_m
//          (0 for a window at rest: setpoint 0 and |Ω| ≤ 0.05 rad/s), u_m as
//          for motor, ω from the tachometer when logged
//                                                 → sysid prop (u_m,v_s,thrust[,omega])
//   hil    per window the mean power u·i of the power sensor, its SD, u, i,
//          the vertical force Fz and the yaw torque Tz (docs/models.md §7)
//
// Outliers (the rule): among points of one configuration at one setpoint
// with at least three repeats, a point whose value (wing and prop thrust,
// tare torque, motor ω, HIL power) lies further than `outlier_sigmas` ×
// sqrt(s² + se²) from the group's median is flagged, where s = 1.4826 × the
// group's median absolute deviation and se the point's own standard error.
// Flagged points stay in the output (the operator excludes them, never the
// code); spikes inside a window are counted in MeasureWindow::spikes.
#pragma once

#include <string>
#include <vector>

#include "lib/common/status.h"
#include "lib/reduction/windows.h"

namespace samara::reduction {

struct KindOptions {
  int min_rate_samples = 3;  // turntable states in a window
  double outlier_sigmas = 4.0;
};

// Every point names its window (an index into RunWindows::windows).
struct PointBase {
  size_t window = 0;
  bool outlier = false;
  std::string outlier_note;
};

struct WingPoint : PointBase {
  MeanAndSd omega_rad_per_s;  // turntable
  MeanAndSd thrust_N;
  MeanAndSd torque_Nm;
};

struct TarePoint : PointBase {
  MeanAndSd omega_rad_per_s;
  MeanAndSd torque_Nm;  // τ_z, torque_sign applied: −k_d Ω² for a dragging platform
};

// Where u_m and the current came from.
enum class ElectricalSource { kPowerSensor, kSupply, kSetpoint };
const char* ElectricalSourceName(ElectricalSource s);

struct MotorPoint : PointBase {
  MeanAndSd u_m_V;
  MeanAndSd current_A;
  MeanAndSd omega_rad_per_s;  // rotor, tachometer
  ElectricalSource source = ElectricalSource::kPowerSensor;
};

struct PropPoint : PointBase {
  MeanAndSd u_m_V;
  MeanAndSd turntable_rad_per_s;  // Ω
  double v_s_m_per_s = 0.0;       // Ω r_m
  MeanAndSd torque_Nm;            // the cell's τ_z, torque_sign applied
  MeanAndSd thrust_N;             // one propeller
  MeanAndSd omega_rad_per_s;      // rotor, tachometer; n = 0 when none was logged
  ElectricalSource source = ElectricalSource::kPowerSensor;
};

struct HilTrial : PointBase {
  MeanAndSd power_W;  // u·i per sample
  MeanAndSd voltage_V;
  MeanAndSd current_A;
  MeanAndSd vertical_force_N;  // Fz
  MeanAndSd yaw_torque_Nm;     // torque_sign·Tz
  MeanAndSd rate_rad_per_s;
  double duration_s = 0.0;
};

struct SkippedWindow {
  size_t window = 0;
  std::string reason;
};

template <typename Point>
struct KindReduction {
  std::vector<Point> points;
  std::vector<SkippedWindow> skipped;  // windows of this kind that gave no point, and why
};

// A window of a tare: a tare run's, or a prop run's with the supply off and
// the turntable spinning (the platform's own drag, measured first).
bool IsTareWindow(const MeasureWindow& w);

KindReduction<WingPoint> ReduceWing(const RunWindows& run, const LoadCellGeometry& geometry,
                                    const KindOptions& options = {});
KindReduction<TarePoint> ReduceTare(const RunWindows& run, const LoadCellGeometry& geometry,
                                    const KindOptions& options = {});
KindReduction<MotorPoint> ReduceMotor(const RunWindows& run, const KindOptions& options = {});

struct PropSettings {
  double arm_m = 0.0;       // r_m: the propellers' radius on the turntable [m]
  double k_d_N_m_s2 = 0.0;  // platform drag, from the tare of the same campaign
};
// The powered windows of a prop run (IsTareWindow ones are the tare's).
// kOutOfRange for a non-positive or non-finite r_m, a non-finite k_d.
Result<KindReduction<PropPoint>> ReduceProp(const RunWindows& run, const LoadCellGeometry& geometry,
                                            const PropSettings& prop,
                                            const KindOptions& options = {});
KindReduction<HilTrial> ReduceHil(const RunWindows& run, const LoadCellGeometry& geometry,
                                  const KindOptions& options = {});

// The outlier rule above, on one value per point; `group` names the
// configuration and setpoint. Returns one flag (and note) per value.
struct RepeatValue {
  std::string group;
  double value = 0.0;
  double se = 0.0;
};
struct OutlierFlag {
  bool outlier = false;
  std::string note;
};
std::vector<OutlierFlag> FlagRepeatOutliers(const std::vector<RepeatValue>& values,
                                            double sigmas = 4.0);

}  // namespace samara::reduction
