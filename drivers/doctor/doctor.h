// `samara doctor RIG.toml`: checks a rig without moving anything, in the
// spirit of `ros2 doctor`. For every device of the rig file: its node
// exists and this account can read and write it (else the fix: the dialout
// group or the udev rule in datasets/udev/), the Net F/T answers on its
// address and which configuration is active, the supply and the ODrive
// identify themselves (*IDN?, firmware version), the .cal file reads; then
// the LCM URL (multicast route, TTL, a loopback self-test) and the host
// clock (synchronized, where logs of several hosts will be merged). One
// PASS, WARN or FAIL per item.
//
// Nothing here commands an actuator: the supply is only asked (*IDN?,
// STATUS?, VSET?, ISET?), the ODrive only read (`r`), the Net F/T's web
// page fetched (no RDT start, which would take the stream from its client).
#pragma once

#include <chrono>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "drivers/io/device_node.h"
#include "drivers/runtime/rig_file.h"
#include "lib/common/status.h"

namespace samara::doctor {

enum class Verdict { kPass, kWarn, kFail };
const char* VerdictName(Verdict v);  // "PASS", "WARN", "FAIL"

struct Check {
  std::string device;  ///< the rig file's device name, or "lcm", "clock"
  std::string check;   ///< "node", "identify", "address", "configuration", …
  Verdict status = Verdict::kPass;
  std::string message;  ///< with the fix where there is one
  /// A FAIL of a file or setting of the rig (a .cal that cannot be read),
  /// not of a device: `samara doctor` exits 1 when every FAIL is one.
  bool bad_input = false;
};

/// The kernel's view of the clock discipline (adjtimex(2)), which chrony,
/// ntpd and ptp4l + phc2sys all drive.
struct ClockState {
  bool synchronized = false;
  double offset_s = 0.0;     ///< the last offset the discipline saw
  double est_error_s = 0.0;  ///< estimated error
  double max_error_s = 0.0;
};
Result<ClockState> ReadClockState();
/// PASS when synchronized; when not, WARN if logs of several hosts will be
/// merged (`multi_host`), else PASS noting it does not matter on one host.
Check ClassifyClock(const Result<ClockState>& clock, bool multi_host);

struct LcmUrl {
  std::string scheme;  ///< "udpm", "memq", "file", …
  std::string group;   ///< udpm: the multicast group
  uint16_t port = 0;
  int ttl = 0;  ///< udpm: 0 = this host only (LCM's default)
};
Result<LcmUrl> ParseLcmUrl(const std::string& url);

struct DoctorOptions {
  std::string lcm_url;  ///< the URL `samara drive` would publish on
  /// Whose access to check; nullopt: this process's.
  std::optional<io::Credentials> as_user;
  std::chrono::milliseconds timeout{1000};  ///< per network request
  /// The clock source; the default reads the kernel's (tests substitute).
  std::function<Result<ClockState>()> read_clock = ReadClockState;
};

/// The checks of every device, then of the LCM URL and the clock, in order.
std::vector<Check> RunDoctor(const runtime::RigFile& rig, const DoctorOptions& options);
/// The LCM checks alone: route, TTL, self-test.
/// The interface the kernel routes an IPv4 address to ("lo", "eth0"), as
/// `ip route get ADDRESS` shows it. For a multicast group this is where a
/// socket that joins it without naming an interface (as LCM's does) is
/// joined, so what arrives there is what the socket receives.
Result<std::string> RouteInterface(const std::string& ipv4);

std::vector<Check> CheckLcm(const std::string& url, std::chrono::milliseconds timeout);

}  // namespace samara::doctor
