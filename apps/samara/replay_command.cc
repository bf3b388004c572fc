// samara replay DIR|LOG... --out OUT: reduces and identifies everything the
// logs hold (campaign folders through their campaign.json, or single logs
// from samara log, samara run or lcm-logger), writes the points and
// coefficient CSVs and report.html into OUT and the docs/cli.md JSON with
// --json. The work is lib/replay's pipeline, the same `samara run` calls.
#include <fmt/format.h>

#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "apps/samara/command_io.h"
#include "apps/samara/commands.h"
#include "apps/samara/exit_codes.h"
#include "apps/samara/json_output.h"
#include "apps/samara/replay_json.h"
#include "lib/common/progress_line.h"
#include "lib/replay/pipeline.h"
#include "lib/replay/replay_files.h"

namespace samara::cli {
namespace {

struct ReplayCliOptions {
  std::vector<std::string> inputs;
  std::string out_dir, json_path;
  int jobs = 0;
  bool no_figures = false;
  const CommandFiles* files = nullptr;
};

int ExitFor(StatusCode code) { return code == StatusCode::kNotFound ? kExitNoData : kExitBadInput; }

void RunReplay(const ReplayCliOptions& o) {
  auto inputs = replay::ListReplayInputs(o.inputs);
  if (!inputs.ok()) throw CommandError{inputs.status().message(), kExitBadInput};
  replay::ReplayOptions ro;
  ro.jobs = o.jobs;
  Result<replay::ReplayResult> result = [&] {
    // On a terminal once the replay has taken 2 s; nothing otherwise.
    // (It is called between stages and as logs finish: no throttle.)
    ProgressLineOptions shown_after_2_s;
    shown_after_2_s.show_after_s = 2.0;
    shown_after_2_s.refresh_s = 0.0;
    ProgressLine line(shown_after_2_s);
    ro.progress = [&line](const replay::ReplayProgress& p) {
      line.Show(replay::FormatReplayProgress(p, line.elapsed_s()));
    };
    return replay::Replay(*inputs, ro);
  }();
  if (!result.ok()) throw CommandError{result.status().message(), ExitFor(result.status().code())};
  replay::ReplayResult& r = *result;

  const nlohmann::json json = ReplayJson(&r, o.out_dir);
  replay::ReplayFilesOptions fo;
  fo.existing = o.files->existing();
  fo.figures = !o.no_figures;
  fo.title = "samara replay: " + fmt::format("{}", fmt::join(o.inputs, " "));
  fo.sources = o.inputs;
  auto files = replay::WriteReplayFiles(r, o.out_dir, fo);
  if (!files.ok()) throw CommandError{files.status().message(), kExitBadInput};
  for (const std::string& w : files->warnings)
    std::fprintf(stderr, "samara replay: %s\n", w.c_str());
  std::fputs(replay::ReplaySummaryText(r).c_str(), stdout);
  std::printf("wrote %zu files into %s; report: %s/%s\n", files->written.size(), o.out_dir.c_str(),
              o.out_dir.c_str(), replay::kReportFile);
  std::fflush(stdout);
  if (!o.json_path.empty()) WriteOutputOrThrow(o.json_path, JsonText(json));

  if (r.input_problems) {
    std::string which;
    for (const replay::LogSummary& s : r.logs)
      if (!s.error.empty())
        which += (which.empty() ? "" : "; ") + std::string("not used: ") +
                 (s.error.rfind(s.log, 0) == 0 ? s.error : s.log + ": " + s.error);
    for (const replay::LogSummary& s : r.logs)
      if (!s.damage.empty()) which += (which.empty() ? "" : "; ") + s.log + ": " + s.damage;
    throw CommandError{"bad input (results written for what was usable): " + which, kExitBadInput};
  }
  if (!r.not_identified.empty()) {
    std::string which;
    for (const replay::NotIdentified& n : r.not_identified)
      which += (which.empty() ? "" : "; ") + n.fit + ": " + n.reason;
    throw CommandError{"not identified (results written): " + which, kExitNotIdentified};
  }
}

}  // namespace

void AddReplayCommand(CLI::App& app) {
  auto opts = std::make_shared<ReplayCliOptions>();
  CLI::App* cmd = app.add_subcommand(
      "replay",
      "Reduce and identify everything recorded logs hold (campaign folders or single logs); "
      "CSVs and report.html into OUT");
  cmd->add_option("inputs", opts->inputs,
                  "campaign folders (with campaign.json) or LCM event logs (samara log, samara "
                  "run, lcm-logger)")
      ->required();
  cmd->add_option("--out", opts->out_dir, "output folder: points, coefficients, report.html")
      ->required();
  cmd->add_option("--json", opts->json_path, "write the results as JSON (docs/cli.md keys)");
  cmd->add_option("--jobs", opts->jobs, "logs read at once (default: the number of cores)")
      ->check(CLI::Range(1, 256));
  cmd->add_flag("--no-figures", opts->no_figures,
                "tables only in report.html (no gnuplot figures)");
  CommandFiles& files = DeclareFiles(cmd, {"inputs"}, {"--json"}, {"--out"});
  opts->files = &files;
  files.Run([opts] { RunReplay(*opts); });
}

}  // namespace samara::cli
