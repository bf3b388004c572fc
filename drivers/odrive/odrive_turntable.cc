#include "drivers/odrive/odrive_turntable.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <thread>
#include <utility>

#include "drivers/common/backend_settings.h"

namespace samara::drivers::odrive {
namespace {

using Clock = std::chrono::steady_clock;

// The platform counts as stopped below this rate (about 0.5 rpm).
constexpr double kSettledRateRadPerS = 0.05;
// A feedback velocity this far beyond the device maximum is a corrupt reply.
constexpr double kImplausibleVelocityFactor = 2.0;

}  // namespace

Result<OdriveSettings> ParseOdriveSettings(std::string_view uri, const toml::table& settings) {
  Result<BackendSettings> parsed = BackendSettings::Parse(
      uri, settings,
      {"axis", "baud", "gear_ratio", "use_checksum", "watchdog_timeout_s", "counts_per_rev",
       "allow_host_watchdog_only", "reply_timeout_s", "retries", "state_check_interval_s",
       "closed_loop_timeout_s", "stop_settle_timeout_s", "position_wrap_turns"});
  if (!parsed.ok()) return parsed.status();
  const BackendSettings& r = *parsed;
  SAMARA_RETURN_IF_ERROR(r.ExpectScheme({"odrive"}));
  OdriveSettings s;
  SAMARA_ASSIGN_OR_RETURN(s.device_path, r.DevicePath("/dev/ttyACM0"));
  int64_t axis = 0, baud = 0, retries = 0;
  SAMARA_ASSIGN_OR_RETURN(axis, r.Int("axis", s.axis, 0, kOdriveV3.axis_count - 1));
  SAMARA_ASSIGN_OR_RETURN(baud, r.Int("baud", s.baud, 1, 4000000));
  SAMARA_ASSIGN_OR_RETURN(retries, r.Int("retries", s.retries, 0, 5));
  s.axis = static_cast<int>(axis);
  s.baud = static_cast<int>(baud);
  s.retries = static_cast<int>(retries);
  if (!io::IsSupportedBaud(s.baud)) {
    return InvalidArgumentError(fmt::format("{}: {} is not a standard baud rate", r.Where("baud"), baud));
  }
  SAMARA_ASSIGN_OR_RETURN(s.gear_ratio, r.Double("gear_ratio", s.gear_ratio));
  if (s.gear_ratio == 0.0) {
    return OutOfRangeError(r.Where("gear_ratio") + ": must not be 0 (platform turns per motor turn)");
  }
  SAMARA_ASSIGN_OR_RETURN(s.use_checksum, r.Bool("use_checksum", s.use_checksum));
  SAMARA_ASSIGN_OR_RETURN(s.watchdog_timeout_s,
                          r.PositiveDouble("watchdog_timeout_s", s.watchdog_timeout_s, true));
  SAMARA_ASSIGN_OR_RETURN(s.counts_per_rev, r.OptionalDouble("counts_per_rev"));
  if (s.counts_per_rev && *s.counts_per_rev <= 0.0) {
    return OutOfRangeError(r.Where("counts_per_rev") + ": must be > 0");
  }
  SAMARA_ASSIGN_OR_RETURN(s.allow_host_watchdog_only,
                          r.Bool("allow_host_watchdog_only", s.allow_host_watchdog_only));
  SAMARA_ASSIGN_OR_RETURN(s.reply_timeout_s, r.PositiveDouble("reply_timeout_s", s.reply_timeout_s));
  SAMARA_ASSIGN_OR_RETURN(s.state_check_interval_s,
                          r.PositiveDouble("state_check_interval_s", s.state_check_interval_s));
  SAMARA_ASSIGN_OR_RETURN(s.closed_loop_timeout_s,
                          r.PositiveDouble("closed_loop_timeout_s", s.closed_loop_timeout_s));
  SAMARA_ASSIGN_OR_RETURN(s.stop_settle_timeout_s,
                          r.PositiveDouble("stop_settle_timeout_s", s.stop_settle_timeout_s, true));
  SAMARA_ASSIGN_OR_RETURN(s.position_wrap_turns,
                          r.PositiveDouble("position_wrap_turns", s.position_wrap_turns, true));
  return s;
}

OdriveTurntable::OdriveTurntable(std::string name, OdriveSettings settings)
    : TurntableDriver(std::move(name)), settings_(std::move(settings)) {}

OdriveTurntable::~OdriveTurntable() = default;

double OdriveTurntable::rad_per_motor_turn() const {
  return 2.0 * std::numbers::pi * settings_.gear_ratio;
}

double OdriveTurntable::units_per_turn() const {
  return firmware_.uses_encoder_counts() ? settings_.counts_per_rev.value_or(1.0) : 1.0;
}

std::string OdriveTurntable::Where() const {
  return fmt::format("{} (odrive {} axis{})", name(), settings_.device_path, settings_.axis);
}

Status OdriveTurntable::Send(const Result<std::string>& line) {
  if (!line.ok()) return Status(line.status().code(), Where() + ": " + line.status().message());
  if (!port_.is_open()) return FailedPreconditionError(Where() + ": port is not open");
  Status s = port_.WriteAll(*line, Seconds(settings_.reply_timeout_s));
  if (!s.ok()) return Status(s.code(), Where() + ": " + s.message());
  // v, u and w answer only when they fail: a complaint may still come.
  ++unanswered_;
  return Status::Ok();
}

void OdriveTurntable::NoteLateReply(std::string_view text) {
  ++late_replies_;
  if (unanswered_ > 0) --unanswered_;
  spdlog::warn("{}: the device refused an earlier command: '{}'", Where(), text);
}

template <typename T, typename Parse>
Result<T> OdriveTurntable::Query(const Result<std::string>& line, Parse parse) {
  if (!line.ok()) return Status(line.status().code(), Where() + ": " + line.status().message());
  if (!port_.is_open()) return FailedPreconditionError(Where() + ": port is not open");
  const auto timeout = Seconds(settings_.reply_timeout_s);
  std::string_view request(*line);
  request.remove_suffix(1);  // the LF, for messages
  Status last;
  for (int attempt = 0; attempt <= settings_.retries; ++attempt) {
    if (resync_needed_) {
      // A reply that timed out may still be on its way: wait for the line
      // to go quiet so it cannot pass for the answer to this request.
      const Clock::time_point give_up = Clock::now() + 4 * timeout;
      std::array<uint8_t, 256> junk;
      while (Clock::now() < give_up) {
        Result<size_t> n = port_.Read(junk, timeout);
        if (!n.ok()) break;
      }
      resync_needed_ = false;
    } else {
      // Complaints that came already belong to earlier commands: note them.
      for (;;) {
        Result<std::string> pending = port_.ReadLine(std::chrono::microseconds(0));
        if (!pending.ok()) break;
        Result<std::string_view> text = UnframeReply(*pending, settings_.use_checksum);
        if (text.ok() && IsErrorReply(*text)) NoteLateReply(*text);
      }
    }
    if (Status f = port_.FlushInput(); !f.ok()) return Status(f.code(), Where() + ": " + f.message());
    Status w = port_.WriteAll(*line, timeout);
    if (!w.ok()) return Status(w.code(), Where() + ": " + w.message());
    Result<std::string> reply = port_.ReadLine(timeout);
    // The firmware answers in order: complaints about commands sent before
    // this one come first. "unknown command" is never the answer to r or f
    // (this firmware knows them); another complaint is the answer only if
    // no line follows it.
    while (reply.ok()) {
      Result<std::string_view> text = UnframeReply(*reply, settings_.use_checksum);
      if (!text.ok() || !IsErrorReply(*text)) break;
      if (IsUnknownCommandReply(*text)) {
        NoteLateReply(*text);
        reply = port_.ReadLine(timeout);
        continue;
      }
      if (unanswered_ == 0) break;
      Result<std::string> next = port_.ReadLine(timeout);
      if (!next.ok()) break;
      NoteLateReply(*text);
      reply = std::move(next);
    }
    if (!reply.ok()) {
      if (reply.status().code() == StatusCode::kUnavailable) {
        return Status(reply.status().code(), Where() + ": " + reply.status().message());
      }
      if (reply.status().code() == StatusCode::kDeadlineExceeded) {
        ++counters_.timeouts;
      } else {
        ++counters_.malformed;
      }
      resync_needed_ = true;
      last = Status(reply.status().code(),
                    fmt::format("{}: no reply to '{}' within {} ms", Where(), request,
                                std::llround(settings_.reply_timeout_s * 1e3)));
      continue;
    }
    unanswered_ = 0;  // whatever they had to say came before this reply
    Result<T> value = parse(*reply);
    if (value.ok()) return value;
    if (value.status().code() == StatusCode::kFailedPrecondition) {
      // The firmware understood and refused: asking again will not help.
      ++refusals_;
      return Status(value.status().code(),
                    fmt::format("{}: '{}': {}", Where(), request, value.status().message()));
    }
    ++counters_.malformed;
    // Garbage may be followed by the real reply; let it pass before retrying.
    resync_needed_ = true;
    last = Status(value.status().code(),
                  fmt::format("{}: reply to '{}': {}", Where(), request, value.status().message()));
  }
  return last;
}

Result<int64_t> OdriveTurntable::ReadInteger(const std::string& property) {
  const bool ck = settings_.use_checksum;
  return Query<int64_t>(FormatRead(property, line_options()),
                        [ck](std::string_view l) { return ParseIntegerReply(l, ck); });
}

Result<double> OdriveTurntable::ReadFloat(const std::string& property) {
  const bool ck = settings_.use_checksum;
  return Query<double>(FormatRead(property, line_options()),
                       [ck](std::string_view l) { return ParseFloatReply(l, ck); });
}

Status OdriveTurntable::WriteChecked(const std::string& property, int64_t value) {
  SAMARA_RETURN_IF_ERROR(Send(FormatWrite(property, value, line_options())));
  // `w` has no reply when it succeeds; reading back both catches a dropped
  // line and surfaces "invalid property".
  Result<int64_t> back = ReadInteger(property);
  if (!back.ok()) return back.status();
  if (*back != value) {
    return FailedPreconditionError(
        fmt::format("{}: wrote {} = {} but it reads back {}", Where(), property, value, *back));
  }
  return Status::Ok();
}

Status OdriveTurntable::WriteChecked(const std::string& property, double value) {
  SAMARA_RETURN_IF_ERROR(Send(FormatWrite(property, value, line_options())));
  Result<double> back = ReadFloat(property);
  if (!back.ok()) return back.status();
  // The firmware stores float32 and prints six decimals.
  if (std::abs(*back - value) > 1e-6 + 1e-6 * std::abs(value)) {
    return FailedPreconditionError(
        fmt::format("{}: wrote {} = {} but it reads back {}", Where(), property, value, *back));
  }
  return Status::Ok();
}

Status OdriveTurntable::SendVelocity(double motor_turns_per_s) {
  return Send(FormatVelocity(settings_.axis, motor_turns_per_s, std::nullopt, line_options(),
                             units_per_turn()));
}

Result<Feedback> OdriveTurntable::ReadFeedback() {
  const bool ck = settings_.use_checksum;
  const double per_turn = units_per_turn();
  auto plausible = [](Feedback turns) -> Result<Feedback> {
    if (std::abs(turns.velocity) >
        kImplausibleVelocityFactor * kOdriveV3.max_velocity_turns_per_s) {
      return OutOfRangeError(
          fmt::format("feedback velocity {} turns/s is implausible", turns.velocity));
    }
    return turns;
  };
  if (!firmware_.has_feedback_command()) {
    // 0.4.x has no `f`: two reads, the estimates the firmware keeps.
    Result<double> pos = ReadFloat(AxisProperty(settings_.axis, "encoder.pos_estimate"));
    if (!pos.ok()) return pos.status();
    Result<double> vel = ReadFloat(AxisProperty(settings_.axis, "encoder.vel_estimate"));
    if (!vel.ok()) return vel.status();
    return plausible({*pos / per_turn, *vel / per_turn});
  }
  return Query<Feedback>(FormatFeedbackQuery(settings_.axis, line_options()),
                         [ck, per_turn, &plausible](std::string_view l) -> Result<Feedback> {
                           Result<Feedback> f = ParseFeedbackReply(l, ck);
                           if (!f.ok()) return f;
                           return plausible({f->position / per_turn, f->velocity / per_turn});
                         });
}

Status OdriveTurntable::FeedWatchdog() {
  if (!firmware_.has_watchdog_feed_command()) return Status::Ok();  // 0.4.x: no `u`, no watchdog
  return Send(FormatWatchdogFeed(settings_.axis, line_options()));
}

Status OdriveTurntable::WaitForState(AxisState wanted, double timeout_s) {
  const Clock::time_point deadline = Clock::now() + Seconds(timeout_s);
  int64_t state = -1;
  while (true) {
    Result<int64_t> s = ReadInteger(AxisProperty(settings_.axis, "current_state"));
    if (!s.ok()) return s.status();
    state = *s;
    if (state == static_cast<int>(wanted)) return Status::Ok();
    if (Clock::now() >= deadline) break;
    // Keep the watchdog fed while the axis gets there.
    SAMARA_RETURN_IF_ERROR(FeedWatchdog());
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  Result<int64_t> error = ReadInteger(AxisProperty(settings_.axis, "error"));
  return FailedPreconditionError(fmt::format(
      "{}: axis is in state {} ({}), not {} after {} s; axis.error = {}", Where(), state,
      AxisStateName(static_cast<int>(state)), AxisStateName(static_cast<int>(wanted)), timeout_s,
      error.ok() ? fmt::format("0x{:x}", *error) : error.status().message()));
}

Result<OdriveProbe> OdriveTurntable::Probe() {
  if (state() != LifecycleState::kUnconfigured) {
    return FailedPreconditionError(Where() + ": probe only while unconfigured");
  }
  io::SerialOptions options;
  options.baud = settings_.baud;
  Result<io::SerialPort> port = io::SerialPort::Open(settings_.device_path, options);
  if (!port.ok()) return Status(port.status().code(), Where() + ": " + port.status().message());
  port_ = std::move(*port);
  port_.set_max_line_bytes(kOdriveV3.max_line_length);
  resync_needed_ = true;
  unanswered_ = 0;
  auto probe = [&]() -> Result<OdriveProbe> {
    OdriveProbe p;
    int64_t major = 0, minor = 0, revision = 0, state = 0, error = 0;
    SAMARA_ASSIGN_OR_RETURN(major, ReadInteger(kFwVersionMajor));
    SAMARA_ASSIGN_OR_RETURN(minor, ReadInteger(kFwVersionMinor));
    SAMARA_ASSIGN_OR_RETURN(revision, ReadInteger(kFwVersionRevision));
    Result<FirmwareVersion> version = MakeFirmwareVersion(major, minor, revision);
    if (!version.ok())
      return Status(version.status().code(), Where() + ": " + version.status().message());
    p.firmware = *version;
    SAMARA_ASSIGN_OR_RETURN(state, ReadInteger(AxisProperty(settings_.axis, "current_state")));
    SAMARA_ASSIGN_OR_RETURN(error, ReadInteger(AxisProperty(settings_.axis, "error")));
    SAMARA_ASSIGN_OR_RETURN(p.vbus_voltage_V, ReadFloat("vbus_voltage"));
    p.axis_state = static_cast<int>(state);
    p.axis_error = static_cast<uint32_t>(error);
    return p;
  };
  Result<OdriveProbe> p = probe();
  port_.Close();
  return p;
}

Status OdriveTurntable::OnConfigure() {
  io::SerialOptions options;
  options.baud = settings_.baud;
  Result<io::SerialPort> port = io::SerialPort::Open(settings_.device_path, options);
  if (!port.ok()) return Status(port.status().code(), Where() + ": " + port.status().message());
  port_ = std::move(*port);
  port_.set_max_line_bytes(kOdriveV3.max_line_length);
  firmware_ = {};
  last_raw_position_turns_.reset();
  unwrapped_position_turns_ = 0.0;
  commanded_rate_rad_per_s_ = 0.0;
  device_flags_ = kTurntableFaultNone;
  fault_stop_sent_ = false;
  // Whatever the board printed before we opened the port is not a reply.
  resync_needed_ = true;
  unanswered_ = 0;

  Result<int64_t> major = ReadInteger(kFwVersionMajor);
  if (!major.ok()) return major.status();
  Result<int64_t> minor = ReadInteger(kFwVersionMinor);
  if (!minor.ok()) return minor.status();
  Result<int64_t> revision = ReadInteger(kFwVersionRevision);
  if (!revision.ok()) return revision.status();
  Result<FirmwareVersion> version = MakeFirmwareVersion(*major, *minor, *revision);
  if (!version.ok()) return Status(version.status().code(), Where() + ": " + version.status().message());
  firmware_ = *version;

  if (firmware_.uses_encoder_counts() && !settings_.counts_per_rev) {
    return FailedPreconditionError(fmt::format(
        "{}: firmware {} reports encoder counts, not turns: set counts_per_rev (e.g. 8192 for "
        "a CUI AMT102 at its default)",
        Where(), firmware_.ToString()));
  }
  if (!firmware_.arms_watchdog_over_ascii()) {
    if (!settings_.allow_host_watchdog_only) {
      return FailedPreconditionError(fmt::format(
          "{}: firmware {} does not arm its watchdog for ASCII commands, so the turntable would "
          "keep spinning if the host died; upgrade to 0.5.x or set allow_host_watchdog_only = "
          "true to rely on the runtime's watchdog alone",
          Where(), firmware_.ToString()));
    }
    spdlog::warn(
        "{}: firmware {} does NOT arm the device watchdog over ASCII. Only the host watchdog "
        "(drivers/runtime) stops the turntable if commands stop; if the host dies, the "
        "turntable keeps its last speed. Upgrade the firmware to 0.5.x.",
        Where(), firmware_.ToString());
  }

  // Errors left from a previous run would keep the axis out of closed loop.
  // motor/encoder/controller error are best effort: not every firmware has
  // them writable, and the axis error read-back below is what counts.
  for (const char* sub : {"motor.error", "encoder.error", "controller.error"}) {
    SAMARA_RETURN_IF_ERROR(Send(FormatWrite(AxisProperty(settings_.axis, sub), int64_t{0},
                                            line_options())));
  }
  SAMARA_RETURN_IF_ERROR(WriteChecked(AxisProperty(settings_.axis, "error"), int64_t{0}));

  if (firmware_.arms_watchdog_over_ascii()) {
    if (settings_.watchdog_timeout_s > 0.0) {
      SAMARA_RETURN_IF_ERROR(WriteChecked(AxisProperty(settings_.axis, "config.watchdog_timeout"),
                                          settings_.watchdog_timeout_s));
      SAMARA_RETURN_IF_ERROR(
          WriteChecked(AxisProperty(settings_.axis, "config.enable_watchdog"), int64_t{1}));
    } else {
      spdlog::warn("{}: watchdog_timeout_s = 0: the device watchdog is left as configured on the "
                   "board; only the host watchdog is known to be active",
                   Where());
    }
  }
  SAMARA_RETURN_IF_ERROR(WriteChecked(AxisProperty(settings_.axis, "controller.config.control_mode"),
                                      int64_t{kControlModeVelocity}));
  SAMARA_RETURN_IF_ERROR(ConfigureSpeedLimits());
  return SendVelocity(0.0);
}

Status OdriveTurntable::ConfigureSpeedLimits() {
  max_rate_rad_per_s_.reset();
  device_ramps_ = false;
  Result<double> vel_limit = ReadFloat(AxisProperty(settings_.axis, "controller.config.vel_limit"));
  if (vel_limit.ok()) {
    max_rate_rad_per_s_ = std::abs(*vel_limit / units_per_turn() * rad_per_motor_turn());
  } else if (vel_limit.status().code() == StatusCode::kFailedPrecondition) {
    // A refusal (0.4.x cannot print a large counts/s value): the limit
    // stays unknown and nothing is checked against it.
    spdlog::warn("{}: vel_limit not readable ({}): the rig's rate limit is not checked against it",
                 Where(), vel_limit.status().message());
  } else {
    return vel_limit.status();
  }
  if (device_ramp_rad_per_s2_ <= 0.0) return Status::Ok();
  if (firmware_.uses_encoder_counts()) {
    spdlog::warn(
        "{}: firmware {} has no velocity-ramp input mode: only the host ramps the turntable, and a "
        "stop after the host died is not ramped",
        Where(), firmware_.ToString());
    return Status::Ok();
  }
  const double turns_per_s2 = device_ramp_rad_per_s2_ / std::abs(rad_per_motor_turn());
  SAMARA_RETURN_IF_ERROR(
      WriteChecked(AxisProperty(settings_.axis, "controller.config.vel_ramp_rate"), turns_per_s2));
  SAMARA_RETURN_IF_ERROR(WriteChecked(AxisProperty(settings_.axis, "controller.config.input_mode"),
                                      int64_t{kInputModeVelRamp}));
  device_ramps_ = true;
  return Status::Ok();
}

Status OdriveTurntable::OnStart() {
  SAMARA_RETURN_IF_ERROR(SendVelocity(0.0));
  commanded_rate_rad_per_s_ = 0.0;
  SAMARA_RETURN_IF_ERROR(FeedWatchdog());
  // A watchdog that expired while the axis was idle leaves an error that
  // would refuse closed loop.
  SAMARA_RETURN_IF_ERROR(WriteChecked(AxisProperty(settings_.axis, "error"), int64_t{0}));
  SAMARA_RETURN_IF_ERROR(Send(FormatWrite(AxisProperty(settings_.axis, "requested_state"),
                                          int64_t{static_cast<int>(AxisState::kClosedLoopControl)},
                                          line_options())));
  SAMARA_RETURN_IF_ERROR(WaitForState(AxisState::kClosedLoopControl, settings_.closed_loop_timeout_s));
  device_flags_ = kTurntableFaultNone;
  next_state_check_ = Clock::now();  // the first read after start checks
  return Status::Ok();
}

Status OdriveTurntable::OnStop() {
  if (!port_.is_open()) return Status::Ok();
  const double was_rad_per_s = commanded_rate_rad_per_s_;
  commanded_rate_rad_per_s_ = 0.0;
  const Status zero = SendVelocity(0.0);
  // A fault's stop: the board ramps `v 0` down itself while the runtime
  // keeps reading it; waiting here would hold up the supply's switch-off.
  if (state() == LifecycleState::kFault && device_ramps_ && !fault_stop_sent_) {
    fault_stop_sent_ = true;
    return zero;
  }
  fault_stop_sent_ = false;
  // Idle lets the platform coast, so first let the speed loop brake it: in
  // ramp mode that takes the ramp's time from the speed it is at, and the
  // watchdog is fed meanwhile so that it does not idle the axis mid-ramp.
  const double ramp_s = device_ramps_ ? std::abs(was_rad_per_s) / device_ramp_rad_per_s2_ : 0.0;
  Clock::time_point deadline = Clock::now() + Seconds(settings_.stop_settle_timeout_s + ramp_s);
  bool first = true;
  while (zero.ok() && Clock::now() < deadline) {
    Result<Feedback> f = ReadFeedback();
    if (!f.ok()) break;
    const double rate = std::abs(f->velocity * rad_per_motor_turn());
    if (rate < kSettledRateRadPerS) break;
    if (first && device_ramps_) {
      deadline = std::max(deadline, Clock::now() + Seconds(settings_.stop_settle_timeout_s +
                                                           rate / device_ramp_rad_per_s2_));
    }
    first = false;
    if (device_ramps_ && !FeedWatchdog().ok()) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  const Status idle = Send(FormatWrite(AxisProperty(settings_.axis, "requested_state"),
                                       int64_t{static_cast<int>(AxisState::kIdle)}, line_options()));
  return zero.ok() ? idle : zero;
}

Status OdriveTurntable::CommandRate(double rate_rad_per_s) {
  if (!active()) {
    return FailedPreconditionError(fmt::format("{}: rate command in state {}", Where(),
                                               LifecycleStateName(state())));
  }
  if (!std::isfinite(rate_rad_per_s)) {
    return InvalidArgumentError(fmt::format("{}: rate {} is not finite", Where(), rate_rad_per_s));
  }
  SAMARA_RETURN_IF_ERROR(SendVelocity(rate_rad_per_s / rad_per_motor_turn()));
  commanded_rate_rad_per_s_ = rate_rad_per_s;
  return Status::Ok();
}

Result<TurntableState> OdriveTurntable::ReadState() {
  if (state() == LifecycleState::kUnconfigured || !port_.is_open()) {
    return FailedPreconditionError(Where() + ": not configured");
  }
  TurntableState s;
  s.commanded_rate_rad_per_s = commanded_rate_rad_per_s_;
  const int64_t before = HostUtimeNow();
  Result<Feedback> f = ReadFeedback();
  const int64_t after = HostUtimeNow();
  s.time.receive_utime = after;
  if (f.ok()) {
    ++counters_.samples;
    // The firmware samples between our request and its reply.
    s.time.sample_utime = before + (after - before) / 2;
    double position = f->position;
    if (settings_.position_wrap_turns > 0.0) {
      if (last_raw_position_turns_) {
        const double wrap = settings_.position_wrap_turns;
        double delta = position - *last_raw_position_turns_;
        delta -= wrap * std::round(delta / wrap);
        unwrapped_position_turns_ += delta;
      } else {
        unwrapped_position_turns_ = position;
      }
      last_raw_position_turns_ = f->position;
      position = unwrapped_position_turns_;
    }
    s.angle_rad = position * rad_per_motor_turn();
    s.rate_rad_per_s = f->velocity * rad_per_motor_turn();
  } else {
    if (f.status().code() == StatusCode::kUnavailable) return f.status();
    s.time.sample_utime = after;
    s.angle_rad = std::numeric_limits<double>::quiet_NaN();
    s.rate_rad_per_s = std::numeric_limits<double>::quiet_NaN();
    s.fault_flags |= kTurntableFaultNoFeedback;
  }

  // The board ramps a fault's stop down: while the host still reads it,
  // the watchdog must not idle the axis (and let it coast) mid-ramp.
  if (state() == LifecycleState::kFault && fault_stop_sent_) {
    if (Status fed = FeedWatchdog(); fed.code() == StatusCode::kUnavailable) return fed;
  }
  if (active() && Clock::now() >= next_state_check_) {
    next_state_check_ = Clock::now() + Seconds(settings_.state_check_interval_s);
    Result<int64_t> axis_state = ReadInteger(AxisProperty(settings_.axis, "current_state"));
    if (axis_state.ok()) {
      device_flags_ = kTurntableFaultNone;
      if (*axis_state != static_cast<int>(AxisState::kClosedLoopControl)) {
        device_flags_ |= kTurntableFaultDevice;
        Result<int64_t> error = ReadInteger(AxisProperty(settings_.axis, "error"));
        if (error.ok() && (static_cast<uint64_t>(*error) & kAxisErrorWatchdogExpired)) {
          device_flags_ |= kTurntableFaultWatchdog;
        }
        // The turntable no longer obeys: a fault, not only a flag.
        Fault(FailedPreconditionError(
            fmt::format("{}: the axis left closed loop: state {} ({}), axis.error = {}", Where(),
                        *axis_state, AxisStateName(static_cast<int>(*axis_state)),
                        error.ok() ? fmt::format("0x{:x}", *error) : error.status().message())));
      }
    } else if (axis_state.status().code() == StatusCode::kUnavailable) {
      return axis_state.status();
    } else {
      s.fault_flags |= kTurntableFaultNoFeedback;
    }
  }
  s.fault_flags |= device_flags_;
  return s;
}

std::string DeviceWatchdogOffReason(const OdriveSettings& settings) {
  if (settings.watchdog_timeout_s == 0.0) {
    return "watchdog_timeout_s = 0 leaves the ODrive's own watchdog as the board has it, possibly off";
  }
  if (settings.allow_host_watchdog_only) {
    return "allow_host_watchdog_only = true lets it run with no device watchdog (0.4.x firmware)";
  }
  return "";
}

Result<std::string> DeviceWatchdogOffReason(std::string_view uri, const toml::table& settings) {
  Result<OdriveSettings> s = ParseOdriveSettings(uri, settings);
  if (!s.ok()) return s.status();
  return DeviceWatchdogOffReason(*s);
}

Result<std::unique_ptr<TurntableDriver>> CreateOdriveTurntable(std::string_view uri,
                                                               const toml::table& settings) {
  Result<OdriveSettings> s = ParseOdriveSettings(uri, settings);
  if (!s.ok()) return s.status();
  return std::unique_ptr<TurntableDriver>(
      std::make_unique<OdriveTurntable>(std::string(uri), std::move(*s)));
}

}  // namespace samara::drivers::odrive
