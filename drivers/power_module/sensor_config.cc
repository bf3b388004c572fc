#include "drivers/power_module/sensor_config.h"

#include <charconv>
#include <cmath>

#include <fmt/format.h>

namespace samara::sensors {

Result<DeviceUri> ParseDeviceUri(std::string_view uri) {
  const size_t sep = uri.find("://");
  if (sep == std::string_view::npos || sep == 0) {
    return InvalidArgumentError(fmt::format("device URI '{}' has no 'scheme://'", uri));
  }
  DeviceUri out;
  out.scheme = std::string(uri.substr(0, sep));
  std::string_view rest = uri.substr(sep + 3);
  const size_t q = rest.find('?');
  out.path = std::string(rest.substr(0, q));
  if (out.path.empty()) {
    return InvalidArgumentError(fmt::format("device URI '{}' has no path", uri));
  }
  if (q != std::string_view::npos) {
    std::string_view query = rest.substr(q + 1);
    while (!query.empty()) {
      const size_t amp = query.find('&');
      const std::string_view item = query.substr(0, amp);
      const size_t eq = item.find('=');
      if (eq == std::string_view::npos || eq == 0) {
        return InvalidArgumentError(
            fmt::format("device URI '{}': query item '{}' is not key=value", uri, item));
      }
      out.query[std::string(item.substr(0, eq))] = std::string(item.substr(eq + 1));
      if (amp == std::string_view::npos) break;
      query.remove_prefix(amp + 1);
    }
  }
  return out;
}

Result<int64_t> QueryInt(const DeviceUri& uri, std::string_view key, int64_t fallback) {
  auto it = uri.query.find(std::string(key));
  if (it == uri.query.end()) return fallback;
  int64_t value = 0;
  const std::string& text = it->second;
  auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size()) {
    return InvalidArgumentError(
        fmt::format("{}://{}: '{}={}' is not an integer", uri.scheme, uri.path, key, text));
  }
  return value;
}

Status CheckQueryKeys(const DeviceUri& uri, std::initializer_list<std::string_view> allowed) {
  for (const auto& [key, value] : uri.query) {
    bool ok = false;
    for (std::string_view a : allowed) ok = ok || key == a;
    if (!ok) {
      return InvalidArgumentError(
          fmt::format("{}://{}: unknown URI parameter '{}'", uri.scheme, uri.path, key));
    }
  }
  return Status::Ok();
}

Result<double> SettingsReader::Double(std::string_view key, double fallback) {
  used_.emplace(key);
  const toml::node* node = table_.get(key);
  if (node == nullptr) return fallback;
  std::optional<double> v = node->value<double>();
  if (!v || !std::isfinite(*v)) {
    return InvalidArgumentError(
        fmt::format("{}: setting '{}' must be a finite number", device_, key));
  }
  return *v;
}

Result<int64_t> SettingsReader::Int(std::string_view key, int64_t fallback) {
  used_.emplace(key);
  const toml::node* node = table_.get(key);
  if (node == nullptr) return fallback;
  if (!node->is_integer()) {
    return InvalidArgumentError(fmt::format("{}: setting '{}' must be an integer", device_, key));
  }
  return *node->value<int64_t>();
}

Result<bool> SettingsReader::Bool(std::string_view key, bool fallback) {
  used_.emplace(key);
  const toml::node* node = table_.get(key);
  if (node == nullptr) return fallback;
  if (!node->is_boolean()) {
    return InvalidArgumentError(
        fmt::format("{}: setting '{}' must be true or false", device_, key));
  }
  return *node->value<bool>();
}

Result<std::string> SettingsReader::String(std::string_view key, std::string fallback) {
  used_.emplace(key);
  const toml::node* node = table_.get(key);
  if (node == nullptr) return fallback;
  if (!node->is_string()) {
    return InvalidArgumentError(fmt::format("{}: setting '{}' must be a string", device_, key));
  }
  return *node->value<std::string>();
}

Status SettingsReader::Finish() const {
  // The rig file may keep the device's identity next to its settings.
  static constexpr std::string_view kReserved[] = {"uri", "name", "kind"};
  for (const auto& [key, node] : table_) {
    bool reserved = false;
    for (std::string_view r : kReserved) reserved = reserved || key.str() == r;
    if (!reserved && used_.find(key.str()) == used_.end()) {
      return InvalidArgumentError(fmt::format("{}: unknown setting '{}'", device_, key.str()));
    }
  }
  return Status::Ok();
}

}  // namespace samara::sensors
