// samara drive RIG.toml: starts the rig's drivers and publishes on LCM until
// SIGINT/SIGTERM (or --duration, or the end of the rig's experiment), then
// leaves every actuator safe: turntable ramped to zero, supply off.
#include <atomic>
#include <csignal>
#include <cstdio>
#include <optional>
#include <string>

#include <fmt/format.h>

#include "apps/samara/commands.h"
#include "drivers/runtime/backend_registry.h"
#include "drivers/runtime/rig_file.h"
#include "drivers/runtime/runtime.h"
#include "lib/bus/lcm_bus.h"

namespace samara::cli {
namespace {

// The handler only sets this flag; the control loop polls it every tick.
std::atomic<bool> g_stop_requested{false};
static_assert(std::atomic<bool>::is_always_lock_free);

void OnDriveStopSignal(int) { g_stop_requested.store(true); }

void InstallStopHandlers() {
  struct sigaction sa {};
  sa.sa_handler = &OnDriveStopSignal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: a blocking wait returns early
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

struct DriveOptions {
  std::string rig_path;
  std::string url;
  std::optional<double> duration_s;
  std::optional<double> time_scale;
  bool quiet = false;
};

void RunDrive(const DriveOptions& o) {
  Result<runtime::RigFile> rig = runtime::LoadRigFile(o.rig_path);
  if (!rig.ok()) throw CommandError{rig.status().message()};
  if (o.duration_s && !(*o.duration_s > 0.0)) throw CommandError{"--duration must be > 0 seconds"};
  const std::string url = o.url.empty() ? bus::DefaultLcmUrl() : o.url;
  bus::LcmBus bus(url);
  if (!bus.ok()) throw CommandError{bus.status().message()};

  runtime::RuntimeOptions options;
  options.duration_s = o.duration_s;
  options.time_scale = o.time_scale;
  options.log = o.quiet ? nullptr : stderr;
  Result<std::unique_ptr<runtime::Runtime>> rt =
      runtime::Runtime::Create(std::move(*rig), runtime::BackendRegistry::Default(), &bus, options);
  if (!rt.ok()) throw CommandError{rt.status().message()};

  g_stop_requested.store(false);
  InstallStopHandlers();
  Status s = (*rt)->Run(&g_stop_requested);
  if (!s.ok()) throw CommandError{s.message()};
  const runtime::RuntimeSummary& sum = (*rt)->summary();
  std::printf("rig %s: %.2f s on the rig clock (%.2f s wall), %llu messages on %s%s\n",
              (*rt)->rig().name.c_str(), sum.runtime_s, sum.wall_s,
              static_cast<unsigned long long>(sum.published), url.c_str(),
              sum.experiment_done ? ", experiment complete" : "");
  for (const std::string& f : sum.faults) std::printf("fault: %s\n", f.c_str());
}

}  // namespace

void AddDriveCommand(CLI::App& app) {
  auto opts = std::make_shared<DriveOptions>();
  CLI::App* cmd = app.add_subcommand(
      "drive",
      "Start the drivers a rig file names and publish on LCM until SIGINT/SIGTERM; leaves every actuator safe");
  cmd->add_option("rig", opts->rig_path, "Rig file (TOML); see datasets/rigs/README.md")->required();
  cmd->add_option("--url", opts->url, "LCM URL (default: LCM_DEFAULT_URL, else udpm://239.255.76.67:7667?ttl=0)");
  cmd->add_option("--duration", opts->duration_s, "Stop after S seconds on the rig clock (simulated for sim:// rigs)");
  cmd->add_option("--time-scale", opts->time_scale,
                  "Simulated seconds per wall second for sim:// rigs (0 = as fast as possible); overrides [sim] time_scale");
  cmd->add_flag("--quiet", opts->quiet, "No progress lines on stderr");
  cmd->callback([opts] { RunDrive(*opts); });
}

}  // namespace samara::cli
