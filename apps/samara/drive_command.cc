// samara drive RIG.toml: starts the rig's drivers and publishes on LCM until
// a stop signal (or --duration, the end of the rig's experiment, or a device
// fault), then leaves every actuator safe: supply off, turntable ramped to
// zero. The exit status says how it ended (exit_codes.h).
#include <cstdio>
#include <optional>
#include <string>
#include <utility>

#include <fmt/format.h>

#include "apps/samara/commands.h"
#include "apps/samara/exit_codes.h"
#include "apps/samara/stop_signals.h"
#include "drivers/runtime/backend_registry.h"
#include "drivers/runtime/rig_file.h"
#include "drivers/runtime/runtime.h"
#include "lcmtypes/channels.h"
#include "lib/bus/lcm_bus.h"
#include "samara/run_marker_t.hpp"

namespace samara::cli {
namespace {

struct DriveOptions {
  std::string rig_path;
  std::string url;
  std::optional<double> duration_s;
  std::optional<double> time_scale;
  bool allow_shared_url = false;
  bool external_control = false;
  bool allow_odrive_watchdog_off = false;
  bool quiet = false;
};

// "; schedule stopped in step 2 of 3 (measure), 1 of 3 steps complete".
std::string ScheduleProgress(const runtime::RuntimeSummary& s) {
  const int n = s.planned_steps;
  if (n == 0 || s.end_reason == runtime::EndReason::kCompleted) return "";
  if (s.step_reached < 0) return fmt::format("; schedule stopped in the first rest, before step 1 of {}", n);
  if (s.step_reached >= n) {
    return fmt::format("; schedule stopped after its last step, in the final rest ({} of {} steps complete)",
                       s.steps_complete, n);
  }
  return fmt::format("; schedule stopped in step {} of {} ({}), {} of {} steps complete", s.step_reached + 1, n,
                     s.phase_reached == samara::run_marker_t::PHASE_MEASURE ? "measure" : "settle",
                     s.steps_complete, n);
}

void RunDrive(const DriveOptions& o) {
  // First of all: from here on every way of ending is a stop request.
  StopSignals::Install();
  Result<runtime::RigFile> rig = runtime::LoadRigFile(o.rig_path);
  if (!rig.ok()) throw CommandError{rig.status().message(), kExitBadInput};
  if (o.duration_s && !(*o.duration_s > 0.0)) throw CommandError{"--duration must be > 0 seconds", kExitBadInput};
  const std::string url = o.url.empty() ? bus::DefaultLcmUrl() : o.url;
  bus::LcmBus bus(url);
  if (!bus.ok()) throw CommandError{bus.status().message(), kExitBadInput};

  runtime::RuntimeOptions options;
  options.duration_s = o.duration_s;
  options.time_scale = o.time_scale;
  options.allow_shared_url = o.allow_shared_url;
  options.external_control = o.external_control;
  options.allow_odrive_watchdog_off = o.allow_odrive_watchdog_off;
  options.command = "drive";
  options.log = o.quiet ? nullptr : stderr;
  Result<std::unique_ptr<runtime::Runtime>> rt =
      runtime::Runtime::Create(std::move(*rig), runtime::BackendRegistry::Default(), &bus, options);
  if (!rt.ok()) throw CommandError{rt.status().message(), kExitBadInput};
  runtime::Runtime& drive = **rt;

  Status claimed = drive.ClaimUrl(StopSignals::requested());
  if (!claimed.ok()) throw CommandError{claimed.message(), kExitBadInput};
  Status s = drive.Run(StopSignals::requested(), StopSignals::signal_number());
  if (!s.ok()) {
    // A plan beyond an instrument is bad input; a device that failed to start is a fault.
    throw CommandError{s.message() + "; nothing was moved",
                       drive.summary().preflight_refused ? kExitBadInput : kExitDeviceFault};
  }

  const runtime::RuntimeSummary& sum = drive.summary();
  std::printf("rig %s: %.2f s on the rig clock (%.2f s wall), %llu messages on %s, ended: %s%s\n",
              drive.rig().name.c_str(), sum.runtime_s, sum.wall_s, static_cast<unsigned long long>(sum.published),
              url.c_str(), runtime::EndReasonName(sum.end_reason), sum.experiment_done ? ", experiment complete" : "");
  for (const std::string& f : sum.faults) std::printf("fault: %s\n", f.c_str());
  // On stdout too, so --quiet and a script reading the summary see them.
  for (const auto& [channel, counts] : {std::pair{channels::kTurntableCommand, &sum.turntable_commands},
                                        std::pair{channels::kSupplyCommand, &sum.supply_commands}}) {
    if (counts->foreign > 0 || counts->refused_total() > 0) {
      std::printf("commands on %s: %llu foreign (ignored), %llu refused, %llu accepted\n", channel,
                  static_cast<unsigned long long>(counts->foreign),
                  static_cast<unsigned long long>(counts->refused_total()),
                  static_cast<unsigned long long>(counts->accepted));
    }
  }
  std::fflush(stdout);  // a closed stdout fails here quietly: SIGPIPE is ignored

  ThrowIfUnsafe(sum.unconfirmed);
  // Read back safe, or nothing was started (a stop before the devices).
  const char* safe = sum.safe_state_confirmed ? "the rig was left safe" : "nothing was started";
  const std::string progress = ScheduleProgress(sum);
  const size_t faults = sum.faults.size();
  switch (sum.end_reason) {
    case runtime::EndReason::kStopRequested: {
      const int sig = sum.stop_signal != 0 ? sum.stop_signal : SIGINT;
      throw CommandError{fmt::format("stopped by {}{}{}; {}", SignalName(sig),
                                     sig == SIGPIPE ? " (stdout or stderr closed)" : "", progress, safe),
                         ExitForSignal(sig)};
    }
    case runtime::EndReason::kDeviceFault:
      throw CommandError{fmt::format("device fault: {}{}; {}", sum.faults.front(), progress, safe),
                         kExitDeviceFault};
    case runtime::EndReason::kCompleted:
    case runtime::EndReason::kDuration:
      if (faults > 0) {
        throw CommandError{fmt::format("{} device fault{} during the run (first: {})", faults, faults == 1 ? "" : "s",
                                       sum.faults.front()),
                           kExitDeviceFault};
      }
      return;
  }
}

}  // namespace

void AddDriveCommand(CLI::App& app) {
  auto opts = std::make_shared<DriveOptions>();
  CLI::App* cmd = app.add_subcommand(
      "drive",
      "Start the drivers a rig file names and publish on LCM until a stop signal (INT, TERM, HUP, QUIT, TSTP, TTIN, TTOU), "
      "--duration, the end of its [experiment] or a device fault; leaves every actuator safe. "
      "The [experiment] schedule commands the devices; without one the rig is held at rest "
      "(turntable 0, supply off) unless --external-control lets authenticated commands from the bus "
      "move it. Commands from the bus are otherwise counted as foreign and change nothing");
  cmd->add_option("rig", opts->rig_path, "Rig file (TOML); see datasets/rigs/README.md")->required();
  cmd->add_option("--url", opts->url, "LCM URL (default: LCM_DEFAULT_URL, else udpm://239.255.76.67:7667?ttl=0)");
  cmd->add_option("--duration", opts->duration_s, "Stop after S seconds on the rig clock (simulated for sim:// rigs)");
  cmd->add_option("--time-scale", opts->time_scale,
                  "Simulated seconds per wall second for sim:// rigs (0 = as fast as possible); overrides [sim] time_scale");
  cmd->add_flag("--allow-shared-url", opts->allow_shared_url,
                "Start even when another rig is publishing on the URL (warns, naming it)");
  cmd->add_flag("--external-control", opts->external_control,
                "Act on commands from the bus authenticated with the rig file's [control] key_file "
                "(the rig file must say external = true too); without it they change nothing");
  cmd->add_flag("--allow-odrive-watchdog-off", opts->allow_odrive_watchdog_off,
                "Run an ODrive turntable whose settings leave its device watchdog off (watchdog_timeout_s = 0, allow_host_watchdog_only): it keeps spinning if this process dies");
  cmd->add_flag("--quiet", opts->quiet, "No progress lines on stderr");
  cmd->callback([opts] { RunDrive(*opts); });
}

}  // namespace samara::cli
