#include "lib/inputs/json_file.h"

#include <cmath>

#include <fmt/format.h>

#include "lib/common/file_io.h"

namespace samara::inputs {

Result<nlohmann::json> ParseJsonObject(std::string_view text, const std::string& source) {
  nlohmann::json value;
  try {
    value = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    // what() is "[json.exception.parse_error.101] parse error at line 1, ..."
    // (or out_of_range.406 for a number that overflows a double).
    std::string reason = e.what();
    const auto bracket = reason.find("] ");
    if (bracket != std::string::npos) reason = reason.substr(bracket + 2);
    return InvalidArgumentError(fmt::format("{}: not valid JSON: {}", source, reason));
  }
  if (!value.is_object()) {
    return InvalidArgumentError(
        fmt::format("{}: expected a JSON object {{...}}, found {}", source, value.type_name()));
  }
  return value;
}

Result<nlohmann::json> ReadJsonObject(const std::string& path) {
  Result<std::string> text = ReadFileToString(path);
  if (!text.ok()) return text.status();
  return ParseJsonObject(*text, path);
}

Result<double> RequireNumber(const nlohmann::json& object, const std::string& key,
                             const std::string& source, NumberCheck check, std::string_view hint) {
  const auto it = object.find(key);
  if (it == object.end()) {
    return NotFoundError(
        fmt::format("{}: missing key '{}'{}{}", source, key, hint.empty() ? "" : " ", hint));
  }
  if (!it->is_number()) {
    return InvalidArgumentError(
        fmt::format("{}: key '{}' must be a number, found {}", source, key, it->type_name()));
  }
  const double value = it->get<double>();
  if (!std::isfinite(value)) {
    return InvalidArgumentError(fmt::format("{}: key '{}' is not finite", source, key));
  }
  if (check == NumberCheck::kPositive && !(value > 0.0)) {
    return OutOfRangeError(
        fmt::format("{}: key '{}' must be positive, found {}", source, key, value));
  }
  if (check == NumberCheck::kNonNegative && value < 0.0) {
    return OutOfRangeError(
        fmt::format("{}: key '{}' must not be negative, found {}", source, key, value));
  }
  return value;
}

Result<double> RequirePlausibleNumber(const nlohmann::json& object, const std::string& key,
                                      const std::string& source, NumberCheck check,
                                      const PlausibleRange& range, std::string_view hint) {
  Result<double> value = RequireNumber(object, key, source, check, hint);
  if (!value.ok()) return value;
  if (*value < range.min || *value > range.max) {
    return OutOfRangeError(
        fmt::format("{}: key '{}': {}", source, key, OutsideRangeText(*value, range)));
  }
  return value;
}

}  // namespace samara::inputs
