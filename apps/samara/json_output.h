// JSON files of the CLI, written through the command's declared outputs
// (the reads of the files other commands wrote: lib/inputs/json_file.h).
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "lib/common/status.h"

namespace samara::cli {

/// `value` pretty-printed with a final newline, as every --json file is.
std::string JsonText(const nlohmann::json& value);

/// Writes JsonText(value) to `path`, an output the running command
/// declared (see command_io.h: never over an input, an existing file only
/// with --force and by an atomic rename).
Status WriteJsonFile(const std::string& path, const nlohmann::json& value);

}  // namespace samara::cli
