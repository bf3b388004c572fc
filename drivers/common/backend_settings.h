// A real backend's settings: its URI's query options and its rig-file
// [devices.NAME] table, read key by key from whichever gives the key. Every
// instrument backend parses its URI and settings through this one class.
#pragma once

#include <toml++/toml.h>

#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "drivers/common/device_uri.h"
#include "drivers/common/toml_settings.h"
#include "lib/common/status.h"

namespace samara::drivers {

/// Keys of [devices.NAME] that drivers/runtime reads; backends accept and
/// ignore them.
inline constexpr std::string_view kRuntimeDeviceKeys[] = {"kind", "uri", "publish_rate_Hz",
                                                          "sensor_timeout_s"};

class BackendSettings {
 public:
  /// Parses `uri` (ParseDeviceUri). Every key, in the query or the table,
  /// must be in `keys` or be one of kRuntimeDeviceKeys; a key in both must
  /// have the same value. Query values become TOML integers, floats,
  /// booleans or strings as they read. Messages name the backend (the URI's
  /// scheme) and, for table keys, file:line:column.
  static Result<BackendSettings> Parse(std::string_view uri, const toml::table& settings,
                                       std::initializer_list<std::string_view> keys);

  const DeviceUri& uri() const { return uri_; }
  const std::string& scheme() const { return uri_.scheme; }
  const std::string& path() const { return uri_.path; }
  /// uri().path when it is an absolute device path, else kInvalidArgument.
  Result<std::string> DevicePath(std::string_view example = "/dev/ttyUSB0") const;
  /// kInvalidArgument unless the scheme is one of `schemes`.
  Status ExpectScheme(std::initializer_list<std::string_view> schemes) const;

  // SettingsReader's typed reads, from the URI when it gives the key, else
  // from the table; messages name the URI or the rig file position.
  Result<double> Double(std::string_view key, double fallback) const {
    return Reader(key).Double(key, fallback);
  }
  Result<std::optional<double>> OptionalDouble(std::string_view key) const {
    return Reader(key).OptionalDouble(key);
  }
  Result<double> PositiveDouble(std::string_view key, double fallback,
                                bool allow_zero = false) const {
    return Reader(key).PositiveDouble(key, fallback, allow_zero);
  }
  Result<int64_t> Int(std::string_view key, int64_t fallback, int64_t min, int64_t max) const {
    return Reader(key).Int(key, fallback, min, max);
  }
  Result<bool> Bool(std::string_view key, bool fallback) const {
    return Reader(key).Bool(key, fallback);
  }
  Result<std::string> String(std::string_view key, std::string fallback) const {
    return Reader(key).String(key, std::move(fallback));
  }
  Result<std::vector<double>> DoubleArray(std::string_view key) const {
    return Reader(key).DoubleArray(key);
  }
  bool Has(std::string_view key) const { return options_.contains(key) || settings_.contains(key); }
  /// A table-valued setting (only the rig file can give one), nullptr when absent.
  const toml::table* Table(std::string_view key) const;
  std::string Where(std::string_view key) const { return Reader(key).Where(key); }
  /// The name messages use for this backend: "odrive", "powermod+udp", …
  const std::string& backend() const { return prefix_; }
  const std::string& source() const { return source_; }

  BackendSettings(BackendSettings&& other) noexcept;
  BackendSettings(const BackendSettings&) = delete;
  BackendSettings& operator=(const BackendSettings&) = delete;

 private:
  BackendSettings(DeviceUri uri, toml::table options, const toml::table& settings,
                  std::string source, std::string prefix);

  const SettingsReader& Reader(std::string_view key) const {
    return options_.contains(key) ? uri_reader_ : table_reader_;
  }

  DeviceUri uri_;
  toml::table options_;
  std::string source_;
  std::string prefix_;
  const toml::table& settings_;
  SettingsReader uri_reader_;
  SettingsReader table_reader_;
};

}  // namespace samara::drivers
