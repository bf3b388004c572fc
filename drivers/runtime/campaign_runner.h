// The campaign runner behind `samara run`: every run of a plan
// (lib/campaign) in order on one rig, each a Runtime run with the plan's
// schedule, recorded in-process into its own LCM event log in the output
// folder (and published on LCM with a URL), with the operator prompts for
// the manual changes between runs, progress, campaign.json rewritten
// atomically after every run, and resume.
//
// Layout of the output folder:
//   campaign.json          status, rig/wall time, runs (docs/cli.md keys, and more)
//   NNN_CONFIG.lcm         run NNN (1-based plan order) of configuration CONFIG
//   NNN_CONFIG.retryK.lcm  a later attempt at a run whose log is partial: a
//                          partial log is never overwritten
//
// Safety: each run ends in the runtime's safe stop (supply off, turntable
// ramped to zero, final states published) however it ends — a stop
// request, a device fault, a device that stops answering; between runs
// nothing is driven. A fault ends the campaign (status "fault"); a stop
// request or the operator's "stop" at a prompt ends it "aborted".
//
// Simulated rigs: each run flies its own configuration — the plan's wing
// geometry at the run's pitch, the motor sweep's propeller load — seeded
// from the campaign seed (the rig's [sim] seed) and the configuration id.
// Recorded in-process only (no URL), the session is reproducible: the same
// plan, rig and seed give bit-identical logs (sim clock from
// sim::kReproducibleEpochUtime, session id from the seed and the plan, pid 0,
// heartbeats on the rig clock).
#pragma once

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "drivers/runtime/backend_registry.h"
#include "drivers/runtime/rig_file.h"
#include "drivers/runtime/runtime.h"
#include "lib/campaign/plan.h"
#include "lib/common/status.h"

namespace samara::runtime {

inline constexpr char kCampaignJson[] = "campaign.json";

struct CampaignOptions {
  std::string out_dir;
  std::optional<double> time_scale;  // sim rigs: overrides [sim] time_scale
  bool resume = false;               // continue the campaign recorded in out_dir
  bool force =
      false;  // start afresh over an out_dir that holds a campaign (logs replaced atomically)
  // "" records in-process only (no LCM traffic); else also publishes on
  // this URL, after claiming it with the presence check.
  std::string url;
  bool allow_shared_url = false;
  double presence_window_s = kPresenceWindowS;
  std::string command = "run";  // session_info_t.command
  bool allow_odrive_watchdog_off = false;  // RuntimeOptions::allow_odrive_watchdog_off
  std::FILE* log = nullptr;     // the runtime's fault lines (e.g. stderr)
  size_t recorder_queue_bytes = size_t{256} << 20;
  // More in-process consumers of every run's messages besides its log (e.g.
  // a dashboard's state: `samara run --dashboard`), on the control loop's
  // thread; they must not block a real rig's loop.
  std::vector<MessageSink*> sinks;
  // --external-control (RuntimeOptions::external_control): every run has a
  // schedule, which owns the devices, so authenticated commands are
  // checked and counted, never applied.
  bool external_control = false;
};

// One entry of campaign.json "runs".
struct RunRecord {
  int index = 0;    // plan order, 0-based
  int attempt = 1;  // 2, 3, … after a resume re-ran it
  std::string config, wing, kind;
  double beta_deg = 0.0;  // NaN where it does not apply (JSON null)
  std::string log;        // relative to out_dir
  std::string status;     // "running", "complete", "aborted", "fault", "refused" (nothing moved)
  uint64_t messages = 0;  // events in the log
  uint64_t lost = 0;      // messages the recorder dropped (disk too slow for a real rig)
  double rig_time_s = 0.0, wall_time_s = 0.0;
  int64_t start_utime = 0, end_utime = 0;  // rig clock
  int steps_planned = 0, steps_complete = 0, steps_unsettled = 0;
  uint64_t seed = 0;  // sim rigs: the run's seed
  std::vector<std::string> faults;
  std::string end_reason;  // runtime::EndReasonName
};

struct CampaignSummary {
  std::string status = "aborted";  // "complete", "aborted", "fault", "refused"
  // A run's instruments could not carry out the plan (RuntimeSummary::
  // preflight_refused): refused before anything moved, status "refused".
  bool preflight_refused = false;
  bool in_progress = true;
  double rig_time_s = 0.0;   // every attempt, on the rig clock
  double wall_time_s = 0.0;  // this invocation and the ones it resumed
  int64_t session_id = 0;
  std::vector<RunRecord> runs;
  int planned_runs = 0;
  int skipped_runs = 0;  // recorded complete by an earlier invocation (resume)
  std::vector<std::string> faults;
  int stop_signal = 0;             // aborted by a signal: which
  bool stopped_at_prompt = false;  // aborted by the operator at a prompt
  std::string message;             // why it ended, one line
  // Ended early, complete, by CampaignRunner::stop_after_run: its reason,
  // and the planned runs left unstarted.
  std::string stop_reason;
  int runs_not_started = 0;
  // Every run that started ended with its actuators read back safe
  // (RuntimeSummary::safe_state_confirmed); else what to make safe by hand.
  // A run that cannot confirm it ends the campaign.
  bool safe_state_confirmed = true;
  std::vector<std::string> unconfirmed;
};

// What the runner shows the operator; the app supplies a terminal.
struct CampaignProgress {
  int run = 0, runs = 0;  // 1-based run of the campaign
  const campaign::PlannedRun* planned = nullptr;
  LiveReadings live;
  double elapsed_wall_s = 0.0;  // this invocation
  double elapsed_rig_s = 0.0;
  double eta_wall_s = -1.0;  // < 0: not known yet
  double remaining_rig_s = 0.0;
};

class CampaignConsole {
 public:
  virtual ~CampaignConsole() = default;
  // The manual change before a run (`text`: the prompt, or the whole set-up
  // when it is the first run after a resume). Return true when done, false
  // to stop the campaign (aborted) before the run starts. Must return
  // promptly once *stop is set.
  virtual bool Prompt(const campaign::PlannedRun& run, const std::string& text, int i, int n,
                      const std::atomic<bool>* stop) = 0;
  virtual void OnRunStart(const CampaignProgress& p) {}
  virtual void OnMarker(const CampaignProgress& p, const samara::run_marker_t& marker) {}
  // Every control tick of the rig clock: throttle yourself.
  virtual void OnTick(const CampaignProgress& p) {}
  virtual void OnRunEnd(const RunRecord& record) {}
};

class CampaignRunner {
 public:
  // Validates the plan against the rig, every run's schedule and simulated
  // configuration by building its devices (nothing configured or moved),
  // and the output folder (a campaign there needs --resume or --force;
  // --resume needs the same plan). Nothing is written yet: Run() creates
  // the folder. The registry is copied.
  static Result<std::unique_ptr<CampaignRunner>> Create(campaign::Plan plan, RigFile rig,
                                                        const BackendRegistry& registry,
                                                        CampaignOptions options);
  ~CampaignRunner();

  // Runs still to be made, with the prompt each will ask ("" for none).
  struct Pending {
    const campaign::PlannedRun* run;
    std::string prompt;
  };
  std::vector<Pending> PendingRuns() const;

  // Runs the campaign; campaign.json is rewritten at the start and end of
  // every run. OK whatever the campaign's end (see summary().status); an
  // error only when campaign.json cannot be written.
  Status Run(CampaignConsole* console, const std::atomic<bool>* stop_requested,
             const std::atomic<int>* stop_signal = nullptr);

  // Called after each run that completed, with its record (e.g. a live
  // reduction); on the caller's thread, between runs.
  std::function<void(const RunRecord&)> on_run_complete;
  // Called next, between runs, when more runs remain: a reason ends the
  // campaign there (status "complete", the later runs not started;
  // summary().stop_reason and campaign.json "stop_reason",
  // "runs_not_started" say so). E.g. `samara run --until-se`. The rig is
  // already safe: each run ended in the safe stop.
  std::function<std::optional<std::string>(const RunRecord&)> stop_after_run;
  // More top-level keys of campaign.json, each a JSON text, written with it
  // (e.g. "until_se"); the hooks above may set them, and the campaign.json
  // after the hooks carries them.
  std::map<std::string, std::string> extra_json;

  const CampaignSummary& summary() const { return summary_; }
  const campaign::Plan& plan() const { return plan_; }
  const RigFile& rig() const { return rig_; }
  // campaign.json as written (pretty-printed).
  std::string CampaignJson() const;
  // The schedule and rig file one planned run executes (the runner's
  // translation of a PlannedRun; exposed for tests and the HIL runner).
  Result<RigFile> RigForRun(const campaign::PlannedRun& run) const;

 private:
  struct Impl;
  CampaignRunner();
  std::unique_ptr<Impl> impl_;
  campaign::Plan plan_;
  RigFile rig_;
  CampaignSummary summary_;
};

// The rig file's capabilities, for campaign::CheckPlanAgainstRig.
campaign::RigCapabilities CapabilitiesOf(const RigFile& rig);

}  // namespace samara::runtime
