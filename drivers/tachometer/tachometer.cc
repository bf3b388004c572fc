#include "drivers/tachometer/tachometer.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <linux/hidraw.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>

#include "drivers/common/backend_settings.h"
#include "drivers/io/serial/serial_port.h"
#include "drivers/io/unique_fd.h"

namespace samara::tachometer {
namespace {

using std::chrono::microseconds;

microseconds Remaining(std::chrono::steady_clock::time_point deadline) {
  return std::max(microseconds(0), std::chrono::duration_cast<microseconds>(
                                       deadline - std::chrono::steady_clock::now()));
}

class HidrawTransport final : public ByteTransport {
 public:
  explicit HidrawTransport(std::string path) : path_(std::move(path)) {}
  // A descriptor that already delivers one report per read (tests use a
  // SOCK_SEQPACKET socket); no feature report, which only hidraw knows.
  HidrawTransport(int fd, std::string name) : path_(std::move(name)), fd_(fd), preopened_(true) {}
  Status Open() override {
    if (preopened_) {
      if (!fd_.valid()) return FailedPreconditionError(path_ + ": closed");
      return io::SetNonBlocking(fd_.get(), path_);
    }
    const int fd = ::open(path_.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) {
      const int err = errno;
      const std::string text = fmt::format("{}: {}", path_, io::ErrnoText(err));
      return err == ENOENT ? NotFoundError(text) : UnavailableError(text);
    }
    fd_.Reset(fd);
    return Status::Ok();
  }
  Status Start() override {
    auto report = Ch9325SetBaudReport(kUt372Baud);
    if (!preopened_ && ::ioctl(fd_.get(), HIDIOCSFEATURE(report.size()), report.data()) < 0) {
      return UnavailableError(fmt::format("{}: setting 2400 baud (HIDIOCSFEATURE): {}", path_,
                                          io::ErrnoText(errno)));
    }
    // Reports queued before the baud change are noise at the wrong rate.
    uint8_t sink[64];
    while (::read(fd_.get(), sink, sizeof(sink)) > 0) {
    }
    return Status::Ok();
  }
  void Close() override {
    if (!preopened_) fd_.Reset();
  }
  Status Read(microseconds timeout, std::vector<uint8_t>* out, uint64_t* bad_reports) override {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    const size_t before = out->size();
    while (out->size() == before) {
      SAMARA_RETURN_IF_ERROR(io::WaitFd(fd_.get(), POLLIN, deadline, path_));
      uint8_t report[64];
      const ssize_t n = ::read(fd_.get(), report, sizeof(report));
      if (n < 0) {
        if (errno == EAGAIN || errno == EINTR) continue;
        return UnavailableError(fmt::format("{}: read: {}", path_, io::ErrnoText(errno)));
      }
      if (n == 0) return UnavailableError(path_ + ": device gone");
      *bad_reports +=
          AppendHidPayloads(std::span<const uint8_t>(report, static_cast<size_t>(n)), out);
    }
    return Status::Ok();
  }

 private:
  std::string path_;
  io::UniqueFd fd_;
  bool preopened_ = false;
};

class SerialTransport final : public ByteTransport {
 public:
  SerialTransport(std::string path, int baud) : path_(std::move(path)), baud_(baud) {}
  Status Open() override {
    io::SerialOptions options;
    options.baud = baud_;
    Result<io::SerialPort> port = io::SerialPort::Open(path_, options);
    if (!port.ok()) return port.status();
    port_ = std::move(port).value();
    return Status::Ok();
  }
  Status Start() override { return port_.FlushInput(); }
  void Close() override { port_.Close(); }
  Status Read(microseconds timeout, std::vector<uint8_t>* out, uint64_t*) override {
    uint8_t buffer[256];
    Result<size_t> n = port_.Read(buffer, timeout);
    if (!n.ok()) return n.status();
    out->insert(out->end(), buffer, buffer + *n);
    return Status::Ok();
  }

 private:
  std::string path_;
  int baud_;
  io::SerialPort port_;
};

}  // namespace

std::unique_ptr<ByteTransport> MakeHidrawTransport(std::string path) {
  return std::make_unique<HidrawTransport>(std::move(path));
}
std::unique_ptr<ByteTransport> MakeHidReportTransport(int fd, std::string name) {
  return std::make_unique<HidrawTransport>(fd, std::move(name));
}
std::unique_ptr<ByteTransport> MakeSerialTransport(std::string path, int baud) {
  return std::make_unique<SerialTransport>(std::move(path), baud);
}

uint64_t AppendHidPayloads(std::span<const uint8_t> reports, std::vector<uint8_t>* out) {
  uint64_t bad = 0;
  while (!reports.empty()) {
    const size_t n = std::min(reports.size(), kCh9325ReportBytes);
    Result<std::span<const uint8_t>> payload = Ch9325Payload(reports.first(n));
    if (payload.ok() && n == kCh9325ReportBytes) {
      out->insert(out->end(), payload->begin(), payload->end());
    } else {
      ++bad;
    }
    reports = reports.subspan(n);
  }
  return bad;
}

Ut372Tachometer::Ut372Tachometer(std::string name, std::unique_ptr<ByteTransport> transport,
                                 Ut372Policy policy, int64_t latency_us)
    : Tachometer(std::move(name)),
      transport_(std::move(transport)),
      policy_(policy),
      latency_us_(latency_us) {}

Ut372Tachometer::~Ut372Tachometer() { transport_->Close(); }

Status Ut372Tachometer::OnConfigure() {
  transport_->Close();
  Status s = transport_->Open();
  return s.ok() ? s : Status(s.code(), name() + ": " + s.message());
}

Status Ut372Tachometer::OnStart() {
  Status s = transport_->Start();
  if (!s.ok()) return Status(s.code(), name() + ": " + s.message());
  framer_.Reset();
  bytes_.clear();
  lines_.clear();
  return Status::Ok();
}

Status Ut372Tachometer::OnStop() { return Status::Ok(); }

void Ut372Tachometer::CountMalformed(Ut372Error reason, std::string why) {
  ++counters_.malformed;
  ++stats_.malformed_by_reason[static_cast<int>(reason)];
  stats_.last_malformed = std::move(why);
}

Status Ut372Tachometer::Read(microseconds timeout, std::vector<drivers::TachometerSample>* out) {
  if (!active()) return FailedPreconditionError(name() + ": read while not active");
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  bool any = false;
  for (;;) {
    bytes_.clear();
    uint64_t bad_reports = 0;
    Status s = transport_->Read(any ? microseconds(0) : Remaining(deadline), &bytes_, &bad_reports);
    if (bad_reports > 0) {
      counters_.malformed += bad_reports;
      stats_.malformed_by_reason[static_cast<int>(Ut372Error::kBadReport)] += bad_reports;
      stats_.last_malformed = "HID report with a bad length byte";
    }
    if (!s.ok()) {
      if (s.code() != StatusCode::kDeadlineExceeded) {
        return Status(s.code(), name() + ": " + s.message());
      }
      if (any) return Status::Ok();
      ++counters_.timeouts;
      return DeadlineExceededError(
          fmt::format("{}: no valid reading within {:.0f} ms", name(), timeout.count() / 1e3));
    }
    const int64_t receive_utime = drivers::HostUtimeNow();
    lines_.clear();
    framer_.Push(bytes_, &lines_);
    stats_.skipped_bytes = framer_.skipped_bytes();
    for (const std::string& line : lines_) {
      const auto bytes = std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(line.data()),
                                                  line.size());
      Ut372Error reason = Ut372Error::kNone;
      Result<Ut372Reading> reading = ParseUt372Packet(bytes, &reason);
      if (!reading.ok()) {
        CountMalformed(reason, reading.status().message());
        continue;
      }
      Result<double> rpm = Ut372SpeedRpm(*reading, policy_, &reason);
      if (!rpm.ok()) {
        CountMalformed(reason, rpm.status().message());
        continue;
      }
      drivers::TachometerSample sample;
      sample.time.receive_utime = receive_utime;
      sample.time.sample_utime = receive_utime - latency_us_;
      sample.omega_rad_per_s = RpmToRadPerS(*rpm);
      out->push_back(sample);
      ++counters_.samples;
      any = true;
    }
  }
}

struct LineTachometer::Port {
  io::SerialPort port;
};

LineTachometer::LineTachometer(std::string name, std::string path, int baud, SpeedUnit unit,
                               double max_rad_per_s, int64_t latency_us)
    : Tachometer(std::move(name)),
      path_(std::move(path)),
      baud_(baud),
      unit_(unit),
      max_rad_per_s_(max_rad_per_s),
      latency_us_(latency_us),
      port_(std::make_unique<Port>()) {}

LineTachometer::~LineTachometer() = default;

Status LineTachometer::OnConfigure() {
  io::SerialOptions options;
  options.baud = baud_;
  Result<io::SerialPort> port = io::SerialPort::Open(path_, options);
  if (!port.ok()) return Status(port.status().code(), name() + ": " + port.status().message());
  port_->port = std::move(port).value();
  port_->port.set_max_line_bytes(64);
  return Status::Ok();
}

Status LineTachometer::OnStart() {
  first_line_ = true;
  return port_->port.FlushInput();
}

Status LineTachometer::OnStop() { return Status::Ok(); }

Status LineTachometer::Read(microseconds timeout, std::vector<drivers::TachometerSample>* out) {
  if (!active()) return FailedPreconditionError(name() + ": read while not active");
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  bool any = false;
  for (;;) {
    Result<std::string> line = port_->port.ReadLine(any ? microseconds(0) : Remaining(deadline));
    if (!line.ok()) {
      const StatusCode code = line.status().code();
      if (code == StatusCode::kOutOfRange) {
        ++counters_.malformed;
        last_malformed_ = line.status().message();
        first_line_ = false;
        continue;
      }
      if (code != StatusCode::kDeadlineExceeded) {
        return Status(code, name() + ": " + line.status().message());
      }
      if (any) return Status::Ok();
      ++counters_.timeouts;
      return DeadlineExceededError(
          fmt::format("{}: no valid reading within {:.0f} ms", name(), timeout.count() / 1e3));
    }
    const int64_t receive_utime = drivers::HostUtimeNow();
    if (first_line_) {
      first_line_ = false;
      continue;
    }
    if (line->empty()) continue;  // the LF of a CR LF pair split as two ends
    Result<double> omega = ParseSpeedLine(*line, unit_, max_rad_per_s_);
    if (!omega.ok()) {
      ++counters_.malformed;
      last_malformed_ = omega.status().message();
      continue;
    }
    drivers::TachometerSample sample;
    sample.time.receive_utime = receive_utime;
    sample.time.sample_utime = receive_utime - latency_us_;
    sample.omega_rad_per_s = *omega;
    out->push_back(sample);
    ++counters_.samples;
    any = true;
  }
}

}  // namespace samara::tachometer

namespace samara::drivers {

Result<std::unique_ptr<Tachometer>> CreateTachometer(std::string_view uri_text,
                                                     const toml::table& table) {
  using namespace samara::tachometer;
  Result<BackendSettings> parsed = BackendSettings::Parse(
      uri_text, table,
      {"baud", "unit", "accept_held", "overflow_rpm", "latency_us", "max_rad_per_s"});
  if (!parsed.ok()) return parsed.status();
  const BackendSettings& settings = *parsed;
  SAMARA_RETURN_IF_ERROR(settings.ExpectScheme({"ut372", "ut372+serial", "tachline"}));
  const std::string name(uri_text);
  std::string path;
  SAMARA_ASSIGN_OR_RETURN(
      path, settings.DevicePath(settings.scheme() == "ut372" ? "/dev/hidraw0" : "/dev/ttyUSB0"));
  auto only_for = [&](std::string_view key, std::string_view schemes) -> Status {
    if (!settings.Has(key)) return Status::Ok();
    return InvalidArgumentError(fmt::format("{}: only {} take it", settings.Where(key), schemes));
  };
  auto baud_of = [&](int64_t fallback) -> Result<int> {
    int64_t baud = 0;
    SAMARA_ASSIGN_OR_RETURN(baud, settings.Int("baud", fallback, 1, 4000000));
    if (!io::IsSupportedBaud(static_cast<int>(baud))) {
      return InvalidArgumentError(
          fmt::format("{}: unsupported baud rate {}", settings.Where("baud"), baud));
    }
    return static_cast<int>(baud);
  };
  auto latency_of = [&](int64_t fallback) -> Result<int64_t> {
    return settings.Int("latency_us", fallback, 0, 10'000'000);
  };

  if (settings.scheme() == "ut372" || settings.scheme() == "ut372+serial") {
    const bool hid = settings.scheme() == "ut372";
    if (hid) SAMARA_RETURN_IF_ERROR(only_for("baud", "ut372+serial:// and tachline://"));
    SAMARA_RETURN_IF_ERROR(only_for("unit", "tachline://"));
    SAMARA_RETURN_IF_ERROR(only_for("max_rad_per_s", "tachline://"));
    Ut372Policy policy;
    SAMARA_ASSIGN_OR_RETURN(policy.accept_held, settings.Bool("accept_held", policy.accept_held));
    SAMARA_ASSIGN_OR_RETURN(policy.overflow_rpm,
                            settings.PositiveDouble("overflow_rpm", policy.overflow_rpm));
    // A 27-byte packet at 10 bits a byte takes this long on the wire.
    int64_t latency = 0;
    SAMARA_ASSIGN_OR_RETURN(latency, latency_of(27 * 10 * 1'000'000 / kUt372Baud));
    std::unique_ptr<ByteTransport> transport;
    if (hid) {
      transport = MakeHidrawTransport(path);
    } else {
      int baud = 0;
      SAMARA_ASSIGN_OR_RETURN(baud, baud_of(kUt372Baud));
      transport = MakeSerialTransport(path, baud);
    }
    return std::unique_ptr<Tachometer>(
        std::make_unique<Ut372Tachometer>(name, std::move(transport), policy, latency));
  }
  SAMARA_RETURN_IF_ERROR(only_for("accept_held", "ut372:// and ut372+serial://"));
  SAMARA_RETURN_IF_ERROR(only_for("overflow_rpm", "ut372:// and ut372+serial://"));
  if (!settings.Has("unit"))
    return InvalidArgumentError(name + ": tachline needs ?unit=rpm|rad/s|hz");
  std::string unit_text;
  SAMARA_ASSIGN_OR_RETURN(unit_text, settings.String("unit", ""));
  Result<SpeedUnit> unit = ParseSpeedUnit(unit_text);
  if (!unit.ok()) return Status(unit.status().code(), name + ": " + unit.status().message());
  int baud = 0;
  SAMARA_ASSIGN_OR_RETURN(baud, baud_of(115200));
  double max_omega = 0;
  SAMARA_ASSIGN_OR_RETURN(max_omega, settings.PositiveDouble("max_rad_per_s", 20000.0));
  int64_t latency = 0;
  SAMARA_ASSIGN_OR_RETURN(latency, latency_of(0));
  return std::unique_ptr<Tachometer>(
      std::make_unique<LineTachometer>(name, path, baud, *unit, max_omega, latency));
}

}  // namespace samara::drivers
