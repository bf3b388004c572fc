// Device URIs ("scheme://path?key=value&…") and typed, typo-checked access
// to a device's TOML settings table, shared by the power-module and
// tachometer backends.
#pragma once

#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <string_view>

#include <toml++/toml.h>

#include "lib/common/status.h"

namespace samara::sensors {

struct DeviceUri {
  std::string scheme;  ///< "powermod", "powermod+udp", "ut372", …
  std::string path;    ///< "/dev/ttyACM1", or "127.0.0.1:9000" after "//"
  std::map<std::string, std::string> query;
};

/// Splits "scheme://path?k=v&k2=v2". kInvalidArgument without "://", with an
/// empty path, or with a query item lacking '='.
Result<DeviceUri> ParseDeviceUri(std::string_view uri);

/// Reads settings with defaults and type checks; Finish() rejects keys no
/// one asked for, so a misspelt setting is an error instead of a silent
/// default (keys "uri", "name" and "kind" are left to the rig file). Every
/// error names `device` and the key.
class SettingsReader {
 public:
  SettingsReader(const toml::table& table, std::string device)
      : table_(table), device_(std::move(device)) {}
  Result<double> Double(std::string_view key, double fallback);
  Result<int64_t> Int(std::string_view key, int64_t fallback);
  Result<bool> Bool(std::string_view key, bool fallback);
  Result<std::string> String(std::string_view key, std::string fallback);
  Status Finish() const;

 private:
  const toml::table& table_;
  std::string device_;
  std::set<std::string, std::less<>> used_;
};

/// Integer query parameter of a URI, with a default.
Result<int64_t> QueryInt(const DeviceUri& uri, std::string_view key, int64_t fallback);
/// Rejects query keys other than `allowed`.
Status CheckQueryKeys(const DeviceUri& uri, std::initializer_list<std::string_view> allowed);

}  // namespace samara::sensors
