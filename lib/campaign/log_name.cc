#include "lib/campaign/log_name.h"

#include <fmt/format.h>

namespace samara::campaign {

Status CheckCampaignLogName(std::string_view name) {
  const bool plain = !name.empty() && name != "." && name != ".." && name.size() <= 255 &&
                     name.find('/') == std::string_view::npos &&
                     name.find('\0') == std::string_view::npos;
  if (plain) return Status::Ok();
  std::string shown;
  for (char c : name.substr(0, 80)) shown += c == '\0' ? std::string("\\0") : std::string(1, c);
  if (name.size() > 80) shown += "...";
  return InvalidArgumentError(
      fmt::format("log \"{}\" is not a plain file name inside the campaign folder (no '/', no "
                  "'..', not absolute, at most 255 bytes)",
                  shown));
}

}  // namespace samara::campaign
