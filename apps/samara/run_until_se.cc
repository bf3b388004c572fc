#include "apps/samara/run_until_se.h"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <set>

#include "apps/samara/commands.h"
#include "apps/samara/exit_codes.h"

namespace samara::cli {

std::vector<replay::SeTarget> CampaignUntilSe::ParseOrThrow(const std::string& arg,
                                                            const campaign::Plan& plan) {
  Result<std::vector<replay::SeTarget>> targets = replay::ParseSeTargets(arg);
  if (!targets.ok()) {
    throw CommandError{"--until-se: " + targets.status().message() + "; nothing was moved",
                       kExitUsage};
  }
  std::set<std::string> kinds;
  for (const campaign::PlannedRun& r : plan.runs) kinds.insert(r.kind);
  Status reachable = replay::CheckSeTargetsReachable(*targets, kinds);
  if (!reachable.ok()) {
    throw CommandError{
        fmt::format("--until-se: {}: {}; nothing was moved", plan.source, reachable.message()),
        kExitUsage};
  }
  return std::move(*targets);
}

CampaignUntilSe::CampaignUntilSe(std::vector<replay::SeTarget> targets, const std::string& out_dir,
                                 runtime::CampaignRunner* runner, std::FILE* console)
    : until_se_(std::move(targets)), runner_(runner), console_(console), out_dir_(out_dir) {
  // --resume: the runs recorded complete count, in plan order.
  std::vector<runtime::RunRecord> earlier;
  for (const runtime::RunRecord& r : runner->summary().runs)
    if (r.status == "complete") earlier.push_back(r);
  std::stable_sort(earlier.begin(), earlier.end(),
                   [](const auto& a, const auto& b) { return a.index < b.index; });
  for (const runtime::RunRecord& r : earlier) Add(r);
  runner->on_run_complete = [this](const runtime::RunRecord& r) { Add(r); };
  runner->stop_after_run = [this](const runtime::RunRecord&) -> std::optional<std::string> {
    if (!until_se_.all_reached()) return std::nullopt;
    return until_se_.StopReason();
  };
}

void CampaignUntilSe::Add(const runtime::RunRecord& r) {
  replay::ReplayInput in;
  in.path = (std::filesystem::path(out_dir_) / r.log).string();
  in.recorder_lost = r.lost;
  in.kind = r.kind;
  in.listed_by = (std::filesystem::path(out_dir_) / runtime::kCampaignJson).string();
  until_se_.AddRun(in, r.index + 1, static_cast<int>(runner_->plan().runs.size()));
  runner_->extra_json["until_se"] =
      until_se_.Json().dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  std::fprintf(console_, "%s\n", until_se_.ProgressLine().c_str());
  std::fflush(console_);
}

int CampaignUntilSe::ReportEnd(const runtime::CampaignSummary& summary) const {
  if (!summary.stop_reason.empty() || until_se_.all_reached()) return kExitOk;
  std::fprintf(console_,
               "samara run: until-se: the plan ran out of runs before every target standard error "
               "was reached: %s\n",
               until_se_.NotReached().c_str());
  return until_se_.any_unidentified() ? kExitNotIdentified : kExitOk;
}

}  // namespace samara::cli
