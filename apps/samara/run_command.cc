// samara run PLAN --rig RIG --out DIR: every run of a campaign plan on the
// rig (real or sim://), each recorded in-process into its own LCM event log
// in DIR (and published on LCM with --url), operator prompts between runs,
// a progress line, DIR/campaign.json after every run, --resume. The work is
// drivers/runtime's CampaignRunner; the stop path is StopSignals, as for
// `samara drive`; --dashboard serves the live page in-process (run_dashboard.h);
// --until-se stops the campaign once the live fit reaches its targets
// (run_until_se.h).
#include <fmt/format.h>

#include <cstdio>
#include <optional>
#include <string>

#include "apps/samara/campaign_console.h"
#include "apps/samara/command_io.h"
#include "apps/samara/commands.h"
#include "apps/samara/exit_codes.h"
#include "apps/samara/run_dashboard.h"
#include "apps/samara/run_until_se.h"
#include "apps/samara/stop_signals.h"
#include "drivers/runtime/backend_registry.h"
#include "drivers/runtime/campaign_runner.h"
#include "lib/campaign/plan.h"
#include "lib/replay/pipeline.h"
#include "lib/replay/replay_files.h"

namespace samara::cli {
namespace {

struct RunOptions {
  std::string plan_path, rig_path, out_dir, json_path, url;
  std::optional<std::string> until_se;   // target SEs
  std::optional<std::string> dashboard;  // HOST:PORT of the live page
  std::optional<double> time_scale;
  bool yes = false, resume = false, allow_shared_url = false, no_report = false;
  bool external_control = false;
  bool allow_odrive_watchdog_off = false;
  const CommandFiles* files = nullptr;  // --force, and the --json output
};

// report.html (and the replay's CSVs and figures) in DIR, by the replay
// pipeline on DIR itself: the same code and files as `samara replay DIR
// --out DIR`. The campaign is recorded whatever the report says, so a
// report that cannot be made is a warning here, not the campaign's exit.
void WriteCampaignReport(const RunOptions& o) {
  auto inputs = replay::ListReplayInputs({o.out_dir});
  Result<replay::ReplayResult> r =
      inputs.ok() ? replay::Replay(*inputs) : Result<replay::ReplayResult>(inputs.status());
  if (!r.ok()) {
    std::fprintf(stderr, "samara run: no report: %s\n", r.status().message().c_str());
    return;
  }
  replay::ReplayFilesOptions fo;
  fo.existing = o.files->force() || o.resume ? ExistingOutput::kReplace : ExistingOutput::kRefuse;
  fo.title = "samara run: " + o.plan_path;
  fo.sources = {o.plan_path, o.rig_path, o.out_dir};
  auto files = replay::WriteReplayFiles(*r, o.out_dir, fo);
  if (!files.ok()) {
    std::fprintf(stderr, "samara run: no report: %s\n", files.status().message().c_str());
    return;
  }
  for (const std::string& w : files->warnings) std::fprintf(stderr, "samara run: %s\n", w.c_str());
  for (const replay::NotIdentified& n : r->not_identified)
    std::fprintf(stderr, "samara run: not identified: %s: %s\n", n.fit.c_str(), n.reason.c_str());
  std::printf("report: %s/%s\n", o.out_dir.c_str(), replay::kReportFile);
}

void RunCampaign(const RunOptions& o) {
  StopSignals::Install();  // from here on every way of ending is a stop request
  Result<campaign::Plan> plan = campaign::LoadPlan(o.plan_path);
  if (!plan.ok()) throw CommandError{plan.status().message(), kExitBadInput};
  std::vector<replay::SeTarget> targets;
  if (o.until_se) targets = CampaignUntilSe::ParseOrThrow(*o.until_se, *plan);
  Result<runtime::RigFile> rig = runtime::LoadRigFile(o.rig_path);
  if (!rig.ok()) throw CommandError{rig.status().message(), kExitBadInput};
  if (rig->experiment) {
    std::fprintf(stderr, "samara run: %s: its [experiment] is not used; the plan's runs are\n",
                 rig->source.c_str());
  }

  // Bound before anything moves: a busy port ends here.
  std::unique_ptr<CampaignDashboard> dash;
  if (o.dashboard) dash = CampaignDashboard::Start(*o.dashboard);

  runtime::CampaignOptions co;
  co.out_dir = o.out_dir;
  co.time_scale = o.time_scale;
  co.resume = o.resume;
  co.force = o.files->force();
  co.url = o.url;
  co.allow_shared_url = o.allow_shared_url;
  co.external_control = o.external_control;
  co.allow_odrive_watchdog_off = o.allow_odrive_watchdog_off;
  co.log = stderr;
  if (dash) co.sinks.push_back(dash.get());
  Result<std::unique_ptr<runtime::CampaignRunner>> runner = runtime::CampaignRunner::Create(
      std::move(*plan), std::move(*rig), runtime::BackendRegistry::Default(), co);
  if (!runner.ok()) throw CommandError{runner.status().message(), kExitBadInput};
  runtime::CampaignRunner& c = **runner;
  std::unique_ptr<CampaignUntilSe> until_se;
  if (o.until_se)
    until_se = std::make_unique<CampaignUntilSe>(std::move(targets), o.out_dir, &c, stderr);

  // Nobody can answer a prompt without a terminal: refuse before anything moves.
  RefusePromptsWithoutATerminal(c, o.yes);
  try {
    RunOnTheTerminal(&c, o.yes, [&dash](runtime::CampaignConsole* terminal) {
      return dash ? dash->Forwarding(terminal) : nullptr;
    });
  } catch (...) {
    if (dash) dash->Stop();
    throw;
  }
  if (dash) dash->Stop();  // the page stops with the campaign

  const runtime::CampaignSummary& sum = c.summary();
  uint64_t messages = 0, lost = 0;
  for (const runtime::RunRecord& r : sum.runs) {
    messages += r.messages;
    lost += r.lost;
  }
  std::printf(
      "campaign %s: %s, %s; %.1f s on the rig clock, %.1f s wall (%.1fx), %llu messages, %llu lost "
      "-> %s\n",
      c.plan().name.c_str(), sum.status.c_str(), sum.message.c_str(), sum.rig_time_s,
      sum.wall_time_s, sum.wall_time_s > 0.0 ? sum.rig_time_s / sum.wall_time_s : 0.0,
      static_cast<unsigned long long>(messages), static_cast<unsigned long long>(lost),
      o.out_dir.c_str());
  std::fflush(stdout);  // a closed stdout fails here quietly: SIGPIPE is ignored
  if (!o.json_path.empty()) {
    WriteOutputOrThrow(o.json_path, c.CampaignJson() + "\n");
  }

  ThrowIfUnsafe(sum.unconfirmed);
  if (sum.status == "complete") {
    const int code = until_se ? until_se->ReportEnd(sum) : kExitOk;
    if (!o.no_report) WriteCampaignReport(o);
    if (code != kExitOk) {
      throw CommandError{"until-se: a targeted parameter was never identified (above)", code};
    }
    return;
  }
  if (sum.preflight_refused) throw CommandError{sum.message, kExitBadInput};
  if (sum.status == "fault") throw CommandError{sum.message, kExitDeviceFault};
  if (sum.stopped_at_prompt) throw CommandError{sum.message, kExitInterrupted};
  const int sig = sum.stop_signal != 0 ? sum.stop_signal : SIGINT;
  throw CommandError{fmt::format("stopped by {}{}: {}", SignalName(sig),
                                 sig == SIGPIPE ? " (stdout or stderr closed)" : "", sum.message),
                     ExitForSignal(sig)};
}

}  // namespace

void AddRunCommand(CLI::App& app) {
  auto opts = std::make_shared<RunOptions>();
  CLI::App* cmd = app.add_subcommand("run",
                                     "Run every configuration of a campaign plan on the rig, "
                                     "recording each run as an LCM event log in DIR");
  cmd->add_option("plan", opts->plan_path, "Campaign plan (TOML); see datasets/plans/README.md")
      ->required();
  cmd->add_option("--rig", opts->rig_path, "Rig file (TOML); see datasets/rigs/README.md")
      ->required();
  cmd->add_option("--out", opts->out_dir, "Output folder: one log per run and campaign.json")
      ->required();
  cmd->add_option("--time-scale", opts->time_scale,
                  "Simulated seconds per wall second for sim:// rigs (0 = as fast as possible); "
                  "overrides [sim] time_scale");
  cmd->add_flag("--yes", opts->yes, "Answer every operator prompt (unattended and simulated runs)");
  cmd->add_flag("--allow-odrive-watchdog-off", opts->allow_odrive_watchdog_off,
                "Run an ODrive turntable whose settings leave its device watchdog off (watchdog_timeout_s = 0, allow_host_watchdog_only): it keeps spinning if this process dies");
  cmd->add_flag("--resume", opts->resume,
                "Continue the campaign in DIR: skip the runs recorded complete");
  cmd->add_option("--url", opts->url,
                  "Also publish on this LCM URL (claimed first: one URL carries one rig)");
  cmd->add_flag(
      "--external-control", opts->external_control,
      "Check commands from the bus against the rig file's [control] key_file (the rig file "
      "must say external = true too); the plan's schedule owns the devices, so none is applied");
  cmd->add_flag("--allow-shared-url", opts->allow_shared_url,
                "With --url: start even when another rig publishes there");
  cmd->add_option("--json", opts->json_path,
                  "Write the campaign summary (campaign.json's content) here too");
  cmd->add_option("--dashboard", opts->dashboard,
                  "Serve the campaign's live page (samara dashboard's) on HOST:PORT while it runs; "
                  "a non-loopback address exposes it to that network")
      ->expected(0, 1)
      ->default_str(kDefaultDashboardAddress)
      ->type_name("[HOST:PORT]")
      ->check(CLI::Validator(
          [](std::string& v) {
            auto a = dashboard::ParseListenAddress(v);
            return a.ok() ? std::string() : a.status().message();
          },
          ""));
  cmd->add_option("--until-se", opts->until_se,
                  "Identify after every run and stop the campaign once every target standard "
                  "error is reached: NAME=SE,... (C_L0 C_L1 C_D0 C_D1 k_d k_m R_m c1 c2 c3 "
                  "kappa_p) or a TOML/JSON file of them")
      ->type_name("TARGETS");
  cmd->add_flag("--no-report", opts->no_report,
                "Do not replay the complete campaign into DIR/report.html (and its CSVs and "
                "figures) at the end");
  // --force (added here) also starts afresh over a DIR that holds a
  // campaign, replacing its logs atomically, run by run.
  CommandFiles& files = DeclareFiles(cmd, {"plan", "--rig"}, {"--json"}, {"--out"});
  opts->files = &files;
  files.Run([opts] { RunCampaign(*opts); });
}

}  // namespace samara::cli
