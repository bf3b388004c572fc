#include "drivers/doctor/doctor.h"

#include <fmt/format.h>
#include <arpa/inet.h>
#include <linux/netlink.h>
#include <linux/rtnetlink.h>
#include <net/if.h>
#include <sys/socket.h>
#include <sys/timex.h>
#include <unistd.h>

#include <array>
#include <charconv>
#include <cstring>
#include <random>

#include "drivers/ati/daq/calibration.h"
#include "drivers/ati/netft/netft_sensor.h"
#include "drivers/ati/netft/protocol.h"
#include "drivers/common/device_uri.h"
#include "drivers/gpd3303/gpd3303_supply.h"
#include "drivers/io/net/udp_socket.h"
#include "drivers/io/unique_fd.h"
#include "drivers/odrive/odrive_turntable.h"
#include "drivers/power_module/power_module_sensor.h"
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

// What the driver streams from: one RDT record asked for on the URI's UDP
// port (a start with sample_count 1, so the box sends one record and stops
// on its own). Another client streaming from the box loses its stream to
// this start, as to any: run doctor before drive, not beside it.
void CheckRdt(const DeviceSpec& d, const drivers::netft::NetFtConfig& config,
              const DoctorOptions& o, std::vector<Check>* out) {
  namespace netft = drivers::netft;
  const std::string where = fmt::format("{}:{}", config.host, config.rdt_port);
  auto fail = [&](const std::string& why) {
    out->push_back(Fail(
        d, "rdt",
        fmt::format("no RDT record from UDP port {} ({}): {}. Check the port in the URI "
                    "(netft://{}:PORT; the box streams on 49152 unless its RDT port was changed "
                    "on its web page), the box's address and power, and that no firewall drops "
                    "UDP",
                    where, config.host, why, config.host)));
  };
  auto socket = io::UdpSocket::Bind("0.0.0.0", 0);
  if (!socket.ok()) return fail(socket.status().message());
  Status s = socket->Connect(config.host, config.rdt_port);
  if (!s.ok()) return fail(s.message());
  const auto request = netft::EncodeRdtRequest({netft::RdtCommand::kStartRealtime, 1});
  s = socket->Send(request);
  if (!s.ok()) return fail(s.message());
  // The deadline is fixed here: datagrams that are not records do not
  // extend it.
  const auto deadline = std::chrono::steady_clock::now() + o.timeout;
  std::array<uint8_t, 1500> buffer{};
  size_t ignored = 0;
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::microseconds>(
        deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) {
      return fail(fmt::format("nothing within {} ms{}", o.timeout.count(),
                              ignored == 0 ? std::string()
                                           : fmt::format(" but {} datagrams that are not RDT "
                                                         "records",
                                                         ignored)));
    }
    auto n = socket->Receive(buffer, left);
    if (!n.ok()) {
      if (n.status().code() == StatusCode::kDeadlineExceeded) continue;
      return fail(n.status().message());
    }
    std::vector<netft::RdtRecord> records;
    if (*n > buffer.size() ||
        !netft::DecodeRdtRecords(std::span<const uint8_t>(buffer.data(), *n), &records).ok()) {
      ++ignored;
      continue;
    }
    const netft::RdtRecord& r = records.front();
    const std::string message =
        fmt::format("RDT answers on UDP port {}: record {} (status 0x{:08x})", where,
                    r.rdt_sequence, r.status);
    if (r.status != 0) {
      out->push_back(Warn(d, "rdt", message + ": the box reports a condition (see its web page)"));
    } else {
      out->push_back(Pass(d, "rdt", message));
    }
    return;
  }
}

void CheckNetFt(const DeviceSpec& d, const DoctorOptions& o, std::vector<Check>* out) {
  auto config = drivers::netft::ParseNetFtConfig(d.uri, d.settings);
  if (!config.ok()) {
    out->push_back(Fail(d, "settings", config.status().message()));
    return;
  }
  CheckRdt(d, *config, o, out);
  const bool counts_from_xml = config->calinfo_source == drivers::netft::CalInfoSource::kXml;
  if (config->calinfo_source == drivers::netft::CalInfoSource::kSettings) {
    out->push_back(Pass(d, "configuration",
                        "counts and units come from the rig file (calinfo_source = \"settings\")"));
  }
  // The web page shows which configuration is active; the stream does not
  // need it, so a box with its web server off is a WARN here, unless the
  // rig file takes the counts from that page.
  auto active = drivers::netft::ReadActiveConfiguration(config->host, config->http_port, o.timeout);
  if (!active.ok()) {
    out->push_back(Warn(
        d, "address",
        fmt::format("no answer from the Net F/T's web page at {} (HTTP port {}): {}. The RDT "
                    "stream does not need it; to see the active configuration, check the "
                    "box's web server, its address and that this host is on its subnet "
                    "(ping {})",
                    config->host, config->http_port, active.status().message(), config->host)));
    if (counts_from_xml) {
      out->push_back(Fail(
          d, "configuration",
          fmt::format("calinfo_source = \"xml\" reads the counts from that web page (HTTP port "
                      "{}), which does not answer: use calinfo_source = \"tcp\" (the default, "
                      "TCP port {}) or switch the box's web server on",
                      config->http_port, config->tcp_port)));
    }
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
    out->back().bad_input = cal.status().code() == StatusCode::kInvalidArgument;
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
  if (d.scheme == "powermod+udp") {
    // The settings first: without its peer the driver refuses the device.
    auto sensor = drivers::CreatePowerModuleSensor(d.uri, d.settings);
    if (!sensor.ok()) {
      out->push_back(Fail(d, "settings", sensor.status().message()));
      out->back().bad_input = true;
      return;
    }
    return CheckUdpPort(d, uri->path, out);
  }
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

// Asked of the kernel over rtnetlink (RTM_GETROUTE, as `ip route get`
// does) rather than read from /proc/net/route or inferred from the source
// address a connected UDP socket gets: the kernel's own lookup applies the
// policy rules, route types and metrics, and names the output interface
// even when that interface has no IPv4 address of its own.
Result<std::string> RouteInterface(const std::string& ipv4) {
  in_addr dst{};
  if (::inet_pton(AF_INET, ipv4.c_str(), &dst) != 1) {
    return InvalidArgumentError(fmt::format("'{}' is not an IPv4 address", ipv4));
  }
  io::UniqueFd fd(::socket(AF_NETLINK, SOCK_RAW | SOCK_CLOEXEC, NETLINK_ROUTE));
  if (!fd.valid()) return UnavailableError(fmt::format("netlink socket: {}", std::strerror(errno)));
  const timeval tv{.tv_sec = 2, .tv_usec = 0};
  (void)::setsockopt(fd.get(), SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof(tv));
  struct {
    nlmsghdr header;
    rtmsg route;
    char attributes[RTA_SPACE(sizeof(in_addr))];
  } request{};
  request.header.nlmsg_len = NLMSG_LENGTH(sizeof(rtmsg));
  request.header.nlmsg_type = RTM_GETROUTE;
  request.header.nlmsg_flags = NLM_F_REQUEST;
  request.header.nlmsg_seq = 1;
  request.route.rtm_family = AF_INET;
  request.route.rtm_dst_len = 32;
  auto* attribute = reinterpret_cast<rtattr*>(reinterpret_cast<char*>(&request) +
                                              NLMSG_ALIGN(request.header.nlmsg_len));
  attribute->rta_type = RTA_DST;
  attribute->rta_len = RTA_LENGTH(sizeof(in_addr));
  std::memcpy(RTA_DATA(attribute), &dst, sizeof(in_addr));
  request.header.nlmsg_len = NLMSG_ALIGN(request.header.nlmsg_len) + RTA_LENGTH(sizeof(in_addr));
  if (::send(fd.get(), &request, request.header.nlmsg_len, 0) < 0) {
    return UnavailableError(fmt::format("netlink send: {}", std::strerror(errno)));
  }
  alignas(nlmsghdr) char reply[8192];
  const ssize_t n = ::recv(fd.get(), reply, sizeof(reply), 0);
  if (n < 0) return UnavailableError(fmt::format("netlink recv: {}", std::strerror(errno)));
  // Walked by hand: the NLMSG_OK/RTA_OK macros compare signed with unsigned.
  const size_t size = static_cast<size_t>(n);
  for (size_t at = 0; at + sizeof(nlmsghdr) <= size;) {
    const auto* h = reinterpret_cast<const nlmsghdr*>(reply + at);
    if (h->nlmsg_len < sizeof(nlmsghdr) || at + h->nlmsg_len > size) break;
    if (h->nlmsg_type == NLMSG_ERROR && h->nlmsg_len >= NLMSG_LENGTH(sizeof(nlmsgerr))) {
      const auto* e = reinterpret_cast<const nlmsgerr*>(NLMSG_DATA(h));
      if (e->error != 0) {
        return UnavailableError(fmt::format("no route to {}: {}", ipv4, std::strerror(-e->error)));
      }
    } else if (h->nlmsg_type == RTM_NEWROUTE && h->nlmsg_len >= NLMSG_LENGTH(sizeof(rtmsg))) {
      const char* attributes = reinterpret_cast<const char*>(NLMSG_DATA(h)) + NLMSG_ALIGN(sizeof(rtmsg));
      const size_t attributes_size = h->nlmsg_len - NLMSG_LENGTH(sizeof(rtmsg));
      for (size_t a = 0; a + sizeof(rtattr) <= attributes_size;) {
        const auto* attr = reinterpret_cast<const rtattr*>(attributes + a);
        if (attr->rta_len < sizeof(rtattr) || a + attr->rta_len > attributes_size) break;
        if (attr->rta_type == RTA_OIF && attr->rta_len >= RTA_LENGTH(sizeof(int))) {
          int index = 0;
          std::memcpy(&index, reinterpret_cast<const char*>(attr) + RTA_LENGTH(0), sizeof(index));
          char name[IF_NAMESIZE] = {};
          if (::if_indextoname(static_cast<unsigned>(index), name) == nullptr) {
            return UnavailableError(fmt::format("interface {}: {}", index, std::strerror(errno)));
          }
          return std::string(name);
        }
        a += RTA_ALIGN(attr->rta_len);
      }
    }
    at += NLMSG_ALIGN(h->nlmsg_len);
  }
  return UnavailableError(fmt::format("the kernel's route to {} names no interface", ipv4));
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
          fmt::format("no route to the multicast group {} ({}): on one host, sudo ip link set "
                      "lo multicast on && sudo ip route add 224.0.0.0/4 dev lo; across hosts, "
                      "add it on the rig's network interface (e.g. dev eth0)",
                      u->group, route.message())));
      return out;
    }
    // The receive socket joins the group on the interface its route names:
    // multicast from that interface's network reaches the rig, whatever
    // the ttl of what the rig itself sends.
    constexpr const char* kHostOnly =
        "sudo ip link set lo multicast on && sudo ip route add 224.0.0.0/4 dev lo (LCM's "
        "single-host setup)";
    Result<std::string> interface = RouteInterface(u->group);
    if (!interface.ok()) {
      out.push_back(LcmCheck(
          "route", Verdict::kWarn,
          fmt::format("cannot tell which interface receives {} ({}); for a rig that only this "
                      "host may command: {}",
                      u->group, interface.status().message(), kHostOnly)));
    } else if (*interface == "lo") {
      out.push_back(LcmCheck("route", Verdict::kPass,
                             fmt::format("{} is received on lo: only this host's processes can "
                                         "publish to the rig",
                                         u->group)));
    } else {
      out.push_back(LcmCheck(
          "route", Verdict::kWarn,
          fmt::format("{} is received on {}: any host on {}'s network can publish to the rig "
                      "(ttl limits only what this host sends); to keep the bus on this host: {}",
                      u->group, *interface, *interface, kHostOnly)));
    }
    if (u->ttl == 0) {
      out.push_back(LcmCheck("ttl", Verdict::kPass,
                             "ttl=0: what this host publishes stays on it (what it receives is the "
                             "route's matter, above)"));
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
