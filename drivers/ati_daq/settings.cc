#include "drivers/ati_daq/settings.h"

#include <cmath>

#include <fmt/format.h>

namespace samara::drivers::ati {

std::string NodeWhere(const toml::node& node, std::string_view where) {
  const auto& src = node.source();
  if (src.begin.line == 0) return std::string(where);
  return fmt::format("{} (line {}, column {})", where, src.begin.line, src.begin.column);
}

Status CheckKnownKeys(const toml::table& table, std::initializer_list<std::string_view> known,
                      std::string_view where) {
  for (const auto& [key, node] : table) {
    bool ok = false;
    for (auto k : known) ok = ok || key.str() == k;
    if (!ok) {
      std::string list;
      for (auto k : known) list += (list.empty() ? "" : ", ") + std::string(k);
      return InvalidArgumentError(fmt::format("{}: unknown setting '{}' (known: {})",
                                              NodeWhere(node, where), key.str(), list));
    }
  }
  return Status::Ok();
}

Result<double> GetNumber(const toml::table& table, std::string_view key, double fallback,
                         std::string_view where) {
  const toml::node* node = table.get(key);
  if (node == nullptr) return fallback;
  double v;
  if (auto i = node->value_exact<int64_t>()) {
    v = static_cast<double>(*i);
  } else if (auto d = node->value_exact<double>()) {
    v = *d;
  } else {
    return InvalidArgumentError(fmt::format("{}: '{}' must be a number", NodeWhere(*node, where), key));
  }
  if (!std::isfinite(v)) {
    return InvalidArgumentError(fmt::format("{}: '{}' is not finite", NodeWhere(*node, where), key));
  }
  return v;
}

Result<std::string> GetString(const toml::table& table, std::string_view key,
                              std::string_view fallback, std::string_view where) {
  const toml::node* node = table.get(key);
  if (node == nullptr) return std::string(fallback);
  auto s = node->value_exact<std::string>();
  if (!s) {
    return InvalidArgumentError(fmt::format("{}: '{}' must be a string", NodeWhere(*node, where), key));
  }
  return *s;
}

}  // namespace samara::drivers::ati
