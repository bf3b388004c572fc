#include "drivers/common/device_uri.h"

#include <fmt/format.h>

namespace samara::drivers {

const std::string* DeviceUri::Query(std::string_view key) const {
  for (const auto& [k, v] : query) {
    if (k == key) return &v;
  }
  return nullptr;
}

Status DeviceUri::RequireDevicePath(std::string_view example) const {
  if (path.size() < 2 || path.front() != '/') {
    return InvalidArgumentError(fmt::format("{}: URI '{}' names no device path (expected {}://{})",
                                            scheme, text, scheme, example));
  }
  return Status::Ok();
}

Result<DeviceUri> ParseDeviceUri(std::string_view uri) {
  const size_t sep = uri.find("://");
  if (sep == std::string_view::npos || sep == 0) {
    return InvalidArgumentError(fmt::format("device URI '{}' has no 'scheme://'", uri));
  }
  DeviceUri out;
  out.text = std::string(uri);
  out.scheme = std::string(uri.substr(0, sep));
  std::string_view rest = uri.substr(sep + 3);
  const size_t q = rest.find('?');
  out.path = std::string(rest.substr(0, q));
  if (q == std::string_view::npos) return out;
  std::string_view query = rest.substr(q + 1);
  while (!query.empty()) {
    const size_t amp = query.find('&');
    const std::string_view item = query.substr(0, amp);
    const size_t eq = item.find('=');
    if (eq == std::string_view::npos || eq == 0) {
      return InvalidArgumentError(
          fmt::format("{}: URI '{}': option '{}' is not key=value", out.scheme, uri, item));
    }
    const std::string key(item.substr(0, eq));
    if (out.Query(key) != nullptr) {
      return InvalidArgumentError(
          fmt::format("{}: URI '{}': option '{}' is given twice", out.scheme, uri, key));
    }
    out.query.emplace_back(key, std::string(item.substr(eq + 1)));
    if (amp == std::string_view::npos) break;
    query.remove_prefix(amp + 1);
  }
  return out;
}

}  // namespace samara::drivers
