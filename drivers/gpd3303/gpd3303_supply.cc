#include "drivers/gpd3303/gpd3303_supply.h"

#include <fmt/format.h>

#include <cmath>
#include <functional>
#include <thread>
#include <utility>

#include "drivers/common/backend_settings.h"

namespace samara::drivers::gpd3303 {
namespace {

// A channel's readings are polled at most this often (docs/devices.md: ≤ 10 Hz).
constexpr std::chrono::milliseconds kMinPollInterval(100);
// Pacing margin over the nominal response times: "≈ 70 ms" is not a bound.
constexpr double kPacingMargin = 1.1;
constexpr std::chrono::milliseconds kPacingGuard(3);

}  // namespace

Result<Gpd3303Settings> ParseGpd3303Settings(std::string_view uri, const toml::table& settings) {
  Result<BackendSettings> parsed =
      BackendSettings::Parse(uri, settings,
                             {"baud", "status_bit_order", "verify_setpoints", "reply_timeout_s",
                              "status_interval_s", "response_time_scale", "deadman_timeout_s"});
  if (!parsed.ok()) return parsed.status();
  const BackendSettings& r = *parsed;
  SAMARA_RETURN_IF_ERROR(r.ExpectScheme({"gpd3303"}));
  Gpd3303Settings s;
  SAMARA_ASSIGN_OR_RETURN(s.device_path, r.DevicePath("/dev/ttyUSB0"));
  int64_t baud = 0;
  SAMARA_ASSIGN_OR_RETURN(baud, r.Int("baud", s.baud, 1, 4000000));
  if (!IsSupportedBaud(static_cast<int>(baud))) {
    return InvalidArgumentError(r.Where("baud") +
                                fmt::format(": {} is not 115200, 57600 or 9600", baud));
  }
  s.baud = static_cast<int>(baud);
  std::string order;
  SAMARA_ASSIGN_OR_RETURN(order, r.String("status_bit_order", StatusBitOrderName(s.status_bit_order)));
  Result<StatusBitOrder> parsed_order = ParseStatusBitOrder(order);
  if (!parsed_order.ok()) {
    return InvalidArgumentError(r.Where("status_bit_order") + ": " + parsed_order.status().message());
  }
  s.status_bit_order = *parsed_order;
  SAMARA_ASSIGN_OR_RETURN(s.verify_setpoints, r.Bool("verify_setpoints", s.verify_setpoints));
  SAMARA_ASSIGN_OR_RETURN(s.reply_timeout_s, r.PositiveDouble("reply_timeout_s", s.reply_timeout_s));
  SAMARA_ASSIGN_OR_RETURN(s.status_interval_s,
                          r.PositiveDouble("status_interval_s", s.status_interval_s));
  SAMARA_ASSIGN_OR_RETURN(s.response_time_scale,
                          r.PositiveDouble("response_time_scale", s.response_time_scale));
  SAMARA_ASSIGN_OR_RETURN(s.deadman_timeout_s, r.PositiveDouble("deadman_timeout_s", s.deadman_timeout_s));
  if (s.response_time_scale > 1.0) {
    return OutOfRangeError(r.Where("response_time_scale") + ": must be in (0, 1]");
  }
  return s;
}

Gpd3303Supply::Gpd3303Supply(std::string name, Gpd3303Settings settings)
    : BenchSupply(std::move(name)), settings_(std::move(settings)) {}

std::string Gpd3303Supply::Where() const {
  return fmt::format("{} (gpd3303 {})", name(), settings_.device_path);
}

Status Gpd3303Supply::CheckUsable(int channel) const {
  if (state() == LifecycleState::kUnconfigured || state() == LifecycleState::kFault ||
      !port_.is_open()) {
    return FailedPreconditionError(fmt::format("{}: not usable in state {}", Where(),
                                               LifecycleStateName(state())));
  }
  if (channel < 1 || channel > channel_count()) {
    return InvalidArgumentError(fmt::format("{}: no channel {} (1..{})", Where(), channel,
                                            channel_count()));
  }
  return Status::Ok();
}

Gpd3303Supply::Clock::duration Gpd3303Supply::ResponseTime(Kind kind) const {
  const ModelInfo& m = model_ != nullptr ? *model_ : kGpd3303s;
  const std::chrono::milliseconds nominal = kind == Kind::kSet     ? m.set_response
                                            : kind == Kind::kQuery ? m.query_response
                                                                   : m.status_response;
  return std::chrono::duration_cast<Clock::duration>(
      nominal * (settings_.response_time_scale * kPacingMargin));
}

void Gpd3303Supply::WaitUntilReady() {
  const Clock::time_point now = Clock::now();
  if (now < ready_at_) std::this_thread::sleep_until(ready_at_);
}

Status Gpd3303Supply::Send(std::string_view line) {
  WaitUntilReady();
  Status s = port_.WriteAll(line, Seconds(settings_.reply_timeout_s));
  ready_at_ = Clock::now() + ResponseTime(Kind::kSet) + kPacingGuard;
  Beat();
  if (!s.ok()) return Status(s.code(), Where() + ": " + s.message());
  return Status::Ok();
}

Result<std::string> Gpd3303Supply::Query(std::string_view line, Kind kind,
                                         const std::function<Status(std::string_view)>& validate) {
  if (!port_.is_open()) return FailedPreconditionError(Where() + ": port is not open");
  std::string_view request = line.substr(0, line.size() - 1);  // without LF, for messages
  const auto response = ResponseTime(kind);
  const auto timeout =
      std::chrono::duration_cast<std::chrono::microseconds>(response) + Seconds(settings_.reply_timeout_s);
  Status last;
  for (int attempt = 0; attempt < 2; ++attempt) {
    WaitUntilReady();
    // A late reply to an earlier query must not pass for this one.
    if (Status f = port_.FlushInput(); !f.ok()) return Status(f.code(), Where() + ": " + f.message());
    Status w = port_.WriteAll(line, Seconds(settings_.reply_timeout_s));
    ready_at_ = Clock::now() + response + kPacingGuard;
    Beat();
    if (!w.ok()) return Status(w.code(), Where() + ": " + w.message());
    Result<std::string> reply = port_.ReadLine(timeout);
    if (!reply.ok()) {
      if (reply.status().code() == StatusCode::kUnavailable) {
        return Status(reply.status().code(), Where() + ": " + reply.status().message());
      }
      if (reply.status().code() == StatusCode::kDeadlineExceeded) {
        ++counters_.timeouts;
        last = DeadlineExceededError(fmt::format("{}: no reply to '{}' within {} ms", Where(), request,
                                                 std::chrono::duration_cast<std::chrono::milliseconds>(timeout).count()));
      } else {
        ++counters_.malformed;
        last = Status(reply.status().code(),
                      fmt::format("{}: reply to '{}': {}", Where(), request, reply.status().message()));
      }
      continue;
    }
    Status valid = validate(*reply);
    if (valid.ok()) {
      if (attempt > 0) {
        // This may have been the late reply to the first attempt; then the
        // retry's own reply is still coming and the unit is busy making it:
        // give it as long as a reply may take, and the next query's flush
        // discards it.
        ready_at_ = Clock::now() + timeout;
      }
      return std::move(*reply);
    }
    ++counters_.malformed;
    last = Status(valid.code(), fmt::format("{}: reply to '{}': {}", Where(), request, valid.message()));
  }
  return last;
}

Result<double> Gpd3303Supply::QueryReading(Reading reading, int channel) {
  Result<std::string> line = FormatQuery(*model_, reading, channel);
  if (!line.ok()) return Status(line.status().code(), Where() + ": " + line.status().message());
  double value = 0.0;
  Result<std::string> reply = Query(*line, Kind::kQuery, [&](std::string_view l) {
    Result<double> v = ParseReadingReply(*model_, reading, l);
    if (v.ok()) value = *v;
    return v.status();
  });
  if (!reply.ok()) return reply.status();
  return value;
}

Result<SupplyStatus> Gpd3303Supply::QueryStatus() {
  SupplyStatus status;
  Result<std::string> reply = Query(kStatusQuery, Kind::kStatus, [&](std::string_view l) {
    Result<SupplyStatus> s = ParseStatusReply(l, settings_.status_bit_order);
    if (s.ok()) status = *s;
    return s.status();
  });
  if (!reply.ok()) return reply.status();
  if (status.legacy_form) {
    // Two more lines follow the old form: take them off the line now, so
    // that they can never pass for the next reply.
    const auto timeout =
        std::chrono::duration_cast<std::chrono::microseconds>(ResponseTime(Kind::kQuery)) +
        Seconds(settings_.reply_timeout_s);
    for (int i = 0; i < kLegacyStatusExtraLines; ++i) {
      Result<std::string> extra = port_.ReadLine(timeout);
      if (!extra.ok()) break;
    }
  }
  status_ = status;
  status_time_ = Clock::now();
  return status;
}

std::string Gpd3303Supply::InstrumentError() {
  Result<std::string> reply =
      Query(kErrorQuery, Kind::kQuery, [](std::string_view l) { return UnframeReply(l).status(); });
  if (!reply.ok()) return "ERR? unanswered";
  Status e = ParseErrorReply(*reply);
  return e.ok() ? "ERR? reports no error" : e.message();
}

void Gpd3303Supply::Beat() {
  if (deadman_ != nullptr) deadman_->Beat(ready_at_);
}

Status Gpd3303Supply::DeadmanHealthy() const {
  if (deadman_ == nullptr || !deadman_->armed()) return Status::Ok();
  return deadman_->Healthy();
}

Status Gpd3303Supply::StartDeadman() {
  io::DeadmanOptions d;
  d.device = fmt::format("{} ({} on {})", name(), model_->model, settings_.device_path);
  d.off_command = FormatOutput(false);
  d.confirm_query = std::string(kStatusQuery);
  // The output is the sixth flag in the manual's order and in the old form
  // (five digits, X, the output); the reversed order has it third.
  d.confirm_digit = settings_.status_bit_order == StatusBitOrder::kReversed && !status_.legacy_form ? 2 : 5;
  d.off_response = std::chrono::ceil<std::chrono::milliseconds>(ResponseTime(Kind::kSet) + kPacingGuard);
  d.confirm_timeout = std::chrono::ceil<std::chrono::milliseconds>(ResponseTime(Kind::kStatus) + kPacingGuard +
                                                                   Seconds(settings_.reply_timeout_s));
  d.attempts = 2;
  d.beat_timeout = std::chrono::milliseconds(static_cast<int64_t>(std::ceil(settings_.deadman_timeout_s * 1e3)));
  Result<std::unique_ptr<io::SerialDeadman>> started = io::SerialDeadman::Start(port_.fd(), std::move(d));
  if (!started.ok()) return started.status();
  deadman_ = std::move(*started);
  deadman_->Beat(ready_at_);
  return Status::Ok();
}

Status Gpd3303Supply::OnStart() {
  // From here on the outputs may be on: a lost heartbeat switches them off.
  if (deadman_ == nullptr) return FailedPreconditionError(Where() + ": no dead-man supervisor (not configured)");
  SAMARA_RETURN_IF_ERROR(deadman_->Healthy());
  return deadman_->Arm();
}

Status Gpd3303Supply::OnConfigure() {
  model_ = nullptr;
  // A port opened again gets a supervisor of its own; the old one, disarmed
  // first, leaves without touching the line.
  if (deadman_ != nullptr) {
    (void)deadman_->Disarm();
    deadman_.reset();
  }
  io::SerialOptions options;
  options.baud = settings_.baud;
  Result<io::SerialPort> port = io::SerialPort::Open(settings_.device_path, options);
  if (!port.ok()) return Status(port.status().code(), Where() + ": " + port.status().message());
  port_ = std::move(*port);
  ready_at_ = Clock::now();
  last_poll_ = {};

  Identity id;
  Result<std::string> idn = Query(kIdentifyQuery, Kind::kQuery, [&](std::string_view l) {
    Result<Identity> parsed = ParseIdentityReply(l);
    if (parsed.ok()) id = *parsed;
    return parsed.status();
  });
  if (!idn.ok()) return idn.status();
  model_ = FindModel(id.model);
  if (model_ == nullptr) {
    return FailedPreconditionError(fmt::format("{}: *IDN? says '{}', which is not a GPD-3303S",
                                               Where(), *idn));
  }
  identity_ = id;

  Result<SupplyStatus> status = QueryStatus();
  if (status.status().code() == StatusCode::kInvalidArgument) {
    return InvalidArgumentError(status.status().message() +
                                " (is status_bit_order right? \"manual\" or \"reversed\")");
  }
  if (!status.ok()) return status.status();
  // The port's baud is known, so the baud field checks the bit order (the
  // old form does not report it).
  if (status->baud && *status->baud != settings_.baud) {
    return FailedPreconditionError(fmt::format(
        "{}: STATUS? decoded in '{}' bit order reports {} baud while the port runs at {}: set "
        "status_bit_order = \"{}\"",
        Where(), StatusBitOrderName(settings_.status_bit_order), *status->baud, settings_.baud,
        settings_.status_bit_order == StatusBitOrder::kManual ? "reversed" : "manual"));
  }
  for (int ch = 1; ch <= model_->channels; ++ch) {
    Result<double> v = QueryReading(Reading::kSetVoltage, ch);
    if (!v.ok()) return v.status();
    Result<double> i = QueryReading(Reading::kSetCurrent, ch);
    if (!i.ok()) return i.status();
    set_voltage_V_[ch] = *v;
    set_current_A_[ch] = *i;
  }
  return StartDeadman();
}

Status Gpd3303Supply::OnStop() {
  Status s = SwitchOffAndCheck();
  // Only an output read back off stands the supervisor down; otherwise it
  // tries again itself when this process ends.
  if (s.ok() && deadman_ != nullptr && confirmed_off_) (void)deadman_->Disarm();
  return s;
}

Status Gpd3303Supply::SwitchOffAndCheck() {
  confirmed_off_ = false;
  if (!port_.is_open()) return Status::Ok();
  Status s = Send(FormatOutput(false));
  if (!s.ok()) return s;
  status_.output_on = false;
  // Without a confirmed identity there is nothing to read back from.
  if (model_ == nullptr || !settings_.verify_setpoints) return Status::Ok();
  Result<SupplyStatus> status = QueryStatus();
  if (status.ok() && !status->output_on) {
    confirmed_off_ = true;
    return Status::Ok();
  }
  // Once more: the outputs must be off.
  SAMARA_RETURN_IF_ERROR(Send(FormatOutput(false)));
  status = QueryStatus();
  if (!status.ok()) return status.status();
  if (status->output_on) {
    return FailedPreconditionError(Where() + ": outputs still on after OUT0 twice");
  }
  confirmed_off_ = true;
  return Status::Ok();
}

Result<bool> Gpd3303Supply::ReadBackOutputsOff() {
  if (!port_.is_open()) return FailedPreconditionError(Where() + ": the port is not open");
  if (model_ == nullptr) return FailedPreconditionError(Where() + ": not identified, nothing to read back");
  Result<SupplyStatus> status = QueryStatus();
  if (!status.ok()) return status.status();
  // Read back off after the stop (verify_setpoints = false skips that
  // stop's own read-back): the supervisor may stand down.
  if (!status->output_on && !active() && deadman_ != nullptr) (void)deadman_->Disarm();
  return !status->output_on;
}

Result<std::string> Gpd3303Supply::Identify() {
  if (!port_.is_open()) return FailedPreconditionError(Where() + ": not configured");
  Result<std::string> reply = Query(kIdentifyQuery, Kind::kQuery, [](std::string_view l) {
    return ParseIdentityReply(l).status();
  });
  if (!reply.ok()) return reply.status();
  return std::string(*UnframeReply(*reply));
}

std::optional<SupplyChannelRange> Gpd3303Supply::ChannelRange(int channel) const {
  if (model_ == nullptr || channel < 1 || channel > model_->channels) return std::nullopt;
  const ChannelLimits l = LimitsInMode(*model_, status_.tracking, channel);
  return SupplyChannelRange{model_->model, TrackingModeName(status_.tracking), l.max_voltage_V,
                            l.max_current_A, l.programmable};
}

Status Gpd3303Supply::SetAndVerify(Reading setpoint, int channel, double value) {
  SAMARA_RETURN_IF_ERROR(CheckUsable(channel));
  SAMARA_RETURN_IF_ERROR(DeadmanHealthy());
  const bool voltage = setpoint == Reading::kSetVoltage;
  if (!LimitsInMode(*model_, status_.tracking, channel).programmable) {
    return FailedPreconditionError(
        fmt::format("{}: channel {} follows channel 1 in {} tracking and takes no setpoint",
                    Where(), channel, TrackingModeName(status_.tracking)));
  }
  // Range and step come from the device table in the unit's tracking
  // mode, before the wire.
  const ModelInfo in_mode = ModelInMode(*model_, status_.tracking);
  Result<std::string> line = voltage ? FormatSetVoltage(in_mode, channel, value)
                                     : FormatSetCurrent(in_mode, channel, value);
  if (!line.ok()) return Status(line.status().code(), Where() + ": " + line.status().message());
  const double step = voltage ? model_->voltage_step_V : model_->current_step_A;
  const double rounded = RoundToStep(value, step) + 0.0;
  SAMARA_RETURN_IF_ERROR(Send(*line));
  if (settings_.verify_setpoints) {
    Result<double> back = QueryReading(setpoint, channel);
    if (!back.ok()) return back.status();
    if (std::abs(*back - rounded) > step / 2) {
      const std::string instrument = InstrumentError();
      return FailedPreconditionError(fmt::format(
          "{}: the instrument ignored '{}': it reads back {:.3f} {} ({})", Where(),
          std::string_view(*line).substr(0, line->size() - 1), *back, voltage ? "V" : "A",
          instrument));
    }
  }
  (voltage ? set_voltage_V_ : set_current_A_)[channel] = rounded;
  return Status::Ok();
}

Status Gpd3303Supply::SetVoltage(int channel, double voltage_V) {
  return SetAndVerify(Reading::kSetVoltage, channel, voltage_V);
}

Status Gpd3303Supply::SetCurrentLimit(int channel, double current_A) {
  return SetAndVerify(Reading::kSetCurrent, channel, current_A);
}

Status Gpd3303Supply::SetOutput(bool on) {
  SAMARA_RETURN_IF_ERROR(CheckUsable(1));
  if (on && !active()) {
    return FailedPreconditionError(fmt::format("{}: output on in state {}", Where(),
                                               LifecycleStateName(state())));
  }
  if (on) SAMARA_RETURN_IF_ERROR(DeadmanHealthy());
  SAMARA_RETURN_IF_ERROR(Send(FormatOutput(on)));
  status_.output_on = on;
  if (settings_.verify_setpoints) {
    Result<SupplyStatus> status = QueryStatus();
    if (!status.ok()) return status.status();
    if (status->output_on != on) {
      return FailedPreconditionError(fmt::format("{}: the instrument ignored 'OUT{}': STATUS? says "
                                                 "outputs {}",
                                                 Where(), on ? 1 : 0, status->output_on ? "on" : "off"));
    }
  }
  return Status::Ok();
}

Result<SupplyChannelState> Gpd3303Supply::ReadChannel(int channel) {
  SAMARA_RETURN_IF_ERROR(CheckUsable(channel));
  SAMARA_RETURN_IF_ERROR(DeadmanHealthy());
  // At most 10 Hz per channel, however often the caller asks.
  const Clock::time_point slot = last_poll_[channel] + std::chrono::duration_cast<Clock::duration>(
                                                           kMinPollInterval * settings_.response_time_scale);
  if (Clock::now() < slot) std::this_thread::sleep_until(slot);
  last_poll_[channel] = Clock::now();
  if (Clock::now() - status_time_ > Seconds(settings_.status_interval_s)) {
    Result<SupplyStatus> status = QueryStatus();
    if (!status.ok()) return status.status();
  }
  SupplyChannelState s;
  s.channel = channel;
  const int64_t before = HostUtimeNow();
  Result<double> v = QueryReading(Reading::kOutputVoltage, channel);
  if (!v.ok()) return v.status();
  Result<double> i = QueryReading(Reading::kOutputCurrent, channel);
  if (!i.ok()) return i.status();
  s.time.receive_utime = HostUtimeNow();
  s.time.sample_utime = before + (s.time.receive_utime - before) / 2;
  s.measured_voltage_V = *v;
  s.measured_current_A = *i;
  s.set_voltage_V = set_voltage_V_[channel];
  s.set_current_A = set_current_A_[channel];
  s.output_on = status_.output_on;
  ++counters_.samples;
  return s;
}

Result<std::unique_ptr<BenchSupply>> CreateGpd3303Supply(std::string_view uri,
                                                         const toml::table& settings) {
  Result<Gpd3303Settings> s = ParseGpd3303Settings(uri, settings);
  if (!s.ok()) return s.status();
  return std::unique_ptr<BenchSupply>(std::make_unique<Gpd3303Supply>(std::string(uri), std::move(*s)));
}

}  // namespace samara::drivers::gpd3303
