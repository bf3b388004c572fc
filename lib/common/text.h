// Small text helpers for error messages.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace samara {

/// `bytes` in single quotes for an error message, printable ASCII kept and
/// everything else (control bytes, quotes, non-ASCII) as \xNN, cut after
/// `max_shown` bytes with "...": a garbage reply from a device cannot
/// corrupt the operator's terminal or flood it.
std::string QuoteForMessage(std::string_view bytes, std::size_t max_shown = 48);

/// "1 configuration", "29 configurations": a count and its noun, singular
/// for exactly one. `plural` defaults to `singular` + "s".
std::string Counted(unsigned long long n, std::string_view singular, std::string_view plural = {});

}  // namespace samara
