#include "test/emulators/gpd3303/gpd3303_emulator.h"

#include <cmath>

#include <fmt/format.h>

namespace samara::emulators {
namespace {

using drivers::gpd3303::Command;
using drivers::gpd3303::kGpd3303s;
using drivers::gpd3303::Reading;

// The documented response times are what a host must wait; the unit is
// modelled busy for a quarter of them, so that this thread's own
// scheduling delay (the busy window starts when it reads a command, not
// when the command arrived) cannot fake a drop: at half, a 35 ms stall of
// this thread under ctest -j4 on 2 cores dropped a paced command. A host
// ignoring the pacing still loses commands.
constexpr double kBusyFraction = 0.25;

}  // namespace

Result<std::unique_ptr<Gpd3303Emulator>> Gpd3303Emulator::Start(Gpd3303EmulatorOptions options) {
  Result<io::PtyPair> pty = io::PtyPair::Open();
  if (!pty.ok()) return pty.status();
  std::unique_ptr<Gpd3303Emulator> e(new Gpd3303Emulator(std::move(*pty), std::move(options)));
  e->thread_ = std::jthread([raw = e.get()](std::stop_token stop) { raw->Serve(stop); });
  return e;
}

Gpd3303Emulator::Gpd3303Emulator(io::PtyPair pty, Gpd3303EmulatorOptions options)
    : pty_(std::move(pty)),
      path_(pty_.slave_path()),
      options_(std::move(options)),
      rng_(options_.seed) {
  tracking_ = options_.tracking;
}

Gpd3303Emulator::~Gpd3303Emulator() {
  thread_.request_stop();
  if (thread_.joinable()) thread_.join();
}

void Gpd3303Emulator::InjectFault(Gpd3303Fault fault, int count, std::chrono::milliseconds delay) {
  std::lock_guard lock(mutex_);
  fault_ = fault;
  fault_count_ = count;
  reply_delay_ = delay;
}

void Gpd3303Emulator::SendUnsolicited(const std::string& bytes) {
  std::lock_guard lock(write_mutex_);
  (void)pty_.master().WriteAll(bytes, std::chrono::milliseconds(200));
}

void Gpd3303Emulator::PressOutputKey() {
  std::lock_guard lock(mutex_);
  output_ = !output_;
}

double Gpd3303Emulator::set_voltage_V(int channel) const {
  std::lock_guard lock(mutex_);
  return channels_[channel - 1].vset;
}
double Gpd3303Emulator::set_current_A(int channel) const {
  std::lock_guard lock(mutex_);
  return channels_[channel - 1].iset;
}
bool Gpd3303Emulator::output_on() const {
  std::lock_guard lock(mutex_);
  return output_;
}
int Gpd3303Emulator::tracking() const {
  std::lock_guard lock(mutex_);
  return tracking_;
}

double Gpd3303Emulator::Reading(drivers::gpd3303::Reading reading, int channel) const {
  const Channel& c = channels_[channel - 1];
  const double r = options_.load_ohm[channel - 1];
  const double v = output_ ? std::min(c.vset, c.iset * r) : 0.0;
  switch (reading) {
    case Reading::kSetVoltage: return c.vset;
    case Reading::kSetCurrent: return c.iset;
    case Reading::kOutputVoltage: return v;
    case Reading::kOutputCurrent: return v / r;
  }
  return 0.0;
}

void Gpd3303Emulator::BusyUntil(std::chrono::steady_clock::time_point end) {
  // Lines already waiting may have arrived after the window closed while
  // this thread was not scheduled: they are kept. Only a line seen arriving
  // during the window is certainly early, and dropped as the unit drops it.
  while (true) {
    Result<std::string> line = pty_.master().ReadLine(std::chrono::microseconds(0));
    if (!line.ok()) break;
    pending_.push_back(std::move(*line));
  }
  while (true) {
    const auto remaining = std::chrono::duration_cast<std::chrono::microseconds>(
        end - std::chrono::steady_clock::now());
    if (remaining.count() <= 0) return;
    Result<std::string> line = pty_.master().ReadLine(remaining);
    if (line.ok()) ++dropped_;
  }
}

void Gpd3303Emulator::Serve(std::stop_token stop) {
  io::FdStream& master = pty_.master();
  master.set_max_line_bytes(64);
  while (!stop.stop_requested()) {
    Result<std::string> line = std::string();
    if (!pending_.empty()) {
      line = std::move(pending_.front());
      pending_.pop_front();
    } else {
      line = master.ReadLine(std::chrono::milliseconds(5));
    }
    if (!line.ok()) {
      if (line.status().code() == StatusCode::kUnavailable) {
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
      } else if (line.status().code() == StatusCode::kOutOfRange) {
        ++rejected_;
      }
      continue;
    }
    const auto received = std::chrono::steady_clock::now();
    ++commands_;
    {
      std::lock_guard lock(mutex_);
      if (fault_ == Gpd3303Fault::kSilent && fault_count_ != 0) {
        if (fault_count_ > 0) --fault_count_;
        continue;
      }
    }
    std::chrono::milliseconds busy = kGpd3303s.set_response;
    std::string reply;
    bool is_reading = false;
    int tracking = 0;
    {
      std::lock_guard lock(mutex_);
      tracking = tracking_;
    }
    // In the tracking modes CH1 takes the doubled range and CH2 no setpoint.
    const drivers::gpd3303::ModelInfo in_mode = drivers::gpd3303::ModelInMode(
        kGpd3303s, static_cast<drivers::gpd3303::TrackingMode>(tracking));
    Result<Command> command = drivers::gpd3303::ParseCommandLine(in_mode, *line);
    const bool setpoint = command.ok() && (command->kind == Command::Kind::kSetVoltage ||
                                           command->kind == Command::Kind::kSetCurrent);
    if (setpoint && tracking != 0 && command->channel == 2) {
      command = FailedPreconditionError("Command not allowed");
    }
    if (setpoint) {
      std::lock_guard lock(mutex_);
      if (fault_ == Gpd3303Fault::kRefuseSetpoints && fault_count_ != 0) {
        if (fault_count_ > 0) --fault_count_;
        command = OutOfRangeError("Data out of range");
      }
    }
    if (!command.ok()) {
      ++rejected_;
      std::lock_guard lock(mutex_);
      // The manual's error messages for these two; anything else is generic.
      last_error_ = command.status().code() == StatusCode::kOutOfRange ? "Data out of range"
                    : command.status().code() == StatusCode::kFailedPrecondition
                        ? "Command not allowed"
                        : "Command Error";
    } else {
      is_reading = command->kind == Command::Kind::kQuery;
      std::lock_guard lock(mutex_);
      reply = Handle(*command, &busy);
    }
    BusyUntil(received + std::chrono::duration_cast<std::chrono::microseconds>(
                             busy * (options_.time_scale * kBusyFraction)));
    if (!reply.empty()) Reply(reply, is_reading);
  }
}

std::string Gpd3303Emulator::Handle(const Command& c, std::chrono::milliseconds* busy) {
  *busy = kGpd3303s.set_response;
  switch (c.kind) {
    case Command::Kind::kSetVoltage:
      channels_[c.channel - 1].vset = std::round(c.value * 1000.0) / 1000.0;
      return "";
    case Command::Kind::kSetCurrent:
      channels_[c.channel - 1].iset = std::round(c.value * 1000.0) / 1000.0;
      return "";
    case Command::Kind::kOutput:
      if (c.mode == 0 && fault_ == Gpd3303Fault::kIgnoresOutputOff && fault_count_ != 0) {
        if (fault_count_ > 0) --fault_count_;
        return "";
      }
      output_ = c.mode == 1;
      return "";
    case Command::Kind::kTracking:
      tracking_ = c.mode;
      return "";
    case Command::Kind::kBeep:
      beep_ = c.mode == 1;
      return "";
    case Command::Kind::kBaud:
      return "";  // takes effect after a power cycle on the real unit
    case Command::Kind::kQuery: {
      *busy = kGpd3303s.query_response;
      const double value = Reading(c.reading, c.channel);
      return options_.unit_suffix ? drivers::gpd3303::FormatReading(c.reading, value)
                                  : fmt::format("{:.3f}", value);
    }
    case Command::Kind::kStatus: {
      *busy = kGpd3303s.status_response;
      drivers::gpd3303::SupplyStatus s;
      for (int ch = 1; ch <= 2; ++ch) {
        const Channel& k = channels_[ch - 1];
        const bool cv = !output_ || k.vset <= k.iset * options_.load_ohm[ch - 1];
        (ch == 1 ? s.ch1_constant_voltage : s.ch2_constant_voltage) = cv;
      }
      s.tracking = static_cast<drivers::gpd3303::TrackingMode>(tracking_);
      s.beep = beep_;
      s.output_on = output_;
      s.baud = options_.baud;
      if (options_.legacy_status) {
        const std::string term =
            options_.terminator == drivers::gpd3303::ReplyTerminator::kCr ? "\r" : "\r\n";
        return drivers::gpd3303::FormatLegacyStatus(s) + term + "legacy status line 2" + term +
               "legacy status line 3";
      }
      return drivers::gpd3303::FormatStatus(s, options_.status_bit_order);
    }
    case Command::Kind::kIdentify:
      *busy = kGpd3303s.query_response;
      return options_.identity;
    case Command::Kind::kError: {
      *busy = kGpd3303s.query_response;
      std::string e = last_error_;
      last_error_ = "No Error.";
      return e;
    }
  }
  return "";
}

void Gpd3303Emulator::Reply(const std::string& text, bool is_reading) {
  Gpd3303Fault fault = Gpd3303Fault::kNone;
  std::chrono::milliseconds delay{0};
  std::string garbage;
  {
    std::lock_guard lock(mutex_);
    const bool readings_only =
        fault_ == Gpd3303Fault::kNanReading || fault_ == Gpd3303Fault::kOutOfRange;
    const bool reply_fault = fault_ != Gpd3303Fault::kSilent && fault_ != Gpd3303Fault::kIgnoresOutputOff &&
                             fault_ != Gpd3303Fault::kRefuseSetpoints;
    if (fault_count_ != 0 && reply_fault && (!readings_only || is_reading)) {
      fault = fault_;
      delay = reply_delay_;
      if (fault_count_ > 0) --fault_count_;
    }
    std::uniform_int_distribution<int> length(3, 12), byte(0, 255);
    const int n = length(rng_);
    for (int i = 0; i < n; ++i) {
      char c = static_cast<char>(byte(rng_));
      if (c == '\r' || c == '\n') c = '~';
      garbage += c;
    }
  }
  const auto term = options_.terminator;
  std::string out;
  switch (fault) {
    case Gpd3303Fault::kNone:
    case Gpd3303Fault::kSilent:
    case Gpd3303Fault::kIgnoresOutputOff:
    case Gpd3303Fault::kRefuseSetpoints:
      out = drivers::gpd3303::FrameReply(text, term);
      break;
    case Gpd3303Fault::kGarbage:
      out = drivers::gpd3303::FrameReply(garbage, term);
      break;
    case Gpd3303Fault::kNanReading:
      out = drivers::gpd3303::FrameReply("nanV", term);
      break;
    case Gpd3303Fault::kOutOfRange:
      out = drivers::gpd3303::FrameReply("99.999V", term);
      break;
    case Gpd3303Fault::kPartialLine:
      out = text;
      break;
    case Gpd3303Fault::kDelayed:
      std::this_thread::sleep_for(delay);
      out = drivers::gpd3303::FrameReply(text, term);
      break;
  }
  std::lock_guard lock(write_mutex_);
  (void)pty_.master().WriteAll(out, std::chrono::milliseconds(200));
}

}  // namespace samara::emulators
