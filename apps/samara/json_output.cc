#include "apps/samara/json_output.h"

#include "apps/samara/command_io.h"

namespace samara::cli {

std::string JsonText(const nlohmann::json& value) {
  // Non-finite doubles would be written as null and read back as a missing
  // number; the commands never put one in, and this keeps it that way.
  std::string text = value.dump(2, ' ', false, nlohmann::json::error_handler_t::replace);
  text += '\n';
  return text;
}

Status WriteJsonFile(const std::string& path, const nlohmann::json& value) {
  return WriteOutput(path, JsonText(value));
}

}  // namespace samara::cli
