// `samara log` (record LCM traffic into an event log) and `samara export`
// (one CSV per channel). CLI.md "Recording and logs" is the contract.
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

#include "apps/samara/commands.h"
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
  bool force = false;
  double status_s = 2.0;
};

void RunLog(const LogOptions& o) {
  logio::LoggerOptions lo;
  lo.out_path = o.out;
  lo.overwrite = o.force;
  lo.url = o.url;
  lo.channel_regex = o.channel;
  lo.flush_ms = o.flush_ms;
  if (!o.rig.empty()) {
    std::ifstream in(o.rig, std::ios::binary);
    if (!in) throw CommandError{o.rig + ": cannot read the rig file"};
    std::ostringstream text;
    text << in.rdbuf();
    lo.rig_file_name = o.rig;
    lo.rig_file_text = text.str();
  }
  // software_version stays empty: the logger records its version and git revision.

  // Installed before the logger starts, so an early signal still stops it
  // cleanly (flush, close, table) instead of killing the process.
  struct sigaction sa {};
  sa.sa_handler = OnStopSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);

  auto logger = logio::Logger::Start(lo);
  if (!logger.ok()) throw CommandError{logger.status().message()};
  std::fprintf(stderr, "samara log: recording '%s' from %s into %s (Ctrl-C to stop)\n",
               o.channel.c_str(), (*logger)->url().c_str(), o.out.c_str());
  auto next_status = std::chrono::steady_clock::now() + std::chrono::duration<double>(o.status_s);
  while (g_stop_signal == 0 && (*logger)->health().ok()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (o.status_s > 0 && std::chrono::steady_clock::now() >= next_status) {
      std::fprintf(stderr, "%s\n", (*logger)->StatusLine().c_str());
      next_status += std::chrono::duration<double>(o.status_s);
    }
  }
  Status s = (*logger)->Stop();
  std::fputs((*logger)->SummaryTable().c_str(), stdout);
  std::fflush(stdout);
  if (!s.ok()) {
    throw CommandError{s.message() + " (the log keeps everything written before the error)"};
  }
}

struct ExportCliOptions {
  std::string log;
  std::string out;
  bool force = false;
};

void RunExport(const ExportCliOptions& o) {
  logio::ExportOptions eo;
  eo.log_path = o.log;
  eo.out_dir = o.out;
  eo.overwrite = o.force;
  auto report = logio::ExportLog(eo);
  if (!report.ok()) {
    const std::string& m = report.status().message();
    throw CommandError{m};
  }
  for (const std::string& w : report->read_stats.warnings) {
    std::fprintf(stderr, "samara export: warning: %s\n", w.c_str());
  }
  for (const logio::ChannelExport& c : report->exported) {
    std::printf("%s (%s): %llu rows, %zu columns -> %s\n",
                logio::PrintableChannel(c.channel).c_str(), c.type_name.c_str(),
                static_cast<unsigned long long>(c.rows), c.columns, c.file.c_str());
    if (c.undecodable > 0) {
      std::fprintf(stderr, "samara export: warning: %s: %llu messages could not be decoded, skipped\n",
                   logio::PrintableChannel(c.channel).c_str(),
                   static_cast<unsigned long long>(c.undecodable));
    }
  }
  for (const logio::SkippedChannel& c : report->skipped) {
    std::printf("%s: unknown type (fingerprint %016llx), %llu messages skipped\n",
                logio::PrintableChannel(c.channel).c_str(),
                static_cast<unsigned long long>(c.fingerprint),
                static_cast<unsigned long long>(c.messages));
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
  log->add_flag("--force", log_opts->force, "overwrite FILE if it exists");
  log->add_option("--status-s", log_opts->status_s, "status line period on stderr [s], 0 = none")
      ->capture_default_str();
  log->callback([log_opts] { RunLog(*log_opts); });

  auto exp_opts = std::make_shared<ExportCliOptions>();
  CLI::App* exp = app.add_subcommand(
      "export", "Write one CSV per channel of an LCM event log (header row names every field, "
                "utime first); channels of unknown type are reported and skipped");
  exp->add_option("LOG", exp_opts->log, "LCM event log (samara log or lcm-logger)")->required();
  exp->add_option("--out", exp_opts->out, "output directory (created if missing)")->required();
  exp->add_flag("--force", exp_opts->force, "overwrite CSV files already in DIR");
  exp->callback([exp_opts] { RunExport(*exp_opts); });
}

}  // namespace samara::cli
