#include "drivers/common/backend_settings.h"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>

namespace samara::drivers {
namespace {

void InsertQueryValue(toml::table& t, std::string_view key, std::string_view text) {
  int64_t i = 0;
  double d = 0.0;
  const char* end = text.data() + text.size();
  if (auto [p, ec] = std::from_chars(text.data(), end, i);
      ec == std::errc() && p == end && !text.empty()) {
    t.insert_or_assign(key, i);
  } else if (auto [p2, ec2] = std::from_chars(text.data(), end, d);
             ec2 == std::errc() && p2 == end && !text.empty()) {
    t.insert_or_assign(key, d);
  } else if (text == "true" || text == "false") {
    t.insert_or_assign(key, text == "true");
  } else {
    t.insert_or_assign(key, std::string(text));
  }
}

bool SameValue(const toml::node& a, const toml::node& b) {
  if (a.is_number() && b.is_number()) return a.value<double>() == b.value<double>();
  if (a.type() != b.type()) return false;
  if (auto x = a.value_exact<bool>()) return x == b.value_exact<bool>();
  if (auto x = a.value_exact<std::string>()) return x == b.value_exact<std::string>();
  return false;
}

}  // namespace

BackendSettings::BackendSettings(DeviceUri uri, toml::table options, const toml::table& settings,
                                 std::string source, std::string prefix)
    : uri_(std::move(uri)),
      options_(std::move(options)),
      source_(std::move(source)),
      prefix_(std::move(prefix)),
      settings_(settings),
      uri_reader_(options_, uri_.text, prefix_),
      table_reader_(settings_, source_, prefix_) {}

BackendSettings::BackendSettings(BackendSettings&& other) noexcept
    : BackendSettings(std::move(other.uri_), std::move(other.options_), other.settings_,
                      std::move(other.source_), std::move(other.prefix_)) {}

Result<BackendSettings> BackendSettings::Parse(std::string_view uri, const toml::table& settings,
                                               std::initializer_list<std::string_view> keys) {
  Result<DeviceUri> parsed = ParseDeviceUri(uri);
  if (!parsed.ok()) return parsed.status();
  const std::string backend = parsed->scheme;
  const std::string known = fmt::format("{}", fmt::join(keys, ", "));
  auto is_key = [&](std::string_view k) {
    return std::find(keys.begin(), keys.end(), k) != keys.end();
  };
  auto is_runtime_key = [&](std::string_view k) {
    return std::find(std::begin(kRuntimeDeviceKeys), std::end(kRuntimeDeviceKeys), k) !=
           std::end(kRuntimeDeviceKeys);
  };
  const std::string source =
      settings.source().path ? *settings.source().path : std::string("settings");
  toml::table options;
  for (const auto& [key, value] : parsed->query) {
    if (!is_key(key)) {
      return InvalidArgumentError(
          fmt::format("{}: URI '{}': unknown option '{}' (known: {})", backend, uri, key, known));
    }
    InsertQueryValue(options, key, value);
    if (const toml::node* existing = settings.get(key);
        existing != nullptr && !SameValue(*existing, *options.get(key))) {
      return InvalidArgumentError(
          fmt::format("{}{}.{}: has another value than '{}' in the URI '{}'",
                      WhereIs(existing, source), backend, key, value, uri));
    }
  }
  for (const auto& [key, node] : settings) {
    if (!is_key(key.str()) && !is_runtime_key(key.str())) {
      return InvalidArgumentError(fmt::format("{}{}: unknown settings key '{}' (known: {})",
                                              WhereIs(&node, source), backend, key.str(), known));
    }
  }
  return BackendSettings(std::move(*parsed), std::move(options), settings, source, backend);
}

Result<std::string> BackendSettings::DevicePath(std::string_view example) const {
  SAMARA_RETURN_IF_ERROR(uri_.RequireDevicePath(example));
  return uri_.path;
}

Status BackendSettings::ExpectScheme(std::initializer_list<std::string_view> schemes) const {
  for (std::string_view s : schemes) {
    if (uri_.scheme == s) return Status::Ok();
  }
  return InvalidArgumentError(
      fmt::format("'{}': scheme is not {}://", uri_.text, fmt::join(schemes, ":// or ")));
}

const toml::table* BackendSettings::Table(std::string_view key) const {
  const toml::node* node = settings_.get(key);
  return node != nullptr ? node->as_table() : nullptr;
}

}  // namespace samara::drivers
