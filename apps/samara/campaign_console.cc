#include "apps/samara/campaign_console.h"

#include <fmt/format.h>
#include <unistd.h>

#include <cstdio>
#include <vector>

#include "apps/samara/commands.h"
#include "apps/samara/exit_codes.h"
#include "apps/samara/stop_signals.h"
#include "drivers/runtime/campaign_console.h"

namespace samara::cli {

void RefusePromptsWithoutATerminal(const runtime::CampaignRunner& campaign, bool assume_yes) {
  const std::vector<runtime::CampaignRunner::Pending> pending = campaign.PendingRuns();
  int prompts = 0;
  for (const auto& p : pending) prompts += p.prompt.empty() ? 0 : 1;
  if (prompts == 0 || assume_yes || ::isatty(STDIN_FILENO)) return;
  for (const auto& p : pending) {
    if (!p.prompt.empty())
      std::fprintf(stderr, "  run %d %s: %s\n", p.run->index + 1, p.run->config.c_str(),
                   p.prompt.c_str());
  }
  throw CommandError{
      fmt::format("the plan asks the operator {} time{} (listed above) and stdin is not a "
                  "terminal; answer them with --yes (unattended or simulated runs); nothing was "
                  "moved",
                  prompts, prompts == 1 ? "" : "s"),
      kExitUsage};
}

void RunOnTheTerminal(runtime::CampaignRunner* campaign, bool assume_yes,
                      const ConsoleWrapper& wrap) {
  runtime::ConsoleOptions options;
  options.tty = ::isatty(STDERR_FILENO) != 0;
  options.assume_yes = assume_yes;
  runtime::TerminalConsole terminal(options);
  std::unique_ptr<runtime::CampaignConsole> front = wrap ? wrap(&terminal) : nullptr;
  const Status s = campaign->Run(front ? front.get() : &terminal, StopSignals::requested(),
                                 StopSignals::signal_number());
  if (!s.ok()) throw CommandError{s.message() + "; nothing was moved", kExitBadInput};
}

}  // namespace samara::cli
