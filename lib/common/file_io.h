// Whole-file reads and atomic whole-file writes with errors that name the
// file, for the CLI's inputs and outputs.
#pragma once

#include <string>
#include <string_view>

#include "lib/common/status.h"

namespace samara {

/// The bytes of `path`. NOT_FOUND when it does not exist, INVALID_ARGUMENT
/// when it is a directory or cannot be read; the message names the path and
/// the system's reason. Files larger than `max_bytes` are refused
/// (OUT_OF_RANGE) so a wrong argument cannot exhaust memory.
Result<std::string> ReadFileToString(const std::string& path,
                                     std::size_t max_bytes = std::size_t{1} << 30);

/// Writes `contents` to a temporary file next to `path`, flushes it and
/// renames it over `path`, so a reader sees the old file or the complete
/// new one and a failure never leaves a half-written file behind.
Status WriteFileAtomically(const std::string& path, std::string_view contents);

}  // namespace samara
