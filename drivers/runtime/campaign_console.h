// The operator's view of a campaign on a terminal: one progress line
// rewritten in place on a TTY (configuration i/N, step, elapsed, ETA, live
// speed, force and power), plain lines otherwise (each run's start and end,
// and the progress at most every few seconds), and the operator prompts for
// the manual changes between runs (answered on the terminal, or by --yes).
#pragma once

#include <chrono>
#include <cstdio>
#include <string>

#include "drivers/runtime/campaign_runner.h"
#include "lib/common/progress_line.h"

namespace samara::runtime {

struct ConsoleOptions {
  std::FILE* out = stderr;
  bool tty = false;             // `out` is a terminal: rewrite one line in place
  bool assume_yes = false;      // answer every prompt (--yes)
  int input_fd = 0;             // where the operator answers (a terminal)
  double refresh_s = 0.2;       // TTY line refresh, wall s
  double plain_every_s = 10.0;  // plain progress lines at most this often, wall s
};

// The progress line (no newline).
std::string FormatProgress(const CampaignProgress& p);

class TerminalConsole final : public CampaignConsole {
 public:
  explicit TerminalConsole(ConsoleOptions options)
      : o_(options), line_(LineOptions(options)) {}

  bool Prompt(const campaign::PlannedRun& run, const std::string& text, int i, int n,
              const std::atomic<bool>* stop) override;
  void OnRunStart(const CampaignProgress& p) override;
  void OnMarker(const CampaignProgress& p, const samara::run_marker_t& marker) override;
  void OnTick(const CampaignProgress& p) override;
  void OnRunEnd(const RunRecord& record) override;

 private:
  void Line(const std::string& text);  // a whole line, above the progress line
  static ProgressLineOptions LineOptions(const ConsoleOptions& o) {
    ProgressLineOptions line;
    line.out = o.out;
    line.terminal = o.tty;
    line.refresh_s = o.refresh_s;
    return line;
  }

  ConsoleOptions o_;
  ProgressLine line_;
  std::chrono::steady_clock::time_point next_plain_{};
  int run_ = 0, runs_ = 0;
};

}  // namespace samara::runtime
