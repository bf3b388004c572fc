// Typed reads of settings tables (rig files) with errors that name the key
// and its source position, and the check that a table holds no key nobody
// reads: the one home of the rig-file key check, shared by every backend
// (drivers/<instrument>, drivers/sim) and drivers/runtime.
#pragma once

#include <toml++/toml.h>

#include <cstdint>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "lib/common/status.h"

namespace samara::drivers {

// "file:line:col: " for a node, "file: " when it has no position.
std::string WhereIs(const toml::node* node, const std::string& source);

// kInvalidArgument naming the first key of `table` not in `known`: a typo in
// a rig file must not silently leave a default in force.
Status CheckKeys(const toml::table& table, const std::string& source, const std::string& prefix,
                 std::initializer_list<std::string_view> known);

class SettingsReader {
 public:
  // `prefix` names the table in messages, e.g. "devices.load_cell".
  SettingsReader(const toml::table& table, std::string source, std::string prefix)
      : table_(table), source_(std::move(source)), prefix_(std::move(prefix)) {}

  // Each returns the default when the key is absent and an error naming the
  // key when it is present with the wrong type or value.
  Result<double> Double(std::string_view key, double fallback) const;
  Result<std::optional<double>> OptionalDouble(std::string_view key) const;
  // > 0 (or ≥ 0 when allow_zero).
  Result<double> PositiveDouble(std::string_view key, double fallback,
                                bool allow_zero = false) const;
  Result<int64_t> Int(std::string_view key, int64_t fallback, int64_t min, int64_t max) const;
  Result<bool> Bool(std::string_view key, bool fallback) const;
  Result<std::string> String(std::string_view key, std::string fallback) const;
  Result<std::vector<double>> DoubleArray(std::string_view key) const;

  bool Has(std::string_view key) const { return table_.contains(key); }
  const toml::table& table() const { return table_; }
  const std::string& source() const { return source_; }
  // "file:line:col: prefix.key" for messages about a key.
  std::string Where(std::string_view key) const;
  std::string WhereTable() const;

 private:
  const toml::table& table_;
  std::string source_;
  std::string prefix_;
};

}  // namespace samara::drivers

// drivers/sim and drivers/runtime grew up with these names in samara::sim.
namespace samara::sim {
using drivers::CheckKeys;
using drivers::SettingsReader;
using drivers::WhereIs;
}  // namespace samara::sim

// Assigns the value of a Result expression to lhs or returns its Status.
#define SAMARA_ASSIGN_OR_RETURN(lhs, expr)                    \
  do {                                                        \
    auto samara_result_ = (expr);                             \
    if (!samara_result_.ok()) return samara_result_.status(); \
    lhs = std::move(*samara_result_);                         \
  } while (0)
