// The name of a run's log as campaign.json lists it. campaign.json is read
// back (by `samara run --resume` and by replay) from a folder that may have
// come from anyone, so a name that reaches outside the folder is refused
// before any file is opened, removed or replaced by it.
#pragma once

#include <string_view>

#include "lib/common/status.h"

namespace samara::campaign {

/// OK for a plain file name inside the campaign folder: not empty, not "."
/// or "..", no '/', no NUL, at most 255 bytes. kInvalidArgument otherwise,
/// the message quoting the name and saying what a name must be.
Status CheckCampaignLogName(std::string_view name);

}  // namespace samara::campaign
