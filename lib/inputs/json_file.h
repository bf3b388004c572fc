// The JSON files the commands read back (motor.json, prop.json, wing.json,
// what `samara sysid ... --json` wrote): parsed to an object, numbers read
// by key, errors naming the file and the key.
#pragma once

#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "lib/common/status.h"
#include "lib/inputs/ranges.h"

namespace samara::inputs {

/// Parses `text`; `source` names it in errors ("motor.json: not valid JSON:
/// parse error at line 3, column 1: ..."). The top level must be an object
/// ("expected a JSON object {...}, found array").
Result<nlohmann::json> ParseJsonObject(std::string_view text, const std::string& source);

/// Reads `path` (NOT_FOUND "PATH: no such file") and parses it with
/// ParseJsonObject.
Result<nlohmann::json> ReadJsonObject(const std::string& path);

enum class NumberCheck { kFinite, kPositive, kNonNegative };

/// The number under `key` of `object`: NOT_FOUND when absent ("motor.json:
/// missing key 'R_m'" plus `hint`), INVALID_ARGUMENT when not a finite
/// number, OUT_OF_RANGE when `check` fails.
Result<double> RequireNumber(const nlohmann::json& object, const std::string& key,
                             const std::string& source, NumberCheck check,
                             std::string_view hint = {});

/// RequireNumber, and OUT_OF_RANGE ("motor.json: key 'k_m': 1e+308 V·s/rad
/// is outside the plausible range 0 to 10 V·s/rad") outside `range`.
Result<double> RequirePlausibleNumber(const nlohmann::json& object, const std::string& key,
                                      const std::string& source, NumberCheck check,
                                      const PlausibleRange& range, std::string_view hint = {});

}  // namespace samara::inputs
