// `scheme:///dev/ttyX?key=value&...` URIs of the serial backends (odrive://,
// gpd3303://) and their settings tables. Shared by drivers/odrive and
// drivers/gpd3303; it would sit well in drivers/io/serial.
#pragma once

#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <toml++/toml.h>

#include "drivers/sim/toml_settings.h"
#include "lib/common/status.h"

namespace samara::drivers {

/// The backend's settings: URI query options and the rig file's
/// [devices.NAME] table, read key by key from whichever gives the key.
class SerialBackendSettings {
 public:
  /// Parses `uri` (must start with `scheme`, e.g. "odrive://", and name an
  /// absolute device path). Every key, in the query or the table, must be in
  /// `keys` or be one of the runtime's (kind, uri, publish_rate_Hz,
  /// sensor_timeout_s); a key in both must have the same value. Query values
  /// become TOML integers, floats, booleans or strings as they read.
  static Result<SerialBackendSettings> Parse(std::string_view uri, std::string_view scheme,
                                             const toml::table& settings,
                                             std::initializer_list<std::string_view> keys);

  const std::string& device_path() const { return device_path_; }

  // sim::SettingsReader's typed reads, from the URI when it gives the key,
  // else from the table; messages name the URI or the rig file position.
  Result<double> Double(std::string_view key, double fallback) const {
    return Reader(key).Double(key, fallback);
  }
  Result<std::optional<double>> OptionalDouble(std::string_view key) const {
    return Reader(key).OptionalDouble(key);
  }
  Result<double> PositiveDouble(std::string_view key, double fallback, bool allow_zero = false) const {
    return Reader(key).PositiveDouble(key, fallback, allow_zero);
  }
  Result<int64_t> Int(std::string_view key, int64_t fallback, int64_t min, int64_t max) const {
    return Reader(key).Int(key, fallback, min, max);
  }
  Result<bool> Bool(std::string_view key, bool fallback) const { return Reader(key).Bool(key, fallback); }
  Result<std::string> String(std::string_view key, std::string fallback) const {
    return Reader(key).String(key, std::move(fallback));
  }
  std::string Where(std::string_view key) const { return Reader(key).Where(key); }

  SerialBackendSettings(SerialBackendSettings&& other) noexcept;
  SerialBackendSettings(const SerialBackendSettings&) = delete;
  SerialBackendSettings& operator=(const SerialBackendSettings&) = delete;

 private:
  SerialBackendSettings(std::string uri, std::string device_path, toml::table options,
                        const toml::table& settings, std::string source, std::string prefix);

  const sim::SettingsReader& Reader(std::string_view key) const {
    return options_.contains(key) ? uri_reader_ : table_reader_;
  }

  std::string uri_;
  std::string device_path_;
  toml::table options_;
  std::string source_;
  std::string prefix_;
  const toml::table& settings_;
  sim::SettingsReader uri_reader_;
  sim::SettingsReader table_reader_;
};

}  // namespace samara::drivers
