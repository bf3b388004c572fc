#include "drivers/power_module/power_module_sensor.h"

#include <arpa/inet.h>
#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <deque>

#include "drivers/common/backend_settings.h"
#include "drivers/io/net/socket_address.h"
#include "drivers/io/net/udp_socket.h"
#include "drivers/io/serial/serial_port.h"

namespace samara::power_module {
namespace {

using std::chrono::microseconds;

class SerialLineTransport final : public LineTransport {
 public:
  SerialLineTransport(std::string path, int baud) : path_(std::move(path)), baud_(baud) {}
  Status Open() override {
    port_.Close();
    io::SerialOptions options;
    options.baud = baud_;
    Result<io::SerialPort> port = io::SerialPort::Open(path_, options);
    if (!port.ok()) return port.status();
    port_ = std::move(port).value();
    port_.set_max_line_bytes(kMaxLineBytes);
    return Status::Ok();
  }
  void Close() override { port_.Close(); }
  Status Flush() override { return port_.FlushInput(); }
  Result<std::string> ReadLine(microseconds timeout) override { return port_.ReadLine(timeout); }

 private:
  std::string path_;
  int baud_;
  io::SerialPort port_;
};

// One datagram holds one or more lines; the end of a datagram ends a line,
// so a module may send a line per datagram without a newline. Only the
// configured peer's datagrams are read: anyone on the network can send to
// a bound UDP port, and a forged line would be recorded as a measurement.
// The socket is not connect()ed to the peer, so that the others are seen
// and counted rather than dropped unseen by the kernel.
class UdpLineTransport final : public LineTransport {
 public:
  UdpLineTransport(std::string host, uint16_t port, io::Endpoint peer)
      : host_(std::move(host)), port_(port), peer_(std::move(peer)) {}
  Status Open() override {
    socket_.Close();  // a reconfigure binds the same port again
    lines_.clear();
    Result<io::Endpoint> peer = ResolvePeer();
    if (!peer.ok()) return peer.status();
    resolved_peer_ = *peer;
    Result<io::UdpSocket> socket = io::UdpSocket::Bind(host_, port_);
    if (!socket.ok()) return socket.status();
    socket_ = std::move(socket).value();
    return Status::Ok();
  }
  void Close() override { socket_.Close(); }
  Status Flush() override {
    lines_.clear();
    // Bounded: a sender that never stops must not hold the start.
    const auto deadline = std::chrono::steady_clock::now() + kFlushBudget;
    while (std::chrono::steady_clock::now() < deadline) {
      Result<size_t> n = socket_.Receive(buffer_, microseconds(0));
      if (!n.ok()) {
        return n.status().code() == StatusCode::kDeadlineExceeded ? Status::Ok() : n.status();
      }
    }
    return Status::Ok();
  }
  // The deadline is fixed on entry: datagrams that give no line (foreign,
  // empty) never extend it, however fast they come.
  Result<std::string> ReadLine(microseconds timeout) override {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    bool first = true;
    while (lines_.empty()) {
      const auto now = std::chrono::steady_clock::now();
      if (!first && now >= deadline) {
        return DeadlineExceededError(
            fmt::format("udp {}:{}: no line from {} in time", host_, port_, peer_.ToString()));
      }
      first = false;
      const auto remaining =
          std::max(microseconds(0), std::chrono::duration_cast<microseconds>(deadline - now));
      io::Endpoint from;
      Result<size_t> n = socket_.Receive(buffer_, remaining, &from);
      if (!n.ok()) return n.status();
      if (from.host != resolved_peer_.host || from.port != resolved_peer_.port) {
        ++foreign_;
        continue;
      }
      if (*n > buffer_.size()) {
        return OutOfRangeError(fmt::format("datagram of {} bytes, longer than any line", *n));
      }
      Split(std::string_view(reinterpret_cast<const char*>(buffer_.data()), *n));
    }
    std::string line = std::move(lines_.front());
    lines_.pop_front();
    if (line.size() > kMaxLineBytes) {
      return OutOfRangeError(fmt::format("line of {} bytes, longer than {}", line.size(),
                                         kMaxLineBytes));
    }
    return line;
  }
  uint16_t local_port() const override { return socket_.local_port(); }
  uint64_t foreign_datagrams() const override { return foreign_; }

 private:
  static constexpr size_t kBuffer = 2048;
  static constexpr std::chrono::milliseconds kFlushBudget{100};
  // The peer as recvfrom reports senders: a dotted quad.
  Result<io::Endpoint> ResolvePeer() const {
    Result<sockaddr_in> addr = io::internal::ResolveIpv4(peer_.host, peer_.port);
    if (!addr.ok()) return addr.status();
    char ip[INET_ADDRSTRLEN] = {};
    ::inet_ntop(AF_INET, &addr->sin_addr, ip, sizeof(ip));
    return io::Endpoint{ip, peer_.port};
  }
  void Split(std::string_view datagram) {
    while (!datagram.empty()) {
      const size_t nl = datagram.find('\n');
      std::string_view line = datagram.substr(0, nl);
      if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
      if (!line.empty() || nl == std::string_view::npos) lines_.emplace_back(line);
      if (nl == std::string_view::npos) break;
      datagram.remove_prefix(nl + 1);
    }
  }
  std::string host_;
  uint16_t port_;
  io::Endpoint peer_;
  io::Endpoint resolved_peer_;
  uint64_t foreign_ = 0;
  io::UdpSocket socket_;
  std::array<uint8_t, kBuffer> buffer_{};
  std::deque<std::string> lines_;
};

}  // namespace

Result<PowerModuleSettings> PowerModuleSettings::FromSettings(const drivers::BackendSettings& r) {
  PowerModuleSettings s;
  std::string time_base;
  SAMARA_ASSIGN_OR_RETURN(time_base, r.String("time_base", "module"));
  if (time_base == "module") {
    s.time_base = TimeBase::kModuleClock;
  } else if (time_base == "receive") {
    s.time_base = TimeBase::kReceiveTime;
  } else {
    return InvalidArgumentError(fmt::format("{}: '{}' is neither \"module\" nor \"receive\"",
                                            r.Where("time_base"), time_base));
  }
  int64_t max_gap = 0, reorder = 0, bits = 0;
  constexpr int64_t kMaxCount = int64_t{1} << 30;
  SAMARA_ASSIGN_OR_RETURN(s.max_drift_ppm, r.Double("max_drift_ppm", s.max_drift_ppm));
  SAMARA_ASSIGN_OR_RETURN(max_gap, r.Int("max_gap", s.max_gap, 1, kMaxCount));
  SAMARA_ASSIGN_OR_RETURN(reorder, r.Int("reorder_window", s.reorder_window, 0, kMaxCount));
  SAMARA_ASSIGN_OR_RETURN(s.limits.min_voltage_V,
                          r.Double("min_voltage_V", s.limits.min_voltage_V));
  SAMARA_ASSIGN_OR_RETURN(s.limits.max_voltage_V,
                          r.Double("max_voltage_V", s.limits.max_voltage_V));
  SAMARA_ASSIGN_OR_RETURN(s.limits.max_abs_current_A,
                          r.Double("max_abs_current_A", s.limits.max_abs_current_A));
  SAMARA_ASSIGN_OR_RETURN(s.current_offset_A, r.Double("current_offset_A", s.current_offset_A));
  SAMARA_ASSIGN_OR_RETURN(s.adc.full_scale_V, r.Double("adc_full_scale_V", s.adc.full_scale_V));
  SAMARA_ASSIGN_OR_RETURN(bits, r.Int("adc_bits", s.adc.bits, 2, 32));
  SAMARA_ASSIGN_OR_RETURN(s.adc.is_signed, r.Bool("adc_signed", s.adc.is_signed));
  SAMARA_ASSIGN_OR_RETURN(s.adc.divider_ratio, r.Double("divider_ratio", s.adc.divider_ratio));
  SAMARA_ASSIGN_OR_RETURN(
      s.adc.current.sensitivity_V_per_A,
      r.Double("current_sensitivity_V_per_A", s.adc.current.sensitivity_V_per_A));
  SAMARA_ASSIGN_OR_RETURN(s.adc.current.offset_V,
                          r.Double("current_zero_V", s.adc.current.offset_V));
  SAMARA_ASSIGN_OR_RETURN(s.adc.current.range_A,
                          r.Double("current_range_A", s.adc.current.range_A));
  s.max_gap = static_cast<uint32_t>(max_gap);
  s.reorder_window = static_cast<uint32_t>(reorder);
  s.adc.bits = static_cast<int>(bits);
  Status valid = s.Validate();
  if (!valid.ok())
    return Status(valid.code(), fmt::format("{}: {}", r.uri().text, valid.message()));
  return s;
}

Status PowerModuleSettings::Validate() const {
  if (!(max_drift_ppm >= 0.0 && max_drift_ppm <= 1e5)) {
    return InvalidArgumentError("max_drift_ppm must be in [0, 1e5]");
  }
  SAMARA_RETURN_IF_ERROR(limits.Validate());
  return adc.Validate();
}

PowerModuleSensor::PowerModuleSensor(std::string name, std::unique_ptr<LineTransport> transport,
                                     PowerModuleSettings settings)
    : PowerSensor(std::move(name)),
      transport_(std::move(transport)),
      settings_(std::move(settings)),
      sequence_(settings_.max_gap, settings_.reorder_window),
      clock_(settings_.max_drift_ppm) {}

PowerModuleSensor::~PowerModuleSensor() { transport_->Close(); }

Status PowerModuleSensor::OnConfigure() {
  SAMARA_RETURN_IF_ERROR(settings_.Validate());
  Status s = transport_->Open();
  if (!s.ok()) return Status(s.code(), name() + ": " + s.message());
  return Status::Ok();
}

Status PowerModuleSensor::OnStart() {
  // Stale lines from before the start would carry old samples and a gap.
  SAMARA_RETURN_IF_ERROR(transport_->Flush());
  sequence_.Reset();
  clock_.Reset();
  first_line_ = true;
  last_sample_utime_ = 0;
  return Status::Ok();
}

Status PowerModuleSensor::OnStop() { return Status::Ok(); }

void PowerModuleSensor::CountMalformed(LineError reason, const std::string& why) {
  ++counters_.malformed;
  ++stats_.malformed_by_reason[static_cast<int>(reason)];
  stats_.last_malformed = why;
}

bool PowerModuleSensor::Admit(const std::string& text, int64_t receive_utime, Accepted* out) {
  LineError reason = LineError::kNone;
  std::optional<uint32_t> sequence;
  Result<PowerLine> line = ParsePowerLine(text, &reason, &sequence);
  const bool first = first_line_;
  first_line_ = false;
  if (!line.ok()) {
    // The first line after a start may be the tail of one sent before it.
    if (first && reason == LineError::kNoStart) {
      ++stats_.skipped_partial;
      return false;
    }
    // The line arrived, only its values were bad: not a sequence gap.
    if (sequence && sequence_.Observe(*sequence) == SequenceTracker::Verdict::kRestart) {
      clock_.Reset();
    }
    stats_.late = sequence_.late();
    stats_.restarts = sequence_.restarts();
    counters_.dropped = sequence_.dropped();
    CountMalformed(reason, line.status().message());
    return false;
  }
  switch (sequence_.Observe(line->sequence)) {
    case SequenceTracker::Verdict::kAccept:
      break;
    case SequenceTracker::Verdict::kLate:
      stats_.late = sequence_.late();
      return false;
    case SequenceTracker::Verdict::kRestart:
      stats_.restarts = sequence_.restarts();
      clock_.Reset();
      break;
  }
  counters_.dropped = sequence_.dropped();
  out->line = *line;
  out->time.receive_utime = receive_utime;
  out->time.sample_utime = settings_.time_base == PowerModuleSettings::TimeBase::kModuleClock
                               ? clock_.Map(line->module_time_us, receive_utime)
                               : receive_utime;
  return true;
}

std::string PowerModuleSensor::SinceLastSample() const {
  return last_sample_utime_ == 0
             ? std::string("no sample since start")
             : fmt::format("last sample {:.0f} ms ago",
                           (drivers::HostUtimeNow() - last_sample_utime_) / 1e3);
}

Status PowerModuleSensor::Pump(microseconds timeout,
                               const std::function<bool(const Accepted&)>& sink) {
  if (!active()) return FailedPreconditionError(name() + ": read while not active");
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  bool any = false;
  // The deadline is fixed here, once: lines that are refused (garbage,
  // foreign, late) never extend it, so a flood cannot hold the caller.
  for (bool first = true;; first = false) {
    const auto now = std::chrono::steady_clock::now();
    stats_.foreign = transport_->foreign_datagrams();
    if (!first && now >= deadline) {
      if (any) return Status::Ok();
      ++counters_.timeouts;
      return DeadlineExceededError(fmt::format("{}: no valid sample within {:.0f} ms ({})",
                                               name(), timeout.count() / 1e3, SinceLastSample()));
    }
    const microseconds remaining =
        any ? microseconds(0)
            : std::max(microseconds(0), std::chrono::duration_cast<microseconds>(deadline - now));
    Result<std::string> text = transport_->ReadLine(remaining);
    if (!text.ok()) {
      if (text.status().code() == StatusCode::kOutOfRange) {
        CountMalformed(LineError::kTooLong, text.status().message());
        continue;
      }
      if (text.status().code() != StatusCode::kDeadlineExceeded) {
        return Status(text.status().code(), name() + ": " + text.status().message());
      }
      if (any) return Status::Ok();
      ++counters_.timeouts;
      return DeadlineExceededError(fmt::format("{}: no valid sample within {:.0f} ms ({})", name(),
                                               timeout.count() / 1e3, SinceLastSample()));
    }
    Accepted accepted;
    if (!Admit(*text, drivers::HostUtimeNow(), &accepted)) continue;
    if (sink(accepted)) {
      any = true;
      last_sample_utime_ = accepted.time.receive_utime;
    }
  }
}

Status PowerModuleSensor::Read(microseconds timeout, std::vector<drivers::PowerSample>* out) {
  return Pump(timeout, [&](const Accepted& a) {
    Result<PowerReading> reading =
        ToReading(a.line, settings_.adc, settings_.current_offset_A, settings_.limits);
    if (!reading.ok()) {
      CountMalformed(LineError::kOutOfRange,
                     fmt::format("seq {}: {}", a.line.sequence, reading.status().message()));
      return false;
    }
    drivers::PowerSample sample;
    sample.time = a.time;
    sample.sequence = a.line.sequence;
    sample.voltage_V = reading->voltage_V;
    sample.current_A = reading->current_A;
    out->push_back(sample);
    ++counters_.samples;
    return true;
  });
}

Result<ZeroCurrentCalibration> PowerModuleSensor::MeasureZeroCurrent(int samples,
                                                                     microseconds timeout) {
  if (samples < 2) return InvalidArgumentError("zero-current measurement needs at least 2 samples");
  std::vector<double> values;
  int raw = 0;
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (static_cast<int>(values.size()) < samples) {
    const microseconds remaining = std::chrono::duration_cast<microseconds>(
        deadline - std::chrono::steady_clock::now());
    if (remaining.count() <= 0) {
      return DeadlineExceededError(fmt::format("{}: zero-current measurement got {} of {} samples",
                                               name(), values.size(), samples));
    }
    // Lines already pending past the n-th are averaged in too rather than
    // thrown away unseen: at least `samples` lines are used.
    Status s = Pump(remaining, [&](const Accepted& a) {
      if (a.line.kind == PowerLine::Kind::kRaw) {
        Result<double> volts = settings_.adc.CodeToVolts(a.line.current_code);
        if (!volts.ok()) {
          CountMalformed(LineError::kOutOfRange, volts.status().message());
          return false;
        }
        values.push_back(*volts);
        ++raw;
      } else {
        values.push_back(a.line.current_A);
      }
      return true;
    });
    if (!s.ok()) return s;
  }
  const int used = static_cast<int>(values.size());
  if (raw != 0 && raw != used) {
    return FailedPreconditionError(name() +
                                   ": zero-current measurement saw both $PWR and $PWRRAW lines");
  }
  double mean = 0.0;
  for (double v : values) mean += v;
  mean /= used;
  double var = 0.0;
  for (double v : values) var += (v - mean) * (v - mean);
  ZeroCurrentCalibration cal;
  cal.raw = raw != 0;
  cal.offset = mean;
  cal.stddev = std::sqrt(var / (used - 1));
  cal.samples = used;
  if (cal.raw) {
    settings_.adc.current.offset_V = mean;
  } else {
    settings_.current_offset_A = mean;
  }
  return cal;
}

Result<std::unique_ptr<PowerModuleSensor>> OpenPowerModuleSensor(std::string_view uri_text,
                                                                 const toml::table& table) {
  Result<drivers::BackendSettings> r = drivers::BackendSettings::Parse(
      uri_text, table,
      {"baud", "time_base", "max_drift_ppm", "max_gap", "reorder_window", "min_voltage_V",
       "max_voltage_V", "max_abs_current_A", "current_offset_A", "adc_full_scale_V", "adc_bits",
       "adc_signed", "divider_ratio", "current_sensitivity_V_per_A", "current_zero_V",
       "current_range_A", "peer"});
  if (!r.ok()) return r.status();
  SAMARA_RETURN_IF_ERROR(r->ExpectScheme({"powermod", "powermod+udp"}));
  const std::string name(uri_text);
  Result<PowerModuleSettings> settings = PowerModuleSettings::FromSettings(*r);
  if (!settings.ok()) return settings.status();
  std::unique_ptr<LineTransport> transport;
  if (r->scheme() == "powermod") {
    std::string path;
    SAMARA_ASSIGN_OR_RETURN(path, r->DevicePath("/dev/ttyACM1"));
    int64_t baud = 0;
    SAMARA_ASSIGN_OR_RETURN(baud, r->Int("baud", 115200, 1, 4000000));
    if (!io::IsSupportedBaud(static_cast<int>(baud))) {
      return InvalidArgumentError(
          fmt::format("{}: unsupported baud rate {}", r->Where("baud"), baud));
    }
    if (r->Has("peer"))
      return InvalidArgumentError(r->Where("peer") + ": not a setting of powermod://");
    transport = std::make_unique<SerialLineTransport>(path, static_cast<int>(baud));
  } else {
    if (r->Has("baud"))
      return InvalidArgumentError(r->Where("baud") + ": not a setting of powermod+udp://");
    // Port 0 (an ephemeral port, for tests) is allowed here: this is the
    // local end that binds, not a peer.
    const std::string& path = r->path();
    const size_t colon = path.rfind(':');
    int port = -1;
    if (colon != std::string::npos && colon > 0) {
      const char* first = path.data() + colon + 1;
      const char* last = path.data() + path.size();
      auto [end, ec] = std::from_chars(first, last, port);
      if (ec != std::errc() || end != last) port = -1;
    }
    if (port < 0 || port > 65535) {
      return InvalidArgumentError(
          fmt::format("{}: expected HOST:PORT with PORT in 0..65535", name));
    }
    if (!r->Has("peer")) {
      return InvalidArgumentError(fmt::format(
          "{}: setting 'peer' (the module's \"ADDRESS:PORT\", the port its datagrams come "
          "from) is required: datagrams from any other sender are dropped",
          name));
    }
    std::string peer_text;
    SAMARA_ASSIGN_OR_RETURN(peer_text, r->String("peer", ""));
    Result<io::Endpoint> peer = io::ParseHostPort(peer_text, 0);
    if (!peer.ok() || peer->port == 0) {
      return InvalidArgumentError(fmt::format(
          "{}: '{}' is not ADDRESS:PORT{}", r->Where("peer"), peer_text,
          peer.ok() ? " (the port is required)" : ": " + peer.status().message()));
    }
    transport = std::make_unique<UdpLineTransport>(path.substr(0, colon),
                                                   static_cast<uint16_t>(port), *peer);
  }
  return std::make_unique<PowerModuleSensor>(name, std::move(transport),
                                             std::move(settings).value());
}

}  // namespace samara::power_module

namespace samara::drivers {

Result<std::unique_ptr<PowerSensor>> CreatePowerModuleSensor(std::string_view uri,
                                                             const toml::table& settings) {
  auto sensor = power_module::OpenPowerModuleSensor(uri, settings);
  if (!sensor.ok()) return sensor.status();
  return std::unique_ptr<PowerSensor>(std::move(sensor).value());
}

}  // namespace samara::drivers
