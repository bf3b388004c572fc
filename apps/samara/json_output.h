// JSON files of the CLI: writes through the command's declared outputs, and reads of the files
// other commands wrote (motor.json, prop.json) with errors that name the file and the key.
#pragma once

#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "lib/common/status.h"

namespace samara::cli {

/// `value` pretty-printed with a final newline, as every --json file is.
std::string JsonText(const nlohmann::json& value);

/// Writes JsonText(value) to `path`, an output the running command
/// declared (see command_io.h: never over an input, an existing file only
/// with --force and by an atomic rename).
Status WriteJsonFile(const std::string& path, const nlohmann::json& value);

/// Parses `text`; `source` names it in errors ("motor.json: not valid JSON:
/// line 3, column 1: ..."). The top level must be an object.
Result<nlohmann::json> ParseJsonObject(std::string_view text, const std::string& source);

/// Reads and parses `path` with ParseJsonObject.
Result<nlohmann::json> ReadJsonObject(const std::string& path);

enum class NumberCheck { kFinite, kPositive, kNonNegative };

/// The number under `key` of `object`: NOT_FOUND when absent ("motor.json:
/// missing key 'R_m'" plus `hint`), INVALID_ARGUMENT when not a finite
/// number, OUT_OF_RANGE when `check` fails.
Result<double> RequireNumber(const nlohmann::json& object, const std::string& key,
                             const std::string& source, NumberCheck check,
                             std::string_view hint = {});

}  // namespace samara::cli
