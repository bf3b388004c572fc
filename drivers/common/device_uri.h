// Device URIs of the rig file: "scheme://path?key=value&key2=value2". The
// one parser every backend uses (serial devices "odrive:///dev/ttyACM0",
// endpoints "netft://192.168.1.1", files "atidaq+file://run.csv").
#pragma once

#include <chrono>
#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "lib/common/status.h"

namespace samara::drivers {

struct DeviceUri {
  std::string text;    ///< as written
  std::string scheme;  ///< "odrive", "powermod+udp", …
  std::string path;    ///< after "://" up to '?': "/dev/ttyACM0", "127.0.0.1:9000", ""
  /// Query options in the order written; keys are unique.
  std::vector<std::pair<std::string, std::string>> query;

  /// The value of a query option, nullptr when absent.
  const std::string* Query(std::string_view key) const;
  /// kInvalidArgument unless `path` is an absolute file path, naming the
  /// expected form ("odrive:///dev/ttyUSB0").
  Status RequireDevicePath(std::string_view example = "/dev/ttyUSB0") const;
};

/// Splits "scheme://path?k=v&k2=v2". kInvalidArgument without "scheme://",
/// for a query item that is not key=value, or for a key given twice. The
/// path may be empty ("atidaq+sim://"); backends that need one say so.
Result<DeviceUri> ParseDeviceUri(std::string_view uri);

/// Seconds of a setting as the microseconds the I/O layer waits in.
inline std::chrono::microseconds Seconds(double s) {
  return std::chrono::microseconds(static_cast<int64_t>(std::llround(s * 1e6)));
}

}  // namespace samara::drivers
