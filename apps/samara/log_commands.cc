// `samara log` (record LCM traffic into an event log) and `samara export`
// (one CSV per channel). docs/cli.md "Recording and logs" is the contract.
#include <signal.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <thread>

#include <fmt/format.h>

#include "apps/samara/command_io.h"
#include "apps/samara/commands.h"
#include "apps/samara/exit_codes.h"
#include "apps/samara/sysid_cli_support.h"
#include "lcmtypes/channels.h"
#include "lib/common/text.h"
#include "lib/bus/lcm_bus.h"
#include "lib/common/file_io.h"
#include "lib/logio/log_export.h"
#include "lib/logio/logger.h"

namespace samara::cli {
namespace {

std::atomic<int> g_stop_signal{0};
extern "C" void OnStopSignal(int sig) { g_stop_signal = sig; }

struct LogOptions {
  std::string out;
  std::string url;
  std::string channel = ".*";
  int flush_ms = 100;
  std::string rig;
  double status_s = 2.0;
};

void RunLog(const LogOptions& o) {
  const CommandFiles& files = *CommandFiles::Active();
  logio::LoggerOptions lo;
  lo.out_path = o.out;
  lo.overwrite = files.force();
  lo.url = o.url;
  lo.channel_regex = o.channel;
  lo.flush_ms = o.flush_ms;
  if (!o.rig.empty()) {
    Result<std::string> text = ReadFileToString(o.rig);
    if (!text.ok())
      throw CommandError{text.status().message() + " (--rig: cannot read the rig file)"};
    lo.rig_file_name = o.rig;
    lo.rig_file_text = *text;
  }
  // software_version stays empty: the logger records its version and git revision.

  // Installed before the logger starts, so an early signal still stops it
  // cleanly (flush, close, table) instead of killing the process.
  struct sigaction sa {};
  sa.sa_handler = OnStopSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGHUP, &sa, nullptr);
  sigaction(SIGQUIT, &sa, nullptr);
  // A closed pipe on stdout (`samara log ... | head`) must not kill the
  // recording; the table is then simply not seen.
  signal(SIGPIPE, SIG_IGN);

  const bool replacing = NameExists(o.out);  // only with --force, checked before
  const std::string url = o.url.empty() ? bus::DefaultLcmUrl() : o.url;
  auto logger = logio::Logger::Start(lo);
  if (!logger.ok()) throw CommandError{logger.status().message()};
  std::fprintf(stderr, "samara log: recording '%s' from %s into %s (Ctrl-C to stop)\n",
               o.channel.c_str(), (*logger)->url().c_str(), o.out.c_str());
  auto print_warnings = [&] {
    for (const std::string& w : (*logger)->TakeWarnings()) {
      std::fprintf(stderr, "samara log: warning: %s\n", w.c_str());
    }
  };
  auto next_status = std::chrono::steady_clock::now() + std::chrono::duration<double>(o.status_s);
  while (g_stop_signal == 0 && (*logger)->health().ok()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    print_warnings();
    if (o.status_s > 0 && std::chrono::steady_clock::now() >= next_status) {
      std::fprintf(stderr, "%s\n", (*logger)->StatusLine().c_str());
      next_status += std::chrono::duration<double>(o.status_s);
    }
  }
  if (!(*logger)->health().ok()) {
    // The rig being recorded stops on this (a `drive` or `run` beside us);
    // a few times over half a second, as UDP may lose one.
    std::fprintf(stderr, "samara log: recording failed: %s; telling the rig on %s\n",
                 (*logger)->health().message().c_str(), channels::kLoggerStatus);
    for (int k = 0; k < 5; ++k) {
      (void)(*logger)->AnnounceFailure();
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  }
  const double elapsed_s = (*logger)->elapsed_s();
  Status s = (*logger)->Stop();
  print_warnings();
  if (!s.ok()) {
    std::fputs((*logger)->SummaryTable().c_str(), stdout);
    std::fflush(stdout);
    throw CommandError{s.message() + " (the log keeps everything written before the error)"};
  }
  if ((*logger)->messages_logged() == 0) {
    // Nothing to keep: a data-less log would only block the retry.
    std::string file = fmt::format("{} holds no message", o.out);
    if ((*logger)->discarded_empty()) {
      file = replacing ? fmt::format("{} left as it was", o.out)
                       : fmt::format("no log written ({} not created)", o.out);
    }
    throw CommandError{fmt::format("nothing arrived on {} in {:.1f} s (channels '{}'); {}", url,
                                   elapsed_s, o.channel, file),
                       kExitNoData};
  }
  std::fputs((*logger)->SummaryTable().c_str(), stdout);
  std::fflush(stdout);
}

struct ExportCliOptions {
  std::string log;
  std::string out;
};

void RunExport(const ExportCliOptions& o) {
  logio::ExportOptions eo;
  eo.log_path = o.log;
  eo.out_dir = o.out;
  const CommandFiles& files = *CommandFiles::Active();
  eo.overwrite = files.force();
  eo.inputs = files.InputIdentities();
  auto report = logio::ExportLog(eo);
  if (!report.ok()) {
    const std::string& m = report.status().message();
    throw CommandError{m};
  }
  for (const std::string& w : report->read_stats.warnings) {
    std::fprintf(stderr, "samara export: warning: %s\n", w.c_str());
  }
  uint64_t rows = 0;
  std::vector<std::vector<std::string>> table;
  for (const logio::ChannelExport& c : report->exported) {
    rows += c.rows;
    table.push_back({logio::PrintableChannel(c.channel), c.type_name, std::to_string(c.rows),
                     std::to_string(c.columns), c.file});
    if (c.undecodable > 0) {
      std::fprintf(stderr, "samara export: warning: %s: %s could not be decoded, skipped\n",
                   logio::PrintableChannel(c.channel).c_str(),
                   Counted(c.undecodable, "message").c_str());
    }
  }
  std::printf("samara export: %s -> %s: %s, %s\n", o.log.c_str(), o.out.c_str(),
              Counted(report->exported.size(), "channel").c_str(), Counted(rows, "row").c_str());
  std::fputs(FormatTextTable({"channel", "type", "rows", "columns", "file"}, table,
                             {false, false, true, true, false})
                 .c_str(),
             stdout);
  if (!report->skipped.empty()) {
    std::vector<std::vector<std::string>> skipped;
    for (const logio::SkippedChannel& c : report->skipped) {
      skipped.push_back({logio::PrintableChannel(c.channel),
                         fmt::format("0x{:016x}", static_cast<unsigned long long>(c.fingerprint)),
                         std::to_string(c.messages)});
    }
    std::printf("skipped, of a type samara does not know:\n");
    std::fputs(
        FormatTextTable({"channel", "fingerprint", "messages"}, skipped, {false, false, true})
            .c_str(),
        stdout);
  }
}

}  // namespace

void AddLogCommands(CLI::App& app) {
  auto log_opts = std::make_shared<LogOptions>();
  CLI::App* log = app.add_subcommand(
      "log", "Record LCM channels into an LCM event log until SIGINT/SIGTERM; then print "
             "per-channel counts, rates and drops");
  log->add_option("--out", log_opts->out, "event log to write (lcm-logplayer replays it)")->required();
  log->add_option("--url", log_opts->url,
                  "LCM URL (default LCM_DEFAULT_URL, else udpm://239.255.76.67:7667?ttl=0)");
  log->add_option("--channel", log_opts->channel, "channel regex (LCM's, anchored)")
      ->capture_default_str();
  log->add_option("--flush-ms", log_opts->flush_ms, "flush to disk at least this often [ms]")
      ->capture_default_str()
      ->check(CLI::Range(1, 60000));
  log->add_option("--rig", log_opts->rig, "rig file whose name and text go into the log's header");
  log->add_option("--status-s", log_opts->status_s, "status line period on stderr [s], 0 = none")
      ->capture_default_str();
  DeclareFiles(log, {"--rig"}, {"--out"}).Run([log_opts] { RunLog(*log_opts); });

  auto exp_opts = std::make_shared<ExportCliOptions>();
  CLI::App* exp = app.add_subcommand(
      "export", "Write one CSV per channel of an LCM event log (header row names every field, "
                "utime first); channels of unknown type are reported and skipped");
  exp->add_option("LOG", exp_opts->log, "LCM event log (samara log or lcm-logger)")->required();
  exp->add_option("--out", exp_opts->out,
                  "output directory (created if missing); a CSV already there is replaced only "
                  "with --force")
      ->required();
  DeclareFiles(exp, {"LOG"}, {}, {"--out"}).Run([exp_opts] { RunExport(*exp_opts); });
}

}  // namespace samara::cli
