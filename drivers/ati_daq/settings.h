// Strict readers for an ATI device's settings table from the rig file: a
// misspelt key is an error, not a silently ignored option.
#pragma once

#include <initializer_list>
#include <string>
#include <string_view>

#include <toml++/toml.h>

#include "lib/common/status.h"

namespace samara::drivers::ati {

/// kInvalidArgument naming the first key of `table` not in `known`.
Status CheckKnownKeys(const toml::table& table, std::initializer_list<std::string_view> known,
                      std::string_view where);
/// A finite number (integer or float) or `fallback` when absent.
Result<double> GetNumber(const toml::table& table, std::string_view key, double fallback,
                         std::string_view where);
/// A string or `fallback` when absent.
Result<std::string> GetString(const toml::table& table, std::string_view key,
                              std::string_view fallback, std::string_view where);
/// "where:line:col" of a node when toml++ knows it, else "where".
std::string NodeWhere(const toml::node& node, std::string_view where);

}  // namespace samara::drivers::ati
