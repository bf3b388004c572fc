// `samara run --until-se TARGETS`: after every complete run the campaign
// recorded so far is identified again (lib/replay's UntilSe: that run's log
// reduced once, every fit made again), one console line shows each
// targeted SE against its target, and once every target is reached the
// runner's stop hook ends the campaign between runs ("complete", the later
// runs not started). campaign.json carries "until_se" (see
// datasets/plans/README.md). drivers/ know nothing of the solvers: this is
// where the runner's generic hooks meet lib/replay.
#pragma once

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "drivers/runtime/campaign_runner.h"
#include "lib/campaign/plan.h"
#include "lib/replay/se_targets.h"

namespace samara::cli {

class CampaignUntilSe {
 public:
  // The targets of --until-se, checked against the plan's run kinds: a
  // CommandError (kExitUsage) for any problem, before anything moves.
  static std::vector<replay::SeTarget> ParseOrThrow(const std::string& arg,
                                                    const campaign::Plan& plan);

  // Hooks itself into `runner` (its on_run_complete, stop_after_run and
  // extra_json); with --resume the runs already complete are identified
  // first. Progress lines go to `console`.
  CampaignUntilSe(std::vector<replay::SeTarget> targets, const std::string& out_dir,
                  runtime::CampaignRunner* runner, std::FILE* console);
  CampaignUntilSe(const CampaignUntilSe&) = delete;
  CampaignUntilSe& operator=(const CampaignUntilSe&) = delete;

  // After a campaign that ended "complete": the message for one that ran
  // out of runs before every target was reached, on `console`. Returns the
  // exit code: 0, or kExitNotIdentified when some targeted parameter was
  // never identified.
  int ReportEnd(const runtime::CampaignSummary& summary) const;

 private:
  replay::UntilSe until_se_;
  runtime::CampaignRunner* runner_;
  std::FILE* console_;
  std::string out_dir_;

  void Add(const runtime::RunRecord& record);
};

}  // namespace samara::cli
