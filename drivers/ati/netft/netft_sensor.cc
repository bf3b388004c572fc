#include "drivers/ati/netft/netft_sensor.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <cmath>

#include "drivers/ati/common/units.h"
#include "drivers/common/backend_settings.h"
#include "drivers/io/net/tcp.h"

namespace samara::drivers::netft {
namespace {

Result<uint16_t> GetPort(const BackendSettings& r, std::string_view key, uint16_t fallback,
                         int64_t min = 1) {
  int64_t port = 0;
  SAMARA_ASSIGN_OR_RETURN(port, r.Int(key, fallback, min, 65535));
  return static_cast<uint16_t>(port);
}

}  // namespace

Result<NetFtConfig> ParseNetFtConfig(std::string_view uri, const toml::table& settings) {
  auto parsed = BackendSettings::Parse(
      uri, settings,
      {"calinfo_source", "counts_per_force", "counts_per_torque", "force_units", "torque_units",
       "streaming", "rdt_rate_hz", "tool_transform", "max_force_N", "max_torque_Nm", "tcp_port",
       "http_port", "timeout_ms", "receive_buffer_bytes", "start_attempts", "start_timeout_ms",
       "local_port"});
  if (!parsed.ok()) return parsed.status();
  const BackendSettings& r = *parsed;
  SAMARA_RETURN_IF_ERROR(r.ExpectScheme({"netft"}));
  if (!r.uri().query.empty() || r.path().find_first_of("/?#") != std::string::npos) {
    return InvalidArgumentError(
        fmt::format("'{}': netft URIs take no path or query (netft://HOST[:PORT])", uri));
  }
  auto ep = io::ParseHostPort(r.path(), kRdtPort);
  if (!ep.ok()) return InvalidArgumentError(fmt::format("'{}': {}", uri, ep.status().message()));
  NetFtConfig c;
  c.host = ep->host;
  c.rdt_port = ep->port;

  std::string source;
  SAMARA_ASSIGN_OR_RETURN(source, r.String("calinfo_source", "tcp"));
  if (source == "tcp") {
    c.calinfo_source = CalInfoSource::kTcp;
  } else if (source == "xml") {
    c.calinfo_source = CalInfoSource::kXml;
  } else if (source == "settings") {
    c.calinfo_source = CalInfoSource::kSettings;
  } else {
    return InvalidArgumentError(
        fmt::format("{}: '{}' (expected tcp, xml or settings)", r.Where("calinfo_source"), source));
  }
  std::string streaming;
  SAMARA_ASSIGN_OR_RETURN(streaming, r.String("streaming", "realtime"));
  if (streaming == "realtime") {
    c.streaming = Streaming::kRealtime;
  } else if (streaming == "buffered") {
    c.streaming = Streaming::kBuffered;
  } else {
    return InvalidArgumentError(
        fmt::format("{}: '{}' (expected realtime or buffered)", r.Where("streaming"), streaming));
  }
  for (const char* key :
       {"counts_per_force", "counts_per_torque", "max_force_N", "max_torque_Nm"}) {
    if (!r.Has(key)) continue;
    double v = 0;
    SAMARA_ASSIGN_OR_RETURN(v, r.PositiveDouble(key, 0.0));
    std::string_view k = key;
    if (k == "counts_per_force") c.counts_per_force = v;
    if (k == "counts_per_torque") c.counts_per_torque = v;
    if (k == "max_force_N") c.max_force_N = v;
    if (k == "max_torque_Nm") c.max_torque_Nm = v;
  }
  if (r.Has("force_units")) {
    std::string u;
    SAMARA_ASSIGN_OR_RETURN(u, r.String("force_units", ""));
    auto f = ati::ForceUnitToNewtons(u);
    if (!f.ok())
      return InvalidArgumentError(
          fmt::format("{}: {}", r.Where("force_units"), f.status().message()));
    c.force_units = u;
  }
  if (r.Has("torque_units")) {
    std::string u;
    SAMARA_ASSIGN_OR_RETURN(u, r.String("torque_units", ""));
    auto t = ati::TorqueUnitToNewtonMetres(u);
    if (!t.ok())
      return InvalidArgumentError(
          fmt::format("{}: {}", r.Where("torque_units"), t.status().message()));
    c.torque_units = u;
  }
  if (c.calinfo_source == CalInfoSource::kSettings &&
      (!c.counts_per_force || !c.counts_per_torque || !c.force_units || !c.torque_units)) {
    return InvalidArgumentError(fmt::format(
        "{}: calinfo_source = \"settings\" needs counts_per_force, counts_per_torque, force_units "
        "and torque_units",
        uri));
  }
  if (r.Has("rdt_rate_hz")) {
    int64_t rate = 0;
    SAMARA_ASSIGN_OR_RETURN(rate, r.Int("rdt_rate_hz", 0, 1, 100000));
    c.rdt_rate_hz = static_cast<int>(rate);
  }
  SAMARA_ASSIGN_OR_RETURN(c.tool_transform, ati::ParseToolTransform(r));
  SAMARA_ASSIGN_OR_RETURN(c.tcp_port, GetPort(r, "tcp_port", kTcpPort));
  SAMARA_ASSIGN_OR_RETURN(c.http_port, GetPort(r, "http_port", kHttpPort));
  SAMARA_ASSIGN_OR_RETURN(c.local_port, GetPort(r, "local_port", 0, 0));
  int64_t timeout_ms = 0, rcvbuf = 0, attempts = 0, start_ms = 0;
  SAMARA_ASSIGN_OR_RETURN(timeout_ms, r.Int("timeout_ms", 1000, 1, 60000));
  c.timeout = std::chrono::milliseconds(timeout_ms);
  SAMARA_ASSIGN_OR_RETURN(rcvbuf, r.Int("receive_buffer_bytes", 1 << 20, 4096, 1 << 30));
  c.receive_buffer_bytes = static_cast<int>(rcvbuf);
  SAMARA_ASSIGN_OR_RETURN(attempts, r.Int("start_attempts", c.start_attempts, 1, 20));
  c.start_attempts = static_cast<int>(attempts);
  SAMARA_ASSIGN_OR_RETURN(start_ms, r.Int("start_timeout_ms", 100, 1, 10000));
  c.start_timeout = std::chrono::milliseconds(start_ms);
  return c;
}

Result<Scaling> ReadActiveConfiguration(const std::string& host, uint16_t http_port,
                                        std::chrono::microseconds timeout) {
  const std::string where = fmt::format("http://{}:{}", host, http_port);
  auto page = [&](int index) -> Result<std::string> {
    auto body = io::HttpGet(host, http_port, NetFtApiPath(index), timeout);
    if (!body.ok()) {
      return Status(body.status().code(),
                    fmt::format("{}{}: {}", where, NetFtApiPath(index), body.status().message()));
    }
    return body;
  };
  auto first = page(0);
  if (!first.ok()) return first.status();
  auto active = ParseActiveConfiguration(*first, where + NetFtApiPath(0));
  if (!active.ok()) return active.status();
  std::string body = std::move(*first);
  if (*active != 0) {
    auto second = page(*active);
    if (!second.ok()) return second.status();
    body = std::move(*second);
  }
  auto scaling = ParseNetFtApiXml(body, where + NetFtApiPath(*active));
  if (!scaling.ok()) return scaling.status();
  scaling->configuration = *active;
  return scaling;
}

NetFtSensor::NetFtSensor(std::string name, NetFtConfig config)
    : ForceTorqueSensor(std::move(name)), config_(std::move(config)), buffer_(65536) {
  if (config_.tool_transform) {
    tool_ = ati::ToolTransformMatrix(*config_.tool_transform);
    has_tool_ = true;
  }
}

NetFtSensor::~NetFtSensor() { (void)OnStop(); }

Result<Scaling> NetFtSensor::ReadScaling() {
  Scaling s;
  switch (config_.calinfo_source) {
    case CalInfoSource::kTcp: {
      auto conn = io::TcpConnection::Connect(config_.host, config_.tcp_port, config_.timeout);
      if (!conn.ok()) {
        return Status(conn.status().code(),
                      fmt::format("{}: READCALINFO: {}", name(), conn.status().message()));
      }
      const auto request = EncodeCalInfoRequest();
      SAMARA_RETURN_IF_ERROR(conn->WriteAll(request, config_.timeout));
      std::array<uint8_t, kCalInfoReplyBytes> reply{};
      Status r = conn->ReadExact(reply, config_.timeout);
      if (!r.ok()) return Status(r.code(), fmt::format("{}: READCALINFO: {}", name(), r.message()));
      auto info = DecodeCalInfoReply(reply);
      if (!info.ok()) {
        return Status(info.status().code(), fmt::format("{}: {}", name(), info.status().message()));
      }
      auto scaled = ScalingFromCalInfo(*info);
      if (!scaled.ok()) return scaled.status();
      s = *scaled;
      break;
    }
    case CalInfoSource::kXml: {
      auto active = ReadActiveConfiguration(config_.host, config_.http_port, config_.timeout);
      if (!active.ok()) {
        return Status(active.status().code(),
                      fmt::format("{}: {}", name(), active.status().message()));
      }
      s = *active;
      break;
    }
    case CalInfoSource::kSettings:
      break;
  }
  // Rig-file overrides: a box whose stored calibration is known to be wrong.
  if (config_.counts_per_force) s.counts_per_force = *config_.counts_per_force;
  if (config_.counts_per_torque) s.counts_per_torque = *config_.counts_per_torque;
  if (config_.force_units) {
    s.force_unit_name = *config_.force_units;
    s.newtons_per_force_unit = *ati::ForceUnitToNewtons(*config_.force_units);
  }
  if (config_.torque_units) {
    s.torque_unit_name = *config_.torque_units;
    s.newton_metres_per_torque_unit = *ati::TorqueUnitToNewtonMetres(*config_.torque_units);
  }
  if (config_.rdt_rate_hz) s.rdt_rate_hz = *config_.rdt_rate_hz;
  return s;
}

Status NetFtSensor::OnConfigure() {
  auto scaling = ReadScaling();
  if (!scaling.ok()) return scaling.status();
  scaling_ = *scaling;
  if (!socket_.is_open()) {
    // Bound once: a reconfigure keeps the port (and the socket), because a
    // box does not restream to a new port without a restart.
    auto sock = io::UdpSocket::Bind("0.0.0.0", config_.local_port);
    if (!sock.ok()) return Status(sock.status().code(), name() + ": " + sock.status().message());
    socket_ = std::move(*sock);
    config_.local_port = socket_.local_port();
    SAMARA_RETURN_IF_ERROR(socket_.Connect(config_.host, config_.rdt_port));
    // Best effort: the kernel caps the request at net.core.rmem_max.
    (void)socket_.SetReceiveBufferSize(config_.receive_buffer_bytes);
  }
  return Status::Ok();
}

Status NetFtSensor::SendCommand(RdtCommand command, uint32_t sample_count) {
  if (!socket_.is_open()) return FailedPreconditionError(name() + ": not configured");
  const auto request = EncodeRdtRequest({command, sample_count});
  Status s = socket_.Send(request);
  if (!s.ok()) return Status(s.code(), fmt::format("{}: {}", name(), s.message()));
  return Status::Ok();
}

Status NetFtSensor::OnStart() {
  if (!socket_.is_open()) return FailedPreconditionError(name() + ": not configured");
  pending_error_ = Status::Ok();
  first_datagram_.reset();
  // Forget datagrams of an earlier session (and any ICMP error queued on the
  // socket), so the sequence tracker starts from this stream.
  // Bounded: a sender that never stops must not hold the start.
  const auto drain_until = std::chrono::steady_clock::now() + config_.start_timeout;
  while (std::chrono::steady_clock::now() < drain_until) {
    auto n = socket_.Receive(buffer_, std::chrono::microseconds(0));
    if (!n.ok()) break;
  }
  tracker_.Reset();
  const RdtCommand start = config_.streaming == Streaming::kBuffered ? RdtCommand::kStartBuffered
                                                                     : RdtCommand::kStartRealtime;
  // A UDP start can be lost on the way: resend it, waiting twice as long
  // each time, until the first record comes.
  std::chrono::microseconds wait = config_.start_timeout;
  Status last;
  for (int attempt = 1; attempt <= config_.start_attempts; ++attempt) {
    SAMARA_RETURN_IF_ERROR(SendCommand(start));
    if (attempt > 1) ++extra_.start_resends;
    auto n = socket_.Receive(buffer_, wait);
    if (n.ok()) {
      extra_.last_start_attempts = attempt;
      if (attempt > 1) {
        spdlog::warn("{}: records came after {} start commands", name(), attempt);
      }
      first_datagram_.emplace(buffer_.begin(), buffer_.begin() + std::min(*n, buffer_.size()));
      if (*n > buffer_.size()) first_datagram_->clear();  // truncated: counted as malformed
      first_receive_utime_ = HostUtimeNow();
      return Status::Ok();
    }
    last = n.status();
    if (last.code() != StatusCode::kDeadlineExceeded) break;  // e.g. port unreachable
    wait *= 2;
  }
  extra_.last_start_attempts = config_.start_attempts;
  return Status(
      last.code() == StatusCode::kDeadlineExceeded ? StatusCode::kUnavailable : last.code(),
      fmt::format("{}: no RDT record after {} start command{} ({})", name(), config_.start_attempts,
                  config_.start_attempts == 1 ? "" : "s", last.message()));
}

Status NetFtSensor::OnStop() {
  if (!socket_.is_open()) return Status::Ok();
  // Stopping a box that is gone must not fail the stop: the stream is over
  // either way.
  (void)SendCommand(RdtCommand::kStop);
  return Status::Ok();
}

Status NetFtSensor::Bias() {
  if (!active()) return FailedPreconditionError(name() + ": bias needs an active sensor");
  return SendCommand(RdtCommand::kSetSoftwareBias);
}

Status NetFtSensor::ProcessDatagram(std::span<const uint8_t> datagram, int64_t receive_utime,
                                    std::vector<ForceTorqueSample>* out) {
  ++extra_.datagrams;
  records_.clear();
  if (!DecodeRdtRecords(datagram, &records_).ok()) {
    ++counters_.malformed;
    return Status::Ok();
  }
  Status fault;
  const double period_us =
      scaling_.rdt_rate_hz > 0 ? 1e6 / static_cast<double>(scaling_.rdt_rate_hz) : 0.0;
  const size_t n = records_.size();
  for (size_t i = 0; i < n; ++i) {
    const RdtRecord& r = records_[i];
    const auto verdict = tracker_.Observe(r.rdt_sequence);
    if (verdict == SequenceTracker::Verdict::kDuplicate) continue;
    ForceTorqueSample s;
    s.time.receive_utime = receive_utime;
    // Records of a buffered datagram were sampled one period apart, the last
    // just before the datagram left the box.
    s.time.sample_utime =
        receive_utime -
        static_cast<int64_t>(std::llround(period_us * static_cast<double>(n - 1 - i)));
    s.sequence = r.rdt_sequence;
    s.ft_sequence = r.ft_sequence;
    s.status = r.status;
    ati::Vector6d w;
    for (int k = 0; k < 3; ++k) {
      w[k] = scaling_.ForceN(r.counts[k]);
      w[k + 3] = scaling_.TorqueNm(r.counts[k + 3]);
    }
    for (int k = 0; k < 6 && fault.ok(); ++k) {
      const std::optional<double>& limit = k < 3 ? config_.max_force_N : config_.max_torque_Nm;
      if (limit && std::abs(w[k]) > *limit) {
        static const char* kAxes[6] = {"Fx", "Fy", "Fz", "Tx", "Ty", "Tz"};
        fault = OutOfRangeError(
            fmt::format("{}: {} = {:.6g} {} exceeds the rating {:.6g} (rdt_sequence {})", name(),
                        kAxes[k], w[k], k < 3 ? "N" : "N·m", *limit, r.rdt_sequence));
      }
    }
    if (has_tool_) w = tool_ * w;
    for (int k = 0; k < 3; ++k) {
      s.force_N[k] = w[k];
      s.torque_Nm[k] = w[k + 3];
    }
    switch (ClassifyStatus(r.status)) {
      case StatusSeverity::kHealthy:
        break;
      case StatusSeverity::kWarning:
        ++extra_.monitor_warnings;
        break;
      case StatusSeverity::kSerious:
        ++extra_.serious_status;
        if (fault.ok()) {
          fault = UnavailableError(fmt::format("{}: status {} at rdt_sequence {}", name(),
                                               DescribeStatus(r.status), r.rdt_sequence));
        }
        break;
    }
    out->push_back(s);
    ++counters_.samples;
  }
  return fault;
}

Status NetFtSensor::Read(std::chrono::microseconds timeout, std::vector<ForceTorqueSample>* out) {
  if (!active()) return FailedPreconditionError(name() + ": read needs an active sensor");
  if (!pending_error_.ok()) {
    Status s = pending_error_;
    pending_error_ = Status::Ok();
    Fault(s);
    return s;
  }
  const io::Deadline deadline = io::DeadlineAfter(timeout);
  const size_t first = out->size();
  Status fault;
  if (first_datagram_) {
    // The record that answered the start command.
    const std::vector<uint8_t> datagram = std::move(*first_datagram_);
    first_datagram_.reset();
    fault = ProcessDatagram(datagram, first_receive_utime_, out);
  }
  bool waited = false;
  for (bool first_pass = true;; first_pass = false) {
    // The deadline is fixed above, once: neither a stream arriving faster
    // than it is drained nor a flood of datagrams that are not records can
    // hold the caller past its timeout.
    if (!first_pass && std::chrono::steady_clock::now() >= deadline) {
      if (out->size() > first) break;
      ++counters_.timeouts;
      counters_.dropped = tracker_.dropped();
      return DeadlineExceededError(
          fmt::format("{}: no RDT record within {} ms ({} datagrams that were not records)",
                      name(), timeout.count() / 1000, counters_.malformed));
    }
    // Block (until the deadline) only while nothing usable has arrived;
    // after that take whatever is already queued and return.
    auto remaining = std::chrono::duration_cast<std::chrono::microseconds>(
        deadline - std::chrono::steady_clock::now());
    const bool have = out->size() > first;
    if (have || remaining.count() < 0) remaining = std::chrono::microseconds(0);
    auto n = socket_.Receive(buffer_, remaining);
    if (!n.ok()) {
      if (n.status().code() != StatusCode::kDeadlineExceeded) {
        Status s(n.status().code(), fmt::format("{}: {}", name(), n.status().message()));
        if (out->size() > first) {
          // Deliver what arrived; the error comes with the next Read.
          pending_error_ = s;
          break;
        }
        Fault(s);
        return s;
      }
      if (have) break;
      if (waited || remaining.count() == 0) {
        ++counters_.timeouts;
        return DeadlineExceededError(
            fmt::format("{}: no RDT record within {} ms (the sensor stopped answering?)", name(),
                        timeout.count() / 1000));
      }
      waited = true;
      continue;
    }
    const size_t len = std::min(*n, buffer_.size());
    Status f =
        ProcessDatagram(std::span<const uint8_t>(buffer_.data(), *n > buffer_.size() ? 0 : len),
                        HostUtimeNow(), out);
    if (fault.ok() && !f.ok()) fault = f;
  }
  counters_.dropped = tracker_.dropped();
  if (!fault.ok()) {
    Fault(fault);
    return fault;
  }
  return Status::Ok();
}

DeviceCounters NetFtSensor::counters() const {
  DeviceCounters c = counters_;
  c.dropped = tracker_.dropped();
  return c;
}

NetFtCounters NetFtSensor::netft_counters() const {
  NetFtCounters c = extra_;
  c.reordered = tracker_.reordered();
  c.duplicates = tracker_.duplicates();
  c.restarts = tracker_.restarts();
  return c;
}

Result<std::unique_ptr<ForceTorqueSensor>> CreateNetFtSensor(std::string_view uri,
                                                             const toml::table& settings) {
  auto config = ParseNetFtConfig(uri, settings);
  if (!config.ok()) return config.status();
  return std::unique_ptr<ForceTorqueSensor>(
      std::make_unique<NetFtSensor>(std::string(uri), std::move(*config)));
}

}  // namespace samara::drivers::netft
