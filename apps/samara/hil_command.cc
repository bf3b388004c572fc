// samara hil PLAN --rig RIG --out DIR: a hardware-in-the-loop power session
// (docs/models.md §7, docs/cli.md "HIL power sessions"). The runs are the campaign
// runner's, as for `samara run` (safety, prompts, progress line, in-process
// recording, self-describing logs, campaign.json); then the logs it wrote
// are read back and reduced by lib/replay's ReduceHilLogs — the same code
// `samara replay` uses — into the `hil` object (--json, DIR/hil.json), the
// report (DIR/report.html and its figures) and one PASS/FAIL line.
#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>

#include "apps/samara/campaign_console.h"
#include "apps/samara/command_io.h"
#include "apps/samara/commands.h"
#include "apps/samara/exit_codes.h"
#include "apps/samara/stop_signals.h"
#include "drivers/runtime/backend_registry.h"
#include "drivers/runtime/campaign_runner.h"
#include "lib/campaign/plan.h"
#include "lib/hil/hil_report.h"
#include "lib/replay/hil_replay.h"
#include "lib/report/figure.h"

namespace samara::cli {
namespace {

struct HilOptions {
  std::string plan_path, rig_path, out_dir, json_path;
  std::optional<double> time_scale;
  bool yes = false;
  bool external_control = false;
  bool allow_odrive_watchdog_off = false;
  const CommandFiles* files = nullptr;
};

// The plan must be a HIL session: hil runs only, and the robot's mass.
void CheckHilPlan(const campaign::Plan& plan) {
  if (!plan.hil) {
    throw CommandError{plan.source +
                           ": no [hil] table: a HIL session needs the robot's mass ([hil] "
                           "mass_kg = ...; see datasets/plans/README.md)",
                       kExitBadInput};
  }
  for (const campaign::PlannedRun& r : plan.runs) {
    if (r.kind != "hil") {
      throw CommandError{r.where + r.what + ": a " + r.kind +
                             " run in a HIL session (samara hil runs kind = \"hil\" only; use "
                             "samara run for a campaign)",
                         kExitBadInput};
    }
  }
}

void RunHil(const HilOptions& o) {
  StopSignals::Install();
  Result<campaign::Plan> plan = campaign::LoadPlan(o.plan_path);
  if (!plan.ok()) throw CommandError{plan.status().message(), kExitBadInput};
  CheckHilPlan(*plan);
  Result<runtime::RigFile> rig = runtime::LoadRigFile(o.rig_path);
  if (!rig.ok()) throw CommandError{rig.status().message(), kExitBadInput};

  runtime::CampaignOptions co;
  co.out_dir = o.out_dir;
  co.time_scale = o.time_scale;
  co.force = o.files->force();
  co.command = "hil";
  co.external_control = o.external_control;
  co.allow_odrive_watchdog_off = o.allow_odrive_watchdog_off;
  co.log = stderr;
  Result<std::unique_ptr<runtime::CampaignRunner>> runner = runtime::CampaignRunner::Create(
      std::move(*plan), std::move(*rig), runtime::BackendRegistry::Default(), co);
  if (!runner.ok()) throw CommandError{runner.status().message(), kExitBadInput};
  runtime::CampaignRunner& c = **runner;
  RefusePromptsWithoutATerminal(c, o.yes);  // before anything moves
  RunOnTheTerminal(&c, o.yes);
  const runtime::CampaignSummary& sum = c.summary();
  std::printf("session %s: %s, %s; %.1f s on the rig clock, %.1f s wall -> %s\n",
              c.plan().name.c_str(), sum.status.c_str(), sum.message.c_str(), sum.rig_time_s,
              sum.wall_time_s, o.out_dir.c_str());

  // What was recorded, read back as `samara replay` reads it.
  std::vector<std::string> paths;
  for (const runtime::RunRecord& r : sum.runs) {
    const std::string path = (std::filesystem::path(o.out_dir) / r.log).string();
    if (r.messages > 0 && std::filesystem::exists(path)) paths.push_back(path);
  }
  Result<std::unique_ptr<replay::HilRecording>> rec = replay::ReadHilLogs(paths);
  if (!rec.ok()) {
    ThrowIfUnsafe(sum.unconfirmed);
    if (sum.preflight_refused) throw CommandError{sum.message, kExitBadInput};
    if (sum.status == "fault") throw CommandError{sum.message, kExitDeviceFault};
    if (sum.status != "complete") throw CommandError{sum.message, kExitInterrupted};
    throw CommandError{rec.status().message(),
                       rec.status().code() == StatusCode::kNotFound ? kExitNoData : kExitBadInput};
  }
  const replay::HilLogs* h = &(*rec)->hil;
  const hil::HilSession& session = h->session;

  hil::HilReportInput report_in{&session, h->runs, h->sources, h->truth};
  report_in.sources.push_back(
      fmt::format("samara {} hil {} --rig {}", SAMARA_VERSION_STRING, o.plan_path, o.rig_path));
  const report::FigureRenderer renderer;
  Result<hil::HilReportFiles> files =
      hil::WriteHilReport(report_in, o.out_dir, o.files->existing(), renderer);
  if (!files.ok()) throw CommandError{files.status().message(), kExitBadInput};
  if (!files->warning.empty()) std::fprintf(stderr, "samara hil: %s\n", files->warning.c_str());
  const std::string json = hil::HilJson(session, files->page).dump(2) + "\n";
  WriteOutputOrThrow((std::filesystem::path(o.out_dir) / "hil.json").string(), json);
  if (!o.json_path.empty()) WriteOutputOrThrow(o.json_path, json);

  std::printf("%s", hil::TrialLines(session).c_str());
  std::printf("%s\n", hil::FlightConditionLine(session).c_str());
  std::printf("report: %s/%s (%zu figures)\n", o.out_dir.c_str(), files->page.c_str(),
              files->figures.size());
  std::fflush(stdout);

  ThrowIfUnsafe(sum.unconfirmed);
  if (sum.preflight_refused) throw CommandError{sum.message, kExitBadInput};
  if (sum.status == "fault") throw CommandError{sum.message, kExitDeviceFault};
  if (sum.status != "complete") {
    const int sig = sum.stop_signal != 0 ? sum.stop_signal : SIGINT;
    throw CommandError{fmt::format("stopped by {}: {}", SignalName(sig), sum.message),
                       sum.stopped_at_prompt ? kExitInterrupted : ExitForSignal(sig)};
  }
  if (session.passed_trials == 0)
    throw CommandError{"no trial at the hover setpoint passed", kExitNoData};
}

}  // namespace

void AddHilCommand(CLI::App& app) {
  auto opts = std::make_shared<HilOptions>();
  CLI::App* cmd = app.add_subcommand(
      "hil",
      "Run a hardware-in-the-loop power session (docs/models.md §7) and report its power and "
      "flight condition");
  cmd->add_option("plan", opts->plan_path,
                  "HIL session plan (TOML, kind = \"hil\" runs and [hil] mass_kg); see "
                  "datasets/plans/README.md")
      ->required();
  cmd->add_option("--rig", opts->rig_path, "Rig file (TOML); see datasets/rigs/README.md")
      ->required();
  cmd->add_option("--out", opts->out_dir,
                  "Output folder: one log per run, campaign.json, hil.json, report.html")
      ->required();
  cmd->add_option("--time-scale", opts->time_scale,
                  "Simulated seconds per wall second for sim:// rigs (0 = as fast as possible)");
  cmd->add_flag("--yes", opts->yes, "Answer every operator prompt (unattended and simulated runs)");
  cmd->add_flag("--allow-odrive-watchdog-off", opts->allow_odrive_watchdog_off,
                "Run an ODrive turntable whose settings leave its device watchdog off (watchdog_timeout_s = 0, allow_host_watchdog_only): it keeps spinning if this process dies");
  cmd->add_option("--json", opts->json_path, "Write the hil object here too");
  cmd->add_flag(
      "--external-control", opts->external_control,
      "Check commands from the bus against the rig file's [control] key_file (the rig file "
      "must say external = true too); the plan's schedule owns the devices, so none is applied");
  CommandFiles& files = DeclareFiles(cmd, {"plan", "--rig"}, {"--json"}, {"--out"});
  opts->files = &files;
  files.Run([opts] { RunHil(*opts); });
}

}  // namespace samara::cli
