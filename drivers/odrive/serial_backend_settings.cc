#include "drivers/odrive/serial_backend_settings.h"

#include <algorithm>
#include <charconv>

#include <fmt/format.h>

namespace samara::drivers {
namespace {

// Keys of [devices.NAME] that drivers/runtime reads; backends ignore them.
constexpr std::string_view kRuntimeKeys[] = {"kind", "uri", "publish_rate_Hz", "sensor_timeout_s"};

void InsertQueryValue(toml::table& t, std::string_view key, std::string_view text) {
  int64_t i = 0;
  double d = 0.0;
  const char* end = text.data() + text.size();
  if (auto [p, ec] = std::from_chars(text.data(), end, i); ec == std::errc() && p == end) {
    t.insert_or_assign(key, i);
  } else if (auto [p2, ec2] = std::from_chars(text.data(), end, d); ec2 == std::errc() && p2 == end) {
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

SerialBackendSettings::SerialBackendSettings(std::string uri, std::string device_path,
                                             toml::table options, const toml::table& settings,
                                             std::string source, std::string prefix)
    : uri_(std::move(uri)),
      device_path_(std::move(device_path)),
      options_(std::move(options)),
      source_(std::move(source)),
      prefix_(std::move(prefix)),
      settings_(settings),
      uri_reader_(options_, uri_, prefix_),
      table_reader_(settings_, source_, prefix_) {}

SerialBackendSettings::SerialBackendSettings(SerialBackendSettings&& other) noexcept
    : SerialBackendSettings(std::move(other.uri_), std::move(other.device_path_),
                            std::move(other.options_), other.settings_, std::move(other.source_),
                            std::move(other.prefix_)) {}

Result<SerialBackendSettings> SerialBackendSettings::Parse(
    std::string_view uri, std::string_view scheme, const toml::table& settings,
    std::initializer_list<std::string_view> keys) {
  const std::string backend(scheme.substr(0, scheme.find(':')));
  const std::string known = fmt::format("{}", fmt::join(keys, ", "));
  auto is_key = [&](std::string_view k) { return std::find(keys.begin(), keys.end(), k) != keys.end(); };
  auto is_runtime_key = [&](std::string_view k) {
    return std::find(std::begin(kRuntimeKeys), std::end(kRuntimeKeys), k) != std::end(kRuntimeKeys);
  };
  if (!uri.starts_with(scheme)) {
    return InvalidArgumentError(fmt::format("{}: URI '{}' does not start with {}", backend, uri, scheme));
  }
  std::string_view path = uri.substr(scheme.size());
  std::string_view query;
  if (const std::size_t q = path.find('?'); q != std::string_view::npos) {
    query = path.substr(q + 1);
    path = path.substr(0, q);
  }
  if (path.size() < 2 || path.front() != '/') {
    return InvalidArgumentError(fmt::format(
        "{}: URI '{}' names no device path (expected {}/dev/ttyUSB0)", backend, uri, scheme));
  }
  const std::string source =
      settings.source().path ? *settings.source().path : std::string("settings");
  toml::table options;
  while (!query.empty()) {
    const std::size_t amp = query.find('&');
    const std::string_view pair = query.substr(0, amp);
    query = amp == std::string_view::npos ? std::string_view() : query.substr(amp + 1);
    const std::size_t eq = pair.find('=');
    if (eq == std::string_view::npos || eq == 0) {
      return InvalidArgumentError(
          fmt::format("{}: URI '{}': option '{}' is not key=value", backend, uri, pair));
    }
    const std::string_view key = pair.substr(0, eq);
    if (!is_key(key)) {
      return InvalidArgumentError(
          fmt::format("{}: URI '{}': unknown option '{}' (known: {})", backend, uri, key, known));
    }
    InsertQueryValue(options, key, pair.substr(eq + 1));
    if (const toml::node* existing = settings.get(key);
        existing != nullptr && !SameValue(*existing, *options.get(key))) {
      return InvalidArgumentError(fmt::format(
          "{}{}.{}: has another value than '{}' in the URI '{}'", sim::WhereIs(existing, source),
          backend, key, pair.substr(eq + 1), uri));
    }
  }
  for (const auto& [key, node] : settings) {
    if (!is_key(key.str()) && !is_runtime_key(key.str())) {
      return InvalidArgumentError(fmt::format("{}{}: unknown settings key '{}' (known: {})",
                                              sim::WhereIs(&node, source), backend, key.str(), known));
    }
  }
  return SerialBackendSettings(std::string(uri), std::string(path), std::move(options), settings,
                               source, backend);
}

}  // namespace samara::drivers
