#include "test/emulators/odrive/odrive_emulator.h"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <optional>

namespace samara::emulators {
namespace {

using Clock = std::chrono::steady_clock;
using drivers::odrive::Command;
using drivers::odrive::kAxisErrorWatchdogExpired;

constexpr int kClosedLoop = 8;
constexpr int kIdle = 1;

std::optional<double> ToDouble(std::string_view s) {
  double v = 0.0;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || p != s.data() + s.size()) return std::nullopt;
  return v;
}

std::optional<int64_t> ToInt(std::string_view s) {
  int64_t v = 0;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || p != s.data() + s.size()) return std::nullopt;
  return v;
}

std::optional<bool> ToBool(std::string_view s) {
  if (s == "1" || s == "True" || s == "true") return true;
  if (s == "0" || s == "False" || s == "false") return false;
  return std::nullopt;
}

// Splits "axis0.config.watchdog_timeout" into 0 and "config.watchdog_timeout".
std::optional<std::pair<int, std::string>> SplitAxis(const std::string& name) {
  if (!name.starts_with("axis") || name.size() < 7 || name[5] != '.') return std::nullopt;
  if (name[4] != '0' && name[4] != '1') return std::nullopt;
  return std::pair{name[4] - '0', name.substr(6)};
}

}  // namespace

Result<std::unique_ptr<OdriveEmulator>> OdriveEmulator::Start(OdriveEmulatorOptions options) {
  Result<io::PtyPair> pty = io::PtyPair::Open();
  if (!pty.ok()) return pty.status();
  std::unique_ptr<OdriveEmulator> e(new OdriveEmulator(std::move(*pty), options));
  e->thread_ = std::jthread([raw = e.get()](std::stop_token stop) { raw->Serve(stop); });
  return e;
}

OdriveEmulator::OdriveEmulator(io::PtyPair pty, OdriveEmulatorOptions options)
    : pty_(std::move(pty)), path_(pty_.slave_path()), options_(options), rng_(options.seed) {
  last_advance_ = Clock::now();
  for (Axis& a : axes_) {
    a.pos = options_.initial_position_turns;
    a.vel_limit = options_.vel_limit_turns_per_s;
  }
}

OdriveEmulator::~OdriveEmulator() {
  thread_.request_stop();
  if (thread_.joinable()) thread_.join();
}

void OdriveEmulator::InjectFault(OdriveFault fault, int count, std::chrono::milliseconds delay) {
  std::lock_guard lock(mutex_);
  fault_ = fault;
  fault_count_ = count;
  reply_delay_ = delay;
}

int OdriveEmulator::axis_state(int axis) const {
  std::lock_guard lock(mutex_);
  return axes_[axis].state;
}
uint32_t OdriveEmulator::axis_error(int axis) const {
  std::lock_guard lock(mutex_);
  return axes_[axis].error;
}
double OdriveEmulator::velocity_setpoint_turns_per_s(int axis) const {
  std::lock_guard lock(mutex_);
  return axes_[axis].input_vel;
}
double OdriveEmulator::velocity_turns_per_s(int axis) const {
  std::lock_guard lock(mutex_);
  return axes_[axis].vel;
}
double OdriveEmulator::position_turns(int axis) const {
  std::lock_guard lock(mutex_);
  return axes_[axis].pos;
}
std::pair<Clock::time_point, double> OdriveEmulator::velocity_sample(int axis) const {
  std::lock_guard lock(mutex_);
  return {last_advance_, axes_[axis].vel};
}
int OdriveEmulator::input_mode(int axis) const {
  std::lock_guard lock(mutex_);
  return axes_[axis].input_mode;
}
double OdriveEmulator::vel_ramp_rate_turns_per_s2(int axis) const {
  std::lock_guard lock(mutex_);
  return axes_[axis].vel_ramp_rate;
}
double OdriveEmulator::vel_setpoint_turns_per_s(int axis) const {
  std::lock_guard lock(mutex_);
  return axes_[axis].vel_setpoint;
}
bool OdriveEmulator::watchdog_enabled(int axis) const {
  std::lock_guard lock(mutex_);
  return axes_[axis].enable_watchdog;
}
double OdriveEmulator::watchdog_timeout_s(int axis) const {
  std::lock_guard lock(mutex_);
  return axes_[axis].watchdog_timeout;
}
void OdriveEmulator::set_position_turns(int axis, double turns) {
  std::lock_guard lock(mutex_);
  axes_[axis].pos = turns;
}
void OdriveEmulator::TripAxis(int axis, uint32_t error) {
  std::lock_guard lock(mutex_);
  Advance(Clock::now());
  axes_[axis].error |= error;
  axes_[axis].state = kIdle;
}

double OdriveEmulator::units() const {
  return options_.firmware.uses_encoder_counts() ? options_.counts_per_rev : 1.0;
}

void OdriveEmulator::Advance(Clock::time_point now) {
  const double tau = options_.velocity_time_constant_s;
  auto follow = [tau](Axis& a, double target, double dt) {
    const double decay = std::exp(-dt / tau);
    a.pos += target * dt + (a.vel - target) * tau * (1.0 - decay);
    a.vel = target + (a.vel - target) * decay;
  };
  // Closed loop: the setpoint is the (clamped) input, in ramp mode moved
  // towards it at vel_ramp_rate, in steps short enough that the speed
  // follows a ramp rather than a staircase. Idle: the motor coasts.
  auto integrate = [&follow](Axis& a, double input, double dt) {
    if (dt <= 0.0) return;
    if (a.state != kClosedLoop) {
      a.vel_setpoint = 0.0;
      follow(a, 0.0, dt);
      return;
    }
    const double wanted = std::clamp(input, -a.vel_limit, a.vel_limit);
    if (a.input_mode != 2) {
      a.vel_setpoint = wanted;
      follow(a, wanted, dt);
      return;
    }
    constexpr double kStepS = 0.0005;
    for (double left = dt; left > 0.0; left -= kStepS) {
      const double h = std::min(kStepS, left);
      const double max_change = a.vel_ramp_rate * h;
      a.vel_setpoint += std::clamp(wanted - a.vel_setpoint, -max_change, max_change);
      follow(a, a.vel_setpoint, h);
    }
  };
  for (Axis& a : axes_) {
    Clock::time_point t = last_advance_;
    if (a.state == kClosedLoop && a.enable_watchdog && a.watchdog_timeout > 0.0 &&
        options_.firmware.arms_watchdog_over_ascii()) {
      const auto expiry = a.last_feed + std::chrono::duration_cast<Clock::duration>(
                                            std::chrono::duration<double>(a.watchdog_timeout));
      if (expiry < now) {
        // Closed loop up to the expiry, then idle: the motor coasts.
        integrate(a, a.input_vel, std::chrono::duration<double>(std::max(expiry, t) - t).count());
        t = std::max(expiry, t);
        a.state = kIdle;
        a.error |= kAxisErrorWatchdogExpired;
        ++watchdog_expiries_;
      }
    }
    integrate(a, a.input_vel, std::chrono::duration<double>(now - t).count());
  }
  last_advance_ = now;
}

void OdriveEmulator::Serve(std::stop_token stop) {
  io::FdStream& master = pty_.master();
  master.set_max_line_bytes(drivers::odrive::kOdriveV3.max_line_length);
  // When this thread last ran: a line read now may have waited since then
  // (this thread stalled on a loaded host, not the host late), so the
  // device's time is advanced only that far before the line is handled —
  // else a feed that came in time would find the watchdog expired.
  Clock::time_point ran = Clock::now();
  while (!stop.stop_requested()) {
    Result<std::string> line = master.ReadLine(std::chrono::milliseconds(5));
    {
      std::lock_guard lock(mutex_);
      const Clock::time_point now = Clock::now();
      Advance(line.ok() ? std::min(now, std::max(ran, last_advance_)) : now);
    }
    ran = Clock::now();
    if (!line.ok()) {
      if (line.status().code() == StatusCode::kUnavailable) {
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
      }
      continue;
    }
    // The firmware's reader ends a line at '!' too.
    std::string_view rest(*line);
    for (;;) {
      const size_t bang = rest.find('!');
      HandleLine(rest.substr(0, bang));
      if (bang == std::string_view::npos) break;
      rest.remove_prefix(bang + 1);
    }
  }
}

void OdriveEmulator::HandleLine(std::string_view line) {
  if (line.empty()) return;
  ++lines_received_;
  {
    std::lock_guard lock(mutex_);
    if (fault_ == OdriveFault::kSilent && fault_count_ != 0) {
      if (fault_count_ > 0) --fault_count_;
      return;
    }
  }
  Result<Command> command = drivers::odrive::ParseCommandLine(line);
  if (!command.ok()) {
    // The firmware drops a line failing its checksum without a word.
    if (command.status().code() == StatusCode::kDataLoss) ++checksum_failures_;
    return;
  }
  ++op_counts_[static_cast<unsigned char>(command->op)];
  if (command->had_checksum) ++checksummed_lines_;
  std::string reply;
  {
    std::lock_guard lock(mutex_);
    reply = Handle(*command);
  }
  if (!reply.empty()) Reply(reply, command->had_checksum, command->op == 'f');
}

std::string OdriveEmulator::Handle(const Command& c) {
  auto axis_arg = [&](std::optional<int>* axis) -> std::string {
    if (c.args.empty()) return "invalid command format";
    std::optional<int64_t> n = ToInt(c.args[0]);
    if (!n) return "invalid command format";
    if (*n < 0 || *n > 1) return fmt::format("invalid motor {}", *n);
    *axis = static_cast<int>(*n);
    return "";
  };
  std::optional<int> axis;
  const bool has_f_and_u = options_.firmware.has_feedback_command();
  switch (c.op) {
    case 'v': {
      if (c.args.size() < 2 || c.args.size() > 3) return "invalid command format";
      if (std::string e = axis_arg(&axis); !e.empty()) return e;
      std::optional<double> vel = ToDouble(c.args[1]);
      std::optional<double> torque = c.args.size() == 3 ? ToDouble(c.args[2]) : 0.0;
      if (!vel || !torque) return "invalid command format";
      Axis& a = axes_[*axis];
      a.control_mode = 2;
      a.input_vel = *vel / units();
      a.input_torque = *torque;
      a.last_feed = Clock::now();
      ++velocity_commands_;
      return "";
    }
    case 'u': {
      if (!has_f_and_u) return "unknown command";
      if (c.args.size() != 1) return "invalid command format";
      if (std::string e = axis_arg(&axis); !e.empty()) return e;
      axes_[*axis].last_feed = Clock::now();
      return "";
    }
    case 'f': {
      if (!has_f_and_u) return "unknown command";
      if (c.args.size() != 1) return "invalid command format";
      if (std::string e = axis_arg(&axis); !e.empty()) return e;
      const Axis& a = axes_[*axis];
      double pos = a.pos;
      if (options_.position_wrap_turns > 0.0) {
        pos = std::fmod(pos, options_.position_wrap_turns);
        if (pos < 0.0) pos += options_.position_wrap_turns;
      }
      return fmt::format("{:.6f} {:.6f}", pos * units(), a.vel * units());
    }
    case 'r': {
      if (c.args.size() != 1) return "invalid command format";
      std::string value = ReadProperty(c.args[0]);
      if (options_.max_property_chars > 0 && value.size() > options_.max_property_chars &&
          value != "invalid property") {
        return "not implemented";
      }
      return value;
    }
    case 'w':
      if (c.args.size() != 2) return "invalid command format";
      return WriteProperty(c.args[0], c.args[1]);
    default:
      return "unknown command";
  }
}

std::string OdriveEmulator::ReadProperty(const std::string& name) {
  const drivers::odrive::FirmwareVersion& fw = options_.firmware;
  if (name == "fw_version_major") return fmt::format("{}", fw.major);
  if (name == "fw_version_minor") return fmt::format("{}", fw.minor);
  if (name == "fw_version_revision") return fmt::format("{}", fw.revision);
  if (name == "vbus_voltage") return fmt::format("{:.6f}", options_.vbus_voltage);
  auto split = SplitAxis(name);
  if (!split) return "invalid property";
  const Axis& a = axes_[split->first];
  const std::string& p = split->second;
  const bool legacy = fw.uses_encoder_counts();
  if (p == "current_state") return fmt::format("{}", a.state);
  if (p == "requested_state") return fmt::format("{}", a.requested_state);
  if (p == "error") return fmt::format("{}", a.error);
  if (p == "motor.error" || p == "encoder.error" || p == "controller.error") return "0";
  if (p == "config.watchdog_timeout") return fmt::format("{:.6f}", a.watchdog_timeout);
  if (p == "config.enable_watchdog" && !legacy) return a.enable_watchdog ? "1" : "0";
  if (p == "controller.config.control_mode") return fmt::format("{}", a.control_mode);
  if (p == "controller.config.vel_limit") return fmt::format("{:.6f}", a.vel_limit * units());
  if (p == "controller.config.input_mode" && !legacy) return fmt::format("{}", a.input_mode);
  if (p == "controller.config.vel_ramp_rate" && !legacy) {
    return fmt::format("{:.6f}", a.vel_ramp_rate * units());
  }
  if (p == (legacy ? "controller.vel_setpoint" : "controller.input_vel")) {
    return fmt::format("{:.6f}", a.input_vel * units());
  }
  if (p == "encoder.pos_estimate") return fmt::format("{:.6f}", a.pos * units());
  if (p == "encoder.vel_estimate") return fmt::format("{:.6f}", a.vel * units());
  return "invalid property";
}

std::string OdriveEmulator::WriteProperty(const std::string& name, const std::string& value) {
  auto split = SplitAxis(name);
  if (!split) return "invalid property";
  Axis& a = axes_[split->first];
  const std::string& p = split->second;
  const bool legacy = options_.firmware.uses_encoder_counts();
  if (p == "requested_state") {
    std::optional<int64_t> s = ToInt(value);
    if (!s) return "not implemented";
    // Calibration sequences are not modelled: the axis is calibrated.
    if (*s == kClosedLoop && a.error == 0) {
      a.state = kClosedLoop;
      a.last_feed = Clock::now();
    } else if (*s == kIdle) {
      a.state = kIdle;
    }
    a.requested_state = 0;  // consumed by the state machine
    return "";
  }
  if (p == "error" || p == "motor.error" || p == "encoder.error" || p == "controller.error") {
    std::optional<int64_t> e = ToInt(value);
    if (!e) return "not implemented";
    if (p == "error") a.error = static_cast<uint32_t>(*e);
    return "";
  }
  if (p == "config.watchdog_timeout") {
    std::optional<double> t = ToDouble(value);
    if (!t) return "not implemented";
    a.watchdog_timeout = static_cast<float>(*t);  // the firmware stores float32
    return "";
  }
  if (p == "config.enable_watchdog" && !legacy) {
    std::optional<bool> b = ToBool(value);
    if (!b) return "not implemented";
    a.enable_watchdog = *b;
    a.last_feed = Clock::now();
    return "";
  }
  if (p == "controller.config.input_mode" && !legacy) {
    std::optional<int64_t> m = ToInt(value);
    if (!m || *m < 0 || *m > 9) return "not implemented";
    a.input_mode = static_cast<int>(*m);
    return "";
  }
  if (p == "controller.config.vel_ramp_rate" && !legacy) {
    std::optional<double> r = ToDouble(value);
    if (!r || !(*r >= 0.0)) return "not implemented";
    a.vel_ramp_rate = static_cast<float>(*r / units());
    return "";
  }
  if (p == "controller.config.vel_limit") {
    std::optional<double> r = ToDouble(value);
    if (!r || !(*r > 0.0)) return "not implemented";
    a.vel_limit = static_cast<float>(*r / units());
    return "";
  }
  if (p == "controller.config.control_mode") {
    std::optional<int64_t> m = ToInt(value);
    if (!m) return "not implemented";
    a.control_mode = static_cast<int>(*m);
    return "";
  }
  return "invalid property";
}

void OdriveEmulator::Reply(const std::string& text, bool checksum, bool is_feedback) {
  OdriveFault fault = OdriveFault::kNone;
  std::chrono::milliseconds delay{0};
  std::string garbage;
  {
    std::lock_guard lock(mutex_);
    const bool feedback_only =
        fault_ == OdriveFault::kNanFeedback || fault_ == OdriveFault::kHugeFeedback;
    if (fault_count_ != 0 && fault_ != OdriveFault::kSilent && (!feedback_only || is_feedback)) {
      fault = fault_;
      delay = reply_delay_;
      if (fault_count_ > 0) --fault_count_;
    }
    std::uniform_int_distribution<int> length(4, 24), byte(0, 255);
    const int n = length(rng_);
    for (int i = 0; i < n; ++i) {
      char c = static_cast<char>(byte(rng_));
      if (c == '\r' || c == '\n') c = '#';
      garbage += c;
    }
  }
  std::string out;
  switch (fault) {
    case OdriveFault::kNone:
    case OdriveFault::kSilent:
      out = drivers::odrive::FrameReply(text, checksum);
      break;
    case OdriveFault::kGarbage:
      out = garbage + "\r\n";
      break;
    case OdriveFault::kGarbagePrefix:
      out = garbage + drivers::odrive::FrameReply(text, checksum);
      break;
    case OdriveFault::kBadChecksum:
      out = fmt::format("{}*{}\r\n", text, (drivers::odrive::Checksum(text) + 1) % 256);
      break;
    case OdriveFault::kNanFeedback:
      out = drivers::odrive::FrameReply("nan nan", checksum);
      break;
    case OdriveFault::kHugeFeedback:
      out = drivers::odrive::FrameReply("0.000000 1000000000000000019884624838656.000000", checksum);
      break;
    case OdriveFault::kPartialLine: {
      out = drivers::odrive::FrameReply(text, checksum);
      out.resize(out.size() - 2);  // no CR LF
      break;
    }
    case OdriveFault::kDelayed:
      std::this_thread::sleep_for(delay);
      out = drivers::odrive::FrameReply(text, checksum);
      break;
    case OdriveFault::kLateUnknownCommand:
      out = drivers::odrive::FrameReply("unknown command", checksum) +
            drivers::odrive::FrameReply(text, checksum);
      break;
  }
  (void)pty_.master().WriteAll(out, std::chrono::milliseconds(200));
}

}  // namespace samara::emulators
