// The servo turntable on an ODrive v3 over its ASCII protocol (USB CDC
// /dev/ttyACM0 or UART at 115200 baud).
//
// URI: `odrive:///dev/ttyACM0`, optionally with query options that stand
// for settings keys, e.g. `odrive:///dev/ttyACM0?baud=115200&axis=0`. A key
// given both in the URI and in the settings table must agree.
//
// Settings keys ([devices.NAME] of the rig file; kind, uri, publish_rate_Hz
// and sensor_timeout_s belong to drivers/runtime and are ignored here; any
// other key is an error so a typo cannot pass silently):
//   axis                  int     0      ODrive axis (0 or 1)
//   baud                  int     115200 UART rate (ignored by USB CDC)
//   gear_ratio            float   1.0    platform turns per motor turn;
//                                        negative flips the direction so
//                                        the platform's positive rate is CCW
//                                        seen from above
//   use_checksum          bool    false  append ` *CK` to every request and
//                                        verify the replies' checksums
//   watchdog_timeout_s    float   0.5    device watchdog (0.5.x: written to
//                                        axis.config.watchdog_timeout, then
//                                        enable_watchdog = 1). 0 leaves the
//                                        device's watchdog setup untouched
//                                        and warns.
//   counts_per_rev        float   —      encoder counts per motor turn;
//                                        required on 0.4.x firmware, which
//                                        speaks counts instead of turns
//   allow_host_watchdog_only bool false  0.4.x does not arm its watchdog
//                                        for ASCII commands: without this
//                                        key configure fails; with it the
//                                        driver warns loudly and relies on
//                                        the host watchdog (drivers/runtime)
//   reply_timeout_s       float   0.1    wait for one reply line
//   retries               int     1      extra attempts of a failed query
//   state_check_interval_s float  0.25   how often ReadState also reads
//                                        axis.current_state to see the axis
//                                        drop out of closed loop
//   closed_loop_timeout_s float   2.0    wait for closed loop on start
//   stop_settle_timeout_s float   1.0    on stop, wait this long for the
//                                        platform to brake before idling
//   position_wrap_turns   float   0      > 0 when the firmware reports
//                                        position modulo this many motor
//                                        turns (circular setpoints): the
//                                        driver unwraps it
//
// Firmware 0.4.x has no `f` and no `u`: the driver never sends them there
// (feedback is read from encoder.pos_estimate / vel_estimate with `r`).
// A complaint that answers an earlier command ("unknown command", or the
// refusal of a `w`, which has no reply when it succeeds) is set aside and
// counted (late_replies), never taken as the answer to the query after it.
//
// Behaviour: configure opens the port, reads the firmware version, clears
// the axis errors, sets velocity control and arms the watchdog; start sends
// `v <axis> 0` and requests closed loop (`w axis<N>.requested_state 8`),
// verified by reading current_state; CommandRate sends `v` (which feeds
// the device watchdog: the runtime must command at least every
// watchdog_timeout_s); stop sends `v <axis> 0`, waits for the platform to
// brake, then requests idle (state 1); a fault's stop only sends `v 0`,
// which the board ramps down in velocity-ramp input mode while the runtime
// watches, and the final stop idles it. An axis found out of closed loop
// while active faults the device, naming the state and axis.error. Limits and ramps are enforced
// above this backend by drivers/runtime; this backend only refuses NaN/inf and speeds over the
// device table's absolute maximum.
#pragma once

#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include <toml++/toml.h>

#include "drivers/interfaces/devices.h"
#include "drivers/io/serial/serial_port.h"
#include "drivers/odrive/protocol.h"

namespace samara::drivers::odrive {

struct OdriveSettings {
  std::string device_path;  // "/dev/ttyACM0"
  int axis = 0;
  int baud = 115200;
  double gear_ratio = 1.0;
  bool use_checksum = false;
  double watchdog_timeout_s = 0.5;
  std::optional<double> counts_per_rev;
  bool allow_host_watchdog_only = false;
  double reply_timeout_s = 0.1;
  int retries = 1;
  double state_check_interval_s = 0.25;
  double closed_loop_timeout_s = 2.0;
  double stop_settle_timeout_s = 1.0;
  double position_wrap_turns = 0.0;
};

/// Parses the URI and the settings table (see the key list above). Errors
/// name the key and, for rig files, its file:line:column.
Result<OdriveSettings> ParseOdriveSettings(std::string_view uri, const toml::table& settings);

/// Whether these settings run the turntable without a device watchdog that
/// the driver arms: watchdog_timeout_s = 0 (the board's setup left as it
/// is, possibly off) or allow_host_watchdog_only (0.4.x firmware, none over
/// ASCII). Then the table keeps spinning if the host dies, so `drive`,
/// `run` and `hil` refuse such a rig without --allow-odrive-watchdog-off,
/// and `samara doctor` FAILs it. The reason is one phrase naming the key,
/// empty when the device watchdog is armed.
std::string DeviceWatchdogOffReason(const OdriveSettings& settings);
/// The same from a rig file's [devices.NAME] table (settings that do not
/// parse: the parse error).
Result<std::string> DeviceWatchdogOffReason(std::string_view uri, const toml::table& settings);
inline constexpr const char* kAllowWatchdogOffFlag = "--allow-odrive-watchdog-off";

/// What a read-only look at the board finds (`samara doctor`).
struct OdriveProbe {
  FirmwareVersion firmware;
  int axis_state = 0;
  uint32_t axis_error = 0;
  double vbus_voltage_V = 0.0;
};

class OdriveTurntable final : public TurntableDriver {
 public:
  OdriveTurntable(std::string name, OdriveSettings settings);
  ~OdriveTurntable() override;

  /// Sends `v <axis> <motor turns/s>` (counts/s on 0.4.x). kFailedPrecondition
  /// unless active, kInvalidArgument for NaN/inf, kOutOfRange over the
  /// device table's maximum.
  Status CommandRate(double rate_rad_per_s) override;
  /// Queries `f <axis>`. A reply that does not come or does not parse does
  /// not fail the call: the state carries kTurntableFaultNoFeedback and NaN
  /// angle and rate (never a made-up 0.0), so the runtime publishes the
  /// fault. kTurntableFaultDevice is set while the axis is out of closed
  /// loop (plus kTurntableFaultWatchdog when the device watchdog expired).
  /// Errors: kFailedPrecondition when not configured, kUnavailable when the
  /// port is gone.
  Result<TurntableState> ReadState() override;
  DeviceCounters counters() const override { return counters_; }
  /// controller.config.vel_limit read back at configure, in platform rad/s.
  std::optional<double> MaxRateRadPerS() const override { return max_rate_rad_per_s_; }
  /// Configure then sets controller.config.input_mode = INPUT_MODE_VEL_RAMP
  /// and vel_ramp_rate to this (in motor turns/s², read back), so the board
  /// ramps every speed change, a fault stop's `v 0` included, even if the
  /// host stops sending. 0.4.x has no input modes: configure warns.
  void SetDeviceRampLimit(double rad_per_s2) override { device_ramp_rad_per_s2_ = rad_per_s2; }

  /// Opens the port and reads the firmware version, the axis state and
  /// error and the bus voltage: `r` only, nothing written, nothing moves.
  /// Only while unconfigured; the port is closed again.
  Result<OdriveProbe> Probe();

  /// Known after configure.
  const FirmwareVersion& firmware() const { return firmware_; }
  /// Complaints that answered an earlier command, not the query being read
  /// ("unknown command", a refused `w`): set aside, never taken as values.
  uint64_t late_replies() const { return late_replies_; }
  /// Queries the device answered with a complaint ("not implemented",
  /// "invalid property"): refusals, not retried, not counted as malformed.
  uint64_t refusals() const { return refusals_; }
  const OdriveSettings& settings() const { return settings_; }
  /// Platform rad/s per motor turn/s: 2π · gear_ratio.
  double rad_per_motor_turn() const;

 protected:
  Status OnConfigure() override;
  Status OnStart() override;
  Status OnStop() override;

 private:
  // One request without a reply (v, u, w).
  Status Send(const Result<std::string>& line);
  // `u` where the firmware has it (0.5.x); nothing on 0.4.x.
  Status FeedWatchdog();
  void NoteLateReply(std::string_view text);
  // One request and its one-line reply, stale input flushed first; a
  // timeout or a reply the parser rejects is retried `retries` times.
  template <typename T, typename Parse>
  Result<T> Query(const Result<std::string>& line, Parse parse);
  Result<int64_t> ReadInteger(const std::string& property);
  Result<double> ReadFloat(const std::string& property);
  Status WriteChecked(const std::string& property, int64_t value);
  Status WriteChecked(const std::string& property, double value);
  Status SendVelocity(double motor_turns_per_s);
  Result<Feedback> ReadFeedback();  // in motor turns
  Status WaitForState(AxisState state, double timeout_s);
  // Reads vel_limit; sets the velocity-ramp input mode when asked.
  Status ConfigureSpeedLimits();
  std::string Where() const;
  LineOptions line_options() const { return {.checksum = settings_.use_checksum, .comment = {}}; }
  double units_per_turn() const;

  OdriveSettings settings_;
  io::SerialPort port_;
  FirmwareVersion firmware_;
  DeviceCounters counters_;
  double commanded_rate_rad_per_s_ = 0.0;
  // Unwrapping of a circular position report.
  std::optional<double> last_raw_position_turns_;
  double unwrapped_position_turns_ = 0.0;
  // A reply timed out: a late reply may still arrive, so the next query
  // drains the line before it sends.
  bool resync_needed_ = false;
  // Commands without a reply sent since the last answered query: each may
  // still bring a complaint.
  int unanswered_ = 0;
  uint64_t late_replies_ = 0;
  uint64_t refusals_ = 0;
  std::chrono::steady_clock::time_point next_state_check_{};
  uint32_t device_flags_ = kTurntableFaultNone;
  std::optional<double> max_rate_rad_per_s_;
  double device_ramp_rad_per_s2_ = 0.0;
  bool device_ramps_ = false;     // the board is in velocity-ramp input mode
  bool fault_stop_sent_ = false;  // a fault's `v 0` went out; the next stop idles
};

/// Factory for the runtime's backend registry: `odrive://` URIs.
Result<std::unique_ptr<TurntableDriver>> CreateOdriveTurntable(std::string_view uri,
                                                               const toml::table& settings);

}  // namespace samara::drivers::odrive
