// samara design SETTINGS.toml [--json F] [--evaluate DESIGN] [--report DIR]
// — the design optimization of docs/models.md §8 and the Eq. 13 stability check
// (docs/cli.md, "Design"). Options → settings from lib/design → RunDesign →
// summary, JSON and report.
#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "apps/samara/command_io.h"
#include "apps/samara/commands.h"
#include "apps/samara/exit_codes.h"
#include "apps/samara/sysid_cli_support.h"
#include "lib/common/progress_line.h"
#include "lib/design/design_report.h"
#include "lib/design/design_run.h"
#include "lib/design/settings.h"

namespace samara::cli {
namespace {

struct DesignOptions {
  std::string settings;
  std::string json;
  std::string evaluate;
  std::string wing, motor, prop, replay;
  std::string report;
  int starts = 0;  // 0: the settings' own
  int seed = -1;   // < 0: the settings' own
};

void ThrowIfBad(const Status& status) {
  if (!status.ok()) throw CommandError{status.message(), kExitBadInput};
}

void RunDesignCommand(const DesignOptions& o) {
  Result<design::DesignSettings> loaded = design::LoadDesignSettings(o.settings);
  ThrowIfBad(loaded.status());
  design::DesignSettings settings = std::move(*loaded);
  for (const auto& [kind, path] : {std::pair{"wing", o.wing}, std::pair{"prop", o.prop},
                                   std::pair{"motor", o.motor}, std::pair{"replay", o.replay}}) {
    if (!path.empty()) ThrowIfBad(design::ApplyIdentifiedJson(&settings, kind, path));
  }
  if (o.starts > 0) settings.solver.starts = o.starts;
  if (o.seed >= 0) settings.solver.seed = static_cast<std::uint64_t>(o.seed);

  // The report's files are checked before the work, like every output.
  const CommandFiles* files_io = CommandFiles::Active();
  const ExistingOutput existing = files_io ? files_io->existing() : ExistingOutput::kRefuse;
  const std::vector<FileIdentity> inputs =
      files_io ? files_io->InputIdentities() : std::vector<FileIdentity>{};
  if (!o.report.empty()) ThrowIfBad(design::CheckDesignReportTargets(o.report, existing, inputs));

  design::RunOptions run_options;
  if (!o.evaluate.empty()) {
    Result<design::DesignFile> file = design::LoadDesignFile(o.evaluate);
    ThrowIfBad(file.status());
    run_options.evaluate = std::move(*file);
  }
  // A progress line with an ETA, on a terminal only.
  Result<design::DesignRun> run = [&] {
    ProgressLine line;
    if (line.terminal()) {
      run_options.progress = [&line](const std::string& phase, int done, int total) {
        if (!line.Due() && done < total) return;
        const double eta_s = EtaSeconds(done, total, line.elapsed_s());
        line.Show(fmt::format("samara design: {} {}/{}{}", phase, done, total,
                              done < total && std::isfinite(eta_s)
                                  ? ", ETA " + FormatDuration(eta_s)
                                  : ""),
                  /*force=*/done == total);
      };
    }
    return design::RunDesign(settings, run_options);
  }();
  ThrowIfBad(run.status());

  // The CLI's table layout: one number format per column.
  const design::TableFormatter table = [](const std::vector<std::string>& header,
                                          const std::vector<std::vector<std::string>>& rows) {
    std::vector<bool> right(header.size(), true);
    right[0] = false;
    return FormatTextTable(header, rows, right);
  };
  fmt::print("{}", design::DesignRunSummary(settings, *run, table));
  WriteJsonOrThrow(o.json, design::DesignRunToJson(settings, *run));
  if (!o.report.empty()) {
    const report::FigureRenderer renderer;
    Result<design::DesignReportFiles> files =
        design::WriteDesignReport(settings, *run, o.report, existing, inputs, renderer);
    ThrowIfBad(files.status());
    if (!files->warning.empty())
      std::fprintf(stderr, "samara design: warning: %s\n", files->warning.c_str());
    fmt::print("report: {}/{} ({} figures)\n", o.report, files->page, files->figures.size());
  }
}

}  // namespace

void AddDesignCommand(CLI::App& app) {
  auto o = std::make_shared<DesignOptions>();
  CLI::App* cmd = app.add_subcommand(
      "design", "optimize the vehicle for the least hover power (docs/models.md §8) and check Eq. 13");
  cmd->add_option("SETTINGS", o->settings, "design settings (datasets/design/paper.toml)")
      ->required();
  cmd->add_option("--json", o->json, "write the results as JSON");
  cmd->add_option(
      "--evaluate", o->evaluate,
      "evaluate this design (TOML [design] or `samara design --json` output) instead of "
      "optimizing");
  cmd->add_option("--wing", o->wing, "lift/drag parameters from `samara sysid wing --json`");
  cmd->add_option("--motor", o->motor, "motor parameters from `samara sysid motor --json`");
  cmd->add_option("--prop", o->prop, "propeller parameters from `samara sysid prop --json`");
  cmd->add_option("--replay", o->replay, "wing, motor and prop from `samara replay --json`");
  cmd->add_option("--report", o->report,
                  "write report.html and the figures into this folder (created if missing)");
  cmd->add_option("--starts", o->starts, "multi-start count (overrides [solver] starts)")
      ->check(CLI::Range(1, 100000));
  cmd->add_option("--seed", o->seed, "seed of the random starts (overrides [solver] seed)")
      ->check(CLI::Range(0, 2147483647));
  DeclareFiles(cmd, {"SETTINGS", "--evaluate", "--wing", "--motor", "--prop", "--replay"},
               {"--json"}, {"--report"})
      .Run([o] { RunDesignCommand(*o); });
}

}  // namespace samara::cli
