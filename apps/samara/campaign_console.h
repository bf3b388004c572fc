// What `samara run` and `samara hil` share between building a campaign and
// reading its summary: the operator's prompts refused without a terminal
// (unless --yes) before anything moves, then the campaign run with the
// terminal's progress line and prompts, on the stop path of StopSignals.
#pragma once

#include <functional>
#include <memory>

#include "drivers/runtime/campaign_runner.h"

namespace samara::cli {

// Throws CommandError (exit 2), listing every prompt, when the campaign
// would ask the operator and stdin is no terminal and `assume_yes` is off.
void RefusePromptsWithoutATerminal(const runtime::CampaignRunner& campaign, bool assume_yes);

// Another console in front of the terminal's (e.g. the live dashboard's
// forwarding one), or none.
using ConsoleWrapper =
    std::function<std::unique_ptr<runtime::CampaignConsole>(runtime::CampaignConsole* terminal)>;

// Runs the campaign on the terminal console; throws CommandError (exit 1)
// when it could not start ("nothing was moved").
void RunOnTheTerminal(runtime::CampaignRunner* campaign, bool assume_yes,
                      const ConsoleWrapper& wrap = {});

}  // namespace samara::cli
