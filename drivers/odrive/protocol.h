// ODrive ASCII protocol: pure framing and parsing, no I/O.
//
// Wire format (ODrive firmware ascii_protocol.cpp, docs "ASCII Protocol"):
//   request  `cmd args *CK ; comment\n`   CK = decimal XOR of every byte
//                                          before the `*` (spaces included)
//   reply    `text*CK\r\n`                only when the request had a CK
// A request whose checksum does not match is dropped silently by the
// firmware, so a missing reply is the only symptom. There is no echo; `v`,
// `u` and a successful `w` have no reply at all, but a failed one has
// ("invalid property", "not implemented", "invalid motor 3"), so such a
// complaint can arrive while the host waits for the reply to its next
// query. The firmware's line reader ends a line at CR, LF or '!'
// (ASCII_protocol_parse_stream), so '!' can never be sent inside a line.
//
// Units are the firmware's: turns and turns/s from 0.5.0 on, encoder counts
// and counts/s on 0.4.x. This layer never converts; the driver does.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "lib/common/status.h"

namespace samara::drivers::odrive {

/// Device facts of the ODrive v3.x boards this driver supports (the
/// libsigrok `models[]` idea): every setpoint is checked against them before
/// it goes on the wire.
struct DeviceLimits {
  const char* name;
  int axis_count;
  /// Absolute motor speed limit. The firmware's own vel_limit is usually
  /// lower; the rig's platform limits are enforced by drivers/runtime.
  double max_velocity_turns_per_s;
  /// Feed-forward torque (0.5.x, Nm) or current (0.4.x, A) magnitude limit.
  double max_torque_ff;
  /// Longest line the firmware's receive buffer holds (ascii_protocol.cpp
  /// MAX_LINE_LENGTH = 256, including the terminator).
  std::size_t max_line_length;
};
inline constexpr DeviceLimits kOdriveV3 = {"ODrive v3", 2, 200.0, 60.0, 255};

/// Axis states (ODrive enums.h AXIS_STATE_*; the numbers are unchanged
/// between 0.4.x and 0.5.x). The driver requests kClosedLoopControl with
/// `w axis<N>.requested_state 8` and returns to kIdle on stop.
enum class AxisState : int {
  kUndefined = 0,
  kIdle = 1,
  kStartupSequence = 2,
  kFullCalibrationSequence = 3,
  kMotorCalibration = 4,
  kSensorlessControl = 5,  // 0.4.x only
  kEncoderIndexSearch = 6,
  kEncoderOffsetCalibration = 7,
  kClosedLoopControl = 8,
  kLockinSpin = 9,
  kEncoderDirFind = 10,
  kHoming = 11,
};
const char* AxisStateName(int state);

/// `axis.controller.config.control_mode` value for velocity control
/// (CONTROL_MODE_VELOCITY_CONTROL in 0.5.x, CTRL_MODE_VELOCITY_CONTROL in
/// 0.4.x; both 2).
inline constexpr int kControlModeVelocity = 2;
/// controller.config.input_mode: the setpoint ramps at vel_ramp_rate (0.5.x).
inline constexpr int kInputModeVelRamp = 2;
/// `axis.error` bit set when the watchdog expired (AXIS_ERROR_WATCHDOG_TIMER_EXPIRED).
inline constexpr uint32_t kAxisErrorWatchdogExpired = 0x800;

/// Firmware version as read from `fw_version_major/minor/revision`.
struct FirmwareVersion {
  int major = 0;
  int minor = 0;
  int revision = 0;

  /// 0.4.x reports and accepts positions and velocities in encoder counts.
  bool uses_encoder_counts() const { return major == 0 && minor < 5; }
  /// 0.4.x never arms the watchdog for commands arriving over ASCII: `v`
  /// does not feed it, and `enable_watchdog` does not exist.
  bool arms_watchdog_over_ascii() const { return !(major == 0 && minor < 5); }
  /// `f` (feedback) and `u` (watchdog feed) came with 0.5.0: 0.4.x answers
  /// both with "unknown command" (ascii_protocol.cpp of 0.4.x knows p, v,
  /// c, t, h, i, r, w only). There, feedback is read with `r` of
  /// encoder.pos_estimate and encoder.vel_estimate.
  bool has_feedback_command() const { return !(major == 0 && minor < 5); }
  bool has_watchdog_feed_command() const { return !(major == 0 && minor < 5); }
  std::string ToString() const;
};
/// Validates three integer replies into a version (each 0..255, as the
/// firmware stores them in uint8).
Result<FirmwareVersion> MakeFirmwareVersion(int64_t major, int64_t minor, int64_t revision);

/// `axis<N>.<suffix>`, e.g. AxisProperty(0, "requested_state").
std::string AxisProperty(int axis, std::string_view suffix);
inline constexpr const char* kFwVersionMajor = "fw_version_major";
inline constexpr const char* kFwVersionMinor = "fw_version_minor";
inline constexpr const char* kFwVersionRevision = "fw_version_revision";

// ---------------------------------------------------------------------------
// Requests (host → device)

/// XOR of all bytes.
uint8_t Checksum(std::string_view bytes);

struct LineOptions {
  bool checksum = false;
  /// Appended as ` ; comment`; printable ASCII without `*`, `;`, `!` or
  /// newline.
  std::string_view comment;
};

/// Frames an already formatted command body: `body *CK ; comment\n`.
/// kInvalidArgument for a body or comment with control characters, `*`,
/// `;` or `!` (which would end the line early in the firmware), and
/// kOutOfRange when the line would not fit the firmware's buffer.
Result<std::string> FrameCommand(std::string_view body, const LineOptions& options = {});

/// `v <axis> <vel> [torque_ff]`. The limit check is done in motor turns/s;
/// the number on the wire is velocity_turns_per_s · units_per_turn (1 on
/// 0.5.x, encoder counts per turn on 0.4.x). Rejects NaN/inf
/// (kInvalidArgument), a velocity or torque over kOdriveV3 and an axis
/// outside it (kOutOfRange).
Result<std::string> FormatVelocity(int axis, double velocity_turns_per_s,
                                   std::optional<double> torque_ff,
                                   const LineOptions& options = {}, double units_per_turn = 1.0);
/// `f <axis>`: feedback query, replied with `pos vel`.
Result<std::string> FormatFeedbackQuery(int axis, const LineOptions& options = {});
/// `u <axis>`: feeds the watchdog, no reply.
Result<std::string> FormatWatchdogFeed(int axis, const LineOptions& options = {});
/// `r <property>`.
Result<std::string> FormatRead(std::string_view property, const LineOptions& options = {});
/// `w <property> <value>`; the value is formatted without exponent.
Result<std::string> FormatWrite(std::string_view property, double value,
                                const LineOptions& options = {});
Result<std::string> FormatWrite(std::string_view property, int64_t value,
                                const LineOptions& options = {});

/// A number as the firmware's sscanf("%f") reads it: fixed point, at most
/// six decimals, trailing zeros dropped ("1.5", "-0.25", "0").
std::string FormatNumber(double value);

// ---------------------------------------------------------------------------
// Replies (device → host)

/// Removes a trailing CR/LF, then checks and strips `*CK` when
/// `expect_checksum`. kDataLoss for a missing or wrong checksum,
/// kInvalidArgument for a checksum that was not asked for or an empty line.
Result<std::string_view> UnframeReply(std::string_view line, bool expect_checksum);

/// True for the firmware's complaints ("invalid property", "unknown
/// command", "invalid motor 3", "invalid command format", "not
/// implemented" for a `w` whose value was refused or an `r` whose value
/// could not be printed, ...). Parsing a complaint as a value gives
/// kFailedPrecondition: a refusal, never a malformed number.
bool IsErrorReply(std::string_view text);
/// True for "unknown command": never the answer to a command this firmware
/// knows, so a host that gets it while waiting for an `r` or `f` reply is
/// reading a late answer to an earlier line.
bool IsUnknownCommandReply(std::string_view text);

struct Feedback {
  double position = 0.0;  // turns (0.5.x) or counts (0.4.x)
  double velocity = 0.0;  // turns/s or counts/s
};
/// Parses the reply to `f`: exactly two finite numbers. Any other text is
/// an error, never 0.0: kFailedPrecondition for a firmware complaint,
/// kOutOfRange for NaN/inf, kInvalidArgument for the rest.
Result<Feedback> ParseFeedbackReply(std::string_view line, bool expect_checksum);
/// Parses the reply to `r` of a float property (one finite number).
Result<double> ParseFloatReply(std::string_view line, bool expect_checksum);
/// Parses the reply to `r` of an integer or enum property.
Result<int64_t> ParseIntegerReply(std::string_view line, bool expect_checksum);
/// Parses the reply to `r` of a bool property: "1"/"0" or "True"/"False".
Result<bool> ParseBoolReply(std::string_view line, bool expect_checksum);

// ---------------------------------------------------------------------------
// Device side, for the emulator and round-trip tests.

struct Command {
  char op = 0;                      // 'v', 'f', 'u', 'r', 'w', ...
  std::vector<std::string> args;    // whitespace-separated tokens after op
  bool had_checksum = false;
};
/// Parses a request line as the firmware does: cuts the comment, verifies
/// and strips the checksum (kDataLoss on mismatch: the firmware drops the
/// line), then splits the words. kInvalidArgument for an empty line or one
/// with control bytes.
Result<Command> ParseCommandLine(std::string_view line);
/// Frames a reply: `text*CK\r\n` or `text\r\n`.
std::string FrameReply(std::string_view text, bool with_checksum);

}  // namespace samara::drivers::odrive
