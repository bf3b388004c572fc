#include "drivers/doctor/doctor.h"

#include <fmt/format.h>
#include <sys/timex.h>
#include <unistd.h>

#include <charconv>
#include <cstring>
#include <random>

#include "drivers/ati/daq/calibration.h"
#include "drivers/ati/netft/netft_sensor.h"
#include "drivers/common/device_uri.h"
#include "drivers/gpd3303/gpd3303_supply.h"
#include "drivers/io/net/udp_socket.h"
#include "drivers/odrive/odrive_turntable.h"
#include "lib/bus/lcm_bus.h"

namespace samara::doctor {
namespace {

using runtime::DeviceSpec;

Check Pass(const DeviceSpec& d, std::string check, std::string message) {
  return {d.name, std::move(check), Verdict::kPass, std::move(message)};
}
Check Warn(const DeviceSpec& d, std::string check, std::string message) {
  return {d.name, std::move(check), Verdict::kWarn, std::move(message)};
}
Check Fail(const DeviceSpec& d, std::string check, std::string message) {
  return {d.name, std::move(check), Verdict::kFail, std::move(message)};
}

// The node of a serial or hidraw device; true when it can be opened.
bool CheckNode(const DeviceSpec& d, const std::string& path, const DoctorOptions& o,
               std::vector<Check>* out) {
  const io::NodeAccess a = io::CheckNodeAccess(path, o.as_user);
  const io::Credentials who = o.as_user ? *o.as_user : io::Credentials::Current();
  if (a.verdict == io::NodeAccess::Verdict::kOk) {
    out->push_back(Pass(d, "node",
                        fmt::format("{} ({}:{} {:04o}) is readable and writable by {}", path,
                                    a.owner, a.group, a.mode, who.name)));
    return true;
  }
  out->push_back(Fail(d, "node", io::DescribeNodeProblem(a, who)));
  return false;
}

void CheckNetFt(const DeviceSpec& d, const DoctorOptions& o, std::vector<Check>* out) {
  auto config = drivers::netft::ParseNetFtConfig(d.uri, d.settings);
  if (!config.ok()) {
    out->push_back(Fail(d, "settings", config.status().message()));
    return;
  }
  if (config->calinfo_source == drivers::netft::CalInfoSource::kSettings) {
    out->push_back(Pass(d, "configuration",
                        "counts and units come from the rig file (calinfo_source = \"settings\")"));
  }
  auto active = drivers::netft::ReadActiveConfiguration(config->host, config->http_port, o.timeout);
  if (!active.ok()) {
    out->push_back(Fail(
        d, "address",
        fmt::format("no answer from the Net F/T at {} (HTTP port {}): {}. Check the cable and "
                    "power, the box's address (its web page or DIP switches) and that this host "
                    "is on its subnet (ping {})",
                    config->host, config->http_port, active.status().message(), config->host)));
    return;
  }
  out->push_back(Pass(
      d, "address",
      fmt::format("answers at {} (netftapi2.xml on port {})", config->host, config->http_port)));
  const drivers::netft::Scaling& s = *active;
  const std::string name =
      s.configuration_name.empty() ? "" : fmt::format(" '{}'", s.configuration_name);
  std::string message =
      fmt::format("active configuration {}{}: {} counts/{}, {} counts/{}{}", s.configuration, name,
                  s.counts_per_force, s.force_unit_name, s.counts_per_torque, s.torque_unit_name,
                  s.rdt_rate_hz > 0 ? fmt::format(", RDT {} Hz", s.rdt_rate_hz) : std::string());
  if (config->counts_per_force || config->counts_per_torque || config->force_units ||
      config->torque_units) {
    out->push_back(Warn(d, "configuration", message + "; the rig file overrides some of these"));
  } else {
    out->push_back(Pass(d, "configuration", message));
  }
}

void CheckCalibration(const DeviceSpec& d, std::vector<Check>* out) {
  const toml::node* node = d.settings.get("cal_file");
  const auto path = node != nullptr ? node->value<std::string>() : std::nullopt;
  if (!path) {
    out->push_back(
        Fail(d, "calibration", "the setting 'cal_file' (the sensor's .cal file) is missing"));
    return;
  }
  auto cal = drivers::ati::LoadCalibrationFile(*path);
  if (!cal.ok()) {
    out->push_back(Fail(d, "calibration", cal.status().message()));
    return;
  }
  const std::string what = fmt::format(
      "{}: serial {}, {} {}, CalFileVersion {}{}", *path, cal->serial, cal->body_style,
      cal->part_number, cal->cal_file_version.empty() ? "?" : cal->cal_file_version,
      cal->temperature_compensation_available() ? ", temperature compensation in the file" : "");
  if (cal->user_axis_check && !cal->user_axis_check->agrees) {
    out->push_back(Warn(d, "calibration",
                        what +
                            "; its UserAxis rows disagree with ATIDAQ's construction from the Axis "
                            "rows (samara cal shows where): the construction is used"));
  } else {
    out->push_back(Pass(d, "calibration", what));
  }
}

void CheckReadableFile(const DeviceSpec& d, const std::string& path, std::vector<Check>* out) {
  if (::access(path.c_str(), R_OK) != 0) {
    out->push_back(
        Fail(d, "recording", fmt::format("{}: cannot read it ({})", path, std::strerror(errno))));
  } else {
    out->push_back(Pass(d, "recording", fmt::format("{} is readable", path)));
  }
}

void CheckOdrive(const DeviceSpec& d, std::vector<Check>* out) {
  auto driver = drivers::odrive::CreateOdriveTurntable(d.uri, d.settings);
  if (!driver.ok()) {
    out->push_back(Fail(d, "settings", driver.status().message()));
    return;
  }
  auto* odrive = static_cast<drivers::odrive::OdriveTurntable*>(driver->get());
  auto probe = odrive->Probe();
  if (!probe.ok()) {
    out->push_back(Fail(d, "identify",
                        fmt::format("{} (is it an ODrive, at the baud rate set, and powered?)",
                                    probe.status().message())));
    return;
  }
  const int axis = odrive->settings().axis;
  std::string message = fmt::format("ODrive firmware {}, axis{} {} (error 0x{:x}), bus {:.1f} V",
                                    probe->firmware.ToString(), axis,
                                    drivers::odrive::AxisStateName(probe->axis_state),
                                    probe->axis_error, probe->vbus_voltage_V);
  if (!probe->firmware.arms_watchdog_over_ascii()) {
    out->push_back(Warn(d, "identify",
                        message + ": 0.4.x firmware arms no device watchdog for ASCII "
                                  "commands; upgrade to 0.5.x"));
  } else if (probe->axis_error != 0) {
    out->push_back(
        Warn(d, "identify", message + ": the axis reports an error (configure clears it)"));
  } else {
    out->push_back(Pass(d, "identify", message));
  }
}

// From the settings alone: a device watchdog left off lets the table spin
// on when the host dies, and drive/run/hil refuse it without the opt-in.
void CheckOdriveWatchdog(const DeviceSpec& d, std::vector<Check>* out) {
  Result<std::string> off = drivers::odrive::DeviceWatchdogOffReason(d.uri, d.settings);
  if (!off.ok()) return;  // the settings check reports it
  if (off->empty()) {
    out->push_back(Pass(d, "watchdog", "the device watchdog is armed at configure"));
    return;
  }
  out->push_back(Fail(d, "watchdog",
                      fmt::format("{}: the turntable keeps spinning if the host dies. Fix: set "
                                  "watchdog_timeout_s > 0 on 0.5.x firmware (drive, run and hil "
                                  "refuse it otherwise without {})",
                                  *off, drivers::odrive::kAllowWatchdogOffFlag)));
}

void CheckGpd(const DeviceSpec& d, std::vector<Check>* out) {
  auto driver = drivers::gpd3303::CreateGpd3303Supply(d.uri, d.settings);
  if (!driver.ok()) {
    out->push_back(Fail(d, "settings", driver.status().message()));
    return;
  }
  // Configure asks only (*IDN?, STATUS?, VSET?, ISET?): the outputs stay as
  // they are.
  Status s = (*driver)->Configure();
  if (!s.ok()) {
    out->push_back(Fail(d, "identify",
                        fmt::format("{} (is it the GPD-3303S, at the baud rate set on "
                                    "its front panel?)",
                                    s.message())));
    return;
  }
  const auto& supply = static_cast<drivers::gpd3303::Gpd3303Supply&>(**driver);
  const auto& id = supply.identity();
  std::string message =
      fmt::format("{} {}, serial {}, firmware {}; STATUS? {}", id.manufacturer, id.model, id.serial,
                  id.firmware,
                  supply.status().legacy_form ? "in the old form (firmware < 2.00)"
                                              : "in the manual's bit order as set");
  if (supply.status().output_on) {
    out->push_back(Warn(d, "identify", message + "; its outputs are ON now"));
  } else {
    out->push_back(Pass(d, "identify", message + "; outputs off"));
  }
}

void CheckUdpPort(const DeviceSpec& d, const std::string& path, std::vector<Check>* out) {
  const size_t colon = path.rfind(':');
  int port = -1;
  if (colon != std::string::npos) {
    auto [end, ec] = std::from_chars(path.data() + colon + 1, path.data() + path.size(), port);
    if (ec != std::errc() || end != path.data() + path.size()) port = -1;
  }
  if (port < 0 || port > 65535) {
    out->push_back(Fail(d, "port", fmt::format("'{}' is not HOST:PORT", path)));
    return;
  }
  auto socket = io::UdpSocket::Bind(path.substr(0, colon), static_cast<uint16_t>(port));
  if (!socket.ok()) {
    out->push_back(Fail(d, "port",
                        fmt::format("cannot bind {}: {} (another program on the port?)", path,
                                    socket.status().message())));
  } else {
    out->push_back(Pass(d, "port", fmt::format("{} is free to bind", path)));
  }
}

void CheckDevice(const DeviceSpec& d, const DoctorOptions& o, std::vector<Check>* out) {
  if (d.scheme == "sim") {
    out->push_back(Pass(d, "backend", "simulated (sim://): nothing to reach"));
    return;
  }
  auto uri = drivers::ParseDeviceUri(d.uri);
  if (!uri.ok()) {
    out->push_back(Fail(d, "settings", uri.status().message()));
    return;
  }
  if (d.scheme == "netft") return CheckNetFt(d, o, out);
  if (d.scheme == "atidaq+file") {
    CheckReadableFile(d, uri->path, out);
    return CheckCalibration(d, out);
  }
  if (d.scheme == "atidaq+sim") return CheckCalibration(d, out);
  if (d.scheme == "powermod+udp") return CheckUdpPort(d, uri->path, out);
  const bool serial = d.scheme == "odrive" || d.scheme == "gpd3303" || d.scheme == "powermod" ||
                      d.scheme == "ut372" || d.scheme == "ut372+serial" || d.scheme == "tachline";
  if (!serial) {
    out->push_back(Warn(d, "backend", fmt::format("no checks for {}:// devices", d.scheme)));
    return;
  }
  if (d.scheme == "odrive") CheckOdriveWatchdog(d, out);
  if (!CheckNode(d, uri->path, o, out)) return;
  if (d.scheme == "odrive") return CheckOdrive(d, out);
  if (d.scheme == "gpd3303") return CheckGpd(d, out);
}

Check LcmCheck(std::string check, Verdict v, std::string message) {
  return {"lcm", std::move(check), v, std::move(message)};
}

struct SelfTest {
  std::string nonce;
  bool received = false;
  static void Handle(const lcm::ReceiveBuffer* rbuf, const std::string&, SelfTest* self) {
    if (std::string_view(static_cast<const char*>(rbuf->data), rbuf->data_size) == self->nonce) {
      self->received = true;
    }
  }
};

}  // namespace

const char* VerdictName(Verdict v) {
  switch (v) {
    case Verdict::kPass:
      return "PASS";
    case Verdict::kWarn:
      return "WARN";
    case Verdict::kFail:
      return "FAIL";
  }
  return "?";
}

Result<LcmUrl> ParseLcmUrl(const std::string& url) {
  auto uri = drivers::ParseDeviceUri(url);
  if (!uri.ok()) return InvalidArgumentError(fmt::format("LCM URL '{}' has no 'scheme://'", url));
  LcmUrl u;
  u.scheme = uri->scheme;
  if (u.scheme != "udpm") return u;
  std::string_view hostport = uri->path;
  u.group = "239.255.76.67";
  u.port = 7667;
  if (!hostport.empty()) {
    const size_t colon = hostport.rfind(':');
    u.group = std::string(hostport.substr(0, colon));
    if (colon != std::string_view::npos) {
      const std::string_view p = hostport.substr(colon + 1);
      unsigned port = 0;
      auto [end, ec] = std::from_chars(p.data(), p.data() + p.size(), port);
      if (ec != std::errc() || end != p.data() + p.size() || port == 0 || port > 65535) {
        return InvalidArgumentError(fmt::format("LCM URL '{}': '{}' is not a port", url, p));
      }
      u.port = static_cast<uint16_t>(port);
    }
  }
  if (const std::string* ttl = uri->Query("ttl")) {
    auto [end, ec] = std::from_chars(ttl->data(), ttl->data() + ttl->size(), u.ttl);
    if (ec != std::errc() || end != ttl->data() + ttl->size() || u.ttl < 0 || u.ttl > 255) {
      return InvalidArgumentError(fmt::format("LCM URL '{}': ttl '{}' is not 0..255", url, *ttl));
    }
  }
  return u;
}

std::vector<Check> CheckLcm(const std::string& url, std::chrono::milliseconds timeout) {
  std::vector<Check> out;
  auto u = ParseLcmUrl(url);
  if (!u.ok()) {
    out.push_back(LcmCheck("url", Verdict::kFail, u.status().message()));
    return out;
  }
  if (u->scheme == "udpm") {
    // The kernel's route lookup is what LCM's multicast socket will meet.
    auto probe = io::UdpSocket::Bind("0.0.0.0", 0);
    Status route = probe.ok() ? probe->Connect(u->group, u->port) : probe.status();
    if (!route.ok()) {
      out.push_back(LcmCheck(
          "route", Verdict::kFail,
          fmt::format("no route to the multicast group {} ({}): on one host, sudo ip route add "
                      "224.0.0.0/4 dev lo; across hosts, add it on the rig's network interface "
                      "(e.g. dev eth0)",
                      u->group, route.message())));
      return out;
    }
    out.push_back(LcmCheck("route", Verdict::kPass, fmt::format("the kernel routes {}", u->group)));
    if (u->ttl == 0) {
      out.push_back(LcmCheck("ttl", Verdict::kPass, "ttl=0: the traffic stays on this host"));
    } else if (u->ttl == 1) {
      out.push_back(LcmCheck("ttl", Verdict::kPass, "ttl=1: hosts of this network hear the rig"));
    } else {
      out.push_back(LcmCheck("ttl", Verdict::kWarn,
                             fmt::format("ttl={}: the traffic may cross routers; 1 reaches this "
                                         "network, 0 this host",
                                         u->ttl)));
    }
  } else if (u->scheme != "memq") {
    out.push_back(LcmCheck("url", Verdict::kWarn,
                           fmt::format("{}:// is not a live bus (udpm:// or memq://)", u->scheme)));
  }
  bus::LcmBus bus(url);
  if (!bus.ok()) {
    out.push_back(LcmCheck("self-test", Verdict::kFail,
                           fmt::format("LCM cannot open {}: {}", url, bus.status().message())));
    return out;
  }
  SelfTest test;
  std::random_device seed;
  test.nonce =
      fmt::format("samara doctor {} {:016x}", ::getpid(), (uint64_t{seed()} << 32) | seed());
  const std::string channel = fmt::format("SAMARA_DOCTOR_{}", ::getpid());
  lcm::Subscription* sub = bus.raw().subscribeFunction(channel, &SelfTest::Handle, &test);
  if (sub == nullptr || bus.raw().publish(channel, test.nonce.data(), test.nonce.size()) != 0) {
    out.push_back(LcmCheck("self-test", Verdict::kFail, fmt::format("cannot publish on {}", url)));
    return out;
  }
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!test.received && std::chrono::steady_clock::now() < deadline) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    if (!bus.HandleFor(static_cast<int>(std::max<int64_t>(1, left.count()))).ok()) break;
  }
  bus.raw().unsubscribe(sub);
  if (test.received) {
    out.push_back(LcmCheck("self-test", Verdict::kPass,
                           fmt::format("a message published on {} came back", url)));
  } else {
    out.push_back(
        LcmCheck("self-test", Verdict::kFail,
                 fmt::format("a message published on {} did not come back within {} ms: "
                             "a firewall dropping multicast, or no multicast on the "
                             "route's interface (ip maddr; sudo ip link set lo multicast on)",
                             url, timeout.count())));
  }
  return out;
}

Result<ClockState> ReadClockState() {
  struct timex tx {};
  const int state = ::adjtimex(&tx);
  if (state < 0) return UnavailableError(fmt::format("adjtimex: {}", std::strerror(errno)));
  ClockState c;
  c.synchronized = state != TIME_ERROR && !(tx.status & STA_UNSYNC);
  const double offset_unit = (tx.status & STA_NANO) ? 1e-9 : 1e-6;
  c.offset_s = static_cast<double>(tx.offset) * offset_unit;
  c.est_error_s = static_cast<double>(tx.esterror) * 1e-6;
  c.max_error_s = static_cast<double>(tx.maxerror) * 1e-6;
  return c;
}

Check ClassifyClock(const Result<ClockState>& clock, bool multi_host) {
  Check c{"clock", "sync", Verdict::kPass, ""};
  if (!clock.ok()) {
    c.status = multi_host ? Verdict::kWarn : Verdict::kPass;
    c.message = fmt::format("cannot read the clock discipline ({})", clock.status().message());
    return c;
  }
  if (clock->synchronized) {
    c.message = fmt::format("synchronized (offset {:.0f} µs, estimated error {:.0f} µs)",
                            clock->offset_s * 1e6, clock->est_error_s * 1e6);
    return c;
  }
  if (multi_host) {
    c.status = Verdict::kWarn;
    c.message =
        "not synchronized, and the LCM ttl lets other hosts in: logs merged from several hosts "
        "need one time base; run chrony (chronyc tracking shows the offset) or ptp4l + phc2sys";
  } else {
    c.message = "not synchronized, which one host (ttl=0) does not need: its logs share one clock";
  }
  return c;
}

std::vector<Check> RunDoctor(const runtime::RigFile& rig, const DoctorOptions& o) {
  std::vector<Check> out;
  for (const DeviceSpec& d : rig.devices) CheckDevice(d, o, &out);
  std::vector<Check> lcm = CheckLcm(o.lcm_url, o.timeout);
  out.insert(out.end(), lcm.begin(), lcm.end());
  auto url = ParseLcmUrl(o.lcm_url);
  out.push_back(ClassifyClock(o.read_clock(), url.ok() && url->scheme == "udpm" && url->ttl > 0));
  return out;
}

}  // namespace samara::doctor
