#include "drivers/common/toml_settings.h"

#include <fmt/format.h>

#include <cmath>
#include <limits>

namespace samara::drivers {

std::string WhereIs(const toml::node* node, const std::string& source) {
  if (node == nullptr || !node->source().begin) return source + ": ";
  const auto& b = node->source().begin;
  return fmt::format("{}:{}:{}: ", source, b.line, b.column);
}

Status CheckKeys(const toml::table& table, const std::string& source, const std::string& prefix,
                 std::initializer_list<std::string_view> known) {
  for (const auto& [key, node] : table) {
    bool found = false;
    for (std::string_view k : known) found = found || key.str() == k;
    if (!found) {
      return InvalidArgumentError(WhereIs(&node, source) + prefix + "." + std::string(key.str()) +
                                  ": unknown key");
    }
  }
  return Status::Ok();
}

std::string SettingsReader::Where(std::string_view key) const {
  const toml::node* node = table_.get(key);
  std::string where = WhereIs(node != nullptr ? node : &table_, source_);
  return where + (prefix_.empty() ? std::string(key) : prefix_ + "." + std::string(key));
}

std::string SettingsReader::WhereTable() const {
  return WhereIs(&table_, source_) + "[" + prefix_ + "]";
}

static std::optional<double> AsNumber(const toml::node& node) {
  if (auto v = node.value_exact<double>()) return *v;
  if (auto v = node.value_exact<int64_t>()) return static_cast<double>(*v);
  return std::nullopt;
}

Result<std::optional<double>> SettingsReader::OptionalDouble(std::string_view key) const {
  const toml::node* node = table_.get(key);
  if (node == nullptr) return std::optional<double>();
  std::optional<double> v = AsNumber(*node);
  if (!v) return InvalidArgumentError(Where(key) + ": expected a number");
  if (!std::isfinite(*v)) return InvalidArgumentError(Where(key) + ": must be finite");
  return v;
}

Result<double> SettingsReader::Double(std::string_view key, double fallback) const {
  auto v = OptionalDouble(key);
  if (!v.ok()) return v.status();
  return v->value_or(fallback);
}

Result<double> SettingsReader::PositiveDouble(std::string_view key, double fallback,
                                              bool allow_zero) const {
  auto v = Double(key, fallback);
  if (!v.ok()) return v;
  if (*v < 0.0 || (!allow_zero && *v == 0.0)) {
    return OutOfRangeError(Where(key) +
                           fmt::format(": must be {} 0, got {}", allow_zero ? ">=" : ">", *v));
  }
  return v;
}

Result<int64_t> SettingsReader::Int(std::string_view key, int64_t fallback, int64_t min,
                                    int64_t max) const {
  const toml::node* node = table_.get(key);
  if (node == nullptr) return fallback;
  auto v = node->value_exact<int64_t>();
  if (!v) return InvalidArgumentError(Where(key) + ": expected an integer");
  if (*v < min || *v > max) {
    return OutOfRangeError(Where(key) + fmt::format(": must be in [{}, {}], got {}", min, max, *v));
  }
  return *v;
}

Result<bool> SettingsReader::Bool(std::string_view key, bool fallback) const {
  const toml::node* node = table_.get(key);
  if (node == nullptr) return fallback;
  auto v = node->value_exact<bool>();
  if (!v) return InvalidArgumentError(Where(key) + ": expected true or false");
  return *v;
}

Result<std::string> SettingsReader::String(std::string_view key, std::string fallback) const {
  const toml::node* node = table_.get(key);
  if (node == nullptr) return fallback;
  auto v = node->value_exact<std::string>();
  if (!v) return InvalidArgumentError(Where(key) + ": expected a string");
  return *v;
}

Result<std::vector<double>> SettingsReader::DoubleArray(std::string_view key) const {
  const toml::node* node = table_.get(key);
  if (node == nullptr)
    return NotFoundError(WhereTable() + ": missing key '" + std::string(key) + "'");
  const toml::array* arr = node->as_array();
  if (arr == nullptr) return InvalidArgumentError(Where(key) + ": expected an array of numbers");
  std::vector<double> out;
  for (size_t i = 0; i < arr->size(); ++i) {
    std::optional<double> v = AsNumber((*arr)[i]);
    if (!v || !std::isfinite(*v)) {
      return InvalidArgumentError(WhereIs(&(*arr)[i], source_) + prefix_ + "." + std::string(key) +
                                  fmt::format("[{}]: expected a finite number", i));
    }
    out.push_back(*v);
  }
  return out;
}

}  // namespace samara::drivers
